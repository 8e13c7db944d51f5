"""Design changes made directly on a Craig-Bampton component, for accuracy studies.

A study of the reanalysis methods needs the same kinds of change on every model, including
models known only in CB form (a Nastran import). Each function here returns the changed
component in the original's slots (mode k stays in slot k) and changes the recovery matrices
as the physical change would:

* :func:`stiffer`: every stiffness scaled by ``s``: ``K' = s K``. The modes keep their shapes,
  so element forces scale with the stiffness (``LTM' = s LTM``); displacements and
  accelerations recover as before.
* :func:`heavier`: every mass scaled by ``f``. The modes keep their shapes, re-normalised to
  unit mass (``q' = sqrt(f) q``), so ``M_qb' = sqrt(f) M_qb``, ``M_bb' = f M_bb``,
  ``k_i' = k_i / f``, and every recovery matrix's modal columns scale by ``1 / sqrt(f)``.
* :func:`interface_mass`: lumped mass on the interface grids' translations. Lumped mass on
  boundary DOFs adds to ``M_bb`` only; the fixed-interface modes do not see it.
* :func:`local_mode`: one fixed-interface mode's stiffness scaled by ``s`` (a local change
  that moves one mode), by default the mode carrying the largest share of the component's
  effective mass in any rigid-body direction (:func:`dominant_mode`).

For a component with boundary geometry (a Nastran import), :func:`grid_translations` gives
the interface grids' translations and :func:`rigid_mass` its mass.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.checks import fault
from recla.cms.checks import geometric_rigid_body_modes
from recla.cms.component import CraigBampton, rigid_body_modes
from recla.cms.interface import with_interface_refreshed


def stiffer(component: CraigBampton, s: float) -> CraigBampton:
    """Every stiffness scaled by ``s``: element forces (``on="d"`` rows named ``ltm``) and the
    interface forces' stiffness term too."""
    recovery = {
        name: rec.with_(matrix=s * rec.single(name)) if name == "ltm" else rec
        for name, rec in component.recovery.items()
    }
    return with_interface_refreshed(component.with_(K=s * component.K, recovery=recovery))


def heavier(component: CraigBampton, f: float) -> CraigBampton:
    """Every mass scaled by ``f``, the modes re-normalised to unit mass (the interface forces
    follow)."""
    n_i = component.n_modes
    T = np.ones(component.n_c)
    T[:n_i] = 1 / np.sqrt(f)  # q = T q', so that M_qq' = I
    M = f * component.M * np.outer(T, T)
    K = component.K * np.outer(T, T)
    recovery = {name: rec.mapped(lambda R: R * T) for name, rec in component.recovery.items()}
    return with_interface_refreshed(component.with_(M=M, K=K, recovery=recovery))


def interface_mass(
    component: CraigBampton, translations: NDArray[np.int64], mass: float
) -> CraigBampton:
    """Lumped ``mass`` (kg) shared equally among the interface grids, on their translations.

    Parameters
    ----------
    component : CraigBampton
    translations : ndarray of int, shape (n_grids, 3)
        Each interface grid's three translational boundary coordinates (indices into
        ``u_b``). A lumped mass is isotropic, so the grid's output frame does not matter.
    mass : float
        The total added mass.
    """
    translations = np.asarray(translations, dtype=np.int64)
    if translations.ndim != 2 or translations.shape[1] != 3:
        raise fault("translations", f"has shape {translations.shape}; need (n_grids, 3)")
    M = component.M.copy()
    rows = component.n_modes + translations.ravel()
    M[rows, rows] += mass / translations.shape[0]
    return with_interface_refreshed(component.with_(M=M))


def grid_translations(component: CraigBampton) -> NDArray[np.int64]:
    """Each boundary grid's T1, T2, T3 coordinates (indices into ``u_b``), grids ascending,
    from the boundary geometry: the ``translations`` of :func:`interface_mass`
    (n_grids, 3)."""
    if component.geometry is None:
        raise fault("geometry", "is missing: the interface grids need the boundary geometry")
    grids, components = component.geometry.ids[:, 0], component.geometry.ids[:, 1]
    rows = [np.flatnonzero((grids == g) & (components <= 3)) for g in np.unique(grids)]
    if any(r.size != 3 for r in rows):
        raise fault("geometry", "has a boundary grid without all three translations")
    return np.array(rows, dtype=np.int64)


def rigid_mass(component: CraigBampton) -> float:
    """The component's mass (kg) from its boundary geometry: the mean of the rigid-body mass
    ``R_b^T M_bb R_b`` along basic X, Y and Z (the three agree for a physical model)."""
    if component.geometry is None:
        raise fault("geometry", "is missing: the rigid-body mass needs the boundary geometry")
    R = geometric_rigid_body_modes(component.geometry, np.zeros(3))[:, :3]
    n_i = component.n_modes
    return float(np.trace(R.T @ component.M[n_i:, n_i:] @ R) / 3)


def effective_mass_fractions(component: CraigBampton) -> NDArray[np.float64]:
    """Each fixed-interface mode's largest effective-mass fraction in any rigid-body
    direction (n_i,).

    Notes
    -----
    With ``W`` any mass-orthonormal basis of the boundary's rigid-body motions
    (``W^T M_bb W = I``), ``L = M_qb W`` holds each mode's participation; the largest fraction
    of some direction's mass that mode i carries is ``|L_i|^2`` (the row norm, the same for
    every such ``W``).
    """
    n_i = component.n_modes
    K_bb = component.K[n_i:, n_i:]
    R = rigid_body_modes(K_bb, float(np.abs(component.K).max()))
    lam, U = la.eigh(R.T @ component.M[n_i:, n_i:] @ R)
    L = component.M[:n_i, n_i:] @ (R @ U / np.sqrt(lam))
    return np.einsum("ij,ij->i", L, L)


def dominant_mode(component: CraigBampton) -> int:
    """The fixed-interface mode (0-based) with the largest :func:`effective_mass_fractions`."""
    return int(np.argmax(effective_mass_fractions(component)))


def local_mode(component: CraigBampton, s: float, mode: int | None = None) -> CraigBampton:
    """One fixed-interface mode's stiffness scaled by ``s`` (:func:`dominant_mode` by default)."""
    k = dominant_mode(component) if mode is None else mode
    K = component.K.copy()
    K[k, k] *= s
    return component.with_(K=K)

