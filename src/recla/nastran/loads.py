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

The spec is read strictly, because a spec that reads differently from what its author meant
gives a wrong answer without a word: an unknown key (``scales`` for ``scale``), a value of the
wrong type (``row = 0.5``, ``dofs = [8, 1]``), a repeated DOF or row, a scale of another length
than ``dofs``, a NaN, an ``initial`` other than ``"rest"`` or ``"static"`` or a case name used
twice are refused, naming the key (``cases.toes.dofs``).
"""

from __future__ import annotations

import csv
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from recla.cla.coupling import LoadCase, MainStructure, check_load_case, check_time
from recla.dynamics.response import INITIAL
from recla.errors import InputError, ReclaError
from recla.nastran.system import find_dofs

TOP_KEYS = ("outputs", "histories", "cases")
HISTORY_KEYS = ("file", "time", "values")
CASE_KEYS = ("history", "rows", "row", "dofs", "scale", "initial")


def _type_name(value: Any) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "text",
             list: "an array", dict: "a table"}
    return next((n for t, n in names.items() if isinstance(value, t)), type(value).__name__)


def _table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise InputError(f"is {_type_name(value)}, expected a table", dataset=where)
    return value


def _known_keys(table: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise InputError(f"unknown key {key!r} (expected {', '.join(allowed)})",
                             dataset=f"{where}.{key}" if where else key)


def _require(table: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in table:
        raise InputError("is missing", dataset=f"{where}.{key}")
    return table[key]


def _text(value: Any, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(f"is {_type_name(value)}, expected non-empty text", dataset=where)
    return value


def _integer(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"is {_type_name(value)} ({value!r}), expected an integer",
                         dataset=where)
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"is {_type_name(value)} ({value!r}), expected a number",
                         dataset=where)
    if not math.isfinite(value):
        raise InputError(f"is {value}, expected a finite number", dataset=where)
    return float(value)


def _pairs(value: Any, where: str) -> NDArray[np.int64]:
    """A non-empty list of distinct ``[grid, component]`` pairs of integers."""
    if not isinstance(value, list) or not value:
        raise InputError(f"is {_type_name(value)}, expected a non-empty array of "
                         "[grid, component] pairs", dataset=where)
    pairs = []
    for k, pair in enumerate(value):
        if not isinstance(pair, list) or len(pair) != 2:
            raise InputError(f"entry {k} is {pair!r}, expected a [grid, component] pair",
                             dataset=where)
        grid, component = (_integer(v, f"{where}[{k}]") for v in pair)
        if not 0 <= component <= 6:
            raise InputError(f"entry {k} has component {component}, expected 1-6 (0 for a "
                             "scalar point)", dataset=where)
        pairs.append((grid, component))
    repeated = next((p for k, p in enumerate(pairs) if p in pairs[:k]), None)
    if repeated is not None:
        raise InputError(f"names grid {repeated[0]} component {repeated[1]} twice",
                         dataset=where)
    return np.asarray(pairs, dtype=np.int64).reshape(-1, 2)


def _history_values(spec_dir: Path, name: str, table: Any) -> tuple[NDArray, NDArray]:
    """``(time (n_t,), values (n_rows, n_t))`` of one history source."""
    where = f"histories.{name}"
    table = _table(table, where)
    _known_keys(table, HISTORY_KEYS, where)
    file = spec_dir / _text(_require(table, "file", where), f"{where}.file")
    time_key = _text(_require(table, "time", where), f"{where}.time")
    values_key = _require(table, "values", where)
    if isinstance(values_key, list) and values_key:
        keys = [_text(k, f"{where}.values") for k in values_key]
    else:
        keys = [_text(values_key, f"{where}.values")]
    if not file.is_file():
        raise InputError("no such file" if not file.exists() else "is not a file",
                         file=str(file))
    if file.suffix.lower() == ".mat":
        if len(keys) != 1:
            raise InputError("names several variables; a .mat history is one variable "
                             "(n_rows, n_t)", dataset=f"{where}.values")
        time, values = _read_mat(file, time_key, keys[0])
    else:
        columns = _read_csv(file)
        for key in (time_key, *keys):
            if key not in columns:
                raise InputError(f"has no column {key!r}", file=str(file))
        time = columns[time_key]
        values = np.vstack([columns[k] for k in keys])
    if values.ndim != 2 or time.ndim != 1:
        raise InputError(f"{keys[0]} has shape {values.shape}, expected (n_rows, n_t)",
                         file=str(file))
    if values.shape[1] != time.size and values.shape[0] == time.size:
        values = values.T
    if values.shape[1] != time.size:
        raise InputError(f"{keys[0]} has shape {values.shape} for {time.size} times",
                         file=str(file))
    try:
        check_time(time, f"/{time_key}")
        if not np.all(np.isfinite(values)):
            raise InputError("contains NaN or infinite value(s)", dataset=f"/{keys[0]}")
    except ReclaError as error:
        raise error.filled(file=str(file)) from None
    return time, values


def _read_mat(file: Path, time_key: str, values_key: str) -> tuple[NDArray, NDArray]:
    from scipy.io import loadmat

    try:
        data = loadmat(str(file))
    except Exception as error:  # scipy raises several kinds on a bad file
        raise InputError(f"is not a readable MATLAB file ({error})", file=str(file)) from None
    arrays = []
    for key in (time_key, values_key):
        if key not in data:
            raise InputError(f"has no variable {key!r}", file=str(file))
        value = np.asarray(data[key])
        if value.dtype.kind not in "fiu" or value.size < 2:
            raise InputError(f"variable {key!r} is {value.dtype} of shape {value.shape}, "
                             "expected real numbers", file=str(file))
        arrays.append(value.astype(float))
    return arrays[0].ravel(), np.atleast_2d(arrays[1])


def _read_csv(file: Path) -> dict[str, NDArray[np.float64]]:
    try:
        with open(file, newline="", encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
    except (UnicodeDecodeError, csv.Error) as error:
        raise InputError(f"is not a readable CSV file ({error})", file=str(file)) from None
    rows = [row for row in rows if row]
    if len(rows) < 3:
        raise InputError("needs a header row and at least 2 samples", file=str(file))
    header = [h.strip() for h in rows[0]]
    if len(set(header)) != len(header):
        raise InputError(f"repeats a column name in its header {header}", file=str(file))
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(f"line {k} has {len(row)} values but the header names "
                             f"{len(header)} columns", file=str(file))
    try:
        data = np.array([[float(v) for v in row] for row in rows[1:]], dtype=float)
    except ValueError as error:
        raise InputError(f"has a value that is not a number ({error})", file=str(file)) from None
    return {name: data[:, k] for k, name in enumerate(header)}


def read_loads(
    spec: str | Path, main: MainStructure
) -> tuple[dict[str, LoadCase], NDArray[np.int64]]:
    """The load cases and outputs a TOML spec (module notes) defines on ``main``.

    Returns
    -------
    loads : dict of str to LoadCase
        Checked (:func:`recla.cla.coupling.check_load_case`).
    outputs : ndarray of int64
        Main DOFs of the spec's ``outputs`` (empty if it has none).
    """
    spec = Path(spec)
    if not spec.is_file():
        raise InputError("no such file" if not spec.exists() else "is not a file",
                         file=str(spec))
    try:
        table = tomllib.loads(spec.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise InputError(f"is not a TOML file ({error})", file=str(spec)) from None
    try:
        return loads_from_table(table, main, spec.parent)
    except ReclaError as error:
        raise error.filled(file=str(spec)) from None


def _case_rows(case: Mapping[str, Any], name: str, where: str) -> dict[str, int]:
    """The load cases one ``[cases.<name>]`` defines: case name -> history row."""
    if "rows" in case and "row" in case:
        raise InputError("gives both rows and row; give one", dataset=f"{where}.rows")
    if "rows" not in case:
        return {name: _integer(case.get("row", 0), f"{where}.row")}
    rows = case["rows"]
    if not isinstance(rows, list) or not rows:
        raise InputError(f"is {_type_name(rows)}, expected a non-empty array of rows",
                         dataset=f"{where}.rows")
    picked = [_integer(r, f"{where}.rows") for r in rows]
    if len(set(picked)) != len(picked):
        raise InputError(f"repeats a row: {picked}", dataset=f"{where}.rows")
    return {f"{name}_{r + 1}": r for r in picked}


def loads_from_table(
    table: Mapping[str, Any], main: MainStructure, folder: Path
) -> tuple[dict[str, LoadCase], NDArray[np.int64]]:
    """:func:`read_loads` of a spec already parsed (``tomllib.loads``), its history files'
    paths relative to ``folder``: a spec kept in memory, as a study builds one."""
    _known_keys(table, TOP_KEYS, "")
    sources = _table(table.get("histories", {}), "histories")
    histories = {name: _history_values(folder, name, source)
                 for name, source in sources.items()}
    loads: dict[str, LoadCase] = {}
    for name, case in _table(table.get("cases", {}), "cases").items():
        where = f"cases.{name}"
        case = _table(case, where)
        _known_keys(case, CASE_KEYS, where)
        if not name or "/" in name:
            raise InputError("is not a usable case name (empty, or with a '/')",
                             dataset=where)
        source = _text(_require(case, "history", where), f"{where}.history")
        if source not in histories:
            raise InputError(f"names no history {source!r}", dataset=f"{where}.history")
        time, values = histories[source]
        dofs = find_dofs(main, _pairs(_require(case, "dofs", where), f"{where}.dofs"),
                         f"{where}.dofs")
        scale = case.get("scale", 1.0)
        if isinstance(scale, list):
            if len(scale) != dofs.size:
                raise InputError(f"has {len(scale)} entries for {dofs.size} dofs",
                                 dataset=f"{where}.scale")
            factors = np.array([_number(s, f"{where}.scale") for s in scale])
        else:
            factors = np.full(dofs.size, _number(scale, f"{where}.scale"))
        initial = case.get("initial", "rest")
        if initial not in INITIAL:
            raise InputError(f"is {initial!r}; expected one of {', '.join(INITIAL)}",
                             dataset=f"{where}.initial")
        for case_name, row in _case_rows(case, name, where).items():
            if not 0 <= row < values.shape[0]:
                raise InputError(f"row {row} is outside [0, {values.shape[0]})",
                                 dataset=f"{where}.rows" if "rows" in case else f"{where}.row")
            if case_name in loads:
                raise InputError(f"defines the case {case_name!r} a second time",
                                 dataset=where)
            with np.errstate(over="ignore", invalid="ignore"):  # refused just below
                force = factors[:, None] * values[row][None, :]
            load = LoadCase(time=time, dofs=dofs, initial=initial, force=force)
            try:
                check_load_case(load, main.K.shape[0], "")
            except ReclaError as error:  # a scale times a history beyond the float range
                raise InputError(f"force (scale times history) {error.problem}",
                                 dataset=where) from None
            loads[case_name] = load
    if not loads:
        raise InputError("defines no load case ([cases.<name>])", dataset="cases")
    outputs = (find_dofs(main, _pairs(table["outputs"], "outputs"), "outputs")
               if "outputs" in table else np.zeros(0, dtype=np.int64))
    return loads, outputs
