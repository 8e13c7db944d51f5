"""The text of ``recla check``: the model-check report an analyst reads before a CLA."""

from __future__ import annotations

import numpy as np

from recla.cms.checks import ModelCheck
from recla.dynamics.rigid import DOUBLE, precision_text
from recla.reanalysis.package_check import PackageCheck, residual_noise, worst_rate_above
from recla.reanalysis.verdict import LOAD_ABOVE_POOR
from recla.report.tables import table
from recla.tolerances import MODAL_ROW_RTOL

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


def package_check_text(check: PackageCheck, name: str = "package") -> str:
    """The report (Markdown-flavoured plain text) of
    :func:`recla.reanalysis.package_check.check_package`."""
    p = check.package
    f_max = float(p.frequency_hz.max(initial=0.0))
    residual = ("no residual flexibility" if p.residual is None else
                "residual flexibility"
                + (" (both blocks of residual vectors)" if p.residual.second is not None
                   else " (the first block of residual vectors)")
                + (" with the loads' residual forces" if p.has_residual_forces else
                   " without the loads' residual forces"))
    lines = [f"# Package check: {name}", "",
             f"{p.n_modes} system modes ({p.n_rigid} rigid) up to {f_max:.4g} Hz, "
             f"{p.n_static} static; {len(p.loads)} load case(s); {residual}",
             "data precision: " + ", ".join(f"{k} {precision_text(u)}"
                                            for k, u in check.precision.items()), ""]
    r = check.rigid
    lines += ["## Rigid-body modes at the component", ""]
    if r.n_rigid == 0:
        lines.append("no rigid-body modes")
    else:
        where = (f"{r.n_rigid} rigid-body modes, {r.deviation:.2g} from rigid at the component "
                 f"(the data's rounding explains {r.allowed:.2g}): ")
        if r.held:
            lines.append(where + "the reanalysis holds them rigid")
        elif r.suspect:
            lines.append(where + "NOT rigid: the component may not be the one the CLA coupled "
                         "(another model or other units)")
        else:
            lines.append(where + "rigid, used as given")
    lines.append("")
    consistent = check.modal_fit <= MODAL_ROW_RTOL
    lines += ["## Elastic modes at the component", "",
              f"they miss the component's modal equations by up to {check.modal_fit:.2g}: "
              + ("consistent" if consistent else
                 "NOT consistent: the component may not be the one the CLA coupled "
                 "(another revision, model or units)"), ""]
    refined = check.frequencies
    if refined.n_refined:
        lines += [f"frequencies in {precision_text(refined.unit_roundoff)}: the reanalysis takes "
                  f"{refined.n_refined} of the {refined.n_elastic} elastic ones "
                  "from the mode shapes (the component's modal rows), which know them better",
                  ""]
    if check.residual_eigenvalues is not None:
        noise = residual_noise(check)
        level = (f"the most negative is {noise:.2g} of the largest, the data's rounding level "
                 "(a flexibility is semidefinite)" if noise else "none is negative")
        lines += ["## Residual flexibility", "",
                  f"eigenvalues up to {check.residual_eigenvalues[1]:.4g}; {level}", ""]
    rows = [[case, load.time.size, load.dt, check.nyquist_hz[case],
             100 * check.rate_above[case] if case in check.rate_above else float("nan")]
            for case, load in p.loads.items()]
    lines += ["## Load cases", "",
              table(["case", "samples", "dt (s)", "Nyquist (Hz)",
                     f"% of the rate spectrum above {f_max:.4g} Hz"], rows, ".4g").rstrip(), ""]
    if p.residual is None:
        lines.append("No residual flexibility: the residual methods cannot run and auto runs "
                     "enriched; ask the vendor for it (`recla cla --residual-flexibility`).")
    elif not p.has_residual_forces:
        lines.append("No residual forces (/loads/<case>/residual_force): auto's residual "
                     "vectors go unforced; `recla cla --residual-flexibility` writes them.")
    if p.residual is not None and p.residual.second is None:
        lines.append("No second block of residual vectors (/residual/second): auto runs "
                     "enriched-residual, not enriched-residual-2; `recla cla "
                     "--residual-flexibility` writes it since 2026-12-25.")
    if worst_rate_above(check) > LOAD_ABOVE_POOR:
        lines.append(f"More than {100 * LOAD_ABOVE_POOR:.0f} % of a load case's rate spectrum "
                     "lies above the highest retained mode: every trust verdict on this "
                     "package will be poor; ask the vendor for more modes.")
    if max(check.precision.values(), default=0.0) > 2 * DOUBLE:
        lines.append("The package holds fewer digits than float64: the enriched bases' "
                     "answers (auto's) depend on its rounding; ask for it in double precision "
                     "where the boundary forces matter (docs/nastran.md).")
    return "\n".join(lines).rstrip() + "\n"
