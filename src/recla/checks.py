"""Input checks shared by every layer.

Every check takes the array and ``dataset``, the name of what it checks (a dataset path such
as ``"/K"``, or a parameter's name), and raises :class:`~recla.errors.InputError` naming it,
with one line saying what is wrong and the offending number. A model-level check names its
model with :func:`recla.errors.within`. Tolerances come from :mod:`recla.tolerances`.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TypeAlias

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.errors import InputError
from recla.tolerances import DENSE_LIMIT, MAX_DAMPING_RATIO, SEMIDEFINITE_RTOL, SYMMETRY_RTOL

Matrix: TypeAlias = NDArray[np.float64] | sp.csr_array
"""A dense 2-D array or a CSR sparse array (the two storage forms of FORMATS.md)."""


def fault(where: str, problem: str) -> InputError:
    """An InputError at ``where``: a dataset if it starts with ``/``, else a parameter."""
    if where.startswith("/"):
        return InputError(problem, dataset=where)
    return InputError(problem, parameter=where)


@contextmanager
def warnings_located(where: str, *categories: type[Warning]) -> Iterator[None]:
    """Re-issue the warnings of ``categories`` raised in the block as ``where: message`` (the
    file a warning is about, where the code that warns does not know it); other warnings pass
    on unchanged. The caller's filters apply when they are re-issued."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield
    for record in caught:
        if issubclass(record.category, categories):
            warnings.warn(record.category(f"{where}: {record.message}"), stacklevel=3)
        else:
            warnings.warn_explicit(record.message, record.category, record.filename,
                                   record.lineno)


def as_dense(A: Any) -> NDArray[np.float64]:
    """``A`` as a dense float64 array (a copy only if it is sparse or of another type)."""
    return np.asarray(A.toarray() if sp.issparse(A) else A, dtype=np.float64)


def _max_abs(A: Any) -> float:
    if sp.issparse(A):
        return float(abs(A).max()) if A.nnz else 0.0
    return float(np.max(np.abs(A))) if np.size(A) else 0.0


def require_finite(A: Any, where: str) -> None:
    """Raise unless every entry of the dense or sparse array ``A`` is finite."""
    values = A.data if sp.issparse(A) else np.asarray(A)
    if values.dtype.kind in "fc" and not np.all(np.isfinite(values)):
        bad = int(np.count_nonzero(~np.isfinite(values)))
        raise fault(where, f"contains {bad} NaN or infinite value(s)")


def require_shape(A: Any, shape: tuple[int | None, ...], where: str) -> None:
    """Raise unless ``A.shape`` matches ``shape`` (``None`` matches any size)."""
    # Called on every array of every value built (some 200 times per sweep variant): plain
    # attribute reads and a loop, no generator.
    actual = A.shape if isinstance(A, np.ndarray) or sp.issparse(A) else tuple(np.shape(A))
    ok = len(actual) == len(shape)
    if ok:
        for s, a in zip(shape, actual, strict=True):
            if s is not None and s != a:
                ok = False
                break
    if not ok:
        want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
        raise fault(where, f"has shape {actual}, expected {want}")


def require_square(A: Any, where: str) -> int:
    """Raise unless ``A`` is a square 2-D matrix; return its order."""
    shape = A.shape if sp.issparse(A) else np.shape(A)
    if len(shape) != 2 or shape[0] != shape[1]:
        raise fault(where, f"has shape {tuple(shape)}, expected a square matrix")
    return int(shape[0])


def require_symmetric(A: Any, where: str, rtol: float = SYMMETRY_RTOL) -> None:
    """Raise unless ``max|A - A^T| <= rtol * max|A|``."""
    scale = _max_abs(A)
    gap = _max_abs(A - A.T)
    if gap > rtol * scale:
        raise fault(
            where, f"is not symmetric: max|A - A^T| = {gap:.3g} ({gap / scale:.2g} of max|A|)"
        )


def symmetric_part(A: Matrix) -> Matrix:
    """``(A + A^T) / 2`` in the storage form of ``A`` (a new array)."""
    S = (A + A.T) * 0.5
    return sp.csr_array(S) if sp.issparse(A) else np.asarray(S, dtype=float)


def negative_eigenvalue(
    A: Matrix, rtol: float = SEMIDEFINITE_RTOL, scale: float | None = None
) -> float | None:
    """The most negative eigenvalue of the symmetric ``A`` beyond tolerance, or None.

    The tolerance is ``rtol * scale``, ``scale`` defaulting to the largest ``|eig A|``; pass
    the scale of the enclosing matrix when ``A`` is a block that may be all rounding noise.

    Notes
    -----
    Dense matrices up to :data:`DENSE_LIMIT` use ``eigvalsh``. Larger ones shift ``A`` by
    ``rtol * max|diag A|`` and count negative pivots of a symmetric-ordered LU without
    pivoting, which by Sylvester's law of inertia equals the number of eigenvalues below
    ``-rtol * max|diag A|``. The returned value is then a bound, not the eigenvalue.
    """
    n = A.shape[0]
    if n == 0:
        return None
    if not sp.issparse(A) or n <= DENSE_LIMIT:
        lam = np.linalg.eigvalsh(as_dense(A))
        if scale is None:
            scale = max(abs(lam[0]), abs(lam[-1]))
        return float(lam[0]) if lam[0] < -rtol * scale else None
    import scipy.sparse.linalg as spla

    shift = rtol * (float(np.max(np.abs(A.diagonal()))) if scale is None else scale)
    shifted = sp.csc_array(A + shift * sp.eye_array(n))
    try:
        lu = spla.splu(
            shifted,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:
        return -shift
    negatives = np.count_nonzero(lu.U.diagonal() < 0)
    return -shift if negatives else None


def require_semidefinite(
    A: Matrix, where: str, rtol: float = SEMIDEFINITE_RTOL, scale: float | None = None
) -> None:
    """Raise unless the symmetric ``A`` is positive semidefinite within ``rtol * scale``."""
    lam = negative_eigenvalue(A, rtol, scale)
    if lam is not None:
        raise fault(where, f"is indefinite: it has an eigenvalue {lam:.3g} < 0")


class ModelWarning(UserWarning):
    """A warning about one dataset of one model.

    ``model`` and ``dataset`` say which (``"main"``, ``"/M"``), ``problem`` what is wrong, so
    that the command line can name the user's file instead of the model.
    """

    def __init__(self, problem: str, model: str = "", dataset: str = "") -> None:
        self.problem, self.model, self.dataset = problem, model, dataset
        super().__init__(f"{model} {dataset}: {problem}" if model or dataset else problem)


class IndefinitePartWarning(ModelWarning):
    """A part of the model is indefinite on its own; the coupled system is what is judged."""


def warn_if_indefinite(A: Matrix, where: str, part: str) -> bool:
    """Warn (:class:`IndefinitePartWarning`) if the symmetric ``A`` is indefinite beyond
    tolerance, naming ``part`` and ``where`` and saying by how much; return whether it was.

    For a part of a model whose definiteness only matters once it is assembled (the main
    structure's mass, indefinite on the interface DOFs until the component's mass is added).
    """
    lam = negative_eigenvalue(A, SEMIDEFINITE_RTOL)
    if lam is None:
        return False
    largest = _largest_eigenvalue(A)
    warnings.warn(
        IndefinitePartWarning(
            f"is indefinite on its own: eigenvalue {lam:.3g} against a largest of "
            f"{largest:.3g} ({lam / largest:.2g} of it); the coupled system is checked instead",
            model=part, dataset=where,
        ),
        stacklevel=3,
    )
    return True


def _largest_eigenvalue(A: Matrix) -> float:
    if not sp.issparse(A) or A.shape[0] <= DENSE_LIMIT:
        return float(np.abs(np.linalg.eigvalsh(as_dense(A))).max())
    import scipy.sparse.linalg as spla

    return float(abs(spla.eigsh(A, k=1, which="LM", return_eigenvectors=False)[0]))
def require_damping_ratios(zeta: Any, where: str) -> None:
    """Raise unless every damping ratio is finite, >= 0 and below critical damping
    (:data:`~recla.tolerances.MAX_DAMPING_RATIO`)."""
    values = np.asarray(zeta, dtype=float)
    flat = values.reshape(-1)
    bad = flat[~(np.isfinite(flat) & (flat >= 0) & (flat < MAX_DAMPING_RATIO))]
    if not bad.size:
        return
    v = float(bad[0])
    hint = " (a ratio is a fraction of critical damping: 2 % is 0.02)" if v >= 1 else ""
    what = f"is {v:g}" if values.ndim == 0 else f"holds the damping ratio {v:g}"
    raise fault(where, f"{what}, expected a finite ratio in [0, {MAX_DAMPING_RATIO:g}){hint}")


def require_indices(index: NDArray[np.int64], size: int, where: str) -> None:
    """Raise unless ``index`` holds distinct integers in ``[0, size)``."""
    index = np.asarray(index)
    if index.ndim != 1:
        raise fault(where, f"has shape {index.shape}, expected a 1-D index vector")
    if index.dtype.kind not in "iu":
        raise fault(where, f"has dtype {index.dtype}, expected integers")
    if index.size and (index.min() < 0 or index.max() >= size):
        bad = index[(index < 0) | (index >= size)]
        raise fault(where, f"index {int(bad[0])} is out of range [0, {size})")
    if np.unique(index).size != index.size:
        raise fault(where, "has repeated indices")


def require_structural_pair(M: Matrix, K: Matrix, definite: bool = True) -> int:
    """Check a mass/stiffness pair: square, same order, finite, symmetric, semidefinite.

    Returns the order. The matrices are reported as the datasets ``/M`` and ``/K`` (name the
    model with :func:`recla.errors.within`). With ``definite=False`` the (costlier)
    semidefiniteness check is left to the caller.
    """
    n_M = require_square(M, "/M")
    n_K = require_square(K, "/K")
    if n_M != n_K:
        raise fault("/K", f"is {n_K} x {n_K} but M is {n_M} x {n_M}")
    for name, A in (("/M", M), ("/K", K)):
        require_finite(A, name)
        require_symmetric(A, name)
        if definite:
            require_semidefinite(A, name)
    return n_M
