"""What the reanalysis bases span, checked against the whole coupled system.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/span_probe.py [--part ritz span kinks
vendor smooth spectrum krylov]`` (about a minute, and more for ``krylov``). It prints the
figures of docs/accuracy.md, "The residual vectors' own basis", "The loads' kinks" and "The
vendor's residual vectors":

* ``ritz``: for the full SC-LV model and the real model at the case set's truncations, how
  many of each basis's Ritz values of the *original* system fall below the system's own of
  the same index (which a Galerkin projection never does), with the spurious-direction rule of
  :mod:`recla.reanalysis.spurious` off and on. The figures depend on the machine's rounding
  (the BLAS thread count among it): that is what they show.
* ``span``: the real model's vendor-built packages at 6 + 10 and 6 + 24 modes (the README's
  example and ``recla demo nastran``'s) with the 30 % stiffer outboard. The changed FE system
  itself is projected on the raw columns ``[Phi, X]`` and ``[Phi, X, X_F]``, ``X`` being the
  dropped modes' flexibility at the component from a dense eigensolution and ``X_F`` the same
  at the loaded DOFs (a residual vector of each applied load). Each boundary-force error
  (``ifl`` of ``toes_1``) is set beside ``auto``'s from the package, and the spectrum of
  ``auto``'s error on its worst row.

* ``kinks``: the roll moment ``Mx`` of ``ifl_net`` on ``toes_1`` (the original system, every
  mode) split by mode, and the part of it the 21-mode CLA drops against that part's
  quasi-static response: docs/accuracy.md, "The loads' kinks".
* ``vendor``: ``auto`` from the vendor-built package (``run_cla --modes N
  --residual-flexibility``) and from the package summed from the dropped modes, on the loads
  as given and held on a cubic spline ten times finer, with the vendor's residual vectors
  against the sum direction by direction: docs/accuracy.md, "The vendor's residual vectors".

* ``smooth``: every answer on the loads as given against the all-mode re-run on the loads held
  on a cubic spline ten times finer (the smooth force the samples stand for), beside the
  vendor's own all-mode re-run on the loads as given: docs/accuracy.md, "The loads' kinks".

* ``spectrum``: the trust indicator's load-spectrum share above the highest retained mode
  (:func:`recla.reanalysis.convergence.load_above`, the loads' rate) for the same
  piecewise-linear loads sampled 1, 4 and 10 times finer, beside the share of the loads' own
  amplitude spectrum (the verdict's until 2026-12-24, the extrapolation's until 2026-12-25),
  of it without the record's end jump, and of the rate's energy; then the extrapolation's
  ``rho`` on each, and ``auto``'s SC-LV estimates at 5 + 8 on the vendor-built package with
  the extrapolation on either spectrum: docs/trust.md, "Load-spectrum check".

* ``krylov``: the SC-LV model's changed system projected on the retained modes and the
  dropped modes' flexibility at the spacecraft ``X_1 = Phi_d Omega_d^-2 Phi_d,c^T``, then
  with the next Krylov blocks ``X_2`` (``Omega_d^-4``) and ``X_3`` (``Omega_d^-6``), which
  no package holds: the spacecraft accelerations against the floor and ``auto``, at 5 + 8 and
  5 + 20, and every group's rows within the floor, there and on the real model at 6 + 15
  and 6 + 19 (docs/accuracy.md, "A basis the package could carry").

A probe, not a test: the whole-system projection needs the vendor's matrices.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
import scipy.linalg as la

from recla.cla.coupling import couple, loaded_rows
from recla.cla.package import ClaPackage, run_cla, truncated, without_residual_forces
from recla.cms.component import CraigBampton
from recla.cms.recovery import CaseResponse, case_response, rigid_part
from recla.demos.accuracy_cases import ModelCases, real_cases, sclv_cases
from recla.dynamics.integrate import solve_modal, static_response
from recla.dynamics.modal import Modes, normal_modes
from recla.dynamics.response import Response
from recla.dynamics.superposition import superpose
from recla.reanalysis import solve, trust
from recla.reanalysis.convergence import LOAD_SPECTRA, load_above, load_spectrum
from recla.reanalysis.extrapolation import extrapolation
from recla.reanalysis.methods import Method
from recla.reanalysis.solve import (
    independent_directions,
    quasi_static_above,
    reanalyze,
    reduce_changed_system,
)
from recla.studies.accuracy import judged_deviations, own_responses
from recla.studies.resample import with_loads_resampled
from recla.tolerances import QUASI_STATIC_FACTOR

BASES: tuple[Method, ...] = ("residual-vectors", "enriched", "enriched-residual")
GROUP = ("toes_1", "recovery/ifl")


def below_exact(package: ClaPackage, component: CraigBampton, method: Method,
                exact_hz: np.ndarray) -> tuple[int, float]:
    """How many reduced frequencies of the original system fall below the exact ones of the
    same index, and the lowest ratio."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        hz = reduce_changed_system(package, component, method).modes.frequency_hz
    m = min(hz.size, exact_hz.size)
    elastic = exact_hz[:m] > 1e-3
    ratio = hz[:m][elastic] / exact_hz[:m][elastic]
    bad = ratio < 1 - 1e-6
    return int(bad.sum()), float(ratio[bad].min(initial=1.0))


def ritz(cases: ModelCases) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = run_cla(cases.main, cases.original, residual=True)
    rule = solve.SPURIOUS_CHECKED
    for n in cases.n_modes:
        package = truncated(full, n, residual=True)
        for label, pkg in (("forced", package), ("unforced", without_residual_forces(package))):
            cells = []
            for method in BASES:
                counts = []
                for checked in ((), rule):
                    solve.SPURIOUS_CHECKED = checked
                    count, lowest = below_exact(pkg, cases.original, method, full.frequency_hz)
                    counts.append(f"{count}" + (f" ({lowest:.3g})" if count else ""))
                solve.SPURIOUS_CHECKED = rule
                cells.append(f"{method} {counts[0]} -> {counts[1]}")
            print(f"{cases.name} {n:3d} {label:8s} below the exact, rule off -> on: "
                  + "; ".join(cells), flush=True)


def dense(A: object) -> np.ndarray:
    return np.asarray(A.todense()) if hasattr(A, "todense") else np.asarray(A)


def whole_system(cases: ModelCases, changed: CraigBampton, B: np.ndarray,
                 cutoff_hz: float) -> dict[str, CaseResponse]:
    """The changed FE system projected on the columns ``B`` (every system DOF) and solved for
    every load case, 2 % modal damping and the reanalysis' quasi-static rule above
    ``cutoff_hz``."""
    main = cases.main
    system = couple(changed, main)
    M, K = dense(system.M), dense(system.K)
    M_r, K_r = B.T @ M @ B, B.T @ K @ B
    T = independent_directions(M_r, K_r)
    M_r, K_r = T.T @ M_r @ T, T.T @ K_r @ T
    modes: Modes = quasi_static_above(normal_modes((M_r + M_r.T) / 2, (K_r + K_r.T) / 2),
                                      cutoff_hz)
    Phi, Psi = B @ T @ modes.Phi, B @ T @ modes.Psi
    n_c, rows_o = system.n_c, system.main_to_system[main.outputs]
    rigid = modes.omega == 0
    out = {}
    for name, case in main.loads.items():
        rows = loaded_rows(system, case)
        dt = float(case.time[1] - case.time[0])
        Q = solve_modal(modes.omega, np.full(modes.omega.size, main.zeta),
                        Phi[rows].T @ case.force, dt, initial=case.initial, rigid=rigid)
        Q_s = static_response(Psi[rows].T @ case.force, dt)
        out[name] = case_response(
            changed, case.time, superpose(Q, Q_s, Phi[:n_c], Psi[:n_c]),
            superpose(Q, Q_s, Phi[rows_o], Psi[rows_o]),
            rigid_part(changed, Q.rows(rigid), Phi[:n_c][:, rigid], Phi[rows_o][:, rigid]))
    return out


def span(cases: ModelCases) -> None:
    changed = cases.changes["stiffness"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = couple(cases.original, cases.main)
        modes = normal_modes(system.M, system.K, rounding=system.rounding)
        rerun = run_cla(cases.main, changed)
    n_c = system.n_c
    loaded = sorted({int(r) for c in cases.main.loads.values() for r in loaded_rows(system, c)})
    for n in (16, 30):
        dropped = np.arange(modes.omega.size) >= n
        phi_d = modes.Phi[:, dropped]
        G = (phi_d / modes.omega[dropped] ** 2) @ phi_d.T  # every DOF, no cancellation
        if modes.Psi.shape[1]:
            G += modes.Psi @ modes.Psi.T
        X, X_F = G[:, :n_c], G[:, loaded]
        g, U = la.eigh(X[:n_c])
        keep = g > 1e-9 * np.abs(g).max()
        X_cut = X @ U[:, keep]
        cutoff = QUASI_STATIC_FACTOR * max(float(changed.frequency_hz.max()),
                                           float(modes.frequency_hz[n - 1]))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            package = run_cla(cases.main, cases.original, n_modes=n, residual=True)
            auto = reanalyze(package, changed, method="auto").responses
        rows = {
            "auto from the package": auto,
            f"[Phi, X], all {X.shape[1]}": None,
            f"[Phi, X], G above 1e-9 ({int(keep.sum())})": None,
            "[Phi, X, X_F], all": None,
            "[Phi, X, X_F], above 1e-9": None,
        }
        columns = [None, np.hstack([modes.Phi[:, :n], X]), np.hstack([modes.Phi[:, :n], X_cut]),
                   np.hstack([modes.Phi[:, :n], X, X_F]),
                   np.hstack([modes.Phi[:, :n], X_cut, X_F])]
        print(f"6 + {n - 6} modes, {len(loaded)} loaded DOFs: ifl of toes_1 against the re-run")
        for (label, responses), B in zip(rows.items(), columns, strict=True):
            if B is not None:
                responses = whole_system(cases, changed, B, cutoff)
            error = judged_deviations(responses, rerun.responses)[GROUP]
            print(f"  {label:34s} {100 * error:.3g} %", flush=True)
        spectrum(auto, rerun.responses, float(package.frequency_hz.max()))


def spectrum(result: dict[str, CaseResponse], reference: dict[str, CaseResponse],
             f_max: float) -> None:
    """Where in frequency ``result``'s error on its worst ``ifl`` row of ``toes_1`` lies."""
    y = result["toes_1"].recovered["ifl"]
    z = reference["toes_1"].recovered["ifl"]
    e = y - z
    peak = np.abs(z).max()
    row = int(np.argmax(np.abs(e).max(axis=1)))
    t = result["toes_1"].time
    power = np.abs(np.fft.rfft(e[row])) ** 2
    hz = np.fft.rfftfreq(e.shape[1], float(t[1] - t[0]))
    below5, above = power[hz < 5].sum() / power.sum(), power[hz > f_max].sum() / power.sum()
    print(f"  auto's error, row {row}: {100 * np.abs(e[row]).max() / peak:.3g} % of the peak "
          f"at {t[np.argmax(np.abs(e[row]))]:.3g} s, {100 * e[row, -1] / peak:.3g} % at the "
          f"last sample; energy below 5 Hz {below5:.3f}, above {f_max:.4g} Hz {above:.3f}")


def kinks(cases: ModelCases) -> None:
    system = couple(cases.original, cases.main)
    modes = normal_modes(system.M, system.K, rounding=system.rounding)
    case = cases.main.loads["toes_1"]
    net = cases.original.recovery["ifl_net"]
    assert net.matrix_a is not None and net.matrix_d is not None
    f = modes.Phi[loaded_rows(system, case)].T @ case.force
    Q = solve_modal(modes.omega, np.full(modes.omega.size, cases.main.zeta), f, case.dt,
                    initial=case.initial, rigid=modes.omega == 0)
    Phi_c = modes.Phi[: system.n_c]
    a, d = (net.matrix_a @ Phi_c)[3], (net.matrix_d @ Phi_c)[3]  # Mx, per mode
    Mx = a[:, None] * Q.a + d[:, None] * Q.d
    share = np.abs(Mx).max(axis=1)
    elastic = np.flatnonzero(modes.omega > 0)
    top = elastic[np.argsort(-share[elastic])[:5]]
    print(f"Mx of ifl_net, toes_1: peak {np.abs(Mx.sum(0)).max():.3g} N mm; rigid-body modes up "
          f"to {share[modes.omega == 0].max():.3g} each; largest elastic: "
          + ", ".join(f"{modes.frequency_hz[k]:.4g} Hz {share[k]:.3g}" for k in top))
    dropped = np.arange(modes.omega.size) >= 21
    h = case.dt
    f_dd = np.gradient(np.gradient(f, h, axis=1), h, axis=1)
    w2 = modes.omega[dropped, None] ** 2
    quasi = (a[dropped, None] * f_dd[dropped] + d[dropped, None] * f[dropped]) / w2
    print(f"  the modes a 21-mode CLA drops: {np.abs(Mx[dropped].sum(0)).max():.3g} N mm, their "
          f"quasi-static part {np.abs(quasi.sum(0)).max():.3g}; the loads' Nyquist frequency "
          f"{0.5 / h:.4g} Hz, the highest mode {modes.frequency_hz.max():.4g} Hz")


def vendor(cases: ModelCases) -> None:
    changed = cases.changes["stiffness"]
    for label, main in (("as given", cases.main),
                        ("cubic x10", with_loads_resampled(cases.main, 10, "cubic"))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rerun = run_cla(main, changed).responses
            full = run_cla(main, cases.original, residual=True)
            for n in (16, 21, 30, 57):
                packages = {"vendor": run_cla(main, cases.original, n_modes=n, residual=True),
                            "summed": truncated(full, n, residual=True)}
                cells = []
                for name, package in packages.items():
                    error = judged_deviations(
                        reanalyze(package, changed, method="auto").responses, rerun)
                    cells.append(f"{name} {100 * error[GROUP]:.2g} %")
                v, s = (p.residual for p in packages.values())
                assert v is not None and s is not None
                g, U = la.eigh(v.flexibility)
                kept = U[:, g > 1e-9 * g.max()]
                a, b = v.outputs @ kept, s.outputs @ kept
                worst = float((np.abs(a - b).max(0) / np.abs(b).max(0)).max())
                print(f"{label:9s} 6 + {n - 6}: auto's ifl of toes_1 from the "
                      + ", ".join(cells) + f"; the vendor's residual vectors at the outputs "
                      f"against the sum, worst kept direction {worst:.2g}", flush=True)


def every(responses: dict[str, CaseResponse], r: int) -> dict[str, CaseResponse]:
    """Every ``r``-th sample of each case's responses (the rigid-body share left out)."""
    def rows(x: Response) -> Response:
        return Response(d=x.d[..., ::r], v=x.v[..., ::r], a=x.a[..., ::r])
    return {name: CaseResponse(time=c.time[::r], component=rows(c.component),
                               outputs=rows(c.outputs),
                               recovered={k: v[..., ::r] for k, v in c.recovered.items()},
                               absent=c.absent)
            for name, c in responses.items()}


def smooth(cases: ModelCases, r: int = 10) -> None:
    groups = ("recovery/ifl", "recovery/ifl_net", "recovery/atm", "recovery/ltm")
    spline = with_loads_resampled(cases.main, r, "cubic")
    quasi_static = solve.quasi_static_above

    def line(label: str, result: dict[str, CaseResponse], truth: dict[str, CaseResponse]) -> None:
        error = judged_deviations(result, truth)
        print(f"  {label:46s} " + "  ".join(
            f"{g.split('/')[-1]} {max(v for (_, h), v in error.items() if h == g):.2g}"
            for g in groups), flush=True)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = run_cla(cases.main, cases.original, residual=True)
        for change in ("stiffness", "mass"):
            changed = cases.changes[change]
            truth = every(dict(run_cla(spline, changed).responses), r)
            rerun = run_cla(cases.main, changed)
            print(f"{change}: against the all-mode re-run on the cubic spline, {r} x")
            line("the all-mode re-run, loads as given", dict(rerun.responses), truth)
            for n in (21, 57):
                package = truncated(full, n, residual=True)
                line(f"{n}: the same-truncation re-run",
                     dict(own_responses(truncated(rerun, n))), truth)
                for method in ("auto", "conversion"):
                    line(f"{n}: {method}",
                         dict(reanalyze(package, changed, method=method).responses), truth)
                solve.quasi_static_above = lambda m, cutoff: quasi_static(m, min(cutoff, 250.0))
                try:
                    line(f"{n}: auto, Ritz modes above 250 Hz quasi-static",
                         dict(reanalyze(package, changed, method="auto").responses), truth)
                finally:
                    solve.quasi_static_above = quasi_static


def share_above(package: ClaPackage, kind: str = "rate", power: int = 1) -> float:
    """The largest share, over load cases, of a spectrum of the load resultants above the
    highest retained mode: of their rate (``kind="rate"``, as :func:`load_above`), of the
    resultants themselves (``"amplitude"``, the verdict's until 2026-12-24) or of them less
    the straight line from their first sample to their last (``"detrended"``: the jump the
    FFT's periodic extension sees at the record's end); amplitudes (``power`` 1) or energy
    (``power`` 2)."""
    f_max, rigid = float(package.frequency_hz.max()), package.frequency_hz == 0
    shares = []
    for load in package.loads.values():
        f = load.modal_force[rigid]
        if kind == "rate":
            f = np.diff(f, axis=1) / load.dt
        elif kind == "detrended":
            f = f - f[:, :1] - (f[:, -1:] - f[:, :1]) * np.linspace(0.0, 1.0, f.shape[1])
        spectrum = (np.abs(np.fft.rfft(f, axis=1)) ** power).sum(axis=0)
        hz = np.fft.rfftfreq(f.shape[1], load.dt)
        shares.append(float(spectrum[hz > f_max].sum() / spectrum.sum()))
    return max(shares)


def without_end_jump(package: ClaPackage) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """:func:`recla.reanalysis.convergence.load_spectrum` of the load resultants less the
    straight line from their first sample to their last."""
    rigid = package.frequency_hz == 0
    out = {}
    for case, load in package.loads.items():
        f = load.modal_force[rigid]
        f = f - f[:, :1] - (f[:, -1:] - f[:, :1]) * np.linspace(0.0, 1.0, f.shape[1])
        out[case] = (np.fft.rfftfreq(f.shape[1], load.dt),
                     np.abs(np.fft.rfft(f, axis=1)).sum(axis=0))
    return out


def load_shares(models: list[tuple[ModelCases, int]]) -> None:
    for cases, n in models:
        cells: list[str] = []
        for factor in (1, 4, 10):
            main = with_loads_resampled(cases.main, factor, "linear")  # the same force
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                package = run_cla(main, cases.original, n_modes=n)
            assert abs(share_above(package) - load_above(package)) < 1e-12
            cells.append(f"{factor:2d} x: rate {load_above(package):.3f}, amplitude "
                         f"{share_above(package, 'amplitude'):.3f}, without the end jump "
                         f"{share_above(package, 'detrended'):.3f}, rate energy "
                         f"{share_above(package, power=2):.2e}")
        print(f"{cases.name} {n} modes (to {package.frequency_hz.max():.3g} Hz), the same "
              "loads sampled finer: " + "; ".join(cells), flush=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            package = truncated(run_cla(cases.main, cases.original, residual=True), n,
                                residual=True)
        rate = extrapolation(package)  # the indicator's
        amplitude = extrapolation(package, load_spectrum)
        clean = extrapolation(package, without_end_jump)
        def span(rho: dict[tuple[str, str], float]) -> str:
            return (f"{min(rho.values()):.3g}-{max(rho.values()):.3g} ({len(rho)} nonzero)"
                    if rho else "none")
        print(f"  the extrapolation's rho: on the rate (the indicator's) {span(rate)}; on the "
              f"amplitude (the indicator's until 2026-12-25) {span(amplitude)}; on the "
              f"amplitude without the end jump {span(clean)}")


def vendor_estimates(cases: ModelCases, change: str, n: int) -> None:
    """``auto``'s trust estimates against their true errors on the vendor-built package (the
    CLA run with ``n`` modes and residual flexibility, as ``recla demo sclv`` builds it), with
    the extrapolation on the loads' rate (the indicator's) and on their amplitude spectrum."""
    changed = cases.changes[change]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        package = run_cla(cases.main, cases.original, n_modes=n, residual=True)
        result = reanalyze(package, changed, method="auto")
        true = judged_deviations(result.responses, run_cla(cases.main, changed).responses)
        rows = {name: trust.assess(package, changed, result, extrapolated=extrapolation(
                    package, spectrum)).verdict_rows for name, spectrum in LOAD_SPECTRA.items()}
    for name, verdict_rows in rows.items():
        print(f"  {cases.name} {change}, vendor-built {n} modes, extrapolation on the {name}: "
              + "; ".join(f"{r.case} {r.group} estimate {r.estimate:.3f} (extrapolation "
                          f"{r.extrapolation:.3f}), true {true[(r.case, r.group)]:.3f}"
                          for r in verdict_rows if r.group.endswith("atm")), flush=True)


def krylov(cases: ModelCases, truncations: tuple[int, ...], shown: str | None) -> None:
    """The changed system on ``[Phi, X_1]``, ``[Phi, X_1, X_2]`` and ``[Phi, X_1, X_2, X_3]``
    (module notes) at each of ``truncations``: the rows of group ``shown`` per change,
    truncation and load case, and every judged group's rows within the floor."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = couple(cases.original, cases.main)
        modes = normal_modes(system.M, system.K, rounding=system.rounding)
        full = run_cla(cases.main, cases.original, residual=True)
    n_c = system.n_c
    labels = ["[Phi, X1]", "[Phi, X1, X2]", "[Phi, X1, X2, X3]"]
    print(f"{cases.name}, {', '.join(map(str, truncations))} modes")
    if shown:
        print("| change | modes | case | floor | auto | " + " | ".join(labels) + " |")
        print("| --- | --- | --- | --- | --- |" + " --- |" * len(labels))
    below: dict[tuple[str, str], int] = {}
    for change, changed in cases.changes.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rerun = run_cla(cases.main, changed)
        for n in truncations:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                package = truncated(full, n, residual=True)
                floor = judged_deviations(own_responses(package), full.responses)
                errors = {"auto": judged_deviations(
                    reanalyze(package, changed, method="auto").responses, rerun.responses)}
            dropped = np.arange(modes.omega.size) >= n
            phi, omega = modes.Phi[:, dropped], modes.omega[dropped]
            blocks = [(phi / omega ** (2 * k)) @ phi[:n_c].T * omega.min() ** (2 * k - 2)
                      for k in (1, 2, 3)]  # scaled to the first block's size
            cutoff = QUASI_STATIC_FACTOR * max(float(changed.frequency_hz.max()),
                                               float(package.frequency_hz.max()))
            for k, label in enumerate(labels, start=1):
                B = np.hstack([modes.Phi[:, :n], *blocks[:k]])
                errors[label] = judged_deviations(whole_system(cases, changed, B, cutoff),
                                                  rerun.responses)
            for case, g in floor:
                for k in errors:
                    within = errors[k][(case, g)] <= floor[(case, g)]
                    below[(k, g)] = below.get((k, g), 0) + int(within)
                if g == shown:
                    cells = " | ".join(f"{errors[k][(case, g)]:.3f}" for k in errors)
                    print(f"| {change} | {n} | {case} | {floor[(case, g)]:.3f} | {cells} |",
                          flush=True)
    rows = len(cases.changes) * len(truncations) * len(cases.main.loads)
    for g in sorted({g for _, g in below}):
        print(f"{g} within the floor, of {rows}: " + ", ".join(
            f"{k} {v}" for (k, h), v in below.items() if h == g))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parts = ["ritz", "span", "kinks", "vendor", "smooth", "spectrum", "krylov"]
    parser.add_argument("--part", nargs="+", choices=parts, default=parts)
    args = parser.parse_args()
    if "ritz" in args.part:
        ritz(sclv_cases())
        ritz(real_cases())
    if "span" in args.part:
        span(real_cases(load_cases=(0, 1)))
    if "kinks" in args.part:
        kinks(real_cases(load_cases=(0, 1)))
    if "vendor" in args.part:
        vendor(real_cases(load_cases=(0, 1)))
    if "smooth" in args.part:
        smooth(real_cases(load_cases=(0, 1)))
    if "spectrum" in args.part:
        sclv = sclv_cases()
        load_shares([(real_cases(load_cases=(0, 1)), 16), (sclv, 13), (sclv, 25)])
        vendor_estimates(sclv, "paper", 13)
    if "krylov" in args.part:
        krylov(sclv_cases(), (13, 25), "recovery/atm")
        krylov(real_cases(), (21, 25), None)


if __name__ == "__main__":
    main()
