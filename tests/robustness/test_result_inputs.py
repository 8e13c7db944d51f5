"""``recla check``, ``peaks``, ``report``, ``export`` and ``demo`` on bad inputs and options.

The files are the robustness workspace's (the beam flow, :mod:`workspace`) and a component
imported from pyyeti's real outboard. Every refusal goes through :func:`workspace.refused`
(exit 2, one line naming the file and dataset or the option, nothing on stdout, no traceback,
nothing left, the inputs unchanged). A side computation of the report (spectra, figures)
that fails on the data is left out with a warning naming the file and dataset, and the rest of
the report is written.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from workspace import answered, edit, refused, replace, shared, snapshot

from recla.report import build, loads


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    return shared(tmp_path_factory)


@pytest.fixture
def d(files, tmp_path) -> Path:
    """Copies of the beam flow's files and of ``ob.h5``, pyyeti's outboard imported (with
    geometry, units and ifl)."""
    for name in ("sc.h5", "lv.h5", "result.h5", "reference.h5", "cla.h5", "ob.h5"):
        shutil.copy(files[name], tmp_path / name)
    return tmp_path


def _dataset(path: Path, name: str) -> np.ndarray:
    with h5py.File(path) as f:
        return f[name][()]


# --------------------------------------------------------------------------- check


@pytest.mark.parametrize(("options", "expected"), [
    (("--reference", "nan", "0", "0"), "error: --reference: is (nan, 0, 0); expected three finite"),
    (("--reference", "0", "inf", "0"), "error: --reference: is (0, inf, 0)"),
    (("--free-modes", "0"), "error: --free-modes: is 0; expected a whole number of modes"),
    (("--free-modes", "-3"), "error: --free-modes: is -3"),
])
def test_check_options_are_named(d, options, expected):
    refused(d, ["check", d / "ob.h5", *options], expected)


def _frames_scaled(f: h5py.File) -> None:
    frames = f["boundary_frames"][()]
    frames[0] *= 2.0
    replace("boundary_frames", frames)(f)


def _ids_repeated(f: h5py.File) -> None:
    ids = f["boundary_ids"][()]
    ids[1] = ids[0]
    replace("boundary_ids", ids)(f)


def _ifl_stale(f: h5py.File) -> None:
    """The boundary forces of a 30 % stiffer K_bb: what cb.with_(K=1.3 * cb.K) left."""
    f["recovery/ifl/matrix_d"][...] = 1.3 * f["recovery/ifl/matrix_d"][()]


@pytest.mark.parametrize(("change", "expected"), [
    (_frames_scaled, "ob.h5:/boundary_frames: frame 0 (grid 3) is not orthonormal: "
                     "max|T^T T - I| = 3"),
    (_ids_repeated, "ob.h5:/boundary_ids: row 1 repeats grid 3 component 1 (row 0)"),
    (_ifl_stale, "ob.h5:/recovery/ifl/matrix_d: is not the boundary rows [0 K_bb] of /K"),
    (lambda f: f.attrs.__setitem__("n_modes", 21),
     "ob.h5:/@n_modes: is 21, but /zeta holds 22 ratios and the matrices hold 22 "
     "fixed-interface modes"),
    (lambda f: f["M"].__setitem__((0, 1), 0.5),
     "ob.h5:/M: is not symmetric"),
    (lambda f: f.__delitem__("K"), "ob.h5:/K: is missing"),
], ids=["frame scaled", "repeated id", "stale ifl", "n_modes", "asymmetric", "no K"])
def test_check_refuses_what_would_make_its_numbers_wrong(d, change, expected):
    """A scaled output frame or a boundary coordinate named twice would scale the rigid-body
    mass without a word; an ifl formed before a change of K recovers the old forces."""
    edit(d / "ob.h5", change)
    refused(d, ["check", d / "ob.h5"], f"{{d}}/{expected}")


@pytest.mark.parametrize("wrong", ["lv.h5", "result.h5"])
def test_check_of_another_kind_of_file_says_what_it_is(d, wrong):
    refused(d, ["check", d / wrong], f"{{d}}/{wrong}: is a ")


def test_check_of_a_package_reports_it_and_leaves_it_as_it_was(d):
    """A CLA package is the other file ``recla check`` reads (what it supports, before a
    reanalysis); like every command it leaves its input unchanged."""
    before = snapshot(d)
    answer = answered(["check", d / "cla.h5"])
    assert answer.stdout.startswith(f"# Package check: {d / 'cla.h5'}\n")
    assert snapshot(d) == before


def _rounded(a: np.ndarray, digits: int) -> np.ndarray:
    return np.vectorize(lambda v: float(f"{v:.{digits - 1}e}"))(a)


def test_check_of_float32_and_eight_digit_data_answers_with_the_same_mass(d):
    """What Nastran users hand over: M and K at 8 significant digits or in float32. The
    rigid-body mass and the six rigid-body modes are judged allowing for that precision; the
    float32 file is named in one warning."""
    answer = answered(["check", d / "ob.h5"]).stdout
    M, K = _dataset(d / "ob.h5", "M"), _dataset(d / "ob.h5", "K")
    shutil.copy(d / "ob.h5", d / "f32.h5")
    edit(d / "f32.h5", lambda f: [replace("M", M.astype(np.float32))(f),
                                  replace("K", K.astype(np.float32))(f)])
    shutil.copy(d / "ob.h5", d / "e8.h5")
    edit(d / "e8.h5", lambda f: [replace("M", _rounded(M, 8))(f),
                                 replace("K", _rounded(K, 8))(f)])
    f32, e8 = answered(["check", d / "f32.h5"]), answered(["check", d / "e8.h5"])
    assert f32.warnings == [f"recla: warning: {d}/f32.h5: /M, /K: stored as float32, read as "
                            "float64 (the values keep float32's precision)"]
    assert "data precision M: float32, K: float32" in f32.stdout
    assert "data precision M: 8 significant digits, K: 8 significant digits" in e8.stdout
    mass = next(line for line in answer.splitlines() if line.startswith("mass (X, Y, Z)"))
    for text in (f32.stdout, e8.stdout):
        assert mass in text and "6 rigid-body modes" in text and "free (not grounded)" in text


def test_a_cla_on_the_real_inboard_warns_naming_its_file(d, files):
    """The inboard is slightly indefinite on its own: the warning names the user's file and
    dataset, not the library's model name, and the coupled system is what is judged."""
    shutil.copy(files["ib.h5"], d / "ib.h5")
    outcome = answered(["cla", d / "ib.h5", d / "ob.h5", "-o", d / "out.h5", "--modes", "12"])
    assert outcome.warnings == [f"recla: warning: {d}/ib.h5:/M: is indefinite on its own: "
                                "eigenvalue -0.00204 against a largest of 202 (-1e-05 of it); "
                                "the coupled system is checked instead"]


# --------------------------------------------------------------------------- peaks


def test_peaks_options_and_outputs_are_checked_first(d):
    refused(d, ["peaks", d / "result.h5", "--envelope", d / "e.csv"],
            "error: --envelope: needs -o PEAKS.csv")
    refused(d, ["peaks", d / "result.h5", "-o", d / "p.csv", "--envelope", d / "p.csv"],
            "error: {d}/p.csv: is also the envelope's file")
    refused(d, ["peaks", d / "result.h5", "-o", d / "result.h5"], "error: {d}/result.h5: is also "
                                                                   "an input")
    refused(d, ["peaks", d / "result.h5", "-o", d / "p.csv", "--envelope", d / "result.h5"],
            "error: {d}/result.h5: is also an input")
    refused(d, ["peaks", d / "result.h5", "-o", d / "nowhere" / "p.csv"],
            "error: {d}/nowhere/p.csv: output directory {d}/nowhere does not exist")
    (d / "p.csv").mkdir()
    refused(d, ["peaks", d / "result.h5", "-o", d / "p.csv"], "error: {d}/p.csv: is a directory")


RESULT_FAULTS = [
    (lambda f: f["responses/lateral/recovery/atm"].__setitem__((0, 3), np.nan),
     "result.h5:/responses/lateral/recovery/atm: contains 1 NaN or infinite value(s)"),
    (replace("responses/lateral/recovery/atm", np.zeros((5, 101), np.int64)),
     "result.h5:/responses/lateral/recovery/atm: has type int64, expected floating-point"),
    (replace("responses/lateral/recovery/atm", np.zeros(101)),
     "result.h5:/responses/lateral/recovery/atm: has shape (101,), expected a 2-D array"),
    (replace("responses/lateral/time", np.arange(3.0)),
     "result.h5:/responses/lateral/component/d: has shape (17, 101), expected (any, 3)"),
    (lambda f: f["recovery/atm"].attrs.__setitem__("on", "x"),
     "result.h5:/recovery/atm/@on: is 'x'; expected 'd', 'v', 'a' or 'ad'"),
    (replace("recovery/atm/labels", np.arange(3)),
     "result.h5:/recovery/atm/labels: expected a 1-D array of strings"),
    (lambda f: f.__delitem__("responses"),
     "result.h5:/responses: is missing: the file holds no responses"),
]


@pytest.mark.parametrize("command", ["peaks", "export", "report", "report-reference"])
@pytest.mark.parametrize(("change", "expected"), RESULT_FAULTS,
                         ids=[f"fault{k}" for k in range(len(RESULT_FAULTS))])
def test_a_corrupted_result_names_its_dataset(d, command, change, expected):
    """The same corruption, the same line from every command that reads results, also when
    the corrupted file is the report's reference."""
    edit(d / "result.h5", change)
    argv = {
        "peaks": ["peaks", d / "result.h5", "-o", d / "peaks.csv"],
        "export": ["export", d / "result.h5", "--op4", d / "r.op4", "--csv", d / "csv"],
        "report": ["report", d / "result.h5", "-o", d / "report", "--no-srs"],
        "report-reference": ["report", d / "reference.h5", "--reference", d / "result.h5",
                             "-o", d / "report", "--no-srs"],
    }[command]
    refused(d, argv, f"error: {{d}}/{expected}")


def test_labels_that_do_not_fit_warn_and_the_rows_are_numbered(d):
    edit(d / "result.h5", replace("recovery/atm/labels", np.array([b"a", b"b"])))
    outcome = answered(["peaks", d / "result.h5", "-o", d / "peaks.csv"])
    assert outcome.warnings == [
        f"recla: warning: {d}/result.h5:/recovery/atm/labels: has 2 labels for the 5 rows of "
        "/responses/lateral/recovery/atm; its rows are labelled 'row k' instead"]
    rows = [r for r in loads.read_csv(d / "peaks.csv") if r["group"] == "recovery/atm"]
    assert [r["label"] for r in rows] == [f"row {k}" for k in range(5)]


def test_float32_responses_give_the_peaks_of_the_same_values(d):
    atm = _dataset(d / "result.h5", "responses/lateral/recovery/atm")
    shutil.copy(d / "result.h5", d / "rounded.h5")
    edit(d / "result.h5", replace("responses/lateral/recovery/atm", atm.astype(np.float32)))
    edit(d / "rounded.h5", replace("responses/lateral/recovery/atm",
                                   atm.astype(np.float32).astype(float)))
    ours = answered(["peaks", d / "result.h5", "-o", d / "ours.csv", "--envelope", d / "e1.csv"])
    answered(["peaks", d / "rounded.h5", "-o", d / "theirs.csv", "--envelope", d / "e2.csv"])
    assert ours.warnings == [f"recla: warning: {d}/result.h5:/responses/lateral/recovery/atm: "
                             "stored as float32, read as float64 (the values keep float32's "
                             "precision)"]
    assert (d / "ours.csv").read_text() == (d / "theirs.csv").read_text()


# --------------------------------------------------------------------------- export


def test_export_outputs_are_checked_before_anything_is_written(d):
    refused(d, ["export", d / "result.h5"], "error: --op4/--csv: give --op4 OUT.op4 and/or")
    refused(d, ["export", d / "result.h5", "--op4", d / "x", "--csv", d / "x"],
            "error: {d}/x: is given to both --op4 and --csv")
    (d / "x").mkdir()
    refused(d, ["export", d / "result.h5", "--op4", d / "x" / "r.op4", "--csv", d / "x"],
            "error: {d}/x/r.op4: is inside the --csv folder {d}/x, which is written whole")
    refused(d, ["export", d / "result.h5", "--op4", d / "x"], "error: {d}/x: is a directory")
    refused(d, ["export", d / "result.h5", "--csv", d / "sc.h5"],
            "error: {d}/sc.h5: is a file, expected an output folder")
    refused(d, ["export", d / "result.h5", "--op4", d / "result.h5"],
            "error: {d}/result.h5: is also an input")


@pytest.mark.parametrize("command", ["export", "report"])
def test_a_folder_output_that_holds_an_input_is_refused(d, command):
    """Replacing the folder would delete the input: refused, and the input stays."""
    (d / "out").mkdir()
    shutil.copy(d / "result.h5", d / "out" / "result.h5")
    argv = (["export", d / "out" / "result.h5", "--csv", d / "out"] if command == "export" else
            ["report", d / "result.h5", "--reference", d / "out" / "result.h5", "-o", d / "out"])
    refused(d, argv, "error: {d}/out: holds the input {d}/out/result.h5, which replacing the "
                     "folder would delete")


# --------------------------------------------------------------------------- report


@pytest.mark.parametrize(("options", "expected"), [
    (("--srs-q", "0.3"), "error: --srs-q: is [0.3]: each Q must be a finite number above 0.5"),
    (("--srs-q", "10", "nan"), "error: --srs-q: is [10, nan]: each Q must be a finite number"),
    (("--srs-band", "100", "5"), "error: --srs-band: is [100, 5] Hz: expected finite 0 < fmin"),
    (("--srs-band", "nan", "5"), "error: --srs-band: is [nan, 5] Hz"),
    (("--srs-band", "1", "1e9"), "error: --srs-band: reaches 1e+09 Hz, above the Nyquist "
                                 "frequency 50 Hz of the records"),
    (("--srs-rows", "-1"), "error: --srs-rows: is -1; expected 0 or more"),
    (("--worst", "-2"), "error: --worst: is -2; expected 0 or more"),
])
def test_report_options_are_named(d, options, expected):
    refused(d, ["report", d / "result.h5", "-o", d / "report", *options], expected)


def test_report_outputs_and_references_are_checked(d):
    refused(d, ["report", d / "result.h5", "-o", d / "sc.h5"],
            "error: {d}/sc.h5: is a file, expected an output folder")
    refused(d, ["report", d / "result.h5", "-o", d / "nowhere" / "report"],
            "error: {d}/nowhere/report: output directory {d}/nowhere does not exist")
    refused(d, ["report", d / "result.h5", "--reference", d / "sc.h5", "-o", d / "report"],
            "error: {d}/sc.h5:/responses: is missing")
    refused(d, ["report", d / "result.h5", "--reference", d / "missing.h5", "-o", d / "report"],
            "error: {d}/missing.h5: no such file")


def _cut(samples: int):
    def change(f: h5py.File) -> None:
        names: list[str] = []
        f["responses"].visititems(lambda name, node: names.append(name)
                                  if isinstance(node, h5py.Dataset) else None)
        for name in names:
            value = f["responses"][name][()]
            del f["responses"][name]
            f["responses"][name] = value[..., :samples]
    return change


def test_spectra_that_the_records_cannot_give_are_left_out_with_a_warning(d):
    """A 3-sample record has no default spectrum band: the report is written without
    spectra, and each acceleration group's warning names the file and dataset."""
    edit(d / "result.h5", _cut(3))
    outcome = answered(["report", d / "result.h5", "-o", d / "report"])
    assert outcome.warnings == [
        f"recla: warning: {d}/result.h5:/responses/lateral/{group}: the default band [100, 20] "
        "Hz of a 0.02 s record sampled at 100 Hz is empty: the record is too short; the shock "
        f"response spectra of {group} are left out of the report"
        for group in ("outputs/a", "recovery/atm")]
    assert loads.read_csv(d / "report" / "srs.csv") == []
    assert len(loads.read_csv(d / "report" / "peaks.csv")) > 0
    refused(d, ["report", d / "result.h5", "-o", d / "r2", "--srs-band", "1", "60"],
            "error: --srs-band: reaches 60 Hz, above the Nyquist")  # the user's band: refused


def test_spectra_of_a_record_not_uniformly_sampled_are_left_out(d):
    def jitter(f: h5py.File) -> None:
        f["responses/lateral/time"][5] += 1e-4
    edit(d / "result.h5", jitter)
    outcome = answered(["report", d / "reference.h5", "--reference", d / "result.h5",
                        "-o", d / "report", "--worst", "0", "--srs-rows", "1"])
    assert outcome.warnings and all(
        line.startswith(f"recla: warning: {d}/result.h5:/responses/lateral/time: is not "
                        "uniformly sampled") for line in outcome.warnings)
    assert len(loads.read_csv(d / "report" / "srs.csv")) > 0  # the result's own spectra


def test_a_figure_that_cannot_be_drawn_is_left_out(d, monkeypatch):
    """A figure is a side computation: when one fails the report is written without it."""
    def broken(*_args, **_kwargs):
        raise ValueError("no room\nfor this")

    monkeypatch.setattr(build, "overlay_figure", broken)
    outcome = answered(["report", d / "result.h5", "--reference", d / "reference.h5",
                        "-o", d / "report", "--no-srs", "--worst", "1"])
    assert outcome.warnings == ["recla: warning: figure worst_0_0.png is left out of the report "
                                "(ValueError: no room for this)"]
    figures = sorted(p.name for p in (d / "report" / "figures").iterdir())
    assert figures == ["pct_0.png"]
    assert "worst_0_0.png" not in (d / "report" / "index.html").read_text()


def test_a_report_of_huge_differences_is_still_written(d):
    """Peaks 1e290 times the reference's: percent differences beyond any integer; the
    tables are written, a figure that cannot show them is left out, numpy stays quiet."""
    def scale(f: h5py.File) -> None:
        f["responses/lateral/recovery/atm"][...] = 1e290 * f["responses/lateral/recovery/atm"][()]
    edit(d / "result.h5", scale)
    answer = answered(["report", d / "result.h5", "--reference", d / "reference.h5",
                       "-o", d / "report", "--no-srs", "--worst", "0"])
    assert all("left out of the report" in line for line in answer.warnings)
    rows = [r for r in loads.read_csv(d / "report" / "compare.csv")
            if r["group"] == "recovery/atm"]
    assert rows and all(float(r["pct_diff"]) > 1e290 for r in rows if r["pct_diff"])


# --------------------------------------------------------------------------- demo


def test_demo_options_are_checked_before_anything_runs(d):
    refused(d, ["demo", "nastran", "--size", "small", "-o", d / "demo"],
            "error: --size: applies to the sclv demonstration only, not to nastran")
    refused(d, ["demo", "nastran", "-o", d / "sc.h5"],
            "error: {d}/sc.h5: is a file, expected an output folder")
