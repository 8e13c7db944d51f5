"""Assembled beam meshes against beam theory: statics, modes, mass, and the paper's beam."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse as sp
from conftest import rigid_modes

from recla.errors import InputError
from recla.fe.assembly import (
    COMPONENTS,
    BeamModel,
    assemble,
    dof,
    dofs_of,
    line_mesh,
    remove_dofs,
)
from recla.fe.elements import BeamSection, MassKind

# Beam along global z, default up = global x: local y = global x (bending stiffness EIz),
# local z = global y (EIy).
SECTION = BeamSection(
    EA=4.0e6, EIy=600.0, EIz=150.0, GJ=900.0, mass_per_length=3.0, polar_inertia_per_length=0.01
)


def modes(model: BeamModel, fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Circular frequencies (rad/s), mass-normalised shapes and free DOFs after ``fixed``."""
    K, M, free = remove_dofs(*assemble(model), fixed)
    lam, phi = sl.eigh(K.toarray(), M.toarray())
    return np.sqrt(np.abs(lam)), phi, free


def cantilever(L: float, n_elements: int, section: BeamSection) -> tuple[sp.csr_array, np.ndarray]:
    """Stiffness and free DOFs of a beam from the origin along +z, clamped at node 0."""
    model = line_mesh([0, 0, 0], [0, 0, L], n_elements, section)
    K, _, free = remove_dofs(*assemble(model), dofs_of([0], COMPONENTS))
    return K, free


def tip_response(K: sp.csr_array, free: np.ndarray, tip: int, load: np.ndarray) -> np.ndarray:
    """The six displacements of node ``tip`` under the six-component ``load`` there."""
    F = np.zeros(len(free))
    F[np.searchsorted(free, dofs_of([tip], COMPONENTS))] = load
    u = np.linalg.solve(K.toarray(), F)
    return u[np.searchsorted(free, dofs_of([tip], COMPONENTS))]


def test_dof_numbering() -> None:
    assert dof(0, "ux") == 0
    assert dof(3, "rz") == 23
    assert dof(2, 4) == dof(2, "ry") == 16
    np.testing.assert_array_equal(dofs_of(range(3), "rz"), [5, 11, 17])
    np.testing.assert_array_equal(dofs_of([4, 1], ("uy", "rx")), [25, 27, 7, 9])
    assert dofs_of([], "ux").dtype == np.int64
    for bad in ("uz ", "Rx", 6, -1, 1.5):
        with pytest.raises(InputError):
            dof(1, bad)  # type: ignore[arg-type]
    with pytest.raises(InputError):
        dof(-1, "ux")


def test_line_mesh_and_with_sections() -> None:
    model = line_mesh([0, 0, 1], [3, 0, 1], 3, SECTION)
    np.testing.assert_allclose(model.nodes[:, 0], [0, 1, 2, 3])
    np.testing.assert_array_equal(model.elements, [[0, 1], [1, 2], [2, 3]])
    np.testing.assert_array_equal(model.up, [0, 1, 0])  # beam along x: default up is y
    assert line_mesh([0, 0, 0], [1, 2, 2], 1, SECTION).up.tolist() == [1, 0, 0]
    stiff = model.with_sections([SECTION.scaled(stiffness=2.0)] * 3)
    K, M = assemble(model)
    K2, M2 = assemble(stiff)
    assert abs(K2 - 2 * K).max() <= 1e-12 * abs(K).max()
    assert abs(M2 - M).max() == 0
    with pytest.raises(InputError):
        line_mesh([0, 0, 0], [1, 0, 0], 0, SECTION)


def test_assembled_matrices_of_a_3d_frame() -> None:
    # A tower with a skew brace and an arm, mixed sections: K and M symmetric PSD, and
    # rigid-body motion is strain-free.
    nodes = np.array([[0, 0, 0], [0, 0, 1], [0.5, 0.2, 1.4], [1.0, -0.3, 1.0], [0.1, 0.9, 0.2]])
    elements = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [1, 4], [4, 2]], dtype=np.int64)
    sections = tuple(SECTION.scaled(stiffness=1 + 0.3 * e, mass=1 + 0.1 * e) for e in range(6))
    masses: tuple[MassKind, ...] = ("lumped", "consistent")
    for mass in masses:
        model = BeamModel(nodes, elements, sections, np.array([0.3, 0.5, 0.8]), mass)
        K, M = assemble(model)
        assert isinstance(K, sp.csr_array) and isinstance(M, sp.csr_array)
        assert K.shape == M.shape == (30, 30)
        for A in (K, M):
            dense = A.toarray()
            assert np.abs(dense - dense.T).max() <= 1e-15 * np.abs(dense).max()
            assert np.linalg.eigvalsh(dense).min() >= -1e-12 * np.abs(dense).max()
        R = rigid_modes(nodes)
        assert abs(K @ R).max() <= 1e-11 * abs(K).max() * np.abs(R).max()
        # 6 rigid-body modes only: the frame is connected
        assert np.linalg.matrix_rank(K.toarray(), tol=1e-10 * abs(K).max()) == 24


@pytest.mark.parametrize("mass", ["lumped", "consistent"])
def test_total_mass(mass: MassKind) -> None:
    model = line_mesh([0, 0, 0], [0.3, -0.4, 1.2], 5, SECTION, mass=mass)
    _, M = assemble(model)
    R = rigid_modes(model.nodes)
    total = SECTION.mass_per_length * 1.3
    np.testing.assert_allclose(R[:, :3].T @ M @ R[:, :3], total * np.eye(3), atol=1e-13)
    rotations = dofs_of(range(6), ("rx", "ry", "rz"))
    if mass == "lumped":
        assert M[rotations].nnz == 0
        assert M.nnz == 18  # diagonal: the translations only


@pytest.mark.parametrize("n_elements", [1, 2, 4])
def test_cantilever_statics_are_exact(n_elements: int) -> None:
    # Euler-Bernoulli cantilever under tip loads: w = P L^3/(3 EI), w' = P L^2/(2 EI),
    # u = P L/EA, twist T L/GJ. A force along x bends about local z (EIz) and turns the
    # tip about +y; a force along y bends about local y (EIy) and turns it about -x.
    L, P, T = 1.3, 70.0, 20.0
    K, free = cantilever(L, n_elements, SECTION)
    EIy, EIz = SECTION.EIy, SECTION.EIz
    u = tip_response(K, free, n_elements, np.array([P, 0, 0, 0, 0, 0]))
    expected = [P * L**3 / (3 * EIz), 0, 0, 0, P * L**2 / (2 * EIz), 0]
    np.testing.assert_allclose(u, expected, rtol=1e-10, atol=1e-14)
    u = tip_response(K, free, n_elements, np.array([0, P, 0, 0, 0, 0]))
    expected = [0, P * L**3 / (3 * EIy), 0, -P * L**2 / (2 * EIy), 0, 0]
    np.testing.assert_allclose(u, expected, rtol=1e-10, atol=1e-14)
    u = tip_response(K, free, n_elements, np.array([0, 0, P, 0, 0, T]))
    expected = [0, 0, P * L / SECTION.EA, 0, 0, T * L / SECTION.GJ]
    np.testing.assert_allclose(u, expected, rtol=1e-10, atol=1e-14)


def test_inclined_cantilever_statics() -> None:
    # The same cantilever along d = (1, 2, 2)/3. A round section deflects P L^3/(3 EI) along
    # any perpendicular load; the tip turns P L^2/(2 EI) about d × n.
    section = BeamSection(SECTION.EA, 150.0, 150.0, SECTION.GJ, SECTION.mass_per_length)
    d, n = np.array([1.0, 2.0, 2.0]) / 3, np.array([2.0, 1.0, -2.0]) / 3
    L, P = 1.3, 70.0
    model = line_mesh([0.1, 0.2, 0.3], [0.1, 0.2, 0.3] + L * d, 3, section)
    K, _, free = remove_dofs(*assemble(model), dofs_of([0], COMPONENTS))
    u = tip_response(K, free, 3, np.concatenate([P * n, [0, 0, 0]]))
    np.testing.assert_allclose(u[:3], P * L**3 / (3 * 150.0) * n, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(u[3:], P * L**2 / (2 * 150.0) * np.cross(d, n), atol=1e-12)
    u = tip_response(K, free, 3, np.concatenate([P * d, [0, 0, 0]]))
    np.testing.assert_allclose(u[:3], P * L / section.EA * d, rtol=1e-10, atol=1e-16)


def test_cantilever_bending_frequencies() -> None:
    # Clamped-free Euler-Bernoulli beam: omega = (beta L)^2 sqrt(EI/(m L^4)). The Hermite
    # element with consistent mass converges as (beta h)^4 in frequency: about 1e-6 for the
    # third mode with h = L/40. EIz (bending along global x) differs from EIy (along y), so
    # each plane has its own three modes, and each mode moves the tip in its own plane only.
    L, m, n_el = 2.0, SECTION.mass_per_length, 40
    model = line_mesh([0, 0, 0], [0, 0, L], n_el, SECTION, mass="consistent")
    omega, phi, free = modes(model, dofs_of([0], COMPONENTS))
    tip = np.searchsorted(free, dofs_of([n_el], ("ux", "uy")))
    betaL = np.array([1.87510407, 4.69409113, 7.85475744])
    for along, EI in enumerate((SECTION.EIz, SECTION.EIy)):
        expected = betaL**2 * np.sqrt(EI / (m * L**4))
        nearest = np.argmin(np.abs(omega[:, None] - expected), axis=0)
        np.testing.assert_allclose(omega[nearest], expected, rtol=1e-5)
        shapes = phi[tip][:, nearest]
        assert np.all(np.abs(shapes[1 - along]) < 1e-8 * np.abs(shapes[along]))


def test_free_free_beam() -> None:
    # Free-free Euler-Bernoulli beam: 6 rigid-body modes, then pairs at
    # beta L = 4.73004074, 7.85320462 (round section, axial and twist modes higher).
    L, m, EI = 1.0, 1.0, 1.0
    section = BeamSection(1e4, EI, EI, 1.0, m, 1e-4)
    model = line_mesh([0, 0, 0], [0, 0, L], 30, section, mass="consistent")
    omega, _, _ = modes(model, np.array([], dtype=np.int64))
    expected = np.array([4.73004074, 7.85320462]) ** 2 * np.sqrt(EI / (m * L**4))
    assert np.all(omega[:6] < 1e-3 * expected[0])
    np.testing.assert_allclose(omega[6:10], np.repeat(expected, 2), rtol=1e-5)


def test_axial_rod_frequencies() -> None:
    # Fixed-free rod: f_n = (2n - 1)/(4 L) sqrt(EA/m). Linear elements with consistent mass
    # overestimate omega by (k h)^2/24, at most 6e-5 for n = 3 with 200 elements.
    L, m, EA = 1.5, SECTION.mass_per_length, SECTION.EA
    n_el = 200
    model = line_mesh([0, 0, 0], [0, 0, L], n_el, SECTION, mass="consistent")
    fixed = np.setdiff1d(np.arange(6 * (n_el + 1)), dofs_of(range(1, n_el + 1), "uz"))
    omega, _, _ = modes(model, fixed)
    n = np.arange(1, 4)
    expected = (2 * n - 1) / (4 * L) * np.sqrt(EA / m)
    np.testing.assert_allclose(omega[:3] / (2 * np.pi), expected, rtol=1e-4)


def test_papers_beam_component_frequencies() -> None:
    # The paper's beam A (Table 1): 0.45 m along z, 4 elements, lumped m/2 at the end points
    # and m inside (m = 13.2/4 kg), EI = 99.47 N m^2, EA = 9.43e6 N, torsion constrained,
    # clamped at point 5. Condensing the 8 massless rotations leaves 12 modes.
    m = 13.2 / 4
    section = BeamSection(EA=9.43e6, EIy=99.47, EIz=99.47, GJ=1.0, mass_per_length=m / 0.1125)
    model = line_mesh([0, 0, 0], [0, 0, 0.45], 4, section)
    K, M = assemble(model)
    np.testing.assert_allclose(M.diagonal()[dofs_of(range(5), "ux")], [m / 2, m, m, m, m / 2])
    fixed = np.union1d(dofs_of(range(5), "rz"), dofs_of([4], ("ux", "uy", "uz", "rx", "ry")))
    K_f, M_f, free = remove_dofs(K, M, fixed)
    assert free.size == 20
    K_f, M_f = K_f.toarray(), M_f.toarray()
    o = np.diag(M_f) == 0  # massless rotations
    a = ~o
    assert o.sum() == 8
    K_aa = K_f[np.ix_(a, a)] - K_f[np.ix_(a, o)] @ np.linalg.solve(
        K_f[np.ix_(o, o)], K_f[np.ix_(o, a)]
    )
    f = np.sqrt(sl.eigh(K_aa, M_f[np.ix_(a, a)], eigvals_only=True)) / (2 * np.pi)
    table_1 = [4.947, 4.947, 29.08, 29.08, 77, 77, 134.2, 134.2, 313, 891.4, 1334, 1573]
    np.testing.assert_allclose(f, table_1, rtol=5e-3)


def test_remove_dofs() -> None:
    K, M = assemble(line_mesh([0, 0, 0], [1, 0, 0], 2, SECTION))
    K_f, M_f, free = remove_dofs(K, M, [17, 0, 3])
    np.testing.assert_array_equal(free, np.setdiff1d(np.arange(18), [0, 3, 17]))
    assert free.dtype == np.int64
    np.testing.assert_array_equal(K_f.toarray(), K.toarray()[np.ix_(free, free)])
    np.testing.assert_array_equal(M_f.toarray(), M.toarray()[np.ix_(free, free)])
    K_d, _, _ = remove_dofs(K.toarray(), M.toarray(), [])
    np.testing.assert_array_equal(K_d, K.toarray())
    for bad in ([18], [-1], [2, 2], [1.0]):
        with pytest.raises(InputError):
            remove_dofs(K, M, bad)


def test_bad_meshes_raise() -> None:
    nodes = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 1.0]])
    elements = np.array([[0, 1], [1, 2]], dtype=np.int64)
    with pytest.raises(InputError, match="element 1"):
        assemble(BeamModel(nodes, elements, (SECTION,) * 2, np.array([1.0, 0, 0])))
    with pytest.raises(InputError, match="element 0: up"):
        assemble(BeamModel(nodes[:2], elements[:1], (SECTION,), np.array([0, 0, -2.0])))
    with pytest.raises(InputError):
        assemble(BeamModel(nodes, elements, (SECTION,), np.array([1.0, 0, 0])))
    with pytest.raises(InputError):
        assemble(BeamModel(nodes, elements + 1, (SECTION,) * 2, np.array([1.0, 0, 0])))
