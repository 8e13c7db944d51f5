"""Corruptions of valid HDF5 files, drawn by hypothesis.

A :class:`Corruption` is applied to a copy of a valid file. Most make it invalid: a dataset or
attribute removed, reshaped, retyped, NaN-injected, an index out of range, a matrix made
asymmetric or indefinite, a time series non-uniform, the file cut at a byte, replaced by a
foreign file or by the file of another role. Some leave it valid, and say so:

* ``kind == "drop"`` of an optional dataset, or of the last entry of an index list: the answer
  may lose what depended on it (rows, labels) but must otherwise be the uncorrupted run's
  (see :mod:`oracle`);
* ``kind == "precision"``: a floating dataset stored as float32 or float16. ``equivalent``
  turns a clean copy into the same values stored as float64, and the corrupted run must
  behave exactly as the run on that file (the issue's rule: accepted and upcast);
* ``kind == "respell"``: an attribute rewritten as another spelling of the same value (an
  integer 0 for 0.0, a one-element array for a scalar, bytes for text): the answer must be
  the uncorrupted run's.

Everything else (``invalid``) must be refused, unless the command never reads the node,
in which case its answer must be the uncorrupted run's.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from hypothesis import strategies as st

Edit = Callable[[Path], None]


@dataclass(frozen=True)
class Node:
    """A dataset, group or attribute of a file, as the corruptions see it."""

    path: str  # "/K", "/loads/lateral", "/@n_modes" or "/recovery/dtm/@on"
    kind: str  # "dataset", "group" or "attribute"
    shape: tuple[int, ...] = ()
    dtype: str = ""  # numpy kind: "f", "i", "u", "O", "S", "b"

    @property
    def parent(self) -> str:
        return self.path.rsplit("/@", 1)[0] or "/"


@dataclass(frozen=True)
class Corruption:
    """One change to one input file."""

    role: str
    kind: str  # drop, reshape, retype, precision, inject, value, attribute, respell, truncate,
    #            foreign, swap
    target: str  # the node's path, "" for the whole file
    detail: str
    edit: Edit
    equivalent: Edit | None = None

    @property
    def describes(self) -> str:
        where = f" {self.target}" if self.target else ""
        return f"{self.role}{where}: {self.kind} ({self.detail})"


def nodes(path: Path) -> list[Node]:
    """Every dataset, group and attribute of an HDF5 file."""
    found: list[Node] = []
    with h5py.File(path, "r") as f:
        for key in f.attrs:
            found.append(Node(f"/@{key}", "attribute"))

        def visit(name: str, obj: Any) -> None:
            where = f"/{name}"
            if isinstance(obj, h5py.Dataset):
                found.append(Node(where, "dataset", tuple(obj.shape), obj.dtype.kind))
            else:
                found.append(Node(where, "group"))
            for key in obj.attrs:
                found.append(Node(f"{where}/@{key}", "attribute"))

        f.visititems(visit)
    return found


# --------------------------------------------------------------------------- edits


def _rewrite(target: str, change: Callable[[np.ndarray], Any], **create: Any) -> Edit:
    """Replace the dataset ``target`` by ``change(its values)``."""

    def edit(path: Path) -> None:
        with h5py.File(path, "r+") as f:
            value = change(f[target][()])
            del f[target]
            f.create_dataset(target, data=value, **create)

    return edit


def _drop(target: str) -> Edit:
    def edit(path: Path) -> None:
        with h5py.File(path, "r+") as f:
            if "/@" in target:
                parent, name = target.rsplit("/@", 1)
                del f[parent or "/"].attrs[name]
            else:
                del f[target]

    return edit


def _set_attribute(target: str, value: Any) -> Edit:
    def edit(path: Path) -> None:
        parent, name = target.rsplit("/@", 1)
        with h5py.File(path, "r+") as f:
            f[parent or "/"].attrs[name] = value

    return edit


def _truncate(size: int) -> Edit:
    def edit(path: Path) -> None:
        with open(path, "r+b") as stream:
            stream.truncate(size)

    return edit


def _replace_bytes(content: bytes) -> Edit:
    def edit(path: Path) -> None:
        path.write_bytes(content)

    return edit


def _copy_from(source: Path) -> Edit:
    def edit(path: Path) -> None:
        shutil.copy(source, path)

    return edit


# --------------------------------------------------------------------------- strategies

RESHAPES: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "drop the last row": lambda a: a[:-1],
    "add a row": lambda a: np.concatenate([a, a[-1:]]),
    "drop the last column": lambda a: a[..., :-1],
    "transpose": lambda a: a.T,
    "flatten": lambda a: a.reshape(-1),
    "add an axis": lambda a: a[..., None],
    "empty": lambda a: a[:0],
    "scalar": lambda a: a.reshape(-1)[:1].reshape(()),
}

RETYPES: dict[str, Callable[[np.ndarray], tuple[Any, dict[str, Any]]]] = {
    "int64": lambda a: (np.round(np.nan_to_num(a)).astype(np.int64), {}),
    "bool": lambda a: (a != 0, {}),
    "complex": lambda a: (a.astype(complex), {}),
    "fixed strings": lambda a: (np.char.mod("%g", a).astype("S24"), {}),
    "text": lambda a: (np.char.mod("%g", a).astype(object), {"dtype": h5py.string_dtype()}),
    "float64": lambda a: (a.astype(np.float64), {}),
}
"""Another type for a dataset (float64 is a change for the index datasets)."""

PRECISIONS = {"float32": np.float32, "float16": np.float16}

INJECTIONS = {"NaN": math.nan, "+Inf": math.inf, "-Inf": -math.inf}

INDEX_VALUES = {"-1": -1, "out of range": 10_000, "huge": 2**40}

ATTRIBUTE_VALUES: dict[str, Any] = {
    "-1": np.int64(-1),
    "0": np.int64(0),
    "a million": np.int64(10**6),
    "2.5": 2.5,
    "NaN": math.nan,
    "+Inf": math.inf,
    "text": "seven",
    "empty text": "",
    "non-UTF-8 bytes": np.bytes_(b"\xff\xfe"),
    "two numbers": np.array([1.0, 2.0]),
    "true": np.bool_(True),
}
"""Attribute values the corruption writes over the real one (most are invalid anywhere)."""


def _lower(a: np.ndarray, dtype: type) -> np.ndarray:
    """``a`` in a lower precision; values beyond its range become infinite (on purpose)."""
    with np.errstate(over="ignore"):
        return a.astype(dtype)


def _value_changes(node: Node) -> dict[str, Callable[[np.ndarray], np.ndarray]]:
    """Changes of a dataset's values that break a property the contract requires."""
    changes: dict[str, Callable[[np.ndarray], np.ndarray]] = {}
    if node.dtype == "f" and len(node.shape) == 2 and node.shape[0] == node.shape[1] > 1:

        def asymmetric(a: np.ndarray) -> np.ndarray:
            a = a.copy()
            a[0, -1] += 1e-2 * np.abs(a).max()
            return a

        def indefinite(a: np.ndarray) -> np.ndarray:
            a = a.copy()
            a[-1, -1] = -np.abs(a).max()
            return a

        changes |= {"asymmetric": asymmetric, "indefinite": indefinite}
    if node.dtype == "f" and len(node.shape) == 1:
        changes["negated"] = lambda a: -a  # zeta, frequencies, times; K's CSR data
    ordered = node.path.endswith(("/time", "/frequency_hz"))
    if node.dtype == "f" and len(node.shape) == 1 and node.shape[0] > 2 and ordered:

        def jitter(a: np.ndarray) -> np.ndarray:
            a = a.copy()
            a[1] = a[0] + 0.3 * (a[2] - a[0])
            return a

        changes |= {"reversed": lambda a: a[::-1].copy(), "one sample moved": jitter}
    if node.dtype in "iu" and node.shape and node.shape[0] > 1:

        def repeat(a: np.ndarray) -> np.ndarray:
            a = a.copy()
            a[1] = a[0]
            return a

        changes["repeated index"] = repeat
    return changes


@st.composite
def corruptions(draw: st.DrawFn, role: str, path: Path, others: tuple[Path, ...]) -> Corruption:
    """A random corruption of the file ``path`` in the role ``role``.

    ``others`` are the workspace's files of other roles, for swaps.
    """
    listing = nodes(path)
    size = path.stat().st_size
    kinds = ["drop", "reshape", "retype", "precision", "inject", "value", "attribute",
             "respell", "truncate", "foreign", "swap"]
    kind = draw(st.sampled_from(kinds))
    datasets = [n for n in listing if n.kind == "dataset" and n.shape and n.dtype in "fiu"]
    floats = [n for n in datasets if n.dtype == "f"]
    attributes = [n for n in listing if n.kind == "attribute"]
    if kind == "drop":
        node = draw(st.sampled_from([n for n in listing if n.path != "/"]))
        return Corruption(role, kind, node.path, f"remove the {node.kind}", _drop(node.path))
    if kind == "reshape" and datasets:
        node = draw(st.sampled_from(datasets))
        name = draw(st.sampled_from(sorted(RESHAPES)))
        if name == "drop the last row" and node.dtype in "iu" and len(node.shape) == 1:
            # An index list one entry shorter may be valid (one output fewer): a removal.
            return Corruption(role, "drop", node.path, "remove the last index",
                              _rewrite(node.path, RESHAPES[name]))
        return Corruption(role, kind, node.path, name, _rewrite(node.path, RESHAPES[name]))
    if kind == "retype" and datasets:
        node = draw(st.sampled_from(datasets))
        names = [n for n in sorted(RETYPES) if not (n == "float64" and node.dtype == "f")]
        name = draw(st.sampled_from(names))

        def retype(a: np.ndarray, name: str = name) -> Any:
            return RETYPES[name](a)[0]

        options = RETYPES[name](np.zeros(1))[1]
        return Corruption(role, kind, node.path, f"as {name}",
                          _rewrite(node.path, retype, **options))
    if kind == "precision" and floats:
        node = draw(st.sampled_from(floats))
        name = draw(st.sampled_from(sorted(PRECISIONS)))
        low = PRECISIONS[name]
        return Corruption(
            role, kind, node.path, f"stored as {name}",
            _rewrite(node.path, lambda a: _lower(a, low)),
            equivalent=_rewrite(node.path, lambda a: _lower(a, low).astype(np.float64)),
        )
    if kind == "inject" and datasets:
        node = draw(st.sampled_from(datasets))
        table = INJECTIONS if node.dtype == "f" else INDEX_VALUES
        name = draw(st.sampled_from(sorted(table)))
        flat = draw(st.integers(0, max(math.prod(node.shape) - 1, 0)))

        def inject(a: np.ndarray, name: str = name, flat: int = flat) -> np.ndarray:
            a = a.copy()
            if a.size:
                a.reshape(-1)[flat % a.size] = table[name]
            return a

        return Corruption(role, kind, node.path, f"{name} at entry {flat}",
                          _rewrite(node.path, inject))
    if kind == "value":
        candidates = [(n, name, change) for n in datasets
                      for name, change in _value_changes(n).items()]
        if candidates:
            node, name, change = draw(st.sampled_from(candidates))
            return Corruption(role, kind, node.path, name, _rewrite(node.path, change))
    if kind == "attribute" and attributes:
        node = draw(st.sampled_from(attributes))
        name = draw(st.sampled_from(sorted(ATTRIBUTE_VALUES)))
        return Corruption(role, kind, node.path, f"set to {name}",
                          _set_attribute(node.path, ATTRIBUTE_VALUES[name]))
    if kind == "respell" and attributes:
        node = draw(st.sampled_from(attributes))
        with h5py.File(path, "r") as f:
            parent, name = node.path.rsplit("/@", 1)
            value = f[parent or "/"].attrs[name]
        spellings = _respellings(value)
        if spellings:
            label = draw(st.sampled_from(sorted(spellings)))
            return Corruption(role, kind, node.path, label,
                              _set_attribute(node.path, spellings[label]))
    if kind == "truncate":
        cut = draw(st.integers(0, size - 1))
        return Corruption(role, kind, "", f"cut at byte {cut} of {size}", _truncate(cut))
    if kind == "foreign":
        name, content = draw(st.sampled_from(FOREIGN))
        return Corruption(role, kind, "", name, _replace_bytes(content))
    if kind == "swap" and others:
        source = draw(st.sampled_from(others))
        return Corruption(role, kind, "", f"replaced by {source.name}", _copy_from(source))
    # The drawn kind does not apply to this file: cut it instead.
    cut = draw(st.integers(0, size - 1))
    return Corruption(role, "truncate", "", f"cut at byte {cut} of {size}", _truncate(cut))


FOREIGN: tuple[tuple[str, bytes], ...] = (
    ("an empty file", b""),
    ("a text file", b"K = [1 0; 0 1]\n"),
    ("an HDF5 signature and nothing else", b"\x89HDF\r\n\x1a\n"),
    ("random bytes", bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8))),
)


def _respellings(value: Any) -> dict[str, Any]:
    """Other spellings of an attribute's value, which must read the same."""
    out: dict[str, Any] = {}
    if isinstance(value, str):
        out["as bytes"] = np.bytes_(value.encode())
    elif isinstance(value, bytes):
        out["as text"] = value.decode(errors="replace")
    elif isinstance(value, (np.floating, float)) and float(value).is_integer():
        out["as an integer"] = np.int64(value)
        out["as a one-element array"] = np.array([float(value)])
    elif isinstance(value, (np.integer, int)) and not isinstance(value, (bool, np.bool_)):
        out["as int32"] = np.int32(value)
        out["as a one-element array"] = np.array([int(value)])
    return out


CARD_FILES = (".asm", ".pch")
"""Text files of Nastran cards: a line removed is a card (or its continuation) lost, which
must be refused or not matter. (A spec without one of its keys is another valid spec.)"""


def _drop_line(index: int) -> Edit:
    def edit(path: Path) -> None:
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
        del lines[index % len(lines)]
        path.write_text("".join(lines), encoding="utf-8")

    return edit


def _is_text(path: Path) -> bool:
    try:
        path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return False
    return True


@st.composite
def file_corruptions(draw: st.DrawFn, role: str, path: Path, others: tuple[Path, ...]
                     ) -> Corruption:
    """A random corruption of a file that is not HDF5 (Nastran's ``.op4``, ``.op2``, ``.asm``,
    ``.pch``, a TOML spec, a MATLAB file): cut at a byte, replaced by a foreign file or a file
    of another kind, or, for Nastran's card files (:data:`CARD_FILES`), one line removed."""
    cards = path.suffix in CARD_FILES and _is_text(path)
    kinds = ["truncate", "foreign", "swap"] + (["line"] if cards else [])
    kind = draw(st.sampled_from(kinds))
    if kind == "foreign":
        name, content = draw(st.sampled_from(FOREIGN))
        return Corruption(role, kind, "", name, _replace_bytes(content))
    if kind == "swap" and others:
        source = draw(st.sampled_from(others))
        return Corruption(role, kind, "", f"replaced by {source.name}", _copy_from(source))
    if kind == "line":
        count = len(path.read_text(encoding="utf-8").splitlines())
        index = draw(st.integers(0, max(count - 1, 0)))
        return Corruption(role, kind, "", f"line {index + 1} of {count} removed",
                          _drop_line(index))
    size = path.stat().st_size
    cut = draw(st.integers(0, size - 1))
    return Corruption(role, "truncate", "", f"cut at byte {cut} of {size}", _truncate(cut))
