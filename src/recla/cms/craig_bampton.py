"""Craig-Bampton reduction of a physical component model.

A component with interior DOFs ``o`` and boundary DOFs ``b`` is reduced by::

    u = [u_o; u_b] = [[Phi, G], [0, I]] [q; u_b],    G = -K_oo^-1 K_ob

where ``Phi`` (n_o, n_i) holds the fixed-interface modes and ``G`` (n_o, n_b) the constraint
modes; the reduced matrices are those of :mod:`recla.cms.component`.

Mode bases are made canonical (see :func:`canonical_basis`), so that two components reduced
independently, before and after a stiffness change, put the same shape in the same slot with
the same sign. Without it a degenerate pair (bending in X and in Y) comes out in an arbitrary
rotation, and mode-by-mode reanalysis (slot k replaces slot k) compares unrelated shapes.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import (
    Matrix,
    as_dense,
    fault,
    require_damping_ratios,
    require_indices,
    require_structural_pair,
)
from recla.cms.component import (
    CraigBampton,
    Recovery,
    check_craig_bampton,
    rigid_body_modes,
)
from recla.dynamics.modal import normal_modes
from recla.errors import NumericalError, within
from recla.tolerances import ALIGN_RTOL, CLUSTER_RTOL, STRAIN_RTOL


def canonical_basis(Phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotate an orthonormal block of degenerate modes into a canonical basis.

    Parameters
    ----------
    Phi : ndarray, shape (n, p)
        Modes sharing one eigenvalue, orthonormal in some inner product.

    Returns
    -------
    ndarray, shape (n, p)
        ``Phi W`` with ``W`` orthogonal, so the inner product is preserved.

    Notes
    -----
    Rows are visited in DOF order. The first row on which the block has a significant entry
    defines the first basis vector: the combination with the most motion there, signed
    positive. That direction is removed from the block and the next significant row defines the
    second, and so on. The result depends only on the subspace spanned by ``Phi``, not on the
    basis an eigensolver happened to return; for ``p = 1`` it fixes the sign.
    """
    n, p = Phi.shape
    tol = ALIGN_RTOL * float(np.max(np.abs(Phi)))
    V = np.eye(p)  # orthonormal basis of the still-free directions of the block
    W = []
    for row in range(n):
        if V.shape[1] == 0:
            break
        a = Phi[row] @ V
        norm = float(np.linalg.norm(a))
        if norm <= tol:
            continue
        W.append(V @ (a / norm))
        V = V @ la.null_space(a[None, :])
    return Phi @ np.column_stack(W)


def _canonical_modes(lam: NDArray[np.float64], Phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Apply :func:`canonical_basis` to each cluster of equal eigenvalues."""
    Phi = Phi.copy()
    start = 0
    while start < lam.size:
        stop = start + 1
        while stop < lam.size and lam[stop] - lam[start] <= CLUSTER_RTOL * abs(lam[start]):
            stop += 1
        Phi[:, start:stop] = canonical_basis(Phi[:, start:stop])
        start = stop
    return Phi


def _solve(K: Matrix, B: NDArray[np.float64]) -> NDArray[np.float64]:
    """``K^-1 B`` for a symmetric positive definite ``K`` (dense or sparse)."""
    if sp.issparse(K):
        import scipy.sparse.linalg as spla

        return np.asarray(spla.splu(sp.csc_array(K)).solve(B))
    return la.cho_solve(la.cho_factor(K), B)


def craig_bampton(
    M: Matrix,
    K: Matrix,
    boundary: NDArray[np.int64],
    *,
    n_modes: int | None = None,
    fmax: float | None = None,
    zeta: float | NDArray[np.float64] = 0.0,
    outputs: NDArray[np.int64] | None = None,
    output_labels: tuple[str, ...] = (),
) -> CraigBampton:
    """Reduce a physical component model to Craig-Bampton form.

    Parameters
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        Physical mass (kg) and stiffness (N/m), constraints applied; the component is free
        except through its boundary.
    boundary : ndarray of int, shape (n_b,)
        Boundary DOFs, in the order of the coordinates ``u_b``.
    n_modes, fmax : optional
        Keep the lowest ``n_modes`` fixed-interface modes, or those up to ``fmax`` Hz. With
        neither, every mode is kept and the reduction is exact.
    zeta : float or ndarray, shape (n_i,)
        Damping ratios of the fixed-interface modes.
    outputs : ndarray of int, shape (n_o,), optional
        DOFs for which displacement (``dtm``) and acceleration (``atm``) recovery matrices are
        written: the rows of the CB transformation.
    output_labels : tuple of str
        Labels of ``outputs``.

    Returns
    -------
    CraigBampton

    Notes
    -----
    Massless interior DOFs (beam rotations under lumped mass) are handled by the exact
    condensation in :func:`recla.dynamics.modal.normal_modes`: the fixed-interface problem has
    as many modes as ``M_oo`` has rank, and each mode carries its statically slaved rotations.
    ``K_c`` is assembled from its closed form, ``blkdiag(diag(omega^2), K_bb + K_bo G)``; ``M_c`` is
    ``T^T M T``. The model is checked before it is returned, including that every rigid-body
    motion of ``K_bb`` is a rigid-body motion of the physical model.
    """
    with within(model="fe"):
        n = require_structural_pair(M, K)
    boundary = np.asarray(boundary, dtype=np.int64)
    require_indices(boundary, n, "boundary")
    if boundary.size == 0:
        raise fault("boundary", "is empty: a Craig-Bampton component needs boundary DOFs")
    require_damping_ratios(zeta, "zeta")
    interior = np.setdiff1d(np.arange(n), boundary)
    M = sp.csr_array(M) if sp.issparse(M) else np.asarray(M, dtype=float)
    K = sp.csr_array(K) if sp.issparse(K) else np.asarray(K, dtype=float)
    o, b = np.ix_(interior, interior), np.ix_(interior, boundary)
    K_oo, K_ob = K[o], as_dense(K[b])
    try:
        G = -_solve(K_oo, K_ob)
    except (la.LinAlgError, RuntimeError):
        raise NumericalError(
            "K_oo is singular: the boundary DOFs do not restrain the component",
            model="fe", dataset="/K",
        ) from None
    fixed = normal_modes(M[o], K_oo, n_modes=n_modes, fmax=fmax)
    if fixed.n_rigid:
        raise NumericalError(
            f"the fixed-interface problem has {fixed.n_rigid} rigid modes: the boundary DOFs "
            "do not restrain the component", model="fe", dataset="/K",
        )
    lam = fixed.omega**2
    Phi = _canonical_modes(lam, fixed.Phi)
    n_i = lam.size
    T = np.zeros((n, n_i + boundary.size))
    T[interior, :n_i] = Phi
    T[interior, n_i:] = G
    T[boundary, n_i:] = np.eye(boundary.size)
    M_c = T.T @ (M @ T)
    K_bb = as_dense(K[np.ix_(boundary, boundary)]) + K_ob.T @ G
    K_c = la.block_diag(np.diag(lam), (K_bb + K_bb.T) / 2)
    zeta_i = _damping_ratios(zeta, n_i)
    recovery: dict[str, Recovery] = {}
    if outputs is not None and len(outputs):
        outputs = np.asarray(outputs, dtype=np.int64)
        require_indices(outputs, n, "outputs")
        labels = tuple(output_labels) or tuple(f"dof {k}" for k in outputs)
        recovery = {
            "dtm": Recovery(matrix=T[outputs], on="d", labels=labels),
            "atm": Recovery(matrix=T[outputs], on="a", labels=labels),
        }
    cb = CraigBampton(M=(M_c + M_c.T) / 2, K=K_c, n_modes=n_i, zeta=zeta_i, recovery=recovery)
    check_craig_bampton(cb)
    _check_rigid_body_motion(K, T, cb)
    return cb


def _damping_ratios(zeta: float | NDArray[np.float64], n_i: int) -> NDArray[np.float64]:
    """``zeta`` as one ratio per mode (n_i,)."""
    ratios = np.asarray(zeta, dtype=float)
    if ratios.ndim > 1 or (ratios.ndim == 1 and ratios.size != n_i):
        raise fault("zeta", f"has {ratios.size} ratios for {n_i} modes")
    return np.broadcast_to(ratios, (n_i,)).copy()


def _check_rigid_body_motion(K: Matrix, T: NDArray[np.float64], cb: CraigBampton) -> None:
    """Each rigid-body motion of ``K_bb``, mapped by ``T``, must strain nothing in ``K``."""
    R = rigid_body_modes(cb.K[cb.n_modes :, cb.n_modes :], float(np.max(np.abs(cb.K))))
    if R.size == 0:
        return
    U = T[:, cb.n_modes :] @ R
    force = K @ U
    scale = float(np.max(np.abs(K.data if sp.issparse(K) else K))) * float(np.max(np.abs(U)))
    worst = float(np.max(np.abs(force)))
    if worst > STRAIN_RTOL * scale:
        raise NumericalError(
            f"a rigid-body mode of K_bb strains the FE model (max|K u_rb| = {worst:.3g}):"
            " the constraint modes do not reproduce rigid-body motion",
            model="fe", dataset="/K",
        )


