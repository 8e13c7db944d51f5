"""Reanalysis: every method with every mode kept equals the re-run CLA; the paper's Eq. 32;
projected damping against a direct physical integration; input errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import consistent_beam_matrices

from recla.cla.coupling import MainStructure, couple, loaded_rows
from recla.cla.package import run_cla, truncated, without_residual_forces
from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
from recla.dynamics.integrate import solve_coupled
from recla.dynamics.modal import normal_modes
from recla.errors import InputError, NumericalError
from recla.reanalysis.methods import (
    METHODS,
    conversion,
    conversion_scale,
    enriched_subset,
    package_basis,
)
from recla.reanalysis.solve import nearest_damping, reanalyze
from recla.results.compare import compare

DT = 1e-3
BOUNDARY = np.arange(20, 25)


def _lumped(stiffness: float, mass: float = 1.0):
    M, K = beam.beam_matrices()
    fe = beam.component_fe()
    return craig_bampton(mass * M, stiffness * K, BOUNDARY, outputs=fe.outputs)


def _consistent(stiffness: float, mass: float = 1.0, zeta: float = 0.0):
    M, K = consistent_beam_matrices(stiffness, mass)
    return craig_bampton(M, K, BOUNDARY, outputs=np.arange(5), zeta=zeta)


def _main(zeta: float = 0.0, consistent: bool = False) -> MainStructure:
    main = beam.main_structure(DT)
    if consistent:
        M, K = consistent_beam_matrices()
        main = dataclasses.replace(main, M=M, K=K)
    return dataclasses.replace(main, zeta=zeta)


CHANGES = {
    "stiffness x2, lumped": (lambda: _lumped(1.0), lambda: _lumped(2.0), _main()),
    "mass x1.3 stiffness x0.6, lumped": (lambda: _lumped(1.0), lambda: _lumped(0.6, 1.3), _main()),
    "consistent, damped": (
        lambda: _consistent(1.0, zeta=0.01),
        lambda: _consistent(1.7, 0.8, zeta=0.03),
        _main(0.02, consistent=True),
    ),
}


@pytest.mark.parametrize("change", CHANGES)
@pytest.mark.parametrize("method", METHODS)
def test_every_mode_kept_reproduces_the_rerun(change, method):
    make_original, make_changed, main = CHANGES[change]
    original, changed = make_original(), make_changed()
    package = run_cla(main, original, residual=True)
    rerun = run_cla(main, changed)
    result = reanalyze(package, changed, method=method)
    rows = compare(result.responses, rerun.responses)
    assert {r.group for r in rows} >= {"component/d", "component/a", "outputs/d", "recovery/dtm"}
    worst = max(rows, key=lambda r: r.max_dev)
    assert worst.max_dev < 1e-8, worst
    np.testing.assert_allclose(result.frequency_hz, rerun.frequency_hz, rtol=1e-8, atol=1e-8)


@pytest.mark.filterwarnings("ignore::recla.reanalysis.solve.IndefiniteMassWarning")
@pytest.mark.parametrize("method", METHODS)
def test_a_basis_built_once_gives_the_same_reanalysis(method):
    """A method's basis depends on the package alone: built once (as a sweep does) and given
    each changed component, it reproduces the reanalysis bit for bit."""
    make_original, make_changed, main = CHANGES["consistent, damped"]
    package = truncated(run_cla(main, make_original(), residual=True), 7, residual=True)
    basis = package_basis(package, method)
    for changed in (make_changed(), _consistent(0.7, 1.2, zeta=0.02)):
        fresh = reanalyze(package, changed, method=method)
        reused = reanalyze(package, changed, method=method, basis=basis)
        np.testing.assert_array_equal(fresh.frequency_hz, reused.frequency_hz)
        for case, response in fresh.responses.items():
            np.testing.assert_array_equal(response.recovered["dtm"],
                                          reused.responses[case].recovered["dtm"])
            np.testing.assert_array_equal(response.outputs.a, reused.responses[case].outputs.a)


def test_enrichment_on_a_subset_of_modes_spans_between_projection_and_enriched():
    """``enriched_subset`` with every component mode is ``enriched`` bit for bit; with none,
    the basis is the package's modes alone, which is projection (Eq. 12)."""
    make_original, make_changed, main = CHANGES["consistent, damped"]
    package = truncated(run_cla(main, make_original(), residual=True), 7, residual=True)
    changed = make_changed()
    every = np.arange(package.component.n_modes)
    for subset, method in ((every, "enriched"), (every[:0], "projection")):
        basis = enriched_subset(package, changed, subset)
        restricted = reanalyze(package, changed, method="enriched", basis=basis)
        reference = reanalyze(package, changed, method=method)
        np.testing.assert_allclose(restricted.frequency_hz, reference.frequency_hz,
                                   rtol=1e-9 if subset.size == 0 else 0)
        for case, response in reference.responses.items():
            dtm = restricted.responses[case].recovered["dtm"]
            scale = np.abs(response.recovered["dtm"]).max()
            np.testing.assert_allclose(dtm, response.recovered["dtm"],
                                       atol=1e-9 * scale if subset.size == 0 else 0, rtol=0)
    some = enriched_subset(package, changed, every[:2])
    assert some.B.shape[1] == package.frequency_hz.size + package.n_static + 2
    for bad in ([every.size], [0, 0], [-1]):
        with pytest.raises(InputError, match=r"enrich.*distinct indices"):
            enriched_subset(package, changed, np.array(bad))


def test_the_residual_vectors_span_the_enrichment():
    """A unit displacement on a component mode's coordinate q is the static response to the
    force ``k_i`` on q alone (``K_c`` is block diagonal and the main structure does not touch
    q), and the flexibility at the component's coordinates is ``Phi Omega^-2 Phi^T`` plus the
    residual flexibility ``X``: so ``E`` lies in the span of ``[Phi, X]``. With the loads'
    residual forces every direction of that span gets its exact force, and enriched-residual
    is the same reanalysis with or without its enrichment (method.md, "The enrichment inside
    the residual vectors"); without them, the enrichment decides which directions get theirs."""
    make_original, make_changed, main = CHANGES["consistent, damped"]
    package = truncated(run_cla(main, make_original(), residual=True), 7, residual=True)
    assert package.has_residual_forces
    changed = make_changed()
    none = np.arange(0)
    full = reanalyze(package, changed, method="enriched-residual")
    bare = reanalyze(package, changed, method="enriched-residual",
                     basis=enriched_subset(package, changed, none, residual=True))
    assert bare.frequency_hz.size == full.frequency_hz.size
    np.testing.assert_allclose(bare.frequency_hz, full.frequency_hz, rtol=1e-9)
    for case, response in full.responses.items():
        dtm = response.recovered["dtm"]
        np.testing.assert_allclose(bare.responses[case].recovered["dtm"], dtm,
                                   atol=1e-9 * np.abs(dtm).max(), rtol=0)
    unforced = without_residual_forces(package)
    with_e = reanalyze(unforced, changed, method="enriched-residual").responses
    without_e = reanalyze(unforced, changed, method="enriched-residual",
                          basis=enriched_subset(unforced, changed, none, residual=True)).responses
    moved = [np.abs(with_e[case].recovered["dtm"] - without_e[case].recovered["dtm"]).max()
             / np.abs(response.recovered["dtm"]).max() for case, response in full.responses.items()]
    assert max(moved) > 0.01


def test_conversion_is_the_papers_eq32_for_a_stiffness_change():
    original, changed = _lumped(1.0), _lumped(2.0)
    n_i = original.n_modes
    S = conversion_scale(original, changed)
    zeta = 1 - original.k_i / changed.k_i  # Eq. 23
    np.testing.assert_allclose(S, np.sqrt(1 - zeta))
    coords = conversion(original, changed)
    dM = coords.M - original.M
    M_ib = original.M[:n_i, n_i:]
    np.testing.assert_allclose(dM[:n_i, :n_i], -np.diag(zeta), atol=1e-12)
    np.testing.assert_allclose(dM[:n_i, n_i:], (np.diag(S) - np.eye(n_i)) @ M_ib, atol=1e-12)
    np.testing.assert_allclose(dM[n_i:, n_i:], 0, atol=1e-12)
    # S k_i' S = k_i: the modal stiffness is unchanged, only K_bb' - K_bb remains.
    dK = coords.K - original.K
    assert np.abs(dK[:n_i, :n_i]).max() < 1e-9 * original.k_i.max()


def test_projected_damping_equals_the_physical_damping_it_implies():
    """All modes, no massless DOFs: MP with projected damping solves M' x'' + C' x' + K' x = F
    with C' = M phi c_j phi^T M + L_c^T dC L_c (the original modal damping plus the change)."""
    original = _consistent(1.0, zeta=0.02)
    changed = _consistent(1.5, 1.1, zeta=0.05)
    main = _main(0.01, consistent=True)
    package = run_cla(main, original)
    result = reanalyze(package, changed, method="projection", damping="projected")
    system, system2 = couple(original, main), couple(changed, main)
    modes = normal_modes(system.M, system.K)
    assert modes.Psi.shape[1] == 0
    MP = system.M @ modes.Phi
    C = MP @ np.diag(2 * main.zeta * modes.omega) @ MP.T
    C[: original.n_c, : original.n_c] += changed.C - original.C
    case = main.loads["lateral"]
    F = np.zeros((system.K.shape[0], case.time.size))
    F[loaded_rows(system, case)] = case.force
    x = solve_coupled(system2.M, C, system2.K, F, DT)
    y, y_ref = result.responses["lateral"].component.d, x.d[: original.n_c]
    assert np.abs(y - y_ref).max() < 1e-8 * np.abs(y_ref).max()


def test_modal_damping_takes_the_nearest_original_ratio():
    zeta = nearest_damping(np.array([0.0, 10.0, 20.0]), np.array([0.0, 0.01, 0.05]),
                           np.array([0.0, 9.0, 14.9, 16.0, 40.0]))
    np.testing.assert_array_equal(zeta, [0.0, 0.01, 0.01, 0.05, 0.05])


def test_incompatible_changed_component():
    package = run_cla(_main(), _lumped(1.0), n_modes=7)
    M, K = beam.beam_matrices()
    fewer = craig_bampton(M, 2 * K, BOUNDARY, n_modes=10)
    with pytest.raises(InputError, match="is 10 but the package's component has 12 modes"):
        reanalyze(package, fewer)
    other_boundary = craig_bampton(M, 2 * K, np.arange(19, 25), n_modes=12)
    with pytest.raises(InputError, match="6 boundary DOFs but the package's component has 5"):
        reanalyze(package, other_boundary)
    with pytest.raises(InputError, match="is 'guess'; choose from projection"):
        reanalyze(package, _lumped(2.0), method="guess")
    with pytest.raises(InputError, match="is 'rayleigh'; choose from modal, projected"):
        reanalyze(package, _lumped(2.0), damping="rayleigh")


def test_projected_damping_of_the_enriched_basis_is_checked():
    """Enrichment subtracts the original component's damping through the modes. Seen through a
    truncated package that is indefinite when the component loses its damping (the modes
    cannot hold all of it): a numerical error on the damping parameter, which the command line
    turns into advice. Adding damping is fine."""
    package = run_cla(_main(0.0, consistent=True), _consistent(1.0, zeta=0.05), n_modes=9)
    with pytest.raises(NumericalError, match=r"damping: the projected damping .* indefinite"):
        reanalyze(package, _consistent(1.5, 1.1, zeta=0.0), method="enriched",
                  damping="projected")
    package = run_cla(_main(0.0, consistent=True), _consistent(1.0, zeta=0.0), n_modes=9)
    result = reanalyze(package, _consistent(1.5, 1.1, zeta=0.05), method="enriched",
                       damping="projected")
    assert all(np.isfinite(r.component.d).all() for r in result.responses.values())


def test_a_basis_that_keeps_no_residual_vector_says_so(monkeypatch):
    """enriched-residual's basis records how many residual vectors it kept. With none kept
    (as the real model's README example on one machine: docs/accuracy.md, "A fragile
    block") the reanalysis warns that its answer is the enriched method's, which it then
    equals; the trust indicator's companions keep that to themselves."""
    import warnings

    from recla.reanalysis import methods
    from recla.reanalysis.solve import ResidualVectorsDroppedWarning
    from recla.reanalysis.trust import assess

    make_original, make_changed, main = CHANGES["consistent, damped"]
    package = truncated(run_cla(main, make_original(), residual=True), 7, residual=True)
    assert package.residual is not None
    changed = make_changed()
    kept, offered = package_basis(package, "enriched-residual").residual_vectors
    assert 0 < kept <= offered
    assert package_basis(package, "enriched").residual_vectors == (0, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResidualVectorsDroppedWarning)
        reanalyze(package, changed, method="enriched-residual")

    real = methods.orthogonal_blocks

    def none_kept(N, blocks, floor=0.0, rtol=None, deferred=()):
        T, sizes = real(N, blocks, floor=floor, rtol=rtol, deferred=deferred)
        return T[:, :sizes[0] + sizes[1]], [sizes[0], sizes[1], 0]

    monkeypatch.setattr(methods, "orthogonal_blocks", none_kept)
    with pytest.warns(ResidualVectorsDroppedWarning, match=f"none of the package's {offered} "):
        result = reanalyze(package, changed, method="enriched-residual")
    enriched = reanalyze(package, changed, method="enriched")
    for case, response in result.responses.items():
        y = enriched.responses[case].recovered["dtm"]
        np.testing.assert_allclose(response.recovered["dtm"], y, rtol=0,
                                   atol=1e-9 * np.abs(y).max())
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResidualVectorsDroppedWarning)
        assess(package, changed, reanalyze(package, changed, method="conversion"))
