"""The trust indicator: its parts, its verdicts, and that it bounds the true error on the beam."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from recla.cla.package import run_cla, truncated
from recla.cms.craig_bampton import craig_bampton
from recla.cms.interface import boundary_force_recovery
from recla.cms.transmissibility import base_drive_transmissibility
from recla.demos import beam
from recla.dynamics.integrate import solve_modal
from recla.reanalysis.convergence import band_contribution, load_above, octave_tail
from recla.reanalysis.solve import reanalyze
from recla.reanalysis.trust import (
    assess,
    coarser_truncation,
    companion_results,
    extrapolation,
    group_tail_scale,
    residual_band,
    tail_scale,
    trust_reference,
)
from recla.reanalysis.verdict import FAIR, GOOD, RESOLUTION, Trust, TrustRow, judged_groups
from recla.results.compare import compare

DT = 1e-3


def _component(stiffness: float):
    fe = beam.component_fe(stiffness)
    return craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs)


@pytest.fixture(scope="module")
def beams():
    main = beam.main_structure(DT)
    original, changed = _component(1.0), _component(beam.STIFFNESS_CHANGE)
    return run_cla(main, original, residual=True), changed, run_cla(main, changed)


def test_coarser_truncation_keeps_clusters_and_rigid_modes(beams):
    complete, _, _ = beams
    assert coarser_truncation(truncated(complete, 13)) == 9  # half the elastic modes
    assert coarser_truncation(truncated(complete, 15)) == 9  # 10 would split a pair
    assert coarser_truncation(truncated(complete, 9)) == 7  # 4 elastic: the fewest judged
    assert coarser_truncation(truncated(complete, 7)) == 0  # 2 elastic: too few
    assert coarser_truncation(truncated(complete, 5)) == 0


def test_enriched_has_no_spread_and_others_are_measured_against_it(beams):
    complete, changed, _ = beams
    package = truncated(complete, 11)
    enriched = reanalyze(package, changed, method="enriched")
    conversion = reanalyze(package, changed, method="conversion")
    own = assess(package, changed, enriched)
    assert all(row.spread == 0.0 for row in own.rows)
    other = assess(package, changed, conversion)
    spread = {(r.case, r.group): r.max_dev for r in compare(conversion.responses,
                                                             enriched.responses)}
    for row in other.rows:
        assert row.spread == spread[(row.case, row.group)]
        assert row.truncation == own.rows[other.rows.index(row)].truncation


def test_a_precomputed_reference_and_judged_rows_give_the_same_verdict(beams):
    """What a sweep does (the package-only terms once, the verdict's groups only) gives the
    indicator of the whole computation: the same rows, verdict, estimate and explanation."""
    complete, changed, _ = beams
    package = truncated(complete, 11, residual=True)
    result = reanalyze(package, changed, method="conversion")
    reference = trust_reference(package)
    assert reference.coarser_modes == coarser_truncation(package)
    assert reference.tail == octave_tail(package)
    assert reference.load_above == load_above(package)
    assert reference.extrapolation == extrapolation(package)
    assert reference.band == residual_band(package, reference.coarser_modes) != {}
    whole = assess(package, changed, result)
    quick = assess(package, changed, result, reference=reference, rows="judged")
    judged = judged_groups(row.group for row in whole.rows)
    assert {row.group for row in quick.rows} == judged != {row.group for row in whole.rows}
    assert quick.rows == tuple(row for row in whole.rows if row.group in judged)
    assert (quick.verdict, quick.estimate, quick.explain()) == (
        whole.verdict, whole.estimate, whole.explain())
    with pytest.raises(Exception, match="rows"):
        assess(package, changed, result, rows="some")  # type: ignore[arg-type]


@pytest.mark.parametrize("n_modes", [9, 11, 13, 15])
@pytest.mark.parametrize("method", ["projection", "conversion", "residual", "enriched"])
def test_estimate_is_not_below_the_true_error(beams, n_modes, method):
    """On the beam the indicator errs on the safe side at every truncation (docs/trust.md)."""
    complete, changed, rerun = beams
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        package = truncated(complete, n_modes, residual=True)
    result = reanalyze(package, changed, method=method)
    rows = compare(result.responses, rerun.responses)
    judged = judged_groups(r.group for r in rows)
    assert judged == {"recovery/dtm", "recovery/atm"}
    true = max(r.max_dev for r in rows if r.group in judged)
    assert assess(package, changed, result).estimate >= true


def _trust(*estimates: float, coarser: int = 7) -> Trust:
    rows = tuple(TrustRow(case="c", group=f"recovery/g{k}", spread=e, truncation=0.0)
                 for k, e in enumerate(estimates))
    other = TrustRow(case="c", group="component/d", spread=9.0, truncation=9.0)
    return Trust(method="conversion", coarser_modes=coarser, rows=(*rows, other))


def test_verdicts_read_the_spacecraft_outputs_first():
    assert judged_groups(["component/d", "outputs/a", "recovery/atm"]) == {"recovery/atm"}
    assert judged_groups(["component/d", "outputs/a"]) == {"outputs/a"}
    assert judged_groups(["component/d"]) == {"component/d"}


def test_verdicts_read_the_physical_groups():
    """Each estimate is its terms plus the indicator's resolution (0.1 % of the peak)."""
    assert _trust(0.01, GOOD - RESOLUTION).verdict == "good"
    assert _trust(0.01, GOOD).verdict == "fair"
    assert _trust(0.01, FAIR - RESOLUTION).verdict == "fair"
    poor = _trust(0.01, 0.3)
    assert poor.verdict == "poor" and poor.estimate == pytest.approx(0.3 + RESOLUTION)
    assert poor.explain().startswith("poor: estimated error up to 30.1 % of the peak "
                                     "(recovery/g1 of case 'c')")
    assert _trust(0.01, coarser=0).verdict == "unknown"
    assert np.isnan(_trust(0.01, coarser=0).estimate)


def test_a_quarter_of_the_load_above_the_modes_makes_the_verdict_poor():
    rows = (TrustRow(case="c", group="recovery/atm", spread=0.01, truncation=0.0),)
    fine = Trust(method="auto", coarser_modes=7, rows=rows, load_above=0.2, highest_hz=9.8)
    assert fine.verdict == "good"
    above = fine.with_(load_above=0.3)
    assert above.verdict == "poor" and above.estimate == fine.estimate
    assert "30 % of the loads' rate spectrum lies above the highest retained mode (9.8 Hz)" in (
        above.explain())
    # The estimate is then what the package resolves, not a bound, and the line says so.
    assert above.explain().startswith(
        "poor: estimated error 1.1 % of the peak (recovery/atm of case 'c') from what the "
        "package resolves, but 30 % ")
    assert "the error can be larger; do not use these loads" in above.explain()


def test_a_poor_verdict_on_a_rounded_package_asks_for_double_precision():
    """On a package read at eight digits or in float32 the enriched bases' answers depend on
    the rounding (docs/accuracy.md), so a poor verdict asks for the package in double
    precision first; a good one, or a float64 package, reads as before."""
    rows = (TrustRow(case="c", group="recovery/ifl", spread=0.5, truncation=0.0),)
    exact = Trust(method="auto", coarser_modes=7, rows=rows)
    assert exact.verdict == "poor" and "double precision" not in exact.explain()
    single = exact.with_(unit_roundoff=2.0**-24)
    assert single.explain() == (
        "poor: estimated error up to 50.1 % of the peak (recovery/ifl of case 'c'); do not use "
        "these loads; ask the vendor for the package in double precision (this one holds "
        "float32), more modes, residual flexibility or a re-run CLA; enriched, the basis the "
        "indicator measures from, estimates 0.1 % here (good)")  # the spread is all of it
    assert "8 significant digits" in exact.with_(unit_roundoff=5e-8).explain()
    good = single.with_(rows=(rows[0].with_(spread=0.001),))
    assert good.verdict == "good" and "double precision" not in good.explain()


def test_a_poor_verdict_asks_the_vendor_only_for_what_the_package_lacks():
    rows = (TrustRow(case="c", group="recovery/atm", spread=0.0, truncation=0.5),)
    poor = Trust(method="auto", coarser_modes=7, rows=rows)
    asked = {residual: poor.with_(residual=residual).explain().split("ask the vendor for ")[1]
             for residual in ("none", "unforced", "forced")}
    assert asked == {"none": "more modes, residual flexibility or a re-run CLA",
                     "unforced": "more modes, the loads' residual forces or a re-run CLA",
                     "forced": "more modes or a re-run CLA"}


def test_a_method_far_from_the_companion_is_told_what_the_companion_estimates(beams):
    """Most of conversion's estimate on the beam at 5 + 8 modes is its spread from the
    companion (enriched-residual), whose own estimate is the indicator's resolution: the poor
    verdict says so. The companion's own verdict, auto's (whose basis is exact here too), and
    a row set whose companion is no better, add nothing."""
    complete, changed, _ = beams
    package = truncated(complete, 13, residual=True)
    conversion = assess(package, changed, reanalyze(package, changed, method="conversion"))
    companion = assess(package, changed,
                       reanalyze(package, changed, method="enriched-residual"))
    auto = assess(package, changed, reanalyze(package, changed, method="auto"))
    assert conversion.verdict == "poor" and companion.verdict == auto.verdict == "good"
    assert conversion.residual == "forced" and conversion.companion == "enriched-residual"
    assert conversion.companion_estimate == pytest.approx(companion.estimate, rel=1e-6)
    assert auto.estimate >= companion.estimate
    assert conversion.explain().endswith(
        "ask the vendor for more modes or a re-run CLA; enriched-residual, the basis the "
        f"indicator measures from, estimates {100 * companion.estimate:.3g} % here (good)")
    assert "measures from" not in companion.explain()
    assert "measures from" not in auto.explain()
    rows = (TrustRow(case="c", group="recovery/atm", spread=0.1, truncation=0.3),)
    assert "measures from" not in Trust(method="conversion", coarser_modes=7,
                                        rows=rows).explain()


def test_the_load_spectrum_is_the_rate_s_and_a_held_load_leaks_none_of_its_end(beams):
    """A thrust ramped up over ``m`` steps and held: its rate is a pulse of ``m`` steps, whose
    discrete spectrum is the Dirichlet kernel ``|sin(pi j m / N) / sin(pi j / N)| / tau``
    (``N`` rate samples), the same share above the highest mode however long the thrust is
    held. A smooth rise held to the record's end has next to nothing up there (under 1 % of
    its rate), where the amplitude spectrum of the load itself puts 15 % or more: the jump
    of the periodic record at its end, which the structure never sees (docs/accuracy.md,
    "The load spectrum of the rate")."""
    from recla.cla.package import ModalLoad
    from recla.reanalysis.convergence import band, load_spectrum, rate_spectrum

    complete, _, _ = beams
    package = truncated(complete, 13)
    rigid = package.frequency_hz == 0
    phi = package.phi_outputs[0]
    f_max = float(package.frequency_hz.max())
    m, tau = 50, 50 * DT

    def applied(g: np.ndarray):
        time = np.arange(g.size) * DT
        load = ModalLoad(time=time, modal_force=phi[:, None] * g,
                         static_force=np.zeros((0, time.size)))
        return package.with_(loads={"thrust": load})

    shares = []
    for n in (2000, 8000):
        thrust = applied(np.clip(np.arange(n + 1) / m, 0.0, 1.0))
        hz, spectrum = rate_spectrum(thrust)["thrust"]
        j = np.arange(hz.size)
        with np.errstate(invalid="ignore", divide="ignore"):
            dirichlet = np.abs(np.sin(np.pi * j * m / n) / np.sin(np.pi * j / n)) / tau
        dirichlet[0] = m / tau
        np.testing.assert_allclose(hz, j / (n * DT), rtol=1e-12)
        np.testing.assert_allclose(spectrum, np.abs(phi[rigid]).sum() * dirichlet,
                                   rtol=1e-8, atol=1e-9 * spectrum.max())
        shares.append(load_above(thrust))
    assert shares[1] == pytest.approx(shares[0], rel=0.02)

    time = np.arange(4001) * DT
    rise = np.where(time < 0.5, (1 - np.cos(np.pi * time / 0.5)) / 2, 1.0)
    assert load_above(applied(rise)) < 0.01
    assert band(load_spectrum(applied(rise))["thrust"], f_max) > 0.15


def test_the_extrapolation_of_a_smooth_load_does_not_grow_with_its_sampling(beams):
    """A smooth rise held to the record's end, sampled at 1 ms, 0.1 ms and 20 us: the same
    force, whose rate holds under 1 % of its spectrum above the beam's 63.5 Hz at every
    sampling, so the extrapolation carries nothing on. On the load's own amplitude spectrum
    (the indicator's until 2026-12-25) the record's end jump puts 17 %, 29 % and 36 % above
    it, and the finer records would have multiplied the truncation term by 4 and more
    (docs/accuracy.md, "The load spectrum of the rate")."""
    from recla.cla.package import ModalLoad
    from recla.reanalysis.convergence import load_spectrum

    complete, _, _ = beams
    package = truncated(complete, 13, residual=True)
    phi = package.phi_outputs[0]
    for dt in (1e-3, 1e-4, 2e-5):
        time = np.arange(0.0, 2.0 + dt / 2, dt)
        rise = np.where(time < 0.5, (1 - np.cos(np.pi * time / 0.5)) / 2, 1.0)
        load = ModalLoad(time=time, modal_force=phi[:, None] * rise,
                         static_force=np.zeros((0, time.size)))
        held = package.with_(loads={"thrust": load})
        assert load_above(held) < 0.01
        assert extrapolation(held) == {}
    assert min(extrapolation(held, spectrum=load_spectrum).values()) > 4.0


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), offset=st.floats(-1e3, 1e3),
       scale=st.floats(1e-3, 1e3) | st.floats(-1e3, -1e-3))
def test_a_preload_or_a_scale_leaves_the_extrapolation_as_it_is(beams, seed, offset, scale):
    """The shares are those of the load's rate: a constant added to the load (a static
    preload, which rings no mode) or a factor on it changes none of them, so every factor
    ``rho`` stays as it is, to rounding."""
    from recla.cla.package import ModalLoad

    complete, _, _ = beams
    package = truncated(complete, 13, residual=True)
    phi = package.phi_outputs[0]
    time = np.arange(2001) * DT
    g = np.cumsum(np.random.default_rng(seed).standard_normal(time.size))

    def loaded(force: np.ndarray):
        load = ModalLoad(time=time, modal_force=phi[:, None] * force,
                         static_force=np.zeros((0, time.size)))
        return package.with_(loads={"c": load})

    rho = extrapolation(loaded(g))
    moved = extrapolation(loaded(scale * g + offset))
    assert moved.keys() == rho.keys()
    for key, value in rho.items():
        assert moved[key] == pytest.approx(value, rel=1e-9)


def test_the_octave_tail_of_a_slow_load_is_a_third_of_the_top_octave(beams):
    """Under a load far below the top octave's modes each octave up adds a quarter of the one
    before, statically: 1/4 + 1/16 + ... = 1/3 of the top octave's static part."""
    from recla.cla.package import ModalLoad
    from recla.reanalysis.convergence import octave_tail

    complete, _, _ = beams
    package = truncated(complete, 13)
    time = np.arange(4001) * 1e-3
    g = (1 - np.cos(2 * np.pi * 0.25 * time)) / 2  # 0.25 Hz, starting from rest and flat
    load = ModalLoad(time=time, modal_force=package.phi_outputs[0][:, None] * g,
                     static_force=np.zeros((0, time.size)))
    slow = package.with_(loads={"slow": load})
    f, omega = slow.frequency_hz, slow.omega
    top = (f > f.max() / 2) & (f > 0)
    el = f > 0
    phi = package.phi_outputs
    static = phi[:, top] @ (phi[0, top] / omega[top] ** 2)[:, None] * g
    whole = phi[:, el] @ (phi[0, el] / omega[el] ** 2)[:, None] * g
    rigid = phi[:, ~el] @ phi[0, ~el][:, None] * g  # accelerates the whole beam
    assert np.abs(rigid).max() > 0
    tail = octave_tail(slow)[("slow", "outputs/d")]
    peak = float(np.abs(
        phi @ solve_modal(omega, slow.zeta, load.modal_force, load.dt).d).max())
    np.testing.assert_allclose(tail, np.abs(static).max() / 3 / peak, rtol=0.02)
    assert np.abs(whole).max() > np.abs(static).max()


def test_the_truncation_term_is_carried_on_by_the_load_above_the_modes(beams):
    """docs/accuracy.md: with more than LOAD_ABOVE_POOR of the load above the highest mode,
    every group's truncation term is carried on by the load above over the load of the band
    it measured, weighted for the component's recoveries by their base-drive
    transmissibility; with less, only a recovery on the boundary accelerations (``"ad"``) is, by
    the next band's load. The shares are the rate's: tones on exact FFT bins of the rate (4000
    steps of 1 ms), 40 Hz in the band (20.7, 63.5] Hz, 100 Hz above it and in the next band
    (63.5, 195] Hz. The rate of the straight lines between samples of ``cos(2 pi f t)`` is a
    tone of amplitude ``2 sin(pi f dt) / dt``, so the load above over the band's is
    ``a sin(100 pi dt) / sin(40 pi dt)`` for a 100 Hz tone ``a`` times the 40 Hz one's."""
    from recla.cla.package import ModalLoad
    from recla.reanalysis.verdict import LOAD_ABOVE_POOR

    complete, _, _ = beams
    package = truncated(complete, 13)
    time = np.arange(4001) * 1e-3
    assert package.frequency_hz[coarser_truncation(package) - 1] < 40 < package.frequency_hz.max()
    ratio = np.sin(100 * np.pi * 1e-3) / np.sin(40 * np.pi * 1e-3)  # 2.48

    def loaded(above: float):
        g = np.cos(2 * np.pi * 40 * time) + above * np.cos(2 * np.pi * 100 * time)
        load = ModalLoad(time=time, modal_force=package.phi_outputs[0][:, None] * g,
                         static_force=np.zeros((0, time.size)))
        return package.with_(loads={"c": load})

    rho = extrapolation(loaded(0.5))
    assert 0.5 * ratio / (1 + 0.5 * ratio) > LOAD_ABOVE_POOR
    assert {"recovery/dtm", "recovery/atm", "outputs/a"} <= {g for _, g in rho}
    coordinates = [value for (_, group), value in rho.items() if not group.startswith("recovery")]
    np.testing.assert_allclose(coordinates, 0.5 * ratio, rtol=1e-9)
    # The component's recoveries see the two tones through its base-drive transmissibility.
    component = package.component
    for name in ("dtm", "atm"):
        W = base_drive_transmissibility(component, component.recovery[name], np.array([40, 100.]))
        assert rho[("c", f"recovery/{name}")] == pytest.approx(0.5 * ratio * W[1] / W[0],
                                                               rel=1e-9)
    # dtm and atm read the same tip DOFs: a displacement is -1 / w^2 of the acceleration
    np.testing.assert_array_equal(component.recovery["dtm"].matrix,
                                  component.recovery["atm"].matrix)
    assert rho[("c", "recovery/dtm")] == pytest.approx(
        rho[("c", "recovery/atm")] * (40 / 100) ** 2, rel=1e-9)
    flat = extrapolation(loaded(0.5), weighted=False)  # every group the flat ratio
    np.testing.assert_allclose(list(flat.values()), 0.5 * ratio, rtol=1e-9)
    assert flat.keys() == rho.keys()
    assert not any(r.on == "ad" for r in package.component.recovery.values())
    assert 0.1 * ratio / (1 + 0.1 * ratio) < LOAD_ABOVE_POOR
    assert extrapolation(loaded(0.1)) == {}
    # The boundary forces read the boundary motion itself: with less than LOAD_ABOVE_POOR
    # above, the next band moves them as the band did, whatever load it holds.
    with_forces = component.with_(recovery={**component.recovery,
                                            "ifl": boundary_force_recovery(component)})
    package = package.with_(component=with_forces)
    assert extrapolation(loaded(0.1)) == {("c", "recovery/ifl"): 1.0}
    assert extrapolation(loaded(0.5))[("c", "recovery/ifl")] == pytest.approx(0.5 * ratio,
                                                                            rel=1e-9)
    rows = (TrustRow(case="c", group="recovery/atm", spread=0.0, truncation=0.1,
                     extrapolation=0.05, tail=0.01),)
    assert Trust(method="auto", coarser_modes=9, rows=rows).estimate == pytest.approx(
        0.16 + RESOLUTION)


def test_a_step_from_rest_rings_every_octave_of_the_tail_as_hard_as_the_top_one(beams):
    """docs/accuracy.md (issue 13): under a step applied from rest each undamped moved-up mode
    starts with its modal force as its acceleration, whatever its frequency, so every octave
    up to the Nyquist frequency adds the top octave's ``max |phi F|`` at t = 0: the tail is
    the number of octaves times it. The load's spectrum cannot stop it (a step holds the same
    content in every octave), and each moved-up mode is already integrated under the load."""
    from recla.cla.package import ModalLoad

    complete, _, _ = beams
    package = truncated(complete, 13)  # to 63.5 Hz; octaves from 63.5, 127 and 254 Hz
    time = np.arange(4000) * DT
    load = ModalLoad(time=time, modal_force=package.phi_outputs[0][:, None] * np.ones(time.size),
                     static_force=np.zeros((0, time.size)))
    step = package.with_(loads={"step": load})
    f = step.frequency_hz
    top = (f > f.max() / 2) & (f > 0)
    assert np.all(step.zeta[top] == 0)
    phi = step.phi_outputs
    peak = np.abs(phi @ solve_modal(step.omega, step.zeta, load.modal_force, DT,
                                    rigid=step.omega == 0).a).max()
    at_start = np.abs(phi[:, top] @ load.modal_force[top][:, 0]).max()
    np.testing.assert_allclose(octave_tail(step)[("step", "outputs/a")], 3 * at_start / peak,
                               rtol=1e-9)


def test_the_band_contribution_is_what_the_coarser_cut_leaves_out(beams):
    """The modal equations are uncoupled: what the modes above ``n`` add by themselves is the
    package's own response less that of the package truncated to ``n`` modes."""
    complete, _, _ = beams
    package = truncated(complete, 13)
    n = coarser_truncation(package)
    band = band_contribution(package, n)
    coarse = truncated(package, n)
    for case, load in package.loads.items():
        rigid = package.omega == 0
        whole = solve_modal(package.omega, package.zeta, load.modal_force, load.dt,
                            initial=load.initial, rigid=rigid)
        cut = solve_modal(coarse.omega, coarse.zeta, coarse.loads[case].modal_force, load.dt,
                          initial=load.initial, rigid=rigid[:n])
        atm = package.component.recovery["atm"].terms["a"]
        left = (atm @ package.phi_component @ whole.a - atm @ coarse.phi_component @ cut.a)
        np.testing.assert_allclose(band[(case, "recovery/atm")], np.abs(left).max(), rtol=1e-9)
        left = package.phi_outputs @ whole.d - coarse.phi_outputs @ cut.d
        np.testing.assert_allclose(band[(case, "outputs/d")], np.abs(left).max(), rtol=1e-9)
    assert band_contribution(package, package.omega.size) == {}


def test_the_tail_scale_is_the_largest_share_of_a_verdict_group():
    """min(1, moved / band) per case, the largest over the verdict's groups that have both."""
    moved = {("c", "recovery/atm"): 0.2, ("c", "recovery/dtm"): 0.5, ("c", "outputs/a"): 5.0,
             ("d", "recovery/atm"): 3.0, ("e", "recovery/atm"): np.nan,
             ("f", "recovery/atm"): 1.0}
    band = {("c", "recovery/atm"): 1.0, ("c", "recovery/dtm"): 1.0, ("c", "outputs/a"): 1.0,
            ("d", "recovery/atm"): 1.0, ("e", "recovery/atm"): 1.0, ("f", "recovery/atm"): 0.0}
    assert tail_scale(moved, band) == {"c": 0.5, "d": 1.0}


def test_each_verdict_group_takes_its_own_tail_scale():
    """min(1, moved / band) for each verdict group that has both; the others, and the groups
    the verdict does not read, are left to the case's largest (tail_scale)."""
    moved = {("c", "recovery/atm"): 0.2, ("c", "recovery/dtm"): 0.5, ("c", "outputs/a"): 5.0,
             ("d", "recovery/atm"): 3.0, ("e", "recovery/atm"): np.nan,
             ("f", "recovery/atm"): 1.0}
    band = {("c", "recovery/atm"): 1.0, ("c", "recovery/dtm"): 1.0, ("c", "outputs/a"): 1.0,
            ("d", "recovery/atm"): 1.0, ("e", "recovery/atm"): 1.0, ("f", "recovery/atm"): 0.0}
    assert group_tail_scale(moved, band) == {("c", "recovery/atm"): 0.2,
                                             ("c", "recovery/dtm"): 0.5,
                                             ("d", "recovery/atm"): 1.0}


def test_the_tail_is_scaled_by_what_the_residual_left_of_the_band(beams):
    """docs/accuracy.md (issue 13): with residual flexibility the octave tail is scaled by
    how far the companion moved over the band, against what the band's modes add alone
    (each verdict group by its own share); without it the tail is the octave tail itself."""
    complete, changed, _ = beams
    bare = truncated(complete, 13)
    result = reanalyze(bare, changed, method="conversion")
    tail = octave_tail(bare)
    assert all(row.tail == tail[(row.case, row.group)]
               for row in assess(bare, changed, result).rows)

    package = truncated(complete, 13, residual=True)
    result = reanalyze(package, changed, method="conversion")
    best, coarse = companion_results(package, changed)
    assert coarse is not None
    judged = judged_groups(r.group for r in compare(coarse.responses, best.responses))
    band = band_contribution(package, coarser_truncation(package))
    share, own = {}, {}
    for r in compare(coarse.responses, best.responses, groups=judged):
        y = best.responses[r.case].recovered[r.group.removeprefix("recovery/")]
        own[(r.case, r.group)] = r.max_dev * np.abs(y).max() / band[(r.case, r.group)]
        share[r.case] = max(share.get(r.case, 0.0), own[(r.case, r.group)])
    assert 0 < max(share.values()) < 1  # the residual absorbed part of the band
    trust = assess(package, changed, result)
    for row in trust.rows:  # a verdict group's own share; the case's largest for the others
        expected = own.get((row.case, row.group), share[row.case])
        np.testing.assert_allclose(row.tail, octave_tail(package)[(row.case, row.group)]
                                   * min(1.0, expected), rtol=1e-12)


def test_unforced_companions_scale_every_group_by_the_case_s_largest_share(beams):
    """Each verdict group's own tail share was measured with the residual vectors forced;
    where the package has no residual forces, every group of a case takes the case's
    largest share (docs/accuracy.md, "Each verdict group's own tail scale")."""
    from recla.cla.package import without_residual_forces

    complete, changed, _ = beams
    package = without_residual_forces(truncated(complete, 13, residual=True))
    result = reanalyze(package, changed, method="conversion")
    best, coarse = companion_results(package, changed)
    assert coarse is not None and not best.residual_forced and not coarse.residual_forced
    judged = judged_groups(r.group for r in compare(coarse.responses, best.responses))
    band = band_contribution(package, coarser_truncation(package))
    share: dict[str, float] = {}
    for r in compare(coarse.responses, best.responses, groups=judged):
        y = best.responses[r.case].recovered[r.group.removeprefix("recovery/")]
        value = r.max_dev * np.abs(y).max() / band[(r.case, r.group)]
        share[r.case] = max(share.get(r.case, 0.0), value)
    assert 0 < max(share.values()) < 1
    tail = octave_tail(package)
    for row in assess(package, changed, result).rows:
        np.testing.assert_allclose(row.tail, tail[(row.case, row.group)]
                                   * min(1.0, share[row.case]), rtol=1e-12)
