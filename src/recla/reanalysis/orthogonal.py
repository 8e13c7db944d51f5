"""Well-conditioned Ritz bases: blocks of vectors made orthonormal in an energy metric.

A reanalysis basis is built from blocks whose system vectors are known only through their
Gram matrices (the package gives the system's mass and stiffness in the basis, never the
vectors themselves). :func:`orthogonal_blocks` turns raw blocks into an orthonormal basis
block by block (Gram-Schmidt with block eigen-decompositions), and drops, within each new
block, only the directions that the blocks before it already span. The first block is kept
whole, so the span always contains it: an enriched basis always contains the package's modes.

Dropping a whole eigen-direction of the combined Gram matrix instead (as a symmetric
orthonormalisation would) can remove a direction of the first block itself: a system mode
that is nearly a fixed-interface component mode has a small main-structure part, and the
combination "mode minus its component part" is nearly zero. Removing it clamps the boundary
of that mode. On the real model (pyyeti's outboard on its inboard) that made enrichment worse
than the paper's methods (3.3 % against 1.7 % element-force error at 21 modes); keeping the
first block whole gives 0.2 %.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.tolerances import CARRIED_NOISE_FACTOR, ENRICH_NOISE_FACTOR, ENRICH_RTOL


def orthogonal_blocks(
    N: NDArray[np.float64], blocks: Sequence[NDArray[np.int64]],
    floor: float | Sequence[float] = 0.0, rtol: Sequence[float] | None = None,
    deferred: Collection[int] = (),
) -> tuple[NDArray[np.float64], list[int]]:
    """An ``N``-orthogonal basis of the raw columns, block by block.

    Parameters
    ----------
    N : ndarray, shape (n, n)
        Gram matrix of the raw columns in a positive definite metric (symmetric,
        semidefinite up to rounding).
    blocks : sequence of int arrays
        Raw column indices of each block, in order. The first block must be ``N``-orthogonal
        already (diagonal ``N``); it is kept whole.
    floor : float or sequence of float
        A least noise for every block, or one per block after the first (see Notes); 0 lets
        each block judge by its own Gram matrix (docs/accuracy.md, "A fragile block", has
        what a floor from the whole ``N`` did). The methods give one only to the residual
        vectors' second block, from the unit roundoff of its data
        (:data:`~recla.tolerances.ROUNDOFF_NOISE_FACTOR`).
    rtol : sequence of float, optional
        The least energy norm of a direction, per block after the first; by default
        :data:`~recla.tolerances.ENRICH_RTOL` for every one.
    deferred : collection of int
        Blocks (their index in ``blocks``) whose directions that only the carried-noise rule
        drops are kept for the end instead (Notes). The methods defer the residual vectors'
        first block where their second follows it.

    Returns
    -------
    T : ndarray, shape (n, k)
        New basis vectors as combinations of the raw columns: ``T^T N T`` is the identity
        on every block after the first and ``N`` restricted to the first block on it.
    sizes : list of int
        How many columns of ``T`` each block contributes.

    Notes
    -----
    Block ``b`` is orthogonalised against everything before it, ``Y_perp = Y - T c`` with
    ``c = (T^T N T)^-1 T^T N Y``; its own Gram matrix ``G = Y^T N Y - (T^T N Y)^T c`` is
    scaled to unit diagonal and decomposed, ``G = W diag(mu) W^T``; a raw column whose own
    norm ``Y^T N Y`` is not positive spans nothing and gets ``mu = 0``. Directions with ``mu``
    below :data:`~recla.tolerances.ENRICH_RTOL`, or below
    :data:`~recla.tolerances.ENRICH_NOISE_FACTOR` times the most negative ``mu`` (a Gram
    matrix cannot be indefinite, so that is the rounding level of the data), are already in
    the span and are dropped; the others are scaled to unit norm.

    A block that later blocks follow is cut harder, so as not to hand them its rounding
    (:func:`orthogonal_block`, Notes). In a ``deferred`` block the directions that only
    that harder cut drops are not lost: they are orthogonalised after every block, against
    the whole basis, where no block inherits their rounding, and kept as a last block keeps
    its own, above :data:`~recla.tolerances.ENRICH_NOISE_FACTOR` times the larger of their
    block's rounding level and theirs (:func:`orthogonal_combinations`). The span is the
    same wherever the harder cut drops nothing.
    """
    first = np.asarray(blocks[0], dtype=np.int64)
    T = np.zeros((N.shape[0], first.size))
    T[first, np.arange(first.size)] = 1.0
    gram = N[np.ix_(first, first)]
    sizes = [first.size]
    rtols = [ENRICH_RTOL] * (len(blocks) - 1) if rtol is None else list(rtol)
    floors = ([float(floor)] * (len(blocks) - 1) if isinstance(floor, (int, float))
              else [float(f) for f in floor])
    last = len(blocks) - 1
    later: list[tuple[int, NDArray[np.float64], float, float]] = []
    for b, (block, least, noise) in enumerate(zip(blocks[1:], rtols, floors, strict=True),
                                              start=1):
        cols = np.asarray(block, dtype=np.int64)
        if b in deferred and b < last:
            every, mu, kept_mu = orthogonal_combinations(N, T, gram, _selection(N, cols),
                                                         noise, least)
            nu = max(-float(mu.min(initial=0.0)), 0.0, noise)
            carried = kept_mu > ENRICH_NOISE_FACTOR * CARRIED_NOISE_FACTOR * nu
            columns = every[:, carried]
            later.append((b, every[:, ~carried], nu, least))
        else:
            columns, _ = orthogonal_block(N, T, gram, cols, noise, least, carried=b < last)
        T = np.hstack([T, columns])
        gram = la.block_diag(gram, np.eye(columns.shape[1]))
        sizes.append(int(columns.shape[1]))
    for b, Y, nu, least in later:
        columns, _, _ = orthogonal_combinations(N, T, gram, Y, nu, least)
        T = np.hstack([T, columns])
        gram = la.block_diag(gram, np.eye(columns.shape[1]))
        sizes[b] += int(columns.shape[1])
    return T, sizes


def orthogonal_block(
    N: NDArray[np.float64], T: NDArray[np.float64], gram: NDArray[np.float64],
    cols: NDArray[np.int64], floor: float = 0.0, rtol: float | None = None,
    carried: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One block of :func:`orthogonal_blocks`: the raw columns ``cols`` made ``N``-orthonormal
    and orthogonal to the basis ``T`` so far (``gram = T^T N T``).

    ``carried`` says that later blocks will be orthogonalised against this one: its noise
    then counts :data:`~recla.tolerances.CARRIED_NOISE_FACTOR` times more (Notes).

    Returns
    -------
    columns : ndarray, shape (n, k)
        The block's new basis vectors, as combinations of the raw columns.
    mu : ndarray, shape (cols.size,)
        Its Gram matrix's Jacobi-scaled eigenvalues, ascending; the ``k`` kept are those
        above ``rtol`` (by default :data:`~recla.tolerances.ENRICH_RTOL`) and above
        :data:`~recla.tolerances.ENRICH_NOISE_FACTOR` times the larger of ``-mu[0]`` and
        ``floor`` (a least noise: in the library's methods the residual vectors' second
        block's, from its data's unit roundoff, and 0 for every other block), times
        :data:`~recla.tolerances.CARRIED_NOISE_FACTOR` where ``carried``.

    Notes
    -----
    A kept direction of Jacobi-scaled norm ``mu`` is scaled by ``1 / sqrt(mu)``, so the
    block's rounding ``nu = -mu[0]`` reaches its Gram entries with later blocks amplified to
    about ``nu / mu``: a later block takes that for its own rounding level, and its noise rule
    then drops the very directions it was built for. Kept only above
    ``ENRICH_NOISE_FACTOR * CARRIED_NOISE_FACTOR * nu``, a direction hands the later blocks at
    most ``1e-4`` of noise. An exact package has ``nu = 0`` here, and loses nothing.
    """
    factor = CARRIED_NOISE_FACTOR if carried else 1.0
    columns, mu, _ = orthogonal_combinations(N, T, gram, _selection(N, cols), floor, rtol,
                                             factor)
    return columns, mu


def _selection(N: NDArray[np.float64], cols: NDArray[np.int64]) -> NDArray[np.float64]:
    """The raw columns ``cols`` as combinations of all of them: unit vectors (n, cols.size)."""
    E = np.zeros((N.shape[0], cols.size))
    E[cols, np.arange(cols.size)] = 1.0
    return E


def orthogonal_combinations(
    N: NDArray[np.float64], T: NDArray[np.float64], gram: NDArray[np.float64],
    Y: NDArray[np.float64], floor: float = 0.0, rtol: float | None = None,
    factor: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Combinations ``Y`` (n, m) of the raw columns made ``N``-orthonormal and orthogonal to
    ``T``: :func:`orthogonal_block` for any combinations, ``factor`` its carried factor.

    Returns
    -------
    columns : ndarray, shape (n, k)
        The new basis vectors, in ascending order of their Jacobi-scaled norm.
    mu : ndarray, shape (m,)
        The Jacobi-scaled eigenvalues of ``Y``'s Gram matrix after ``T``, ascending.
    kept_mu : ndarray, shape (k,)
        Those of the directions kept, the columns' own.
    """
    NY = N @ Y
    cross = T.T @ NY
    coef = la.solve(gram, cross, assume_a="sym") if T.shape[1] else cross
    own = Y.T @ NY
    G = own - cross.T @ coef
    # A column of no positive norm in a semidefinite metric is rounding (a residual vector
    # of a rounded package whose mass came out negative): it spans nothing, and scaling it
    # to unit diagonal would blow its rounding up to the whole block's noise.
    positive = np.diag(own) > 0
    d = np.where(positive, np.sqrt(np.abs(np.diag(own))), 1.0)
    S = (G + G.T) / 2 / np.outer(d, d)
    S[~positive] = 0.0
    S[:, ~positive] = 0.0
    mu, W = la.eigh(S)
    noise = max(-float(mu.min(initial=0.0)), 0.0, floor)
    keep = mu > max(ENRICH_RTOL if rtol is None else rtol, ENRICH_NOISE_FACTOR * factor * noise)
    W = (W[:, keep] / np.sqrt(mu[keep])) / d[:, None]
    return (Y - T @ coef) @ W, mu, mu[keep]
