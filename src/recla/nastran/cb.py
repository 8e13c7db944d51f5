"""A Craig-Bampton set from Nastran (EXTSEOUT's ``.op4``, ``.asm`` and ``.pch``), in recla's order.

Nastran writes a CB superelement in the order of its a-set, ``[b; q]`` (boundary DOFs, then
the modal scalar points); recla's contract is ``[q; b]``. With ``perm = [q; b]`` (positions in
Nastran's order)::

    M = mxx[perm][:, perm],  K = kxx[perm][:, perm],  R = mug1[:, perm]  (every recovery matrix)

The ``.asm`` (read by ``pyyeti.nastran.asm2uset``, which reads the EXTRN card of the ``.pch``
beside it) says which a-set DOFs are the b-set, with their grids, locations and output frames.
The ``.pch`` DTI cards label the recovery rows: ``TUG1`` the rows of ``mug1`` (grid
displacements in each grid's output frame, ``[grid, component]``), ``TEF1`` those of ``mef1``
(element forces, ``[type, element, item]``).

``mug1`` maps the CB coordinates to the grid displacements, ``u_g = T p``, a time-invariant
linear map: so ``u_g'' = T p''`` and ``mug1`` is both the displacement (``dtm``, on ``d``) and
the acceleration (``atm``, on ``a``) recovery. ``mef1`` is the element-force recovery
(``ltm``, on ``d``).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault
from recla.cms.component import BoundaryGeometry, CraigBampton, Recovery, check_craig_bampton
from recla.cms.interface import with_interface_recovery
from recla.errors import InputError, within
from recla.nastran.lazy import pyyeti
from recla.tolerances import CB_RTOL, MASS_NORMAL_RTOL

COMPONENT_NAMES = ("T1", "T2", "T3", "R1", "R2", "R3")
"""Nastran's names of components 1-6."""

ELEMENT_TYPES = {
    1: "CROD", 2: "CBEAM", 3: "CTUBE", 4: "CSHEAR", 10: "CONROD", 11: "CELAS1", 12: "CELAS2",
    13: "CELAS3", 14: "CELAS4", 33: "CQUAD4", 34: "CBAR", 39: "CTETRA", 64: "CQUAD8",
    67: "CHEXA", 68: "CPENTA", 74: "CTRIA3", 75: "CTRIA6", 82: "CQUADR", 95: "CQUAD4",
    96: "CQUAD8", 97: "CTRIA3", 98: "CTRIA6", 100: "CBAR", 102: "CBUSH", 144: "CQUAD4",
}
"""Nastran's element type codes (as in the TEF1 DTI) of the common elements."""

RECOVERY = {"mug1": (("dtm", "d"), ("atm", "a")), "mef1": (("ltm", "d"),)}
"""The recovery items each EXTSEOUT matrix gives: name and the response it multiplies."""


class GuessedBoundaryWarning(UserWarning):
    """Without an ``.asm`` the b-set is guessed from the matrices' CB structure."""


def grid_label(grid: int, component: int) -> str:
    """``"grid 11 T1"``, or ``"spoint 1995001"`` for a scalar point (component 0)."""
    if component == 0:
        return f"spoint {grid}"
    return f"grid {grid} {COMPONENT_NAMES[component - 1]}"


def element_label(kind: int, element: int, item: int) -> str:
    """``"CBAR 3 item 2"``: the element's type (by Nastran's code), id and force item."""
    name = ELEMENT_TYPES.get(kind, f"element type {kind}")
    return f"{name} {element} item {item}"


def _read_op4(path: Path) -> dict[str, NDArray[np.float64]]:
    yeti = pyyeti()
    if not path.is_file():
        raise InputError("no such file", file=str(path))
    try:
        data = yeti.op4.read(str(path))
    except Exception as error:  # pyyeti raises plain exceptions on a bad file
        raise InputError(f"is not a readable OUTPUT4 file ({error})", file=str(path)) from None
    return {name.lower(): np.asarray(value, dtype=np.float64) for name, value in data.items()}


def _pick(mats: dict[str, NDArray[np.float64]], names: tuple[str, ...], file: Path) -> str:
    for name in names:
        if name in mats and mats[name].ndim == 2 and mats[name].shape[0] > 1:
            return name
    raise InputError(f"holds none of the matrices {', '.join(names)}", file=str(file))


def _null(A: NDArray[np.float64]) -> bool:
    """EXTSEOUT writes a null matrix as a 1 x 1 zero."""
    return A.size == 1 and float(A.ravel()[0]) == 0.0


def guessed_bset(M: NDArray[np.float64], K: NDArray[np.float64]) -> NDArray[np.bool_]:
    """The b-set of a CB set in Nastran's ``[b; q]`` order, guessed without an ``.asm``.

    The q-set is the longest trailing run of DOFs with unit modal mass and a diagonal
    stiffness row (no coupling to anything else): a heuristic, which a residual vector with
    an off-diagonal mass term, say, would defeat.
    """
    n = M.shape[0]
    small = CB_RTOL * float(np.abs(K).max())
    q = 0
    while q < n:
        k = n - 1 - q
        row = K[k].copy()
        row[k] = 0.0
        if abs(M[k, k] - 1.0) > MASS_NORMAL_RTOL or np.abs(row).max() > small:
            break
        q += 1
    bset = np.ones(n, dtype=bool)
    bset[n - q:] = False
    return bset


def boundary_geometry(asm: Path, ids: NDArray[np.int64]) -> BoundaryGeometry:
    """Location and output frame of each boundary coordinate ``ids[k] = [grid, component]``.

    From the ``.asm``'s full grid table (``asm2uset(..., try_rdextrn="pv_only")``: six rows
    per grid also where the b-set keeps fewer): row 1 holds the basic location, rows 4-6 the
    frame ``T`` with ``u_basic = T u_local``.
    """
    yeti = pyyeti()
    full = yeti.nastran.asm2uset(str(asm), try_rdextrn="pv_only")[0]
    xyz = np.zeros((ids.shape[0], 3))
    frames = np.zeros((ids.shape[0], 3, 3))
    for k, (grid, _) in enumerate(ids):
        try:
            block = full.loc[int(grid)][["x", "y", "z"]].to_numpy(dtype=float)
        except KeyError:
            raise InputError(f"has no grid {grid} of the b-set", file=str(asm)) from None
        if block.shape != (6, 3):
            raise InputError(f"grid {grid} has {block.shape[0]} rows, expected 6",
                             file=str(asm))
        xyz[k], frames[k] = block[0], block[3:6]
    return BoundaryGeometry(ids=ids, xyz=xyz, frames=frames)


def _labels(pch: Path | None, name: str, n_rows: int) -> tuple[str, ...]:
    """Row labels of ``mug1`` (DTI TUG1) or ``mef1`` (DTI TEF1) from the ``.pch``."""
    if pch is None:
        return ()
    yeti = pyyeti()
    table = "TUG1" if name == "mug1" else "TEF1"
    try:
        rows = yeti.nastran.rddtipch(str(pch), table)
    except Exception:  # pyyeti raises TypeError (or others) when the DTI is absent
        return ()
    if rows.shape[0] != n_rows:
        raise InputError(f"DTI {table} labels {rows.shape[0]} rows but {name} has {n_rows}",
                         file=str(pch))
    if name == "mug1":
        return tuple(grid_label(int(g), int(c)) for g, c in rows)
    kinds = _element_types(pch, table, rows)
    return tuple(element_label(int(t), int(e), int(i))
                 for t, (e, i) in zip(kinds, rows, strict=True))


def _element_types(pch: Path, table: str, rows: NDArray[np.int64]) -> NDArray[np.int64]:
    """Each row's element type code, from the DTI's second record ``[type, id, n, row]``."""
    yeti = pyyeti()
    cards = yeti.nastran.rdcards(str(pch), f"DTI +{table} *2", regex=True)
    record = np.asarray(cards[0, 16:-1]).reshape(-1, 4).astype(np.int64)
    kinds = np.zeros(rows.shape[0], dtype=np.int64)
    for kind, element, count, first in record:
        kinds[first - 1: first - 1 + count] = kind
        del element
    return kinds


def read_craig_bampton(
    op4: str | Path,
    asm: str | Path | None = None,
    pch: str | Path | None = None,
    units: str | None = None,
) -> CraigBampton:
    """Read an EXTSEOUT Craig-Bampton set into recla's component, ``[q; b]`` order.

    Parameters
    ----------
    op4 : path
        The OUTPUT4 file: ``mxx``/``kxx`` (or ``maa``/``kaa``), optionally ``bxx`` (or
        ``baa``), ``mug1`` and ``mef1``.
    asm : path, optional
        The ``.asm`` with the b-set's grids (its ``.pch`` beside it gives the EXTRN card).
        Without it the b-set is guessed (:func:`guessed_bset`, with a warning) and the file
        has no ``/boundary_ids``.
    pch : path, optional
        The ``.pch`` whose DTI cards TUG1 and TEF1 label the recovery rows.
    units : str, optional
        The model's consistent units (``"kg-mm-s"``), written as the file's ``units``.

    Returns
    -------
    CraigBampton
        Checked; ``zeta`` from ``bxx``'s modal diagonal (0 if it is null), the recovery
        matrices ``dtm`` and ``atm`` (``mug1``) and ``ltm`` (``mef1``) where present, and the
        interface forces ``ifl`` and ``ifl_net`` (:mod:`recla.cms.interface`).
    """
    op4 = Path(op4)
    mats = _read_op4(op4)
    M_nas = mats[_pick(mats, ("mxx", "maa"), op4)]
    K_nas = mats[_pick(mats, ("kxx", "kaa"), op4)]
    n = M_nas.shape[0]
    if M_nas.shape != (n, n) or K_nas.shape != (n, n):
        raise InputError(f"mass {M_nas.shape} and stiffness {K_nas.shape} are not square "
                         "matrices of one order", file=str(op4))
    geometry, bset = None, None
    if asm is not None:
        asm = Path(asm)
        if not asm.is_file():
            raise InputError("no such file", file=str(asm))
        uset, _, bset = pyyeti().nastran.asm2uset(str(asm))
        bset = np.asarray(bset, dtype=bool)
        if bset.size != n:
            raise InputError(f"describes {bset.size} a-set DOFs but the matrices have {n}",
                             file=str(asm))
        ids = uset.index.to_frame().to_numpy(dtype=np.int64)
        geometry = boundary_geometry(asm, ids[bset])
    else:
        bset = guessed_bset(M_nas, K_nas)
        warnings.warn(GuessedBoundaryWarning(
            f"{op4}: no .asm given: the b-set is guessed as the first {int(bset.sum())} of "
            f"{n} DOFs (the trailing ones have unit mass and diagonal stiffness)"),
            stacklevel=2)
    b, q = np.flatnonzero(bset), np.flatnonzero(~bset)
    perm = np.r_[q, b]
    M, K = M_nas[np.ix_(perm, perm)], K_nas[np.ix_(perm, perm)]
    zeta = _zeta(mats, n, perm, q.size, np.diag(K)[: q.size], op4)
    pch_path = Path(pch) if pch is not None else None
    if pch_path is not None and not pch_path.is_file():
        raise InputError("no such file", file=str(pch_path))
    recovery: dict[str, Recovery] = {}
    for name, items in RECOVERY.items():
        A = mats.get(name)
        if A is None or _null(A):
            continue
        if A.ndim != 2 or A.shape[1] != n:
            raise InputError(f"{name} has shape {A.shape}, expected {n} columns", file=str(op4))
        labels = _labels(pch_path, name, A.shape[0])
        for item, on in items:
            recovery[item] = Recovery(matrix=A[:, perm], on=on, labels=labels)  # type: ignore[arg-type]
    cb = CraigBampton(M=M, K=K, n_modes=int(q.size), zeta=zeta, recovery=recovery,
                      geometry=geometry, units=units)
    with within(file=str(op4)):
        check_craig_bampton(cb)
    return with_interface_recovery(cb)


def _zeta(
    mats: dict[str, Any], n: int, perm: NDArray[np.int64], n_q: int, k_i: NDArray[np.float64],
    op4: Path,
) -> NDArray[np.float64]:
    """Modal damping ratios ``b_ii / (2 omega_i)`` from ``bxx`` (zero if it is absent or null)."""
    name = next((m for m in ("bxx", "baa", "bxx1") if m in mats and not _null(mats[m])), None)
    if name is None:
        return np.zeros(n_q)
    B = mats[name]
    if B.shape != (n, n):
        raise fault("/zeta", f"{name} has shape {B.shape}, expected ({n}, {n})").filled(
            file=str(op4))
    B = B[np.ix_(perm, perm)]
    off = B.copy()
    off[np.arange(n_q), np.arange(n_q)] = 0.0
    if np.any(off != 0.0):
        warnings.warn(f"{op4}: {name} has terms off the modal diagonal; only the diagonal is "
                      "kept, as modal damping ratios", stacklevel=3)
    return np.diag(B)[:n_q] / (2 * np.sqrt(k_i))
