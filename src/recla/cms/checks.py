"""The model checks an analyst reads before a CLA (as pyyeti's ``cb.cbcheck``), as numbers.

For a Craig-Bampton component ``p = [q; u_b]``:

* **Rigid-body mass** about a reference point ``r_0``: with the geometric rigid-body modes of
  the boundary coordinates in the basic frame, ``R_b`` (n_b, 6), the rigid body's mass is
  ``M_6 = R_b^T M_bb R_b`` (``q = 0``: the constraint modes carry the interior rigidly). Its
  mass, centre of gravity and inertia follow as in ``cb.cgmass`` (:func:`mass_properties`).
* **Modal effective mass** of fixed-interface mode i in rigid-body direction k is
  ``(M_qb R_b)_ik^2`` (unit modal mass), in per cent of ``M_6[k, k]``; summed over all modes
  of a complete reduction it reaches 100 %.
* **Free-free modes**: the normal modes of ``(M, K)`` of the free component, with recla's
  rigid-body rule (:mod:`recla.dynamics.rigid`).
* **Grounding**: a free component's boundary stiffness must not resist rigid-body motion,
  ``K_bb R_b = 0`` (:func:`grounding`): a grounded (``SPC``'d) boundary or an inconsistent
  geometry shows here.

``R_b`` needs the boundary's geometry: for boundary coordinate k, component ``c`` of a grid
at ``x`` with output frame ``T`` (``u_basic = T u_local``) and ``d = x - r_0``::

    c = 1..3 (translation along the local axis t = T[:, c-1]):  R_b[k] = [t, d x t]
    c = 4..6 (rotation about t = T[:, c-4]):                    R_b[k] = [0, t]

which holds for any subset of a grid's six components (a b-set that is not all 6 DOFs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.checks import fault, require_shape
from recla.cms.component import BoundaryGeometry, CraigBampton, rigid_body_modes
from recla.dynamics.modal import normal_modes
from recla.dynamics.rigid import RoundedPart, unit_roundoff
from recla.values import Value


def geometric_rigid_body_modes(
    geometry: BoundaryGeometry, reference: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The boundary coordinates' rigid-body modes (n_b, 6), basic frame about ``reference``.

    Columns: unit translations along basic X, Y, Z, then unit small rotations about axes
    through ``reference`` (module notes).
    """
    R = np.zeros((geometry.n_b, 6))
    d = geometry.xyz - np.asarray(reference, dtype=float)[None, :]
    for k, (_, component) in enumerate(geometry.ids):
        if component <= 3:
            axis = geometry.frames[k][:, component - 1]
            R[k, :3] = axis
            R[k, 3:] = np.cross(d[k], axis)
        else:
            R[k, 3:] = geometry.frames[k][:, component - 4]
    return R


@dataclass(frozen=True, eq=False, kw_only=True)
class MassProperties(Value):
    """A rigid body's mass properties from its 6x6 mass about a reference point.

    Attributes
    ----------
    mass : ndarray, shape (3,)
        Mass in X, Y and Z (the diagonal translation terms).
    cg : ndarray, shape (3,)
        Centre of gravity relative to the reference point.
    inertia : ndarray, shape (3, 3)
        Inertia about the CG, basic axes (products of inertia with Nastran's sign: the
        off-diagonal terms of the 6x6).
    principal : ndarray, shape (3,)
        Principal moments of inertia, ascending.
    gyration : ndarray, shape (3,)
        Radii of gyration about the CG, ``sqrt(I_kk / m_k)``.
    """

    mass: NDArray[np.float64]
    cg: NDArray[np.float64]
    inertia: NDArray[np.float64]
    principal: NDArray[np.float64]
    gyration: NDArray[np.float64]


def mass_properties(M6: NDArray[np.float64]) -> MassProperties:
    """Mass, CG and inertia about the CG from a 6x6 rigid-body mass (as ``cb.cgmass``).

    Notes
    -----
    About the reference point, ``M6[1, 5] = m_y x``, ``M6[2, 3] = m_z y`` and
    ``M6[0, 4] = m_x z`` give the CG ``(x, y, z)``; the parallel-axis terms of each direction's
    own mass are removed from the rotational block.
    """
    mx, my, mz = np.diag(M6)[:3]
    dx, dy, dz = M6[1, 5] / my, M6[2, 3] / mz, M6[0, 4] / mx
    shift = np.array([
        [mz * dy**2 + my * dz**2, -mz * dx * dy, -my * dx * dz],
        [-mz * dx * dy, mz * dx**2 + mx * dz**2, -mx * dy * dz],
        [-my * dx * dz, -mx * dy * dz, mx * dy**2 + my * dx**2],
    ])
    inertia = M6[3:, 3:] - shift
    inertia = (inertia + inertia.T) / 2
    return MassProperties(
        mass=np.array([mx, my, mz]),
        cg=np.array([dx, dy, dz]),
        inertia=inertia,
        principal=la.eigvalsh(inertia),
        gyration=np.sqrt(np.abs(np.diag(inertia)) / np.array([mx, my, mz])),
    )


def effective_mass(
    cb: CraigBampton, R_b: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Modal effective mass (n_i, 6) of each fixed-interface mode, and in per cent of the
    rigid-body mass in each direction (module notes)."""
    n_i = cb.n_modes
    M_qb = cb.M[:n_i, n_i:]
    m_i = np.diag(cb.M)[:n_i]
    effective = (M_qb @ R_b) ** 2 / m_i[:, None]
    total = np.diag(R_b.T @ cb.M[n_i:, n_i:] @ R_b)
    with np.errstate(divide="ignore", invalid="ignore"):
        percent = np.where(total > 0, 100 * effective / total, np.nan)
    return effective, percent


@dataclass(frozen=True, eq=False, kw_only=True)
class Grounding(Value):
    """How much the boundary stiffness resists rigid-body motion (0 for a free component).

    Attributes
    ----------
    forces : ndarray, shape (n_b, 6)
        ``K_bb R_b``: boundary forces of each unit rigid-body motion.
    work : ndarray, shape (6, 6)
        ``R_b^T K_bb R_b``.
    relative : float
        ``max|K_bb R_b| / (max|K_bb| max|R_b|)``: 0 for a free component, rounding noise
        (about 1e-8 for 8-digit data) for a good one.
    rigid_modes : int
        The rank of ``K_bb``'s null space by the rigid-body rule: 6 for an indeterminate
        interface, ``n_b`` for a statically determinate one.
    """

    forces: NDArray[np.float64]
    work: NDArray[np.float64]
    relative: float
    rigid_modes: int


def grounding(cb: CraigBampton, R_b: NDArray[np.float64]) -> Grounding:
    """The grounding check of ``K_bb`` against the rigid-body modes ``R_b`` (n_b, 6)."""
    n_i = cb.n_modes
    K_bb = cb.K[n_i:, n_i:]
    forces = K_bb @ R_b
    scale = float(np.abs(K_bb).max(initial=0.0)) * float(np.abs(R_b).max(initial=0.0))
    worst = float(np.abs(forces).max(initial=0.0))
    relative = worst / scale if scale > 0 else 0.0
    n_r = rigid_body_modes(K_bb, float(np.abs(cb.K).max()), unit_roundoff(cb.K)).shape[1]
    return Grounding(forces=forces, work=R_b.T @ forces, relative=relative, rigid_modes=n_r)


@dataclass(frozen=True, eq=False, kw_only=True)
class ModelCheck(Value):
    """Every number of ``recla check`` (see the module notes).

    Attributes
    ----------
    component : CraigBampton
    reference : ndarray, shape (3,)
        The reference point (basic frame) of the rigid-body mass.
    unit_roundoff : tuple of float
        The inferred precision of ``M`` and ``K`` (:func:`recla.dynamics.rigid.unit_roundoff`).
    rigid_mass : ndarray, shape (6, 6) or None
        ``R_b^T M_bb R_b``; None without boundary geometry.
    properties : MassProperties or None
    effective : ndarray, shape (n_i, 6) or None
    effective_percent : ndarray, shape (n_i, 6) or None
    free_free_hz : ndarray
        The lowest free-free frequencies (Hz), rigid ones exactly 0.
    grounding : Grounding or None
    free_free_rigid : int
        The number of free-free rigid-body modes (of all the modes, also those beyond the
        ``n_free`` listed).
    """

    component: CraigBampton
    reference: NDArray[np.float64]
    unit_roundoff: tuple[float, float]
    rigid_mass: NDArray[np.float64] | None
    properties: MassProperties | None
    effective: NDArray[np.float64] | None
    effective_percent: NDArray[np.float64] | None
    free_free_hz: NDArray[np.float64]
    grounding: Grounding | None
    free_free_rigid: int


def check_model(
    cb: CraigBampton, reference: NDArray[np.float64] | None = None, n_free: int = 25
) -> ModelCheck:
    """The model check of a Craig-Bampton component (module notes).

    Parameters
    ----------
    cb : CraigBampton
        A checked component; with its ``geometry`` the rigid-body mass, effective mass and
        grounding are computed.
    reference : ndarray, shape (3,), optional
        The reference point, basic frame (default: the origin).
    n_free : int
        How many free-free modes to report, at least 1 (all of them if the model has fewer).

    Raises
    ------
    InputError
        If ``reference`` is not three finite numbers (parameter ``reference``) or ``n_free``
        is not a positive integer (``n_free``).
    """
    reference = np.zeros(3) if reference is None else np.asarray(reference, dtype=float)
    require_shape(reference, (3,), "reference")
    if not np.all(np.isfinite(reference)):
        raise fault("reference", f"is ({', '.join(f'{v:g}' for v in reference)}); expected "
                                 "three finite coordinates")
    if isinstance(n_free, bool) or not isinstance(n_free, int | np.integer) or n_free < 1:
        raise fault("n_free", f"is {n_free}; expected a whole number of modes, 1 or more")
    u = (unit_roundoff(cb.M), unit_roundoff(cb.K))
    rounding = (RoundedPart(K=cb.K, unit_roundoff=u[1], coordinates=np.arange(cb.n_c)),)
    free = normal_modes(cb.M, cb.K, rounding=rounding)
    free_hz = free.frequency_hz[: min(n_free, free.frequency_hz.size)]
    n_rigid = free.n_rigid
    if cb.geometry is None or not np.all(np.isfinite(cb.geometry.xyz)):
        return ModelCheck(component=cb, reference=reference, unit_roundoff=u, rigid_mass=None,
                          properties=None, effective=None, effective_percent=None,
                          free_free_hz=free_hz, grounding=None, free_free_rigid=n_rigid)
    R_b = geometric_rigid_body_modes(cb.geometry, reference)
    M6 = R_b.T @ cb.M[cb.n_modes:, cb.n_modes:] @ R_b
    M6 = (M6 + M6.T) / 2
    effective, percent = effective_mass(cb, R_b)
    return ModelCheck(
        component=cb, reference=reference, unit_roundoff=u, rigid_mass=M6,
        properties=mass_properties(M6), effective=effective, effective_percent=percent,
        free_free_hz=free_hz, grounding=grounding(cb, R_b), free_free_rigid=n_rigid,
    )
