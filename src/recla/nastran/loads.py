"""Load cases from a small TOML spec: forcing functions at grid components (``--loads``).

A spec names the histories' files (MATLAB ``.mat`` or CSV, paths relative to the spec) and,
per case, which history drives which grid components with which scale::

    outputs = [[8, 1], [24, 3]]          # optional: main DOFs whose response is reported

    [histories.toes]
    file = "toes_ffns.mat"               # .mat: variables; .csv: columns (header row)
    time = "t"                           # sample times (s)
    values = "ffns"                      # (n_rows, n_t) or (n_t,): one history per row

    [cases.toes]
    history = "toes"
    rows = [0, 1, 2]                     # cases toes_1, toes_2, toes_3 (or row = 0: case toes)
    dofs = [[8, 1], [8, 2], [24, 1], [24, 3]]   # [grid, component]
    scale = [1.0, 0.1, 1.0, 0.1]         # force on each DOF = scale * history
    initial = "rest"                     # optional: "rest" (default) or "static"

A case's force on DOF ``dofs[k]`` is ``scale[k]`` times the history, in the model's units.
The times must be uniformly sampled. The response starts from rest, or with ``initial =
"static"`` in static equilibrium with the first sample (an engine cutoff, which begins under
thrust); the main file records it as ``/loads/<case>/@initial``.
"""

from __future__ import annotations

import csv
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cla.coupling import LoadCase, MainStructure, check_time
from recla.dynamics.response import INITIAL
from recla.errors import InputError, ReclaError
from recla.nastran.system import find_dofs


def _require(table: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in table:
        raise InputError("is missing", dataset=f"{where}.{key}")
    return table[key]


def _history_values(spec_dir: Path, name: str, table: Mapping[str, Any]) -> tuple[NDArray, NDArray]:
    """``(time (n_t,), values (n_rows, n_t))`` of one history source."""
    where = f"histories.{name}"
    file = spec_dir / str(_require(table, "file", where))
    time_key, values_key = str(_require(table, "time", where)), _require(table, "values", where)
    if not file.is_file():
        raise InputError("no such file", file=str(file))
    if file.suffix.lower() == ".mat":
        from scipy.io import loadmat

        try:
            data = loadmat(str(file))
        except Exception as error:  # scipy raises several kinds on a bad file
            raise InputError(f"is not a readable MATLAB file ({error})", file=str(file)) from None
        for key in (time_key, str(values_key)):
            if key not in data:
                raise InputError(f"has no variable {key!r}", file=str(file))
        time = np.asarray(data[time_key], dtype=float).ravel()
        values = np.atleast_2d(np.asarray(data[str(values_key)], dtype=float))
    else:
        columns = _read_csv(file)
        keys = [values_key] if isinstance(values_key, str) else list(values_key)
        for key in (time_key, *keys):
            if key not in columns:
                raise InputError(f"has no column {key!r}", file=str(file))
        time = columns[time_key]
        values = np.vstack([columns[k] for k in keys])
    if values.shape[1] != time.size and values.shape[0] == time.size:
        values = values.T
    if values.shape[1] != time.size:
        raise InputError(f"{values_key} has shape {values.shape} for {time.size} times",
                         file=str(file))
    try:
        check_time(time, f"/{time_key}")
    except ReclaError as error:
        raise error.filled(file=str(file)) from None
    return time, values


def _read_csv(file: Path) -> dict[str, NDArray[np.float64]]:
    with open(file, newline="", encoding="utf-8") as stream:
        rows = list(csv.reader(stream))
    if len(rows) < 3:
        raise InputError("needs a header row and at least 2 samples", file=str(file))
    header = [h.strip() for h in rows[0]]
    try:
        data = np.array([[float(v) for v in row] for row in rows[1:] if row], dtype=float)
    except ValueError as error:
        raise InputError(f"has a value that is not a number ({error})", file=str(file)) from None
    if data.shape[1] != len(header):
        raise InputError(f"has {data.shape[1]} columns but {len(header)} names", file=str(file))
    return {name: data[:, k] for k, name in enumerate(header)}


def read_loads(
    spec: str | Path, main: MainStructure
) -> tuple[dict[str, LoadCase], NDArray[np.int64]]:
    """The load cases and outputs a TOML spec (module notes) defines on ``main``.

    Returns
    -------
    loads : dict of str to LoadCase
    outputs : ndarray of int64
        Main DOFs of the spec's ``outputs`` (empty if it has none).
    """
    spec = Path(spec)
    if not spec.is_file():
        raise InputError("no such file", file=str(spec))
    try:
        table = tomllib.loads(spec.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise InputError(f"is not a TOML file ({error})", file=str(spec)) from None
    try:
        return loads_from_table(table, main, spec.parent)
    except ReclaError as error:
        raise error.filled(file=str(spec)) from None


def loads_from_table(
    table: Mapping[str, Any], main: MainStructure, folder: Path
) -> tuple[dict[str, LoadCase], NDArray[np.int64]]:
    """:func:`read_loads` of a spec already parsed (``tomllib.loads``), its history files'
    paths relative to ``folder``: a spec kept in memory, as a study builds one."""
    histories = {name: _history_values(folder, name, source)
                 for name, source in table.get("histories", {}).items()}
    loads: dict[str, LoadCase] = {}
    for name, case in table.get("cases", {}).items():
        where = f"cases.{name}"
        source = str(_require(case, "history", where))
        if source not in histories:
            raise InputError(f"names no history {source!r}", dataset=f"{where}.history")
        time, values = histories[source]
        dofs = find_dofs(main, np.asarray(_require(case, "dofs", where)), f"{where}.dofs")
        scale = np.broadcast_to(np.asarray(case.get("scale", 1.0), dtype=float), dofs.shape)
        initial = case.get("initial", "rest")
        if initial not in INITIAL:
            raise InputError(f"is {initial!r}; expected one of {', '.join(INITIAL)}",
                             dataset=f"{where}.initial")
        if "rows" in case:
            picked = {f"{name}_{int(r) + 1}": int(r) for r in case["rows"]}
        else:
            picked = {name: int(case.get("row", 0))}
        for case_name, row in picked.items():
            if not 0 <= row < values.shape[0]:
                raise InputError(f"row {row} is outside [0, {values.shape[0]})",
                                 dataset=f"{where}.rows")
            loads[case_name] = LoadCase(time=time, dofs=dofs, initial=initial,
                                        force=scale[:, None] * values[row][None, :])
    if not loads:
        raise InputError("defines no load case ([cases.<name>])", dataset="cases")
    outputs = (find_dofs(main, np.asarray(table["outputs"]), "outputs")
               if "outputs" in table else np.zeros(0, dtype=np.int64))
    return loads, outputs
