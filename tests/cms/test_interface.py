"""Interface forces from the CB model: closed forms, Newton's third law, and the checks."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import free_beam, rigid_modes

from recla.cla.package import run_cla
from recla.cms.component import BoundaryGeometry, CraigBampton, Recovery
from recla.cms.craig_bampton import craig_bampton
from recla.cms.interface import (
    GeometryWarning,
    boundary_force_recovery,
    fe_boundary_geometry,
    net_load_recovery,
    rigid_body_transform,
    with_interface_recovery,
    with_interface_refreshed,
)
from recla.cms.recovery import recover
from recla.demos import beam
from recla.dynamics.integrate import Response
from recla.errors import InputError


def _basic_geometry(nodes: np.ndarray, dofs: np.ndarray) -> BoundaryGeometry:
    """6 DOFs per node in the basic frame: DOF k is component k % 6 + 1 of node k // 6."""
    ids = np.column_stack([dofs // 6, dofs % 6 + 1])
    return BoundaryGeometry(ids=ids, xyz=nodes[dofs // 6],
                            frames=np.broadcast_to(np.eye(3), (dofs.size, 3, 3)).copy())


def _beam_cb(boundary_nodes: list[int], n_elements: int = 6):
    M, K = free_beam(n_elements)
    nodes = np.column_stack([np.zeros((2, n_elements + 1)).T, np.linspace(0, 1, n_elements + 1)])
    dofs = np.concatenate([np.arange(6 * k, 6 * k + 6) for k in boundary_nodes])
    return M, K, nodes, dofs, craig_bampton(M, K, dofs)


def test_a_rigid_mass_feels_m_times_a():
    m, J = 3.0, 0.2
    cb = CraigBampton(M=np.diag([m, m, m, J, J, J]), K=np.zeros((6, 6)), n_modes=0,
                      zeta=np.zeros(0))
    a = np.arange(1.0, 7.0)[:, None] * np.ones((1, 4))
    y = recover(with_interface_recovery(cb), Response(d=0 * a, v=0 * a, a=a))["ifl"]
    np.testing.assert_allclose(y, np.diag([m, m, m, J, J, J]) @ a, rtol=1e-15)


@pytest.mark.parametrize("boundary_nodes", [[6], [0, 6]])
def test_net_load_of_a_rigid_motion_is_the_rigid_body_mass_times_its_acceleration(
        boundary_nodes):
    """``R^T M_phys R`` about ``r_0`` from the FE model itself, against ifl_net on the CB."""
    M, K, nodes, dofs, cb = _beam_cb(boundary_nodes)
    geometry = _basic_geometry(nodes, dofs)
    r_0 = np.array([0.3, -0.2, 0.1])
    net = net_load_recovery(cb, geometry, r_0)
    R_b = rigid_body_transform(geometry, r_0)  # u_b of a unit rigid motion of r_0, q = 0
    p_rigid = np.vstack([np.zeros((cb.n_modes, 6)), R_b])
    shift = rigid_modes(nodes) @ _about(nodes.mean(axis=0), r_0)
    rigid_mass = shift.T @ M @ shift
    np.testing.assert_allclose(net.terms["a"] @ p_rigid, rigid_mass, atol=1e-12 * M.max())
    assert abs(rigid_mass[0, 0] - 2.0) < 1e-12  # 2 kg/m over 1 m
    # a rigid motion strains nothing: no force from the displacement term
    np.testing.assert_allclose(net.terms["d"] @ p_rigid, 0, atol=1e-9 * K.max())


def _about(centroid: np.ndarray, r_0: np.ndarray) -> np.ndarray:
    """Rigid modes about the centroid -> unit motions of ``r_0`` (6, 6)."""
    S = np.eye(6)
    d = r_0 - centroid  # u_centroid = u_0 - theta x d = u_0 + [d]x theta
    S[:3, 3:] = np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]])
    return S


def test_sum_of_boundary_forces_is_total_mass_times_rigid_acceleration():
    _, _, nodes, dofs, cb = _beam_cb([0, 6])
    ifl = boundary_force_recovery(cb)
    geometry = _basic_geometry(nodes, dofs)
    R_b = rigid_body_transform(geometry, nodes.mean(axis=0))
    a_x = 9.81
    p = np.concatenate([np.zeros(cb.n_modes), R_b[:, 0] * a_x])
    f = ifl.terms["a"] @ p
    translations = geometry.ids[:, 1] <= 3
    force = f[translations].reshape(-1, 3).sum(axis=0)
    np.testing.assert_allclose(force, [2.0 * a_x, 0, 0], atol=1e-12)


def test_static_boundary_force_is_k_bb_u_b():
    _, _, _, _, cb = _beam_cb([0, 6])
    rng = np.random.default_rng(3)
    d = rng.standard_normal((cb.n_c, 2))
    y = recover(with_interface_recovery(cb), Response(d=d, v=0 * d, a=0 * d))["ifl"]
    np.testing.assert_allclose(y, cb.K[cb.n_modes:, cb.n_modes:] @ d[cb.n_modes:], rtol=1e-14)


def test_interface_force_is_minus_the_force_on_the_launch_vehicle():
    """Newton's third law in the full CLA of the beam demo: the launch vehicle's own equations
    at the interface, ``(M_B x'' + K_B x)[boundary]``, give the force the spacecraft applies to
    it, which is minus the spacecraft's ``ifl``."""
    fe = beam.component_fe()
    cb = with_interface_recovery(craig_bampton(fe.M, fe.K, fe.boundary), fe_boundary_geometry(fe))
    main = beam.main_structure(dt=1e-3)
    main = main.with_(outputs=np.arange(25))
    response = run_cla(main, cb).responses["lateral"]
    M_B, K_B = beam.beam_matrices()
    on_lv = (M_B @ response.outputs.a + K_B @ response.outputs.d)[main.boundary]
    ifl = response.recovered["ifl"]
    scale = np.abs(ifl).max()
    assert scale > 1e-3
    np.testing.assert_allclose(ifl, -on_lv, atol=1e-8 * scale)
    # one interface node: the net load about it is the boundary force itself (no Mz DOF)
    net = response.recovered["ifl_net"]
    np.testing.assert_allclose(net[:5], ifl, atol=1e-12 * scale)
    np.testing.assert_allclose(net[5], 0, atol=1e-12 * scale)


def test_geometry_that_is_not_rigid_warns():
    _, _, nodes, dofs, cb = _beam_cb([0, 6])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        net_load_recovery(cb, _basic_geometry(nodes, dofs))
    with pytest.warns(GeometryWarning, match="does not move the interface rigidly"):
        net_load_recovery(cb, _basic_geometry(2 * nodes, dofs))


def test_recovery_on_ad_checks_its_matrices():
    A = np.ones((2, 3))
    with pytest.raises(InputError, match=r"matrix_d.*missing"):
        Recovery(on="ad", matrix_a=A)
    with pytest.raises(InputError, match="shape"):
        Recovery(on="ad", matrix_a=A, matrix_d=np.ones((2, 4)))
    with pytest.raises(InputError, match="expected matrix_a and matrix_d"):
        Recovery(on="ad", matrix=A, matrix_a=A, matrix_d=A)
    with pytest.raises(InputError, match="expected 'ad'"):
        Recovery(on="a", matrix=A, matrix_d=A)
    with pytest.raises(InputError, match="combines accelerations"):
        Recovery(on="ad", matrix_a=A, matrix_d=A).single("ifl")
    with pytest.raises(InputError, match="matrix_a"):
        CraigBampton(M=np.eye(2), K=np.eye(2), n_modes=0, zeta=np.zeros(0),
                     recovery={"ifl": Recovery(on="ad", matrix_a=A, matrix_d=A)})


@pytest.mark.parametrize("change", ["stiffer", "heavier", "interface_mass"])
def test_a_changed_component_has_the_interface_forces_of_its_own_matrices(change):
    """After a change of M or K, ``ifl`` and ``ifl_net`` (about an off-centre point) equal
    those built afresh from the changed matrices and the geometry."""
    from recla.studies import changes

    _, _, nodes, dofs, cb = _beam_cb([0, 6])
    geometry = _basic_geometry(nodes, dofs)
    r_0 = np.array([0.3, -0.2, 0.1])
    cb = with_interface_recovery(cb, geometry, reference=r_0)
    changed = {
        "stiffer": lambda: changes.stiffer(cb, 1.3),
        "heavier": lambda: changes.heavier(cb, 1.2),
        "interface_mass": lambda: changes.interface_mass(cb, np.array([[0, 1, 2], [6, 7, 8]]),
                                                         0.5),
    }[change]()
    fresh = with_interface_recovery(changed, geometry, reference=r_0)
    for name in ("ifl", "ifl_net"):
        for q, R in fresh.recovery[name].terms.items():
            # R^T K_bb is rounding noise of K_bb's scale (rigid motions do not strain)
            scale = np.abs(fresh.recovery["ifl"].terms[q]).max() * max(1.0, np.abs(r_0).max())
            np.testing.assert_allclose(changed.recovery[name].terms[q], R, rtol=1e-9,
                                       atol=1e-12 * scale)
    assert with_interface_refreshed(cb.with_(recovery={})).recovery == {}
