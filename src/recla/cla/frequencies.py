"""The package's frequencies refined from its mode shapes, where the shapes know them better.

A package's frequencies and its mode shapes may come from different files: an eigenvalue
table of single precision beside a double-precision OUTPUT4 of the shapes, or both rounded.
The enriched bases read the main structure's stiffness in the modes as ``diag(omega^2)``
less the component's part ``phi_c^T K_c phi_c``, a difference of nearly equal numbers for a
mode that lives in the spacecraft. A frequency rounded on its own (relative ``u``) moves that
difference by about ``2 u omega^2``, inconsistently with the shapes. On the SC-LV case set in
float32 that took ``auto`` from 19 to 30 rows above the floor; the frequencies alone, on
exact shapes, from 17 to 21 (docs/accuracy.md, "The frequencies rounded too").

The shapes carry their own frequencies. A Craig-Bampton component's modal coordinates ``q``
belong to the component alone, so the ``q`` rows of a coupled system mode's equation of
motion involve the component only (METHOD.md, Eq. 4-5; no damping in a normal mode):

    (K_c phi_j)_q = omega_j^2 (M_c phi_j)_q.

:func:`refined_frequencies` solves these rows for ``omega_j^2`` in the least-squares sense
and keeps the result where the rows fit it better than the given frequency's precision (a
relative residual below its unit roundoff, :func:`recla.dynamics.rigid.unit_roundoff`):
then the shapes determine the frequency more closely than the file did. A mode that barely
moves the component fits its rows poorly and keeps its given frequency; there the main
structure's stiffness is not a cancellation, and the rounding is harmless. Float64
frequencies are never replaced.

The same rows check the package: its elastic modes satisfy them to the data's precision
only with the component the CLA coupled. :func:`modal_row_fit` measures the worst miss over
the modes that move the component, and :func:`with_refined_frequencies` warns
(:class:`ModalRowWarning`) beyond :data:`~recla.tolerances.MODAL_ROW_RTOL`: where the rigid-body
modes (:mod:`recla.cla.rigid_shapes`) see only the interface's geometry, these see the
component's every mode, so another revision of the same spacecraft shows too.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from recla.checks import ModelWarning
from recla.cla.package import ClaPackage
from recla.dynamics.rigid import DOUBLE, unit_roundoff
from recla.tolerances import MODAL_ROW_RTOL, MODAL_ROW_SHARE
from recla.values import Value


class ModalRowWarning(ModelWarning):
    """The package's elastic modes miss its component's modal rows beyond the data's
    precision."""


@dataclass(frozen=True, kw_only=True)
class RefinedFrequencies(Value):
    """The package's frequencies, refined from its shapes (:func:`refined_frequencies`).

    Attributes
    ----------
    frequency_hz : ndarray, shape (n_j,)
        The frequencies the methods use (Hz): refined where :attr:`refined`, else as given.
    refined : ndarray of bool, shape (n_j,)
        The modes whose frequency comes from the shapes.
    unit_roundoff : float
        The unit roundoff of the given frequencies.
    """

    frequency_hz: NDArray[np.float64]
    refined: NDArray[np.bool_]
    unit_roundoff: float

    @property
    def n_refined(self) -> int:
        """How many frequencies come from the shapes."""
        return int(np.count_nonzero(self.refined))

    @property
    def n_elastic(self) -> int:
        """How many frequencies are elastic (nonzero), refined or not."""
        return int(np.count_nonzero(self.frequency_hz > 0))


def refined_frequencies(package: ClaPackage) -> RefinedFrequencies:
    """Refine the package's elastic frequencies from its shapes at the component.

    Parameters
    ----------
    package : ClaPackage

    Returns
    -------
    RefinedFrequencies

    Notes
    -----
    With ``a = (M_c phi_j)_q`` and ``b = (K_c phi_j)_q`` (``q`` the first
    ``component.n_modes`` rows), the least-squares frequency is ``omega_j^2 = a^T b / a^T a``
    and its fit ``|b - omega_j^2 a| / |b|``. A mode is refined where it is elastic, the fit
    is below the given frequencies' unit roundoff, and ``omega_j^2`` is positive.
    """
    f = package.frequency_hz
    u = unit_roundoff(f)
    none = np.zeros(f.size, dtype=bool)
    if u <= 2 * DOUBLE:
        return RefinedFrequencies(frequency_hz=f, refined=none, unit_roundoff=u)
    a, b, _ = _modal_rows(package)
    aa = np.einsum("ij,ij->j", a, a)
    omega2 = np.einsum("ij,ij->j", a, b) / np.where(aa > 0, aa, 1.0)
    fit = _misfit(a, b, omega2)
    refined = (f > 0) & (aa > 0) & (omega2 > 0) & (fit < u)
    shaped = np.sqrt(np.where(refined, omega2, 0.0)) / (2 * np.pi)
    return RefinedFrequencies(frequency_hz=np.where(refined, shaped, f), refined=refined,
                              unit_roundoff=u)


def modal_row_fit(package: ClaPackage) -> float:
    """How far the package's elastic modes miss its component's modal rows, at the given
    frequencies: the worst ``|(K_c phi_j)_q - omega_j^2 (M_c phi_j)_q| / |(K_c phi_j)_q|`` over
    the modes that keep at least :data:`~recla.tolerances.MODAL_ROW_SHARE` of their unit
    modal mass in the component (0 if none does)."""
    a, b, share = _modal_rows(package)
    judged = (package.frequency_hz > 0) & (share >= MODAL_ROW_SHARE)
    fit = _misfit(a, b, package.omega**2)
    return float(fit[judged].max(initial=0.0))


def with_refined_frequencies(package: ClaPackage) -> ClaPackage:
    """The package with the frequencies of :func:`refined_frequencies` (the package itself
    where none is refined), with a :class:`ModalRowWarning` where its modes miss the
    component's modal rows beyond :data:`~recla.tolerances.MODAL_ROW_RTOL`
    (:func:`modal_row_fit`)."""
    fit = modal_row_fit(package)
    if fit > MODAL_ROW_RTOL:
        warnings.warn(ModalRowWarning(
            f"its elastic modes miss the component's modal equations by up to {fit:.2g} "
            f"(rounded data stay below {MODAL_ROW_RTOL:.0e}): the component may not be the "
            "one the CLA coupled (another revision, model or units)",
            model="package", dataset="/modes/phi_component"), stacklevel=2)
    found = refined_frequencies(package)
    return package.with_(frequency_hz=found.frequency_hz) if found.n_refined else package


def _modal_rows(package: ClaPackage) -> tuple[NDArray[np.float64], ...]:
    """``(M_c phi)_q``, ``(K_c phi)_q`` (n_q, n_j) and each mode's share ``phi^T M_c phi`` of
    its unit modal mass in the component (n_j,)."""
    c, phi = package.component, package.phi_component
    M_phi, K_phi = c.M @ phi, c.K @ phi
    return M_phi[: c.n_modes], K_phi[: c.n_modes], np.einsum("ij,ij->j", phi, M_phi)


def _misfit(a: NDArray[np.float64], b: NDArray[np.float64],
            omega2: NDArray[np.float64]) -> NDArray[np.float64]:
    """``|b - omega2 a| / |b|`` per column (0 where ``b`` is)."""
    return np.linalg.norm(b - omega2 * a, axis=0) / np.maximum(np.linalg.norm(b, axis=0),
                                                               np.finfo(float).tiny)
