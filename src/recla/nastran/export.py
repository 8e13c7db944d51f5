"""Results back to Nastran and pyyeti users: OUTPUT4 matrices and CSV tables.

Every response group of every load case (as ``recla compare`` names them: ``recovery/atm``,
``outputs/a``, ...) becomes one matrix (n_rows, n_t), rows as in the file, one column per
sample, with the case's sample times as a (1, n_t) matrix. OUTPUT4 names have at most 8
characters, so matrices are named by case number and group::

    T<k>        the times of case k (1-based, in the file's order)
    <G><k>      group G of case k: DTM, ATM, LTM, ... for recovery/<name> (upper case, 5
                characters at most); OD, OV, OA for outputs/{d,v,a}; CD, CV, CA for
                component/{d,v,a}

:func:`names` gives the table; the command prints it.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from recla.cms.recovery import CaseResponse
from recla.errors import InputError
from recla.io.atomic import Together, atomic_file, atomic_folder, write_text
from recla.nastran.lazy import pyyeti
from recla.results.compare import response_groups

PART_CODES = {"outputs": "O", "component": "C"}


def group_code(group: str) -> str:
    """The OUTPUT4 stem of a group: ``recovery/atm`` -> ``ATM``, ``outputs/a`` -> ``OA``."""
    part, name = group.split("/", 1)
    if part == "recovery":
        code = "".join(ch for ch in name.upper() if ch.isalnum())[:5]
        return code or "R"
    return PART_CODES[part] + name.upper()


def names(responses: Mapping[str, CaseResponse]) -> dict[str, tuple[str, str]]:
    """OUTPUT4 name -> ``(case, group)`` (``group`` is ``"time"`` for the times)."""
    table: dict[str, tuple[str, str]] = {}
    for k, (case, response) in enumerate(responses.items(), start=1):
        table[f"T{k}"] = (case, "time")
        for group, y in response_groups(response).items():
            if y.shape[0] == 0:
                continue
            name = f"{group_code(group)}{k}"
            if name in table:
                raise InputError(f"two groups of case {case!r} share the OUTPUT4 name {name} "
                                 f"({table[name][1]} and {group})", dataset=f"/responses/{case}")
            table[name] = (case, group)
    return table


def matrices(responses: Mapping[str, CaseResponse]) -> dict[str, NDArray[np.float64]]:
    """The matrices :func:`export_op4` writes, by OUTPUT4 name."""
    out: dict[str, NDArray[np.float64]] = {}
    for name, (case, group) in names(responses).items():
        response = responses[case]
        if group == "time":
            out[name] = np.asarray(response.time, dtype=float)[None, :]
        else:
            out[name] = np.asarray(response_groups(response)[group], dtype=float)
    return out


def export_op4(
    responses: Mapping[str, CaseResponse], path: str | Path, group: Together | None = None
) -> dict[str, tuple[str, str]]:
    """Write every response group as an OUTPUT4 matrix (binary, double precision).

    Returns the name table (:func:`names`). Read back with ``pyyeti.nastran.op4.read``. In a
    ``group`` (:func:`recla.io.atomic.together`) the file is renamed into place with the
    group's other outputs.
    """
    yeti = pyyeti()
    mats = matrices(responses)
    with atomic_file(path, group) as temporary:
        yeti.op4.write(str(temporary), dict(mats.items()), binary=True)
    return names(responses)


def _csv_text(time: NDArray[np.float64], y: NDArray[np.float64], labels: tuple[str, ...]) -> str:
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(["time", *(labels or [f"row {k}" for k in range(y.shape[0])])])
    for j in range(time.size):
        writer.writerow([repr(float(time[j])), *(repr(float(v)) for v in y[:, j])])
    return stream.getvalue()


def export_csv(
    responses: Mapping[str, CaseResponse],
    folder: str | Path,
    labels: Mapping[str, tuple[str, ...]] | None = None,
    group: Together | None = None,
) -> list[Path]:
    """Write ``<folder>/<case>/<part>_<name>.csv`` for each group ``<part>/<name>``
    (``recovery_atm.csv``, ``outputs_a.csv``, ...): a ``time`` column and one column per row,
    headed by its label (``labels[group]``) or ``row k``.

    Values are written with ``repr``, so they read back bit for bit. The folder is built
    beside ``folder`` and renamed into place when complete (with a ``group``'s other outputs).
    """
    labels = labels or {}
    written: list[Path] = []
    folder = Path(folder)
    with atomic_folder(folder, group) as temporary:
        for case, response in responses.items():
            (temporary / case).mkdir()
            for response_group, y in response_groups(response).items():
                if y.shape[0] == 0:
                    continue
                name = response_group.replace("/", "_") + ".csv"
                write_text(temporary / case / name,
                           _csv_text(response.time, y, labels.get(response_group, ())))
                written.append(folder / case / name)
    return written
