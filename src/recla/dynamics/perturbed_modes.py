"""Complex modes of a lightly damped modal system by refinement from the undamped modes.

:func:`perturbed_modes` solves ``(lam^2 I + lam C + W) x = 0`` (``W`` diagonal, ``C`` full
and symmetric) for the ``ne`` eigenpairs with ``Im lam > 0`` by an iteration made of matrix
products, started from each mode's own damping; :func:`recla.dynamics.complex_modes.
complex_modes` uses it in place of a dense ``dgeev`` of the ``2 ne x 2 ne`` state matrix and
falls back to ``dgeev`` whenever it declines (returns ``None``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.csgraph import connected_components

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]
AnyArray = NDArray[Any]  # complex64 or complex128: the working precision

CLUSTER_COUPLING = 0.2
"""Two modes whose first-order mixing ``|lam_j c_ij / q_i(lam_j)|`` exceeds this join one
cluster, solved together by a small dense eigen-solution."""

MAX_CLUSTER = 64
"""A cluster larger than this (a dense band of strongly coupled modes) declines the path."""

UNDERDAMPED = 0.9
"""Each mode's own damping must be below this fraction of critical (``c_jj < 2 w_j``)."""

IMAG_MARGIN = 0.05
"""Every eigenvalue must keep ``Im lam`` above this fraction of ``|lam|``, else decline."""

MAX_ITER = 12
"""Refinements before the path declines."""

RITZ_STEPS = 2
"""The first refinements solve each cluster by Rayleigh-Ritz; later ones treat its modes as
the others (their splitting then resolved)."""

SINGLE_UNTIL = 1e-2
"""Refinements run in single precision while the largest correction exceeds this."""

MIXED_UNTIL = 1e-6
"""Then the residual in double precision and its products in single, while the largest
correction exceeds this; then all in double precision."""

RESIDUAL_RTOL = 256 * np.finfo(float).eps
"""Accept when every ``||A u_j - lam_j u_j|| <= RESIDUAL_RTOL ||A||_1 ||u_j||``."""


def perturbed_modes(W: Array, C: Array) -> tuple[CArray, CArray] | None:
    """The eigenpairs with ``Im lam > 0`` of ``lam^2 x + lam C x + W x = 0``, or ``None``.

    Parameters
    ----------
    W : (ne,) array
        Modal stiffnesses ``omega^2``, all > 0.
    C : (ne, ne) array
        Modal damping, symmetric.

    Returns
    -------
    (lam, X) or None
        ``lam`` (ne,) complex eigenvalues and ``X`` (ne, ne) their unit eigenvectors (columns),
        or ``None`` when the path declines: a mode near critical damping, a cluster larger
        than :data:`MAX_CLUSTER`, an eigenvalue near the real axis, a diverging or stalled
        iteration. The residual test of the state-space form is the acceptance criterion.

    Notes
    -----
    *Start.* With ``C = diag(c) + F``, each mode alone has ``q_j(lam) = lam^2 + c_jj lam +
    w_j^2 = 0``, ``lam_j = -c_jj / 2 + i sqrt(w_j^2 - c_jj^2 / 4)``, ``x_j = e_j``. To first
    order the coupling mixes ``e_i`` into ``x_j`` by ``-lam_j c_ij / q_i(lam_j)``; where that
    exceeds :data:`CLUSTER_COUPLING` (close frequencies) modes ``i`` and ``j`` are put in one
    cluster (connected components of the graph of such pairs).

    *Refinement.* For the current ``X``, ``Lambda``, the residual ``R = W X + C X Lambda +
    X Lambda^2`` is projected on the current modes, ``P = X^T R`` (for symmetric ``C`` the
    left eigenvectors of the quadratic problem are the right ones, transposed without
    conjugation). The linearised equation for ``x_j + dx_j``, ``lam_j + d_j`` is
    ``Q(lam_j) dx_j + Q'(lam_j) x_j d_j = -r_j``; writing ``dx_j = sum_i x_i e_ij`` and
    keeping only the diagonal of ``x_i^T Q(lam_j) x_k`` gives the Newton-like corrections

        e_ij = -P_ij / (x_i^T Q(lam_j) x_i),    d_j = -P_jj / (x_j^T Q'(lam_j) x_j),

    all at once: one real product ``C X`` (the complex array viewed as its interleaved real
    form) and two complex ``ne^3`` products, ``X^T R`` and ``X E``. For exact eigenpairs the
    neglected part is ``x_i^T Q(lam_j) x_k = (lam_j - lam_i)(lam_j - lam_k) x_i^T x_k``
    (from ``x_i^T ((lam_i + lam_k) I + C) x_k = 0``), small with the non-orthogonality
    ``x_i^T x_k`` of the modes: the error falls by about the square while it exceeds that
    mixing and by a factor of about 100 per step below it (measured at ``ne = 500``). The
    scheme follows the idea of iterative perturbation theory for nearly diagonal matrices
    (Kenmoe et al. 2020, "A fast method for computing eigenvectors of nearly diagonal
    matrices"), applied to the quadratic problem directly, with Newton's corrections in place
    of the fixed-point map, so that close frequencies need the clusters below, not more steps.

    *Clusters.* Within a cluster the first-order denominators are small: for the first
    :data:`RITZ_STEPS` steps ``e_ij`` is set to zero there and the cluster's modes are
    replaced by the Rayleigh-Ritz solution of the problem projected on their span ``V``,
    ``theta^2 V^T V + theta V^T C V + V^T W V`` (a companion eigen-solution of size ``2 k``,
    frequency-scaled, batched over clusters of one size; the ``k`` values of largest
    imaginary part are kept, and must be the only ones above the real axis). The first such
    step, on ``V = I[:, cluster]``, is the exact solution of the cluster's own block, and that
    step's products are block-diagonal ones. Afterwards the cluster's splitting is resolved and
    its modes are corrected like the others; a correction above 1 declines the path.

    *Precision.* While the largest correction exceeds :data:`SINGLE_UNTIL` everything runs in
    single precision (half the time; the residual's rounding there, about ``1e-7 w^2`` from
    the cancellation of terms of size ``w^2``, caps the corrections' accuracy near ``1e-4``).
    Then the residual is formed in double precision and only its products (``X^T R``, ``X E``)
    in single, which costs each correction a relative error of about ``1e-7``, not an
    absolute floor, until it falls below :data:`MIXED_UNTIL`; then all in double precision.
    Measured at ``ne = 500``: 0.48 s of CPU against 0.53 s with no mixed phase, 1.9 s for
    ``dgeev``.

    *Acceptance.* In state form ``u_j = [sigma x_j; lam_j x_j]`` the residual ``A u_j -
    lam_j u_j`` is exactly ``[0; -r_j]``; every mode must reach ``||r_j|| <=``
    :data:`RESIDUAL_RTOL` ``||A||_1 ||u_j||``, the backward error ``dgeev`` attains, within
    :data:`MAX_ITER` steps.
    """
    with np.errstate(all="ignore"):  # a zero or overflowing denominator declines below
        return _refine(W, C)


def _refine(W: Array, C: Array) -> tuple[CArray, CArray] | None:
    """:func:`perturbed_modes` without floating-point warnings."""
    ne = W.size
    if ne == 0 or W.min() <= 0:
        return None
    order = np.argsort(W, kind="stable")  # clusters become runs of consecutive modes
    W, C = W[order], C[np.ix_(order, order)]
    c = np.diag(C).copy()
    if np.any(c >= 2 * UNDERDAMPED * np.sqrt(W)) or np.any(c < 0):
        return None
    lam = -c / 2 + 1j * np.sqrt(W - c * c / 4)
    runs = _clusters(W, C, lam)
    if any(b - a > MAX_CLUSTER for a, b in runs):
        return None
    a_norm = float(np.sqrt(W.max()) + np.abs(C).sum(axis=0).max())
    X: CArray = np.eye(ne, dtype=np.complex128)
    phase, first, ritz = "single", True, RITZ_STEPS
    C32, W32 = C.astype(np.float32), W.astype(np.float32)
    for _ in range(MAX_ITER):
        X /= np.linalg.norm(X, axis=0)
        # the residual's precision (cancellation of terms of size w^2), then the products'
        Xr: AnyArray = X.astype(np.complex64) if phase == "single" else X
        Cr: AnyArray = C32 if phase == "single" else C
        Wr: AnyArray = W32 if phase == "single" else W
        # C X as one real product: a complex array's memory is its interleaved real form
        CX: AnyArray = Cr.astype(Xr.dtype) if first else (Cr @ Xr.view(Cr.dtype)).view(Xr.dtype)
        if ritz > 0 and not _ritz(Xr, CX, lam, W, runs):
            return None
        lr: AnyArray = lam.astype(Xr.dtype)
        R = Wr[:, None] * Xr
        R += CX * lr
        R += Xr * (lr * lr)
        if phase != "single":
            u_norm = np.sqrt(W + np.abs(lam) ** 2)  # ||[sigma x; lam x]|| for unit x
            if np.all(np.linalg.norm(R, axis=0) <= RESIDUAL_RTOL * a_norm * u_norm):
                back = np.empty_like(order)
                back[order] = np.arange(ne)
                return lam[back], X[np.ix_(back, back)]
        if phase == "mixed":
            Xp, R, CX = (x.astype(np.complex64) for x in (Xr, R, CX))
            Wp: AnyArray = W32
        else:
            Xp, Wp = Xr, Wr
        lw: AnyArray = lam.astype(Xp.dtype)
        P = _block_product(Xp.T, R, runs) if first else Xp.T @ R
        g = np.einsum("ij,ij->j", Xp, Xp)
        cc = np.einsum("ij,ij->j", Xp, CX)
        ww = np.einsum("ij,ij->j", Xp, Wp[:, None] * Xp)
        delta = -np.diag(P) / (2 * lw * g + cc)
        D = np.multiply.outer(g, lw * lw)
        D += np.multiply.outer(cc, lw)
        D += ww[:, None]
        np.fill_diagonal(D, 1.0)
        if ritz > 0:
            for a, b in runs:
                D[a:b, a:b] = 1.0
        E = np.divide(P, D, out=P)
        E *= -1.0
        np.fill_diagonal(E, 0.0)
        if ritz > 0:
            for a, b in runs:
                E[a:b, a:b] = 0.0
        step = float(np.abs(E).max(initial=0.0))
        if not np.isfinite(step) or step > 1.0:
            return None
        X = Xr.astype(np.complex128) + (_block_product(Xp, E, runs) if first else Xp @ E)
        first, ritz = False, ritz - 1
        lam = lam + delta
        if np.any(lam.imag <= IMAG_MARGIN * np.abs(lam)):
            return None
        if phase == "single" and step < SINGLE_UNTIL:
            phase = "mixed"
        if phase == "mixed" and step < MIXED_UNTIL:
            phase = "double"
    return None


def _block_product(B: AnyArray, R: AnyArray, runs: list[tuple[int, int]]) -> AnyArray:
    """``B @ R`` for ``B`` the identity but for the diagonal blocks of ``runs`` (the modes
    after the first Rayleigh-Ritz step)."""
    out = R.copy()
    for a, b in runs:
        out[a:b] = B[a:b, a:b] @ R[a:b]
    return out


def _clusters(W: Array, C: Array, lam: CArray) -> list[tuple[int, int]]:
    """The clusters of strongly mixed modes (see :func:`perturbed_modes`), for ``W``
    ascending, widened to runs ``[a, b)`` of consecutive modes and merged where they overlap."""
    q = lam[None, :] ** 2 + lam[None, :] * np.diag(C)[:, None] + W[:, None]
    np.fill_diagonal(q, 1.0)
    mixing = np.abs(lam[None, :] * C) / np.abs(q)
    mixing[np.isnan(mixing)] = np.inf  # 0 / 0: one frequency and damping, kept together
    np.fill_diagonal(mixing, 0.0)
    strong = sp.csr_matrix(np.maximum(mixing, mixing.T) > CLUSTER_COUPLING)
    _, label = connected_components(strong, directed=False)
    index = np.arange(W.size)
    first = np.full(label.max() + 1, W.size)
    last = np.full(label.max() + 1, -1)
    np.minimum.at(first, label, index)
    np.maximum.at(last, label, index)
    runs: list[tuple[int, int]] = []
    for a, b in sorted(zip(first.tolist(), (last + 1).tolist(), strict=True)):
        if b - a < 2:
            continue
        if runs and a < runs[-1][1]:
            runs[-1] = (runs[-1][0], max(b, runs[-1][1]))
        else:
            runs.append((a, b))
    return runs


def _ritz(X: AnyArray, CX: AnyArray, lam: CArray, W: Array, runs: list[tuple[int, int]]
          ) -> bool:
    """Replace each run's modes in ``X``, ``C X``, ``lam`` by its Rayleigh-Ritz pairs (in
    place): the projections of every run from three products, the small eigen-solutions of
    runs of one length at once; ``False`` when a run's ``k`` wanted values are not separated
    from the rest."""
    if not runs:
        return True
    cols = np.concatenate([np.arange(a, b) for a, b in runs])
    V, CV = X[:, cols], CX[:, cols]
    Vt = V.T
    gm, gc, gk = Vt @ V, Vt @ CV, Vt @ (W[:, None].astype(V.real.dtype) * V)
    Y = np.zeros((cols.size, cols.size), dtype=np.complex128)
    lengths = np.array([b - a for a, b in runs], dtype=np.intp)
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    for k in np.unique(lengths).tolist():
        index = offsets[lengths == k][:, None] + np.arange(k)  # (nb, k) into cols
        block = (index[:, :, None], index[:, None, :])
        m, cm, km = gm[block], gc[block], gk[block]
        s = np.sqrt(np.abs(np.einsum("bii->bi", km) / np.einsum("bii->bi", m)).mean(axis=1))
        s = s[:, None, None]  # theta = s mu: the frequency scaling of each run
        companion = np.zeros((index.shape[0], 2 * k, 2 * k), dtype=np.complex128)
        companion[:, :k, k:] = np.eye(k)
        try:
            companion[:, k:] = np.linalg.solve(m, np.concatenate([-km / s**2, -cm / s], axis=2))
            mu, Z = np.linalg.eig(companion)
        except np.linalg.LinAlgError:
            return False
        pick = np.argsort(-mu.imag, axis=1)
        mu = np.take_along_axis(mu, pick, axis=1)
        if not (np.all(mu[:, k - 1].imag > 0) and np.all(mu[:, k].imag <= 0)):
            return False
        Y[block] = np.take_along_axis(Z[:, :k], pick[:, None, :k], axis=2)
        lam[cols[index]] = mu[:, :k] * s[:, :, 0]
    VY = V @ Y.astype(V.dtype)
    norm = np.linalg.norm(VY, axis=0)
    X[:, cols] = VY / norm
    CX[:, cols] = (CV @ Y.astype(V.dtype)) / norm
    return True
