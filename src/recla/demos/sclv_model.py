"""A representative spacecraft (SC) on a launch vehicle (LV): the paper's second demonstration.

The paper (Fig. 4, Tables 3-4) couples a reduced-size SC and LV model of 1362 DOFs, modal DOFs
included, changes the SC's stiffness and mass by factors of 0.5 to 1.5, keeps 13 fixed-interface
SC modes and 5 rigid + 8 elastic system modes, and shocks the LV's tail (main engine cutoff, or
the ignition delay of a solid booster). Its model is not published, so this one is built to the
same description; the numbers' sources are:

*Launch vehicle* (:func:`launch_vehicle`), after the H-IIA 202, public brochure values,
approximate: a 4 m diameter core about 53 m long with the fairing, liftoff mass about 289 t
without payload, two SRB-A boosters about 15 m long, 2.5 m in diameter and 76 t each, SRB-A
thrust about 2.2 MN each, LE-7A (core) thrust about 1.1 MN. The split of the core mass into
stages and tanks follows the brochure's stage masses, rounded so the total is 289 t. The section
stiffnesses are invented: they are tuned so that the first bending pair lies near Table 4's
1.73/1.79 Hz. The LV is a free-free stick along z (the flight axis; the tail at z = 0), with the
boosters as parallel sticks at +/-x joined to the core at two stations by stiff beams, and the
fairing as a cantilever above the payload interface. Mass is lumped at the nodes, with the
rotary inertia of a solid disc slice. Torsion is constrained as in the paper: ``rz`` is removed
at every node, so the coupled system has exactly 5 rigid-body modes.

*Spacecraft* (:func:`spacecraft_fe`), invented, sized like a 3 t class geostationary
communications satellite: a CFRP central cylinder (shells) on a stiff conical adapter of beam
spokes that meet at the separation plane's single interface node; a square equipment platform
(shells) bonded to the cylinder's top ring and carrying smeared equipment plus an offset battery;
two propellant tanks on strut trusses inside the cylinder, slightly off axis; and two different
appendages on flexible beam brackets, a stowed solar-array package hanging at +y and an antenna
reflector on a tower at -x, which give the low fixed-base modes of Table 3. The model is
asymmetric, so an axial shock excites lateral response. Its CB boundary is the interface node's
``ux, uy, uz, rx, ry`` (its ``rz`` is removed, matching the LV's torsion constraint).

The design change (:data:`DESIGN_CHANGE`) scales each part's stiffness and mass by factors in
[0.5, 1.5]; it shifts, reshapes and reorders the component modes as Table 3 does.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from recla.assembly import BeamModel, assemble, dof, dofs_of, remove_dofs
from recla.coupling import LoadCase, MainStructure
from recla.craig_bampton import CraigBampton, FEComponent, craig_bampton
from recla.elements import BeamSection
from recla.shells import ShellModel, ShellSection, assemble_shells, cylinder_mesh

Size = Literal["full", "small"]
"""Mesh density: ``"full"`` (the paper's size) or ``"small"`` (same topology, fast tests)."""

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

# Launch vehicle ------------------------------------------------------------------------------
CORE_RADIUS = 2.0
"""Core radius (m): 4 m diameter (brochure)."""
CORE_TOP = 43.0
"""Station of the payload interface, the core's top node (m), from the stage lengths."""
CORE_SEGMENTS = ((0.0, 1.5, 3.4e3), (0.0, 37.2, 13.6e3), (2.0, 22.0, 15.0e3),
                 (24.0, 35.0, 84.6e3), (37.2, 43.0, 20.4e3))
"""Core masses (start m, end m, kg), spread uniformly: LE-7A engine and thrust structure, first
stage dry structure, LH2, LOX, second stage loaded (brochure stage masses, approximate)."""
CORE_SECTION = BeamSection(EA=9.0e9, EIy=8.0e9, EIz=8.0e9, GJ=6.0e9, mass_per_length=0.0)
"""Core stick stiffness (invented, tuned to Table 4's first bending pair)."""
BOOSTER_X = 3.25
"""Booster axis offset (m): core radius plus the 1.25 m booster radius."""
BOOSTER_SPAN = (0.0, 15.1)
"""Booster stations (m): about 15 m long (brochure)."""
BOOSTER_MASS = 76.5e3
"""Mass of each booster (kg), brochure."""
BOOSTER_RADIUS = 1.25
"""Booster radius (m), for its rotary inertia."""
BOOSTER_SECTION = BeamSection(EA=8.0e9, EIy=4.0e9, EIz=4.0e9, GJ=3.0e9, mass_per_length=0.0)
"""Booster stick stiffness (invented: CFRP case with propellant)."""
BOOSTER_JOINTS = (1.5, 14.0)
"""Stations (m) of the aft and forward booster attachments (invented)."""
JOINT_SECTION = BeamSection(EA=2.0e10, EIy=5.0e9, EIz=5.0e9, GJ=5.0e9, mass_per_length=0.0)
"""The stiff attachment beams (invented)."""
FAIRING_SPAN = (41.0, 53.0)
"""Fairing stations (m): 12 m long, ending at the 53 m overall length (brochure)."""
FAIRING_MASS = 1.4e3
"""Fairing mass (kg), brochure value for the 4S fairing, approximate; the core total plus the
fairing and the boosters is 289 t."""
FAIRING_SECTION = BeamSection(EA=4.0e9, EIy=1.0e10, EIz=1.0e10, GJ=8.0e9, mass_per_length=0.0)
"""Fairing stiffness (invented: sandwich shell of 4 m diameter)."""
SRB_THRUST = 2.2e6
"""Thrust of each SRB-A (N), brochure, approximate."""
CORE_THRUST = 1.1e6
"""LE-7A thrust (N), brochure, approximate."""
IGNITION_RAMP = 0.1
"""SRB thrust build-up time (s), invented."""
IGNITION_DELAY = 0.03
"""Delay of the -x booster's ignition (s), invented: the asymmetric shock."""
MECO_DECAY = 0.05
"""Core thrust tail-off time at main engine cutoff (s), invented."""
LV_MESH = {"full": (170, 36, 25), "small": (30, 6, 4)}
"""Elements of the core, of each booster and of the fairing: 270 and 49 LV nodes."""

# Spacecraft ----------------------------------------------------------------------------------
CYL_RADIUS = 0.6
"""Central cylinder radius (m): the 1194 mm interface class (invented)."""
CYL_BASE, CYL_TOP = 0.2, 2.6
"""Cylinder base and top (m) above the separation plane, z = 0."""
CYL_SECTION = ShellSection(E=5.0e10, nu=0.3, thickness=0.003, density=1.0)
"""Cylinder wall, equivalent isotropic CFRP (invented); the density is set by the mass."""
PLATFORM_HALF = 1.2
"""Half-width of the square platform (m): a 2.4 m body (invented)."""
PLATFORM_SECTION = ShellSection(E=7.0e10, nu=0.3, thickness=0.02, density=1.0)
"""Platform, equivalent solid plate of an aluminium sandwich (invented)."""
SPOKE_SECTION = BeamSection(EA=5.0e9, EIy=5.0e7, EIz=5.0e7, GJ=1.0e4, mass_per_length=0.0)
"""Adapter spokes, stiff (invented); their low GJ loads the shells' drilling DOFs little."""
STRUT_SECTION = BeamSection(EA=4.0e7, EIy=2.0e4, EIz=2.0e4, GJ=1.0e3, mass_per_length=0.0)
"""Tank support struts (invented)."""
TANKS = ((1100.0, (0.06, 0.0, 1.85), 0.55), (700.0, (0.0, -0.05, 0.85), 0.5))
"""Oxidiser and fuel tanks, loaded: (mass kg, centre m, radius m), solid-sphere inertia."""
BATTERY = (150.0, (0.8, 0.6), 0.3)
"""Battery pack on the platform: (mass kg, (x, y) m, half-size m), offset (invented)."""
ARRAY = (150.0, (0.0, 1.3, 1.4), 0.5,
         BeamSection(EA=1.0e8, EIy=2.5e4, EIz=1.6e5, GJ=2.0e4, mass_per_length=8.0))
"""Stowed solar-array package hanging from the +y platform edge: (mass kg, tip m, half-size m,
bracket section); the bracket is soft normal to the panel, y (invented)."""
ANTENNA = (80.0, (-1.3, 0.0, 4.0), 0.4,
           BeamSection(EA=1.0e8, EIy=2.0e5, EIz=1.0e4, GJ=2.0e4, mass_per_length=6.0))
"""Antenna reflector on a tower above the -x platform edge, as :data:`ARRAY` (invented)."""
PART_MASSES = {"adapter": 25.0, "cylinder": 120.0, "platform": 710.0}
"""Masses (kg) smeared on the adapter spokes, the cylinder wall and the platform (structure
60 kg plus 650 kg of equipment), invented."""
SC_MESH = {"full": (24, 16, 5, 4), "small": (8, 4, 2, 2)}
"""Cylinder facets, cylinder rings, platform rings and bracket elements."""


@dataclass(frozen=True)
class DesignChange:
    """Per-part ``(stiffness, mass)`` factors of the SC; the default is no change.

    Attributes
    ----------
    adapter, cylinder, platform, tanks, array, antenna : tuple of float
        Factors on the part's section stiffness and on its mass (structure, smeared and lumped
        masses alike; the tanks' stiffness is their struts', the appendages' their brackets').
    """

    adapter: tuple[float, float] = (1.0, 1.0)
    cylinder: tuple[float, float] = (1.0, 1.0)
    platform: tuple[float, float] = (1.0, 1.0)
    tanks: tuple[float, float] = (1.0, 1.0)
    array: tuple[float, float] = (1.0, 1.0)
    antenna: tuple[float, float] = (1.0, 1.0)

    def factors(self) -> dict[str, tuple[float, float]]:
        """``{part: (stiffness, mass)}``."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


NO_CHANGE = DesignChange()
"""The original spacecraft."""
DESIGN_CHANGE = DesignChange(adapter=(1.2, 1.0), cylinder=(0.6, 1.1), platform=(1.3, 1.4),
                             tanks=(1.5, 0.9), array=(0.5, 1.2), antenna=(1.5, 0.8))
"""The demonstration's change (invented, within the paper's 0.5-1.5)."""


def spacecraft_mass(change: DesignChange = NO_CHANGE) -> float:
    """The SC's total mass (kg), the sum of its parts' documented masses times their factors."""
    f = change.factors()
    parts = {**PART_MASSES, "tanks": sum(t[0] for t in TANKS)}
    parts["platform"] += BATTERY[0]
    parts["array"] = ARRAY[0] + ARRAY[3].mass_per_length * _bracket_length(ARRAY)
    parts["antenna"] = ANTENNA[0] + ANTENNA[3].mass_per_length * _bracket_length(ANTENNA)
    return float(sum(mass * f[part][1] for part, mass in parts.items()))


def _bracket_root(appendage: tuple) -> NDArray[np.float64]:
    tip = np.asarray(appendage[1], dtype=float)
    root = np.sign(tip[:2]) * PLATFORM_HALF * (np.abs(tip[:2]) > 0.1)
    return np.array([root[0], root[1], CYL_TOP])


def _bracket_length(appendage: tuple) -> float:
    return float(np.linalg.norm(np.asarray(appendage[1]) - _bracket_root(appendage)))


def _point_mass(n: int, mass: float, inertia: float) -> sp.csr_array:
    """A lumped mass at node ``n`` of a 6-DOF-per-node model (isotropic rotary inertia)."""
    return sp.diags_array(np.concatenate([[mass] * 3, [inertia] * 3]), offsets=0)


@dataclass(frozen=True, eq=False)
class _Mesh:
    """A node list with beams grouped by orientation vector, and lumped masses."""

    nodes: list[NDArray[np.float64]]
    beams: dict[tuple[float, ...], list[tuple[int, int, BeamSection]]]
    masses: list[tuple[int, float, float]]

    def node(self, xyz: ArrayLike) -> int:
        self.nodes.append(np.asarray(xyz, dtype=float))
        return len(self.nodes) - 1

    def beam(self, a: int, b: int, section: BeamSection, up: tuple[float, ...]) -> None:
        self.beams.setdefault(up, []).append((a, b, section))

    def line(self, a: int, end: ArrayLike, n: int, section: BeamSection,
             up: tuple[float, ...]) -> list[int]:
        """``n`` elements from node ``a`` to a new node at ``end``; returns the line's nodes."""
        start = self.nodes[a]
        line = [a] + [self.node(start + (np.asarray(end) - start) * k / n)
                      for k in range(1, n + 1)]
        for p, q in zip(line[:-1], line[1:], strict=True):
            self.beam(p, q, section, up)
        return line

    def matrices(self, shells: ShellModel | None = None) -> tuple[sp.csr_array, sp.csr_array]:
        n = len(self.nodes)
        nodes = np.array(self.nodes)
        K = sp.csr_array((6 * n, 6 * n))
        M = sp.csr_array((6 * n, 6 * n))
        if shells is not None:
            K, M = assemble_shells(shells, n_nodes=n)
        for up, elements in self.beams.items():
            model = BeamModel(nodes, np.array([e[:2] for e in elements], dtype=np.int64),
                              tuple(e[2] for e in elements), np.array(up))
            K_b, M_b = assemble(model)
            K, M = K + K_b, M + M_b
        diag = np.zeros(6 * n)
        for k, mass, inertia in self.masses:
            diag[6 * k: 6 * k + 6] += [mass] * 3 + [inertia] * 3
        return sp.csr_array(K), sp.csr_array(M + sp.diags_array(diag))


@dataclass(frozen=True, eq=False)
class LaunchVehicle:
    """The LV stick, torsion removed: 5 DOFs per node, node ``n`` at rows ``5 n .. 5 n + 4``.

    Attributes
    ----------
    M, K : csr_array, shape (5 n_nodes, 5 n_nodes)
        Mass (kg, kg m^2) and stiffness.
    nodes : ndarray, shape (n_nodes, 3)
        Node coordinates (m).
    interface : int
        The core's top node, where the SC sits.
    tail : int
        The core's tail node; ``booster_tails`` are the boosters' (+x, then -x).
    booster_tails : tuple of int
    """

    M: sp.csr_array
    K: sp.csr_array
    nodes: NDArray[np.float64]
    interface: int
    tail: int
    booster_tails: tuple[int, int]

    def dof(self, node: int, component: str) -> int:
        """Row of a node's component (one of :data:`DOF_NAMES`)."""
        return 5 * node + DOF_NAMES.index(component)


def _stick_masses(mesh: _Mesh, line: list[int], segments: tuple, radius: float) -> None:
    """Lump uniform segment masses ``(z0, z1, kg)`` on a z-line by tributary length, exactly."""
    z = np.array([mesh.nodes[k][2] for k in line])
    edges = np.concatenate([[z[0]], (z[:-1] + z[1:]) / 2, [z[-1]]])
    for k, lo, hi in zip(line, edges[:-1], edges[1:], strict=True):
        mass = sum(m * max(0.0, min(hi, z1) - max(lo, z0)) / (z1 - z0) for z0, z1, m in segments)
        mesh.masses.append((k, mass, mass * (radius**2 / 4 + (hi - lo) ** 2 / 12)))


def launch_vehicle(size: Size = "full") -> LaunchVehicle:
    """The free-free LV stick of the module docstring, with ``rz`` removed at every node."""
    n_core, n_booster, n_fairing = LV_MESH[size]
    mesh = _Mesh([], {}, [])
    X, Z = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    core = mesh.line(mesh.node([0, 0, 0]), [0, 0, CORE_TOP], n_core, CORE_SECTION, X)
    _stick_masses(mesh, core, CORE_SEGMENTS, CORE_RADIUS)
    tails = []
    for side in (1.0, -1.0):
        z0, z1 = BOOSTER_SPAN
        booster = mesh.line(mesh.node([side * BOOSTER_X, 0, z0]), [side * BOOSTER_X, 0, z1],
                            n_booster, BOOSTER_SECTION, X)
        _stick_masses(mesh, booster, ((z0, z1, BOOSTER_MASS),), BOOSTER_RADIUS)
        tails.append(booster[0])
        for z in BOOSTER_JOINTS:
            b = min(booster, key=lambda k: abs(mesh.nodes[k][2] - z))
            c = min(core, key=lambda k: abs(mesh.nodes[k][2] - z))
            mesh.beam(c, b, JOINT_SECTION, Z)
    base = min(core, key=lambda k: abs(mesh.nodes[k][2] - FAIRING_SPAN[0]))
    fairing = mesh.line(base, [0, 0, FAIRING_SPAN[1]], n_fairing, FAIRING_SECTION, X)
    _stick_masses(mesh, fairing, ((mesh.nodes[base][2], FAIRING_SPAN[1], FAIRING_MASS),),
                  CORE_RADIUS)
    K, M = mesh.matrices()
    n = len(mesh.nodes)
    K_f, M_f, _ = remove_dofs(K, M, dofs_of(range(n), "rz"))
    return LaunchVehicle(M_f, K_f, np.array(mesh.nodes), core[-1], core[0], (tails[0], tails[1]))


def _ramp(time: NDArray[np.float64], start: float, rise: float) -> NDArray[np.float64]:
    """0 before ``start``, rising linearly to 1 over ``rise`` seconds, then 1."""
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
        LV mesh density.

    Returns
    -------
    MainStructure
        Boundary: the interface node's ``ux, uy, uz, rx, ry``. Outputs: the core tail's ``ux,
        uz``, then the interface's ``ux, uy, uz``. Loads (N, along +z at the tails):

        * ``"ignition"``: each SRB's thrust rises linearly to :data:`SRB_THRUST` in
          :data:`IGNITION_RAMP`, the -x booster :data:`IGNITION_DELAY` later;
        * ``"meco"``: the core thrust change at main engine cutoff, 0 falling linearly to
          ``-CORE_THRUST`` in :data:`MECO_DECAY` (superposed on the steady thrusted state).

    Notes
    -----
    Both cases act on the same liftoff-configuration model; a real CLA has one model per flight
    event (boosters gone and propellant burnt at MECO). The LV is free-free at ignition (the
    launch pad is not modelled). The response includes the rigid-body motion.
    """
    lv = launch_vehicle(size)
    time = np.arange(round(duration / dt) + 1, dtype=np.float64) * dt
    srb = [lv.dof(k, "uz") for k in lv.booster_tails]
    ignition = LoadCase(time, np.array(srb), SRB_THRUST * np.array(
        [_ramp(time, 0.0, IGNITION_RAMP), _ramp(time, IGNITION_DELAY, IGNITION_RAMP)]))
    meco = LoadCase(time, np.array([lv.dof(lv.tail, "uz")]),
                    -CORE_THRUST * _ramp(time, 0.0, MECO_DECAY)[None, :])
    outputs = [lv.dof(lv.tail, "ux"), lv.dof(lv.tail, "uz")]
    outputs += [lv.dof(lv.interface, c) for c in ("ux", "uy", "uz")]
    boundary = np.array([lv.dof(lv.interface, c) for c in DOF_NAMES])
    return MainStructure(lv.M, lv.K, boundary, zeta=zeta, outputs=np.array(outputs),
                         loads={"ignition": ignition, "meco": meco})


def _annulus(inner: list[int], n_rings: int, mesh: _Mesh) -> tuple[list[list[int]], list]:
    """Rings of platform nodes from the cylinder's top ring out to the square's edge, and quads."""
    rings = [inner]
    for j in range(1, n_rings + 1):
        ring = []
        for k in inner:
            p = mesh.nodes[k]
            edge = p[:2] * PLATFORM_HALF / np.max(np.abs(p[:2]))
            ring.append(mesh.node([*(p[:2] + (edge - p[:2]) * j / n_rings), p[2]]))
        rings.append(ring)
    n = len(inner)
    quads = [[a[k], a[(k + 1) % n], b[(k + 1) % n], b[k]]
             for a, b in zip(rings[:-1], rings[1:], strict=True) for k in range(n)]
    return rings, quads


def _area(nodes: NDArray[np.float64], quads: NDArray[np.int64]) -> float:
    """Total area of quads (m^2), as :func:`recla.shells.shell_element` computes it."""
    x = nodes[quads]
    return float(np.sum(np.linalg.norm(np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1]), axis=1)) / 2)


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
        Sparse ``M`` (kg, kg m^2) and ``K``, 6 DOFs per node except the interface node (its
        ``rz`` removed); boundary: the interface's ``ux, uy, uz, rx, ry``. Outputs: ``ux, uy,
        uz`` of the typical point (the +x+y platform corner) first, then of points on every
        part (platform, cylinder, tanks, battery, appendage brackets and tips) for MAC pairing.

    Notes
    -----
    The shell masses are set from :data:`PART_MASSES` and the meshed areas, so the SC's mass is
    :func:`spacecraft_mass` exactly in either size.
    """
    f = change.factors()
    n_circ, n_axial, n_rings, n_bracket = SC_MESH[size]
    cylinder = cylinder_mesh(CYL_RADIUS, CYL_TOP - CYL_BASE, n_circ, n_axial, CYL_SECTION,
                             z0=CYL_BASE)
    mesh = _Mesh(list(cylinder.nodes), {}, [])
    ring = [list(range(j * n_circ, (j + 1) * n_circ)) for j in range(n_axial + 1)]
    rings, platform = _annulus(ring[-1], n_rings, mesh)
    nodes = np.array(mesh.nodes)
    quads = np.vstack([cylinder.quads, np.array(platform, dtype=np.int64)])
    sections = []
    for part, q in (("cylinder", cylinder.quads), ("platform", np.array(platform))):
        base = CYL_SECTION if part == "cylinder" else PLATFORM_SECTION
        rho = PART_MASSES[part] / (_area(nodes, q) * base.thickness)
        sections += [ShellSection(base.E, base.nu, base.thickness, rho).scaled(*f[part])] * len(q)
    shells = ShellModel(nodes, quads, tuple(sections))
    X, Z = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    iface = mesh.node([0, 0, 0])
    spoke = float(np.linalg.norm(mesh.nodes[0]))
    adapter = BeamSection(SPOKE_SECTION.EA, SPOKE_SECTION.EIy, SPOKE_SECTION.EIz,
                          SPOKE_SECTION.GJ, PART_MASSES["adapter"] / (n_circ * spoke))
    for k in ring[0]:
        mesh.beam(iface, k, adapter.scaled(*f["adapter"]), Z)
    z_ring = np.array([mesh.nodes[r[0]][2] for r in ring])
    tanks = []
    for mass, centre, radius in TANKS:
        t = mesh.node(centre)
        tanks.append(t)
        mesh.masses.append((t, mass * f["tanks"][1], 0.4 * mass * f["tanks"][1] * radius**2))
        lo, hi = (int(np.argmin(np.abs(z_ring - centre[2] + d))) for d in (0.5, -0.5))
        hi = max(hi, lo + 1)
        for j, parity in ((lo, 0), (hi, 1)):
            for k in ring[j][parity::2]:
                mesh.beam(t, k, STRUT_SECTION.scaled(f["tanks"][0]), Z)
    outer = np.array([mesh.nodes[k][:2] for k in rings[-1]])

    def nearest(xy: ArrayLike, among: list[int]) -> int:
        return min(among, key=lambda k: float(np.linalg.norm(mesh.nodes[k][:2] - xy)))

    platform_nodes = [k for r in rings[1:] for k in r]
    battery = nearest(BATTERY[1], platform_nodes)
    m_b = BATTERY[0] * f["platform"][1]
    mesh.masses.append((battery, m_b, m_b * (2 * BATTERY[2]) ** 2 / 6))
    brackets = []
    for part, (mass, tip, half, section) in (("array", ARRAY), ("antenna", ANTENNA)):
        root = nearest(_bracket_root((mass, tip))[:2], rings[-1])
        line = mesh.line(root, tip, n_bracket, section.scaled(*f[part]), X)
        m = mass * f[part][1]
        mesh.masses.append((line[-1], m, m * (2 * half) ** 2 / 6))
        brackets.append(line)
    K, M = mesh.matrices(shells)
    K_f, M_f, free = remove_dofs(K, M, [dof(iface, "rz")])
    corners = [nearest(np.sign(p) * PLATFORM_HALF, rings[-1]) for p in outer
               if abs(abs(p[0]) - abs(p[1])) < 1e-9]
    corners.sort(key=lambda k: -np.arctan2(mesh.nodes[k][1] - 1e-3, -mesh.nodes[k][0]))
    quarter = ring_quarter = [0, n_circ // 4, n_circ // 2, 3 * n_circ // 4]
    points = {f"platform corner {i}": k for i, k in enumerate(corners)}
    points |= {f"platform edge {q}": rings[-1][q] for q in quarter}
    points |= {f"platform middle {q}": rings[(n_rings + 1) // 2][q] for q in quarter}
    points |= {f"cylinder middle {q}": ring[n_axial // 2][q] for q in ring_quarter}
    points |= {f"cylinder top {q}": ring[-1][q] for q in quarter[:2]}
    points |= {"oxidiser tank": tanks[0], "fuel tank": tanks[1], "battery": battery}
    for name, line in zip(("array", "antenna"), brackets, strict=True):
        points |= {f"{name} bracket": line[len(line) // 2], f"{name} tip": line[-1]}
    unique = dict(zip(dict.fromkeys(points.values()), points, strict=False))
    labels, outputs = [], []
    for node, name in unique.items():
        for c in ("ux", "uy", "uz"):
            labels.append(f"{name} {c}")
            outputs.append(int(np.searchsorted(free, dof(node, c))))
    boundary = np.searchsorted(free, dofs_of([iface], DOF_NAMES)).astype(np.int64)
    return FEComponent(M_f, K_f, boundary, np.array(outputs, dtype=np.int64), tuple(labels))


def spacecraft_cb(change: DesignChange = NO_CHANGE, size: Size = "full",
                  zeta: float = ZETA) -> CraigBampton:
    """The SC reduced to :data:`N_COMPONENT_MODES` fixed-interface modes, damping ``zeta``."""
    fe = spacecraft_fe(change, size)
    return craig_bampton(fe.M, fe.K, fe.boundary, n_modes=N_COMPONENT_MODES, zeta=zeta,
                         outputs=fe.outputs, output_labels=fe.output_labels)
