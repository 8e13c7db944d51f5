"""Real Nastran files for the robustness tests, and small corrupted copies of them.

pyyeti ships the files of its CLA tutorial: the outboard's EXTSEOUT set (``outboard.op4``,
``.asm``, ``.pch``) and the NAS2CAM system run with the outboard as superelement 101
(``nas2cam.op2``/``.op4``), with the TOES forcing functions (``toes_ffns.mat``).
:func:`stage_nastran` copies them into a test's folder with a valid load spec; the ``op4_*``
helpers write changed copies of an OUTPUT4 file through pyyeti's writer.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyyeti
from pyyeti.nastran import op4

DATA = Path(pyyeti.__file__).parent / "tests"
D20 = DATA / "cla_test_data_2020"
CSUPER = DATA / "nas2cam_csuper"

TOES_DOFS = [[8, 1], [8, 2], [24, 1], [24, 3]]

SPEC = """\
outputs = [[8, 1]]
[histories.mat]
file = "toes_ffns.mat"
time = "t"
values = "ffns"
[cases.toes]
history = "mat"
rows = [0, 2]
scale = [1.0, 0.1, 1.0, 0.1]
dofs = [[8, 1], [8, 2], [24, 1], [24, 3]]
"""
"""A valid load spec on the inboard: TOES cases 1 and 3 at the tutorial's DOFs. The required
``dofs`` comes last, so that no part of it cut at a byte is a valid spec of other loads (the
fuzzer cuts it: each cut must be refused)."""

FILES = ("outboard.op4", "outboard.asm", "outboard.pch", "nas2cam.op2", "nas2cam.op4",
         "toes_ffns.mat")


def stage_nastran(folder: Path) -> dict[str, Path]:
    """Copy the Nastran files into ``folder`` and write ``toes.toml``; return them by name."""
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name in FILES:
        out[name] = folder / name
        shutil.copy(D20 / name, out[name])
    out["toes.toml"] = folder / "toes.toml"
    out["toes.toml"].write_text(SPEC)
    return out


def op4_matrices(path: Path = D20 / "outboard.op4") -> dict[str, np.ndarray]:
    """Every matrix of an OUTPUT4 file, by its (lower-case) name."""
    return {name: np.array(value) for name, value in op4.read(str(path)).items()}


def op4_variant(path: Path, change: Callable[[dict[str, np.ndarray]], None],
                source: Path = D20 / "outboard.op4") -> Path:
    """Write ``source``'s matrices, changed in place by ``change``, as the OUTPUT4 ``path``."""
    mats = op4_matrices(source)
    change(mats)
    op4.write(str(path), mats)
    return path


def op4_eight_digits(path: Path, single: bool = False,
                     source: Path = D20 / "outboard.op4") -> Path:
    """``source`` as an ASCII OUTPUT4 file at 8 significant digits, as Nastran's formatted
    OUTPUT4 writes them; with ``single`` its mass and stiffness headers say single precision
    (matrix type 1), as Nastran's single-precision output does."""
    op4.write(str(path), op4_matrices(source), binary=False, digits=8)
    if single:
        lines = path.read_text().splitlines(keepends=True)
        header = re.compile(r"^(\s*\d+\s+\d+\s+\d+\s+)2((?:KXX|MXX)\s)")
        path.write_text("".join(header.sub(r"\g<1>1\g<2>", line) for line in lines))
    return path


def pair_of(folder: Path, op2: Path, op4_file: Path, stem: str = "nas2cam") -> Path:
    """A NAS2CAM basename in ``folder`` whose ``.op2`` and ``.op4`` are copies of the given
    files (possibly of different runs)."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(op2, folder / f"{stem}.op2")
    shutil.copy(op4_file, folder / f"{stem}.op4")
    return folder / stem
