"""A representative spacecraft (SC) on a launch vehicle (LV): the paper's second demonstration.

The paper (Fig. 4, Tables 3-4) couples a reduced-size SC and LV model of 1362 DOFs, modal DOFs
included, changes the SC's stiffness and mass by factors of 0.5 to 1.5, keeps 13 fixed-interface
SC modes and 5 rigid + 8 elastic system modes, and shocks the LV's tail (main engine cutoff, or
the ignition delay of a solid booster). Its model is not published; this one follows the same
description. Where the numbers come from:

*Launch vehicle* (:func:`launch_vehicle`). Modelled on the H-IIA 202, using public brochure
values, approximate: a 4 m diameter core, 53 m long with the fairing; a liftoff mass of 289 t
without payload; two SRB-A boosters, each about 15 m long, 2.5 m in diameter, 76.5 t and
2.2 MN of thrust; an LE-7A core engine of about 1.1 MN. The split of the core's mass into engine,
tanks and stages is rounded from the stage masses so that the total is 289 t. The section
stiffnesses are invented, tuned to put the first bending pair near Table 4's 1.73/1.79 Hz. The
LV is a free-free stick along z, the flight axis, with the tail at z = 0. The boosters are
parallel sticks at +/-x, joined to the core at two stations by stiff beams, so the X and Y bending
planes differ. The fairing is a cantilever above the payload interface. Mass is lumped at the
nodes, with the rotary inertia of a solid disc slice, and the liquids move with the structure
(no slosh). Torsion is constrained as in the paper: ``rz`` is removed at every node, which leaves
the coupled system exactly 5 rigid-body modes.

*Spacecraft* (:func:`spacecraft_fe`). Invented, sized like a 3 t class geostationary
communications satellite. It has a CFRP central cylinder (shells) on a stiff conical adapter of
beam spokes, which meet at the separation plane's single interface node. A square equipment
platform (shells) is bonded to the cylinder's top ring, propped by corner struts, and carries
smeared equipment and an offset battery. Two propellant tanks sit slightly off axis on strut
trusses inside the cylinder. Two different appendages hang on flexible beam brackets: a stowed
solar-array package at +y and an antenna reflector on a tower at -x. They give the low fixed-base
modes of Table 3. Its stiffnesses are tuned to put the fixed-interface modes near Table 3's, and
its part masses add up to 3053 kg. The model is asymmetric, so an axial shock excites a lateral
response. Its CB boundary is the interface node's ``ux, uy, uz, rx, ry``; the node's ``rz`` is
removed, to match the LV's torsion constraint.

The design change (:data:`DESIGN_CHANGE`) scales each part's stiffness and mass by a factor in
[0.5, 1.5]. Like Table 3, it shifts, reshapes and reorders the component modes.

Sizes: in full size, the LV has 270 nodes (1350 DOFs), so the coupled system has 13 + 1350 =
1363 DOFs, against the paper's 1362. The SC's FE model has 3233 DOFs. The ``"small"`` size
has the same topology on coarser meshes: 49 LV nodes and 377 SC DOFs.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from itertools import pairwise
from typing import Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import fault
from recla.cla.coupling import LoadCase, MainStructure
from recla.cms.component import CraigBampton, FEComponent
from recla.cms.craig_bampton import craig_bampton
from recla.demos.builder import X_UP, Z_UP, MeshBuilder
from recla.fe.assembly import dof, dofs_of, remove_dofs
from recla.fe.elements import BeamSection
from recla.fe.meshes import cylinder_mesh
from recla.fe.shells import ShellModel, ShellSection

Size = Literal["full", "small"]
"""Mesh density: ``"full"`` (the paper's size) or ``"small"`` (same topology, for fast tests)."""

N_COMPONENT_MODES = 13
"""Fixed-interface SC modes kept in the CB model (Table 3)."""
N_RIGID = 5
"""Rigid-body modes of the coupled system (torsion constrained)."""
N_ELASTIC = 8
"""Elastic system modes kept in the original CLA (Table 4)."""
PAPER_TABLE3 = ((3.137, 4.040, 7.921, 18.78, 22.98, 23.36, 28.22, 36.58, 39.08, 53.64, 59.87,
                 62.07, 64.01),
                (2.020, 4.706, 9.390, 11.68, 11.88, 18.29, 26.82, 29.11, 32.00, 34.47, 42.34,
                 58.62, 93.11))
"""The paper's component frequencies (Hz), before and after the change."""
PAPER_TABLE4 = ((0.0,) * 5 + (1.726, 1.788, 5.385, 12.53, 20.16, 21.87, 23.22, 24.99),
                (0.0,) * 5 + (1.641, 1.815, 5.818, 11.31, 15.93, 16.14, 26.90, 27.68))
"""The paper's system frequencies (Hz), before and after the change."""
PAPER_N_DOF = 1362
"""The paper's coupled model size, modal DOFs included."""
DT = 1e-3
"""Time step (s): ten samples per period at 100 Hz; forces are piecewise linear."""
DURATION = 2.0
"""Length of each load case (s)."""
ZETA = 0.01
"""Damping ratio of every system and component mode (1 %, a common CLA value; invented)."""
DOF_NAMES = ("ux", "uy", "uz", "rx", "ry")
"""The five DOFs of an LV node and of the interface (``rz`` removed)."""
SHOCK_ROW = 2
"""Row of the SC's recovery matrices (``dtm``, ``atm``): the typical point's ``uz``, along the
shock (Fig. 5)."""
NORMAL_ROW = 0
"""Row of the typical point's ``ux``, normal to the shock, in the boosters' plane (Fig. 6)."""

# Launch vehicle (H-IIA 202 brochure values, approximate, unless marked invented) -------------
CORE_RADIUS = 2.0
"""Core radius (m): 4 m diameter."""
CORE_TOP = 43.0
"""Station of the payload interface, the core's top node (m), inferred from stage lengths."""
CORE_SEGMENTS = ((0.0, 1.5, 2.4e3), (0.0, 37.2, 10.6e3), (2.0, 22.0, 14.5e3),
                 (24.0, 35.0, 86.6e3), (37.2, 43.0, 20.5e3))
"""Core masses (start m, end m, kg), each spread uniformly: LE-7A engine and thrust structure,
first-stage structure (13 t dry in all), LH2 and LOX (101 t), second stage loaded."""
CORE_SECTION = BeamSection(EA=9.0e9, EIy=4.9e9, EIz=4.9e9, GJ=6.0e9, mass_per_length=0.0)
"""Core stiffness (invented, tuned to Table 4's first bending pair)."""
BOOSTER_X, BOOSTER_RADIUS = 3.25, 1.25
"""Booster axis offset (m), core plus booster radius, and booster radius (m)."""
BOOSTER_SPAN, BOOSTER_MASS = (0.0, 15.1), 76.5e3
"""Booster stations (m) and mass of each booster (kg)."""
BOOSTER_SECTION = BeamSection(EA=8.0e9, EIy=2.45e9, EIz=2.45e9, GJ=3.0e9, mass_per_length=0.0)
"""Booster stiffness (invented: CFRP case and propellant)."""
BOOSTER_JOINTS = (1.5, 14.0)
"""Stations (m) of the aft and forward booster attachments (invented)."""
JOINT_SECTION = BeamSection(EA=2.0e10, EIy=5.0e9, EIz=5.0e9, GJ=5.0e9, mass_per_length=0.0)
"""The stiff attachment beams (invented)."""
FAIRING_SPAN, FAIRING_MASS = (41.0, 53.0), 1.4e3
"""Fairing stations (m), 12 m long to the 53 m overall length, and its mass (kg); with the
core and the boosters, 289 t."""
FAIRING_SECTION = BeamSection(EA=4.0e9, EIy=1.0e10, EIz=1.0e10, GJ=8.0e9, mass_per_length=0.0)
"""Fairing stiffness (invented)."""
SRB_THRUST, CORE_THRUST = 2.2e6, 1.1e6
"""Thrust (N) of each SRB-A and of the LE-7A."""
IGNITION_RAMP, IGNITION_DELAY, MECO_DECAY = 0.1, 0.03, 0.05
"""SRB thrust build-up, the -x booster's ignition delay, and the core's thrust decay at cutoff
(s), invented."""
LV_MESH = {"full": (170, 36, 25), "small": (30, 6, 4)}
"""Elements of the core, of each booster and of the fairing: 270 and 49 LV nodes."""

# Spacecraft (invented) -----------------------------------------------------------------------
CYL_RADIUS, CYL_BASE, CYL_TOP = 0.6, 0.2, 2.6
"""Central cylinder radius (the 1194 mm interface class) and its base and top above the
separation plane, z = 0 (m)."""
CYL_SECTION = ShellSection(E=5.0e10, nu=0.3, thickness=0.008, density=1.0)
"""Cylinder wall, equivalent isotropic CFRP; the density is set from the part's mass."""
PLATFORM_HALF = 1.2
"""Half-width of the square platform (m): a 2.4 m body."""
PLATFORM_SECTION = ShellSection(E=7.0e10, nu=0.3, thickness=0.1, density=1.0)
"""Platform, an equivalent solid plate of a sandwich panel; density set from the mass."""
PLATFORM_STRUT = BeamSection(EA=1.0e8, EIy=1.0e4, EIz=1.0e4, GJ=1.0e3, mass_per_length=0.0)
"""Struts from the platform's four corners to the cylinder's base ring."""
SPOKE_SECTION = BeamSection(EA=5.0e9, EIy=5.0e7, EIz=5.0e7, GJ=1.0e4, mass_per_length=0.0)
"""Adapter spokes, stiff; their low GJ loads the shells' drilling DOFs little."""
STRUT_SECTION = BeamSection(EA=2.0e7, EIy=4.0e5, EIz=4.0e5, GJ=1.0e3, mass_per_length=0.0)
"""Tank struts, from a tank to every other node of a cylinder ring below and one above."""
STRUT_REACH = 0.5
"""Height (m) of those rings below and above a tank's centre (the nearest rings are used)."""
PART_MASSES = {"adapter": 25.0, "cylinder": 120.0, "platform": 710.0}
"""Masses (kg) smeared on the adapter spokes, the cylinder wall and the platform (60 kg of
structure and 650 kg of equipment)."""
BATTERY = (150.0, (0.8, 0.6))
"""Battery (kg) and its (x, y) position (m): equal parts on the nodes of the nearest quad."""


@dataclass(frozen=True)
class Tank:
    """A loaded propellant tank: mass (kg), centre (m), radius (m; solid-sphere inertia)."""

    mass: float
    centre: tuple[float, float, float]
    radius: float


@dataclass(frozen=True)
class Appendage:
    """A package (mass kg, rotary inertia of a cube of side 2 ``half`` m) at ``tip`` (m), on a
    bracket of ``bracket_mass`` kg from the platform-edge node nearest ``root`` (x, y; m). The
    bracket is a bipod fork from that node's two neighbours, :data:`FORK` of the way to the
    tip, then a boom; both of ``section``."""

    mass: float
    bracket_mass: float
    root: tuple[float, float]
    tip: tuple[float, float, float]
    half: float
    section: BeamSection


TANKS = (Tank(1100.0, (0.06, 0.0, 1.85), 0.55), Tank(700.0, (0.0, -0.05, 0.85), 0.5))
"""Oxidiser and fuel tanks, loaded, slightly off axis."""
ARRAY = Appendage(150.0, 10.0, (0.0, PLATFORM_HALF), (0.0, 1.3, 1.4), 0.25,
                  BeamSection(EA=5.0e8, EIy=2.04e4, EIz=1.275e5, GJ=3.0e6, mass_per_length=0.0))
"""Stowed solar-array package below the +y platform edge; its boom is softest along y."""
ANTENNA = Appendage(80.0, 8.0, (-PLATFORM_HALF, 0.0), (-1.3, 0.0, 4.0), 0.3,
                    BeamSection(EA=5.0e8, EIy=4.0e6, EIz=2.97e4, GJ=3.0e6, mass_per_length=0.0))
"""Antenna reflector on a tower above the -x platform edge; softest along x."""
FORK = 0.25
"""Fraction of a bracket's length spanned by its bipod fork."""
CORNERS = {"+x+y": (1, 1), "-x+y": (-1, 1), "-x-y": (-1, -1), "+x-y": (1, -1)}
"""Platform corners (signs of x, y); the first, +x+y, is the typical point of Figs. 5-6."""
SC_MESH = {"full": (24, 16, 5, 4), "small": (8, 4, 2, 2)}
"""Cylinder facets and rings, platform rings, and bracket elements."""


@dataclass(frozen=True)
class DesignChange:
    """Per-part ``(stiffness, mass)`` factors of the SC; the default is no change.

    Attributes
    ----------
    adapter, cylinder, platform, tanks, array, antenna : tuple of float
        Factors on the part's section stiffnesses and on all its mass, structural, smeared and
        lumped. The platform's include its struts, equipment and battery; the tanks' stiffness
        is their struts'; the appendages' their brackets'.
    """

    adapter: tuple[float, float] = (1.0, 1.0)
    cylinder: tuple[float, float] = (1.0, 1.0)
    platform: tuple[float, float] = (1.0, 1.0)
    tanks: tuple[float, float] = (1.0, 1.0)
    array: tuple[float, float] = (1.0, 1.0)
    antenna: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        for part, pair in self.factors().items():
            if len(pair) != 2 or not all(np.isfinite(v) and v > 0 for v in pair):
                raise fault(f"change/{part}", f"is {pair}; need two positive factors")

    def factors(self) -> dict[str, tuple[float, float]]:
        """``{part: (stiffness, mass)}``."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


NO_CHANGE = DesignChange()
"""The original spacecraft."""
DESIGN_CHANGE = DesignChange(adapter=(1.5, 1.2), cylinder=(0.5, 1.1), platform=(0.8, 1.5),
                             tanks=(1.4, 0.8), array=(0.5, 1.2), antenna=(1.5, 0.8))
"""The demonstration's change (invented, within the paper's 0.5-1.5): a softer cylinder,
heavier equipment, stiffer tank mounts, a softer array bracket and a stiffer antenna tower."""


def spacecraft_mass(change: DesignChange = NO_CHANGE) -> float:
    """The SC's total mass (kg): the documented part masses times their mass factors."""
    parts = {**PART_MASSES, "tanks": sum(t.mass for t in TANKS)}
    parts["platform"] += BATTERY[0]
    parts |= {"array": ARRAY.mass + ARRAY.bracket_mass,
              "antenna": ANTENNA.mass + ANTENNA.bracket_mass}
    return float(sum(mass * change.factors()[part][1] for part, mass in parts.items()))


@dataclass(frozen=True, eq=False)
class LaunchVehicle:
    """The LV stick, torsion removed: 5 DOFs per node, node ``n`` on rows ``5 n .. 5 n + 4``.

    Attributes
    ----------
    M, K : csr_array, shape (5 n_nodes, 5 n_nodes)
        Mass (kg, kg m^2) and stiffness (N/m, N m/rad).
    nodes : ndarray, shape (n_nodes, 3)
        Node coordinates (m).
    interface, tail : int
        The core's top node (where the SC sits) and its tail node.
    booster_tails : tuple of int
        The tail nodes of the +x and the -x booster.
    """

    M: sp.csr_array
    K: sp.csr_array
    nodes: NDArray[np.float64]
    interface: int
    tail: int
    booster_tails: tuple[int, int]

    def dof(self, node: int, component: str) -> int:
        """Row of a node's component, one of :data:`DOF_NAMES`."""
        return 5 * node + DOF_NAMES.index(component)


def _stick_masses(mesh: MeshBuilder, line: list[int],
                  segments: tuple[tuple[float, float, float], ...], radius: float) -> None:
    """Lump uniform segment masses ``(z0, z1, kg)`` on a line along z by tributary length."""
    z = np.array([mesh.nodes[k][2] for k in line])
    edges = np.concatenate([[z[0]], (z[:-1] + z[1:]) / 2, [z[-1]]])
    for k, lo, hi in zip(line, edges[:-1], edges[1:], strict=True):
        mass = sum(m * max(0.0, min(hi, z1) - max(lo, z0)) / (z1 - z0) for z0, z1, m in segments)
        mesh.masses.append((k, mass, mass * (radius**2 / 4 + (hi - lo) ** 2 / 12)))


def launch_vehicle(size: Size = "full") -> LaunchVehicle:
    """The free-free LV of the module docstring, ``rz`` removed at every node.

    Notes
    -----
    Segment masses are lumped by tributary length and so are conserved exactly (289 t). Each
    node's ``rx, ry`` inertia is that of a solid disc slice, ``m (R^2/4 + h^2/12)``, so ``M`` is
    positive definite. The joints join the booster and core nodes nearest each station.
    """
    n_core, n_booster, n_fairing = LV_MESH[size]
    mesh = MeshBuilder([])
    core = mesh.line(mesh.node([0, 0, 0]), [0, 0, CORE_TOP], n_core, CORE_SECTION, X_UP)
    _stick_masses(mesh, core, CORE_SEGMENTS, CORE_RADIUS)

    def at(line: list[int], z: float) -> int:
        return min(line, key=lambda k: abs(mesh.nodes[k][2] - z))

    tails = []
    for x in (BOOSTER_X, -BOOSTER_X):
        (z0, z1) = BOOSTER_SPAN
        booster = mesh.line(mesh.node([x, 0, z0]), [x, 0, z1], n_booster, BOOSTER_SECTION, X_UP)
        _stick_masses(mesh, booster, ((z0, z1, BOOSTER_MASS),), BOOSTER_RADIUS)
        tails.append(booster[0])
        for z in BOOSTER_JOINTS:
            mesh.beam(at(core, z), at(booster, z), JOINT_SECTION, Z_UP)
    base = at(core, FAIRING_SPAN[0])
    fairing = mesh.line(base, [0, 0, FAIRING_SPAN[1]], n_fairing, FAIRING_SECTION, X_UP)
    _stick_masses(mesh, fairing, ((mesh.nodes[base][2], FAIRING_SPAN[1], FAIRING_MASS),),
                  CORE_RADIUS)
    K, M = mesh.matrices()
    K_f, M_f, _ = remove_dofs(K, M, dofs_of(range(len(mesh.nodes)), "rz"))
    return LaunchVehicle(M_f, K_f, np.array(mesh.nodes), core[-1], core[0], (tails[0], tails[1]))


def _ramp(time: NDArray[np.float64], start: float, rise: float) -> NDArray[np.float64]:
    """0 until ``start``, then rising linearly to 1 over ``rise`` seconds."""
    return np.clip((time - start) / rise, 0.0, 1.0)


def main_structure(dt: float = DT, duration: float = DURATION, zeta: float = ZETA,
                   size: Size = "full") -> MainStructure:
    """The LV with its outputs and two tail shocks.

    Parameters
    ----------
    dt, duration : float
        Time step and length (s) of the load cases.
    zeta : float
        Damping ratio of every system mode.
    size : {"full", "small"}
        LV mesh density (:data:`LV_MESH`).

    Returns
    -------
    MainStructure
        Boundary: the interface's ``ux, uy, uz, rx, ry``. Outputs: the core tail's ``ux, uz``,
        then the interface's ``ux, uy, uz``. Loads, in N along +z at the tails:

        * ``"ignition"``: each SRB's thrust rises linearly to :data:`SRB_THRUST` in
          :data:`IGNITION_RAMP`, the -x booster's :data:`IGNITION_DELAY` later;
        * ``"meco"``: the change of the core's thrust at main engine cutoff, from 0 down to
          ``-CORE_THRUST`` in :data:`MECO_DECAY`, superposed on the steady thrusting state.

    Notes
    -----
    Both cases act on the same liftoff model; a real CLA has a model per flight event
    (boosters gone and propellant burnt at MECO). The LV is free-free at ignition (no launch
    pad), and the responses include the rigid-body motion.
    """
    lv = launch_vehicle(size)
    time = np.arange(round(duration / dt) + 1, dtype=np.float64) * dt
    srb = np.array([lv.dof(k, "uz") for k in lv.booster_tails])
    thrust = [_ramp(time, 0.0, IGNITION_RAMP), _ramp(time, IGNITION_DELAY, IGNITION_RAMP)]
    ignition = LoadCase(time=time, dofs=srb, force=SRB_THRUST * np.array(thrust))
    meco = LoadCase(time=time, dofs=np.array([lv.dof(lv.tail, "uz")]),
                    force=-CORE_THRUST * _ramp(time, 0.0, MECO_DECAY)[None, :])
    outputs = [lv.dof(lv.tail, c) for c in ("ux", "uz")]
    outputs += [lv.dof(lv.interface, c) for c in ("ux", "uy", "uz")]
    boundary = np.array([lv.dof(lv.interface, c) for c in DOF_NAMES])
    return MainStructure(M=lv.M, K=lv.K, boundary=boundary, zeta=zeta, outputs=np.array(outputs),
                         loads={"ignition": ignition, "meco": meco})


def _shells(change: DesignChange, size: Size) -> tuple[MeshBuilder, ShellModel, list[list[int]],
                                                       list[list[int]]]:
    """The cylinder and the platform: mesh, shells, cylinder rings, platform rings.

    The platform maps the cylinder's top ring onto the square's edge: ring ``j`` of
    ``n_rings`` lies ``j/n_rings`` of the way, along each facet node's ray.
    """
    f = change.factors()
    n_circ, n_axial, n_rings, _ = SC_MESH[size]
    cylinder = cylinder_mesh(CYL_RADIUS, CYL_TOP - CYL_BASE, n_circ, n_axial, CYL_SECTION,
                             z0=CYL_BASE)
    mesh = MeshBuilder(list(cylinder.nodes))
    ring = [list(range(j * n_circ, (j + 1) * n_circ)) for j in range(n_axial + 1)]
    rings = [ring[-1]]
    for j in range(1, n_rings + 1):
        p = cylinder.nodes[ring[-1]]
        edge = p[:, :2] * PLATFORM_HALF / np.max(np.abs(p[:, :2]), axis=1, keepdims=True)
        xy = p[:, :2] + (edge - p[:, :2]) * j / n_rings
        rings.append([mesh.node([x, y, CYL_TOP]) for x, y in xy])
    platform = np.array([[a[k], a[(k + 1) % n_circ], b[(k + 1) % n_circ], b[k]]
                         for a, b in pairwise(rings)
                         for k in range(n_circ)], dtype=np.int64)
    nodes = np.array(mesh.nodes)
    sections: list[ShellSection] = []
    for part, quads, base in (("cylinder", cylinder.quads, CYL_SECTION),
                              ("platform", platform, PLATFORM_SECTION)):
        x = nodes[quads]
        area = np.sum(np.linalg.norm(np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1]), axis=1)) / 2
        rho = PART_MASSES[part] / (float(area) * base.thickness)  # the element's lumped area
        sections += [replace(base, density=rho).scaled(*f[part])] * len(quads)
    shells = ShellModel(nodes, np.vstack([cylinder.quads, platform]), tuple(sections))
    return mesh, shells, ring, rings


def spacecraft_fe(change: DesignChange = NO_CHANGE, size: Size = "full") -> FEComponent:
    """The SC of the module docstring as an FE component.

    Parameters
    ----------
    change : DesignChange
        Stiffness and mass factors per part; :data:`NO_CHANGE` is the original SC.
    size : {"full", "small"}
        Mesh density (:data:`SC_MESH`).

    Returns
    -------
    FEComponent
        Sparse ``M`` (kg, kg m^2) and ``K``; 6 DOFs per node, except the interface node, whose
        ``rz`` is removed. Boundary: the interface's ``ux, uy, uz, rx, ry``. Outputs: ``ux, uy,
        uz`` of the typical point (the +x+y platform corner) first, then of points on every
        part (platform, cylinder, tanks, battery, appendage forks and tips), for MAC pairing.

    Notes
    -----
    The shell densities follow from :data:`PART_MASSES` and the meshed areas, and the bracket
    masses from their meshed lengths. So the SC's mass is :func:`spacecraft_mass` exactly in
    either size.
    """
    f = change.factors()
    n_circ, n_axial, n_rings, n_bracket = SC_MESH[size]
    mesh, shells, ring, rings = _shells(change, size)
    iface = mesh.node([0, 0, 0])
    spoke = float(np.linalg.norm(mesh.nodes[0]))
    adapter = replace(SPOKE_SECTION, mass_per_length=PART_MASSES["adapter"] / (n_circ * spoke))
    for k in ring[0]:
        mesh.beam(iface, k, adapter.scaled(*f["adapter"]), Z_UP)
    z_ring = np.array([mesh.nodes[r[0]][2] for r in ring])
    tanks = []
    for tank in TANKS:
        t = mesh.node(tank.centre)
        tanks.append(t)
        mass = tank.mass * f["tanks"][1]
        mesh.masses.append((t, mass, 0.4 * mass * tank.radius**2))
        lo, hi = (int(np.argmin(np.abs(z_ring - tank.centre[2] - d)))
                  for d in (-STRUT_REACH, STRUT_REACH))
        for j, first in ((lo, 0), (max(hi, lo + 1), 1)):
            for k in ring[j][first::2]:
                mesh.beam(t, k, STRUT_SECTION.scaled(f["tanks"][0]), Z_UP)
    box = min(shells.quads[-n_circ * n_rings:],
              key=lambda q: float(np.linalg.norm(shells.nodes[q, :2].mean(0) - BATTERY[1])))
    mesh.masses += [(int(k), BATTERY[0] * f["platform"][1] / 4, 0.0) for k in box]
    for q in range(n_circ // 8, n_circ, n_circ // 4):
        mesh.beam(rings[-1][q], ring[0][q], PLATFORM_STRUT.scaled(f["platform"][0]), Z_UP)
    brackets = [_appendage(mesh, rings[-1], app, f[part], n_bracket)
                for part, app in (("array", ARRAY), ("antenna", ANTENNA))]
    K, M = mesh.matrices(shells)
    K_f, M_f, free = remove_dofs(K, M, [dof(iface, "rz")])
    axes = dict(zip(("+x", "+y", "-x", "-y"), range(0, n_circ, n_circ // 4), strict=True))
    points = {f"platform corner {c}": mesh.nearest(np.array(CORNERS[c]) * PLATFORM_HALF,
                                                   rings[-1]) for c in CORNERS}
    points |= {f"platform edge {a}": rings[-1][q] for a, q in axes.items()}
    points |= {f"platform middle {a}": rings[(n_rings + 1) // 2][q] for a, q in axes.items()}
    points |= {f"cylinder middle {a}": ring[n_axial // 2][q] for a, q in axes.items()}
    points |= {f"cylinder top {a}": ring[-1][axes[a]] for a in ("+x", "+y")}
    points |= {"oxidiser tank": tanks[0], "fuel tank": tanks[1], "battery": int(box[0])}
    for name, nodes in zip(("array", "antenna"), brackets, strict=True):
        points |= {f"{name} {where}": k for where, k in zip(("fork", "boom", "tip"), nodes,
                                                             strict=True)}
    unique: dict[int, str] = {}
    for name, node in points.items():
        unique.setdefault(node, name)
    outputs = np.searchsorted(free, dofs_of(unique, ("ux", "uy", "uz"))).astype(np.int64)
    labels = tuple(f"{name} {c}" for name in unique.values() for c in ("ux", "uy", "uz"))
    boundary = np.searchsorted(free, dofs_of([iface], DOF_NAMES)).astype(np.int64)
    return FEComponent(M=M_f, K=K_f, boundary=boundary, outputs=outputs, output_labels=labels,
                       xyz=np.array(mesh.nodes)[free // 6], components=free % 6 + 1)


def _appendage(mesh: MeshBuilder, edge: list[int], app: Appendage, factors: tuple[float, float],
               n_elements: int) -> tuple[int, int, int]:
    """Add an appendage on the platform-edge ring ``edge``; its fork, boom-middle and tip nodes.

    The bracket's mass per length follows from its meshed length (legs and boom).
    """
    tip = np.asarray(app.tip, dtype=float)
    r = edge.index(mesh.nearest(app.root, edge))
    legs = [edge[r - 1], edge[r + 1]]
    fork = mesh.node(mesh.nodes[edge[r]] * (1 - FORK) + tip * FORK)
    length = float(np.linalg.norm(tip - mesh.nodes[fork]))
    length += sum(float(np.linalg.norm(mesh.nodes[k] - mesh.nodes[fork])) for k in legs)
    section = replace(app.section, mass_per_length=app.bracket_mass / length).scaled(*factors)
    for leg in legs:
        mesh.beam(leg, fork, section, X_UP)
    boom = mesh.line(fork, tip, n_elements - 1, section, X_UP)
    mass = app.mass * factors[1]
    mesh.masses.append((boom[-1], mass, mass * (2 * app.half) ** 2 / 6))
    return fork, boom[(len(boom) - 1) // 2], boom[-1]


def spacecraft_cb(change: DesignChange = NO_CHANGE, size: Size = "full",
                  zeta: float = ZETA) -> CraigBampton:
    """The SC reduced to :data:`N_COMPONENT_MODES` fixed-interface modes of damping ``zeta``."""
    fe = spacecraft_fe(change, size)
    return craig_bampton(fe.M, fe.K, fe.boundary, n_modes=N_COMPONENT_MODES, zeta=zeta,
                         outputs=fe.outputs, output_labels=fe.output_labels)
