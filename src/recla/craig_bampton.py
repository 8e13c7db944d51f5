"""Craig-Bampton reduction of a component, and the checks a CB model must pass.

A component with interior DOFs ``o`` and boundary DOFs ``b`` is reduced by::

    u = [u_o; u_b] = [[Phi, G], [0, I]] [q; u_b],    G = -K_oo^-1 K_ob

where ``Phi`` (n_o, n_i) holds the fixed-interface modes and ``G`` (n_o, n_b) the constraint
modes. The reduced matrices (METHOD.md, Eq. 4-5) are::

    M_c = [[m_i, M_ib], [M_ib^T, M_bb]],    K_c = [[k_i, 0], [0, K_bb]]

with ``m_i = I`` and ``k_i = diag(omega_i^2)`` for mass-normalised modes. ``K_bb`` is the Guyan
boundary stiffness; its null space holds the component's rigid-body motions.

Mode bases are made canonical (see :func:`canonical_basis`), so that two components reduced
independently, before and after a stiffness change, put the same shape in the same slot with
the same sign. Without it a degenerate pair (bending in X and in Y) comes out in an arbitrary
rotation, and mode-by-mode reanalysis (slot k replaces slot k) compares unrelated shapes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import (
    InputError,
    Matrix,
    as_dense,
    require_finite,
    require_indices,
    require_semidefinite,
    require_shape,
    require_structural_pair,
)
from recla.modal import normal_modes

MASS_NORMAL_TOL = 1e-6
"""Largest ``max|M_qq - I|`` accepted as mass-normalised."""

CB_RTOL = 1e-8
"""Largest relative size of the CB stiffness terms that must vanish (``K_qb``, off-diagonal
``K_qq``), relative to ``max|K|``."""

RIGID_RTOL = 1e-8
"""Eigenvalues of ``K_bb`` below this fraction of the largest one are rigid-body modes."""

CLUSTER_RTOL = 1e-8
"""Eigenvalues this close (relative) form one degenerate cluster."""

ALIGN_RTOL = 1e-6
"""Rows of a mode block smaller than this fraction of its largest entry do not fix its basis."""

Quantity = Literal["d", "v", "a"]


@dataclass(frozen=True, eq=False)
class Recovery:
    """An output transformation matrix (DTM, ATM, LTM, ...).

    Attributes
    ----------
    matrix : ndarray, shape (n_r, n_c)
        Maps the CB coordinates' response ``on`` to ``n_r`` outputs.
    on : {"d", "v", "a"}
        The response vector the matrix multiplies.
    labels : tuple of str
        One label per row (may be empty).
    """

    matrix: NDArray[np.float64]
    on: Quantity
    labels: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class FEComponent:
    """A component's physical model before reduction (the FE component file).

    Attributes
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        Mass (kg) and stiffness (N/m), constraints applied.
    boundary : ndarray of int, shape (n_b,)
        Interface DOFs, in the order of the boundary coordinates ``u_b``.
    outputs : ndarray of int, shape (n_o,)
        DOFs whose displacement and acceleration recovery matrices the reduction writes.
    output_labels : tuple of str
        Labels of ``outputs`` (may be empty).
    """

    M: Matrix
    K: Matrix
    boundary: NDArray[np.int64]
    outputs: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    output_labels: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class CraigBampton:
    """A component in Craig-Bampton form, coordinates ``p = [q; u_b]``.

    Attributes
    ----------
    M, K : ndarray, shape (n_c, n_c)
        CB mass and stiffness, modal coordinates first.
    n_modes : int
        n_i, the number of fixed-interface modes.
    zeta : ndarray, shape (n_i,)
        Damping ratios of the fixed-interface modes.
    recovery : mapping of str to Recovery
        Output transformations, by name.
    """

    M: NDArray[np.float64]
    K: NDArray[np.float64]
    n_modes: int
    zeta: NDArray[np.float64]
    recovery: Mapping[str, Recovery] = field(default_factory=dict)

    @property
    def n_c(self) -> int:
        """Number of CB coordinates, n_i + n_b."""
        return int(self.M.shape[0])

    @property
    def n_b(self) -> int:
        """Number of boundary DOFs."""
        return self.n_c - self.n_modes

    @property
    def k_i(self) -> NDArray[np.float64]:
        """Modal stiffnesses ``diag(K_qq)`` (rad^2/s^2 for unit modal mass)."""
        return np.diag(self.K)[: self.n_modes].copy()

    @property
    def omega(self) -> NDArray[np.float64]:
        """Fixed-interface circular frequencies (rad/s), ``sqrt(k_i / m_i)``."""
        m_i = np.diag(self.M)[: self.n_modes]
        return np.sqrt(self.k_i / m_i)

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Fixed-interface frequencies (Hz)."""
        return self.omega / (2 * np.pi)

    @property
    def C(self) -> NDArray[np.float64]:
        """Modal damping ``C_c = [[diag(2 zeta_i omega_i m_i), 0], [0, 0]]`` (N s/m)."""
        C = np.zeros_like(self.M)
        i = np.arange(self.n_modes)
        C[i, i] = 2 * self.zeta * self.omega * np.diag(self.M)[: self.n_modes]
        return C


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
    condensation in :func:`recla.modal.normal_modes`: the fixed-interface problem has as many
    modes as ``M_oo`` has rank, and each mode carries its statically slaved rotations. ``K_c`` is
    assembled from its closed form, ``blkdiag(diag(omega^2), K_bb + K_bo G)``; ``M_c`` is
    ``T^T M T``. The model is checked before it is returned, including that every rigid-body
    motion of ``K_bb`` is a rigid-body motion of the physical model.
    """
    n = require_structural_pair(M, K, "FE")
    boundary = np.asarray(boundary, dtype=np.int64)
    require_indices(boundary, n, "boundary")
    interior = np.setdiff1d(np.arange(n), boundary)
    M = sp.csr_array(M) if sp.issparse(M) else np.asarray(M, dtype=float)
    K = sp.csr_array(K) if sp.issparse(K) else np.asarray(K, dtype=float)
    o, b = np.ix_(interior, interior), np.ix_(interior, boundary)
    K_oo, K_ob = K[o], as_dense(K[b])
    try:
        G = -_solve(K_oo, K_ob)
    except (la.LinAlgError, RuntimeError):
        raise InputError(
            "FE/K", "K_oo is singular: the boundary DOFs do not restrain the component"
        ) from None
    fixed = normal_modes(M[o], K_oo, n_modes=n_modes, fmax=fmax)
    if fixed.n_rigid:
        raise InputError("FE/K", f"the fixed-interface problem has {fixed.n_rigid} rigid modes")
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
    zeta_i = np.broadcast_to(np.asarray(zeta, dtype=float), (n_i,)).copy()
    recovery: dict[str, Recovery] = {}
    if outputs is not None and len(outputs):
        outputs = np.asarray(outputs, dtype=np.int64)
        require_indices(outputs, n, "outputs")
        labels = tuple(output_labels) or tuple(f"dof {k}" for k in outputs)
        recovery = {
            "dtm": Recovery(T[outputs], "d", labels),
            "atm": Recovery(T[outputs], "a", labels),
        }
    cb = CraigBampton((M_c + M_c.T) / 2, K_c, n_i, zeta_i, recovery)
    check_craig_bampton(cb, "component")
    _check_rigid_body_motion(K, T, cb)
    return cb


def rigid_body_modes(K_bb: NDArray[np.float64], scale: float) -> NDArray[np.float64]:
    """Orthonormal basis (n_b, n_r) of the null space of the boundary stiffness ``K_bb``.

    Eigenvalues below ``RIGID_RTOL * scale`` count as zero; ``scale`` is that of the whole CB
    stiffness, because a statically determinate ``K_bb`` is nothing but rounding noise.
    """
    if K_bb.size == 0:
        return np.zeros((0, 0))
    lam, V = la.eigh(K_bb)
    return V[:, np.abs(lam) <= RIGID_RTOL * scale]


def _check_rigid_body_motion(K: Matrix, T: NDArray[np.float64], cb: CraigBampton) -> None:
    """Each rigid-body motion of ``K_bb``, mapped by ``T``, must strain nothing in ``K``."""
    R = rigid_body_modes(cb.K[cb.n_modes :, cb.n_modes :], float(np.max(np.abs(cb.K))))
    if R.size == 0:
        return
    U = T[:, cb.n_modes :] @ R
    force = K @ U
    scale = float(np.max(np.abs(K.data if sp.issparse(K) else K))) * float(np.max(np.abs(U)))
    worst = float(np.max(np.abs(force)))
    if worst > 1e-6 * scale:
        raise InputError(
            "component/K_bb",
            f"a rigid-body mode of K_bb strains the FE model (max|K u_rb| = {worst:.3g}):"
            " the constraint modes do not reproduce rigid-body motion",
        )


def check_craig_bampton(cb: CraigBampton, where: str = "component") -> None:
    """Check that ``cb`` is a valid Craig-Bampton model; raise InputError naming what fails.

    Checks, in this order so that the message names the first real defect: ``M`` and ``K``
    square, finite and symmetric; ``M_qq = I`` (mass-normalised modes); ``K_qq`` diagonal with
    positive entries; ``K_qb = 0``; ``M`` and ``K_bb`` positive semidefinite (with the checks
    above, so is ``K``); at most six rigid-body modes in ``K_bb``, each carrying mass; damping
    ratios and recovery matrices of the right shape.
    """
    n_c = require_structural_pair(cb.M, cb.K, where, definite=False)
    n_i = cb.n_modes
    if not 0 <= n_i <= n_c:
        raise InputError(f"{where}/@n_modes", f"is {n_i}, outside [0, {n_c}]")
    M, K = cb.M, cb.K
    scale = float(np.max(np.abs(K))) or 1.0
    deviation = float(np.max(np.abs(M[:n_i, :n_i] - np.eye(n_i)), initial=0.0))
    if deviation > MASS_NORMAL_TOL:
        raise InputError(
            f"{where}/M", f"modes are not mass-normalised: max|M_qq - I| = {deviation:.3g}"
        )
    K_qq = K[:n_i, :n_i]
    off = float(np.max(np.abs(K_qq - np.diag(np.diag(K_qq))), initial=0.0))
    if off > CB_RTOL * scale:
        raise InputError(f"{where}/K", f"K_qq is not diagonal: max off-diagonal {off:.3g}")
    K_qb = float(np.max(np.abs(K[:n_i, n_i:]), initial=0.0))
    if K_qb > CB_RTOL * scale:
        raise InputError(f"{where}/K", f"K_qb is not zero: max|K_qb| = {K_qb:.3g}")
    k_i = np.diag(K_qq)
    if np.any(k_i <= 0):
        k = int(np.argmax(k_i <= 0))
        raise InputError(f"{where}/K", f"fixed-interface mode {k} has stiffness {k_i[k]:.3g} <= 0")
    require_semidefinite(M, f"{where}/M")
    require_semidefinite(K[n_i:, n_i:], f"{where}/K_bb", scale=scale)
    R = rigid_body_modes(K[n_i:, n_i:], scale)
    if R.shape[1] > 6:
        raise InputError(
            f"{where}/K", f"K_bb has {R.shape[1]} rigid-body modes; a body has at most 6"
        )
    if R.size:
        rigid_mass = la.eigvalsh(R.T @ M[n_i:, n_i:] @ R)
        if rigid_mass[0] <= MASS_NORMAL_TOL * max(float(rigid_mass[-1]), 0.0):
            raise InputError(f"{where}/M", "a rigid-body mode of K_bb carries no mass")
    require_shape(cb.zeta, (n_i,), f"{where}/zeta")
    require_finite(cb.zeta, f"{where}/zeta")
    if np.any(cb.zeta < 0):
        raise InputError(f"{where}/zeta", "has negative damping ratios")
    for name, rec in cb.recovery.items():
        at = f"{where}/recovery/{name}"
        require_shape(rec.matrix, (None, n_c), f"{at}/matrix")
        require_finite(rec.matrix, f"{at}/matrix")
        if rec.on not in ("d", "v", "a"):
            raise InputError(f"{at}/@on", f"is {rec.on!r}; expected 'd', 'v' or 'a'")
        if rec.labels and len(rec.labels) != rec.matrix.shape[0]:
            raise InputError(
                f"{at}/labels", f"has {len(rec.labels)} labels for {rec.matrix.shape[0]} rows"
            )
