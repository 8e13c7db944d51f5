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

import struct
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.checks import warnings_located
from recla.cms.component import BoundaryGeometry, CraigBampton, Recovery, check_craig_bampton
from recla.cms.interface import GeometryWarning, with_interface_recovery
from recla.errors import InputError, ReclaError
from recla.io.hdf5 import PrecisionWarning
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


def _reason(error: BaseException) -> str:
    """A reader's exception as a short clause, `` (...)`` (pyyeti's can hold whole index
    lists), or nothing where it would only show Python's internals (a TypeError of a missing
    card, a KeyError of a pandas index)."""
    if isinstance(error, TypeError | KeyError | IndexError | AttributeError):
        return ""
    if isinstance(error, struct.error):  # a record read past the end
        return " (truncated)"
    text = " ".join(str(error).split()) or type(error).__name__
    return f" ({text if len(text) <= 120 else text[:117] + '...'})"


USED = ("mxx", "maa", "kxx", "kaa", "bxx", "baa", "bxx1", "mug1", "mef1")
"""The OUTPUT4 matrices a CB set is read from; any others in the file are not read."""

NAS2CAM_MARKERS = ("se_start", "loop_end")
"""Matrix names of a NAS2CAM OUTPUT4 file (one block per superelement), never of a CB set."""


def _read_op4(path: Path) -> dict[str, NDArray[np.float64]]:
    yeti = pyyeti()
    if not path.is_file():
        raise InputError("no such file" if not path.exists() else "is not a file",
                         file=str(path))
    try:
        data = yeti.op4.load(str(path), justmatrix=False)
    except Exception as error:  # pyyeti raises plain exceptions on a bad file
        raise InputError(f"is not a readable OUTPUT4 file{_reason(error)}",
                         file=str(path)) from None
    if any(name.lower() in NAS2CAM_MARKERS for name in data):
        raise InputError("is the OUTPUT4 file of a NAS2CAM system run, not an EXTSEOUT "
                         "Craig-Bampton set (recla import main reads it)", file=str(path))
    mats = {}
    single = []
    for name, (value, _, mtype) in data.items():
        if name.lower() not in USED:
            continue
        A = np.asarray(value)
        if int(mtype) in SINGLE_PRECISION and not _null(A):
            single.append(name.lower())
        if A.dtype.kind not in "fiu":
            raise InputError(f"is {A.dtype}, expected real numbers", file=str(path),
                             dataset=name.lower())
        if not np.all(np.isfinite(A)):
            raise InputError("contains NaN or infinite values", file=str(path),
                             dataset=name.lower())
        mats[name.lower()] = A.astype(np.float64)
    if single:
        warnings.warn(PrecisionWarning(str(path), tuple(single), "float32", lower=True),
                      stacklevel=3)
    return mats


SINGLE_PRECISION = (1, 3)
"""OUTPUT4 matrix types of single precision (real, complex): read as float64, with a warning
naming the file and the matrices, as the HDF5 readers do for float32."""


@contextmanager
def _named_in(file: Path, names: Mapping[str, str]) -> Iterator[None]:
    """Locate any ReclaError of the block in ``file``, its dataset renamed by ``names``
    (``/K`` -> ``kxx``; a name mapped to ``""`` is dropped: the file has no such dataset)."""
    try:
        yield
    except ReclaError as error:
        dataset = error.dataset
        if dataset is not None and error.parameter is None:
            dataset = names.get(dataset, dataset) or None
        raise error.located(file=str(file), dataset=dataset) from None


def _asm2uset(asm: Path, **options: Any) -> Any:
    """``pyyeti.nastran.asm2uset`` of the ``.asm``, which reads the EXTRN card of the ``.pch``
    beside it; its failures are blamed on the files."""
    pch = asm.with_suffix(".pch")
    if not pch.is_file():
        raise InputError(f"needs the .pch beside it ({pch}) for its EXTRN card, which says "
                         "which components of each grid are on the boundary", file=str(asm))
    try:
        return pyyeti().nastran.asm2uset(str(asm), **options)
    except KeyError:  # pandas: the card's grids are not in the .asm's table
        raise InputError(f"does not hold the grids of the EXTRN card of {pch} (is the .pch "
                         "of another superelement?)", file=str(asm)) from None
    except Exception as error:  # pyyeti raises plain exceptions on a bad file
        raise InputError(f"is not a readable .asm file, with the EXTRN card of "
                         f"{pch}{_reason(error)}", file=str(asm)) from None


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
    full = _asm2uset(asm, try_rdextrn="pv_only")[0]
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
    """Row labels of ``mug1`` (DTI TUG1) or ``mef1`` (DTI TEF1) from the ``.pch``.

    A ``.pch`` is given to label the rows: one without the DTI of a matrix the ``.op4`` holds
    (another run's, or cut short) is refused rather than leave the rows unlabelled.
    """
    if pch is None:
        return ()
    yeti = pyyeti()
    table = "TUG1" if name == "mug1" else "TEF1"
    try:
        rows = np.asarray(yeti.nastran.rddtipch(str(pch), table))
        kinds = _element_types(pch, table, rows) if name == "mef1" else None
    except Exception as error:  # pyyeti raises TypeError (or others) when the DTI is absent
        raise InputError(f"has no readable DTI {table} card to label the {n_rows} rows of "
                         f"{name}{_reason(error)}", file=str(pch)) from None
    if rows.ndim != 2 or rows.shape != (n_rows, 2):
        raise InputError(f"DTI {table} labels {rows.shape[0] if rows.ndim else 0} rows but "
                         f"{name} has {n_rows}", file=str(pch))
    if name == "mug1":
        for grid, component in rows:
            if not 0 <= int(component) <= 6:
                raise InputError(f"DTI {table} gives grid {int(grid)} the component "
                                 f"{int(component)}, expected 0-6", file=str(pch))
        return tuple(grid_label(int(g), int(c)) for g, c in rows)
    assert kinds is not None
    return tuple(element_label(int(t), int(e), int(i))
                 for t, (e, i) in zip(kinds, rows, strict=True))


def _element_types(pch: Path, table: str, rows: NDArray[np.int64]) -> NDArray[np.int64]:
    """Each row's element type code, from the DTI's second record ``[type, id, n, row]``."""
    yeti = pyyeti()
    cards = yeti.nastran.rdcards(str(pch), f"DTI +{table} *2", regex=True)
    record = np.asarray(cards[0, 16:-1]).reshape(-1, 4).astype(np.int64)
    kinds = np.zeros(rows.shape[0], dtype=np.int64)
    for kind, element, count, first in record:
        if not (1 <= first and first - 1 + count <= rows.shape[0] and count >= 0):
            raise ValueError(f"its record places {count} rows of element {element} at row "
                             f"{first}, outside the {rows.shape[0]} rows")
        kinds[first - 1: first - 1 + count] = kind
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
    mass, stiffness = _pick(mats, ("mxx", "maa"), op4), _pick(mats, ("kxx", "kaa"), op4)
    M_nas, K_nas = mats[mass], mats[stiffness]
    n = M_nas.shape[0]
    if M_nas.shape != (n, n) or K_nas.shape != (n, n):
        raise InputError(f"mass {M_nas.shape} and stiffness {K_nas.shape} are not square "
                         "matrices of one order", file=str(op4))
    geometry, bset = None, None
    if asm is not None:
        asm = Path(asm)
        if not asm.is_file():
            raise InputError("no such file" if not asm.exists() else "is not a file",
                             file=str(asm))
        uset, _, bset = _asm2uset(asm)
        bset = np.asarray(bset, dtype=bool)
        if bset.size != n:
            raise InputError(f"describes {bset.size} a-set DOFs, with the EXTRN card of "
                             f"{asm.with_suffix('.pch')}, but the matrices have {n}",
                             file=str(asm))
        ids = uset.index.to_frame().to_numpy(dtype=np.int64)
        with _named_in(asm, {"/boundary_ids": "", "/boundary_xyz": "", "/boundary_frames": ""}):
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
        raise InputError("no such file" if not pch_path.exists() else "is not a file",
                         file=str(pch_path))
    recovery: dict[str, Recovery] = {}
    for name, items in RECOVERY.items():
        A = mats.get(name)
        if A is None or _null(A):
            continue
        if A.ndim != 2 or A.shape[1] != n:
            raise InputError(f"has shape {A.shape}, expected {n} columns", file=str(op4),
                             dataset=name)
        labels = _labels(pch_path, name, A.shape[0])
        for item, on in items:
            recovery[item] = Recovery(matrix=A[:, perm], on=on, labels=labels)  # type: ignore[arg-type]
    names = {"/M": mass, "/K": stiffness, "/zeta": _damping_name(mats) or "bxx"}
    names |= {f"/recovery/{item}/matrix": name for name, items in RECOVERY.items()
              for item, _ in items}
    with _named_in(op4, names):  # the b-set is the .asm's: the matrices are blamed
        cb = CraigBampton(M=M, K=K, n_modes=int(q.size), zeta=zeta, recovery=recovery,
                          geometry=geometry, units=units)
        check_craig_bampton(cb, blame_n_modes=False)
    with warnings_located(str(asm or op4), GeometryWarning):  # the .asm's geometry
        return with_interface_recovery(cb)


def _damping_name(mats: Mapping[str, NDArray[np.float64]]) -> str | None:
    """The damping matrix of the set (``bxx``, ``baa`` or ``bxx1``), None if absent or null."""
    return next((m for m in ("bxx", "baa", "bxx1") if m in mats and not _null(mats[m])), None)


def _zeta(
    mats: dict[str, Any], n: int, perm: NDArray[np.int64], n_q: int, k_i: NDArray[np.float64],
    op4: Path,
) -> NDArray[np.float64]:
    """Modal damping ratios ``b_ii / (2 omega_i)`` from ``bxx`` (zero if it is absent or null)."""
    name = _damping_name(mats)
    if name is None:
        return np.zeros(n_q)
    B = mats[name]
    if B.shape != (n, n):
        raise InputError(f"has shape {B.shape}, expected ({n}, {n})", file=str(op4),
                         dataset=name)
    B = B[np.ix_(perm, perm)]
    off = B.copy()
    off[np.arange(n_q), np.arange(n_q)] = 0.0
    if np.any(off != 0.0):
        warnings.warn(f"{op4}: {name} has terms off the modal diagonal; only the diagonal is "
                      "kept, as modal damping ratios", stacklevel=3)
    return np.diag(B)[:n_q] / (2 * np.sqrt(k_i))
