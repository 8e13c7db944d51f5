"""The accuracy case set on the demonstrations' models (docs/accuracy.md), in its fast parts:
the beam at 5 + 4 and 5 + 8 modes (every change) and the small SC-LV model at 5 + 40."""

from __future__ import annotations

import warnings

import pytest

from recla.cla.package import run_cla, truncated
from recla.demos.accuracy_cases import beam_cases, sclv_cases
from recla.reanalysis.solve import IndefiniteMassWarning, reanalyze
from recla.results.compare import compare
from recla.studies.accuracy import (
    BEST_METHOD,
    SAME_TRUNCATION,
    case_package,
    check,
    own_responses,
    reach,
    run_cases,
)

FIRST = "enriched-residual"  # first order: auto's basis before the second block; the companion
SECOND = "enriched-residual-2"  # what auto runs on these packages (they carry both blocks)


def _run(model):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefiniteMassWarning)  # Eq. 8 on a mass reduction
        return run_cases(model)


@pytest.fixture(scope="module")
def beam_rows():
    return _run(beam_cases(dt=1e-3, n_modes=(9, 13)))


@pytest.fixture(scope="module")
def sclv_rows():
    cases = sclv_cases("small", n_modes=(45,))
    keep = ("paper", "stiffness", "interface mass")
    return _run(cases.with_(changes={k: cases.changes[k] for k in keep}))


def test_own_responses_are_the_truncated_cla():
    model = beam_cases(dt=1e-3)
    package = truncated(run_cla(model.main, model.original, residual=True), 9)
    cla = run_cla(model.main, model.original, n_modes=9)
    assert max(r.max_dev for r in compare(own_responses(package), cla.responses)) < 1e-10


def test_beam_first_order_basis_is_exact_where_it_spans_the_beam(beam_rows):
    """At 5 + 4 and 5 + 8 modes the package's modes, the enrichment and the residual vectors
    span the whole changed beam (24 Ritz modes and 2 static ones), and the loads' residual
    forces give each basis vector its exact generalised force: auto is the re-run to 1e-5 of
    the floor in every row. (Without the residual forces its tip acceleration at 5 + 4 after
    the paper's change was 1.75 times the floor: docs/accuracy.md.)"""
    for r in beam_rows:
        assert r.error[FIRST] < 1e-5 * r.floor
    assert check(beam_rows, FIRST).above_floor == []


def test_beam_trust_is_never_optimistic(beam_rows):
    checks = check(beam_rows, FIRST)
    assert checks.judged == len(beam_rows) * len(beam_rows[0].error)
    assert checks.optimistic == []
    assert checks.optimistic_verdicts == []


def test_sclv_first_order_basis_is_no_worse_than_either_cla_but_in_one_row(sclv_rows):
    """At 5 + 40 the LV's modes above 45 Hz limit every method: auto stays at or below the
    worse of the original CLA's error and the changed system's own 45-mode CLA, but for the
    spacecraft accelerations at ignition after the paper's change, 1.04 times the floor (the
    enrichment's directions below 1e-8 are left out before the residual vectors:
    recla.tolerances.ENRICH_BEFORE_RESIDUAL_RTOL; with them it was within). Auto is above
    the floor itself in that row and in the engine-cutoff displacements of the same change,
    by at most 6 % (with those directions, in one row or none)."""
    worse = [r for r in sclv_rows if r.error[FIRST] > max(r.floor, r.same_truncation)]
    assert [(r.change, r.load_case, r.group) for r in worse] == [
        ("paper", "ignition", "recovery/atm")]
    assert worse[0].error[FIRST] < 1.05 * worse[0].floor
    above = [r for r in sclv_rows if r.error[FIRST] > r.floor]  # 2 of 12, by at most 6 %
    assert {(r.change, r.load_case, r.group) for r in above} == {
        ("paper", "ignition", "recovery/atm"), ("paper", "meco", "recovery/dtm")}
    assert all(r.error[FIRST] < 1.06 * r.floor for r in above)


def test_beam_second_order_basis_is_exact_too(beam_rows):
    """At 5 + 4 and 5 + 8 the second block adds nothing the span lacked: enriched-residual-2
    is the re-run to 1e-5 of the floor as well (at most 6.2e-6 of it, measured)."""
    for r in beam_rows:
        assert r.error[SECOND] < 1e-5 * r.floor


def test_sclv_second_order_basis_is_no_worse_than_either_cla(sclv_rows):
    """At 5 + 40 enriched-residual-2 is at or below the worse of the floor and the changed
    system's own 45-mode CLA in every row (the first-order basis is not, at ignition after
    the paper's change), and above the floor only where the floor is the engine-cutoff
    displacements', 1.1e-6 of the peak: after the paper's change 1.6 times it, where the
    45-mode re-run errs 11 times it (measured; the stiffness change's row sits at 0.95 of the
    same floor, and which of the two rows lies above it is the machine's rounding)."""
    assert [r for r in sclv_rows if r.error[SECOND] > max(r.floor, r.same_truncation)] == []
    above = check(sclv_rows, SECOND).above_floor
    assert 1 <= len(above) <= 2
    for r in above:
        assert (r.load_case, r.group) == ("meco", "recovery/dtm")
        assert r.floor < 2e-6 and r.error[SECOND] < 2 * r.floor


def test_sclv_trust_is_never_optimistic_at_forty_elastic_modes(sclv_rows):
    checks = check(sclv_rows, FIRST)
    assert checks.optimistic == []
    assert checks.optimistic_verdicts == []


def test_the_best_method_per_row_bounds_every_choice(sclv_rows):
    """The reach counts agree with the criteria's own for auto; the best method per row
    (chosen knowing the re-run) leaves no more rows above the floor, or half of it, than any
    one method; and each row it leaves above has every method above."""
    counts = reach(sclv_rows)
    checks = check(sclv_rows, FIRST)
    assert counts.rows == checks.rows == len(sclv_rows)
    assert counts.above_floor[FIRST] == len(checks.above_floor)
    assert counts.above_half_floor[FIRST] == len(checks.above_half_floor)
    methods = set(sclv_rows[0].error)
    assert set(counts.above_floor) == methods | {SAME_TRUNCATION, BEST_METHOD}
    for m in methods:
        assert counts.above_floor[BEST_METHOD] <= counts.above_floor[m]
        assert counts.above_half_floor[BEST_METHOD] <= counts.above_half_floor[m]
    for answer, above in counts.above_floor.items():
        assert above <= counts.above_half_floor[answer]
    unreachable = [r for r in sclv_rows if all(e > r.floor for e in r.error.values())]
    assert counts.above_floor[BEST_METHOD] == len(unreachable)
    same = sum(r.same_truncation > r.floor for r in sclv_rows)
    assert counts.above_floor[SAME_TRUNCATION] == same


def test_vendor_built_packages_give_the_summed_packages_answers(beam_rows):
    """The vendor's own truncated runs (their residual vectors from the main structure's
    flexibility) and the all-mode CLA cut to 9 and 13 modes are the same packages to rounding.
    The floor agrees to 1e-9; every method's error and trust estimate to 1e-4 (Eq. 8's
    residual coordinates carry only the change's mass and move most, 1e-5 on the mass change)
    or 1e-5 of the peak, 1 % of the indicator's resolution (the enriched bases' errors are
    rounding there, up to 2e-6 of the peak). And auto is exact on both: below 1e-4 of the
    floor (1.1e-5 at most, at 5 + 4). Until the vendor
    kept its residual flexibility's directions below 1e-9 of the whole flexibility, the 5 + 4
    package lost a pair of them, and auto erred 33 times the floor on it (docs/accuracy.md,
    "Vendor-built packages")."""
    model = beam_cases(dt=1e-3, n_modes=(9, 13))
    vendor = _run(model.with_(packages="vendor"))
    summed = beam_rows
    assert [(r.change, r.load_case, r.group) for r in vendor] == [
        (r.change, r.load_case, r.group) for r in summed]
    for v, s in zip(vendor, summed, strict=True):
        assert v.floor == pytest.approx(s.floor, rel=1e-9)
        for method, error in s.error.items():
            assert v.error[method] == pytest.approx(error, rel=1e-4, abs=1e-5)
            assert v.estimate[method] == pytest.approx(s.estimate[method], rel=1e-4, abs=1e-5)
        assert v.error[FIRST] < 1e-4 * v.floor


def test_a_package_source_is_named():
    with pytest.raises(Exception, match=r"packages.*choose from summed, vendor"):
        beam_cases().with_(packages="nastran")


def test_the_extrapolation_spectrum_is_named():
    assert beam_cases().with_(extrapolation_spectrum="amplitude").extrapolation_spectrum == (
        "amplitude")
    with pytest.raises(Exception, match=r"extrapolation_spectrum.*choose from rate, amplitude"):
        beam_cases().with_(extrapolation_spectrum="energy")


def test_a_package_precision_is_a_number_of_digits_or_float32():
    assert beam_cases().with_(digits="float32").digits == "float32"
    for bad in (0, 18, "float16"):
        with pytest.raises(Exception, match=r"digits.*1 to 17 significant digits, or float32"):
            beam_cases().with_(digits=bad)


def test_unforced_packages_drop_only_the_residual_forces():
    """``residual_forces=False`` hands the methods the same package without ``X^T F``: the
    modal forces and the residual flexibility stay, and ``auto`` then runs unforced."""
    model = beam_cases(dt=1e-3, n_modes=(9,))
    full = run_cla(model.main, model.original, residual=True)
    forced = case_package(model, full, 9)
    unforced = case_package(model.with_(residual_forces=False), full, 9)
    assert forced.has_residual_forces and not unforced.has_residual_forces
    assert unforced.residual is not None
    for case, load in forced.loads.items():
        assert (unforced.loads[case].modal_force == load.modal_force).all()
    changed = next(iter(model.changes.values()))
    assert reanalyze(forced, changed, method="auto").residual_forced
    assert not reanalyze(unforced, changed, method="auto").residual_forced
