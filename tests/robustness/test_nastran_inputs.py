"""``recla import cb`` and ``recla import main`` on corrupted copies of real Nastran files.

Every refusal goes through :func:`workspace.refused`: exit 2, one error line naming the file
(and the OUTPUT4 matrix or the spec's key) and the property at fault, nothing on stdout, no
traceback, no output or temporary left, the inputs unchanged. Nastran's own precisions
(8 significant digits, single precision) are accepted: the latter with a warning naming the
file and its matrices.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from nastran_files import (
    CSUPER,
    D20,
    SPEC,
    op4_eight_digits,
    op4_variant,
    pair_of,
    stage_nastran,
)
from workspace import answered, refused


@pytest.fixture
def d(tmp_path) -> Path:
    stage_nastran(tmp_path)
    return tmp_path


def _import_cb(d: Path, op4_file: Path | str = "outboard.op4", asm: str | None = "outboard.asm",
               pch: str | None = "outboard.pch", out: str = "ob.h5") -> list[object]:
    argv: list[object] = ["import", "cb", d / op4_file]
    argv += ["--asm", d / asm] if asm else []
    argv += ["--pch", d / pch] if pch else []
    return [*argv, "-o", d / out]


def _with_asm_and_pch(d: Path, stem: str) -> None:
    """The outboard's .asm and .pch beside ``stem.op4`` (the .asm reads its .pch's EXTRN)."""
    for suffix in (".asm", ".pch"):
        shutil.copy(d / f"outboard{suffix}", d / f"{stem}{suffix}")


# --------------------------------------------------------------------------- import cb: matrices


def _nan(m): m["kxx"][3, 3] = np.nan
def _asymmetric(m): m["kxx"][0, 40] += 1e-2 * np.abs(m["kxx"]).max()
def _complex(m): m["kxx"] = m["kxx"].astype(complex)
def _no_mass(m): del m["mxx"]
def _mode_mass(m): m["mxx"][-1, -1] = 1.5
def _coupled_modes(m): m["kxx"][-1, -2] = m["kxx"][-2, -1] = 1e-3 * np.abs(m["kxx"]).max()
def _mode_on_boundary(m): m["kxx"][-1, 0] = m["kxx"][0, -1] = 1e-3 * np.abs(m["kxx"]).max()
def _short_mug1(m): m["mug1"] = m["mug1"][:, :-1]
def _negative_damping(m): m["bxx"] = np.diag(np.r_[np.zeros(24), -np.ones(22)])


@pytest.mark.parametrize(("change", "expected"), [
    (_nan, "bad.op4:kxx: contains NaN or infinite values"),
    (_asymmetric, "bad.op4:kxx: is not symmetric"),
    (_complex, "bad.op4:kxx: is complex128, expected real numbers"),
    (_no_mass, "bad.op4: holds none of the matrices mxx, maa"),
    (_mode_mass, "bad.op4:mxx: modes are not mass-normalised: max|M_qq - I| = 0.5"),
    (_coupled_modes, "bad.op4:kxx: K_qq is not diagonal"),
    (_mode_on_boundary, "bad.op4:kxx: K_qb is not zero"),
    (_short_mug1, "bad.op4:mug1: has shape (156, 45), expected 46 columns"),
    (_negative_damping, "bad.op4:bxx: holds the damping ratio -0.048"),
], ids=["NaN", "asymmetric", "complex", "no mass", "mode mass", "coupled modes",
        "mode on boundary", "mug1 columns", "negative damping"])
def test_import_cb_names_the_op4_matrix_at_fault(d, change, expected):
    """Each check of the CB set names the OUTPUT4 matrix it read (not recla's /K), and a
    wrong mode mass is the matrix's fault, not a wrong n_modes: the .asm gives the b-set."""
    op4_variant(d / "bad.op4", change)
    _with_asm_and_pch(d, "bad")
    line = refused(d, _import_cb(d, "bad.op4", "bad.asm", "bad.pch"), f"{d}/{expected}")
    assert "@n_modes" not in line


@pytest.mark.parametrize("cut", [0, 100, 5000, 100_000, 213_000])
def test_a_truncated_op4_is_refused_in_a_few_words(d, cut):
    os.truncate(d / "outboard.op4", cut)
    line = refused(d, _import_cb(d), "{d}/outboard.op4: is not a readable OUTPUT4 file")
    assert "unpack" not in line and "buffer" not in line


@pytest.mark.parametrize(("content", "expected"), [
    (b"", "is not a readable OUTPUT4 file"),
    (b"K = [1 0; 0 1]\n", "is not a readable OUTPUT4 file"),
    (b"\x89HDF\r\n\x1a\n", "is not a readable OUTPUT4 file"),
])
def test_a_foreign_op4_is_refused(d, content, expected):
    (d / "outboard.op4").write_bytes(content)
    refused(d, _import_cb(d), f"{{d}}/outboard.op4: {expected}")


def test_the_nas2cam_op4_is_not_a_cb_set(d):
    refused(d, _import_cb(d, "nas2cam.op4", asm=None, pch=None),
            "{d}/nas2cam.op4: is the OUTPUT4 file of a NAS2CAM system run, not an EXTSEOUT "
            "Craig-Bampton set (recla import main reads it)")


# --------------------------------------------------------------------------- import cb: .asm, .pch


def test_the_asm_of_another_superelement_is_refused(d):
    shutil.copy(CSUPER / "inboard.asm", d / "inboard.asm")
    shutil.copy(CSUPER / "inboard.pch", d / "inboard.pch")
    refused(d, _import_cb(d, asm="inboard.asm", pch=None),
            "{d}/inboard.asm: describes 32 a-set DOFs, with the EXTRN card of {d}/inboard.pch, "
            "but the matrices have 46")


def test_an_asm_without_its_pch_is_refused(d):
    (d / "alone").mkdir()
    shutil.move(d / "outboard.asm", d / "alone" / "outboard.asm")
    refused(d, _import_cb(d, asm="alone/outboard.asm", pch=None),
            "{d}/alone/outboard.asm: needs the .pch beside it ({d}/alone/outboard.pch) for its "
            "EXTRN card")


def test_an_asm_without_the_extrn_grids_is_refused(d):
    (d / "outboard.asm").write_text("$ nothing here\n")
    refused(d, _import_cb(d, pch=None),
            "{d}/outboard.asm: does not hold the grids of the EXTRN card of {d}/outboard.pch")


@pytest.mark.parametrize(("pch", "expected"), [
    ("another run's", "inboard.pch: DTI TUG1 labels 36 rows but mug1 has 156"),
    ("garbage", "bad.pch: has no readable DTI TUG1 card to label the 156 rows of mug1"),
    ("cut after TUG1", "bad.pch: has no readable DTI TEF1 card to label the 408 rows of mef1"),
])
def test_a_pch_that_cannot_label_the_rows_is_refused(d, pch, expected):
    """A .pch is given to label the recovery rows: one that cannot is refused, not ignored."""
    if pch == "another run's":
        shutil.copy(CSUPER / "inboard.pch", d / "inboard.pch")
        name = "inboard.pch"
    else:
        lines = (d / "outboard.pch").read_text().splitlines(keepends=True)
        (d / "bad.pch").write_text("garbage\n" if pch == "garbage" else "".join(lines[:84]))
        name = "bad.pch"
    line = refused(d, _import_cb(d, asm=None, pch=name), f"{d}/{expected}")
    assert "NoneType" not in line


def test_a_missing_input_is_named(d):
    refused(d, _import_cb(d, pch="nowhere.pch"), "{d}/nowhere.pch: no such file")
    refused(d, _import_cb(d, asm="."), f"{d}: is not a file")


# --------------------------------------------------------------------------- import cb: precision


def _component(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path) as f:
        return {key: f[key][()] for key in ("M", "K", "zeta", "recovery/atm/matrix",
                                              "boundary_xyz")}


def test_eight_digit_and_single_precision_op4_are_accepted(d):
    """Nastran's formatted OUTPUT4 (8 significant digits) imports, the CB check passing on
    what the analysis uses; the same file marked single precision imports to the same
    component with a warning that names the file and its matrices."""
    op4_eight_digits(d / "e8.op4")
    op4_eight_digits(d / "s8.op4", single=True)
    for stem in ("e8", "s8"):
        _with_asm_and_pch(d, stem)
    eight = answered(_import_cb(d, "e8.op4", "e8.asm", "e8.pch", out="e8.h5"))
    single = answered(_import_cb(d, "s8.op4", "s8.asm", "s8.pch", out="s8.h5"))
    answered(_import_cb(d, out="full.h5"))
    assert not eight.warnings
    assert single.warnings == [f"recla: warning: {d}/s8.op4: kxx, mxx: stored as float32, read "
                               "as float64 (the values keep float32's precision)"]
    full, e8, s8 = (_component(d / f"{n}.h5") for n in ("full", "e8", "s8"))
    for key in full:
        np.testing.assert_array_equal(s8[key], e8[key])
        scale = np.abs(full[key]).max()
        np.testing.assert_allclose(e8[key], full[key], rtol=0, atol=1e-7 * scale)
    assert "6 rigid-body modes" in answered(["check", d / "s8.h5"]).stdout


# --------------------------------------------------------------------------- import main


def _import_main(d: Path, *options: object, base: Path | None = None) -> list[object]:
    return ["import", "main", base or d / "nas2cam", "--se", "101", *options, "-o", d / "ib.h5"]


@pytest.mark.parametrize(("options", "expected"), [
    (("--se", "0"), "error: --se: is 0; expected the id of an upstream superelement"),
    (("--se", "102"), "error: {d}/nas2cam.op2: has no upstream superelement 102 (it has [101, 0])"),
    (("--zeta", "2"), "error: --zeta: is 2, expected a finite ratio in [0, 1)"),
    (("--zeta", "nan"), "error: --zeta: is nan, expected a finite ratio in [0, 1)"),
])
def test_import_main_options_are_named(d, options, expected):
    """An option's error names the option, and not the file the command would write."""
    se = [] if options[0] == "--se" else ["--se", "101"]
    line = refused(d, ["import", "main", d / "nas2cam", *se, *options, "-o", d / "ib.h5"],
                   expected)
    assert "ib.h5" not in line


@pytest.mark.parametrize(("first", "second"), [("op2", "op4"), ("op4", "op2")])
def test_an_op2_and_op4_of_different_runs_are_refused(d, first, second):
    """The csuper run's .op2 with the tutorial's .op4, and the reverse: one line, no
    pyyeti KeyError or IndexError."""
    files = {"op2": CSUPER / "nas2cam.op2", "op4": D20 / "nas2cam.op4"}
    if first == "op4":
        files = {"op2": D20 / "nas2cam.op2", "op4": CSUPER / "nas2cam.op4"}
    base = pair_of(d / "mixed", files["op2"], files["op4"])
    refused(d, _import_main(d, base=base),
            "{d}/mixed/nas2cam.op2: the pair holds no maa of the residual",
            "it and {d}/mixed/nas2cam.op4 are not of one NAS2CAM run")


@pytest.mark.parametrize(("which", "cut"), [("op2", 0), ("op2", 100), ("op2", 3000),
                                            ("op4", 100), ("op4", 300_000)])
def test_a_truncated_nas2cam_file_is_refused(d, which, cut):
    """The file of the pair that is cut is the one named."""
    os.truncate(d / f"nas2cam.{which}", cut)
    line = refused(d, _import_main(d), f"{{d}}/nas2cam.{which}: is not a readable NAS2CAM pair")
    assert "unpack" not in line


def test_a_lone_op2_names_the_missing_op4(d):
    os.remove(d / "nas2cam.op4")
    refused(d, _import_main(d, base=d / "nas2cam.op2"),
            "{d}/nas2cam.op4: no such file (NAS2CAM needs the .op2 and .op4 pair)")


def test_the_indefinite_main_warns_naming_the_file_written(d):
    """The residual less SE 101 is slightly indefinite on its own: a warning, naming the
    main-structure file being written, and the file is written."""
    outcome = answered(_import_main(d))
    assert outcome.warnings == [f"recla: warning: {d}/ib.h5:/M: is indefinite on its own: "
                                "eigenvalue -0.00204 against a largest of 202 (-1e-05 of it); "
                                "the coupled system is checked instead"]


# --------------------------------------------------------------------------- the load spec


def _spec(d: Path, text: str) -> list[object]:
    (d / "spec.toml").write_text(text)
    return _import_main(d, "--loads", d / "spec.toml")


SPEC_FAULTS = [
    ("[cases\n", "spec.toml: is not a TOML file (Expected ']'"),
    ("cases = 3\n", "spec.toml:cases: is an integer, expected a table"),
    (SPEC.replace("scale =", "scales ="), "spec.toml:cases.toes.scales: unknown key 'scales'"),
    (SPEC.replace("rows = [0, 2]", "row = 0.5"),
     "spec.toml:cases.toes.row: is a number (0.5), expected an integer"),
    (SPEC.replace("rows = [0, 2]", "rows = [0]\nrow = 1"),
     "spec.toml:cases.toes.rows: gives both rows and row; give one"),
    (SPEC.replace("rows = [0, 2]", "rows = [0, 0]"),
     "spec.toml:cases.toes.rows: repeats a row: [0, 0]"),
    (SPEC.replace("rows = [0, 2]", "rows = [0, 7]"),
     "spec.toml:cases.toes.rows: row 7 is outside [0, 7)"),
    (SPEC.replace("[[8, 1], [8, 2], [24, 1], [24, 3]]", "[8, 1]"),
     "spec.toml:cases.toes.dofs: entry 0 is 8, expected a [grid, component] pair"),
    (SPEC.replace("[24, 3]]", "[24, 7]]"),
     "spec.toml:cases.toes.dofs: entry 3 has component 7, expected 1-6"),
    (SPEC.replace("[24, 3]]", "[24, 1]]"),
     "spec.toml:cases.toes.dofs: names grid 24 component 1 twice"),
    (SPEC.replace("[24, 3]]", "[99999, 3]]"),
     "spec.toml:cases.toes.dofs: grid 99999 component 3 is not a main-structure DOF"),
    (SPEC.replace("[1.0, 0.1, 1.0, 0.1]", "[1.0]"),
     "spec.toml:cases.toes.scale: has 1 entries for 4 dofs"),
    (SPEC.replace("[1.0, 0.1, 1.0, 0.1]", "nan"),
     "spec.toml:cases.toes.scale: is nan, expected a finite number"),
    (SPEC.replace("[1.0, 0.1, 1.0, 0.1]", '"1"'),
     "spec.toml:cases.toes.scale: is text ('1'), expected a number"),
    (SPEC.replace("[1.0, 0.1, 1.0, 0.1]", "1e308"),
     "spec.toml:cases.toes: force (scale times history) contains"),
    (SPEC.replace('history = "mat"', 'history = "csv"'),
     "spec.toml:cases.toes.history: names no history 'csv'"),
    (SPEC.replace("[cases.toes]", '[cases."a/b"]'),
     "spec.toml:cases.a/b: is not a usable case name"),
    (SPEC.split("[cases.toes]")[0], "spec.toml:cases: defines no load case"),
    (SPEC.replace("outputs = [[8, 1]]", "outputs = [[8, 9]]"),
     "spec.toml:outputs: entry 0 has component 9"),
    (SPEC + '[cases.toes_1]\nhistory = "mat"\ndofs = [[8, 1]]\n',
     "spec.toml:cases.toes_1: defines the case 'toes_1' a second time"),
    (SPEC.replace('"toes_ffns.mat"', '"nowhere.mat"'), "nowhere.mat: no such file"),
    (SPEC.replace('values = "ffns"', 'values = "nope"'),
     "toes_ffns.mat: has no variable 'nope'"),
]


@pytest.mark.parametrize(("text", "expected"), SPEC_FAULTS,
                         ids=[f"spec{k}" for k in range(len(SPEC_FAULTS))])
def test_a_load_spec_fault_names_the_key(d, text, expected):
    """The spec is read strictly: each fault names the spec (or the history file) and the
    key at fault, and nothing numpy says gets through (a scale times a history beyond the
    float range is refused as such, not as an overflow)."""
    refused(d, _spec(d, text), f"{{d}}/{expected}")


CSV_FAULTS = [
    ("t,f\n0,1\n0.1,2\n0.3,3\n", "h.csv:/t: is not uniformly sampled"),
    ("t,f\n0,1\n0.1,x\n0.2,3\n", "h.csv: has a value that is not a number"),
    ("t,f\n0,1\n0.1\n0.2,3\n", "h.csv: line 3 has 1 values but the header names 2 columns"),
    ("t,f\n0,1\n0.1,nan\n0.2,3\n", "h.csv:/f: contains NaN or infinite value(s)"),
    ("t,t\n0,1\n0.1,2\n0.2,3\n", "h.csv: repeats a column name in its header"),
    ("t,f\n0,1\n", "h.csv: needs a header row and at least 2 samples"),
    ("t,f\n0.2,1\n0.1,2\n0,3\n", "h.csv:/t: is not increasing"),
    ("t,g\n0,1\n0.1,2\n0.2,3\n", "h.csv: has no column 'f'"),
]


@pytest.mark.parametrize(("body", "expected"), CSV_FAULTS,
                         ids=[f"csv{k}" for k in range(len(CSV_FAULTS))])
def test_a_csv_history_fault_names_the_file(d, body, expected):
    (d / "h.csv").write_text(body)
    spec = ('[histories.csv]\nfile = "h.csv"\ntime = "t"\nvalues = "f"\n'
            '[cases.csv]\nhistory = "csv"\ndofs = [[8, 1]]\n')
    refused(d, _spec(d, spec), f"{{d}}/{expected}")


def test_a_mat_file_given_as_csv_is_refused(d):
    shutil.copy(d / "toes_ffns.mat", d / "h.csv")
    spec = ('[histories.csv]\nfile = "h.csv"\ntime = "t"\nvalues = "f"\n'
            '[cases.csv]\nhistory = "csv"\ndofs = [[8, 1]]\n')
    refused(d, _spec(d, spec), "{d}/h.csv: is not a readable CSV file")
