"""The real model of the accuracy case set (pyyeti's outboard on its inboard, TOES liftoff), as
recla's Nastran import reads it (:func:`recla.demos.accuracy_cases.real_cases`).

Checked against Nastran's own numbers first (coupled eigenvalues, pyyeti's cbcheck), then that
no answer depends on how the interface mass is split between the main structure and the
component (the import leaves the main's mass slightly indefinite), then the accuracy criteria
of docs/accuracy.md at 6 + 15 modes for the stiffness change.
"""

from __future__ import annotations

import io
import warnings

import numpy as np
import pytest
import scipy.linalg as la

pytest.importorskip("pyyeti")

from recla.checks import IndefinitePartWarning
from recla.cla.coupling import couple
from recla.cla.package import run_cla, truncated
from recla.cla.rigid_shapes import rigid_shapes
from recla.cms.interface import with_interface_refreshed
from recla.demos import nastran
from recla.demos.accuracy_cases import TOES_CASES, real_cases
from recla.nastran.system import read_nas2cam
from recla.reanalysis import methods, orthogonal
from recla.reanalysis.methods import METHODS
from recla.reanalysis.solve import reanalyze
from recla.reanalysis.trust import coarser_truncation
from recla.results.compare import compare
from recla.studies import changes
from recla.studies.accuracy import check, own_responses, run_cases
from recla.studies.precision import rounded_package
from recla.tolerances import RESIDUAL_RTOL

TOES_DOFS = [[8, 1], [8, 2], [24, 1], [24, 3]]
"""pyyeti's CLA tutorial's liftoff forces: grids 8 and 24 of the inboard."""


@pytest.fixture(scope="module")
def cases():
    return real_cases()


def test_the_cases_are_the_imported_model_under_the_seven_toes_cases(cases):
    main = cases.main
    assert sorted(main.loads) == [f"toes_{k + 1}" for k in TOES_CASES]
    for load in main.loads.values():
        np.testing.assert_array_equal(main.dof_ids[load.dofs], TOES_DOFS)
    assert main.units == cases.original.units == "kg-mm-s"
    assert sorted(cases.original.recovery) == ["atm", "dtm", "ifl", "ifl_net", "ltm"]
    assert la.eigvalsh(main.M)[0] < 0  # the main's mass alone, as imported: indefinite


@pytest.mark.filterwarnings("ignore::recla.checks.IndefinitePartWarning")  # the real main
def test_coupled_modes_are_nastrans(cases):
    """The 51 elastic roots below 150 Hz of the assembled system against nas2cam's lambda."""
    nas = read_nas2cam(nastran.data_folder() / "nas2cam")
    system = couple(cases.original, cases.main)
    lam = la.eigvalsh(system.K, system.M)
    np.testing.assert_allclose(lam[6:57], nas["lambda"][0][6:57], rtol=1e-8)
    assert np.all(np.abs(lam[:6]) < (2 * np.pi * 1e-3) ** 2)  # six rigid-body modes


def test_mode_3_carries_84_percent_of_the_rx_mass(cases):
    """pyyeti's cbcheck gives mode 3 83.77 % of the R1 mass about (600, 150, 150); the largest
    fraction over all rigid-body directions is at least that."""
    from pyyeti import cb
    from pyyeti.nastran import asm2uset, op4

    data = nastran.data_folder()
    mats = op4.read(str(data / "outboard.op4"))
    uset, _, bset = asm2uset(str(data / "outboard.asm"))
    b = np.flatnonzero(bset)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = cb.cbcheck(io.StringIO(), mats["mxx"], mats["kxx"], b, b[:6], uset=uset,
                         uref=list(nastran.REFERENCE))
    r1 = float(out.effmass_percent.iloc[2, 3]) / 100
    fraction = changes.effective_mass_fractions(cases.original)[2]
    assert changes.dominant_mode(cases.original) == 2
    np.testing.assert_allclose(r1, 0.8377, atol=5e-5)
    assert r1 <= fraction < r1 + 0.01


def test_interface_mass_is_a_tenth_of_the_outboard_on_its_four_grids(cases):
    original, changed = cases.original, cases.changes["interface mass"]
    mass = changes.rigid_mass(original)
    assert mass == pytest.approx(1.590384, rel=1e-6)  # cbcheck's, docs/nastran.md
    grids = changes.grid_translations(original)
    assert grids.shape == (4, 3)
    np.testing.assert_array_equal(np.unique(original.geometry.ids[grids.ravel(), 0]),
                                  [3, 11, 19, 27])
    added = np.diag(changed.M - original.M)[original.n_modes:]
    np.testing.assert_allclose(added[grids.ravel()], 0.1 * mass / 4, rtol=1e-12)
    assert added.sum() == pytest.approx(3 * 0.1 * mass, rel=1e-12)  # T1-T3 of each grid


def _split(cases):
    """The same coupled system with the main's negative mass direction at the boundary moved
    onto the component: ``M_m + D`` is semidefinite, ``M_bb - D`` keeps 99.9 % of the mass."""
    main, original = cases.main, cases.original
    lam, U = la.eigh(main.M)
    v = U[main.boundary, 0] / np.linalg.norm(U[main.boundary, 0])
    D = 1.5 * -lam[0] * np.outer(v, v)
    M_main = main.M.copy()
    M_main[np.ix_(main.boundary, main.boundary)] += D
    M_c = original.M.copy()
    M_c[original.n_modes:, original.n_modes:] -= D
    # the component's boundary forces follow its own M (the groups compared below do not use them)
    return main.with_(M=M_main), with_interface_refreshed(original.with_(M=M_c))


@pytest.mark.parametrize("n_modes", [21, 57])
def test_no_answer_depends_on_how_the_interface_mass_is_split(cases, n_modes):
    """Every method gives the same spacecraft response whichever part holds the interface
    mass the main structure lacks, since the coupled system is the same: to a tenth of the
    floor, or better (the enriched bases amplify the two CLAs' roundoff, 7e-9, to up to 4e-6
    of the element forces' peak, a 4000th of their floor). Clipping the main's mass seen
    through the enriched basis to semidefinite, as it once was, moved enriched-residual's
    displacements at 57 modes by 60 times their floor."""
    main, original = cases.main, cases.original
    toes_1 = {"toes_1": main.loads["toes_1"]}
    main = main.with_(loads=toes_1)
    moved_main, moved = _split(cases)
    moved_main = moved_main.with_(loads=toes_1)
    assert la.eigvalsh(moved_main.M)[0] > -1e-12 * la.eigvalsh(moved_main.M)[-1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        full = run_cla(main, original, residual=True)
        package = truncated(full, n_modes, residual=True)
        other = truncated(run_cla(moved_main, moved, residual=True), n_modes, residual=True)
    floor = {r.group: r.max_dev for r in compare(own_responses(package), full.responses)}
    changed, changed_moved = changes.stiffer(original, 1.3), changes.stiffer(moved, 1.3)
    for method in METHODS:
        a = reanalyze(package, changed, method=method).responses
        b = reanalyze(other, changed_moved, method=method).responses
        for row in compare(a, b):
            if row.group in ("recovery/dtm", "recovery/atm", "recovery/ltm"):
                assert row.max_dev < floor[row.group] / 10, (method, row)


@pytest.fixture(scope="module")
def rows(cases):
    only = cases.with_(changes={"stiffness": cases.changes["stiffness"]}, n_modes=(21,))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        return run_cases(only)


def test_auto_is_within_half_the_floor_on_element_forces(rows):
    ltm = [r for r in rows if r.group == "recovery/ltm"]
    assert len(ltm) == len(TOES_CASES)
    for r in ltm:
        assert r.error["enriched-residual"] <= r.floor / 2
        assert r.error["enriched"] <= r.floor / 2
        # the paper's methods sit on the floor: the original CLA's own truncation error
        assert 0.9 * r.floor < r.error["projection"] < 1.2 * r.floor


def test_auto_is_never_above_the_floor_but_on_the_net_interface_loads(rows):
    """auto is below the floor in every group but ``ifl_net``, whose floor is the net loads'
    4e-5 (they are the outboard's rigid-body inertia): there it errs up to 5 times that, the
    piecewise-linear loads' kinks ringing modes far above their 250 Hz Nyquist frequency
    differently in the re-run and in the reduced model (tests/studies/test_resample.py)."""
    for r in rows:
        if r.group == "recovery/ifl_net":
            assert r.error["enriched-residual"] < 1e-3  # the trust indicator's resolution
        else:
            assert r.error["enriched-residual"] <= r.floor, r


def test_trust_is_never_below_the_true_error_and_within_three_times(rows):
    checks = check(rows)
    assert checks.optimistic == []
    assert checks.beyond_three == []
    assert checks.optimistic_verdicts == []


def test_a_vendors_own_package_keeps_its_residual_vectors_when_cut_for_the_companion(cases):
    """The trust indicator cuts the package to about half its elastic modes. A vendor's own
    16-mode package (its residual flexibility and mass from the inertia-relief flexibility,
    not from the all-mode sums) cut to 11 modes lost every residual vector while enrichment
    directions down to 1e-10 stayed in front of them, and the companion erred 35 % on the
    boundary forces (recla.tolerances.ENRICH_BEFORE_RESIDUAL_RTOL). With the cut at 1e-8 it
    keeps them and is as good as the 16-mode answer."""
    from recla.reanalysis.methods import package_basis
    from recla.studies.accuracy import judged_deviations

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        package = run_cla(cases.main, cases.original, n_modes=16, residual=True)
        changed = cases.changes["stiffness"]
        rerun = run_cla(cases.main, changed)
    coarse = truncated(package, 11, static=True, residual=True)
    kept, offered = package_basis(coarse, "enriched-residual").residual_vectors
    assert 0 < kept < offered
    for pkg in (package, coarse):
        errors = judged_deviations(reanalyze(pkg, changed, method="auto").responses,
                                   rerun.responses)
        assert max(v for (_, g), v in errors.items() if g == "recovery/ifl") < 0.01
        assert max(v for (_, g), v in errors.items() if g == "recovery/ltm") < 1e-4


def test_a_package_without_the_residual_forces_keeps_the_enrichment_it_had(cases):
    """A package whose loads carry no residual forces (an older file, or a vendor who gives
    the residual flexibility alone) leaves its residual vectors unforced. Its enrichment
    block keeps directions down to ENRICH_RTOL: cut at ENRICH_BEFORE_RESIDUAL_RTOL, as for a
    forced package, auto's boundary forces at 6 + 51 modes went from 0.33 to 0.57 of the
    floor, and the trust estimate fell to 0.65 of the true error. Measured here: at most half
    the floor, and every judged estimate at or above its true error."""
    from recla.cla.package import without_residual_forces
    from recla.reanalysis.trust import assess

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        full = run_cla(cases.main, cases.original, residual=True)
        changed = cases.changes["stiffness"]
        rerun = run_cla(cases.main, changed)
    package = without_residual_forces(truncated(full, 57, residual=True))
    assert not package.has_residual_forces
    floor = {(r.case, r.group): r.max_dev for r in compare(own_responses(package),
                                                            full.responses)}
    result = reanalyze(package, changed, method="auto")
    assert not result.residual_forced
    true = {(r.case, r.group): r.max_dev for r in compare(result.responses, rerun.responses)}
    for key, value in true.items():
        if key[1] == "recovery/ifl":
            assert value <= floor[key] / 2, key
    trust = assess(package, changed, result, rows="judged")
    assert trust.rows
    for row in trust.rows:
        assert row.estimate >= true[(row.case, row.group)], row


@pytest.mark.parametrize("n_modes", [16, 21, 30])
def test_the_vendors_residual_vectors_are_the_dropped_modes_direction_by_direction(
    cases, n_modes
):
    """The vendor's residual vectors (one static solve) against the sum over the dropped
    modes of the dense eigensolution, in each direction of ``G`` a reanalysis takes (above
    RESIDUAL_RTOL of the largest). Above 1e-9 of the largest: at the component to 3e-4 of its
    own size (1.3e-4 at 16 modes, 1.5e-5 at 21, 2.3e-6 at 30), at the outputs to 1e-5
    (6.7e-6). Below it: to 2e-2 at the component (8.8e-3, the weakest direction at 16 modes)
    and 1e-5 at the outputs. The loads' residual forces as the basis takes them: to 1e-7
    (3.5e-8). Formed as ``G_e E - sum_retained phi phi^T E / omega^2``, a difference of terms
    far larger than ``G`` in those directions, they erred by up to 6e-3 (at the component;
    4.5e-5 at the outputs) and 2.3e-7, which cost auto 0.18 % of the boundary forces' peak on
    the README's vendor package (16 modes). With the retained modes projected out of the load
    and the answer (:func:`recla.cla.residual.residual_vectors`), that case errs 7e-6 on
    smooth loads (docs/accuracy.md, "The vendor's residual vectors"). Until 2026-12-24 the
    vendor also cut every direction below 1e-9 of ``G_e`` as noise, which these errors show it
    is not: the beam's package at 5 + 4 modes then lost a pair its enriched basis needed
    (docs/accuracy.md, "Vendor-built packages")."""
    main = cases.main.with_(loads={k: cases.main.loads[k] for k in ("toes_1", "toes_2")})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IndefinitePartWarning)
        vendor = run_cla(main, cases.original, n_modes=n_modes, residual=True)
        summed = truncated(run_cla(main, cases.original, residual=True), n_modes, residual=True)
    assert vendor.residual is not None and summed.residual is not None
    g, U = la.eigh(vendor.residual.flexibility)
    kept = g > RESIDUAL_RTOL * g.max()  # the directions a reanalysis takes
    strong = g > 1e-9 * g.max()
    assert strong.sum() >= 25
    bounds = {"flexibility": (3e-4, 2e-2), "outputs": (1e-5, 1e-5)}
    for name, (strong_bound, weak_bound) in bounds.items():
        a = getattr(vendor.residual, name) @ U[:, kept]
        b = getattr(summed.residual, name) @ U[:, kept]
        err = np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0)
        assert err[strong[kept]].max() < strong_bound, (name, err[strong[kept]].max())
        assert err.max() < weak_bound, (name, err.max())
    # A residual force reaches the basis as V^T (X^T F), V = U / sqrt(g): judge it there
    for directions, bound in ((strong, 1e-7), (kept, 1e-7)):
        V = U[:, directions] / np.sqrt(g[directions])
        for case, load in vendor.loads.items():
            a, b = V.T @ load.residual_force, V.T @ summed.loads[case].residual_force
            err = np.abs(a - b).max() / np.abs(b).max()
            assert err < bound, (case, err)


@pytest.mark.filterwarnings("ignore::recla.checks.IndefinitePartWarning")  # the real main
@pytest.mark.parametrize("digits", [7, "float32"])
def test_rounded_rigid_shapes_are_held_rigid_and_the_forces_follow_the_data(
    cases, monkeypatch, digits
):
    """A 21-mode package rounded to seven digits (or float32): its six rigid-body modes are off
    rigid at the outboard's four interface grids by the rounding (5e-8 of their largest entry;
    1.8e-8), and the boundary stiffness turns that into boundary forces 12 % (1.5 %) of their
    peak away from the exact package's answer (conversion; element forces 0.15 %, 0.016 %).
    Held rigid, they move by 2.8e-4 and 3.5e-6 of the peak (6.7e-5, 8.7e-7), what the
    rounding of the other data leaves (docs/accuracy.md, "Rigid-body shapes held rigid")."""
    full = run_cla(cases.main, cases.original, residual=True)
    exact = truncated(full, 21, residual=True)
    rounded = rounded_package(exact, digits)
    found = rigid_shapes(rounded)
    assert found.n_rigid == 6 and found.held
    assert rigid_shapes(exact).deviation < 1e-9 < found.deviation
    changed = cases.changes["stiffness"]
    reference = reanalyze(exact, changed, method="conversion").responses

    def moved() -> dict[str, float]:
        rows = compare(reanalyze(rounded, changed, method="conversion").responses, reference)
        return {g: max(r.max_dev for r in rows if r.group == f"recovery/{g}")
                for g in ("ifl", "ltm")}

    held = moved()
    monkeypatch.setattr(methods, "with_rigid_shapes", lambda package: package)
    given = moved()
    assert held["ifl"] < 1e-3 and held["ltm"] < 1e-5
    assert given["ifl"] > 50 * held["ifl"] and given["ltm"] > 50 * held["ltm"]


def test_a_float32_packages_coarse_companion_keeps_its_boundary_forces(cases, monkeypatch):
    """The trust indicator's companion cuts a 21-mode float32 package to 13 modes. Its
    enrichment block has directions down to 1.2e-5 (Jacobi-scaled) over a rounding level of
    8e-8: kept, they hand the residual block a rounding level of -5.9e-3, its noise rule keeps
    17 of 39 residual vectors, and auto's boundary forces move 1.2 times their peak from the
    exact package's. A block that others follow is cut at 1e4 times its rounding level
    (:data:`~recla.tolerances.CARRIED_NOISE_FACTOR`): 8.3e-4 (docs/accuracy.md, "Rounding a
    block hands on")."""
    full = run_cla(cases.main, cases.original, residual=True)
    exact = truncated(full, 21, residual=True)
    n_coarse = coarser_truncation(exact)
    assert n_coarse == 13
    changed = cases.changes["stiffness"]
    reference = reanalyze(truncated(exact, n_coarse, residual=True), changed,
                          method="auto").responses
    coarse = truncated(rounded_package(exact, "float32"), n_coarse, residual=True)

    def moved() -> float:
        rows = compare(reanalyze(coarse, changed, method="auto").responses, reference)
        return max(r.max_dev for r in rows if r.group == "recovery/ifl")

    cut = moved()
    monkeypatch.setattr(orthogonal, "CARRIED_NOISE_FACTOR", 1.0)
    assert cut < 1e-2 < 0.5 < moved()
