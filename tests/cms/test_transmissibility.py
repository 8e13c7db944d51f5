"""The base-drive transmissibility against a closed form and a direct solve of the FE model."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la

from recla.cms.component import CraigBampton, Recovery
from recla.cms.craig_bampton import craig_bampton
from recla.cms.transmissibility import base_drive_transmissibility, interface_directions
from recla.demos import beam


def test_a_mass_on_a_spring_has_the_textbook_transmissibility():
    """A mass m on a spring k over a moving base: ``|x''/u''| = |1 + 2 i zeta r| /
    |1 - r^2 + 2 i zeta r|`` with ``r = f / f_n`` (any vibration text). In CB form the mode
    is ``phi = 1 / sqrt(m)`` and ``M_qb = sqrt(m)``; the output reads ``x = phi q + u_b``."""
    m, k, zeta = 2.0, 800.0, 0.05
    phi = 1 / np.sqrt(m)
    cb = CraigBampton(M=np.array([[1.0, np.sqrt(m)], [np.sqrt(m), m]]),
                      K=np.diag([k / m, 0.0]), n_modes=1, zeta=np.array([zeta]),
                      recovery={"atm": Recovery(on="a", matrix=np.array([[phi, 1.0]])),
                                "dtm": Recovery(on="d", matrix=np.array([[phi, 1.0]]))})
    f_n = np.sqrt(k / m) / (2 * np.pi)
    hz = f_n * np.array([0.1, 0.5, 0.9, 1.0, 1.1, 2.0, 10.0])
    r = hz / f_n
    expected = np.abs(1 + 2j * zeta * r) / np.abs(1 - r**2 + 2j * zeta * r)
    np.testing.assert_allclose(base_drive_transmissibility(cb, cb.recovery["atm"], hz),
                               expected, rtol=1e-12)
    # a displacement is -1 / w^2 of the acceleration
    np.testing.assert_allclose(base_drive_transmissibility(cb, cb.recovery["dtm"], hz),
                               expected / (2 * np.pi * hz) ** 2, rtol=1e-12)


def test_the_beam_component_matches_a_direct_solve_of_its_fe_model():
    """With every fixed-interface mode kept and no damping, the CB component's
    transmissibility is the FE model's own: the interior DOFs solved from
    ``(K_ii - w^2 M_ii) u_i = -(K_ib - w^2 M_ib) u_b`` for the boundary's rigid motions
    ``u_b = R x``, and the tip outputs' accelerations ``-w^2 u`` read per unit ``-w^2 x``."""
    fe = beam.component_fe()
    cb = craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs)
    M, K = (np.asarray(A.todense()) if hasattr(A, "todense") else np.asarray(A)
            for A in (fe.M, fe.K))
    b = fe.boundary
    i = np.setdiff1d(np.arange(M.shape[0]), b)
    R = interface_directions(cb)
    assert R.shape[1] == len(b)  # one boundary node: every motion of it is rigid
    hz = np.array([3.0, 40.0, 150.0, 700.0])
    expected = []
    for f in hz:
        w2 = (2 * np.pi * f) ** 2
        u_i = la.solve(K[np.ix_(i, i)] - w2 * M[np.ix_(i, i)],
                       -(K[np.ix_(i, b)] - w2 * M[np.ix_(i, b)]) @ R)
        u = np.zeros((M.shape[0], R.shape[1]))
        u[i], u[b] = u_i, R
        expected.append(np.abs(u[fe.outputs]).max())
    np.testing.assert_allclose(base_drive_transmissibility(cb, cb.recovery["atm"], hz),
                               expected, rtol=1e-8)


def test_an_interface_force_has_no_transmissibility():
    fe = beam.component_fe()
    cb = craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs)
    force = Recovery(on="ad", matrix_a=cb.M[cb.n_modes:], matrix_d=cb.K[cb.n_modes:])
    assert base_drive_transmissibility(cb, force, np.array([10.0])) is None


def test_an_undamped_mode_read_at_its_frequency_stays_finite():
    """At resonance ``|1 + 2 i zeta| / (2 zeta)``, with ``zeta`` at least MIN_ZETA."""
    from recla.cms.transmissibility import MIN_ZETA

    cb = CraigBampton(M=np.array([[1.0, 1.0], [1.0, 1.0]]), K=np.diag([(2 * np.pi * 10) ** 2, 0]),
                      n_modes=1, zeta=np.zeros(1),
                      recovery={"atm": Recovery(on="a", matrix=np.array([[1.0, 1.0]]))})
    W = base_drive_transmissibility(cb, cb.recovery["atm"], np.array([10.0]))
    assert W == pytest.approx(abs(1 + 2j * MIN_ZETA) / (2 * MIN_ZETA), rel=1e-9)
