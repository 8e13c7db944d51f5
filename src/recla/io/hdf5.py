"""HDF5 primitives: checked reads, dense or CSR matrices, and atomic writes.

Every read names the file and dataset in its error. Outputs are written to a temporary file in
the destination's directory and renamed into place only when complete, so a failed run leaves
no half-written result and never touches an existing file. Nothing is ever unpickled: HDF5
holds plain arrays.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import InputError, Matrix, require_finite


def sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@contextmanager
def open_input(path: str | Path) -> Iterator[h5py.File]:
    """Open an HDF5 file read-only; any read error becomes an InputError naming the file."""
    path = Path(path)
    if not path.exists():
        raise InputError(str(path), "no such file")
    if not path.is_file():
        raise InputError(str(path), "is not a file")
    try:
        handle = h5py.File(path, "r")
    except OSError as error:
        detail = str(error).split("(")[-1].rstrip(")") if "(" in str(error) else str(error)
        raise InputError(str(path), f"is not a readable HDF5 file ({detail})") from None
    try:
        with handle:
            yield handle
    except InputError as error:
        raise error.within(str(path)) from None
    except OSError as error:
        raise InputError(str(path), f"cannot be read: {error}") from None


@contextmanager
def atomic_output(path: str | Path) -> Iterator[h5py.File]:
    """Write an HDF5 file atomically: a temporary file, renamed into place on success.

    The temporary file lives in the destination's directory (so the rename is atomic) and is
    removed on any exception; an existing file at ``path`` is replaced only on success. The
    result gets the permissions of an ordinary new file (``0o666`` less the umask), not the
    private ``0o600`` of a temporary file.

    Raises
    ------
    InputError
        If the directory does not exist or cannot be written, or ``path`` is a directory.
    """
    path = Path(path)
    directory = path.parent
    if not directory.is_dir():
        raise InputError(str(path), f"output directory {directory} does not exist")
    if path.is_dir():
        raise InputError(str(path), "is a directory, expected an output file name")
    try:
        descriptor, temporary = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=".tmp", dir=directory
        )
    except OSError as error:
        raise InputError(str(path), f"cannot write in {directory}: {error.strerror}") from None
    os.close(descriptor)
    try:
        with h5py.File(temporary, "w") as handle:
            yield handle
        os.chmod(temporary, _new_file_mode())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _new_file_mode() -> int:
    """``0o666`` less the process umask: the mode ``open(path, "w")`` would give.

    The umask can only be read by setting it, so it is set and restored (not thread-safe).
    """
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def require_group(parent: h5py.Group, name: str) -> h5py.Group:
    """The group ``parent[name]``; InputError naming it if it is missing or not a group."""
    node = _node(parent, name)
    if not isinstance(node, h5py.Group):
        raise InputError(f"{parent.name.rstrip('/')}/{name}", "is a dataset, expected a group")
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
        raise InputError(group.name, "is a dataset, expected a group")
    if name not in group:
        raise InputError(f"{group.name.rstrip('/')}/{name}", "is missing")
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
        raise InputError(where, "is a group, expected a dataset")
    if node.ndim != ndim:
        raise InputError(where, f"has shape {node.shape}, expected a {ndim}-D array")
    if node.dtype.kind not in ("iu" if kind == "i" else "iuf"):
        expected = "integers" if kind == "i" else "numbers"
        raise InputError(where, f"has type {node.dtype}, expected {expected}")
    try:
        data = np.asarray(node[()], dtype=np.int64 if kind == "i" else np.float64)
    except OSError as error:
        raise InputError(where, f"cannot be read: {error}") from None
    require_finite(data, where)
    return data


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
        raise InputError(f"{group.name.rstrip('/')}/{name}", "expected a 1-D array of strings")
    try:
        return tuple(str(v) for v in node.asstr()[()])
    except UnicodeDecodeError:
        raise InputError(f"{group.name.rstrip('/')}/{name}", "is not UTF-8 text") from None


def read_attribute(group: h5py.Group, name: str, default: Any = None) -> Any:
    """An attribute of ``group``, or ``default`` (InputError if absent and no default)."""
    if name in group.attrs:
        try:
            value = group.attrs[name]
            return value.decode() if isinstance(value, bytes) else value
        except (OSError, UnicodeDecodeError):
            raise InputError(f"{group.name.rstrip('/')}/@{name}", "cannot be read") from None
    if default is None:
        raise InputError(f"{group.name.rstrip('/')}/@{name}", "is missing")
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
        raise InputError(f"{where}/@shape", f"is {raw.tolist()}, expected two integers >= 0")
    shape = (int(raw[0]), int(raw[1]))
    data = read_array(node, "data", 1)
    indices = read_array(node, "indices", 1, "i")
    indptr = read_array(node, "indptr", 1, "i")
    if indptr.size != shape[0] + 1 or indptr[0] != 0 or np.any(np.diff(indptr) < 0):
        raise InputError(f"{where}/indptr", f"is not a CSR row pointer for {shape[0]} rows")
    if indptr[-1] != data.size or indices.size != data.size:
        raise InputError(where, "data, indices and indptr disagree in length")
    if indices.size and (indices.min() < 0 or indices.max() >= shape[1]):
        raise InputError(f"{where}/indices", f"has a column index outside [0, {shape[1]})")
    return sp.csr_array((data, indices, indptr), shape=shape)


def write_matrix(group: h5py.Group, name: str, A: Matrix) -> None:
    """Write a matrix dense, or as a CSR group if it is sparse."""
    if sp.issparse(A):
        A = sp.csr_array(A)
        sub = group.create_group(name)
        sub.attrs["shape"] = np.asarray(A.shape, dtype=np.int64)
        sub.create_dataset("data", data=np.asarray(A.data, dtype=np.float64))
        sub.create_dataset("indices", data=np.asarray(A.indices, dtype=np.int64))
        sub.create_dataset("indptr", data=np.asarray(A.indptr, dtype=np.int64))
    else:
        group.create_dataset(name, data=np.asarray(A, dtype=np.float64))


def write_labels(group: h5py.Group, name: str, labels: tuple[str, ...]) -> None:
    """Write a 1-D UTF-8 string dataset (nothing if ``labels`` is empty)."""
    if labels:
        group.create_dataset(name, data=list(labels), dtype=h5py.string_dtype())
