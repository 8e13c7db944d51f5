"""The main structure from a Nastran system run (the NAS2CAM OUTPUT2/OUTPUT4 pair).

A vendor's system run with the spacecraft as external superelement N leaves, per
superelement, its a-set ``maa``/``kaa`` and ``uset``. The residual's a-set matrices hold every
superelement assembled; the main structure recla couples the component to is the residual
less SE N's own contribution, without SE N's modal (q-set) coordinates::

    M_m = (maa[0] - P maa[N] P^T)[keep][:, keep],   K_m likewise

with ``P`` placing SE N's a-set (``pyyeti.nastran.n2p.upasetpv``) in the residual's and
``keep`` every residual a-set DOF but SE N's q-set (its scalar points, component 0). The main
DOFs keep the residual's order. ``boundary[k]`` is the main DOF of SE N's b-set coordinate k,
in SE N's own b-set order, so that :func:`recla.nastran.cb.read_craig_bampton` of the same
superelement couples without reordering; ``dof_ids`` gives each main DOF's
``[grid, component]``.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.checks import require_damping_ratios
from recla.cla.coupling import LoadCase, MainStructure, check_main_structure
from recla.errors import InputError, within
from recla.nastran.lazy import pyyeti
from recla.tolerances import CB_RTOL


def nas2cam_basename(path: str | Path) -> Path:
    """The basename ``rdnas2cam`` takes: ``path`` itself, or without its ``.op2`` or ``.op4``."""
    path = Path(path)
    return path.with_suffix("") if path.suffix.lower() in (".op2", ".op4") else path


def read_nas2cam(path: str | Path) -> dict[str, Any]:
    """``pyyeti.nastran.op2.rdnas2cam`` of the basename (or ``.op2`` path) ``path``."""
    base = nas2cam_basename(path)
    op2, op4 = base.with_name(base.name + ".op2"), base.with_name(base.name + ".op4")
    for file in (op2, op4):
        if not file.is_file():
            raise InputError("no such file (NAS2CAM needs the .op2 and .op4 pair)",
                             file=str(file))
    try:
        return dict(pyyeti().op2.rdnas2cam(str(op2), str(op4)))
    except Exception as error:  # pyyeti raises plain exceptions on a bad file
        raise InputError(f"is not a readable NAS2CAM pair{_reason(error)}",
                         file=str(_unreadable(op2, op4))) from None


def _unreadable(op2: Path, op4: Path) -> Path:
    """Which file of a NAS2CAM pair that ``rdnas2cam`` could not read is at fault: the
    ``.op4`` if pyyeti's OUTPUT4 reader cannot read it alone, else the ``.op2``."""
    try:
        pyyeti().op4.load(str(op4))
    except Exception:  # pyyeti raises plain exceptions on a bad file
        return op4
    return op2


def _reason(error: BaseException) -> str:
    """A reader's exception as `` (reason)``, or nothing where it would only show Python's
    internals (a struct record read past the end shows as ``truncated``)."""
    if isinstance(error, struct.error):
        return " (truncated)"
    if isinstance(error, TypeError | KeyError | IndexError | AttributeError):
        return ""
    text = " ".join(str(error).split())
    return f" ({text if len(text) <= 120 else text[:117] + '...'})" if text else ""


def dof_ids(uset: Any) -> NDArray[np.int64]:
    """``[id, component]`` of each row of a pyyeti uset (component 0: a scalar point)."""
    return uset.index.to_frame().to_numpy(dtype=np.int64)


def main_from_nas2cam(
    nas: dict[str, Any],
    se: int,
    *,
    zeta: float = 0.0,
    units: str | None = None,
    source: str = "NAS2CAM",
) -> MainStructure:
    """The main structure: the residual's a-set less superelement ``se`` (module notes).

    Parameters
    ----------
    nas : dict
        ``rdnas2cam``'s output.
    se : int
        The component's superelement id.
    zeta : float
        The damping ratio of every system mode.
    units : str, optional
        The model's units (``"kg-mm-s"``).
    source : str
        The file, for error messages.

    Returns
    -------
    MainStructure
        Without load cases or outputs. Its ``M`` is usually slightly indefinite on the
        interface DOFs: the main structure's mass there is what is left once SE N's is taken
        out (a warning; the coupled system is checked).
    """
    yeti = pyyeti()
    ses = [int(s) for s in np.asarray(nas.get("selist", np.zeros((0, 2))))[:, 0]]
    if se == 0 or se not in ses:
        raise InputError(f"has no upstream superelement {se} (it has {ses})", file=source)
    _require_pair(nas, (0, se), source)
    u0, u_se = nas["uset"][0], nas["uset"][se]
    aset = np.asarray(yeti.n2p.mksetpv(u0, "p", "a"), dtype=bool)
    aset_se = np.asarray(yeti.n2p.mksetpv(u_se, "p", "a"), dtype=bool)
    M0, K0 = np.array(nas["maa"][0], dtype=float), np.array(nas["kaa"][0], dtype=float)
    M_se, K_se = np.asarray(nas["maa"][se], dtype=float), np.asarray(nas["kaa"][se], dtype=float)
    for key, size, A in ((0, int(aset.sum()), M0), (se, int(aset_se.sum()), M_se)):
        if A.shape != (size, size):
            raise InputError(f"maa of superelement {key} is {A.shape} but the uset gives it "
                             f"{size} a-set DOFs: it and {Path(source).with_suffix('.op4')} are "
                             "not of one NAS2CAM run", file=source)
    try:
        pv = np.asarray(yeti.n2p.upasetpv(nas, se), dtype=np.int64)
    except Exception as error:  # pyyeti raises plain exceptions on inconsistent data
        raise InputError(f"cannot place superelement {se}'s a-set in the residual's "
                         f"({type(error).__name__})", file=source) from None
    if pv.size != aset_se.sum() or not np.all((0 <= pv) & (pv < aset.size)) or not aset[pv].all():
        raise InputError(f"superelement {se}'s a-set is not in the residual's a-set",
                         file=source)
    pa = (np.cumsum(aset) - 1)[pv]
    M0[np.ix_(pa, pa)] -= M_se
    K0[np.ix_(pa, pa)] -= K_se
    boundary_rows = dof_ids(u_se)[aset_se][:, 1] != 0
    q_rows = pa[~boundary_rows]
    for name, A, full in (("maa", M0, nas["maa"][0]), ("kaa", K0, nas["kaa"][0])):
        left = float(np.abs(A[q_rows]).max(initial=0.0))
        if left > CB_RTOL * float(np.abs(full).max()):
            raise InputError(
                f"{name}: superelement {se}'s q-set rows are not zero once its matrices are "
                f"subtracted (max {left:.3g}): the residual couples them to other DOFs",
                file=source,
            )
    keep = np.setdiff1d(np.arange(M0.shape[0]), q_rows)
    boundary = np.searchsorted(keep, pa[boundary_rows]).astype(np.int64)
    main = MainStructure(
        M=M0[np.ix_(keep, keep)], K=K0[np.ix_(keep, keep)], boundary=boundary, zeta=zeta,
        dof_ids=dof_ids(u0)[aset][keep], units=units,
    )
    with within(file=source):
        check_main_structure(main)
    return main


def _require_pair(nas: dict[str, Any], keys: tuple[int, ...], source: str) -> None:
    """Refuse a NAS2CAM read that lacks the uset, maa or kaa of a superelement in ``keys``
    (an .op2 and an .op4 of different runs)."""
    for name in ("uset", "maa", "kaa"):
        table = nas.get(name)
        missing = [k for k in keys if not isinstance(table, dict) or k not in table]
        if missing:
            which = ", ".join("the residual" if k == 0 else f"superelement {k}" for k in missing)
            raise InputError(f"the pair holds no {name} of {which}: it and "
                             f"{Path(source).with_suffix('.op4')} are not of one NAS2CAM run",
                             file=source)


def find_dofs(main: MainStructure, pairs: NDArray[np.int64], where: str) -> NDArray[np.int64]:
    """Main DOF indices of ``[grid, component]`` pairs (n, 2), by the main's ``dof_ids``."""
    if main.dof_ids is None:
        raise InputError("the main structure has no dof_ids to find grids by", dataset=where)
    lookup = {(int(g), int(c)): k for k, (g, c) in enumerate(main.dof_ids)}
    out = []
    for grid, component in np.asarray(pairs, dtype=np.int64).reshape(-1, 2):
        try:
            out.append(lookup[(int(grid), int(component))])
        except KeyError:
            raise InputError(f"grid {grid} component {component} is not a main-structure DOF",
                             dataset=where) from None
    return np.asarray(out, dtype=np.int64)


def read_main_structure(
    nas2cam: str | Path,
    se: int,
    *,
    zeta: float = 0.0,
    units: str | None = None,
    loads: dict[str, LoadCase] | None = None,
    outputs: NDArray[np.int64] | None = None,
) -> MainStructure:
    """:func:`main_from_nas2cam` of the files, with load cases and outputs added.

    ``zeta`` and ``se`` are checked before the files are read (parameters ``zeta``, ``se``).
    """
    require_damping_ratios(zeta, "zeta")
    if isinstance(se, bool) or not isinstance(se, int | np.integer) or se < 1:
        raise InputError(f"is {se}; expected the id of an upstream superelement (1 or more)",
                         parameter="se")
    base = nas2cam_basename(nas2cam)
    main = main_from_nas2cam(read_nas2cam(base), se, zeta=zeta, units=units,
                             source=str(base.with_name(base.name + ".op2")))
    return main.with_(loads=loads or {},
                      outputs=np.zeros(0, np.int64) if outputs is None else outputs)
