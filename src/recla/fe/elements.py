"""The 3-D Euler-Bernoulli beam element: 12 DOF, stiffness and lumped or consistent mass.

Each node has six DOFs in the order ``ux, uy, uz, rx, ry, rz``: three translations (m), then
three small rotations (rad), about the global axes. An element's twelve DOFs are node 1's six,
then node 2's six.

The element matrices are written in local axes (:func:`local_stiffness`, :func:`local_mass`)
and turned to global axes by :func:`beam_element`. The local axes come from
:func:`direction_cosines`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_shape

MassKind = Literal["lumped", "consistent"]
"""The two mass models: half the element mass on each node's translations, or consistent."""

COINCIDENT_RTOL = 1e-12
"""Element lengths below this fraction of the node coordinates count as zero."""

PARALLEL_RTOL = 1e-8
"""``|x cross up| / |up|`` below this counts as ``up`` parallel to the element axis."""


@dataclass(frozen=True, eq=False)
class BeamSection:
    """Cross-section properties of a uniform beam, per unit length.

    Parameters
    ----------
    EA : float
        Axial stiffness, N.
    EIy, EIz : float
        Bending stiffness about the local y and local z axes, N m^2. ``EIy`` resists the
        deflection ``w`` along local z; ``EIz`` resists ``v`` along local y.
    GJ : float
        Torsional stiffness, N m^2.
    mass_per_length : float
        Mass per unit length ``m``, kg/m.
    polar_inertia_per_length : float
        Mass moment of inertia per unit length about the beam axis, kg m. Only the consistent
        mass uses it, for the torsional inertia; with 0 the twist DOFs are massless.
    """

    EA: float
    EIy: float
    EIz: float
    GJ: float
    mass_per_length: float
    polar_inertia_per_length: float = 0.0

    def scaled(self, stiffness: float = 1.0, mass: float = 1.0) -> BeamSection:
        """A new section with every stiffness times ``stiffness`` and every mass times ``mass``.

        For example ``section.scaled(stiffness=2.0)`` is the paper's design change.
        """
        return replace(
            self,
            EA=stiffness * self.EA,
            EIy=stiffness * self.EIy,
            EIz=stiffness * self.EIz,
            GJ=stiffness * self.GJ,
            mass_per_length=mass * self.mass_per_length,
            polar_inertia_per_length=mass * self.polar_inertia_per_length,
        )


def direction_cosines(p1: ArrayLike, p2: ArrayLike, up: ArrayLike) -> NDArray[np.float64]:
    """The rotation from global to local axes of the element from ``p1`` to ``p2``.

    Parameters
    ----------
    p1, p2 : array_like, shape (3,)
        Coordinates of the element's first and second node, m.
    up : array_like, shape (3,)
        Orientation vector, any length; it must not be parallel to the element axis.

    Returns
    -------
    Lambda : ndarray, shape (3, 3)
        Rows are the local x, y and z unit vectors in global components, so that
        ``u_local = Lambda @ u_global``.

    Raises
    ------
    InputError
        If the element has zero length or ``up`` is (nearly) parallel to its axis.

    Notes
    -----
    Local x runs along the axis, from ``p1`` to ``p2``. Local y lies in the plane of x and
    ``up``, on the side of ``up``; local z completes the right-handed triad::

        x = (p2 - p1) / |p2 - p1|,    z = (x × up) / |x × up|,    y = z × x

    This is the convention of the Nastran CBAR orientation vector v.
    """
    p1 = np.asarray(p1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    up = np.asarray(up, dtype=float)
    for name, vector in (("p1", p1), ("p2", p2), ("up", up)):
        require_shape(vector, (3,), name)
    axis = p2 - p1
    L = float(np.linalg.norm(axis))
    scale = max(float(np.linalg.norm(p1)), float(np.linalg.norm(p2)))
    if not L > COINCIDENT_RTOL * scale:
        raise fault("p1, p2", f"coincide at {p1.tolist()}: the element has zero length")
    x = axis / L
    normal = np.cross(x, up)
    if not np.linalg.norm(normal) > PARALLEL_RTOL * np.linalg.norm(up):
        raise fault("up", f"{up.tolist()} is parallel to the element axis {x.tolist()}")
    z = normal / np.linalg.norm(normal)
    y = np.cross(z, x)
    return np.array([x, y, z])


def _bending(L: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Hermite-cubic stiffness (times L^3) and mass (times 420/L) for ``[v1, θ1, v2, θ2]``."""
    k = np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L**2, -6 * L, 2 * L**2],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L**2, -6 * L, 4 * L**2],
        ]
    )
    m = np.array(
        [
            [156.0, 22 * L, 54.0, -13 * L],
            [22 * L, 4 * L**2, 13 * L, -3 * L**2],
            [54.0, 13 * L, 156.0, -22 * L],
            [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
        ]
    )
    return k, m


_AXIAL = np.array([0, 6])
_TORSION = np.array([3, 9])
_PLANE_XY = np.array([1, 5, 7, 11])  # v, θz: θz = +dv/dx
_PLANE_XZ = np.array([2, 4, 8, 10])  # w, θy: θy = -dw/dx
_FLIP = np.diag([1.0, -1.0, 1.0, -1.0])


def _require_length(L: float) -> None:
    if not (np.isfinite(L) and L > 0):
        raise fault("L", f"is {L}, expected a positive element length")


def local_stiffness(section: BeamSection, L: float) -> NDArray[np.float64]:
    """Stiffness matrix of the element in local axes.

    Parameters
    ----------
    section : BeamSection
        Section properties.
    L : float
        Element length, m.

    Returns
    -------
    K : ndarray, shape (12, 12)
        Local stiffness; N/m, N/rad and N m/rad in the blocks that pair translations and
        rotations.

    Notes
    -----
    Axial displacement ``u`` and twist ``θx`` vary linearly along the element, which gives
    ``EA/L [[1, -1], [-1, 1]]`` and ``GJ/L [[1, -1], [-1, 1]]``.

    Bending uses the cubic Hermite functions of ``ξ = x/L``::

        N1 = 1 - 3ξ² + 2ξ³,  N2 = L(ξ - 2ξ² + ξ³),  N3 = 3ξ² - 2ξ³,  N4 = L(ξ³ - ξ²)

    and ``K = EI ∫ N''^T N'' dx``. In the x-y plane the rotation is ``θz = +dv/dx``, so
    ``v = N1 v1 + N2 θz1 + N3 v2 + N4 θz2`` on ``[v1, θz1, v2, θz2]`` and::

        EIz/L³ [[ 12,   6L,  -12,   6L ],
                [ 6L,  4L²,  -6L,  2L² ],
                [-12,  -6L,   12,  -6L ],
                [ 6L,  2L²,  -6L,  4L² ]]

    In the x-z plane a positive rotation about y lowers ``w`` ahead of the node, so
    ``θy = -dw/dx`` and the same matrix with ``EIy`` acts on ``[w1, -θy1, w2, -θy2]``: every
    term that pairs a deflection with a rotation changes sign. Hermite cubics solve the
    homogeneous beam equation ``EI w'''' = 0`` exactly, so the static response to nodal loads
    is exact.
    """
    _require_length(L)
    k, _ = _bending(L)
    K = np.zeros((12, 12))
    K[np.ix_(_AXIAL, _AXIAL)] = section.EA / L * np.array([[1.0, -1.0], [-1.0, 1.0]])
    K[np.ix_(_TORSION, _TORSION)] = section.GJ / L * np.array([[1.0, -1.0], [-1.0, 1.0]])
    K[np.ix_(_PLANE_XY, _PLANE_XY)] = section.EIz / L**3 * k
    K[np.ix_(_PLANE_XZ, _PLANE_XZ)] = section.EIy / L**3 * (_FLIP @ k @ _FLIP)
    return K


def local_mass(section: BeamSection, L: float, kind: MassKind) -> NDArray[np.float64]:
    """Mass matrix of the element in local axes.

    Parameters
    ----------
    section : BeamSection
        Section properties.
    L : float
        Element length, m.
    kind : {"lumped", "consistent"}
        The mass model.

    Returns
    -------
    M : ndarray, shape (12, 12)
        Local mass; kg, kg m and kg m^2 in the translation, mixed and rotation blocks.

    Notes
    -----
    ``"lumped"`` puts half the element mass, ``m L / 2``, on each of the three translations of
    each node and nothing on the rotations, which are massless. This is the paper's model.

    ``"consistent"`` is ``M = ∫ N^T m N dx`` with the stiffness's shape functions. Axial and
    twist give ``m L/6 [[2, 1], [1, 2]]`` and ``ρJ L/6 [[2, 1], [1, 2]]``, with ``ρJ`` the
    polar inertia per length. Bending in each plane gives, on ``[v1, θz1, v2, θz2]``::

        m L/420 [[ 156,   22L,   54,  -13L ],
                 [ 22L,   4L²,  13L,  -3L² ],
                 [  54,   13L,  156,  -22L ],
                 [-13L,  -3L², -22L,   4L² ]]

    and the same on ``[w1, -θy1, w2, -θy2]`` in the x-z plane (see :func:`local_stiffness`).
    Rotary inertia of the cross-section in bending is neglected (Euler-Bernoulli).
    """
    _require_length(L)
    m = section.mass_per_length
    if kind == "lumped":
        return np.diag(np.tile([m * L / 2] * 3 + [0.0] * 3, 2))
    if kind != "consistent":
        raise fault("mass", f"is {kind!r}, expected 'lumped' or 'consistent'")
    _, b = _bending(L)
    pair = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6
    M = np.zeros((12, 12))
    M[np.ix_(_AXIAL, _AXIAL)] = m * L * pair
    M[np.ix_(_TORSION, _TORSION)] = section.polar_inertia_per_length * L * pair
    M[np.ix_(_PLANE_XY, _PLANE_XY)] = m * L / 420 * b
    M[np.ix_(_PLANE_XZ, _PLANE_XZ)] = m * L / 420 * (_FLIP @ b @ _FLIP)
    return M


def _require_section(section: BeamSection) -> None:
    for field in fields(section):
        value = getattr(section, field.name)
        if not (np.isfinite(value) and value >= 0):
            raise fault("section", f"{field.name} is {value}, expected finite and >= 0")


def beam_element(
    section: BeamSection, p1: ArrayLike, p2: ArrayLike, up: ArrayLike, mass: MassKind
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and mass of a beam element in global axes.

    Parameters
    ----------
    section : BeamSection
        Section properties; every value must be finite and non-negative.
    p1, p2 : array_like, shape (3,)
        Node coordinates, m.
    up : array_like, shape (3,)
        Orientation vector; local y lies in the plane of the axis and ``up``
        (see :func:`direction_cosines`).
    mass : {"lumped", "consistent"}
        The mass model (see :func:`local_mass`).

    Returns
    -------
    K : ndarray, shape (12, 12)
        Global stiffness on ``[ux, uy, uz, rx, ry, rz]`` of node 1, then of node 2.
    M : ndarray, shape (12, 12)
        Global mass on the same DOFs.

    Notes
    -----
    Translations and small rotations both transform as vectors, so with ``Λ`` from
    :func:`direction_cosines` the local DOFs are ``T u`` with ``T = blkdiag(Λ, Λ, Λ, Λ)``,
    and equal virtual work gives ``K = T^T K_local T`` and ``M = T^T M_local T``. Both are
    symmetrised, ``(A + A^T)/2``, to remove the round-off of the triple product. The lumped
    mass is ``m L/2`` times the identity on each node's translations, the same in every axes,
    so it is not transformed and stays exactly diagonal.
    """
    _require_section(section)
    Lambda = direction_cosines(p1, p2, up)
    L = float(np.linalg.norm(np.asarray(p2, dtype=float) - np.asarray(p1, dtype=float)))
    T = np.kron(np.eye(4), Lambda)
    K = T.T @ local_stiffness(section, L) @ T
    M = local_mass(section, L, mass)
    if mass == "consistent":
        M = T.T @ M @ T
    return (K + K.T) / 2, (M + M.T) / 2
