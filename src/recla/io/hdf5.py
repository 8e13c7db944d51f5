"""HDF5 primitives: checked reads, dense or CSR matrices, and atomic writes.

Every read names the file and dataset in its error. Outputs are written by the one atomic
writer, :mod:`recla.io.atomic`, so a failed run leaves no half-written result and never
touches an existing file. Nothing is ever unpickled: HDF5 holds plain arrays.
"""

from __future__ import annotations

import hashlib
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import Matrix, fault, require_finite
from recla.errors import InputError, ReclaError
from recla.io.atomic import atomic_file, checkpoint
from recla.version import __version__


class PrecisionWarning(UserWarning):
    """Floating-point data stored at another precision than float64, upcast on reading.

    :func:`read_array` warns once per dataset; :func:`open_input` gathers a file's warnings
    into one per stored type, naming the datasets.
    """

    def __init__(self, file: str, datasets: tuple[str, ...], stored: str, lower: bool) -> None:
        self.file, self.datasets, self.stored, self.lower = file, datasets, stored, lower
        names = ", ".join(datasets[:4]) + (f" and {len(datasets) - 4} more"
                                           if len(datasets) > 4 else "")
        effect = f"the values keep {stored}'s precision" if lower else "rounded to float64"
        where = f"{file}:{datasets[0]}" if len(datasets) == 1 else f"{file}: {names}"
        super().__init__(f"{where}: stored as {stored}, read as float64 ({effect})")


def _gathered(caught: list[warnings.WarningMessage]) -> None:
    """Issue the warnings caught while a file was read, its precision warnings gathered."""
    groups: dict[tuple[str, str, bool], list[str]] = {}
    for record in caught:
        message = record.message
        if isinstance(message, PrecisionWarning):
            key = (message.file, message.stored, message.lower)
            groups.setdefault(key, []).extend(message.datasets)
        else:
            warnings.warn_explicit(message, record.category, record.filename, record.lineno)
    for (file, stored, lower), datasets in groups.items():
        warnings.warn(PrecisionWarning(file, tuple(datasets), stored, lower), stacklevel=4)


def sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@contextmanager
def open_input(path: str | Path) -> Iterator[h5py.File]:
    """Open an HDF5 file read-only; any error raised inside is located in the file.

    The warnings raised inside are issued when the block ends, a file's precision warnings
    gathered into one per stored type (:class:`PrecisionWarning`).
    """
    path = Path(path)
    if not path.exists():
        raise InputError("no such file", file=str(path))
    if not path.is_file():
        raise InputError("is not a file", file=str(path))
    try:
        handle = h5py.File(path, "r")
    except OSError as error:
        reason = _reason(error)
        raise InputError(f"is not a readable HDF5 file ({reason})", file=str(path)) from None
    caught: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")  # the caller's filters apply when they are issued
            try:
                with handle:
                    yield handle
            except ReclaError as error:
                raise error.filled(file=str(path)) from None
            except OSError as error:
                raise InputError(f"cannot be read ({_reason(error)})", file=str(path)) from None
    finally:
        _gathered(caught)


def _reason(error: Exception) -> str:
    """HDF5's reason for a failed read, without its internals (``sblock->base_addr = ...``)."""
    text = str(error)
    for known in ("truncated file", "file signature not found", "bad object header",
                  "unable to open", "wrong B-tree signature"):
        if known in text:
            return known
    return "corrupt or truncated"


@contextmanager
def atomic_output(path: str | Path) -> Iterator[h5py.File]:
    """Write an HDF5 file atomically (:func:`recla.io.atomic.atomic_file`).

    Raises
    ------
    InputError
        If the directory does not exist or cannot be written, or ``path`` is a directory.
    """
    with atomic_file(path) as temporary, h5py.File(temporary, "w") as handle:
        checkpoint("hdf5-open")
        yield handle
        checkpoint("hdf5-written")


def require_group(parent: h5py.Group, name: str) -> h5py.Group:
    """The group ``parent[name]``; InputError naming it if it is missing or not a group."""
    node = _node(parent, name)
    if not isinstance(node, h5py.Group):
        raise fault(f"{parent.name.rstrip('/')}/{name}", "is a dataset, expected a group")
    return node


def subgroups(parent: h5py.Group, name: str) -> dict[str, h5py.Group]:
    """The groups inside the optional group ``parent[name]`` by name (empty if absent).

    Raises InputError naming the node if ``parent[name]`` or an entry of it is a dataset.
    """
    if name not in parent:
        return {}
    group = require_group(parent, name)
    return {key: require_group(group, key) for key in group}


def _node(group: h5py.Group, name: str) -> Any:
    if not isinstance(group, h5py.Group):
        raise fault(group.name, "is a dataset, expected a group")
    if name not in group:
        raise fault(f"{group.name.rstrip('/')}/{name}", "is missing")
    return group[name]


def read_array(
    group: h5py.Group,
    name: str,
    ndim: int,
    kind: str = "f",
) -> NDArray[Any]:
    """Read a dataset as float64 (``kind="f"``) or int64 (``kind="i"``), checking it.

    Raises InputError (naming the dataset) if it is missing, not a dataset, of the wrong
    dimension or type, or holds NaN.
    """
    where = f"{group.name.rstrip('/')}/{name}"
    node = _node(group, name)
    if not isinstance(node, h5py.Dataset):
        raise fault(where, "is a group, expected a dataset")
    if node.ndim != ndim:
        raise fault(where, f"has shape {node.shape}, expected a {ndim}-D array")
    if node.dtype.kind not in ("iu" if kind == "i" else "f"):
        expected = "integers" if kind == "i" else "floating-point numbers"
        raise fault(where, f"has type {_type_name(node.dtype)}, expected {expected}")
    try:
        data = np.asarray(node[()], dtype=np.int64 if kind == "i" else np.float64)
    except (OSError, ValueError, OverflowError) as error:
        raise fault(where, f"cannot be read ({_reason(error)})") from None
    require_finite(data, where)
    if kind == "f" and node.dtype.itemsize != 8:
        warnings.warn(PrecisionWarning(node.file.filename, (where,), node.dtype.name,
                                       node.dtype.itemsize < 8), stacklevel=2)
    return data


def _type_name(dtype: np.dtype[Any]) -> str:
    """A dataset's type as a reader says it: ``int64``, ``bool``, ``object`` (strings)."""
    return "object" if dtype.kind == "O" else str(dtype)


def read_optional_array(
    group: h5py.Group, name: str, ndim: int, kind: str = "f"
) -> NDArray[Any] | None:
    """:func:`read_array`, or None if the dataset is absent."""
    return read_array(group, name, ndim, kind) if name in group else None


def read_labels(group: h5py.Group, name: str) -> tuple[str, ...]:
    """A 1-D string dataset as a tuple (empty if absent)."""
    if name not in group:
        return ()
    node = group[name]
    is_text = isinstance(node, h5py.Dataset) and h5py.check_string_dtype(node.dtype) is not None
    if not is_text or node.ndim != 1:
        raise fault(f"{group.name.rstrip('/')}/{name}", "expected a 1-D array of strings")
    try:
        return tuple(str(v) for v in node.asstr()[()])
    except UnicodeDecodeError:
        raise fault(f"{group.name.rstrip('/')}/{name}", "is not UTF-8 text") from None


def read_attribute(group: h5py.Group, name: str, default: Any = None) -> Any:
    """An attribute of ``group``, or ``default`` (InputError if absent and no default)."""
    if name in group.attrs:
        try:
            value = group.attrs[name]
            return value.decode() if isinstance(value, bytes) else value
        except (OSError, UnicodeDecodeError):
            raise fault(f"{group.name.rstrip('/')}/@{name}", "cannot be read") from None
    if default is None:
        raise fault(f"{group.name.rstrip('/')}/@{name}", "is missing")
    return default


def read_matrix(group: h5py.Group, name: str) -> Matrix:
    """Read a matrix stored dense (a 2-D dataset) or as a CSR group (FORMATS.md)."""
    where = f"{group.name.rstrip('/')}/{name}"
    node = _node(group, name)
    if isinstance(node, h5py.Dataset):
        return read_array(group, name, 2)
    raw = np.atleast_1d(read_attribute(node, "shape"))
    integral = raw.dtype.kind in "iu" or (raw.dtype.kind == "f" and np.all(raw == np.round(raw)))
    if raw.shape != (2,) or not integral or np.any(raw < 0):
        raise fault(f"{where}/@shape", f"is {raw.tolist()}, expected two integers >= 0")
    shape = (int(raw[0]), int(raw[1]))
    data = read_array(node, "data", 1)
    indices = read_array(node, "indices", 1, "i")
    indptr = read_array(node, "indptr", 1, "i")
    if indptr.size != shape[0] + 1 or indptr[0] != 0 or np.any(np.diff(indptr) < 0):
        raise fault(f"{where}/indptr", f"is not a CSR row pointer for {shape[0]} rows")
    if indptr[-1] != data.size or indices.size != data.size:
        raise fault(where, "data, indices and indptr disagree in length")
    if indices.size and (indices.min() < 0 or indices.max() >= shape[1]):
        raise fault(f"{where}/indices", f"has a column index outside [0, {shape[1]})")
    return sp.csr_array((data, indices, indptr), shape=shape)


COMPRESS_FROM = 1024
"""Arrays with at least this many entries are written chunked and compressed."""

COMPRESSION: dict[str, Any] = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
"""How large datasets are compressed: gzip (every HDF5 reader has it) after byte shuffling,
which groups the exponent bytes of float64 values and so compresses them well. Values stay
float64, bit for bit."""


def write_array(group: h5py.Group, name: str, data: Any, dtype: Any = np.float64) -> None:
    """Write ``data`` as a dataset of ``dtype``; chunked and compressed if it is large."""
    array = np.asarray(data, dtype=dtype)
    options = COMPRESSION if array.size >= COMPRESS_FROM else {}
    group.create_dataset(name, data=array, **options)


def write_matrix(group: h5py.Group, name: str, A: Matrix) -> None:
    """Write a matrix dense, or as a CSR group if it is sparse."""
    if sp.issparse(A):
        A = sp.csr_array(A)
        sub = group.create_group(name)
        sub.attrs["shape"] = np.asarray(A.shape, dtype=np.int64)
        write_array(sub, "data", A.data)
        write_array(sub, "indices", A.indices, np.int64)
        write_array(sub, "indptr", A.indptr, np.int64)
    else:
        write_array(group, name, A)


def write_labels(group: h5py.Group, name: str, labels: tuple[str, ...]) -> None:
    """Write a 1-D UTF-8 string dataset (nothing if ``labels`` is empty)."""
    if labels:
        group.create_dataset(name, data=list(labels), dtype=h5py.string_dtype())


Provenance = Mapping[str, str | Path]
"""Input files by role, e.g. ``{"main": "lv.h5", "component": "sc.h5"}``."""


def stamp(handle: h5py.File, inputs: Provenance) -> None:
    """Record recla's version and each input file's name and SHA-256 as root attributes."""
    handle.attrs["recla_version"] = __version__
    for role, path in inputs.items():
        handle.attrs[f"{role}_file"] = Path(path).name
        handle.attrs[f"{role}_sha256"] = sha256(path)


def as_integer(value: Any, where: str) -> int:
    """An attribute value as an int; InputError at ``where`` unless it is one integer."""
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise fault(where, f"is {value!r}, expected an integer")
    return int(value)


def as_float(value: Any, where: str) -> float:
    """An attribute value as a float; InputError at ``where`` unless it is one number."""
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
        raise fault(where, f"is {value!r}, expected a number")
    return float(value)
