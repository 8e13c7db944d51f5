"""Valid input files for the robustness tests, and running ``recla`` on them in-process.

The beam demonstration's models with a coarse load case (101 samples): every command runs on
them in a fraction of a second. :func:`build` writes them once per session; each test case
copies the files it needs into a fresh folder (:func:`stage`), so that a case that corrupts a
file or leaves something behind cannot affect another.
"""

from __future__ import annotations

import contextlib
import io
import shutil
import signal
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import scipy.sparse as sp

from recla.cli.main import main
from recla.demos import beam
from recla.io.hdf5 import sha256
from recla.io.models import write_fe_component, write_main

DT = 1e-2
"""The load case's time step (s): 101 samples."""

HANG_SECONDS = 60.0
"""A run longer than this is a hang (every valid case runs in well under a second)."""


def build(folder: Path) -> dict[str, Path]:
    """Write the valid inputs and the outputs that other commands read; return them by name.

    ``fe.h5``, ``fe_stiff.h5`` (dense) and ``fe_sparse.h5`` (CSR) are FE component files;
    ``sc.h5`` and ``sc_stiff.h5`` their reductions (2 % damping); ``lv.h5`` and
    ``lv_sparse.h5`` the main structure; ``cla.h5`` the CLA package at 5 + 8 modes with
    residual flexibility; ``result.h5`` a conversion reanalysis of it, ``reference.h5`` the
    full re-run CLA and ``cla_full.h5`` the full original CLA.
    """
    folder.mkdir(parents=True, exist_ok=True)
    lv = beam.main_structure(dt=DT)
    write_main(folder / "lv.h5", lv)
    write_main(folder / "lv_sparse.h5", lv.with_(M=sp.csr_array(lv.M), K=sp.csr_array(lv.K)))
    fe = beam.component_fe(1.0)
    write_fe_component(folder / "fe.h5", fe)
    write_fe_component(folder / "fe_stiff.h5", beam.component_fe(beam.STIFFNESS_CHANGE))
    write_fe_component(folder / "fe_sparse.h5",
                       fe.with_(M=sp.csr_array(fe.M), K=sp.csr_array(fe.K)))
    steps = [
        ["reduce", "fe.h5", "-o", "sc.h5", "--zeta", "0.02"],
        ["reduce", "fe_stiff.h5", "-o", "sc_stiff.h5", "--zeta", "0.02"],
        ["cla", "lv.h5", "sc.h5", "-o", "cla.h5", "--modes", "13", "--residual-flexibility"],
        ["reanalyze", "cla.h5", "sc_stiff.h5", "-o", "result.h5", "--method", "conversion"],
        ["cla", "lv.h5", "sc_stiff.h5", "-o", "reference.h5"],
        ["cla", "lv.h5", "sc.h5", "-o", "cla_full.h5"],
    ]
    for step in steps:
        done = run([folder / a if a.endswith(".h5") else a for a in step])
        assert done.status == 0, done.stderr
    return {p.name: p for p in folder.iterdir()}


_SHARED: dict[str, dict[str, Path]] = {}


def shared(factory: Any) -> dict[str, Path]:
    """The valid files, built once per session (``factory`` is pytest's tmp_path_factory).
    Tests copy them (:func:`stage`) and never change them."""
    if "files" not in _SHARED:
        _SHARED["files"] = build(factory.mktemp("valid"))
    return _SHARED["files"]


def stage(files: Mapping[str, Path], names: Sequence[str], folder: Path) -> dict[str, Path]:
    """Copy the named workspace files into ``folder``; return the copies by name."""
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name in names:
        out[name] = folder / name
        shutil.copy(files[name], out[name])
    return out


@dataclass(frozen=True)
class Outcome:
    """One run of ``recla``: its exit status, stdout and stderr."""

    argv: tuple[str, ...]
    status: int
    stdout: str
    stderr: str

    @property
    def error_lines(self) -> list[str]:
        """The stderr lines that are not warnings."""
        return [line for line in self.stderr.splitlines()
                if not line.startswith("recla: warning: ")]

    @property
    def warnings(self) -> list[str]:
        """The warning lines on stderr."""
        return [line for line in self.stderr.splitlines() if line.startswith("recla: warning: ")]


class Hang(BaseException):
    """A run took longer than :data:`HANG_SECONDS` (a BaseException: the CLI lets it through)."""


@contextlib.contextmanager
def _deadline(seconds: float) -> Iterator[None]:
    def expire(_signum: int, _frame: Any) -> None:
        raise Hang(f"no answer after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run(argv: Sequence[str | Path], seconds: float = HANG_SECONDS) -> Outcome:
    """``recla ARGV`` in this process, every warning shown, within ``seconds``."""
    out, err = io.StringIO(), io.StringIO()
    argv = tuple(str(a) for a in argv)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.simplefilter("error", RuntimeWarning)  # numpy's complaints are bugs here
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), _deadline(seconds):
            status = main(list(argv))
    return Outcome(argv=argv, status=status, stdout=out.getvalue(), stderr=err.getvalue())


def snapshot(folder: Path) -> dict[str, str]:
    """Every entry under ``folder`` (hidden ones included) with its SHA-256."""
    return {str(p.relative_to(folder)): sha256(p) if p.is_file() else "dir"
            for p in sorted(folder.rglob("*"))}
