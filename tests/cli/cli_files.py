"""What the ``recla`` command tests share: running the command in this process, the beam
demonstration's input files, and small edits of HDF5 files for bad or unusual inputs."""

from __future__ import annotations

import contextlib
import io
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path

import h5py
import numpy as np

from recla.cli.main import main
from recla.demos import beam
from recla.demos.beam_report import write_inputs
from recla.io.models import write_main

DT = 1e-2
INPUTS = ("beam_b.h5", "beam_a.fe.h5", "beam_a_stiff.fe.h5", "beam_a.h5", "beam_a_stiff.h5")


def run(argv: Sequence[str | Path]) -> tuple[int, str, str]:
    """``recla ARGV`` in this process: exit status, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


def run_ok(argv: Sequence[str | Path]) -> str:
    status, out, err = run(argv)
    assert (status, err) == (0, ""), err
    return out


def write_demo_inputs(out: Path) -> Path:
    """The demonstration's input files in ``out``, with a coarse load case."""
    assert {p.name for p in write_inputs(out)} == set(INPUTS)
    write_main(out / "beam_b.h5", beam.main_structure(dt=DT))
    return out


def copy_inputs(src: Path, dst: Path) -> None:
    for name in INPUTS:
        shutil.copy(src / name, dst / name)


def reduce_and_cla7(d: Path) -> dict[str, str]:
    """``reduce`` the spacecraft to ``sc.h5`` and run ``cla --modes 7`` into ``cla7.h5`` in
    ``d`` (which holds the inputs); each command's stdout."""
    return {
        "sc.h5": run_ok(["reduce", d / "beam_a.fe.h5", "-o", d / "sc.h5"]),
        "cla7.h5": run_ok(["cla", d / "beam_b.h5", d / "sc.h5", "-o", d / "cla7.h5",
                           "--modes", "7"]),
    }


Edit = Callable[[h5py.File], None]


def edited(src: Path, dst: Path, edit: Edit) -> Path:
    """A copy of ``src`` at ``dst`` with ``edit`` applied."""
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def set_to(name: str, change: Callable[[np.ndarray], np.ndarray]) -> Edit:
    """The edit that replaces dataset ``name`` by ``change`` of it."""
    def edit(f: h5py.File) -> None:
        value = change(f[name][()])
        del f[name]
        f[name] = value
    return edit


def deleted(name: str) -> Edit:
    """The edit that deletes dataset ``name``."""
    def edit(f: h5py.File) -> None:
        del f[name]
    return edit
