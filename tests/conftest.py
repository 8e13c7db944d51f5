"""Shared fixtures: the paper's beams, and small physical models with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cla.coupling import MainStructure, couple
from recla.cla.package import ClaPackage, run_cla, truncated
from recla.cla.residual import ResidualFlexibility, residual_flexibility
from recla.cms.component import CraigBampton
from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
from recla.dynamics.modal import normal_modes
from recla.fe.assembly import assemble, dofs_of, line_mesh, remove_dofs
from recla.fe.elements import BeamSection


def rigid_modes(nodes: np.ndarray) -> np.ndarray:
    """(6 n_nodes, 6): unit translations, then unit small rotations about the centroid."""
    r = nodes - nodes.mean(axis=0)
    R = np.zeros((6 * len(nodes), 6))
    for k in range(3):
        e = np.eye(3)[k]
        R[k::6, k] = 1.0
        R[3 + k :: 6, 3 + k] = 1.0
        for c in range(3):
            R[c::6, 3 + k] = np.cross(e, r)[:, c]
    return R


def free_beam(n_elements: int, mass: str = "consistent", length: float = 1.0):
    """A free-free beam along z (torsion kept): dense ``(M, K)``."""
    section = BeamSection(EA=2e7, EIy=3e3, EIz=5e3, GJ=1e3, mass_per_length=2.0,
                          polar_inertia_per_length=0.01)
    K, M = assemble(line_mesh([0, 0, 0], [0, 0, length], n_elements, section, mass=mass))
    return M.toarray(), K.toarray()


def paper_system(stiffness_a: float = 1.0, stiffness_b: float = 1.0):
    """The monolithic coupled beam of Fig. 1 (45 DOFs): ``(M, K)``, point k at 5 (k - 1)."""
    M_a, K_a = beam.beam_matrices(stiffness_a)
    M_b, K_b = beam.beam_matrices(stiffness_b)
    n = 45
    M, K = np.zeros((n, n)), np.zeros((n, n))
    a, b = np.arange(25), np.arange(20, 45)
    M[np.ix_(a, a)] += M_a
    K[np.ix_(a, a)] += K_a
    M[np.ix_(b, b)] += M_b
    K[np.ix_(b, b)] += K_b
    return M, K


def consistent_beam_matrices(stiffness: float = 1.0, mass: float = 1.0):
    """The paper's beam with consistent mass (no massless DOFs), torsion removed."""
    section = BeamSection(EA=beam.EA, EIy=beam.EI, EIz=beam.EI, GJ=1.0,
                          mass_per_length=beam.TOTAL_MASS / beam.LENGTH).scaled(stiffness, mass)
    model = line_mesh([0, 0, 0], [0, 0, beam.LENGTH], 4, section, mass="consistent")
    K, M = assemble(model)
    K_f, M_f, _ = remove_dofs(K, M, dofs_of(range(5), "rz"))
    return M_f.toarray(), K_f.toarray()


@pytest.fixture(scope="session")
def beam_components() -> tuple[CraigBampton, CraigBampton]:
    """Beam A before and after its stiffness is doubled, as CB models (all modes)."""
    out = []
    for stiffness in (1.0, beam.STIFFNESS_CHANGE):
        fe = beam.component_fe(stiffness)
        out.append(craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs,
                                 output_labels=fe.output_labels))
    return out[0], out[1]


def beam_component(stiffness: float = 1.0, mass: float = 1.0) -> CraigBampton:
    """Beam A of the paper's demonstration, its stiffness and mass scaled, as a CB model
    with its outputs."""
    fe = beam.component_fe(stiffness)
    return craig_bampton(mass * fe.M, fe.K, fe.boundary, outputs=fe.outputs)


@pytest.fixture(scope="session")
def residual_study() -> tuple[MainStructure, CraigBampton, ClaPackage]:
    """The paper's beams at the demonstration's time step: the main structure, beam A, and
    their complete CLA with residual flexibility (zero) and its residual forces."""
    main = beam.main_structure(beam.DT)
    original = beam_component(1.0)
    return main, original, run_cla(main, original, residual=True)


def vendor_and_summed_residual(
    study: tuple[MainStructure, CraigBampton, ClaPackage], n_modes: int
) -> tuple[ResidualFlexibility, ResidualFlexibility]:
    """The residual vectors of ``study``'s CLA truncated to ``n_modes``, as the vendor forms
    them from the system's matrices and as the complete package's dropped modes sum them."""
    main, original, complete = study
    system = couple(original, main)
    modes = normal_modes(system.M, system.K, n_modes=n_modes)
    rows_o = system.main_to_system[main.outputs]
    vendor = residual_flexibility(system.M, system.K, modes, np.arange(system.n_c), rows_o)
    summed = truncated(complete, n_modes, residual=True).residual
    assert summed is not None
    return vendor, summed
