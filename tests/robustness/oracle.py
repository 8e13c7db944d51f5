"""The fuzz oracle: what every run of ``recla`` on a corrupted input must do.

Either the command refuses (exit 2): one error line, ``recla COMMAND: error: ...``, naming the
corrupted file (with ``:/dataset`` when a dataset or attribute was corrupted) or the fuzzed
option, after at most some warning lines; nothing on stdout; no output file and no temporary
file; the inputs byte for byte as they were.

Or it answers (exit 0) and the answer is verified: the output exists, no temporary is left,
the inputs are untouched, and the output equals the one the command gives on the uncorrupted
inputs (the corruption did not touch what the command reads, or respelled an attribute), or
the one on the equivalent input (a precision change), or, for the removal of an optional
dataset, the uncorrupted output without what depended on it, or, for a card removed from a
Nastran text file, any answer a warning naming that file announces. Never a traceback, a hang,
another exit status, a partial file or an answer nobody checked.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from corruptions import Corruption
from workspace import Outcome, snapshot

PROVENANCE_SUFFIXES = ("_file", "_sha256", "recla_version")
"""Attributes that record where an output came from: they follow the inputs' bytes."""


class OracleError(AssertionError):
    """A run broke the rule."""


def _fail(outcome: Outcome, why: str) -> OracleError:
    return OracleError(f"{why}\n  argv: {' '.join(outcome.argv)}\n  status: {outcome.status}\n"
                       f"  stdout: {outcome.stdout[:400]!r}\n  stderr: {outcome.stderr[:800]!r}")


@dataclass(frozen=True)
class Rules:
    """What the oracle expects of one run."""

    command: str
    folder: Path
    inputs: Mapping[str, Path]  # the files the run read, by name
    output: Path | None  # None: the answer is stdout
    blamed: Sequence[str] = ()  # one of these must appear in an error line
    before: Mapping[str, str] = field(default_factory=dict)  # snapshot of the folder


def check_refusal(outcome: Outcome, rules: Rules) -> str:
    """The checks of an exit-2 run; returns the error line."""
    if outcome.stdout:
        raise _fail(outcome, "a refusal printed on stdout")
    lines = outcome.error_lines
    if len(lines) != 1:
        raise _fail(outcome, f"a refusal gave {len(lines)} error lines, not one")
    line = lines[0]
    if not outcome.stderr.endswith(line + "\n"):
        raise _fail(outcome, "the error line is not the last line of stderr")
    prefix = f"recla {rules.command}: error: " if rules.command else "recla: error: "
    if not line.startswith(prefix):
        raise _fail(outcome, f"the error line does not start with {prefix!r}")
    if rules.blamed and not any(name in line for name in rules.blamed):
        raise _fail(outcome, f"the error line names none of {list(rules.blamed)}")
    if snapshot(rules.folder) != rules.before:
        raise _fail(outcome, "a refusal left the folder changed (an output, a temporary, or "
                             "an input modified)")
    return line


def check_common(outcome: Outcome, rules: Rules) -> None:
    """What holds for every run: a known status, no traceback."""
    if "Traceback" in outcome.stderr:
        raise _fail(outcome, "a traceback")
    if outcome.status not in (0, 2):
        raise _fail(outcome, f"exit status {outcome.status}, neither 0 nor 2")


def check_answer(outcome: Outcome, rules: Rules) -> None:
    """The checks of an exit-0 run that do not need a reference: output, inputs, leftovers."""
    if outcome.error_lines:
        raise _fail(outcome, "an answer with error lines on stderr")
    after = snapshot(rules.folder)
    for name, digest in rules.before.items():
        if after.get(name) != digest and (rules.output is None or name != rules.output.name):
            raise _fail(outcome, f"the input {name} changed")
    hidden = [name for name in after if Path(name).name.startswith(".")]
    if hidden:
        raise _fail(outcome, f"temporary files left: {hidden}")
    if rules.output is not None and not rules.output.exists():
        raise _fail(outcome, "exit 0 without the output")
    if rules.output is not None and rules.output.is_file() and h5py.is_hdf5(rules.output):
        _check_provenance(outcome, rules)


def _check_provenance(outcome: Outcome, rules: Rules) -> None:
    """Each ``<role>_sha256`` on the output's root is the SHA-256 of a file the run read."""
    from recla.io.hdf5 import sha256

    assert rules.output is not None
    digests = {sha256(path) for path in rules.inputs.values() if path.is_file()}
    with h5py.File(rules.output, "r") as f:
        for key, value in f.attrs.items():
            if key.endswith("_sha256") and str(value) not in digests:
                raise _fail(outcome, f"/@{key} is not the digest of any input")


# --------------------------------------------------------------------------- comparing answers


@dataclass(frozen=True)
class Content:
    """An output's content: datasets and attributes by path, provenance left out."""

    datasets: Mapping[str, np.ndarray]
    attributes: Mapping[str, Any]


def read_content(path: Path) -> Content:
    datasets: dict[str, np.ndarray] = {}
    attributes: dict[str, Any] = {}
    with h5py.File(path, "r") as f:

        def keep(where: str, attrs: Any) -> None:
            for key, value in attrs.items():
                if not key.endswith(PROVENANCE_SUFFIXES):
                    if isinstance(value, bytes):  # a respelling of text (the reader decodes)
                        value = value.decode(errors="replace")
                    if isinstance(value, np.ndarray) and value.size == 1:  # and of a scalar
                        value = value.reshape(()).item()
                    attributes[f"{where}/@{key}"] = value

        keep("", f.attrs)

        def visit(name: str, obj: Any) -> None:
            if isinstance(obj, h5py.Dataset):
                datasets[f"/{name}"] = obj.asstr()[()] if h5py.check_string_dtype(
                    obj.dtype) else obj[()]
            keep(f"/{name}", obj.attrs)

        f.visititems(visit)
    return Content(datasets, attributes)


def _same_values(a: Any, b: Any) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if a.dtype.kind in "fc" or b.dtype.kind in "fc":
        a, b = a.astype(float), b.astype(float)
        scale = max(float(np.nanmax(np.abs(b), initial=0.0)), 1e-300)
        return bool(np.allclose(a, b, rtol=1e-9, atol=1e-12 * scale, equal_nan=True))
    return bool(np.array_equal(a, b))


def _leading_rows(a: Any, b: Any) -> bool:
    """``a`` is the leading rows of ``b`` (what is left when the last rows' source is gone)."""
    a, b = np.asarray(a), np.asarray(b)
    return (a.ndim == b.ndim >= 1 and a.shape[1:] == b.shape[1:] and a.shape[0] < b.shape[0]
            and _same_values(a, b[: a.shape[0]]))


def differences(output: Content, reference: Content, dropped: bool = False) -> list[str]:
    """Where ``output`` differs from ``reference``.

    With ``dropped`` (an optional input removed), ``output`` may lack what depended on it: a
    dataset may be missing, empty or only its leading rows, labels may differ, and the trust
    indicator, formed on the groups that remain, may differ; every number left must be the
    reference's.
    """
    found = []
    for name, value in output.datasets.items():
        if dropped and (name.startswith("/trust") or np.asarray(value).dtype.kind in "OSU"):
            continue
        if name not in reference.datasets:
            found.append(f"{name} is new")
        elif dropped and np.asarray(value).size == 0:
            continue
        elif dropped and _leading_rows(value, reference.datasets[name]):
            continue
        elif not _same_values(value, reference.datasets[name]):
            found.append(f"{name} differs")
    if not dropped:
        found += [f"{name} is missing" for name in reference.datasets
                  if name not in output.datasets]
    for name, value in output.attributes.items():
        if dropped and name.startswith("/trust"):
            continue
        if name not in reference.attributes:
            if not dropped:
                found.append(f"{name} is new")
        elif not _same_values(value, reference.attributes[name]):
            found.append(f"{name} differs")
    if not dropped:
        found += [f"{name} is missing" for name in reference.attributes
                  if name not in output.attributes]
    return found


def stdout_content(outcome: Outcome, folder: Path) -> Any:
    """A stdout answer, comparable between folders: JSON if it is JSON, else text lines."""
    text = outcome.stdout.replace(str(folder), "{d}")
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text.splitlines()


def same_stdout(a: Any, b: Any, dropped: bool = False) -> bool:
    """Two stdout answers agree (numbers to 1e-9 relative); with ``dropped``, ``a`` may be a
    subset of ``b``'s rows."""
    if isinstance(a, list) and isinstance(b, list) and a and isinstance(a[0], dict):
        if dropped:
            keyed = {(r["case"], r["group"]): r for r in b}
            return all(
                (r["case"], r["group"]) in keyed and same_stdout(r, keyed[(r["case"], r["group"])])
                for r in a
            )
        return len(a) == len(b) and all(same_stdout(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same_stdout(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_stdout(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            return a is b
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-300) or (
            math.isnan(a) and math.isnan(b))
    return bool(a == b)


def _announced(outcome: Outcome, rules: Rules, corruption: Corruption | None) -> bool:
    """A card lost from a Nastran text file (a line removed) may change the answer, if a
    warning names that file: a GRID's continuation lost moves the grid, and the geometry
    check says so (a grounded component's K_bb may not move rigidly, so it only warns)."""
    if corruption is None or corruption.kind != "line":
        return False
    path = str(rules.inputs[corruption.role])
    return any(path in line for line in outcome.warnings)


Reference = Callable[[], tuple[Outcome, Path | None, Path]]
"""Runs the same command on other inputs; gives its outcome, output and folder."""


def judge(
    outcome: Outcome,
    rules: Rules,
    corruption: Corruption | None,
    baseline: Reference,
    equivalent: Reference | None = None,
    verify: Callable[[Outcome], None] | None = None,
) -> str:
    """Apply the oracle to one run; return ``"refused"`` or ``"answered"``.

    ``baseline`` runs the command on the uncorrupted inputs, ``equivalent`` on the corruption's
    equivalent input (a precision change). ``verify`` checks an answer whose reference is not
    the baseline (a fuzzed option), by invariants of its own.
    """
    check_common(outcome, rules)
    if outcome.status == 2:
        check_refusal(outcome, rules)
        if corruption is not None and corruption.kind == "respell":
            raise _fail(outcome, f"refused a respelled attribute ({corruption.describes})")
        if equivalent is not None and equivalent()[0].status != 2:
            raise _fail(outcome, f"refused {corruption.describes if corruption else ''} "
                                 "though the same values in float64 are accepted")
        return "refused"
    check_answer(outcome, rules)
    if verify is not None:
        verify(outcome)
        return "answered"
    reference_outcome, reference_output, reference_folder = (equivalent or baseline)()
    if reference_outcome.status != 0:
        raise _fail(outcome, "answered where the reference run refused:\n  "
                             + reference_outcome.stderr)
    dropped = corruption is not None and corruption.kind == "drop"
    if rules.output is None:
        ours = stdout_content(outcome, rules.folder)
        theirs = stdout_content(reference_outcome, reference_folder)
        if not same_stdout(ours, theirs, dropped):
            raise _fail(outcome, f"the answer differs from the reference's:\n  {theirs!r}")
        return "answered"
    assert reference_output is not None
    found = differences(read_content(rules.output), read_content(reference_output), dropped)
    if found and _announced(outcome, rules, corruption):
        return "answered"
    if found:
        what = corruption.describes if corruption else "options"
        raise _fail(outcome, f"an unchecked answer after {what}: {found[:6]}")
    return "answered"
