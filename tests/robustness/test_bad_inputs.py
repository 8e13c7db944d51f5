"""The bad inputs of issue 10, one by one: each refused with one line that blames the right
thing, or accepted and answered correctly.

Every refusal goes through :func:`refused`, which holds it to the rule of the command line:
exit 2, one error line naming the file and dataset (or the option), nothing on stdout, no
output or temporary left, the inputs byte for byte as they were.
"""

from __future__ import annotations

import argparse
import os
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from workspace import answered, edit, refused, replace, run, shared

from recla.cla.package import truncated
from recla.errors import InputError
from recla.io.results import read_package


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    return shared(tmp_path_factory)


@pytest.fixture
def d(files, tmp_path) -> Path:
    """A fresh folder with copies of every valid file."""
    for name, path in files.items():
        shutil.copy(path, tmp_path / name)
    return tmp_path


# --------------------------------------------------------------------------- load cases


def test_cla_refuses_a_main_structure_without_load_cases(d):
    """Chosen: a package always has a load case. cla refuses to write one without (which
    reanalyze would refuse), and reanalyze refuses a package without."""
    edit(d / "lv.h5", lambda f: f.__delitem__("loads"))
    refused(d, ["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5"],
            "{d}/lv.h5:/loads: holds no load case")
    edit(d / "lv.h5", lambda f: f.create_group("loads"))
    refused(d, ["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5"],
            "{d}/lv.h5:/loads: holds no load case")


def test_reanalyze_refuses_a_package_without_load_cases(d):
    def empty(f: h5py.File) -> None:
        del f["loads"]
        f.create_group("loads")

    edit(d / "cla.h5", empty)
    refused(d, ["reanalyze", d / "cla.h5", d / "sc_stiff.h5", "-o", d / "out.h5",
                "--method", "conversion"], "{d}/cla.h5:/loads: holds no load case")


def test_compare_refuses_a_file_without_responses(d):
    def empty(f: h5py.File) -> None:
        del f["responses"]
        f.create_group("responses")

    edit(d / "result.h5", empty)
    refused(d, ["compare", d / "result.h5", d / "reference.h5"],
            "{d}/result.h5:/responses: holds no load case")


def test_compare_names_the_file_that_lacks_a_case(d):
    def rename(f: h5py.File) -> None:
        f.move("responses/lateral", "responses/axial")

    edit(d / "reference.h5", rename)
    refused(d, ["compare", d / "result.h5", d / "reference.h5"],
            "{d}/reference.h5:/responses/lateral: is missing: the result has load case")


# --------------------------------------------------------------------------- rigid-body modes


def test_a_truncation_keeps_every_rigid_body_mode(d, files):
    refused(d, ["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5", "--modes", "3"],
            "error: --modes: keeps 3 of the 5 rigid-body modes; keep at least 5")
    answered(["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5", "--modes", "5"])
    assert read_package(d / "out.h5").n_rigid == 5
    with pytest.raises(InputError, match="keeps 4 of the 5 rigid-body modes"):
        truncated(read_package(files["cla_full.h5"]), 4)


# --------------------------------------------------------------------------- who is blamed


@pytest.mark.parametrize("shift", [-1, +1])
@pytest.mark.parametrize("with_zeta", [True, False])
@pytest.mark.parametrize("command", ["cla", "reanalyze"])
def test_a_wrong_n_modes_is_blamed_on_n_modes(d, shift, with_zeta, command):
    def change(f: h5py.File) -> None:
        f.attrs["n_modes"] = np.int64(12 + shift)
        if not with_zeta:
            del f["zeta"]

    bad = edit(d / ("sc.h5" if command == "cla" else "sc_stiff.h5"), change)
    argv = (["cla", d / "lv.h5", bad, "-o", d / "out.h5"] if command == "cla" else
            ["reanalyze", d / "cla.h5", bad, "-o", d / "out.h5", "--method", "conversion"])
    line = refused(d, argv, f"error: {bad}:/@n_modes: is {12 + shift}")
    assert "12" in line.split("/@n_modes:")[1]  # and says how many modes the file holds


@pytest.mark.parametrize(("value", "problem"), [
    ("-0.5", "--zeta: is -0.5, expected a finite ratio in [0, 1)"),
    ("nan", "--zeta: is nan, expected a finite ratio in [0, 1)"),
    ("2", "--zeta: is 2, expected a finite ratio in [0, 1) (a ratio is a fraction of critical "
          "damping: 2 % is 0.02)"),
])
def test_reduce_zeta_blames_the_option(d, value, problem):
    refused(d, ["reduce", d / "fe.h5", "-o", d / "out.h5", "--zeta", value], f"error: {problem}")


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-3"])
def test_fmax_must_be_a_finite_positive_frequency(d, value):
    refused(d, ["reduce", d / "fe.h5", "-o", d / "out.h5", "--fmax", value],
            f"error: --fmax: is {float(value)}, expected a finite frequency > 0 (Hz)")


def test_an_empty_boundary_is_named_as_such(d):
    edit(d / "fe.h5", replace("boundary", np.zeros(0, dtype=np.int64)))
    refused(d, ["reduce", d / "fe.h5", "-o", d / "out.h5"], "error: {d}/fe.h5:/boundary: is empty")


def test_a_boundary_that_does_not_restrain_is_named_on_k(d):
    edit(d / "fe.h5", replace("boundary", np.array([0], dtype=np.int64)))
    refused(d, ["reduce", d / "fe.h5", "-o", d / "out.h5"], "error: {d}/fe.h5:/K: K_oo is singular")


def test_main_damping_beyond_critical_is_refused(d):
    edit(d / "lv.h5", lambda f: f.attrs.__setitem__("zeta", 2.0))
    refused(d, ["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5"],
            "error: {d}/lv.h5:/@zeta: is 2, expected a finite ratio in [0, 1)")


def test_pairing_on_a_basis_neither_component_has_blames_the_option(d):
    refused(d, ["reanalyze", d / "cla.h5", d / "sc_stiff.h5", "-o", d / "out.h5",
                "--method", "conversion", "--pair", "mac", "--pair-basis", "ltm"],
            "error: --pair-basis: is 'ltm', but neither component has a recovery matrix",
            "pair on --pair-basis mass")


@pytest.mark.parametrize(("wrong", "role", "problem"), [
    ("lv.h5", "fe", "is a main-structure file, not an FE component file"),
    ("cla.h5", "component", "is a CLA package, not a component (Craig-Bampton) file"),
    ("result.h5", "main", "is a reanalysis result, not a main-structure file"),
    ("sc.h5", "package", "/component: is missing"),
])
def test_a_file_in_the_wrong_role_says_what_it_is(d, wrong, role, problem):
    argv = {
        "fe": ["reduce", d / wrong, "-o", d / "out.h5"],
        "component": ["cla", d / "lv.h5", d / wrong, "-o", d / "out.h5"],
        "main": ["cla", d / wrong, d / "sc.h5", "-o", d / "out.h5"],
        "package": ["reanalyze", d / wrong, d / "sc_stiff.h5", "-o", d / "out.h5",
                    "--method", "conversion"],
    }[role]
    refused(d, argv, f"error: {d / wrong}:", problem)


def test_truncated_files_give_a_short_reason(d, files):
    """Cut at 40 places through the file: never HDF5's internals in the message."""
    size = files["sc.h5"].stat().st_size
    for cut in np.linspace(0, size - 1, 40).astype(int):
        shutil.copy(files["sc.h5"], d / "sc.h5")
        os.truncate(d / "sc.h5", int(cut))
        line = refused(d, ["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5"],
                       "error: {d}/sc.h5")
        reason = line.split(f"{d}/sc.h5")[1]
        assert not any(internal in reason for internal in ("->", "addr", "=", "H5", "errno"))


def test_the_output_is_checked_before_anything_is_computed_or_printed(d):
    refused(d, ["reanalyze", d / "cla.h5", d / "sc_stiff.h5", "-o", d / "nowhere" / "out.h5",
                "--method", "conversion", "--pair", "mac"],
            "error: {d}/nowhere/out.h5: output directory {d}/nowhere does not exist")


# --------------------------------------------------------------------------- dtypes


def _rounded(path: Path, name: str, dtype: type) -> None:
    edit(path, replace(name, h5py.File(path, "r")[name][()].astype(dtype).astype(float)))


def _stored(path: Path, name: str, dtype: type) -> None:
    with h5py.File(path, "r") as f:
        value = f[name][()].astype(dtype)
    edit(path, replace(name, value))


@pytest.mark.parametrize(("name", "dataset"), [("sc.h5", "K"), ("sc.h5", "M"),
                                               ("lv.h5", "loads/lateral/time"),
                                               ("lv.h5", "loads/lateral/force")])
def test_float32_is_accepted_upcast_with_a_warning(d, name, dataset):
    """float32 data give exactly the answer of the same values in float64, and a warning
    naming the file and the dataset."""
    shutil.copy(d / name, d / f"rounded_{name}")
    _rounded(d / f"rounded_{name}", dataset, np.float32)
    _stored(d / name, dataset, np.float32)
    inputs = {"lv.h5": d / "lv.h5", "sc.h5": d / "sc.h5"}
    ours = answered(["cla", inputs["lv.h5"], inputs["sc.h5"], "-o", d / "ours.h5",
                     "--modes", "13"])
    inputs[name] = d / f"rounded_{name}"
    answered(["cla", inputs["lv.h5"], inputs["sc.h5"], "-o", d / "theirs.h5", "--modes", "13"])
    assert any(f"{d / name}:/{dataset}: stored as float32, read as float64" in line
               for line in ours.warnings), ours.stderr
    with h5py.File(d / "ours.h5") as a, h5py.File(d / "theirs.h5") as b:
        for key in ("modes/frequency_hz", "responses/lateral/recovery/atm"):
            np.testing.assert_array_equal(a[key][()], b[key][()])


@pytest.mark.parametrize(("dtype", "name"), [(np.int64, "int64"), (np.bool_, "bool"),
                                             (np.complex128, "complex128")])
def test_non_float_data_where_floats_belong_is_refused(d, dtype, name):
    _stored(d / "lv.h5", "M", dtype)
    refused(d, ["cla", d / "lv.h5", d / "sc.h5", "-o", d / "out.h5"],
            f"error: {d}/lv.h5:/M: has type {name}, expected floating-point numbers")


# --------------------------------------------------------------------------- the side computation


def test_a_failed_trust_companion_leaves_the_answer_with_verdict_unknown(d):
    """With projected damping the companion basis (auto: enriched-residual) meets an
    indefinite damping (both components at 2 %) while the projection basis is fine: the result
    is written, with the verdict "unknown" and the reason, and equals the result without
    trust."""
    edit(d / "lv.h5", lambda f: f.attrs.__setitem__("zeta", 0.02))
    answered(["reduce", d / "fe.h5", "-o", d / "sc2.h5", "--zeta", "0.02"])
    answered(["reduce", d / "fe_stiff.h5", "-o", d / "sc2_stiff.h5", "--zeta", "0.02"])
    answered(["cla", d / "lv.h5", d / "sc2.h5", "-o", d / "cla2.h5", "--modes", "13"])
    common = ["reanalyze", d / "cla2.h5", d / "sc2_stiff.h5", "--method", "projection",
              "--damping", "projected"]
    refused(d, [*common[:3], "-o", d / "enriched.h5", "--method", "enriched",
                "--damping", "projected"], "error: --damping: the projected damping")
    out = answered([*common, "-o", d / "out.h5"])
    answered([*common, "-o", d / "bare.h5", "--no-trust"])
    trust_line = out.stdout.splitlines()[1]
    assert trust_line.startswith("trust: unknown: the trust indicator could not be formed (")
    assert "enriched companion reanalysis" in trust_line and "indefinite" in trust_line
    with h5py.File(d / "out.h5") as f, h5py.File(d / "bare.h5") as g:
        assert f["trust"].attrs["verdict"] == "unknown"
        assert np.isnan(f["trust"].attrs["estimate"])
        assert f["trust"].attrs["explanation"] == trust_line.removeprefix("trust: ")
        assert "trust" not in g
        for key in ("modes/frequency_hz", "responses/lateral/recovery/dtm"):
            np.testing.assert_array_equal(f[key][()], g[key][()])


# --------------------------------------------------------------------------- bugs


def test_an_unexpected_exception_is_one_line_and_status_1(d, monkeypatch):
    import recla.cli.main as cli

    def broken(args: argparse.Namespace) -> None:
        raise ValueError("something\nthat should not happen")

    original = cli.build_parser

    def build() -> argparse.ArgumentParser:
        parser = original()
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        sub.choices["reduce"].set_defaults(run=broken)
        return parser

    monkeypatch.setattr(cli, "build_parser", build)
    monkeypatch.delenv("RECLA_TRACEBACK", raising=False)
    argv = ["reduce", str(d / "fe.h5"), "-o", str(d / "out.h5")]
    outcome = run(argv)
    assert outcome.status == 1 and outcome.stdout == ""
    assert outcome.stderr == ("recla reduce: internal error: ValueError: something that should "
                              "not happen (a bug in recla; please report it; RECLA_TRACEBACK=1 "
                              "shows the traceback)\n")
    monkeypatch.setenv("RECLA_TRACEBACK", "1")
    with pytest.raises(ValueError, match="something"):
        cli.main(argv)
