"""A basis direction that gives the original system a mode the package lacks is left out.

The package holds every system mode below its highest, so by Rayleigh-Ritz a projection of
the system can have no other mode down there (recla.reanalysis.spurious). The tests add a
direction that breaks that to a real basis, an uncoupled oscillator of the "main structure"
below the package's highest mode, and check that the reanalysis leaves it out and is then
the reanalysis without it: once at 3 Hz, and once at 0 Hz, inside the cluster of the
rigid-body modes, where picking a mode instead of a subspace would take a rigid-body
direction with it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg as la

from recla.cla.package import run_cla, truncated
from recla.demos.accuracy_cases import beam_cases
from recla.reanalysis.methods import Galerkin, package_basis
from recla.reanalysis.solve import reanalyze, reduce_changed_system
from recla.reanalysis.spurious import SpuriousModeWarning, spurious_directions


@pytest.fixture(scope="module")
def beam():
    cases = beam_cases()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = run_cla(cases.main, cases.original, residual=True)
    return cases, truncated(full, 9, residual=True)


def _with_oscillator(g: Galerkin, hz: float) -> Galerkin:
    """``g`` with one more direction: unit mass, stiffness ``(2 pi hz)^2``, touching nothing."""
    def grow(A: np.ndarray, corner: float) -> np.ndarray:
        return la.block_diag(A, [[corner]])

    zero_column = np.zeros((g.B.shape[0], 1))
    return g.with_(
        B=np.hstack([g.B, zero_column]),
        main_M=grow(g.main_M, 1.0), main_K=grow(g.main_K, (2 * np.pi * hz) ** 2),
        main_C=grow(g.main_C, 0.0),
        to_outputs=np.hstack([g.to_outputs, np.zeros((g.to_outputs.shape[0], 1))]),
        force=np.vstack([g.force, np.zeros((1, g.force.shape[1]))]),
        residual_force=None if g.residual_force is None
        else np.vstack([g.residual_force, np.zeros((1, g.residual_force.shape[1]))]),
    )


def test_a_real_basis_has_no_spurious_direction(beam):
    _, package = beam
    g = package_basis(package, "enriched-residual")
    P, hz = spurious_directions(package, g, np.eye(g.B.shape[1]))
    assert hz.size == 0 and P.shape == (g.B.shape[1], g.B.shape[1])


@pytest.mark.parametrize("hz", [3.0, 0.0])
def test_a_direction_below_the_packages_modes_is_left_out(beam, hz):
    cases, package = beam
    assert package.frequency_hz.max() > 3.0
    g = package_basis(package, "enriched-residual")
    fake = _with_oscillator(g, hz)
    P, found = spurious_directions(package, fake, np.eye(fake.B.shape[1]))
    np.testing.assert_allclose(found, [hz], atol=1e-6)
    assert P.shape == (fake.B.shape[1], g.B.shape[1])
    changed = cases.changes["paper"]
    with pytest.warns(SpuriousModeWarning, match="left out 1 direction"):
        reduced = reduce_changed_system(package, changed, "enriched-residual", basis=fake)
    clean = reduce_changed_system(package, changed, "enriched-residual", basis=g)
    np.testing.assert_allclose(reduced.frequency_hz, clean.frequency_hz, rtol=1e-8, atol=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpuriousModeWarning)
        result = reanalyze(package, changed, method="enriched-residual", basis=fake)
    reference = reanalyze(package, changed, method="enriched-residual", basis=g)
    for case, response in reference.responses.items():
        for group, y in response.recovered.items():
            np.testing.assert_allclose(result.responses[case].recovered[group], y, rtol=0,
                                       atol=1e-8 * np.abs(y).max())
