"""Which eigen-solver a truncated modal analysis should use: an estimate of both costs.

:func:`recla.dynamics.modal.normal_modes` has a dense path (``eigh`` on the whole pencil,
every mode) and a sparse path (shift-invert Lanczos with one sparse LU, the lowest modes).
:func:`estimate` predicts the wall time of each from the order ``n``, the sparsity of
``K + M`` and the number of modes wanted ``k``, and :attr:`EigenCost.path` picks the cheaper.

Dense
    ``DENSE_FLOPS * n^3`` flops (the condensation's and the pencil's ``eigh``, and the
    sharpening of the low end) at :data:`~recla.tolerances.DENSE_FLOP_RATE`.
Sparse
    The envelope (skyline) of ``K + M`` after a reverse Cuthill-McKee ordering bounds the
    LU's fill: with ``e_i`` the distance of row ``i``'s first entry from the diagonal, the
    factor holds ``F = 2 sum e_i`` entries and costs ``2 sum e_i^2`` flops. Lanczos with
    ``m = max(2k + 1, 20)`` vectors applies the operator about ``3 m`` times (an LU solve,
    ``2 F`` flops, and a product with ``M``) and re-orthogonalises, ``4 n m`` flops each
    time. At :data:`~recla.tolerances.SPARSE_FLOP_RATE`, plus a fixed
    :data:`~recla.tolerances.SPARSE_OVERHEAD` for setting up SuperLU and ARPACK.

The rates were measured on the project's 2-core machine (docs/benchmarks.md); only their
ratio matters for the choice, and a factor of a few either way moves the crossover little:
the dense cost grows as ``n^3`` and the sparse one about as ``n``. A beam line of order 45
stays dense (about 0.2 ms against SuperLU's setup); the SC-LV system of order 1363 goes
sparse (an estimated 5 s dense against 30 ms sparse).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp

from recla.checks import Matrix
from recla.tolerances import (
    DENSE_FLOP_RATE,
    DENSE_FLOPS,
    SPARSE_FLOP_RATE,
    SPARSE_OVERHEAD,
)
from recla.values import Value

EigenPath = Literal["dense", "sparse"]
"""The two eigen-solvers of :func:`recla.dynamics.modal.normal_modes`."""

FMAX_GUESS = 24
"""Modes the sparse path starts with for a truncation by frequency (it doubles as needed)."""


@dataclass(frozen=True, eq=False, kw_only=True)
class EigenCost(Value):
    """Estimated wall times of the two eigen-solvers for one problem.

    Attributes
    ----------
    n : int
        The order.
    k : int
        The modes wanted.
    fill : int
        The estimated entries of the sparse LU factor.
    dense_seconds, sparse_seconds : float
        The estimates.
    """

    n: int
    k: int
    fill: int
    dense_seconds: float
    sparse_seconds: float

    @property
    def path(self) -> EigenPath:
        """The cheaper solver."""
        return "sparse" if self.sparse_seconds < self.dense_seconds else "dense"


def envelope(A: Matrix) -> np.ndarray:
    """Per row of the symmetric pattern of ``A`` in reverse Cuthill-McKee order, the distance
    ``e_i`` from the diagonal to the row's first entry, shape (n,)."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    pattern = sp.csr_array(A, dtype=float)
    pattern = sp.csr_array(abs(pattern) + abs(pattern.T))
    n = pattern.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    order = reverse_cuthill_mckee(sp.csr_matrix(pattern), symmetric_mode=True)
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    coo = pattern.tocoo()
    rows, cols = rank[coo.row], rank[coo.col]
    first = np.arange(n)
    np.minimum.at(first, rows, cols)
    return np.arange(n) - first


def estimate(M: Matrix, K: Matrix, k: int | None) -> EigenCost:
    """The estimated cost of the lowest ``k`` modes (``None``: by frequency) on each path.

    Parameters
    ----------
    M, K : ndarray or csr_array, shape (n, n)
    k : int or None
        The modes wanted; ``None`` for a truncation by frequency (:data:`FMAX_GUESS`).

    Returns
    -------
    EigenCost
    """
    n = int(K.shape[0])
    k = FMAX_GUESS if k is None else int(k)
    pattern = sp.csr_array(K) + sp.csr_array(M)
    e = envelope(pattern).astype(float)
    fill = 2.0 * float(e.sum()) + n
    m = max(2 * k + 1, 20)
    applications = 3 * m
    nnz_M = sp.csr_array(M).nnz
    factor = 2.0 * float(np.sum(e**2))
    lanczos = applications * (2 * fill + 2 * nnz_M + 4.0 * n * m)
    return EigenCost(
        n=n,
        k=k,
        fill=int(fill),
        dense_seconds=DENSE_FLOPS * float(n) ** 3 / DENSE_FLOP_RATE,
        sparse_seconds=SPARSE_OVERHEAD + (factor + lanczos) / SPARSE_FLOP_RATE,
    )
