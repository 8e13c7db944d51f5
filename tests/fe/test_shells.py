"""The 4-node shell element and shell meshes against plate, membrane and beam theory."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import rigid_modes

from recla.errors import InputError
from recla.fe import shells
from recla.fe.assembly import COMPONENTS, BeamModel, assemble, dofs_of, remove_dofs
from recla.fe.elements import BeamSection
from recla.fe.meshes import cylinder_mesh, rectangle_mesh
from recla.fe.shells import (
    ShellModel,
    ShellSection,
    assemble_shells,
    shell_axes,
    shell_element,
)

ALUMINIUM = ShellSection(E=70e9, nu=0.3, thickness=0.004, density=2700.0)
SKEW = np.array([[0.0, 0.0], [0.44, 0.04], [0.52, 0.36], [-0.04, 0.28]])  # convex, no symmetry


def rotation(seed: int) -> np.ndarray:
    """A random proper rotation matrix."""
    Q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return Q if np.linalg.det(Q) > 0 else -Q


def solve(K: sp.csr_array, fixed: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Displacements (all DOFs, zero on ``fixed``) under the loads ``F``."""
    K_f, _, free = remove_dofs(K, K, fixed)
    u = np.zeros(K.shape[0])
    u[free] = spla.spsolve(sp.csc_array(K_f), F[free])
    return u


def test_shell_axes_convention() -> None:
    # Nodes listed clockwise seen from +z: the normal is -z, x runs along the edges 1-2, 4-3.
    xyz = [[0, 0, 1], [0, 2, 1], [1, 2, 1], [1, 0, 1]]
    Lambda, xy = shell_axes(xyz)
    np.testing.assert_allclose(Lambda, [[0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-15)
    np.testing.assert_allclose(xy, [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]], atol=1e-15)


@pytest.mark.parametrize("warp", [0.0, 0.01])
def test_element_has_exactly_six_rigid_body_modes(warp: float) -> None:
    # A skewed quad, turned and moved in 3-D, flat or slightly warped: rigid motion is
    # strain-free and every other motion has energy (no mechanism, drilling included).
    h = warp * np.array([1.0, -1.0, 1.0, -1.0])
    xyz = np.column_stack([SKEW, h]) @ rotation(0).T + [1.0, -2.0, 0.5]
    K, M = shell_element(ALUMINIUM, xyz)
    assert np.array_equal(K, K.T) and np.array_equal(M, M.T)
    lam = np.linalg.eigvalsh(K)
    assert lam[0] >= -1e-14 * lam[-1]
    R = rigid_modes(xyz)
    assert np.abs(K @ R).max() <= 1e-13 * np.abs(K).max()
    assert np.linalg.matrix_rank(K, tol=1e-10 * np.abs(K).max()) == 18
    assert lam[6] > 1e-8 * lam[-1]
    small = 1e-3 * xyz + 1e3  # a 0.5 mm quad 1.7 km from the origin is still a quad
    K_small, _ = shell_element(ALUMINIUM, small)
    assert np.abs(K_small @ rigid_modes(small)).max() <= 1e-13 * np.abs(K_small).max()


def test_lumped_mass() -> None:
    # Quarter of rho t A on each translation, of rho t^3 A/12 on each rotation; diagonal in
    # any orientation.
    xyz = np.column_stack([SKEW, np.zeros(4)]) @ rotation(1).T
    _, M = shell_element(ALUMINIUM, xyz)
    (a, b), (c, d) = SKEW[2] - SKEW[0], SKEW[3] - SKEW[1]
    area = 0.5 * abs(a * d - b * c)
    m = ALUMINIUM.density * ALUMINIUM.thickness * area
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0
    np.testing.assert_allclose(
        np.diag(M), np.tile([m / 4] * 3 + [m * ALUMINIUM.thickness**2 / 48] * 3, 4), rtol=1e-14
    )
    R = rigid_modes(xyz)
    np.testing.assert_allclose(R[:, :3].T @ M @ R[:, :3], m * np.eye(3), rtol=1e-14)


def test_scaled_section() -> None:
    xyz = np.column_stack([SKEW, np.zeros(4)])
    K, M = shell_element(ALUMINIUM, xyz)
    K2, M2 = shell_element(ALUMINIUM.scaled(stiffness=2.0), xyz)
    K3, M3 = shell_element(ALUMINIUM.scaled(mass=3.0), xyz)
    np.testing.assert_allclose(K2, 2 * K, rtol=1e-13, atol=1e-13 * np.abs(K).max())
    np.testing.assert_array_equal(M2, M)
    np.testing.assert_array_equal(K3, K)
    np.testing.assert_allclose(M3, 3 * M, rtol=1e-14)


def patch() -> tuple[ShellModel, np.ndarray]:
    """MacNeal and Harder's 0.24 x 0.12 patch of five distorted quads, turned into 3-D.

    Returns the model and the nodes' in-plane coordinates; nodes 0-3 are the outer corners,
    4-7 the interior nodes.
    """
    corners = [[0, 0], [0.24, 0], [0.24, 0.12], [0, 0.12]]
    xy = np.array([*corners, [0.04, 0.02], [0.18, 0.03], [0.16, 0.08], [0.08, 0.08]])
    quads = np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]])
    nodes = np.column_stack([xy, np.zeros(8)]) @ rotation(2).T + [0.3, -0.2, 0.5]
    return ShellModel(nodes, quads.astype(np.int64), (ALUMINIUM,) * 5), xy


def field(model: ShellModel, translation: np.ndarray, rotation_: np.ndarray) -> np.ndarray:
    """Global DOF vector from local (in-plane axes of the patch) nodal vectors."""
    Q = rotation(2)
    u = np.zeros(6 * len(model.nodes))
    for c in range(3):
        u[c::6] = translation @ Q.T[:, c]
        u[3 + c :: 6] = rotation_ @ Q.T[:, c]
    return u


def test_membrane_patch_test() -> None:
    # A linear in-plane field u = a + B x (constant strain) on distorted quads: the interior
    # nodes carry no force, and prescribing it on the boundary reproduces it inside.
    model, xy = patch()
    K = assemble_shells(model)[0]
    x, y = xy.T
    u_loc = np.column_stack([1 + 2 * x + 3 * y, -1 + 4 * x - 0.5 * y, 0 * x]) * 1e-3
    spin = np.column_stack([0 * x, 0 * x, np.full(8, (4 - 3) / 2 * 1e-3)])  # (v,x - u,y)/2
    u = field(model, u_loc, spin)
    f = K @ u
    assert np.abs(f[24:]).max() <= 1e-12 * np.abs(f).max()
    boundary = dofs_of(range(4), COMPONENTS)
    inside = dofs_of(range(4, 8), COMPONENTS)
    u_in = np.linalg.solve(K[inside][:, inside].toarray(), -K[inside][:, boundary] @ u[boundary])
    moves = np.arange(24) % 6 < 3
    np.testing.assert_allclose(u_in[moves], u[inside][moves], rtol=0, atol=1e-13)
    # The drilling rotation is held only by the weak penalty: ~1/DRILL_FACTOR more round-off.
    np.testing.assert_allclose(u_in[~moves], u[inside][~moves], rtol=0, atol=1e-8 * 5e-4)


def test_bending_patch_test() -> None:
    # Constant curvature, w = (a x² + b y² + c x y)/2 with Kirchhoff rotations θx = w,y,
    # θy = -w,x: MITC4 samples zero transverse shear and constant moments on distorted quads.
    # The shear stiffness is ~1e5 times the bending one here, hence the round-off scale.
    model, xy = patch()
    K = assemble_shells(model)[0]
    x, y = xy.T
    a, b, c = 1.0, -0.5, 0.7
    w = (a * x**2 + b * y**2 + c * x * y) / 2
    u = field(
        model,
        np.column_stack([0 * x, 0 * x, w]),
        np.column_stack([b * y + c * x / 2, -(a * x + c * y / 2), 0 * x]),
    )
    f = K @ u
    assert np.abs(f[24:]).max() <= 1e-8 * np.abs(f).max()
    boundary = dofs_of(range(4), COMPONENTS)
    inside = dofs_of(range(4, 8), COMPONENTS)
    u_in = np.linalg.solve(K[inside][:, inside].toarray(), -K[inside][:, boundary] @ u[boundary])
    np.testing.assert_allclose(u_in, u[inside], rtol=0, atol=1e-10 * np.abs(u).max())


def test_free_mesh_has_six_rigid_body_modes() -> None:
    model, _ = patch()
    K, M = assemble_shells(model)
    assert K.shape == M.shape == (48, 48)
    dense = K.toarray()
    assert np.abs(dense - dense.T).max() <= 1e-15 * np.abs(dense).max()
    assert np.abs(K @ rigid_modes(model.nodes)).max() <= 1e-13 * np.abs(dense).max()
    assert np.linalg.matrix_rank(dense, tol=1e-10 * np.abs(dense).max()) == 42


def cantilever_strip(n: int, t: float, Q: np.ndarray) -> tuple[float, float]:
    """Tip deflection and rotation of a clamped 1 x 0.1 m strip (nu = 0) under a 1 N tip load.

    The strip lies along ``Q @ x`` with width along ``Q @ y``; the load is along ``Q @ z``.
    Returns ``(w, θy)`` at the tip in the strip's axes.
    """
    section = ShellSection(E=2e11, nu=0.0, thickness=t, density=7800.0)
    model = rectangle_mesh([0, 0, 0], Q @ [1.0, 0, 0], Q @ [0, 0.1, 0], n, 1, section)
    x = model.nodes @ Q[:, 0]
    root, tip = np.flatnonzero(np.isclose(x, 0)), np.flatnonzero(np.isclose(x, 1))
    F = np.zeros(6 * len(x))
    for node in tip:
        F[6 * node : 6 * node + 3] = 0.5 * Q[:, 2]
    u = solve(assemble_shells(model)[0], dofs_of(root, COMPONENTS), F)
    w = [u[6 * k : 6 * k + 3] @ Q[:, 2] for k in tip]
    theta = [u[6 * k + 3 : 6 * k + 6] @ Q[:, 1] for k in tip]
    np.testing.assert_allclose(w[1], w[0], rtol=1e-9)
    return float(np.mean(w)), float(np.mean(theta))


@pytest.mark.parametrize("t", [1e-2, 1e-3])
def test_cantilever_strip_converges_without_shear_locking(t: float) -> None:
    # With nu = 0 the strip is a Timoshenko beam, w = P L^3/(3 EI) + P L/(k G A), θy = -P
    # L^2/(2 EI), I = b t^3/12. MITC4 on it is the linear Timoshenko element with mid-point
    # shear, whose tip deflection is short of the bending term by exactly 1/(4 n²) and whose
    # tip rotation is exact, at any t/L: no shear locking even at t/L = 1/1000.
    E, b, L, P = 2e11, 0.1, 1.0, 1.0
    EI, kGA = E * b * t**3 / 12, 5 / 6 * E / 2 * b * t
    bending, shear = P * L**3 / (3 * EI), P * L / kGA
    errors = []
    for n in (4, 8, 16):
        w, theta = cantilever_strip(n, t, np.eye(3))
        np.testing.assert_allclose(w, bending * (1 - 1 / (4 * n**2)) + shear, rtol=1e-6)
        np.testing.assert_allclose(theta, -P * L**2 / (2 * EI), rtol=1e-6)
        errors.append(w / (bending + shear) - 1)
    assert -0.016 < errors[0] < errors[1] < errors[2] < 0  # 1.6 %, 0.39 %, 0.1 %
    assert abs(errors[2]) < 1.0e-3


def test_cantilever_strip_in_any_orientation() -> None:
    w, theta = cantilever_strip(8, 1e-2, np.eye(3))
    w_turned, theta_turned = cantilever_strip(8, 1e-2, rotation(3))
    np.testing.assert_allclose([w_turned, theta_turned], [w, theta], rtol=1e-9)


def in_plane_cantilever(n: int) -> float:
    """Tip deflection over beam theory, M L²/(2 E I), of a 1 x 0.1 m strip bent in its plane."""
    section = ShellSection(E=70e9, nu=0.0, thickness=0.002, density=2700.0)
    H, moment = 0.1, 100.0
    I = section.thickness * H**3 / 12
    model = rectangle_mesh([0, 0, 0], [1.0, 0, 0], [0, H, 0], n, 1, section)
    x, y = model.nodes[:, 0], model.nodes[:, 1]
    root, tip = np.flatnonzero(x == 0), np.flatnonzero(np.isclose(x, 1))
    F = np.zeros(6 * len(x))
    F[6 * tip] = -moment / H * np.sign(y[tip] - H / 2)  # the couple of a linear stress
    fixed = np.union1d(dofs_of(root, COMPONENTS), dofs_of(range(len(x)), ("uz", "rx", "ry")))
    if shells.DRILL_FACTOR == 0:
        fixed = np.union1d(fixed, dofs_of(range(len(x)), "rz"))
    u = solve(assemble_shells(model)[0], fixed, F)
    return float(u[6 * tip + 1].mean() / (moment / (2 * section.E * I)))


def test_in_plane_bending_incompatible_modes(monkeypatch: pytest.MonkeyPatch) -> None:
    # Pure in-plane bending, one element deep: the incompatible modes make rectangles exact
    # (plain Q4 would be several times too stiff). The drilling penalty alone stiffens it, by
    # about 0.012 DRILL_FACTOR/1e-3/n² here.
    assert abs(in_plane_cantilever(4) - 1) < 1e-3
    assert abs(in_plane_cantilever(10) - 1) < 2e-4
    monkeypatch.setattr(shells, "DRILL_FACTOR", 0.0)
    assert abs(in_plane_cantilever(4) - 1) < 1e-10


def test_simply_supported_plate_frequency() -> None:
    # Kirchhoff: omega_mn = π² (m² + n²)/a² sqrt(D/(rho t)), D = E t³/(12 (1 - ν²)). Hard
    # simple supports (w and the rotation along the edge fixed), in-plane DOFs fixed. 12 x 12
    # quads, t/a = 1/100: -0.41 % for mode (1, 1), of which -0.04 % is Mindlin's shear and
    # rotary inertia; the rest falls as 1/n².
    a, t = 1.0, 0.01
    section = ShellSection(E=70e9, nu=0.3, thickness=t, density=2700.0)
    model = rectangle_mesh([0, 0, 0], [a, 0, 0], [0, a, 0], 12, 12, section)
    K, M = assemble_shells(model)
    x, y = model.nodes[:, 0], model.nodes[:, 1]
    along_y = np.flatnonzero(np.isclose(x, 0) | np.isclose(x, a))  # edges x = 0, a
    along_x = np.flatnonzero(np.isclose(y, 0) | np.isclose(y, a))
    in_plane = dofs_of(range(len(x)), ("ux", "uy", "rz"))
    supports = [dofs_of(along_y, ("uz", "rx")), dofs_of(along_x, ("uz", "ry"))]
    fixed = np.unique(np.concatenate([in_plane, *supports]))
    K_f, M_f, _ = remove_dofs(K, M, fixed)
    lam = sl.eigh(K_f.toarray(), M_f.toarray(), eigvals_only=True, subset_by_index=[0, 2])
    D = section.E * t**3 / (12 * (1 - section.nu**2))
    omega_11 = np.pi**2 * 2 / a**2 * np.sqrt(D / (section.density * t))
    ratio = np.sqrt(lam) / omega_11
    assert abs(ratio[0] - 1) < 5e-3
    np.testing.assert_allclose(ratio[1:], 2.5, rtol=5e-3)  # modes (1, 2) and (2, 1)


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_faceted_cylinder_in_pure_bending(axis: str) -> None:
    # A clamped cylinder (nu = 0) with a tip moment applied as axial forces from a linear
    # stress: a membrane state, so the tip section turns by M L/(EI) exactly. EI is that of
    # the faceted wall, each facet a strip t w at its place, plus the wall's own bending
    # D w cos² (the wall curves with the axis). The drilling penalty costs ~1e-5 here.
    section = ShellSection(E=70e9, nu=0.0, thickness=0.005, density=2700.0)
    r, L, n_circ, t = 0.6, 2.0, 16, 0.005
    model = cylinder_mesh(r, L, n_circ, 4, section, axis=axis, z0=0.5)  # type: ignore[arg-type]
    shift = "zxy".index(axis)
    local = np.roll(model.nodes, -shift, axis=1)  # (x, y, axial) for every axis
    x, s = local[:, 0], local[:, 2]
    along = (2 + shift) % 3
    root, tip = np.flatnonzero(np.isclose(s, 0.5)), np.flatnonzero(np.isclose(s, 2.5))
    assert len(root) == len(tip) == n_circ and len(model.quads) == 4 * n_circ
    width = 2 * r * np.sin(np.pi / n_circ)
    mid = 2 * np.pi * (np.arange(n_circ) + 0.5) / n_circ
    x_mid = r * np.cos(np.pi / n_circ) * np.cos(mid)
    I = np.sum(t * width * (x_mid**2 + width**2 * np.sin(mid) ** 2 / 12))
    EI = section.E * I + section.E * t**3 / 12 * np.sum(width * np.cos(mid) ** 2)
    stress = 1000.0 / I * x[tip] * t  # axial force per unit length of wall, N/m
    F = np.zeros(6 * len(x))
    for k in range(n_circ):
        a, b = tip[k], tip[(k + 1) % n_circ]
        F[6 * a + along] += width * (2 * stress[k] + stress[(k + 1) % n_circ]) / 6
        F[6 * b + along] += width * (stress[k] + 2 * stress[(k + 1) % n_circ]) / 6
    moment = F[6 * tip + along] @ x[tip]
    np.testing.assert_allclose(moment, 1000.0, rtol=1e-12)
    u = solve(assemble_shells(model)[0], dofs_of(root, COMPONENTS), F)
    turn, _ = np.polyfit(x[tip], u[6 * tip + along], 1)  # the tip section stays plane
    np.testing.assert_allclose(u[6 * tip + along], turn * x[tip], atol=1e-12 * abs(turn))
    np.testing.assert_allclose(turn, moment * L / EI, rtol=2e-5)


def test_shells_and_beams_share_nodes() -> None:
    # The strip of test_cantilever_strip (nu = 0, 8 quads) with a beam stiffener on each long
    # edge, on the shell's nodes, EI_beam = EI_strip. Beam and plate rotations agree: the tip
    # turns by exactly P L²/(2 EI_total), EI_total = 3 EI_strip. The plate's mid-point shear
    # ties the beams to it, so the deflection is short of P L^3/(3 EI_total) by at most the
    # strip's own 1/(4 n²).
    n, t, E = 8, 0.01, 2e11
    section = ShellSection(E=E, nu=0.0, thickness=t, density=7800.0)
    plate = rectangle_mesh([0, 0, 0], [1.0, 0, 0], [0, 0.1, 0], n, 1, section)
    EI = E * 0.1 * t**3 / 12
    stiffener = BeamSection(EA=1e8, EIy=EI, EIz=1e3, GJ=10.0, mass_per_length=0.5)
    edges = [[i, i + 1] for i in range(n)] + [[n + 1 + i, n + 2 + i] for i in range(n)]
    beams = BeamModel(
        plate.nodes,
        np.array(edges, dtype=np.int64),
        (stiffener,) * 2 * n,
        np.array([0.0, 1.0, 0.0]),
    )
    K_b, M_b = assemble(beams)
    K_s, M_s = assemble_shells(plate)
    K, M = K_b + K_s, M_b + M_s
    assert K.shape == M.shape == (6 * 2 * (n + 1),) * 2
    total = section.density * t * 0.1 + 2 * 0.5
    np.testing.assert_allclose(M[dofs_of(range(2 * n + 2), "uz")].sum(), total, rtol=1e-14)
    dense = K.toarray()
    assert np.abs(K @ rigid_modes(plate.nodes)).max() <= 1e-13 * np.abs(dense).max()
    assert np.linalg.matrix_rank(dense, tol=1e-10 * np.abs(dense).max()) == len(dense) - 6
    x = plate.nodes[:, 0]
    tip = np.flatnonzero(np.isclose(x, 1))
    F = np.zeros(len(dense))
    F[6 * tip + 2] = 0.5
    u = solve(K, dofs_of(np.flatnonzero(x == 0), COMPONENTS), F)
    np.testing.assert_allclose(u[6 * tip + 4], -1 / (2 * 3 * EI), rtol=1e-8)
    error = u[6 * tip + 2] / (1 / (3 * 3 * EI)) - 1
    assert np.all((-1 / (4 * n**2) < error) & (error < 0))


def test_assembly_into_a_larger_model() -> None:
    model = rectangle_mesh([0, 0, 0], [1, 0, 0], [0.2, 1, 0], 2, 3, ALUMINIUM)
    np.testing.assert_allclose(model.nodes[4], [0.5 + 0.2 / 3, 1 / 3, 0])  # j (n_a + 1) + i
    np.testing.assert_array_equal(model.quads[0], [0, 1, 4, 3])
    K, M = assemble_shells(model)
    K_big, M_big = assemble_shells(model, n_nodes=len(model.nodes) + 2)
    assert K_big.shape == M_big.shape == (6 * 14, 6 * 14)
    assert abs(K_big[: K.shape[0]][:, : K.shape[0]] - K).max() == 0
    assert K_big[K.shape[0] :].nnz == 0 and M_big[M.shape[0] :].nnz == 0
    assert M.nnz == 6 * 12  # lumped: diagonal
    np.testing.assert_allclose(M.diagonal()[0::6].sum(), ALUMINIUM.density * 0.004, rtol=1e-14)
    stiffer = model.with_sections([ALUMINIUM.scaled(stiffness=2.0)] * 6)
    assert abs(assemble_shells(stiffer)[0] - 2 * K).max() <= 1e-13 * abs(K).max()


def test_cylinder_mesh_geometry() -> None:
    model = cylinder_mesh(0.5, 1.2, 8, 3, ALUMINIUM, axis="x", z0=-0.2)
    assert model.nodes.shape == (32, 3) and model.quads.shape == (24, 4)
    np.testing.assert_allclose(
        model.nodes[9], [0.2, 0.5 * np.cos(np.pi / 4), 0.5 * np.sin(np.pi / 4)]
    )
    np.testing.assert_allclose(np.hypot(model.nodes[:, 1], model.nodes[:, 2]), 0.5)
    for quad in model.quads:
        Lambda, _ = shell_axes(model.nodes[quad])
        centre = model.nodes[quad].mean(axis=0)
        assert Lambda[2] @ [0, centre[1], centre[2]] > 0  # the normal points outward


@pytest.mark.parametrize(
    ("section", "xyz", "match"),
    [
        (ALUMINIUM, [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], "zero area"),
        (ALUMINIUM, [[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]], "zero area"),  # bow tie
        (ALUMINIUM, [[0, 0, 0], [2, 0, 0], [0.5, 0.5, 0], [0, 2, 0]], "not a convex quad"),
        (ALUMINIUM, [[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 1, 0]], "not a convex quad"),
        (ALUMINIUM, [[0, 0, 0], [1, 0, 0], [1, 1, 0]], r"shape \(3, 3\)"),
        (ALUMINIUM, [[0, 0, 0], [1, 0, 0], [1, np.nan, 0], [0, 1, 0]], "NaN"),
        (ShellSection(70e9, 0.3, 0.0, 2700.0), SKEW.tolist(), "thickness"),
        (ShellSection(-1.0, 0.3, 0.004, 2700.0), SKEW.tolist(), "E is"),
        (ShellSection(70e9, 0.3, 0.004, 0.0), SKEW.tolist(), "density"),
        (ShellSection(70e9, 0.5, 0.004, 2700.0), SKEW.tolist(), "nu"),
        (ShellSection(70e9, -1.0, 0.004, 2700.0), SKEW.tolist(), "nu"),
        (ShellSection(70e9, np.inf, 0.004, 2700.0), SKEW.tolist(), "nu"),
    ],
)
def test_bad_element_input_raises(section: ShellSection, xyz: list, match: str) -> None:
    if np.shape(xyz)[-1] == 2:
        xyz = np.column_stack([xyz, np.zeros(4)]).tolist()
    with pytest.raises(InputError, match=match):
        shell_element(section, xyz)


def test_bad_model_and_mesh_input_raises() -> None:
    model = rectangle_mesh([0, 0, 0], [1, 0, 0], [0, 1, 0], 2, 2, ALUMINIUM)
    with pytest.raises(InputError, match="n_nodes"):
        assemble_shells(model, n_nodes=8)
    bad = ShellModel(model.nodes, model.quads + 5, model.sections)
    with pytest.raises(InputError, match=r"model\.quads"):
        assemble_shells(bad)
    with pytest.raises(InputError, match=r"model\.sections"):
        assemble_shells(model.with_sections([ALUMINIUM]))
    folded = model.nodes.copy()
    folded[4] = [0.1, 0.1, 0]  # the centre node pulled in: quad 0 is a dart
    with pytest.raises(InputError, match="quad 0: xyz: is not a convex quad"):
        assemble_shells(ShellModel(folded, model.quads, model.sections))
    with pytest.raises(InputError, match="parallel"):
        rectangle_mesh([0, 0, 0], [1, 0, 0], [2, 0, 0], 2, 2, ALUMINIUM)
    with pytest.raises(InputError, match="n_b"):
        rectangle_mesh([0, 0, 0], [1, 0, 0], [0, 1, 0], 2, 0, ALUMINIUM)
    with pytest.raises(InputError, match="n_circ"):
        cylinder_mesh(1.0, 1.0, 2, 1, ALUMINIUM)
    with pytest.raises(InputError, match="radius"):
        cylinder_mesh(0.0, 1.0, 8, 1, ALUMINIUM)
    with pytest.raises(InputError, match="axis"):
        cylinder_mesh(1.0, 1.0, 8, 1, ALUMINIUM, axis="w")  # type: ignore[arg-type]
