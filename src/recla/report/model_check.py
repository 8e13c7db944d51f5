"""The text of ``recla check``: the model-check report an analyst reads before a CLA."""

from __future__ import annotations

import numpy as np

from recla.cms.checks import ModelCheck
from recla.dynamics.rigid import precision_text
from recla.report.tables import table

DIRECTIONS = ("T1", "T2", "T3", "R1", "R2", "R3")


def _matrix(A: np.ndarray) -> str:
    return "\n".join("  " + " ".join(f"{v:>13.6g}" for v in row) for row in A)


def model_check_text(check: ModelCheck, name: str = "component") -> str:
    """The report (Markdown-flavoured plain text) of :func:`recla.cms.checks.check_model`."""
    cb = check.component
    lines = [f"# Model check: {name}", ""]
    lines.append(f"{cb.n_modes} fixed-interface modes, {cb.n_b} boundary DOFs, units "
                 f"{cb.units or 'unspecified'}; data precision M: "
                 f"{precision_text(check.unit_roundoff[0])}, K: "
                 f"{precision_text(check.unit_roundoff[1])}")
    lines.append("Craig-Bampton structure: passed (M_qq = I, K_qq diagonal, K_qb = 0, "
                 "M and K_bb semidefinite)")
    lines.append("")
    if check.rigid_mass is None or check.properties is None:
        lines.append("No boundary geometry (/boundary_xyz): rigid-body mass, effective mass "
                     "and grounding need it (recla import cb --asm).")
    else:
        ref = ", ".join(f"{v:g}" for v in check.reference)
        p = check.properties
        lines += ["## Rigid-body mass", "",
                  f"6x6 rigid-body mass about ({ref}), basic frame, from the boundary geometry:",
                  "", _matrix(check.rigid_mass), "",
                  f"mass (X, Y, Z): {p.mass[0]:.6g}, {p.mass[1]:.6g}, {p.mass[2]:.6g}",
                  "CG relative to the reference: " + ", ".join(f"{v:.6g}" for v in p.cg),
                  "CG, basic: " + ", ".join(f"{v:.6g}" for v in p.cg + check.reference),
                  "inertia about the CG (basic axes):", _matrix(p.inertia),
                  "principal moments: " + ", ".join(f"{v:.6g}" for v in p.principal),
                  "radii of gyration about the CG: " + ", ".join(f"{v:.6g}" for v in p.gyration),
                  ""]
    if check.effective_percent is not None and cb.n_modes:
        rows = [[k + 1, float(cb.frequency_hz[k]), *check.effective_percent[k]]
                for k in range(cb.n_modes)]
        rows.append(["total", "", *np.nansum(check.effective_percent, axis=0)])
        lines += ["## Fixed-interface modes and modal effective mass (% of the rigid-body "
                  "mass)", "", table(["mode", "Hz", *DIRECTIONS], rows, ".4g"), ""]
    else:
        rows = [[k + 1, float(f)] for k, f in enumerate(cb.frequency_hz)]
        lines += ["## Fixed-interface modes", "", table(["mode", "Hz"], rows, ".6g"), ""]
    rows = [[k + 1, float(f)] for k, f in enumerate(check.free_free_hz)]
    lines += ["## Free-free modes", "",
              f"{check.free_free_rigid} rigid-body modes (recla's rigid-body rule, allowing "
              "for the data's precision)", "", table(["mode", "Hz"], rows, ".6g"), ""]
    g = check.grounding
    if g is not None:
        verdict = "free (not grounded)" if g.relative < 1e-6 else "GROUNDED: check the boundary"
        lines += ["## Grounding", "",
                  f"max|K_bb R_b| / (max|K_bb| max|R_b|) = {g.relative:.3g}: {verdict}",
                  f"max|R_b^T K_bb R_b| = {np.abs(g.work).max():.3g}",
                  f"K_bb has {g.rigid_modes} rigid-body modes "
                  + ("(statically indeterminate interface)" if g.rigid_modes < cb.n_b
                     else "(statically determinate interface: K_bb is rounding noise)"),
                  ""]
    return "\n".join(lines)
