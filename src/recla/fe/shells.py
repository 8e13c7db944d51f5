"""The 4-node flat shell element (MITC4 plate plus incompatible-mode membrane) and shell meshes.

Each node has the six DOFs of :mod:`recla.fe.elements`, ``ux, uy, uz, rx, ry, rz``: translations
(m) and small rotations (rad) about the global axes, so beams and shells can share nodes. A
quad's 24 DOFs are node 1's six, then node 2's, 3's and 4's. Shell and beam matrices built on
the same node numbering add::

    shells = rectangle_mesh([0, 0, 0], [1, 0, 0], [0, 1, 0], 8, 8, section)
    K_s, M_s = assemble_shells(shells, n_nodes=n_nodes)
    K, M = K_beams + K_s, M_beams + M_s
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, fields, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from recla.checks import fault, require_finite, require_shape
from recla.errors import InputError
from recla.fe.assembly import scatter

SHEAR_CORRECTION = 5.0 / 6.0
"""Transverse shear correction factor of the Mindlin plate."""

DRILL_FACTOR = 1e-3
"""Drilling penalty modulus as a fraction of the membrane shear stiffness ``G t``."""

AREA_RTOL = 1e-12
"""Quads smaller than this fraction of their coordinates, or with an area or corner Jacobian
below this fraction of their squared size, count as degenerate."""

_XI = np.array([-1.0, 1.0, 1.0, -1.0])
_ETA = np.array([-1.0, -1.0, 1.0, 1.0])
_G = 1.0 / np.sqrt(3.0)
_GAUSS = ((-_G, -_G), (_G, -_G), (_G, _G), (-_G, _G))  # 2 x 2 rule, unit weights
_MEMBRANE = np.array([[6 * i, 6 * i + 1, 6 * i + 5] for i in range(4)]).ravel()  # u, v, θz
_PLATE = np.array([[6 * i + 2, 6 * i + 3, 6 * i + 4] for i in range(4)]).ravel()  # w, θx, θy


@dataclass(frozen=True, eq=False)
class ShellSection:
    """A uniform isotropic shell.

    Parameters
    ----------
    E : float
        Young's modulus, Pa.
    nu : float
        Poisson's ratio, in (-1, 0.5).
    thickness : float
        Thickness ``t``, m.
    density : float
        Mass density ``ρ``, kg/m^3.
    """

    E: float
    nu: float
    thickness: float
    density: float

    def scaled(self, stiffness: float = 1.0, mass: float = 1.0) -> ShellSection:
        """A new section with ``E`` times ``stiffness`` and ``density`` times ``mass``."""
        return replace(self, E=stiffness * self.E, density=mass * self.density)


def _require_section(section: ShellSection) -> None:
    for field in fields(section):
        value = getattr(section, field.name)
        if not np.isfinite(value):
            raise fault("section", f"{field.name} is {value}, expected a finite number")
    for name in ("E", "thickness", "density"):
        if not getattr(section, name) > 0:
            raise fault("section", f"{name} is {getattr(section, name)}, expected > 0")
    if not -1.0 < section.nu < 0.5:
        raise fault("section", f"nu is {section.nu}, expected in (-1, 0.5)")


def _shape(xi: float, eta: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bilinear shape functions (4,) and their ξ, η derivatives (2, 4) at ``(xi, eta)``."""
    N = (1 + xi * _XI) * (1 + eta * _ETA) / 4
    dN = np.array([_XI * (1 + eta * _ETA), _ETA * (1 + xi * _XI)]) / 4
    return N, dN


def shell_axes(xyz: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The local axes of a quad and its node coordinates projected on its mean plane.

    Parameters
    ----------
    xyz : array_like, shape (4, 3)
        Node coordinates, m, in order around the quad.

    Returns
    -------
    Lambda : ndarray, shape (3, 3)
        Rows are the local x, y and z unit vectors in global components
        (``u_local = Lambda @ u_global``).
    xy : ndarray, shape (4, 2)
        Local in-plane node coordinates from the centroid of the nodes, m.

    Raises
    ------
    InputError
        If the quad has (nearly) zero area, or is not convex in its mean plane.

    Notes
    -----
    Local z is the unit normal ``(x3 - x1) × (x4 - x2)`` of the diagonals, so the nodes run
    counter-clockwise about it whichever way they are listed. Local x is the mean of the
    directions of the edges 1-2 and 4-3, ``(x2 + x3 - x1 - x4)/2``, made perpendicular to z;
    local y is ``z × x``. The mean plane passes through the centroid with normal z; a warped
    quad's nodes are projected on it along z.
    """
    xyz = np.asarray(xyz, dtype=float)
    require_shape(xyz, (4, 3), "xyz")
    require_finite(xyz, "xyz")
    centroid = xyz.mean(axis=0)
    r = xyz - centroid
    normal = np.cross(r[2] - r[0], r[3] - r[1])
    size = float(np.linalg.norm(r, axis=1).max())
    if not (
        size > AREA_RTOL * float(np.abs(xyz).max())
        and np.linalg.norm(normal) / 2 > AREA_RTOL * size**2
    ):
        raise fault("xyz", f"{xyz.tolist()} has zero area")
    z = normal / np.linalg.norm(normal)
    x = (r[1] + r[2] - r[0] - r[3]) / 2
    x -= (x @ z) * z
    if not np.linalg.norm(x) > AREA_RTOL * size:
        raise fault("xyz", f"{xyz.tolist()} is not a convex quad")
    x /= np.linalg.norm(x)
    Lambda = np.array([x, np.cross(z, x), z])
    xy = r @ Lambda[:2].T
    edges = np.roll(xy, -1, axis=0) - xy  # edge i runs from node i to node i + 1
    before = np.roll(edges, 1, axis=0)
    corners = before[:, 0] * edges[:, 1] - before[:, 1] * edges[:, 0]  # 4 det J at node i
    if np.any(corners <= AREA_RTOL * size**2):
        bad = int(np.argmin(corners))
        raise fault(
            "xyz", f"is not a convex quad: the Jacobian is not positive at node {bad + 1}"
        )
    return Lambda, xy


def _membrane(section: ShellSection, xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """In-plane stiffness (12, 12) on ``[u, v, θz]`` of each node (see :func:`shell_element`)."""
    E, nu, t = section.E, section.nu, section.thickness
    C = E * t / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    alpha = DRILL_FACTOR * E * t / (2 * (1 + nu))
    J0 = _shape(0.0, 0.0)[1] @ xy
    det0 = float(np.linalg.det(J0))
    K_cc, K_ci, K_ii = np.zeros((8, 8)), np.zeros((8, 4)), np.zeros((4, 4))
    K_drill = np.zeros((12, 12))
    for xi, eta in _GAUSS:
        N, dN = _shape(xi, eta)
        J = dN @ xy
        det = float(np.linalg.det(J))
        dx = np.linalg.solve(J, dN)
        dP = np.linalg.solve(J0, np.diag([-2 * xi, -2 * eta])) * det0 / det
        B = np.zeros((3, 8))
        B[0, 0::2], B[1, 1::2], B[2, 0::2], B[2, 1::2] = dx[0], dx[1], dx[1], dx[0]
        B_i = np.zeros((3, 4))
        B_i[0, 0::2], B_i[1, 1::2], B_i[2, 0::2], B_i[2, 1::2] = dP[0], dP[1], dP[1], dP[0]
        K_cc += B.T @ C @ B * det
        K_ci += B.T @ C @ B_i * det
        K_ii += B_i.T @ C @ B_i * det
        g = np.zeros(12)
        g[0::3], g[1::3], g[2::3] = dx[1] / 2, -dx[0] / 2, N
        K_drill += alpha * det * np.outer(g, g)
    K_uv = K_cc - K_ci @ np.linalg.solve(K_ii, K_ci.T)
    K = K_drill
    uv = np.array([0, 1, 3, 4, 6, 7, 9, 10])
    K[np.ix_(uv, uv)] += K_uv
    return K


def _covariant_shear(xy: NDArray[np.float64], xi: float, eta: float, d: int) -> NDArray[np.float64]:
    """Row (12,) on ``[w, θx, θy]`` of each node giving ``γ_ξz`` (d = 0) or ``γ_ηz`` (d = 1)."""
    N, dN = _shape(xi, eta)
    J = dN @ xy
    row = np.zeros(12)
    row[0::3], row[1::3], row[2::3] = dN[d], -J[d, 1] * N, J[d, 0] * N
    return row


def _plate(section: ShellSection, xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Bending and shear stiffness (12, 12) on ``[w, θx, θy]`` of each node (MITC4)."""
    E, nu, t = section.E, section.nu, section.thickness
    D = E * t**3 / (12 * (1 - nu**2)) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    kGt = SHEAR_CORRECTION * E * t / (2 * (1 + nu))
    A, C = _covariant_shear(xy, 0.0, 1.0, 0), _covariant_shear(xy, 0.0, -1.0, 0)
    B, D_tie = _covariant_shear(xy, -1.0, 0.0, 1), _covariant_shear(xy, 1.0, 0.0, 1)
    K = np.zeros((12, 12))
    for xi, eta in _GAUSS:
        _, dN = _shape(xi, eta)
        J = dN @ xy
        det = float(np.linalg.det(J))
        dx = np.linalg.solve(J, dN)
        B_b = np.zeros((3, 12))
        B_b[0, 2::3], B_b[1, 1::3], B_b[2, 2::3], B_b[2, 1::3] = dx[0], -dx[1], dx[1], -dx[0]
        covariant = np.array([(1 + eta) * A + (1 - eta) * C, (1 + xi) * D_tie + (1 - xi) * B]) / 2
        B_s = np.linalg.solve(J, covariant)
        K += (B_b.T @ D @ B_b + kGt * B_s.T @ B_s) * det
    return K


def shell_element(
    section: ShellSection, xyz: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and lumped mass of a 4-node flat shell element in global axes.

    Parameters
    ----------
    section : ShellSection
        Material and thickness.
    xyz : array_like, shape (4, 3)
        Node coordinates, m, in order around a flat or nearly flat convex quad; the
        local axes and the mean plane are those of :func:`shell_axes`.

    Returns
    -------
    K : ndarray, shape (24, 24)
        Global stiffness on ``[ux, uy, uz, rx, ry, rz]`` of node 1, 2, 3, then 4.
    M : ndarray, shape (24, 24)
        Global lumped mass on the same DOFs, diagonal; kg and kg m^2.

    Raises
    ------
    InputError
        For a bad section (``E``, ``thickness`` or ``density`` not positive, ``nu`` outside
        (-1, 0.5)) or a degenerate or non-convex quad.

    Notes
    -----
    In local axes, with ``x, y`` in the mean plane and bilinear isoparametric interpolation
    ``N_i(ξ, η)`` of every nodal DOF, the stiffness is the sum of three uncoupled parts, each
    integrated with the 2 x 2 Gauss rule.

    *Membrane* (``u, v``): plane stress, ``C = E t/(1 - ν²) [[1, ν, 0], [ν, 1, 0],
    [0, 0, (1 - ν)/2]]``, with Wilson's incompatible modes ``1 - ξ²`` and ``1 - η²`` added to
    ``u`` and ``v`` and condensed out (QM6). Their strains use the centre Jacobian ``J0`` and
    are scaled by ``det J0 / det J`` (Taylor), so they integrate to zero and the element passes
    the constant-strain patch test on any convex quad; on rectangles in-plane bending is exact.

    *Plate* (``w, θx, θy``): Mindlin-Reissner. With ``θ`` the rotation vector, the in-plane
    displacement at height ``z`` is ``θ × z e_z = z (θy, -θx)``, so the curvatures are
    ``κ = [θy,x, -θx,y, θy,y - θx,x]`` with moments ``D κ``, ``D = E t³/(12 (1 - ν²))`` times
    the matrix of ``C``, and the transverse shears are ``γxz = w,x + θy``, ``γyz = w,y - θx``
    with stiffness ``k G t``, ``k = 5/6``. A Kirchhoff plate has ``θy = -w,x`` and
    ``θx = w,y``, the beam element's convention. The shear strains follow MITC4 (Bathe and
    Dvorkin): the covariant strains ``γ_ξz = w,ξ + x,ξ θy - y,ξ θx`` and ``γ_ηz`` (same with
    η) are sampled at the edge midpoints A (0, 1), C (0, -1) and B (-1, 0), D (1, 0),
    interpolated as ``γ_ξz = ((1 + η) γ_A + (1 - η) γ_C)/2`` and
    ``γ_ηz = ((1 + ξ) γ_D + (1 - ξ) γ_B)/2``, and turned to Cartesian strains by ``J^-1``.
    This is free of shear locking and of spurious zero-energy modes.

    *Drilling* (``θz``, the rotation about the normal): a penalty
    ``α ∫ (θz - ω)² dA`` ties it to the in-plane rotation ``ω = (v,x - u,y)/2`` (Hughes and
    Brezzi), with ``α`` = :data:`DRILL_FACTOR` ``G t``. Rigid rotation has ``θz = ω`` and no
    energy, so the element has exactly six zero-energy modes and a flat mesh has no singular
    drilling DOFs. The penalty is fictitious: it stiffens in-plane bending of a coarse mesh by
    up to about ``α/(G t)``, and a beam moment about a shell's normal is resisted only
    through it.

    The local DOFs of node ``i`` are ``Λ`` times its translation and rotation, ``Λ`` from
    :func:`shell_axes`. A warped quad's node ``x_i`` is joined to its projection ``p_i`` by a
    rigid offset, ``u(p_i) = u_i + θ_i × (p_i - x_i)``, so rigid motion of the true nodes is
    strain-free. So ``K = W^T T^T K_local T W`` with ``T = blkdiag(Λ, ..., Λ)`` and ``W``
    the offsets, symmetrised.

    The mass is lumped at the nodes: a quarter of ``ρ t A`` on each translation and a quarter
    of the rotary inertia ``ρ t³ A/12`` on each of the three rotations, ``A`` the area. The
    drilling inertia is fictitious; with it equal to the bending one, each node's rotational
    mass is isotropic, so ``M`` is the same diagonal in local and global axes.
    """
    _require_section(section)
    xyz = np.asarray(xyz, dtype=float)
    Lambda, xy = shell_axes(xyz)
    K_local = np.zeros((24, 24))
    K_local[np.ix_(_MEMBRANE, _MEMBRANE)] = _membrane(section, xy)
    K_local[np.ix_(_PLATE, _PLATE)] = _plate(section, xy)
    offsets = xy @ Lambda[:2] - (xyz - xyz.mean(axis=0))
    W = np.eye(24)
    for i, d in enumerate(offsets):
        W[6 * i : 6 * i + 3, 6 * i + 3 : 6 * i + 6] = -np.array(
            [[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]]
        )
    TW = np.kron(np.eye(8), Lambda) @ W
    K = TW.T @ K_local @ TW
    area = float(np.linalg.norm(np.cross(xyz[2] - xyz[0], xyz[3] - xyz[1]))) / 2
    rho_t_A = section.density * section.thickness * area
    M = np.diag(np.tile([rho_t_A / 4] * 3 + [rho_t_A * section.thickness**2 / 48] * 3, 4))
    return (K + K.T) / 2, M


@dataclass(frozen=True, eq=False)
class ShellModel:
    """A mesh of 4-node shell elements.

    Parameters
    ----------
    nodes : ndarray, shape (n_nodes, 3)
        Node coordinates, m.
    quads : ndarray of int64, shape (n_el, 4)
        The four node indices of each element, in order around it.
    sections : tuple of ShellSection, length n_el
        The section of each element.
    """

    nodes: NDArray[np.float64]
    quads: NDArray[np.int64]
    sections: tuple[ShellSection, ...]

    def with_sections(self, sections: Iterable[ShellSection]) -> ShellModel:
        """The same mesh with new element sections (one per element)."""
        return replace(self, sections=tuple(sections))


def _require_model(model: ShellModel, n_nodes: int | None) -> int:
    require_shape(model.nodes, (None, 3), "model.nodes")
    require_finite(model.nodes, "model.nodes")
    n_mesh = len(model.nodes)
    if n_nodes is None:
        n_nodes = n_mesh
    if isinstance(n_nodes, bool) or not isinstance(n_nodes, int | np.integer):
        raise fault("n_nodes", f"is {n_nodes!r}, expected an integer")
    if n_nodes < n_mesh:
        raise fault("n_nodes", f"is {n_nodes}, but the mesh has {n_mesh} nodes")
    quads = np.asarray(model.quads)
    require_shape(quads, (None, 4), "model.quads")
    if quads.dtype.kind not in "iu":
        raise fault("model.quads", f"has dtype {quads.dtype}, expected integers")
    if quads.size and (quads.min() < 0 or quads.max() >= n_mesh):
        raise fault("model.quads", f"refers to a node outside [0, {n_mesh})")
    if len(model.sections) != len(quads):
        raise fault(
            "model.sections", f"has {len(model.sections)} sections for {len(quads)} quads"
        )
    return int(n_nodes)


def assemble_shells(
    model: ShellModel, n_nodes: int | None = None
) -> tuple[sp.csr_array, sp.csr_array]:
    """Global stiffness and mass matrices of a shell model.

    Parameters
    ----------
    model : ShellModel
        The mesh.
    n_nodes : int, optional
        Number of nodes of the whole model, at least ``len(model.nodes)`` (the default). With
        the shell nodes first in a larger node list, the matrices add to those of other
        elements, e.g. beams from :func:`recla.fe.assembly.assemble`.

    Returns
    -------
    K : scipy.sparse.csr_array, shape (6 n_nodes, 6 n_nodes)
        Stiffness, symmetric positive semidefinite; N/m, N/rad, N m/rad.
    M : scipy.sparse.csr_array, shape (6 n_nodes, 6 n_nodes)
        Lumped mass, diagonal; kg, kg m^2.

    Raises
    ------
    InputError
        For a malformed mesh, or a bad quad or section; the message names the quad.

    Notes
    -----
    Quad ``e`` with nodes ``(a, b, c, d)`` maps its 24 DOFs to ``[6a .. 6a+5, ..., 6d ..
    6d+5]``; the global matrices are the sums of the element matrices scattered on those
    DOFs, as in :func:`recla.fe.assembly.assemble`: COO triplets summed on conversion to CSR,
    exact zeros dropped.
    """
    n_nodes = _require_model(model, n_nodes)
    n_dof = 6 * n_nodes
    quads = np.asarray(model.quads, dtype=np.int64)
    n_el = len(quads)
    K_e = np.zeros((n_el, 24, 24))
    M_e = np.zeros((n_el, 24, 24))
    for e, (quad, section) in enumerate(zip(quads, model.sections, strict=True)):
        try:
            K_e[e], M_e[e] = shell_element(section, model.nodes[quad])
        except InputError as error:
            raise InputError(f"{error}", parameter=f"quad {e}") from None
    return scatter(K_e, quads, n_dof), scatter(M_e, quads, n_dof)
