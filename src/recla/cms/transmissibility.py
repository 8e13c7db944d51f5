"""How a component's recovered outputs see motion of its interface, frequency by frequency.

A Craig-Bampton component (coordinates ``p = [q; u_b]``, METHOD.md Eq. 4-5) driven at its
boundary by the rigid-body motion ``u_b = R x`` answers in its fixed-interface modes alone::

    q'' + 2 zeta_i omega_i q' + omega_i^2 q = -M_qb R x''

so at the circular frequency ``w`` (``x'' = A e^{iwt}``) ::

    q'' = g(w) M_qb R A,    g_i(w) = w^2 / (omega_i^2 - w^2 + 2 i zeta_i omega_i w)

and a recovery on the accelerations reads ``y = A_q q'' + A_b R x''``. This is the component's
base-drive transmissibility: what its own CB model says about the path from the interface to
each output, with no launch vehicle. The trust indicator weights the load spectrum with it
(:func:`recla.reanalysis.extrapolation.extrapolation`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from recla.cms.component import CraigBampton, Recovery, rigid_body_modes

CHUNK = 256
"""Frequencies evaluated at once (bounds the (n_f, n_r, n_x) work array)."""

MIN_ZETA = 1e-6
"""Damping ratio under which a fixed-interface mode is taken as this: an undamped mode read
exactly at its frequency would otherwise give an infinite transmissibility (a weight of 1e6
times the static one, where 2 % damping gives 25)."""


def interface_directions(cb: CraigBampton) -> NDArray[np.float64]:
    """Orthonormal directions ``R`` (n_b, n_x) of the boundary's rigid-body motion: the null
    space of ``K_bb`` (:func:`recla.cms.component.rigid_body_modes`), or every boundary DOF
    for a component whose boundary has none (a grounded one)."""
    n_i = cb.n_modes
    K_bb = cb.K[n_i:, n_i:]
    scale = float(np.abs(cb.K).max(initial=0.0)) or 1.0
    R = rigid_body_modes(K_bb, scale, cb.stiffness_roundoff)
    return R if R.shape[1] else np.eye(cb.n_b)


def base_drive_transmissibility(
    cb: CraigBampton, recovery: Recovery, hz: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    """The largest magnitude over ``recovery``'s rows and the interface directions of its
    response to a unit interface acceleration, at each of ``hz``.

    Parameters
    ----------
    cb : CraigBampton
        The component; its modal damping ``zeta`` damps the resonances (at least
        :data:`MIN_ZETA`).
    recovery : Recovery
        On ``"a"``, ``"v"`` or ``"d"`` (the velocity and displacement of a unit acceleration
        are ``1 / (i w)`` and ``-1 / w^2`` of it).
    hz : ndarray, shape (n_f,)
        Frequencies (Hz), positive.

    Returns
    -------
    ndarray, shape (n_f,), or None
        ``max_{r, x} |H_rx(f)|`` in the recovery's units per unit interface acceleration;
        None for a recovery on ``"ad"`` (an interface force reads the boundary's own mass and
        stiffness, not a path through the component).

    Notes
    -----
    ``H(w) = Y_q diag(g(w)) M_qb R + Y_b R`` for an acceleration recovery ``Y = [Y_q, Y_b]``
    (module docstring). Near a fixed-interface mode ``|g_i|`` peaks at ``1 / (2 zeta_i)``; far
    above every mode ``g -> -1`` and ``H -> Y_b R - Y_q M_qb R``, the part of the rigid
    transmission the modes do not cancel, small at an interior output of a component that
    isolates itself. Far below them ``g -> 0`` and ``H -> Y_b R``, the rigid transmission.
    The directions ``R`` are orthonormal, so the largest magnitude does not depend on how
    the interface DOFs are ordered.
    """
    if recovery.on == "ad" or recovery.matrix is None:
        return None
    n_i = cb.n_modes
    R = interface_directions(cb)
    Y = recovery.matrix
    Y_q, Y_b = Y[:, :n_i], Y[:, n_i:]
    drive = cb.M[:n_i, n_i:] @ R  # (n_i, n_x)
    rigid = (Y_b @ R).astype(complex)  # (n_r, n_x)
    omega, zeta = cb.omega, np.maximum(cb.zeta, MIN_ZETA)
    w = 2 * np.pi * np.asarray(hz, dtype=np.float64)
    out = np.empty(w.size)
    for start in range(0, w.size, CHUNK):
        ws = w[start:start + CHUNK, None]
        g = ws**2 / (omega**2 - ws**2 + 2j * zeta * omega * ws)  # (n_f, n_i)
        H = Y_q @ (g[:, :, None] * drive[None]) + rigid[None]  # (n_f, n_r, n_x)
        if recovery.on == "v":
            H = H / (1j * ws[:, :, None])
        elif recovery.on == "d":
            H = H / -(ws[:, :, None] ** 2)
        out[start:start + CHUNK] = np.abs(H).max(axis=(1, 2), initial=0.0)
    return out
