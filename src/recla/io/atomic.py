"""The one atomic writer behind every output recla writes: HDF5, text, JSON, figures, folders.

An output is built under a temporary name beside its destination (so that the final rename is
atomic on the same file system) and renamed into place only when it is complete. On any error
or interrupt the temporary file or folder is removed, and an existing output is left as it was.
A finished file gets the permissions of an ordinary new file, ``0o666`` less the umask (a
temporary file would otherwise keep the private ``0o600`` of :func:`tempfile.mkstemp`); a
finished folder gets ``0o777`` less the umask.

Interrupts
----------
Cleanup runs in ``finally`` blocks, so it needs the interrupt to arrive as an exception:
Python turns SIGINT into :class:`KeyboardInterrupt`, and the ``recla`` command installs a
SIGTERM handler that raises too (:mod:`recla.cli.main`). The swap of an existing folder for a
new one runs with SIGINT and SIGTERM held back, so that no interrupt finds the destination
missing; a signal held back is delivered as soon as the swap is done.

Test hook
---------
The environment variable ``RECLA_TEST_HOOK`` makes a writer stop at a named point, so that a
test can interrupt a real process at a known moment instead of racing it. Its value is
``POINT:ACTION`` (several separated by commas), where POINT is one of :data:`HOOK_POINTS` and
ACTION is ``SIGINT`` or ``SIGTERM`` (the process signals itself there) or ``pause`` (it prints
``recla: test hook: paused at POINT`` on stderr and waits up to a minute for a signal). It is a
test hook only: unset, it costs one dictionary look-up per point.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from recla.errors import InputError

HOOK_POINTS = (
    "created", "hdf5-open", "hdf5-written", "complete",
    "folder-created", "folder-complete", "folder-swap", "together-complete",
)
"""Where ``RECLA_TEST_HOOK`` can stop a writer. A file: its temporary exists (``created``); an
HDF5 temporary is open, before its first dataset (``hdf5-open``) and after its last, before it
is closed (``hdf5-written``); the content is complete, before the rename (``complete``). A
folder: its temporary exists (``folder-created``), is complete (``folder-complete``), the old
folder has been moved aside (``folder-swap``, with signals held back: use a signal action
there, not ``pause``). Several outputs written as one (:func:`together`): every temporary is
complete, before the first rename (``together-complete``). Files written inside a folder pass
the file points too."""

_HOOK_VARIABLE = "RECLA_TEST_HOOK"


def checkpoint(point: str) -> None:
    """Act on ``RECLA_TEST_HOOK`` at ``point`` (see the module docstring); else nothing."""
    spec = os.environ.get(_HOOK_VARIABLE)
    if not spec:
        return
    for entry in spec.split(","):
        where, _, action = entry.strip().partition(":")
        if where != point:
            continue
        if action in ("SIGINT", "SIGTERM"):
            os.kill(os.getpid(), getattr(signal, action))
            time.sleep(0.01)  # the handler runs between bytecodes; give it the chance here
        elif action == "pause":
            print(f"recla: test hook: paused at {point}", file=sys.stderr, flush=True)
            deadline = time.monotonic() + 60.0
            while time.monotonic() < deadline:
                time.sleep(0.01)


HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals a swap or a cleanup holds back."""


@contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back in the block (main thread); deliver the first after it.

    While the block runs their handlers only record them. (Blocking them with
    ``pthread_sigmask`` is not enough: the kernel hands a signal sent to the process to any
    thread that does not block it, a BLAS or tqdm thread, and Python then runs its handler in
    the main thread all the same.) The recorded signal is raised again once the previous
    handlers are back, so it ends the command as it would have, just after the block.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def record(signum: int, _frame: object) -> None:
        pending.append(signum)

    previous = {s: signal.signal(s, record) for s in HELD_SIGNALS}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
        if pending:
            signal.raise_signal(pending[0])


def _umask() -> int:
    """The process umask. It can only be read by setting it, so it is set and restored (not
    thread-safe)."""
    umask = os.umask(0)
    os.umask(umask)
    return umask


def new_file_mode() -> int:
    """``0o666`` less the umask: the mode ``open(path, "w")`` would give."""
    return 0o666 & ~_umask()


def check_destination(path: str | Path, folder: bool = False) -> None:
    """Raise InputError unless ``path`` can be written as a file (or a ``folder``): its
    directory exists and it is not a folder (a file). Writers check it; a command checks it
    first, to fail before it computes."""
    path = Path(path)
    if not path.parent.is_dir():
        raise InputError(f"output directory {path.parent} does not exist", file=str(path))
    if folder and path.exists() and not path.is_dir():
        raise InputError("is a file, expected an output folder", file=str(path))
    if not folder and path.is_dir():
        raise InputError("is a directory, expected an output file name", file=str(path))


def _unwritable(path: Path, error: OSError) -> InputError:
    return InputError(f"cannot write in {path.parent}: {error.strerror}", file=str(path))


class Together:
    """Several outputs committed as one (:func:`together`): the temporaries written so far,
    renamed into place together at the end."""

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path, bool]] = []  # (temporary, destination, folder)

    def defer(self, temporary: Path, path: Path, folder: bool) -> None:
        """Rename ``temporary`` to ``path`` when the group commits (removed if it fails)."""
        self._pending.append((temporary, path, folder))

    def holds(self, temporary: Path) -> bool:
        """Whether ``temporary`` waits for the group's commit."""
        return any(t == temporary for t, _, _ in self._pending)

    def commit(self) -> None:
        """Rename every pending temporary into place, signals held back."""
        checkpoint("together-complete")
        with _signals_held():
            for temporary, path, folder in self._pending:
                (_install_folder if folder else os.replace)(temporary, path)
            self._pending.clear()

    def discard(self) -> None:
        """Remove every pending temporary (after a failure; nothing is left after a commit)."""
        with _signals_held():
            for temporary, _, folder in self._pending:
                if folder:
                    shutil.rmtree(temporary, ignore_errors=True)
                else:
                    temporary.unlink(missing_ok=True)
            self._pending.clear()


@contextmanager
def together() -> Iterator[Together]:
    """Write several outputs (files and folders) as one: pass the group to each
    :func:`atomic_file` or :func:`atomic_folder` (``group=``); each is complete before any is
    renamed into place, and the renames run with SIGINT and SIGTERM held back, so a failure or
    an interrupt while they are written leaves every output as it was, and a success writes
    them all. (A rename that fails part-way, which the destination checks made first make
    unlikely, leaves the outputs renamed before it: several renames are not one atomic step.)

    ::

        with together() as group:
            write_text("peaks.csv", peaks, group=group)
            write_text("envelope.csv", envelope, group=group)
    """
    group = Together()
    try:
        yield group
        group.commit()
    finally:
        group.discard()


@contextmanager
def atomic_file(path: str | Path, group: Together | None = None) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s content to; rename it into place on success
    (or, in a ``group``, when the group commits: :func:`together`).

    Raises
    ------
    InputError
        If the directory does not exist or cannot be written, or ``path`` is a directory.
    """
    path = Path(path)
    check_destination(path, folder=False)
    with _signals_held():  # an interrupt between mkstemp and the try would leak the file
        try:
            descriptor, name = tempfile.mkstemp(
                prefix=f".{path.name}.", suffix=".tmp", dir=path.parent
            )
        except OSError as error:
            raise _unwritable(path, error) from None
        os.close(descriptor)
    temporary = Path(name)
    try:
        checkpoint("created")
        yield temporary
        checkpoint("complete")
        os.chmod(temporary, new_file_mode())
        if group is not None:
            group.defer(temporary, path, folder=False)
        else:
            os.replace(temporary, path)
    finally:
        if group is None or not group.holds(temporary):
            with _signals_held():  # a second interrupt does not stop the cleanup
                temporary.unlink(missing_ok=True)


def _install_folder(temporary: Path, path: Path) -> None:
    """Rename the complete folder ``temporary`` to ``path``, replacing an existing folder
    (moved aside first, removed after). Call with signals held."""
    if path.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".old", dir=path.parent))
        os.replace(path, old / path.name)
        checkpoint("folder-swap")
        os.replace(temporary, path)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(temporary, path)


@contextmanager
def atomic_folder(path: str | Path, group: Together | None = None) -> Iterator[Path]:
    """Yield a temporary folder to build ``path`` in; rename it into place on success (or, in
    a ``group``, when the group commits: :func:`together`).

    An existing folder at ``path`` is replaced only when the new one is complete: it is moved
    aside, the new folder renamed into place, and the old one removed.
    """
    path = Path(path)
    check_destination(path, folder=True)
    with _signals_held():
        try:
            temporary = Path(
                tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            )
        except OSError as error:
            raise _unwritable(path, error) from None
    try:
        checkpoint("folder-created")
        yield temporary
        checkpoint("folder-complete")
        os.chmod(temporary, 0o777 & ~_umask())
        if group is not None:
            group.defer(temporary, path, folder=True)
        else:
            with _signals_held():
                _install_folder(temporary, path)
    finally:
        if group is None or not group.holds(temporary):
            with _signals_held():
                if temporary.exists():
                    shutil.rmtree(temporary, ignore_errors=True)


def write_text(path: str | Path, text: str, group: Together | None = None) -> None:
    """Write a UTF-8 text file atomically (in ``group``: see :func:`together`)."""
    with atomic_file(path, group) as temporary:
        temporary.write_text(text, encoding="utf-8")


def write_json(path: str | Path, data: Any) -> None:
    """Write JSON atomically, indented for reading."""
    write_text(path, json.dumps(data, indent=2) + "\n")
