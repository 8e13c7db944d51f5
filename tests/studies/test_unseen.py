"""Loads a truncated package cannot see (recla.studies.unseen): the same package, the same
reanalysis and trust estimate, a different re-run."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cla.package import run_cla
from recla.demos.accuracy_cases import beam_cases, sclv_cases
from recla.errors import InputError
from recla.reanalysis.solve import reanalyze
from recla.reanalysis.trust import assess
from recla.results.compare import compare
from recla.studies.unseen import seen_basis, unseen_loads, unseen_part, unseen_share

N_MODES = 13  # 5 + 8, the paper's truncation


@pytest.fixture(scope="module")
def model():
    cases = sclv_cases("small", n_modes=(N_MODES,))
    return cases.main, cases.original, cases.changes["stiffness"]


@pytest.fixture(scope="module")
def family(model):
    main, original, _ = model
    return {scale: unseen_loads(main, original, N_MODES, scale) for scale in (0.0, 1.0, 2.0)}


def test_the_unseen_part_is_orthogonal_to_the_retained_modes(model):
    main, original, _ = model
    support, Q = seen_basis(main, original, N_MODES)
    assert np.allclose(Q.T @ Q, np.eye(Q.shape[1]), atol=1e-12)
    assert Q.shape[1] == N_MODES  # no static modes in this model: the retained shapes only
    F = np.random.default_rng(3).standard_normal((support.size, 7))
    unseen = unseen_part(F, Q)
    assert np.abs(Q.T @ unseen).max() < 1e-12 * np.abs(F).max()
    assert np.allclose(unseen_part(unseen, Q), unseen, rtol=0, atol=1e-12)  # a projection
    assert not np.isin(support, main.boundary).any()


def test_scale_one_is_the_case_itself(model, family):
    main, _, _ = model
    for name, case in main.loads.items():
        same = family[1.0].loads[name]
        full = np.zeros((main.n_dofs, case.time.size))
        np.add.at(full, same.dofs, same.force)
        original = np.zeros_like(full)
        np.add.at(original, case.dofs, case.force)
        assert np.array_equal(full, original)


def test_every_member_gives_the_same_package(model, family):
    main, original, _ = model
    reference = run_cla(main, original, n_modes=N_MODES)
    for scale in (0.0, 2.0):
        package = run_cla(family[scale], original, n_modes=N_MODES)
        for name, load in reference.loads.items():
            force = package.loads[name].modal_force
            assert np.abs(force - load.modal_force).max() < 1e-10 * np.abs(load.modal_force).max()
        assert max(r.max_dev for r in compare(package.responses, reference.responses)) < 1e-9


def test_the_same_estimate_but_another_true_error(model, family):
    """The reanalysis and its trust estimate follow the package; the true error follows the
    launch vehicle. On the small SC-LV at 5 + 8 doubling the unseen part raises the true error
    of the spacecraft's accelerations by more than a third in some case (1.44 and 1.97
    times), removing it lowers it by more than 10 % in some case (0.69 times at engine
    cutoff, 1.25 at ignition)."""
    _, original, changed = model
    true, estimate, reruns = {}, {}, {}
    for scale, members_main in family.items():
        package = run_cla(members_main, original, n_modes=N_MODES)
        result = reanalyze(package, changed, method="conversion")
        rerun = reruns[scale] = run_cla(members_main, changed)
        true[scale] = {(r.case, r.group): r.max_dev
                       for r in compare(result.responses, rerun.responses)}
        estimate[scale] = {(r.case, r.group): r.estimate
                           for r in assess(package, changed, result).verdict_rows}
    for key, value in estimate[1.0].items():
        assert estimate[0.0][key] == pytest.approx(value, rel=1e-7)
        assert estimate[2.0][key] == pytest.approx(value, rel=1e-7)
    for case, response in reruns[2.0].responses.items():  # linear in the unseen part
        y = response.recovered["atm"]
        mixed = 2 * reruns[1.0].responses[case].recovered["atm"] - \
            reruns[0.0].responses[case].recovered["atm"]
        assert np.abs(y - mixed).max() < 1e-9 * np.abs(y).max()
    atm = [key for key in estimate[1.0] if key[1] == "recovery/atm"]
    assert max(true[2.0][k] / true[1.0][k] for k in atm) > 1.33
    assert min(true[0.0][k] / true[1.0][k] for k in atm) < 0.9


def test_unseen_share(model):
    main, original, _ = model
    share = unseen_share(main, original, N_MODES)
    assert set(share) == set(main.loads)
    assert all(0.0 < s < 1.0 for s in share.values())


def test_bad_options(model):
    main, original, _ = model
    with pytest.raises(InputError, match="scale"):
        unseen_loads(main, original, N_MODES, float("nan"))
    with pytest.raises(InputError, match="cluster"):
        seen_basis(main, original, 3)  # inside the rigid-body modes
    with pytest.raises(InputError, match="n_modes"):
        seen_basis(main, original, 0)


def test_a_package_with_static_modes_sees_their_forces_too():
    """The beam's main structure has massless rotations (10 static modes): a package that
    keeps them holds their forces (none under the beam's lateral load), so its unseen part
    must leave those alone too; one made for a package without them loads the rotations."""
    model = beam_cases(dt=1e-3)
    main, original = model.main, model.original
    assert seen_basis(main, original, 9)[1].shape[1] == 9
    assert seen_basis(main, original, 9, static=True)[1].shape[1] > 9
    reference = run_cla(main, original, n_modes=9, static=True).loads["lateral"]
    for static, same in ((True, True), (False, False)):
        package = run_cla(unseen_loads(main, original, 9, 2.0, static=static), original,
                          n_modes=9, static=True)
        load = package.loads["lateral"]
        peak = np.abs(reference.modal_force).max()
        assert np.abs(load.modal_force - reference.modal_force).max() < 1e-10 * peak
        drift = np.abs(load.static_force - reference.static_force).max()
        assert drift < 1e-10 * peak if same else drift > 1e-3 * peak
