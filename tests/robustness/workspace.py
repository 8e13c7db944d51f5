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

import h5py
import scipy.sparse as sp
from nastran_files import stage_nastran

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
    full re-run CLA and ``cla_full.h5`` the full original CLA. The real Nastran files
    (:func:`nastran_files.stage_nastran`: ``outboard.op4``, ``.asm``, ``.pch``,
    ``nas2cam.op2``, ``.op4``, ``toes.toml``, ``toes_ffns.mat``), ``ob.h5``, the outboard
    imported with its geometry, and ``ib.h5``, the inboard with the spec's loads, complete
    the set.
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
    nastran = stage_nastran(folder)
    done = run(["import", "cb", nastran["outboard.op4"], "--asm", nastran["outboard.asm"],
                "--pch", nastran["outboard.pch"], "--units", "kg-mm-s", "-o", folder / "ob.h5"])
    assert done.status == 0, done.stderr
    done = run(["import", "main", folder / "nas2cam.op2", "--se", "101", "--units", "kg-mm-s",
                "--loads", nastran["toes.toml"], "-o", folder / "ib.h5"])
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


# --------------------------------------------------------------------------- the rule of a run


def edit(path: Path, change: Any) -> Path:
    """Apply ``change`` to the HDF5 file ``path`` opened for writing; return the path."""
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def replace(name: str, value: Any) -> Any:
    """An edit that replaces the dataset ``name`` by ``value``."""
    def change(f: h5py.File) -> None:
        del f[name]
        f[name] = value
    return change


def refused(d: Path, argv: Sequence[Any], *expected: str) -> str:
    """Run ``recla argv`` in ``d`` and hold the refusal to the rule (exit 2, one error line
    naming what is expected, nothing on stdout, no traceback, the folder ``d`` unchanged:
    no output, no temporary, the inputs as they were); return the error line."""
    before = snapshot(d)
    outcome = run([str(a) for a in argv])
    assert outcome.status == 2, outcome.stderr
    assert outcome.stdout == ""
    assert len(outcome.error_lines) == 1, outcome.stderr
    line = outcome.error_lines[0]
    assert line.startswith(f"recla {command_name(argv)}: error: "), line
    assert "Traceback" not in outcome.stderr
    for part in expected:
        assert part.format(d=d) in line, line
    assert snapshot(d) == before
    return line


def command_name(argv: Sequence[Any]) -> str:
    """How ``recla`` names the command of ``argv`` in its messages (``import cb``, ``peaks``)."""
    return " ".join(str(a) for a in argv[:2]) if str(argv[0]) == "import" else str(argv[0])


def answered(argv: Sequence[Any]) -> Outcome:
    """Run ``recla argv``; require exit 0 and no error line."""
    outcome = run([str(a) for a in argv])
    assert outcome.status == 0 and not outcome.error_lines, outcome.stderr
    return outcome
