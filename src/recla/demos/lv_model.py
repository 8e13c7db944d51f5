"""A launch vehicle at scale: a shell model of about N DOFs, for CLA and reanalysis timings.

The beam-line LVs of the benchmarks are far easier to solve than a vendor's shell model. This
one is built like the latter, on one mesh of flat 4-node shells (:mod:`recla.fe.shells`)
stacked ring by ring along z, the flight axis, tail at z = 0 (all values invented, sized like a
two-stage medium launcher):

============  =============  ===========================================================
section       z (m)          wall
============  =============  ===========================================================
stage 1       0 - 28         aluminium, 9 mm (isogrid smeared), tanks at 2 - 26 m
interstage    28 - 31        CFRP, 6 mm
stage 2       31 - 41        aluminium, 6 mm, tanks at 32 - 39 m
adapter       41 - 42.2      aluminium cone, 12 mm, from the 1.8 m radius to 0.6 m
============  =============  ===========================================================

Ring frames (beams round the circumference) stand about every metre and at every section
joint. The propellant is lumped on centre nodes at the frames inside the tanks, each joined to
its frame by eight spokes (the usual spider of a fluid mass), with the rotary inertia of a disc
slice. The engines hang below the tail on a thrust cone of beams from every tail-ring node;
the fairing's mass is spread on stage 2's top frame. The spacecraft's single interface node
sits at the adapter's apex, on spokes from every node of its top ring; its ``rz`` is removed
(torsion held there, as in the SC-LV demo, whose spacecraft it carries), so the coupled system
has 5 rigid-body modes.

The mesh density follows the DOF count asked for (:func:`mesh_size`): ``n_circ`` facets round
(a multiple of 8) and rings about as far apart as the facets are wide (0.5 to 1 times).
Every quad of one ring band is the first one rotated about z, so each band's element
matrices are computed once and rotated (:func:`band_matrices`), exactly; assembly of 100k
DOFs so takes seconds.

Two load cases (``DT`` = 2 ms, 2 s): ``liftoff``, the engines' thrust rising to
:data:`THRUST` in 0.2 s with a side force of 1 % of it; and ``gust``, a lateral 1 - cos gust
of :data:`GUST_FORCE` over 0.3 s on stage 2's frames.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import fault
from recla.cla.coupling import LoadCase, MainStructure
from recla.demos.builder import Z_UP, MeshBuilder
from recla.fe.assembly import BeamModel, assemble, dof, remove_dofs, scatter
from recla.fe.elements import BeamSection
from recla.fe.shells import ShellSection, shell_element

RADIUS = 1.8
"""Radius of the stages and the interstage (m)."""
APEX_RADIUS = 0.6
"""Radius of the adapter's top ring (m), the spacecraft's 1194 mm interface class."""


@dataclass(frozen=True)
class Section:
    """One shell section: stations ``z0 - z1`` (m), radii at both ends (m), the wall."""

    name: str
    z0: float
    z1: float
    r0: float
    r1: float
    wall: ShellSection


AL = ShellSection(E=7.0e10, nu=0.33, thickness=0.009, density=2800.0)
CFRP = ShellSection(E=5.0e10, nu=0.3, thickness=0.006, density=1600.0)
SECTIONS = (
    Section("stage 1", 0.0, 28.0, RADIUS, RADIUS, AL),
    Section("interstage", 28.0, 31.0, RADIUS, RADIUS, CFRP),
    Section("stage 2", 31.0, 41.0, RADIUS, RADIUS, replace(AL, thickness=0.006)),
    Section("adapter", 41.0, 42.2, RADIUS, APEX_RADIUS, replace(AL, thickness=0.012)),
)
"""The shell sections, tail first."""
TANKS = ((2.0, 26.0, 130.0e3), (32.0, 39.0, 20.0e3))
"""Propellant (z0 m, z1 m, kg) of stage 1 and stage 2."""
ENGINE_MASS, ENGINE_DROP = 4.0e3, 1.2
"""The engines' mass (kg) and how far below the tail their gimbal node hangs (m)."""
FAIRING_MASS = 2.0e3
"""The fairing's mass (kg), spread on stage 2's top frame."""
FRAME_PITCH = 1.0
"""Ring frames stand at the ring nearest every multiple of this (m) and at section joints."""
FRAME = BeamSection(EA=8.4e7, EIy=2.1e5, EIz=2.1e5, GJ=1.0e4, mass_per_length=3.4)
"""An aluminium Z-frame, 1200 mm^2, 3e-6 m^4."""
SPOKE = BeamSection(EA=2.0e9, EIy=1.0e6, EIz=1.0e6, GJ=1.0e5, mass_per_length=0.0)
"""The spokes of the fluid spiders, the thrust cone and the interface (stiff, massless)."""
THRUST = 2.5e6
"""Liftoff thrust (N)."""
GUST_FORCE = 5.0e4
"""Peak total lateral gust force (N)."""
DT, DURATION = 2e-3, 2.0
"""Time step and length of the load cases (s)."""
ZETA = 0.01
"""Damping ratio of every system mode."""


@dataclass(frozen=True, eq=False)
class LaunchVehicleModel:
    """The shell LV: its main structure and what the report tells about it.

    Attributes
    ----------
    main : MainStructure
        Sparse ``M`` and ``K`` (6 DOFs per node, the interface's ``rz`` removed), the boundary
        (the interface's ``ux, uy, uz, rx, ry``), outputs and load cases.
    nodes : ndarray, shape (n_nodes, 3)
    n_circ : int
        Facets round.
    n_quads, n_beams : int
    mass : float
        Total mass (kg).
    """

    main: MainStructure
    nodes: NDArray[np.float64]
    n_circ: int
    n_quads: int
    n_beams: int
    mass: float


@dataclass(frozen=True)
class MeshSize:
    """Facets round (a multiple of 8) and the rings' spacing as a multiple of the facets'
    width (the quads' aspect ratio)."""

    n_circ: int
    aspect: float = 1.0


def _stations(size: MeshSize) -> tuple[NDArray[np.float64], NDArray[np.float64], list[int]]:
    """Ring stations z (m), their radii (m) and the index of each section's first ring."""
    z, r, first = [0.0], [SECTIONS[0].r0], []
    for s in SECTIONS:
        h = size.aspect * 2 * np.pi * max(s.r0, s.r1) / size.n_circ
        n = max(2, round((s.z1 - s.z0) / h))
        first.append(len(z) - 1)
        t = np.arange(1, n + 1) / n
        z += list(s.z0 + (s.z1 - s.z0) * t)
        r += list(s.r0 + (s.r1 - s.r0) * t)
    return np.array(z), np.array(r), first


def _extra_nodes(z: NDArray[np.float64]) -> int:
    """Centre nodes of the tank frames, the engine node and the interface node."""
    return sum(len(_tank_frames(z, z0, z1)) for z0, z1, _ in TANKS) + 2


def _tank_frames(z: NDArray[np.float64], z0: float, z1: float) -> list[int]:
    return [j for j in _frames(z) if z0 <= z[j] <= z1]


def _frames(z: NDArray[np.float64]) -> list[int]:
    """The rings that carry a frame: nearest each pitch multiple, and the section joints."""
    marks = np.arange(0.0, z[-1] + FRAME_PITCH / 2, FRAME_PITCH)
    joints = [s.z0 for s in SECTIONS] + [SECTIONS[-1].z1]
    return sorted({int(np.argmin(np.abs(z - m))) for m in (*marks, *joints)})


def n_dof(size: MeshSize) -> int:
    """The model's DOF count at a mesh size."""
    z, _, _ = _stations(size)
    return 6 * (size.n_circ * z.size + _extra_nodes(z)) - 1


def mesh_size(target: int) -> MeshSize:
    """The mesh nearest ``target`` DOFs: the most facets round (a multiple of 8) that stay
    within it with square quads, then rings a little closer (aspect down to 0.5) to reach it."""
    if isinstance(target, bool) or not isinstance(target, int | np.integer) or not (
            1000 <= target <= 2_000_000):
        raise fault("dof", f"is {target!r}, expected a DOF count from 1000 to 2000000")
    n_circ = 8
    while n_dof(MeshSize(n_circ + 8)) <= target:
        n_circ += 8
    candidates = [MeshSize(n_circ, a) for a in np.linspace(1.0, 0.5, 101)]
    candidates.append(MeshSize(n_circ + 8))
    return min(candidates, key=lambda size: abs(n_dof(size) - target))


def band_matrices(section: ShellSection, ring_a: NDArray[np.float64],
                  ring_b: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and mass (n_circ, 24, 24) of the quads between two rings of ``n_circ`` nodes.

    Quad ``k`` has the nodes ``a_k, a_k+1, b_k+1, b_k``; it is quad 0 rotated by
    ``2 pi k / n_circ`` about z, so its matrices are ``R_k K_0 R_k^T`` with ``R_k`` the
    rotation on each node's translations and rotations. The rings must be rotationally
    periodic (node ``k`` at angle ``2 pi k / n_circ``).
    """
    n_circ = len(ring_a)
    K0, M0 = shell_element(section, np.array([ring_a[0], ring_a[1], ring_b[1], ring_b[0]]))
    angle = 2 * np.pi * np.arange(n_circ) / n_circ
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((n_circ, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    T = np.zeros((n_circ, 24, 24))
    for block in range(8):
        T[:, 3 * block:3 * block + 3, 3 * block:3 * block + 3] = R
    Tt = T.transpose(0, 2, 1)
    K, M = T @ K0 @ Tt, T @ M0 @ Tt
    return (K + K.transpose(0, 2, 1)) / 2, (M + M.transpose(0, 2, 1)) / 2


def _shells(n_circ: int, z: NDArray[np.float64], r: NDArray[np.float64], first: list[int],
            n_nodes: int) -> tuple[sp.csr_array, sp.csr_array, int]:
    """The shell matrices on ``n_nodes`` nodes (rings first), and the number of quads."""
    angle = 2 * np.pi * np.arange(n_circ) / n_circ
    bounds = [*first[1:], z.size - 1]
    K_e, M_e, quads = [], [], []
    k = np.arange(n_circ)
    for s, lo, hi in zip(SECTIONS, first, bounds, strict=True):
        for j in range(lo, hi):
            a = np.column_stack([r[j] * np.cos(angle), r[j] * np.sin(angle), np.full(n_circ, z[j])])
            b = np.column_stack([r[j + 1] * np.cos(angle), r[j + 1] * np.sin(angle),
                                 np.full(n_circ, z[j + 1])])
            K_b, M_b = band_matrices(s.wall, a, b)
            K_e.append(K_b)
            M_e.append(M_b)
            quads.append(np.column_stack([j * n_circ + k, j * n_circ + (k + 1) % n_circ,
                                          (j + 1) * n_circ + (k + 1) % n_circ,
                                          (j + 1) * n_circ + k]))
    connectivity = np.vstack(quads)
    n = 6 * n_nodes
    K = scatter(np.concatenate(K_e), connectivity, n)
    M = scatter(np.concatenate(M_e), connectivity, n)
    return K, M, len(connectivity)


def _ramp(time: NDArray[np.float64], rise: float) -> NDArray[np.float64]:
    return np.clip(time / rise, 0.0, 1.0)


def launch_vehicle(dof_target: int = 100_000) -> LaunchVehicleModel:
    """The shell LV of the module docstring, with about ``dof_target`` DOFs."""
    size = mesh_size(dof_target)
    n_circ = size.n_circ
    z, r, first = _stations(size)
    angle = 2 * np.pi * np.arange(n_circ) / n_circ
    rings = [np.column_stack([r[j] * np.cos(angle), r[j] * np.sin(angle),
                              np.full(n_circ, z[j])]) for j in range(z.size)]
    mesh = MeshBuilder(list(np.vstack(rings)))

    def ring(j: int) -> list[int]:
        return list(range(j * n_circ, (j + 1) * n_circ))

    frames = _frames(z)
    for j in frames:
        nodes = ring(j)
        for a, b in zip(nodes, nodes[1:] + nodes[:1], strict=True):
            mesh.beam(a, b, FRAME, Z_UP)
    for z0, z1, mass in TANKS:
        stations = _tank_frames(z, z0, z1)
        for j in stations:
            centre = mesh.node([0.0, 0.0, z[j]])
            m = mass / len(stations)
            slice_h = (z1 - z0) / len(stations)
            mesh.masses.append((centre, m, m * (RADIUS**2 / 4 + slice_h**2 / 12)))
            for k in ring(j)[:: n_circ // 8]:
                mesh.beam(centre, k, SPOKE, Z_UP)
    engine = mesh.node([0.0, 0.0, -ENGINE_DROP])
    mesh.masses.append((engine, ENGINE_MASS, ENGINE_MASS * 0.5))
    for k in ring(0):
        mesh.beam(engine, k, SPOKE, Z_UP)
    top2 = int(np.argmin(np.abs(z - SECTIONS[2].z1)))
    mesh.masses += [(k, FAIRING_MASS / n_circ, 0.0) for k in ring(top2)]
    interface = mesh.node([0.0, 0.0, z[-1]])
    for k in ring(z.size - 1):
        mesh.beam(interface, k, SPOKE, Z_UP)
    n_nodes = len(mesh.nodes)
    K_s, M_s, n_quads = _shells(n_circ, z, r, first, n_nodes)
    K_b, M_b = _beams_and_masses(mesh)
    K, M = sp.csr_array(K_s + K_b), sp.csr_array(M_s + M_b)
    K_f, M_f, free = remove_dofs(K, M, [dof(interface, "rz")])

    def row(node: int, component: str) -> int:
        return int(np.searchsorted(free, dof(node, component)))

    time = np.arange(round(DURATION / DT) + 1, dtype=np.float64) * DT
    thrust = THRUST * _ramp(time, 0.2)
    liftoff = LoadCase(time=time, dofs=np.array([row(engine, "uz"), row(engine, "ux")]),
                       force=np.vstack([thrust, 0.01 * thrust]))
    stage2 = [j for j in frames if SECTIONS[2].z0 <= z[j] <= SECTIONS[2].z1]
    gust_nodes = [k for j in stage2 for k in ring(j)]
    shape = np.where(time <= 0.3, 0.5 * (1 - np.cos(2 * np.pi * time / 0.3)), 0.0)
    gust = LoadCase(time=time, dofs=np.array([row(k, "ux") for k in gust_nodes]),
                    force=np.outer(np.full(len(gust_nodes), GUST_FORCE / len(gust_nodes)),
                                   shape))
    outputs = [row(engine, c) for c in ("ux", "uz")]
    outputs += [row(interface, c) for c in ("ux", "uy", "uz")]
    boundary = np.array([row(interface, c) for c in ("ux", "uy", "uz", "rx", "ry")])
    main = MainStructure(M=M_f, K=K_f, boundary=boundary, zeta=ZETA, outputs=np.array(outputs),
                         loads={"liftoff": liftoff, "gust": gust})
    total = float(M_f.diagonal()[[row(k, "uz") for k in range(n_nodes)]].sum())
    n_beams = sum(len(b) for b in mesh.beams.values())
    return LaunchVehicleModel(main=main, nodes=np.array(mesh.nodes), n_circ=n_circ,
                              n_quads=n_quads, n_beams=n_beams, mass=total)


def _beams_and_masses(mesh: MeshBuilder) -> tuple[sp.csr_array, sp.csr_array]:
    """The beams' matrices and the lumped masses on the mesh's nodes."""
    n = len(mesh.nodes)
    K, M = sp.csr_array((6 * n, 6 * n)), sp.csr_array((6 * n, 6 * n))
    for up, els in mesh.beams.items():
        K_b, M_b = assemble(BeamModel(np.array(mesh.nodes), np.array([e[:2] for e in els]),
                                      tuple(e[2] for e in els), np.array(up)))
        K, M = K + K_b, M + M_b
    lumped = np.zeros((n, 6))
    for k, mass, inertia in mesh.masses:
        lumped[k] += [mass] * 3 + [inertia] * 3
    return sp.csr_array(K), sp.csr_array(M + sp.diags_array(lumped.ravel()))
