"""The one atomic writer behind every output recla writes: HDF5, text, JSON, figures, folders.

An output is built under a temporary name beside its destination (so that the final rename is
atomic on the same file system) and renamed into place only when it is complete. On any error
or interrupt the temporary file or folder is removed, and an existing output is left as it was.
A finished file gets the permissions of an ordinary new file, ``0o666`` less the umask (a
temporary file would otherwise keep the private ``0o600`` of :func:`tempfile.mkstemp`); a
finished folder gets ``0o777`` less the umask.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from recla.errors import InputError


def _umask() -> int:
    """The process umask. It can only be read by setting it, so it is set and restored (not
    thread-safe)."""
    umask = os.umask(0)
    os.umask(umask)
    return umask


def new_file_mode() -> int:
    """``0o666`` less the umask: the mode ``open(path, "w")`` would give."""
    return 0o666 & ~_umask()


def _check_destination(path: Path, folder: bool) -> None:
    if not path.parent.is_dir():
        raise InputError(f"output directory {path.parent} does not exist", file=str(path))
    if folder and path.exists() and not path.is_dir():
        raise InputError("is a file, expected an output folder", file=str(path))
    if not folder and path.is_dir():
        raise InputError("is a directory, expected an output file name", file=str(path))


def _unwritable(path: Path, error: OSError) -> InputError:
    return InputError(f"cannot write in {path.parent}: {error.strerror}", file=str(path))


@contextmanager
def atomic_file(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s content to; rename it into place on success.

    Raises
    ------
    InputError
        If the directory does not exist or cannot be written, or ``path`` is a directory.
    """
    path = Path(path)
    _check_destination(path, folder=False)
    try:
        descriptor, name = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=".tmp", dir=path.parent
        )
    except OSError as error:
        raise _unwritable(path, error) from None
    os.close(descriptor)
    temporary = Path(name)
    try:
        yield temporary
        os.chmod(temporary, new_file_mode())
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


@contextmanager
def atomic_folder(path: str | Path) -> Iterator[Path]:
    """Yield a temporary folder to build ``path`` in; rename it into place on success.

    An existing folder at ``path`` is replaced only when the new one is complete: it is moved
    aside, the new folder renamed into place, and the old one removed.
    """
    path = Path(path)
    _check_destination(path, folder=True)
    try:
        temporary = Path(
            tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        )
    except OSError as error:
        raise _unwritable(path, error) from None
    try:
        yield temporary
        os.chmod(temporary, 0o777 & ~_umask())
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".old", dir=path.parent))
            os.replace(path, old / path.name)
            os.replace(temporary, path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(temporary, path)
    finally:
        if temporary.exists():
            shutil.rmtree(temporary, ignore_errors=True)


def write_text(path: str | Path, text: str) -> None:
    """Write a UTF-8 text file atomically."""
    with atomic_file(path) as temporary:
        temporary.write_text(text, encoding="utf-8")


def write_json(path: str | Path, data: Any) -> None:
    """Write JSON atomically, indented for reading."""
    write_text(path, json.dumps(data, indent=2) + "\n")
