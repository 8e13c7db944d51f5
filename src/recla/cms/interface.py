"""Interface forces from the Craig-Bampton model itself: boundary forces and net loads.

The boundary rows of a CB component's equations of motion (METHOD.md, Eq. 4-5) are::

    M_bq q'' + M_bb u_b'' + K_bb u_b = f_b

(``K_bq = 0``, and the component's damping acts on its modal coordinates only), where ``f_b``
is the force the rest of the system applies to the component at its boundary DOFs. So the
boundary forces are a recovery item on accelerations and displacements together::

    f_b = [M_bq  M_bb] p'' + [0  K_bb] p        (``ifl``, :func:`boundary_force_recovery`)

The **net interface load** at a reference point ``r_0`` is the resultant of ``f_b``: with
``R`` (n_b, 6) the motion of each boundary DOF for unit rigid-body motions of ``r_0``
(:func:`rigid_body_transform`), virtual work gives::

    F_net = R^T f_b = R^T [M_bq M_bb] p'' + R^T [0 K_bb] p      (``ifl_net``)

which is pyyeti's ``cb.mk_net_drms`` for the component's side. Rows are the forces along x, y,
z of the basic frame and the moments about the axes through ``r_0``. For a boundary whose
geometry describes its rigid-body motions, ``K_bb R = 0`` and the net load is the component's
inertia force alone: the total mass times a rigid acceleration, for a rigid-body motion.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_shape
from recla.cms.component import BoundaryGeometry, CraigBampton, FEComponent, Recovery
from recla.tolerances import RIGID_GEOMETRY_RTOL

AXES = ("x", "y", "z")
COMPONENT_NAMES = ("T1", "T2", "T3", "R1", "R2", "R3")
"""Nastran's names of the six components of a grid's motion, 1-6."""

IFL = "ifl"
"""The recovery name of the boundary forces."""
IFL_NET = "ifl_net"
"""The recovery name of the net interface loads."""


class GeometryWarning(UserWarning):
    """The boundary geometry does not describe rigid-body motions of the boundary stiffness."""


def boundary_force_recovery(cb: CraigBampton, labels: Sequence[str] = ()) -> Recovery:
    """The boundary forces ``f_b = [M_bq M_bb] p'' + [0 K_bb] p`` as a recovery item.

    Parameters
    ----------
    cb : CraigBampton
    labels : sequence of str, optional
        One per boundary DOF; ``"boundary k"`` (from 1) by default.

    Returns
    -------
    Recovery
        On ``"ad"``, ``n_b`` rows: the force (or moment) the rest of the system applies to the
        component at each boundary DOF, in the units of ``M p''``.
    """
    n_i = cb.n_modes
    matrix_a = np.array(cb.M[n_i:, :], dtype=float)
    matrix_d = np.zeros((cb.n_b, cb.n_c))
    matrix_d[:, n_i:] = cb.K[n_i:, n_i:]
    names = tuple(labels) or tuple(f"boundary {k + 1}" for k in range(cb.n_b))
    return Recovery(on="ad", matrix_a=matrix_a, matrix_d=matrix_d, labels=names)


def directions(geometry: BoundaryGeometry) -> NDArray[np.float64]:
    """Each boundary DOF's unit direction in the basic frame, (n_b, 3).

    Column ``(c - 1) mod 3`` of the DOF's output frame, for component ``c``.
    """
    column = (geometry.ids[:, 1] - 1) % 3
    return np.asarray(geometry.frames, dtype=float)[np.arange(geometry.n_b), :, column]


def rigid_body_transform(
    geometry: BoundaryGeometry, reference: ArrayLike
) -> NDArray[np.float64]:
    """``R`` (n_b, 6): each boundary DOF's motion for unit rigid-body motions of ``reference``.

    Notes
    -----
    For a small rigid-body motion ``(u_0, theta)`` of the point ``r_0``, a point ``r`` moves by
    ``u_0 + theta x (r - r_0)`` and turns by ``theta``. A translational DOF of direction ``e``
    sees ``e . u_0 + ((r - r_0) x e) . theta``, a rotational one ``e . theta``::

        R_k = [e_k, (r_k - r_0) x e_k]   (T1-T3),      R_k = [0, e_k]   (R1-R3)
    """
    r_0 = np.asarray(reference, dtype=float)
    require_shape(r_0, (3,), "reference")
    e = directions(geometry)
    arm = np.asarray(geometry.xyz, dtype=float) - r_0
    translational = geometry.ids[:, 1] <= 3
    R = np.zeros((geometry.n_b, 6))
    R[translational, :3] = e[translational]
    R[translational, 3:] = np.cross(arm[translational], e[translational])
    R[~translational, 3:] = e[~translational]
    return R


def net_load_recovery(
    cb: CraigBampton, geometry: BoundaryGeometry, reference: ArrayLike | None = None
) -> Recovery:
    """The net interface loads at ``reference`` as a recovery item (``ifl_net``, 6 rows).

    Parameters
    ----------
    cb : CraigBampton
    geometry : BoundaryGeometry
        The boundary DOFs' grids, locations and frames (``n_b`` rows).
    reference : array_like, shape (3,), optional
        The point the moments are taken about (basic frame); the centroid of the boundary
        grids' locations by default.

    Returns
    -------
    Recovery
        On ``"ad"``: ``R^T [M_bq M_bb]`` and ``R^T [0 K_bb]``; rows ``Fx, Fy, Fz`` (force
        units) and ``Mx, My, Mz`` (force times length) applied to the component.

    Warns
    -----
    GeometryWarning
        When ``K_bb R`` is not zero to :data:`~recla.tolerances.RIGID_GEOMETRY_RTOL`: the
        geometry does not describe rigid-body motions of the boundary (wrong locations, units
        or frames), so the net loads include elastic boundary forces.
    """
    if geometry.n_b != cb.n_b:
        raise fault("/boundary_ids", f"has {geometry.n_b} rows for {cb.n_b} boundary DOFs")
    xyz = np.asarray(geometry.xyz, dtype=float)
    r_0 = xyz.mean(axis=0) if reference is None else np.asarray(reference, dtype=float)
    R = rigid_body_transform(geometry, r_0)
    K_bb = cb.K[cb.n_modes :, cb.n_modes :]
    strain = float(np.max(np.abs(K_bb @ R), initial=0.0))
    scale = float(np.max(np.abs(cb.K), initial=0.0)) * max(1.0, float(np.max(np.abs(R))))
    if strain > RIGID_GEOMETRY_RTOL * scale:
        warnings.warn(GeometryWarning(
            f"the boundary geometry does not move the interface rigidly in K_bb (max|K_bb R| ="
            f" {strain:.3g}, {strain / scale:.2g} of max|K|): check its locations, units "
            "and frames; the net loads include elastic boundary forces"), stacklevel=2)
    ifl = boundary_force_recovery(cb)
    terms = ifl.terms
    where = ", ".join(f"{v:.6g}" for v in r_0)
    labels = tuple(f"F{a} (net)" for a in AXES) + tuple(f"M{a} about ({where})" for a in AXES)
    return Recovery(on="ad", matrix_a=R.T @ terms["a"], matrix_d=R.T @ terms["d"],
                    labels=labels)


def geometry_labels(geometry: BoundaryGeometry, grid: str = "grid") -> tuple[str, ...]:
    """``"grid 101 T1"`` for each boundary DOF."""
    return tuple(f"{grid} {g} {COMPONENT_NAMES[c - 1]}" for g, c in geometry.ids)


def fe_boundary_geometry(fe: FEComponent) -> BoundaryGeometry | None:
    """The boundary geometry of an FE component with ``xyz`` (None without).

    Each boundary DOF's "grid" is its DOF index (the FE file has no grid numbers) and its
    frame the basic frame.
    """
    if fe.xyz is None or fe.components is None:
        return None
    b = fe.boundary
    ids = np.column_stack([b, fe.components[b]]).astype(np.int64)
    frames = np.broadcast_to(np.eye(3), (b.size, 3, 3)).copy()
    return BoundaryGeometry(ids=ids, xyz=np.asarray(fe.xyz, dtype=float)[b], frames=frames)


def with_interface_recovery(
    cb: CraigBampton,
    geometry: BoundaryGeometry | None = None,
    reference: ArrayLike | None = None,
    labels: Sequence[str] = (),
) -> CraigBampton:
    """``cb`` with ``ifl`` added, and ``ifl_net`` where the boundary geometry is known (every
    boundary coordinate located).

    Parameters
    ----------
    cb : CraigBampton
    geometry : BoundaryGeometry, optional
        Defaults to ``cb.geometry``; without either, only ``ifl`` is added.
    reference : array_like, shape (3,), optional
        The net loads' reference point (see :func:`net_load_recovery`).
    labels : sequence of str, optional
        Labels of the boundary forces; from the geometry (``"grid 101 T1"``) by default.
    """
    geometry = geometry if geometry is not None else cb.geometry
    names = tuple(labels) or (geometry_labels(geometry) if geometry is not None else ())
    recovery = dict(cb.recovery)
    recovery[IFL] = boundary_force_recovery(cb, names)
    if geometry is not None and np.all(np.isfinite(geometry.xyz)):
        recovery[IFL_NET] = net_load_recovery(cb, geometry, reference)
    return cb.with_(recovery=recovery)


def with_fe_interface(cb: CraigBampton, fe: FEComponent) -> CraigBampton:
    """``cb`` reduced from ``fe`` with ``ifl`` (labels ``"dof 24 T1"``, or ``"dof 24"`` without
    ``/xyz``) and, where ``fe`` has ``xyz``, ``ifl_net`` about the boundary's centroid: what
    ``recla reduce`` writes."""
    geometry = fe_boundary_geometry(fe)
    labels = (geometry_labels(geometry, grid="dof") if geometry is not None
              else tuple(f"dof {k}" for k in fe.boundary))
    return with_interface_recovery(cb, geometry, labels=labels)


def with_interface_refreshed(cb: CraigBampton) -> CraigBampton:
    """``cb`` with its ``ifl`` and ``ifl_net`` recomputed from its own ``M`` and ``K``: what a
    change of the mass or stiffness must be followed by (no-op without ``ifl``).

    Notes
    -----
    ``ifl`` is rebuilt by :func:`boundary_force_recovery` with its labels. ``ifl_net`` is a
    fixed combination ``T`` (6, n_b) of the ``ifl`` rows (``R^T`` of
    :func:`net_load_recovery`), which the old pair holds: ``T`` solves
    ``ifl_net_a = T ifl_a`` exactly (``ifl_a = [M_bq M_bb]`` has full row rank), so the net
    loads keep their reference point without the geometry.
    """
    if IFL not in cb.recovery:
        return cb
    recovery = dict(cb.recovery)
    old = recovery[IFL]
    ifl = boundary_force_recovery(cb, old.labels)
    recovery[IFL] = ifl
    if IFL_NET in recovery:
        net = recovery[IFL_NET]
        T = np.linalg.lstsq(old.terms["a"].T, net.terms["a"].T, rcond=None)[0].T
        recovery[IFL_NET] = Recovery(on="ad", matrix_a=T @ ifl.terms["a"],
                                     matrix_d=T @ ifl.terms["d"], labels=net.labels)
    return cb.with_(recovery=recovery)
