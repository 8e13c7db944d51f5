"""Shared fixtures: the paper's beams, and small physical models with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cms.component import CraigBampton
from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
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
