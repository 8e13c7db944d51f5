"""Pairing the changed component's modes with the original's by MAC, with sign alignment.

A reanalysis puts the changed component's mode k into the original's slot k (see
:mod:`recla.reanalysis.solve`). When a design change reorders the modes (a stiffened bending plane
overtakes the other) slot k holds unrelated shapes. :func:`pair_modes` finds the one-to-one
assignment of maximum total MAC, with signs that make each pair correlate positively, and
:func:`paired` rewrites the changed component in that order::

    pairing = pair_modes(original, changed)
    result = reanalyze(package, paired(changed, pairing))

Canonical mode bases (:func:`recla.cms.craig_bampton.canonical_basis`) fix signs and degenerate
pairs while the modes keep their order; pairing is for changes that move them past each other.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from recla.checks import fault, require_finite, require_shape
from recla.cms.component import CraigBampton
from recla.errors import InputError
from recla.tolerances import MAC_THRESHOLD, ZERO_RTOL
from recla.values import Value


def modal_assurance(
    A: NDArray[np.float64],
    B: NDArray[np.float64],
    W: NDArray[np.float64] | None = None,
    *,
    names: tuple[str, str] = ("A", "B"),
) -> NDArray[np.float64]:
    """Modal assurance criterion between every column of ``A`` and every column of ``B``.

    Parameters
    ----------
    A, B : ndarray, shape (n_r, n_a) and (n_r, n_b)
        Shapes, one per column, on the same rows.
    W : ndarray, shape (n_r, n_r), optional
        Symmetric positive semidefinite weight (a mass matrix, say); identity if omitted.
    names : tuple of str
        How ``A`` and ``B`` are named in error messages.

    Returns
    -------
    ndarray, shape (n_a, n_b)
        ``MAC[k, l]`` in [0, 1]: 1 for parallel shapes (whatever their scale or sign), 0 for
        ``W``-orthogonal ones.

    Notes
    -----
    ``MAC_kl = (a_k^T W b_l)^2 / ((a_k^T W a_k) (b_l^T W b_l))``. A column whose ``W``-norm is
    below :data:`ZERO_RTOL` times the largest in its matrix (or that vanishes) is a mode the
    rows do not see: InputError, as are mismatched shapes and non-finite values.
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    require_shape(A, (None, None), names[0])
    require_shape(B, (A.shape[0], None), names[1])
    for name, X in zip(names, (A, B), strict=True):
        require_finite(X, name)
    WA, WB = A, B
    if W is not None:
        require_shape(W, (A.shape[0], A.shape[0]), "W")
        require_finite(W, "W")
        WA, WB = W @ A, W @ B
    cross = A.T @ WB
    norms = []
    for name, X, WX in zip(names, (A, B), (WA, WB), strict=True):
        norm2 = np.einsum("rk,rk->k", X, WX)
        top = float(np.max(norm2, initial=0.0))
        zero = norm2 <= ZERO_RTOL**2 * top
        if np.any(zero):
            k = int(np.argmax(zero))
            raise fault(name, f"shape {k + 1} has zero norm: no motion on the {X.shape[0]} rows")
        norms.append(norm2)
    return np.clip(cross**2 / np.outer(norms[0], norms[1]), 0.0, 1.0)


def mode_shapes(
    cb: CraigBampton, basis: str = "dtm", *, model: str = "component"
) -> NDArray[np.float64]:
    """Physical shapes of the fixed-interface modes of ``cb``, as seen by ``basis``.

    Parameters
    ----------
    cb : CraigBampton
    basis : str
        The name of a recovery matrix (``"dtm"``, ``"atm"``, ...), or ``"mass"``.
    model : str
        How the component is named in error messages.

    Returns
    -------
    ndarray, shape (n_r, n_i)
        One column per mode. For a recovery matrix ``R`` (n_r, n_c) these are its modal columns
        ``R[:, :n_i]``; for ``"mass"`` they are the columns of ``M_ib^T`` (n_b, n_i).

    Notes
    -----
    ``M_ib^T`` (each mode's participation in the boundary motions) needs no recovery matrix but
    is weak: it has ``n_b`` rows and tells modes apart only by how they load the interface (on
    a one-node interface every axial mode has the same direction, MAC 1 between them).
    """
    n_i = cb.n_modes
    if basis == "mass":
        return np.asarray(cb.M[n_i:, :n_i], dtype=float).copy()
    if basis not in cb.recovery:
        have = ", ".join(sorted(cb.recovery)) or "none"
        raise InputError(
            f"is missing: no recovery matrix {basis!r} to pair modes on (there are: {have});"
            " pair on 'mass' or supply it",
            model=model, dataset=f"/recovery/{basis}",
        )
    rec = cb.recovery[basis]
    if rec.matrix is None:
        raise InputError(
            f"combines accelerations and displacements (@on = {rec.on!r}): its columns are no "
            "mode shapes; pair on a displacement matrix (dtm) or 'mass'",
            model=model, dataset=f"/recovery/{basis}",
        )
    matrix = rec.matrix
    return np.asarray(matrix[:, :n_i], dtype=float).copy()


@dataclass(frozen=True, eq=False, kw_only=True)
class Pairing(Value):
    """Which changed mode goes into each original slot, and with which sign.

    Attributes
    ----------
    order : ndarray of int64, shape (n_i,)
        The changed mode placed in slot k is ``order[k]``: a permutation of ``0..n_i-1``.
    sign : ndarray of float, shape (n_i,)
        +1 or -1: slot k receives ``sign[k]`` times changed mode ``order[k]``.
    mac : ndarray, shape (n_i,)
        MAC of each chosen pair, ``full_mac[k, order[k]]``.
    full_mac : ndarray, shape (n_i, n_i)
        MAC of every original mode (rows) against every changed mode (columns).
    threshold : float
        Pairs with a MAC below this are weak.
    """

    order: NDArray[np.int64]
    sign: NDArray[np.float64]
    mac: NDArray[np.float64]
    full_mac: NDArray[np.float64]
    threshold: float = MAC_THRESHOLD

    @property
    def n_modes(self) -> int:
        """n_i, the number of slots."""
        return int(np.size(self.order))

    @property
    def weak(self) -> NDArray[np.int64]:
        """Slots whose chosen pair has a MAC below ``threshold`` (ascending)."""
        return np.flatnonzero(self.mac < self.threshold).astype(np.int64)

    @property
    def reordered(self) -> NDArray[np.int64]:
        """Slots (ascending, 0-based) whose own changed mode no longer resembles the original
        mode (diagonal MAC below ``threshold``) and to which MAC pairing moves another mode:
        the signs that slot-by-slot reanalysis compares unrelated shapes."""
        diagonal = np.diag(self.full_mac)
        moved = (self.order != np.arange(self.n_modes)) & (diagonal < self.threshold)
        return np.flatnonzero(moved).astype(np.int64)

    @property
    def is_identity(self) -> bool:
        """True when every changed mode stays in its slot with its sign."""
        return bool(np.array_equal(self.order, np.arange(self.n_modes)) and np.all(self.sign > 0))


def pair_modes(
    original: CraigBampton,
    changed: CraigBampton,
    basis: str = "dtm",
    threshold: float = MAC_THRESHOLD,
) -> Pairing:
    """Pair the changed component's modes with the original's slots by MAC.

    Parameters
    ----------
    original, changed : CraigBampton
        Same number of modes; ``basis`` must give both the same rows.
    basis : str
        Recovery matrix name, or ``"mass"`` (see :func:`mode_shapes`).
    threshold : float
        MAC below which a pair is weak.

    Notes
    -----
    The assignment maximises the total MAC over all one-to-one pairings (the linear assignment
    problem, solved exactly by :func:`scipy.optimize.linear_sum_assignment`): a mode that best
    matches two slots goes where the total gains most. Each sign is that of ``a_k . b_order[k]``
    (+1 when it is zero), so the signed changed shape correlates positively with the original.
    """
    if changed.n_modes != original.n_modes:
        raise InputError(
            f"is {changed.n_modes} but the original component has {original.n_modes} modes:"
            " pairing is one-to-one",
            model="changed", dataset="/@n_modes",
        )
    if basis != "mass" and basis not in original.recovery and basis not in changed.recovery:
        have = ", ".join(sorted(set(original.recovery) | set(changed.recovery))) or "none"
        raise fault("pair_basis", f"is {basis!r}, but neither component has a recovery matrix "
                                  f"of that name (they have: {have})")
    A = mode_shapes(original, basis, model="original")
    B = mode_shapes(changed, basis, model="changed")
    if A.shape[0] != B.shape[0]:
        raise InputError(
            f"has {B.shape[0]} rows but the original's has {A.shape[0]}: the shapes must be"
            " seen on the same outputs",
            model="changed", dataset=f"/recovery/{basis}",
        )
    full_mac = modal_assurance(A, B, names=(f"original/{basis}", f"changed/{basis}"))
    _, order = linear_sum_assignment(full_mac, maximize=True)
    order = np.asarray(order, dtype=np.int64)
    dots = np.einsum("rk,rk->k", A, B[:, order])
    sign = np.where(dots < 0, -1.0, 1.0)
    slots = np.arange(order.size)
    return Pairing(
        order=order, sign=sign, mac=full_mac[slots, order], full_mac=full_mac,
        threshold=float(threshold),
    )


def _check_pairing(pairing: Pairing, n_modes: int) -> None:
    """Raise InputError unless ``pairing`` is a signed permutation of ``n_modes`` slots."""
    order = np.asarray(pairing.order)
    if order.shape != (n_modes,) or order.dtype.kind not in "iu":
        raise fault(
            "pairing/order",
            f"has shape {order.shape} and dtype {order.dtype}; expected ({n_modes},) integers",
        )
    if not np.array_equal(np.sort(order), np.arange(n_modes)):
        raise fault("pairing/order", f"is not a permutation of 0..{n_modes - 1}")
    sign = np.asarray(pairing.sign)
    if sign.shape != (n_modes,) or not np.all(np.abs(sign) == 1):
        raise fault("pairing/sign", f"must hold {n_modes} values, each +1 or -1")


def signed_permutation(pairing: Pairing, n_b: int) -> NDArray[np.float64]:
    """The matrix ``P`` (n_c, n_c) with ``p = P p'``: changed coordinates from paired ones.

    ``P[order[k], k] = sign[k]`` on the modal block and the identity on the ``n_b`` boundary
    coordinates. :func:`paired` applies it by indexing; this is its explicit form.
    """
    _check_pairing(pairing, pairing.n_modes)
    n_i = pairing.n_modes
    P = np.eye(n_i + n_b)
    P[:n_i, :n_i] = 0.0
    P[pairing.order, np.arange(n_i)] = pairing.sign
    return P


def paired(changed: CraigBampton, pairing: Pairing) -> CraigBampton:
    """The changed component with its modes in the original's slots, signs aligned.

    Parameters
    ----------
    changed : CraigBampton
    pairing : Pairing
        From ``pair_modes(original, changed)``.

    Returns
    -------
    CraigBampton
        A new model in coordinates ``p' = [q'; u_b]`` with ``q'_k = sign_k q_order[k]``.

    Notes
    -----
    With ``P`` the signed permutation of :func:`signed_permutation` (``p = P p'``)::

        M' = P^T M P,    K' = P^T K P,    zeta' = zeta[order],    R' = R P

    for every recovery matrix (both of an item on ``"ad"``). ``P`` is orthogonal, so
    ``M_qq' = I`` and ``K_qq'`` stays diagonal (``K_qq' = diag(k_i[order])``, no longer ascending)
    and the boundary block is untouched; the model passes
    :func:`recla.cms.craig_bampton.check_craig_bampton` whenever ``changed`` does.
    Indexing gives the products exactly, without forming ``P``.
    """
    n_i = changed.n_modes
    _check_pairing(pairing, n_i)
    index = np.concatenate([pairing.order, np.arange(n_i, changed.n_c)])
    s = np.concatenate([np.asarray(pairing.sign, dtype=float), np.ones(changed.n_b)])
    grid = np.ix_(index, index)
    scale = np.outer(s, s)
    recovery = {
        name: rec.mapped(lambda R: R[:, index] * s) for name, rec in changed.recovery.items()
    }
    return replace(
        changed,
        M=changed.M[grid] * scale,
        K=changed.K[grid] * scale,
        zeta=np.asarray(changed.zeta)[pairing.order].copy(),
        recovery=recovery,
    )


def pairing_table(
    pairing: Pairing, original_hz: NDArray[np.float64], changed_hz: NDArray[np.float64]
) -> list[dict[str, Any]]:
    """One plain row per slot, for reports and JSON.

    Parameters
    ----------
    pairing : Pairing
    original_hz, changed_hz : ndarray, shape (n_i,)
        Fixed-interface frequencies (Hz) of the two components, in their own mode order.

    Returns
    -------
    list of dict
        Keys ``slot``, ``original_hz``, ``changed_mode``, ``changed_hz``, ``mac``, ``sign``
        (+1 or -1) and ``weak``; Python scalars only.
    """
    n_i = pairing.n_modes
    require_shape(np.asarray(original_hz), (n_i,), "original_hz")
    require_shape(np.asarray(changed_hz), (n_i,), "changed_hz")
    weak = set(pairing.weak.tolist())
    return [
        {
            "slot": k,
            "original_hz": float(original_hz[k]),
            "changed_mode": int(pairing.order[k]),
            "changed_hz": float(changed_hz[pairing.order[k]]),
            "mac": float(pairing.mac[k]),
            "sign": int(pairing.sign[k]),
            "weak": k in weak,
        }
        for k in range(n_i)
    ]
