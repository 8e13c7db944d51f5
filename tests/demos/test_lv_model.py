"""The shell launch vehicle at scale: rotated band matrices, its size, mass and rigid modes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import rigid_modes

from recla.demos import lv_model as lv
from recla.errors import InputError
from recla.fe.shells import shell_element


def test_a_band_is_its_first_quad_rotated():
    n = 12
    angle = 2 * np.pi * np.arange(n) / n
    a = np.column_stack([1.8 * np.cos(angle), 1.8 * np.sin(angle), np.zeros(n)])
    b = np.column_stack([1.2 * np.cos(angle), 1.2 * np.sin(angle), np.full(n, 0.7)])
    K, M = lv.band_matrices(lv.AL, a, b)
    for k in range(n):
        quad = np.array([a[k], a[(k + 1) % n], b[(k + 1) % n], b[k]])
        K_k, M_k = shell_element(lv.AL, quad)
        np.testing.assert_allclose(K[k], K_k, rtol=0, atol=1e-12 * np.abs(K_k).max())
        np.testing.assert_allclose(M[k], M_k, rtol=0, atol=1e-12 * np.abs(M_k).max())


@pytest.fixture(scope="module")
def small():
    return lv.launch_vehicle(2000)


def test_size_follows_the_dof_count(small):
    assert abs(small.main.n_dofs - 2000) <= 100
    assert lv.n_dof(lv.mesh_size(100_000)) == pytest.approx(100_000, rel=0.02)
    with pytest.raises(InputError, match="DOF count"):
        lv.mesh_size(10)


def test_mass_is_the_sum_of_the_parts(small):
    """Shell walls (rho t A of every facet), frames, propellant, engines and fairing."""
    z, r, first = lv._stations(lv.mesh_size(2000))
    n = small.n_circ
    walls = 0.0
    bounds = [*first[1:], z.size - 1]
    for s, lo, hi in zip(lv.SECTIONS, first, bounds, strict=True):
        for j in range(lo, hi):
            # A facet is a trapezoid: parallel sides 2 r sin(pi/n), height its slant length.
            side_a, side_b = 2 * r[j] * np.sin(np.pi / n), 2 * r[j + 1] * np.sin(np.pi / n)
            apothem = np.cos(np.pi / n) * np.array([r[j], r[j + 1]])
            slant = np.hypot(z[j + 1] - z[j], apothem[1] - apothem[0])
            walls += n * s.wall.density * s.wall.thickness * (side_a + side_b) / 2 * slant
    frames = sum(lv.FRAME.mass_per_length * n * 2 * r[j] * np.sin(np.pi / n)
                 for j in lv._frames(z))
    expected = (walls + frames + sum(t[2] for t in lv.TANKS) + lv.ENGINE_MASS
                + lv.FAIRING_MASS)
    assert small.mass == pytest.approx(expected, rel=1e-10)


def test_rigid_motions_are_strain_free_but_torsion_is_held(small):
    main = small.main
    R = rigid_modes(small.nodes)
    keep = np.setdiff1d(np.arange(R.shape[0]), [6 * (len(small.nodes) - 1) + 5])
    R = R[keep]
    scale = abs(main.K).max() * np.abs(R).max()
    residual = np.abs(main.K @ R).max(axis=0) / scale
    assert np.all(residual[:5] < 1e-9)  # translations, rotations about x and y
    assert residual[5] > 1e-6  # rotation about z: the interface's rz is held
    from recla.dynamics.modal import normal_modes

    modes = normal_modes(main.M, main.K, n_modes=8)
    assert modes.n_rigid == 5


def test_demo_lv_refuses_a_bad_size(tmp_path, capsys):
    from recla.cli.main import main

    assert main(["demo", "lv", "--dof", "10", "-o", str(tmp_path / "lv")]) == 2
    assert "--dof: is 10, expected a DOF count from 1000 to 2000000" in capsys.readouterr().err
    assert not (tmp_path / "lv").exists()
