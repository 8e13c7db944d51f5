"""Rigid-body modes: when an eigenvalue cannot be told from zero. One rule for every solver.

The same rule classifies the modes of the coupled system (:mod:`recla.dynamics.modal`), the
rigid-body modes of a Craig-Bampton boundary stiffness (:mod:`recla.cms.component`), those of a
reanalysis' reduced system, and so the rigid partition the residual flexibility
(:mod:`recla.cla.residual`) removes. An eigenpair ``(lambda, phi)`` of ``K phi = lambda M phi``
(or of ``K v = lambda v`` with a unit ``v``) is rigid when::

    lambda <= absolute + FLOOR_FACTOR eps |phi|^T |K| |phi|
                       + NOISE_FACTOR sum_B u_B sqrt(sum_{i,k in B} (K_ik phi_i phi_k)^2)

* ``absolute`` is the problem's own floor: the conventional 1 mHz of a system solve, or the
  condensation error of a Guyan boundary stiffness (``RIGID_RTOL max|K|``);
* the second term is the arithmetic's: summing ``K``'s entries along a rigid-body motion
  cancels to about ``eps |phi|^T |K| |phi|`` (see :func:`rounding_floor`);
* the third is the data's: each stored block ``B`` of ``K`` (a component, a main structure)
  rounded to its unit roundoff ``u_B`` (8 significant digits from a DMIG punch, float32 from
  an OUTPUT4 file) moves a rigid eigenvalue by ``phi^T dK phi``, whose root-mean-square over
  independent roundings is the term shown (:func:`data_noise`). ``u_B`` is inferred from the
  numbers themselves (:func:`unit_roundoff`).

The third term is what makes 8-digit and float32 data give 6 rigid modes: their rigid
pseudo-frequencies reach tens of mHz, far above 1 mHz, yet within the noise of the data. A
genuine elastic mode that soft lies inside that noise too, and cannot be told from a rigid
one; :func:`borderline` finds the elastic modes just above it, for a warning.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import Matrix
from recla.tolerances import (
    BORDERLINE_FACTOR,
    FLOOR_FACTOR,
    NOISE_FACTOR,
    PRECISION_DIGITS,
    ROUNDED_FRACTION,
    ROUNDED_MIN_ENTRIES,
)
from recla.values import Value

EPS = float(np.finfo(float).eps)
DOUBLE = EPS / 2
"""The unit roundoff of float64 data."""
FLOAT32 = 2.0**-24
"""The unit roundoff of float32 data."""


@dataclass(frozen=True, eq=False, kw_only=True)
class RoundedPart(Value):
    """A block of a stiffness matrix stored at a known precision.

    Attributes
    ----------
    K : ndarray or csr_array, shape (n_p, n_p)
        The block as stored, in its own coordinates.
    unit_roundoff : float
        Half the relative spacing of the numbers it was stored with (:func:`unit_roundoff`).
    coordinates : ndarray
        How the solver's coordinates ``x`` give the block's ``y``: 1-D int (n_p,) rows
        (``y = x[coordinates]``), or a 2-D map (n_p, n) (``y = coordinates @ x``).
    """

    K: Matrix
    unit_roundoff: float
    coordinates: NDArray[np.float64] | NDArray[np.int64]

    def shapes(self, Phi: NDArray[np.float64]) -> NDArray[np.float64]:
        """The modes ``Phi`` (n, n_j) in the block's coordinates (n_p, n_j)."""
        if np.ndim(self.coordinates) == 1:
            return Phi[np.asarray(self.coordinates, dtype=np.int64)]
        return np.asarray(np.asarray(self.coordinates, dtype=np.float64) @ Phi)


def _significant_bits(x: NDArray[np.float64], bits: int) -> NDArray[np.bool_]:
    """Which entries of ``x`` are exact with ``bits`` significant bits."""
    mantissa, _ = np.frexp(x)
    scaled = mantissa * 2.0**bits
    return scaled == np.round(scaled)


def _significant_digits(x: NDArray[np.float64], digits: int) -> NDArray[np.bool_]:
    """Which entries of ``x`` are the float64 nearest a ``digits``-digit decimal."""
    exponent = np.floor(np.log10(np.abs(x)))
    scale = 10.0 ** (digits - 1 - exponent)
    rounded = np.round(x * scale) / scale
    return np.abs(rounded - x) <= 4 * EPS * np.abs(x)


def _rounded_at(exact: NDArray[np.bool_], shorter: NDArray[np.bool_]) -> bool:
    """Rounded at a precision: every entry exact at it, and enough of them not at a shorter
    one (else the numbers are short and exact: integers, design values)."""
    return bool(exact.all()) and float(np.mean(~shorter)) >= ROUNDED_FRACTION


def unit_roundoff(A: Matrix) -> float:
    """The unit roundoff of the precision the numbers of ``A`` were stored with.

    Parameters
    ----------
    A : ndarray or csr_array

    Returns
    -------
    float
        ``2^-24`` for float32 data, ``0.5 10^(1 - d)`` for data rounded to ``d`` significant
        decimal digits (``d`` in :data:`~recla.tolerances.PRECISION_DIGITS`), else float64's
        ``eps / 2``.

    Notes
    -----
    Data rounded to ``d`` digits use all ``d`` of them in most entries (the last digit is 0 in
    one entry in ten); numbers that are exact at ``d`` digits but mostly shorter are exact
    values (integers, design data), not rounded ones. So a precision is recognised only when
    every non-zero entry is exact at it and at least :data:`ROUNDED_FRACTION` of them are not
    exact one digit (for float32, four bits) shorter; fewer than
    :data:`~recla.tolerances.ROUNDED_MIN_ENTRIES` non-zero entries cannot tell, and count as
    float64. A sample of entries is tried first, so that float64 data cost little.
    """
    values = np.asarray(A.data if sp.issparse(A) else A, dtype=np.float64).ravel()
    values = values[np.isfinite(values) & (values != 0)]
    if values.size < ROUNDED_MIN_ENTRIES:
        return DOUBLE
    for x in (values[:: max(1, values.size // 2000)], values):
        found = _infer(x)
        if found == DOUBLE:
            return DOUBLE
    return found


def precision_text(u: float) -> str:
    """``float64``, ``float32`` or ``8 significant digits`` for a unit roundoff
    (:func:`unit_roundoff`)."""
    if u <= 2 * DOUBLE:
        return "float64"
    if u == FLOAT32:
        return "float32"
    digits = round(1 - float(np.log10(2 * u)))
    return f"{digits} significant digits"


def _infer(x: NDArray[np.float64]) -> float:
    if _rounded_at(_significant_bits(x, 24), _significant_bits(x, 20)):
        return FLOAT32
    lo, hi = PRECISION_DIGITS
    for d in range(lo, hi + 1):
        exact = _significant_digits(x, d)
        if exact.all():
            if _rounded_at(exact, _significant_digits(x, d - 1)):
                return 0.5 * 10.0 ** (1 - d)
            return DOUBLE
    return DOUBLE


def rounding_floor(Phi: NDArray[np.float64], K: Matrix) -> NDArray[np.float64]:
    """Per mode, the eigenvalue that rounding in the arithmetic alone can produce.

    ``eps |phi|^T |K| |phi|`` (n_j,): for a unit-mass mode ``phi`` the computed
    ``phi^T K phi`` cannot be told from zero below this, since summing ``K``'s entries along a
    rigid-body motion cancels to about that.
    """
    absK = abs(K) if sp.issparse(K) else np.abs(K)
    absPhi = np.abs(Phi)
    return EPS * np.einsum("ij,ij->j", absPhi, absK @ absPhi)


def data_noise(Phi: NDArray[np.float64], parts: Sequence[RoundedPart]) -> NDArray[np.float64]:
    """Per mode, the RMS eigenvalue change the rounding of the stored data causes.

    ``sum_B u_B sqrt(sum_{i,k} (K_B,ik y_i y_k)^2)`` (n_j,) with ``y`` the mode in block
    ``B``'s coordinates: the first-order change ``y^T dK_B y`` of independent roundings
    ``dK_B,ik`` of relative size ``u_B``.
    """
    noise = np.zeros(Phi.shape[1])
    for part in parts:
        Y2 = part.shapes(Phi) ** 2
        K = part.K
        K2 = sp.csr_array(K).multiply(K) if sp.issparse(K) else np.asarray(K) ** 2
        noise += part.unit_roundoff * np.sqrt(np.maximum(np.einsum("ij,ij->j", Y2, K2 @ Y2), 0))
    return noise


def rounded_parts(parts: Sequence[RoundedPart]) -> tuple[RoundedPart, ...]:
    """The parts stored below float64 precision: float64 ones are within the arithmetic's
    floor already."""
    return tuple(p for p in parts if p.unit_roundoff > 2 * DOUBLE)


def rigid_threshold(
    Phi: NDArray[np.float64],
    K: Matrix,
    absolute: float = 0.0,
    parts: Sequence[RoundedPart] = (),
) -> NDArray[np.float64]:
    """Per mode, the largest eigenvalue that is still zero (module notes)."""
    return (absolute + FLOOR_FACTOR * rounding_floor(Phi, K)
            + NOISE_FACTOR * data_noise(Phi, rounded_parts(parts)))


def is_rigid(
    lam: NDArray[np.float64],
    Phi: NDArray[np.float64],
    K: Matrix,
    absolute: float = 0.0,
    parts: Sequence[RoundedPart] = (),
) -> NDArray[np.bool_]:
    """Which eigenpairs ``(lam, Phi)`` of ``K`` are rigid-body modes (the module's rule).

    Parameters
    ----------
    lam : ndarray, shape (n_j,)
        Eigenvalues (rad^2/s^2 for mass-normalised modes).
    Phi : ndarray, shape (n, n_j)
        Their mass-normalised modes (unit vectors for a standard problem).
    K : ndarray or csr_array, shape (n, n)
        The stiffness they are modes of.
    absolute : float
        The problem's own absolute floor (same units as ``lam``).
    parts : sequence of RoundedPart
        The blocks of ``K`` stored below float64 precision.

    Returns
    -------
    ndarray of bool, shape (n_j,)
    """
    return np.asarray(lam) <= rigid_threshold(Phi, K, absolute, parts)


def borderline(
    lam: NDArray[np.float64],
    Phi: NDArray[np.float64],
    parts: Sequence[RoundedPart],
    rigid: NDArray[np.bool_],
) -> NDArray[np.int64]:
    """Elastic modes within :data:`BORDERLINE_FACTOR` of the data's noise: such a mode may be
    a rigid-body mode that the data's rounding lifted further than usual (indices, ascending).

    A genuine elastic mode below the noise cannot be found at all: it is classified rigid,
    like the rounding's own pseudo-frequencies (tens of mHz for float32 data).
    """
    parts = rounded_parts(parts)
    if not parts:
        return np.zeros(0, dtype=np.int64)
    noise = NOISE_FACTOR * data_noise(Phi, parts)
    near = ~np.asarray(rigid) & (np.asarray(lam) <= BORDERLINE_FACTOR * noise)
    return np.flatnonzero(near).astype(np.int64)
