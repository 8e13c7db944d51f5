"""The spacecraft-launch-vehicle demonstration on its small model: key numbers, and the same
numbers file to file through the ``recla`` command (examples are tests)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from recla.cli.main import main as recla
from recla.demos import sclv
from recla.demos import sclv_model as model
from recla.demos.sclv_report import write_inputs
from recla.io.models import read_component, read_fe_component, read_main
from recla.studies.study import STUDY_METHODS as METHODS

N_J = model.N_RIGID + model.N_ELASTIC

# The change lightens the tanks and the antenna, so Eq. 8's reduced mass has negative
# directions; recla warns (tests/test_residual.py checks the warning itself).
pytestmark = pytest.mark.filterwarnings("ignore::recla.reanalysis.solve.IndefiniteMassWarning")


@pytest.fixture(scope="module")
def result() -> sclv.SclvStudy:
    return sclv.run("small", sweep=False)


def _max_dev(result, method, output, reference="all_modes", n_elastic=model.N_ELASTIC):
    return result.study.truncations[n_elastic].metric(method, output, reference).max_dev


def test_summary_schema(result):
    summary = sclv.summary(result)
    json.dumps(summary)
    assert summary["model"].keys() == {"n_dof", "component_modes"}
    assert summary["model"]["component_modes"] == 13
    assert summary["model"]["n_dof"] == result.parts.original.n_modes + 5 * 49
    assert {c["elastic_modes"] for c in summary["cases"]} == set(sclv.ELASTIC_CASES)
    assert {c["method"] for c in summary["cases"]} == set(METHODS)
    assert len(summary["table3"]["before_hz"]) == len(summary["table3"]["after_hz"]) == 13
    assert len(summary["table4"]["before_hz"]) == N_J
    assert set(summary["table4"]["predicted_hz"]) == set(METHODS)


def test_the_change_reorders_the_component_modes(result):
    pairing = result.parts.pairing
    assert not pairing.is_identity
    assert pairing.order[1] == 2 and pairing.order[2] == 1  # modes 2 and 3 swap
    assert pairing.mac[:5].min() > 0.8


def test_five_rigid_modes_and_paired_slots(result):
    assert np.count_nonzero(result.study.system_hz == 0) == model.N_RIGID
    np.testing.assert_allclose(np.sort(result.scenario.changed.frequency_hz),
                               result.parts.changed.frequency_hz)


def test_reduced_frequencies_are_upper_bounds_of_the_rerun(result):
    """Every method is a Galerkin projection of the changed system: Rayleigh-Ritz bounds."""
    exact = result.study.changed_system_hz[:N_J]
    for method, f in result.predicted_hz.items():
        assert np.all(f[model.N_RIGID:N_J] >= exact[model.N_RIGID:] * (1 - 1e-9)), method


@pytest.mark.parametrize("output", ["shock_acceleration", "normal_acceleration",
                                    "normal_displacement"])
def test_conversion_beats_projection_against_the_same_truncation(result, output):
    conv = _max_dev(result, "conversion", output, "same_truncation")
    mp = _max_dev(result, "projection", output, "same_truncation")
    assert conv < mp


def test_the_floor_dominates_at_five_plus_eight(result):
    """13 system modes reach 9 Hz; the shocks excite more. Against the all-mode re-run every
    first-order method sits near the original CLA's own truncation error; the residual
    vectors' second block, the dropped modes' inertia, takes enriched-residual-2 to half of
    it (0.20 against 0.40, where enriched-residual errs 0.40)."""
    floor = result.study.truncations[model.N_ELASTIC].floor["meco_shock_acceleration"]
    assert floor > 0.3
    for method in METHODS:
        error = _max_dev(result, method, "meco_shock_acceleration")
        if method == "enriched-residual-2":
            assert error < 0.6 * floor
        else:
            assert error > 0.8 * floor, method


def test_more_modes_leave_the_floor(result):
    """At 5 + 40 modes the floor has dropped and the methods separate: conversion beats
    projection against the all-mode re-run too."""
    floor8 = result.study.truncations[8].floor["shock_acceleration"]
    floor40 = result.study.truncations[40].floor["shock_acceleration"]
    assert floor40 < 0.5 * floor8
    conv, mp = (_max_dev(result, m, "shock_acceleration", n_elastic=40)
                for m in ("conversion", "projection"))
    assert conv < mp


def test_file_to_file(result, tmp_path: Path, capsys):
    """The demo's input files through the command: residual and enriched from a 13-mode
    package with residual flexibility, paired by MAC, match the in-memory study."""
    write_inputs(tmp_path, "small")
    d = tmp_path
    assert recla(["cla", str(d / "lv.h5"), str(d / "sc.h5"), "-o", str(d / "cla.h5"),
                  "--modes", str(N_J), "--residual-flexibility"]) == 0
    assert recla(["cla", str(d / "lv.h5"), str(d / "sc_changed.h5"), "-o",
                  str(d / "rerun.h5")]) == 0
    for method in ("residual", "enriched"):
        out = d / f"{method}.h5"
        assert recla(["reanalyze", str(d / "cla.h5"), str(d / "sc_changed.h5"), "-o", str(out),
                      "--method", method, "--pair", "mac"]) == 0
        capsys.readouterr()
        assert recla(["compare", str(out), str(d / "rerun.h5"), "--json"]) == 0
        rows = json.loads(capsys.readouterr().out)
        (atm,) = [r for r in rows if r["case"] == "ignition" and r["group"] == "recovery/atm"]
        row = atm["row_max_dev"][model.SHOCK_ROW]
        assert row == pytest.approx(_max_dev(result, method, "shock_acceleration"), rel=1e-6)
    # Slot by slot, the command notices the reordered modes and says what to do.
    assert recla(["reanalyze", str(d / "cla.h5"), str(d / "sc_changed.h5"), "-o",
                  str(d / "slot.h5"), "--method", "conversion", "--no-trust"]) == 0
    err = capsys.readouterr().err
    assert "do not resemble the original in their slot" in err and "--pair mac" in err


def test_small_demo_through_the_command_writes_the_small_model(tmp_path):
    """``recla demo sclv --size small`` writes the small model's files beside its summary."""
    out = tmp_path / "sclv"
    assert recla(["demo", "sclv", "--size", "small", "--no-sweep", "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    main, fe = read_main(out / "lv.h5"), read_fe_component(out / "sc.fe.h5")
    assert main.K.shape == model.main_structure(size="small").K.shape
    assert fe.K.shape == model.spacecraft_fe(size="small").K.shape
    assert summary["model"]["n_dof"] == read_component(out / "sc.h5").n_modes + main.K.shape[0]
    assert summary["sweep"] == {} and not (out / "error_vs_modes.png").exists()
