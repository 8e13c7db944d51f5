"""Loads sampled finer (recla.studies.resample): the same samples, the same force or a smooth
one, and what a piecewise-linear load's kinks do to a mode far above the samples."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import LoadCase
from recla.demos.accuracy_cases import sclv_cases
from recla.dynamics.integrate import solve_modal
from recla.errors import InputError
from recla.studies.resample import resampled, with_loads_resampled

H = 0.002  # the TOES forcing functions' step: Nyquist at 250 Hz


def _case(n_t: int = 101) -> LoadCase:
    t = H * np.arange(n_t)
    force = np.vstack([1 - np.cos(2 * np.pi * 5 * t), np.sin(2 * np.pi * 3 * t) ** 2])
    return LoadCase(time=t, dofs=np.array([3, 7]), force=force, initial="rest")


@pytest.mark.parametrize("kind", ["linear", "cubic"])
def test_a_resampled_load_passes_through_its_samples(kind):
    case = _case()
    fine = resampled(case, 10, kind)
    assert fine.time.size == 10 * (case.time.size - 1) + 1
    assert fine.dt == pytest.approx(H / 10, rel=1e-12)
    assert np.array_equal(fine.time[::10], case.time)
    assert np.array_equal(fine.force[:, ::10], case.force)
    assert np.array_equal(fine.dofs, case.dofs) and fine.initial == case.initial
    assert resampled(case, 1, kind) is case


def test_a_linear_resampling_is_the_same_force_so_the_same_exact_response():
    """The recurrences are exact for a piecewise-linear force: the same straight lines
    sampled five times finer give the same response at the original samples."""
    case = _case()
    fine = resampled(case, 5, "linear")
    omega, zeta = 2 * np.pi * np.array([2.0, 40.0, 900.0]), np.full(3, 0.02)
    coarse = solve_modal(omega, zeta, np.vstack([case.force, case.force[:1]]), H)
    finer = solve_modal(omega, zeta, np.vstack([fine.force, fine.force[:1]]), H / 5)
    for name in ("d", "v", "a"):
        a, b = getattr(coarse, name), getattr(finer, name)[:, ::5]
        assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max(), name


def test_a_slope_jump_rings_a_mode_by_the_jump_over_omega():
    """A ramp of slope ``s`` from ``t_5`` is piecewise linear, so the recurrence is exact:
    ``q'' = s sin(omega (t - t_5)) / omega`` after it (the module Notes), however stiff the
    mode."""
    omega, s = 2 * np.pi * 3100.0, 2.0
    t = H * np.arange(50)
    a = solve_modal([omega], [0.0], (s * np.maximum(t - t[5], 0.0))[None], H).a[0]
    ringing = np.where(t > t[5], s / omega * np.sin(omega * (t - t[5])), 0.0)
    assert np.abs(a - ringing).max() < 1e-9 * s / omega


def test_a_stiff_mode_rings_at_the_kinks_of_a_piecewise_linear_load():
    """``q'' + omega^2 q = 1 - cos(Omega t)`` from rest has the exact acceleration
    ``Omega^2 (cos(Omega t) - cos(omega t)) / (omega^2 - Omega^2)``, of amplitude about
    ``2 (Omega / omega)^2``. The same samples held linear ring a mode at ``omega h = 39``
    by more than ten times that, however finely the same lines are sampled; a cubic spline
    through them, sampled finer, converges to the smooth answer."""
    Omega, omega = 2 * np.pi * 5, 2 * np.pi * 3100.0
    case = _case()
    t = case.time
    exact = Omega**2 * (np.cos(Omega * t) - np.cos(omega * t)) / (omega**2 - Omega**2)
    amplitude = np.abs(exact).max()
    assert amplitude == pytest.approx(2 * (Omega / omega) ** 2, rel=1e-3)

    def error(factor, kind):
        fine = resampled(case, factor, kind)
        a = solve_modal([omega], [0.0], fine.force[:1], H / factor).a[0, ::factor]
        return float(np.abs(a - exact).max())

    ringing = error(1, "linear")
    assert ringing > 10 * amplitude
    assert error(10, "linear") == pytest.approx(ringing, rel=1e-9)
    cubic = [error(r, "cubic") for r in (10, 20, 40)]
    assert ringing > cubic[0] > cubic[1] > cubic[2]
    assert cubic[2] < 0.1 * amplitude


def test_every_load_case_of_a_main_structure_is_resampled():
    main = sclv_cases("small", n_modes=(13,)).main
    fine = with_loads_resampled(main, 4, "linear")
    assert fine.loads.keys() == main.loads.keys()
    for name, case in main.loads.items():
        assert np.array_equal(fine.loads[name].force[:, ::4], case.force)
        assert fine.loads[name].dt == pytest.approx(case.dt / 4, rel=1e-12)
    assert fine.M is main.M and fine.K is main.K


@pytest.mark.parametrize("factor", [0, 2.5, True])
def test_a_factor_that_is_not_a_whole_number_is_refused(factor):
    with pytest.raises(InputError, match="factor"):
        resampled(_case(), factor)


def test_an_unknown_interpolation_is_refused():
    with pytest.raises(InputError, match="kind"):
        resampled(_case(), 2, "spline")  # type: ignore[arg-type]


# ---------------------------------------------------------------- the real model (pyyeti)


@pytest.fixture(scope="module")
def real_rows():
    pytest.importorskip("pyyeti")
    from recla.demos.accuracy_cases import real_cases
    from recla.studies.accuracy import run_cases

    cases = real_cases(load_cases=(0, 1), n_modes=(21,))
    cases = cases.with_(changes={"stiffness": cases.changes["stiffness"]})
    rows = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        for kind in ("linear", "cubic"):
            rows[kind] = run_cases(cases.with_(main=with_loads_resampled(cases.main, 10, kind)))
    return rows


def test_the_real_models_net_load_excess_is_the_kinks_of_its_piecewise_linear_loads(real_rows):
    """The TOES forces are sampled at 2 ms and the all-mode re-run holds modes to 7 kHz.
    Held linear between the samples (their meaning in a load case, here sampled ten times
    finer), auto's net interface loads err above the floor; on a cubic spline through the
    same samples auto is within half the floor in every group, and its net-load error falls
    by more than 30 times (docs/accuracy.md, "The loads' kinks")."""
    net = {kind: [r for r in rows if r.group == "recovery/ifl_net"]
           for kind, rows in real_rows.items()}
    assert any(r.error["enriched-residual"] > r.floor for r in net["linear"])
    for r in real_rows["cubic"]:
        assert r.error["enriched-residual"] <= r.floor / 2, r
    for lin, cub in zip(net["linear"], net["cubic"], strict=True):
        assert cub.error["enriched-residual"] < lin.error["enriched-residual"] / 30
