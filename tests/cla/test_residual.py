"""Residual flexibility and the methods beyond the paper, against independent computations.

* the vendor's inertia-relief residual flexibility equals the sum over the dropped modes;
* ``residual-vectors`` and ``enriched`` equal a Galerkin projection of the *whole* changed
  system (vendor matrices) on their bases;
* ``residual-guyan`` equals the paper's Eq. 34 written in flexibility form;
* ``residual`` (Eq. 8) and its Guyan form coincide for a pure stiffness change;
* the residual vector of a load on a component modal coordinate lies in the span of the
  retained modes and the unit vector on that coordinate (and its residual force follows from
  the modal forces), on the beam and the SC-LV model.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg as la
from conftest import beam_component, free_beam, vendor_and_summed_residual

from recla.cla.coupling import couple, loaded_rows
from recla.cla.package import run_cla, truncated, without_residual_forces
from recla.cla.residual import elastic_flexibility
from recla.demos import beam
from recla.demos.accuracy_cases import beam_cases, sclv_cases
from recla.dynamics.modal import normal_modes
from recla.errors import InputError
from recla.reanalysis.solve import (
    IndefiniteMassWarning,
    independent_directions,
    reanalyze,
    reduce_changed_system,
)
from recla.results.compare import compare

N_MODES = 13  # 5 rigid + 8 elastic: the paper's Fig. 3 truncation


def test_elastic_flexibility_is_the_modal_sum():
    """Free-free consistent beam, torsion kept: A G_s A^T = sum phi phi^T / omega^2."""
    M, K = free_beam(6)
    modes = normal_modes(M, K)
    rigid = modes.omega == 0
    assert rigid.sum() == 6
    columns = np.array([0, 7, 20, 41])
    G = elastic_flexibility(M, K, modes.Phi[:, rigid], columns)
    Phi, omega = modes.Phi[:, ~rigid], modes.omega[~rigid]
    G_ref = (Phi / omega**2) @ Phi[columns].T
    assert np.abs(G - G_ref).max() < 1e-9 * np.abs(G_ref).max()
    # Self-equilibrated: no rigid-body inertia in it.
    assert np.abs(modes.Phi[:, rigid].T @ M @ G).max() < 1e-9 * np.abs(G).max()


@pytest.mark.parametrize("n_modes", [7, N_MODES, 19])
def test_vendor_residual_equals_the_dropped_modes(residual_study, n_modes):
    vendor, summed = vendor_and_summed_residual(residual_study, n_modes)
    for name in ("flexibility", "mass", "outputs"):
        a, b = getattr(vendor, name), getattr(summed, name)
        scale = np.abs(b if name == "mass" else summed.flexibility).max()
        assert np.abs(a - b).max() < 1e-8 * scale, name
    assert la.eigvalsh(vendor.flexibility).min() > -1e-12 * la.norm(vendor.flexibility)


def test_complete_package_has_zero_residual(residual_study):
    _, _, complete = residual_study
    assert complete.residual is not None
    assert np.abs(complete.residual.flexibility).max() == 0.0


def _system_basis(residual_study, changed, n_modes, kind):
    """The method's Ritz frequencies from the whole changed system (:func:`_system_ritz`)."""
    return _system_ritz(residual_study, changed, n_modes, kind)[0]


def _system_ritz(residual_study, changed, n_modes, kind):
    """The method's basis in the whole system's coordinates, from the vendor's matrices: the
    changed system's Ritz frequencies on it and its Ritz modes (system DOFs)."""
    main, original, _ = residual_study
    system = couple(original, main)
    modes = normal_modes(system.M, system.K, n_modes=n_modes)
    n, n_i, n_c = system.K.shape[0], original.n_modes, original.n_c
    E = np.zeros((n, n_i))
    E[:n_i] = np.eye(n_i)
    if kind in ("residual-vectors", "enriched-residual"):
        rigid = modes.omega == 0
        X = elastic_flexibility(system.M, system.K, modes.Phi[:, rigid], np.arange(n_c))
        el = ~rigid
        X -= (modes.Phi[:, el] / modes.omega[el] ** 2) @ modes.Phi[:n_c, el].T
        # Unit-stiffness combinations of the residual vectors: scaled column by column, some
        # combinations have 1e-13 of the modes' mass and would pass for massless.
        g, U = la.eigh(X[:n_c])
        keep = g > 1e-9 * g.max()
        W = np.hstack([modes.Phi, X @ (U[:, keep] / np.sqrt(g[keep]))])
        if kind == "enriched-residual":
            W = np.hstack([W, E])
    else:
        Phi_hat = modes.Phi.copy()
        Phi_hat[:n_i] = 0.0
        W = np.hstack([Phi_hat, E])
    changed_system = couple(changed, main)
    M, K = W.T @ changed_system.M @ W, W.T @ changed_system.K @ W
    T = independent_directions(M, K)
    modes = normal_modes(T.T @ M @ T, T.T @ K @ T)
    return modes.frequency_hz, W @ T @ modes.Phi


@pytest.mark.parametrize("method", ["residual-vectors", "enriched", "enriched-residual"])
@pytest.mark.parametrize("n_modes", [7, 11])
def test_method_is_the_galerkin_projection_of_the_whole_changed_system(residual_study, method,
                                                                       n_modes):
    """The reduced frequencies are those of the whole changed system projected on the
    method's span, up to the modes solved quasi-statically (10 times above the component's
    highest mode: Ritz values of nearly massless residual directions)."""
    _, _, complete = residual_study
    changed = beam_component(0.6, mass=1.4)
    package = truncated(complete, n_modes, residual=True)
    ours = reduce_changed_system(package, changed, method).frequency_hz
    reference = _system_basis(residual_study, changed, n_modes, method)
    np.testing.assert_allclose(ours, reference[: ours.size], rtol=1e-7, atol=1e-6)
    assert np.all(reference[ours.size:] > 10 * changed.frequency_hz.max())


@pytest.mark.parametrize("n_modes", [7, 11, N_MODES])
def test_vendor_residual_force_equals_the_dropped_modes(residual_study, n_modes):
    """``X^T F`` from the vendor's inertia-relief flexibility equals the sum of the dropped
    modes' static displacements (:func:`recla.cla.residual.with_dropped_load`), and so does
    ``X_2^T F`` the sum of their ``phi_c (phi^T F) / omega^4`` (:func:`with_dropped_load_2`).
    (At 9 modes an eigenvalue of ``G`` sits at the vendor's noise cut, 1e-9 of ``G_e``, which
    removes it from the vendor's vectors alone: the forces then differ by 6e-5 of their
    peak.)"""
    main, original, complete = residual_study
    vendor = run_cla(main, original, n_modes=n_modes, residual=True)
    summed = truncated(complete, n_modes, residual=True)
    assert vendor.has_second_residual_forces and summed.has_second_residual_forces
    for name, load in vendor.loads.items():
        for field in ("residual_force", "residual_force_2"):  # X^T F and X_2^T F
            a, b = getattr(load, field), getattr(summed.loads[name], field)
            assert a is not None and b is not None
            assert np.abs(b).max() > 0.0
            assert np.abs(a - b).max() < 1e-8 * np.abs(b).max(), field


def test_complete_package_has_zero_residual_force(residual_study):
    _, _, complete = residual_study
    for load in complete.loads.values():
        assert load.residual_force is not None and np.abs(load.residual_force).max() == 0.0


@pytest.mark.parametrize("n_modes", [7, 9])
def test_enriched_residual_forces_every_basis_vector_exactly(residual_study, n_modes):
    """Each Ritz mode of the changed system on the enriched-residual span gets the load's
    exact generalised force ``phi^T F``, the whole system's, from the package's modal and
    residual forces. Without the residual forces the residual vectors get none, and the
    Ritz modes' forces differ."""
    main, _, complete = residual_study
    changed = beam_component(0.6, mass=1.4)
    package = truncated(complete, n_modes, residual=True)
    reduced = reduce_changed_system(package, changed, "enriched-residual")
    frequency, Phi = _system_ritz(residual_study, changed, n_modes, "enriched-residual")
    system = couple(changed, main)
    (name, case), = main.loads.items()
    F = np.zeros((system.K.shape[0], case.time.size))
    F[loaded_rows(system, case)] = case.force
    n_r = reduced.modes.frequency_hz.size
    np.testing.assert_allclose(reduced.modes.frequency_hz, frequency[:n_r], rtol=1e-7, atol=1e-6)
    # The beam bends alike in two planes: compare each cluster of equal frequencies by the
    # norm of its modal forces, which does not depend on the modes chosen within it.
    clusters = np.split(np.arange(n_r), np.flatnonzero(np.diff(frequency[:n_r]) > 1e-3) + 1)
    ours = reduced.modes.Phi.T @ reduced.load(package.loads[name])
    exact = Phi[:, :n_r].T @ F
    scale = np.abs(exact).max()

    def norms(Q):
        return np.array([la.norm(Q[cluster], axis=0) for cluster in clusters])

    np.testing.assert_allclose(norms(ours), norms(exact), rtol=0, atol=1e-7 * scale)
    unforced = without_residual_forces(package)
    bare = reduce_changed_system(unforced, changed, "enriched-residual")
    without = bare.modes.Phi.T @ bare.load(unforced.loads[name])
    assert np.abs(norms(without) - norms(exact)).max() > 1e-3 * scale


def test_residual_forces_go_with_the_residual_on_every_case(residual_study):
    _, _, complete = residual_study
    package = truncated(complete, 9, residual=True)
    with pytest.raises(InputError, match="needs /residual too") as caught:
        package.with_(residual=None)
    assert caught.value.dataset == "/loads/lateral/residual_force"


def test_residual_guyan_is_eq34(residual_study):
    """Eq. 34 in flexibility form: with ``T = (I + G dK)^-1``, ``u_a = T phi_c Q`` and
    ``M = I + (T phi)^T dM (T phi)``, ``K = k_j + phi^T dK T phi``."""
    _, original, complete = residual_study
    changed = beam_component(1.8, mass=1.2)
    package = truncated(complete, N_MODES, residual=True)
    assert package.residual is not None
    G, phi = package.residual.flexibility, package.phi_component
    dM, dK = changed.M - original.M, changed.K - original.K
    T = la.solve(np.eye(G.shape[0]) + G @ dK, phi)
    M = np.eye(phi.shape[1]) + T.T @ dM @ T
    K = np.diag(package.omega**2) + phi.T @ dK @ T
    reference = normal_modes((M + M.T) / 2, (K + K.T) / 2).frequency_hz
    ours = reduce_changed_system(package, changed, "residual-guyan").frequency_hz
    np.testing.assert_allclose(ours, reference, rtol=1e-8, atol=1e-8)


def test_eq8_and_eq34_coincide_for_a_stiffness_change(residual_study):
    """With dM = 0 the residual coordinates of Eq. 8 are massless: Guyan is exact."""
    _, _, complete = residual_study
    changed = beam_component(beam.STIFFNESS_CHANGE)
    package = truncated(complete, N_MODES, residual=True)
    eq8 = reanalyze(package, changed, method="residual")
    eq34 = reanalyze(package, changed, method="residual-guyan")
    assert max(r.max_dev for r in compare(eq8.responses, eq34.responses)) < 1e-9


def test_residual_methods_improve_on_projection(residual_study):
    main, _, complete = residual_study
    changed = beam_component(beam.STIFFNESS_CHANGE)
    rerun = run_cla(main, changed)
    package = truncated(complete, N_MODES, residual=True)

    def error(method: str) -> float:
        rows = compare(reanalyze(package, changed, method=method).responses, rerun.responses)
        return {r.group: r.max_dev for r in rows}["recovery/dtm"]

    mp, rf, rv, enr = (error(m) for m in ("projection", "residual", "residual-vectors",
                                          "enriched"))
    assert rv < rf < mp
    assert enr < rv


def test_residual_methods_need_the_residual(residual_study):
    _, _, complete = residual_study
    package = truncated(complete, N_MODES)
    with pytest.raises(InputError, match="residual flexibility") as caught:
        reanalyze(package, beam_component(2.0), method="residual")
    assert (caught.value.model, caught.value.dataset) == ("package", "/residual")


def test_truncating_a_package_without_residual_cannot_invent_one():
    main = beam.main_structure(beam.DT)
    package = run_cla(main, beam_component(1.0), n_modes=N_MODES)
    with pytest.raises(InputError, match="residual"):
        truncated(package, 7, residual=True)


def test_eq8_warns_when_a_mass_reduction_makes_its_mass_indefinite(residual_study):
    """Eq. 8 gives the residual coordinates only dM; halving the mass makes it negative there.
    The residual vectors keep their own inertia, so their reduced mass stays definite."""
    _, _, complete = residual_study
    lighter = beam_component(1.0, mass=0.5)
    package = truncated(complete, 7, residual=True)
    with pytest.warns(IndefiniteMassWarning, match="residual: the reduced mass has"):
        reduce_changed_system(package, lighter, "residual")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        reduced = reduce_changed_system(package, lighter, "residual-vectors")
    assert la.eigvalsh(reduced.M).min() > 0


def _q_load_coefficients(package) -> np.ndarray:
    """``A`` (n_i, n_j + n_s) with ``X e_i = E e_i / k_i - [Phi, Psi] A[i]``."""
    c = package.component
    n_i, omega = c.n_modes, package.omega
    rigid = omega == 0
    phi = package.phi_component
    A = np.zeros((n_i, omega.size + package.n_static))
    A[:, np.flatnonzero(rigid)] = c.M[:, :n_i].T @ phi[:, rigid] / c.k_i[:, None]
    A[:, np.flatnonzero(~rigid)] = phi[:n_i, ~rigid] / omega[~rigid] ** 2
    A[:, omega.size:] = package.static_component[:n_i]
    return A


@pytest.mark.parametrize("model", ["beam", "sclv (small)"])
def test_a_load_on_a_modal_coordinate_leaves_a_residual_in_the_modes_and_the_enrichment(model):
    """A unit load on ``q_i`` alone deflects ``q_i`` by ``1 / k_i`` (``K_qb = 0``), and the
    rigid-body modes have no q part, so its residual vector is
    ``X e_i = E e_i / k_i - Phi_r (Phi_r,c^T M_c e_i) / k_i - sum_retained phi phi_qi / omega^2``
    (less ``Psi Psi_qi^T`` for retained static modes): in the span of the modes and ``E``
    (docs/accuracy.md, "The residual vectors' own basis"). At the component that is
    ``G e_i``, and the residual force's q rows are ``-A [f_j; f_s]``: both from the package
    alone, to the rounding of the all-mode sums."""
    cases = beam_cases() if model == "beam" else sclv_cases("small")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = run_cla(cases.main, cases.original, residual=True)
    c = cases.original
    for n in cases.n_modes:
        package = truncated(full, n, residual=True)
        assert package.residual is not None and package.has_residual_forces
        A = _q_load_coefficients(package)
        expected = -np.hstack([package.phi_component, package.static_component]) @ A.T
        expected[: c.n_modes] += np.diag(1 / c.k_i)
        G_q = package.residual.flexibility[:, : c.n_modes]
        np.testing.assert_allclose(G_q, expected, rtol=0, atol=1e-7 * np.abs(G_q).max())
        for load in package.loads.values():
            assert load.residual_force is not None
            r_q = load.residual_force[: c.n_modes]
            f = np.vstack([load.modal_force, load.static_force])
            np.testing.assert_allclose(r_q, -A @ f, rtol=0, atol=1e-6 * np.abs(r_q).max())
