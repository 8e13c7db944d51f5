"""The second block of residual vectors, ``X_2 = G_e M X``, against independent computations.

* the vendor's block (one more inertia-relief solve) equals the sums over the dropped modes
  (its loads' forces ``X_2^T F`` are checked with the first block's in test_residual.py);
* its moment identities hold (``X_2[c]`` is the residual mass);
* ``enriched-residual-2`` is the Galerkin projection of the *whole* changed system on the
  modes, the enrichment and both blocks, and gives every Ritz mode its exact force;
* the file keeps the block, and refuses its forces without it;
* ``auto`` runs it where the package has it, and the trust indicator's companion stays the
  first-order basis.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import scipy.linalg as la
from conftest import beam_component, vendor_and_summed_residual

from recla.cla.coupling import couple, loaded_rows
from recla.cla.package import run_cla, truncated, without_residual_forces
from recla.cla.residual import (
    elastic_flexibility,
    residual_vectors,
    second_residual_vectors,
)
from recla.dynamics.modal import normal_modes
from recla.errors import InputError
from recla.io.results import read_package, write_package
from recla.reanalysis.methods import chosen_method, first_order_method
from recla.reanalysis.solve import independent_directions, reanalyze, reduce_changed_system
from recla.reanalysis.trust import assess


@pytest.mark.parametrize("n_modes", [7, 11, 15])
def test_vendor_second_block_equals_the_dropped_modes(residual_study, n_modes):
    vendor, summed = vendor_and_summed_residual(residual_study, n_modes)
    assert vendor.second is not None and summed.second is not None
    for name in ("coupling", "mass", "outputs"):
        a, b = getattr(vendor.second, name), getattr(summed.second, name)
        assert np.abs(b).max() > 0.0, name
        assert np.abs(a - b).max() < 1e-8 * np.abs(b).max(), name
    for name in ("coupling", "mass"):
        assert la.eigvalsh(getattr(vendor.second, name)).min() > -1e-12 * np.abs(
            getattr(vendor.second, name)).max()


def test_the_second_block_at_the_component_is_the_residual_mass(residual_study):
    """``X_2[c] = phi_d,c Omega_d^-4 phi_d,c^T = X^T M X``, and ``X^T K X_2`` is it too."""
    main, original, _ = residual_study
    system = couple(original, main)
    modes = normal_modes(system.M, system.K, n_modes=9)
    X, _ = residual_vectors(system.M, system.K, modes, np.arange(system.n_c))
    X_2 = second_residual_vectors(system.M, system.K, modes, X)
    mass = X.T @ system.M @ X
    scale = np.abs(mass).max()
    assert np.abs(X_2[: system.n_c] - mass).max() < 1e-8 * scale
    assert np.abs(X.T @ system.K @ X_2 - mass).max() < 1e-8 * scale
    # Both blocks are mass-orthogonal to the retained modes.
    assert np.abs(modes.Phi.T @ system.M @ X_2).max() < 1e-8 * np.abs(X_2).max()


def _system_ritz(residual_study, changed, n_modes):
    """The changed system's Ritz frequencies and modes (system DOFs) on the whole-system
    basis ``[Phi, X, X_2, E]``, from the vendor's matrices."""
    main, original, _ = residual_study
    system = couple(original, main)
    modes = normal_modes(system.M, system.K, n_modes=n_modes)
    n, n_i, n_c = system.K.shape[0], original.n_modes, original.n_c
    rigid = modes.omega == 0
    X = elastic_flexibility(system.M, system.K, modes.Phi[:, rigid], np.arange(n_c))
    el = ~rigid
    X -= (modes.Phi[:, el] / modes.omega[el] ** 2) @ modes.Phi[:n_c, el].T
    X_2 = second_residual_vectors(system.M, system.K, modes, X)
    E = np.zeros((n, n_i))
    E[:n_i] = np.eye(n_i)
    W = np.hstack([modes.Phi, X, X_2, E])
    changed_system = couple(changed, main)
    M, K = W.T @ changed_system.M @ W, W.T @ changed_system.K @ W
    T = independent_directions(M, K)
    ritz = normal_modes(T.T @ M @ T, T.T @ K @ T)
    return ritz.frequency_hz, W @ T @ ritz.Phi


@pytest.mark.parametrize("n_modes", [7, 9])
def test_second_order_basis_is_the_whole_systems_projection_with_exact_forces(residual_study,
                                                                             n_modes):
    """Frequencies to 1e-5 of the whole changed system projected on ``[Phi, X, X_2, E]``,
    and each Ritz cluster's generalised force to 1e-5 of the peak (the beam bends alike in
    two planes, so clusters are compared by the norm of their forces).

    The tolerances are the package side's rounding, measured: where one dropped
    mode dominates a direction the two blocks are nearly parallel, and their difference is
    formed from the moments. At 5 + 2 modes a pair at 133.5 Hz splits by 1.3e-6 of itself
    (the whole-system projection gives the changed system's own pair), at 5 + 4 by 1e-8;
    the forces differ by 1.2e-6 of their peak at 5 + 2 (the first block's alone by 1e-7)."""
    main, _, complete = residual_study
    changed = beam_component(0.6, mass=1.4)
    package = truncated(complete, n_modes, residual=True)
    reduced = reduce_changed_system(package, changed, "enriched-residual-2")
    frequency, Phi = _system_ritz(residual_study, changed, n_modes)
    n_r = reduced.modes.frequency_hz.size
    np.testing.assert_allclose(reduced.modes.frequency_hz, frequency[:n_r], rtol=1e-5)
    system = couple(changed, main)
    (name, case), = main.loads.items()
    F = np.zeros((system.K.shape[0], case.time.size))
    F[loaded_rows(system, case)] = case.force
    clusters = np.split(np.arange(n_r), np.flatnonzero(np.diff(frequency[:n_r]) > 1e-3) + 1)
    ours = reduced.modes.Phi.T @ reduced.load(package.loads[name])
    exact = Phi[:, :n_r].T @ F

    def norms(Q):
        return np.array([la.norm(Q[cluster], axis=0) for cluster in clusters])

    np.testing.assert_allclose(norms(ours), norms(exact), rtol=0,
                               atol=1e-5 * np.abs(exact).max())


def test_the_second_block_sharpens_the_answer_on_the_beam(residual_study):
    """At 5 + 2 modes the first block leaves the beam's tip response visibly off the re-run;
    with the second it comes within 1e-4 of its peak (docs/accuracy.md)."""
    main, _, complete = residual_study
    changed = beam_component(0.6, mass=1.4)
    package = truncated(complete, 7, residual=True)
    reference = run_cla(main, changed)
    errors = {}
    for method in ("enriched-residual", "enriched-residual-2"):
        result = reanalyze(package, changed, method=method)
        errors[method] = max(
            float(np.abs(result.responses[c].outputs.a - reference.responses[c].outputs.a).max()
                  / np.abs(reference.responses[c].outputs.a).max())
            for c in result.responses)
    assert errors["enriched-residual-2"] < 1e-4 < errors["enriched-residual"]


def test_auto_runs_the_second_block_and_the_companion_stays_first_order(residual_study):
    _, _, complete = residual_study
    changed = beam_component(0.6, mass=1.4)
    package = truncated(complete, 9, residual=True)
    assert chosen_method(package) == "enriched-residual-2"
    assert first_order_method(package) == "enriched-residual"
    result = reanalyze(package, changed, method="auto")
    assert result.basis == "enriched-residual-2" and result.residual_forced
    trust = assess(package, changed, result)
    assert all(row.spread >= 0.0 for row in trust.rows)
    assert any(row.spread > 0.0 for row in trust.rows)  # measured against the companion
    # Without the second block auto is what it was.
    first = package.with_(residual=package.residual.with_(second=None), loads={
        name: load.with_(residual_force_2=None) for name, load in package.loads.items()})
    assert chosen_method(first) == "enriched-residual"
    # Forces on the first block only: the second block would be driven by half its load.
    half = package.with_(loads={name: load.with_(residual_force_2=None)
                                for name, load in package.loads.items()})
    assert chosen_method(half) == "enriched-residual"
    with pytest.raises(InputError, match="residual_force_2"):
        reanalyze(half, changed, method="enriched-residual-2")
    with pytest.raises(InputError, match="second block"):
        reanalyze(first, changed, method="enriched-residual-2")
    # Unforced, auto keeps the first-order basis (docs/accuracy.md); the method runs.
    unforced = without_residual_forces(package)
    assert chosen_method(unforced) == "enriched-residual"
    assert not reanalyze(unforced, changed, method="enriched-residual-2").residual_forced


def test_the_file_keeps_the_second_block_and_refuses_its_forces_without_it(tmp_path,
                                                                           residual_study):
    _, _, complete = residual_study
    package = truncated(complete, 9, residual=True)
    path = tmp_path / "cla.h5"
    write_package(path, package)
    back = read_package(path)
    assert back.residual is not None and back.residual.second is not None
    for name in ("coupling", "mass", "outputs"):
        np.testing.assert_array_equal(getattr(back.residual.second, name),
                                      getattr(package.residual.second, name))
    for name, load in package.loads.items():
        np.testing.assert_array_equal(back.loads[name].residual_force_2, load.residual_force_2)
    with h5py.File(path, "a") as f:
        del f["residual/second"]
    with pytest.raises(InputError, match="needs /residual/second too") as caught:
        read_package(path)
    assert caught.value.dataset.endswith("/residual_force_2")
    with h5py.File(path, "a") as f:
        for name in f["loads"]:
            del f[f"loads/{name}/residual_force_2"]
    older = read_package(path)  # a package from before the second block
    assert older.residual is not None and older.residual.second is None
    assert chosen_method(older) == "enriched-residual"


def test_an_asymmetric_second_block_is_refused_naming_it(tmp_path, residual_study):
    _, _, complete = residual_study
    path = tmp_path / "cla.h5"
    write_package(path, truncated(complete, 9, residual=True))
    with h5py.File(path, "a") as f:
        data = f["residual/second/coupling"]
        A = data[()]
        A[0, 1] += 1e-3 * np.abs(A).max()
        data[...] = A
    with pytest.raises(InputError) as caught:
        read_package(path)
    assert caught.value.dataset == "/residual/second/coupling"
