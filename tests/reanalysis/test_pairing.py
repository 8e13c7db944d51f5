"""Mode pairing by MAC: the criterion itself, exact recovery of a hand-made signed permutation,
invariants of the paired model, and a design change that swaps the X and Y bending modes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from recla.cms.component import CraigBampton, check_craig_bampton
from recla.cms.craig_bampton import craig_bampton
from recla.cms.interface import with_interface_recovery
from recla.demos import beam
from recla.errors import InputError
from recla.fe.assembly import assemble, dofs_of, line_mesh, remove_dofs
from recla.fe.elements import BeamSection
from recla.reanalysis.pairing import (
    Pairing,
    modal_assurance,
    mode_shapes,
    pair_modes,
    paired,
    pairing_table,
    signed_permutation,
)

N_POINTS = beam.N_ELEMENTS + 1
DOFS = len(beam.DOF_NAMES)  # ux, uy, uz, rx, ry at each point (torsion removed)
BOUNDARY = np.arange((N_POINTS - 1) * DOFS, N_POINTS * DOFS)  # point 5, the root
TRANSLATIONS = np.array([DOFS * p + c for p in range(N_POINTS - 1) for c in range(3)])
"""ux, uy, uz of points 1-4: the DTM rows the pairing sees (point-major)."""


def bending_beam(EIy: list[float], EIz: list[float], zeta: float = 0.02) -> CraigBampton:
    """Beam A of the demo (lumped mass) with per-element bending stiffness, all 12 modes.

    The beam runs along z with local y = global x, so ``EIz`` bends it in X and ``EIy`` in Y.
    """
    m = beam.TOTAL_MASS / beam.LENGTH
    base = BeamSection(EA=beam.EA, EIy=beam.EI, EIz=beam.EI, GJ=1.0, mass_per_length=m)
    model = line_mesh([0, 0, 0], [0, 0, beam.LENGTH], beam.N_ELEMENTS, base)
    model = model.with_sections(
        dataclasses.replace(base, EIy=y * beam.EI, EIz=z * beam.EI)
        for y, z in zip(EIy, EIz, strict=True)
    )
    K, M = assemble(model)
    K, M, _ = remove_dofs(K, M, dofs_of(range(N_POINTS), "rz"))
    labels = tuple(f"point {1 + k // 3} {'xyz'[k % 3]}" for k in range(TRANSLATIONS.size))
    return craig_bampton(
        M.toarray(), K.toarray(), BOUNDARY, zeta=zeta, outputs=TRANSLATIONS, output_labels=labels
    )


def direction(cb: CraigBampton) -> list[str]:
    """'x', 'y' or 'z': the translation carrying most of each mode's DTM shape."""
    shapes = mode_shapes(cb)
    energy = np.stack([np.sum(shapes[c::3] ** 2, axis=0) for c in range(3)])
    return ["xyz"[c] for c in np.argmax(energy, axis=0)]


@pytest.fixture(scope="module")
def component() -> CraigBampton:
    """X and Y bending 1.5 : 1 in stiffness, so no degenerate pairs; damping differs per mode."""
    cb = bending_beam([1.0] * 4, [1.5] * 4)
    return dataclasses.replace(cb, zeta=np.linspace(0.01, 0.05, cb.n_modes))


def shuffled(cb: CraigBampton, source: np.ndarray, flip: np.ndarray) -> CraigBampton:
    """By hand: mode j of the result is ``flip[j]`` times mode ``source[j]`` of ``cb``."""
    index = np.concatenate([source, np.arange(cb.n_modes, cb.n_c)])
    s = np.concatenate([flip, np.ones(cb.n_b)])
    recovery = {
        name: dataclasses.replace(rec, matrix=rec.matrix[:, index] * s)
        for name, rec in cb.recovery.items()
    }
    return CraigBampton(
        M=cb.M[np.ix_(index, index)] * np.outer(s, s),
        K=cb.K[np.ix_(index, index)] * np.outer(s, s),
        n_modes=cb.n_modes,
        zeta=cb.zeta[source],
        recovery=recovery,
    )


# -- the criterion ---------------------------------------------------------------------------


def test_mac_of_identical_scaled_and_negated_shapes_is_one():
    a = np.array([1.0, -2.0, 0.5, 3.0])
    A = np.column_stack([a, a, a])
    B = np.column_stack([a, -3.7 * a, 1e-6 * a])
    np.testing.assert_allclose(modal_assurance(A, B), np.ones((3, 3)), rtol=1e-14)


def test_mac_of_orthogonal_shapes_is_zero_and_partial_overlap_is_cos_squared():
    A = np.eye(3)
    np.testing.assert_allclose(modal_assurance(A, A), np.eye(3), atol=0)
    b = np.array([[1.0], [1.0], [0.0]])
    np.testing.assert_allclose(modal_assurance(A, b)[:, 0], [0.5, 0.5, 0.0], rtol=1e-14)


def test_weighted_mac_uses_the_weight_inner_product():
    """Shapes orthogonal in the identity are not in W, and vice versa."""
    W = np.array([[2.0, 1.0], [1.0, 2.0]])
    A = np.array([[1.0], [0.0]])
    B = np.array([[0.0], [1.0]])
    assert modal_assurance(A, B)[0, 0] == 0.0
    assert modal_assurance(A, B, W)[0, 0] == pytest.approx(1.0 / 4.0, rel=1e-14)
    C = np.array([[1.0], [-2.0]])  # W-orthogonal to A: A^T W C = 2 - 2 = 0
    assert modal_assurance(A, C, W)[0, 0] == pytest.approx(0.0, abs=1e-15)


def test_zero_shape_is_an_input_error_naming_the_matrix_and_column():
    A = np.array([[1.0, 0.0], [2.0, 0.0]])
    with pytest.raises(InputError, match=r"changed/dtm: shape 2 has zero norm"):
        modal_assurance(np.eye(2), A, names=("original/dtm", "changed/dtm"))
    with pytest.raises(InputError, match="shape"):
        modal_assurance(np.eye(2), np.ones((3, 1)))


# -- mode shapes -----------------------------------------------------------------------------


def test_mode_shapes_are_recovery_columns_or_mass_coupling(component):
    n_i = component.n_modes
    dtm = mode_shapes(component)
    np.testing.assert_array_equal(dtm, component.recovery["dtm"].matrix[:, :n_i])
    assert dtm.shape == (TRANSLATIONS.size, n_i)
    mass = mode_shapes(component, "mass")
    np.testing.assert_array_equal(mass, component.M[:n_i, n_i:].T)
    assert mass.shape == (component.n_b, n_i)


def test_missing_recovery_names_the_component_and_basis(component):
    bare = dataclasses.replace(component, recovery={})
    with pytest.raises(InputError, match=r"changed /recovery/ltm: is missing.*'ltm'"):
        mode_shapes(component, "ltm", model="changed")
    with pytest.raises(InputError, match=r"original /recovery/dtm"):
        pair_modes(bare, component)


# -- exact recovery of a hand-made permutation -----------------------------------------------

SOURCE = np.array([3, 0, 1, 2, 7, 4, 5, 6, 11, 10, 9, 8])
FLIP = np.array([1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, 1.0, -1.0, 1.0, -1.0])


def test_a_signed_permutation_is_paired_back_exactly(component):
    changed = shuffled(component, SOURCE, FLIP)
    pairing = pair_modes(component, changed)
    inverse = np.argsort(SOURCE)
    np.testing.assert_array_equal(pairing.order, inverse)
    np.testing.assert_array_equal(pairing.sign, FLIP[inverse])
    np.testing.assert_allclose(pairing.mac, 1.0, rtol=1e-12)
    assert pairing.order.dtype == np.int64
    assert pairing.full_mac.shape == (12, 12)
    assert pairing.weak.size == 0 and not pairing.is_identity
    # Off the chosen pairs the MAC is small: the assignment was not a near tie.
    off = pairing.full_mac.copy()
    off[np.arange(12), pairing.order] = 0.0
    assert off.max() < 0.9


def test_paired_restores_the_original_model(component):
    changed = shuffled(component, SOURCE, FLIP)
    restored = paired(changed, pair_modes(component, changed))
    assert restored is not changed and restored.n_modes == component.n_modes
    np.testing.assert_allclose(restored.M, component.M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(restored.K, component.K, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(restored.zeta, component.zeta)
    for name, rec in component.recovery.items():
        np.testing.assert_allclose(restored.recovery[name].matrix, rec.matrix, rtol=0, atol=1e-12)
        assert restored.recovery[name].on == rec.on
        assert restored.recovery[name].labels == rec.labels
    np.testing.assert_allclose(restored.frequency_hz, component.frequency_hz, rtol=1e-12)
    # The input is untouched.
    np.testing.assert_array_equal(changed.zeta, component.zeta[SOURCE])


def test_paired_model_is_P_transpose_M_P_and_passes_the_checks(component):
    """Reordered modes (K_qq no longer ascending) still make a valid CB model."""
    rng = np.random.default_rng(7)
    order = rng.permutation(component.n_modes).astype(np.int64)
    sign = rng.choice([-1.0, 1.0], component.n_modes)
    pairing = Pairing(order=order, sign=sign, mac=np.ones(12), full_mac=np.eye(12))
    component = with_interface_recovery(component)
    out = paired(component, pairing)
    P = signed_permutation(pairing, component.n_b)
    np.testing.assert_allclose(P.T @ P, np.eye(component.n_c), atol=0)
    np.testing.assert_allclose(out.M, P.T @ component.M @ P, rtol=0, atol=1e-14)
    np.testing.assert_allclose(out.K, P.T @ component.K @ P, rtol=1e-14, atol=0)
    R = component.recovery["atm"].matrix
    np.testing.assert_allclose(out.recovery["atm"].matrix, R @ P, rtol=0, atol=1e-14)
    for q, R_q in component.recovery["ifl"].terms.items():  # both matrices of an "ad" item
        np.testing.assert_allclose(out.recovery["ifl"].terms[q], R_q @ P, rtol=0,
                                   atol=1e-14 * np.abs(R_q).max())
    assert np.any(np.diff(out.k_i) < 0)
    check_craig_bampton(out, "paired")
    np.testing.assert_allclose(out.frequency_hz, component.frequency_hz[order], rtol=1e-14)


def test_identity_pairing_of_a_component_with_itself(component):
    pairing = pair_modes(component, component)
    assert pairing.is_identity and pairing.weak.size == 0
    np.testing.assert_array_equal(paired(component, pairing).M, component.M)


def test_bad_pairings_and_unequal_mode_counts_are_input_errors(component):
    fewer = craig_bampton(*bending_beam_fe(), BOUNDARY, n_modes=6, outputs=TRANSLATIONS)
    with pytest.raises(InputError, match=r"changed /@n_modes: is 6 .* 12 modes"):
        pair_modes(component, fewer)
    repeated = Pairing(order=np.zeros(12, dtype=np.int64), sign=np.ones(12), mac=np.ones(12),
                       full_mac=np.eye(12))
    with pytest.raises(InputError, match="not a permutation"):
        paired(component, repeated)
    half = Pairing(order=np.arange(12), sign=np.full(12, 0.5), mac=np.ones(12),
                   full_mac=np.eye(12))
    with pytest.raises(InputError, match="pairing/sign"):
        paired(component, half)


def bending_beam_fe():
    """(M, K) dense of the :func:`component` beam (for a truncated reduction)."""
    m = beam.TOTAL_MASS / beam.LENGTH
    section = BeamSection(EA=beam.EA, EIy=beam.EI, EIz=1.5 * beam.EI, GJ=1.0, mass_per_length=m)
    K, M = assemble(line_mesh([0, 0, 0], [0, 0, beam.LENGTH], beam.N_ELEMENTS, section))
    K, M, _ = remove_dofs(K, M, dofs_of(range(N_POINTS), "rz"))
    return M.toarray(), K.toarray()


def test_weak_flags_slots_below_threshold():
    mac = np.array([0.99, 0.5, 0.81, 0.79])
    pairing = Pairing(order=np.arange(4), sign=np.ones(4), mac=mac, full_mac=np.diag(mac),
                      threshold=0.8)
    np.testing.assert_array_equal(pairing.weak, [1, 3])
    assert pairing.is_identity
    assert not dataclasses.replace(pairing, sign=np.array([1.0, -1, 1, 1])).is_identity


# -- physics: a design change that swaps X and Y bending -------------------------------------


@pytest.fixture(scope="module")
def swap() -> tuple[CraigBampton, CraigBampton]:
    """Before: X bending stiffer than Y, so each Y mode comes first. After: Y stiffened and X
    softened, by different factors along the beam (so the shapes change too), X comes first."""
    original = bending_beam(EIy=[1.0] * 4, EIz=[1.5] * 4)
    changed = bending_beam(EIy=[2.6, 2.3, 2.0, 1.8], EIz=[0.7, 0.8, 0.9, 1.0])
    return original, changed


def test_the_change_swaps_the_bending_order(swap):
    original, changed = swap
    assert direction(original)[:8] == ["y", "x"] * 4
    assert direction(changed)[:8] == ["x", "y"] * 4
    assert direction(original)[8:] == direction(changed)[8:] == ["z"] * 4


def test_pairing_by_dtm_maps_x_bending_to_x_bending(swap):
    original, changed = swap
    pairing = pair_modes(original, changed, threshold=0.995)
    before, after = direction(original), direction(changed)
    assert [after[j] for j in pairing.order] == before
    np.testing.assert_array_equal(pairing.order[:8], [1, 0, 3, 2, 5, 4, 7, 6])
    assert pairing.mac.min() > 0.9
    # Slot-by-slot the bending slots hold X against Y: MAC 0.
    assert np.diag(pairing.full_mac)[:8].max() < 1e-20
    # Non-uniform change: the higher bending shapes change most and are flagged at 0.995.
    np.testing.assert_array_equal(pairing.weak, [4, 5, 6, 7])
    assert pair_modes(original, changed).weak.size == 0  # default threshold 0.8
    # Aligned signs: each paired changed shape correlates positively with the original.
    out = paired(changed, pairing)
    check_craig_bampton(out, "paired")
    dots = np.einsum("rk,rk->k", mode_shapes(original), mode_shapes(out))
    assert np.all(dots > 0)
    assert direction(out) == before


def test_mass_basis_cannot_tell_the_axial_modes_apart(swap):
    """``M_ib^T`` of a one-node interface: every axial mode loads only uz, so MAC = 1 between
    all of them and their assignment is arbitrary; bending is still paired right."""
    original, changed = swap
    pairing = pair_modes(original, changed, basis="mass")
    np.testing.assert_allclose(pairing.full_mac[8:, 8:], 1.0, rtol=1e-10)
    np.testing.assert_array_equal(pairing.order[:8], [1, 0, 3, 2, 5, 4, 7, 6])


def test_pairing_table_rows(swap):
    original, changed = swap
    pairing = pair_modes(original, changed, threshold=0.995)
    rows = pairing_table(pairing, original.frequency_hz, changed.frequency_hz)
    assert len(rows) == 12
    first = rows[0]
    assert set(first) == {
        "slot",
        "original_hz",
        "changed_mode",
        "changed_hz",
        "mac",
        "sign",
        "weak",
    }
    assert first["slot"] == 0 and first["changed_mode"] == 1
    assert first["changed_hz"] == pytest.approx(changed.frequency_hz[1])
    assert first["original_hz"] == pytest.approx(original.frequency_hz[0])
    assert [row["weak"] for row in rows] == [k in set(pairing.weak) for k in range(12)]
    assert all(type(row["mac"]) is float and row["sign"] in (1, -1) for row in rows)
    with pytest.raises(InputError, match="changed_hz"):
        pairing_table(pairing, original.frequency_hz, changed.frequency_hz[:5])
