"""The 12-DOF beam element against beam theory: one element, no assembly."""

from __future__ import annotations

import numpy as np
import pytest

from recla.errors import InputError
from recla.fe.elements import (
    BeamSection,
    MassKind,
    beam_element,
    direction_cosines,
    local_mass,
    local_stiffness,
)

SECTION = BeamSection(
    EA=7.0e6, EIy=300.0, EIz=120.0, GJ=80.0, mass_per_length=2.5, polar_inertia_per_length=0.04
)


def rigid_modes(p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
    """(12, 6): unit translations along x, y, z, then unit small rotations about the origin."""
    R = np.zeros((12, 6))
    for node, p in enumerate((p1, p2)):
        for k in range(3):
            e = np.eye(3)[k]
            R[6 * node : 6 * node + 3, k] = e
            R[6 * node : 6 * node + 3, 3 + k] = np.cross(e, p)
            R[6 * node + 3 : 6 * node + 6, 3 + k] = e
    return R


def tip_response(K: np.ndarray, load: np.ndarray) -> np.ndarray:
    """Node 2's six displacements of a one-element cantilever clamped at node 1."""
    return np.linalg.solve(K[6:, 6:], load)


def test_direction_cosines_convention() -> None:
    # Beam along global z with up = global x: local y = x_g, local z = x_l cross up = y_g.
    Lambda = direction_cosines([1, 1, 1], [1, 1, 3], [5, 0, 0.7])
    np.testing.assert_allclose(Lambda, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)


def test_direction_cosines_inclined_is_a_rotation() -> None:
    p1, p2, up = np.array([0.2, -1, 3]), np.array([1.2, 1, 5]), np.array([0.3, -2.0, 1.0])
    Lambda = direction_cosines(p1, p2, up)
    np.testing.assert_allclose(Lambda @ Lambda.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(Lambda) == pytest.approx(1.0)
    np.testing.assert_allclose(Lambda[0], (p2 - p1) / 3.0, atol=1e-15)
    # local y is the part of up perpendicular to the axis, on the side of up
    y = up - (up @ Lambda[0]) * Lambda[0]
    np.testing.assert_allclose(Lambda[1], y / np.linalg.norm(y), atol=1e-14)


@pytest.mark.parametrize(
    ("p1", "p2", "up", "where"),
    [
        ([1, 2, 3], [1, 2, 3], [1, 0, 0], "p1, p2"),
        ([0, 0, 0], [0, 0, 0], [1, 0, 0], "p1, p2"),
        ([0, 0, 0], [1, 2, 2], [-2, -4, -4], "up"),
        ([0, 0, 0], [1, 0, 0], [0, 0, 0], "up"),
    ],
)
def test_direction_cosines_rejects_degenerate_input(
    p1: list[float], p2: list[float], up: list[float], where: str
) -> None:
    with pytest.raises(InputError) as info:
        direction_cosines(p1, p2, up)
    assert info.value.where == where


def test_bad_length_kind_and_section_raise() -> None:
    with pytest.raises(InputError):
        local_stiffness(SECTION, 0.0)
    with pytest.raises(InputError):
        local_mass(SECTION, 1.0, "diagonal")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="EIy"):
        beam_element(
            BeamSection(1.0, -1.0, 1.0, 1.0, 1.0), [0, 0, 0], [1, 0, 0], [0, 1, 0], "lumped"
        )


def test_scaled_section() -> None:
    p1, p2, up = [0, 0, 0], [0.3, 0.4, 1.2], [1, 0, 0]
    K, M = beam_element(SECTION, p1, p2, up, "consistent")
    K2, M2 = beam_element(SECTION.scaled(stiffness=2.0), p1, p2, up, "consistent")
    K3, M3 = beam_element(SECTION.scaled(mass=3.0), p1, p2, up, "consistent")
    np.testing.assert_allclose(K2, 2 * K, rtol=1e-14, atol=0)
    np.testing.assert_allclose(M2, M, rtol=1e-14, atol=0)
    np.testing.assert_allclose(K3, K, rtol=1e-14, atol=0)
    np.testing.assert_allclose(M3, 3 * M, rtol=1e-14, atol=0)


def test_one_element_cantilever_is_exact_in_local_axes() -> None:
    # Euler-Bernoulli: w = P L^3/(3 EI), w' = P L^2/(2 EI); Hermite cubics are exact.
    L, P = 1.7, 45.0
    K = local_stiffness(SECTION, L)
    u = tip_response(K, np.array([0, P, 0, 0, 0, 0.0]))  # load along local y: EIz
    np.testing.assert_allclose(
        u[[1, 5]], [P * L**3 / (3 * SECTION.EIz), P * L**2 / (2 * SECTION.EIz)], rtol=1e-12
    )
    u = tip_response(K, np.array([0, 0, P, 0, 0, 0.0]))  # load along local z: EIy, θy = -w'
    np.testing.assert_allclose(
        u[[2, 4]], [P * L**3 / (3 * SECTION.EIy), -P * L**2 / (2 * SECTION.EIy)], rtol=1e-12
    )
    u = tip_response(K, np.array([P, 0, 0, P, 0, 0.0]))  # axial force and twisting moment
    np.testing.assert_allclose(u[[0, 3]], [P * L / SECTION.EA, P * L / SECTION.GJ], rtol=1e-12)
    np.testing.assert_allclose(u[[1, 2, 4, 5]], 0.0, atol=1e-15)


def test_rigid_motion_is_strain_free_on_an_inclined_element() -> None:
    p1, p2 = np.array([0.5, -0.2, 1.0]), np.array([1.1, 1.0, 2.2])
    K, M = beam_element(SECTION, p1, p2, [0.0, 0.0, 1.0], "consistent")
    R = rigid_modes(p1, p2)
    assert np.abs(K @ R).max() <= 1e-12 * np.abs(K).max() * np.abs(R).max()
    assert np.linalg.matrix_rank(K, tol=1e-10 * np.abs(K).max()) == 6
    L = float(np.linalg.norm(p2 - p1))
    translations = R[:, :3].T @ M @ R[:, :3]  # the mass matrix of a rigid translation
    np.testing.assert_allclose(translations, SECTION.mass_per_length * L * np.eye(3), atol=1e-14)


def test_inclined_cantilever_deflects_along_the_load() -> None:
    # Round section (EIy = EIz): any load perpendicular to the axis d gives P L^3/(3 EI) along
    # the load and a tip rotation P L^2/(2 EI) about d × n.
    section = BeamSection(EA=5.0e5, EIy=250.0, EIz=250.0, GJ=90.0, mass_per_length=1.0)
    d, n = np.array([1.0, 2.0, 2.0]) / 3, np.array([2.0, 1.0, -2.0]) / 3
    L, P = 0.9, 12.0
    K, _ = beam_element(section, [0, 0, 0], L * d, [1, 0, 0], "lumped")
    u = tip_response(K, np.concatenate([P * n, [0, 0, 0]]))
    np.testing.assert_allclose(u[:3], P * L**3 / (3 * section.EIz) * n, rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(
        u[3:], P * L**2 / (2 * section.EIz) * np.cross(d, n), rtol=1e-11, atol=1e-15
    )
    u = tip_response(K, np.concatenate([P * d, P * d]))  # axial force and moment about d
    np.testing.assert_allclose(u[:3], P * L / section.EA * d, rtol=1e-11)
    np.testing.assert_allclose(u[3:], P * L / section.GJ * d, rtol=1e-11)


def test_consistent_mass_has_the_rigid_body_inertia() -> None:
    # Rigid motions are in the span of the shape functions, so u^T M u is exact:
    # translation m L, spin about the axis ρJ L, rotation about a transverse axis through
    # node 1 m L^3/3 (Euler-Bernoulli: no rotary inertia of the section).
    L, m, rhoJ = 1.3, SECTION.mass_per_length, SECTION.polar_inertia_per_length
    M = local_mass(SECTION, L, "consistent")
    R = rigid_modes(np.zeros(3), np.array([L, 0, 0]))
    np.testing.assert_allclose(
        np.diag(R.T @ M @ R), [m * L] * 3 + [rhoJ * L] + [m * L**3 / 3] * 2, rtol=1e-13
    )
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_lumped_mass_is_the_papers_model() -> None:
    L, m = 0.1125, 29.3
    _, M = beam_element(
        SECTION.scaled(mass=m / SECTION.mass_per_length),
        [0, 0, 0],
        [0.0, 0.6 * L, 0.8 * L],
        [1, 0, 0],
        "lumped",
    )
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0
    np.testing.assert_allclose(np.diag(M), np.tile([m * L / 2] * 3 + [0] * 3, 2), rtol=1e-14)


@pytest.mark.parametrize("kind", ["lumped", "consistent"])
def test_local_matrices_are_symmetric_semidefinite(kind: MassKind) -> None:
    K = local_stiffness(SECTION, 0.8)
    M = local_mass(SECTION, 0.8, kind)
    for A in (K, M):
        assert np.array_equal(A, A.T)
        assert np.linalg.eigvalsh(A).min() >= -1e-12 * np.abs(A).max()
