"""The paper's beam demonstration: its key numbers, checked (examples are tests)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from recla.cli.main import main as recla
from recla.demos import beam
from recla.io.atomic import new_file_mode
from recla.studies.study import STUDY_METHODS as METHODS
from recla.studies.study import Study

N_CASES = len(beam.ELASTIC_CASES) * len(METHODS) * 2 * 2  # outputs x references


@pytest.fixture(scope="module")
def study() -> Study:
    return beam.run(sweep=False)


def _case(summary, n_elastic, method, output, reference):
    (row,) = [c for c in summary["cases"] if c["elastic_modes"] == n_elastic
              and c["method"] == method and c["output"] == output and c["reference"] == reference]
    return row


def test_table1_within_half_a_percent(study):
    np.testing.assert_allclose(study.component_hz, beam.PAPER_COMPONENT_HZ, rtol=5e-3)
    after = study.changed_system_hz[:13]
    assert np.all(after[:5] == 0)
    np.testing.assert_allclose(after[5:], beam.PAPER_SYSTEM_HZ[5:], rtol=5e-3)
    # The other reading of Table 1 (the original system) does not match the paper:
    assert abs(study.system_hz[5] / beam.PAPER_SYSTEM_HZ[5] - 1) > 0.1


def test_summary_schema(study):
    summary = beam.summary(study)
    json.dumps(summary)  # serialisable
    assert len(summary["table1"]["component_hz"]) == 12
    assert len(summary["table1"]["system_hz"]) == 13
    assert len(summary["cases"]) == N_CASES
    assert {c["method"] for c in summary["cases"]} >= {"residual", "enriched"}
    keys = {"rigid_modes", "elastic_modes", "method", "output", "reference", "max_dev",
            "peak_err"}
    assert all(set(c) == keys for c in summary["cases"])
    assert {c["elastic_modes"] for c in summary["cases"]} == {2, 8}


@pytest.mark.parametrize("n_elastic", beam.ELASTIC_CASES)
@pytest.mark.parametrize("output", ["tip_displacement", "tip_acceleration"])
def test_conversion_beats_projection(study, n_elastic, output):
    summary = beam.summary(study)
    for reference in ("all_modes", "same_truncation"):
        mp = _case(summary, n_elastic, "projection", output, reference)
        conv = _case(summary, n_elastic, "conversion", output, reference)
        assert conv["max_dev"] < mp["max_dev"]


@pytest.mark.parametrize("output", ["tip_displacement", "tip_acceleration"])
def test_beyond_the_paper_at_five_plus_eight(study, output):
    """Residual vectors and enrichment beat conversion; enrichment is exact on this beam
    (its basis spans the changed response: 13 modes at b, e plus 12 unit vectors on q)."""
    summary = beam.summary(study)
    err = {m: _case(summary, 8, m, output, "all_modes")["max_dev"] for m in METHODS}
    assert err["enriched"] < 1e-6
    assert err["residual-vectors"] < err["residual"] < err["conversion"] < err["projection"]
    assert err["residual"] == pytest.approx(err["residual-guyan"], rel=1e-9)  # dM = 0


def test_trust_estimates_bound_the_true_errors(study):
    """At 5+2 the verdict is "unknown" (too few elastic modes); at 5+8 the estimate bounds."""
    assert all(v.verdict == "unknown" for v in study.truncations[2].trust.values())
    truncation = study.truncations[8]
    for method in METHODS:
        assert truncation.trust[method].estimate >= truncation.true_error[method]


def test_reduced_frequencies_converge_on_the_rerun(study):
    errors = study.truncations[2].frequency_error_pct
    assert 0 < errors["conversion"][0] < errors["projection"][0]
    errors8 = study.truncations[8].frequency_error_pct
    assert all(abs(c) < abs(p) for c, p in zip(errors8["conversion"], errors8["projection"],
                                               strict=True))


def test_truncation_floor_shrinks_with_modes(study):
    floor2, floor8 = study.truncations[2].floor, study.truncations[8].floor
    assert floor8["tip_displacement"] < 0.01 < floor2["tip_displacement"]


def test_demo_writes_its_outputs(tmp_path):
    out = tmp_path / "beam"
    assert recla(["demo", "beam", "-o", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["cases"]) == N_CASES
    for name in ("fig2_two_elastic.png", "fig3_eight_elastic.png", "error_vs_modes.png",
                 "trust.png", "beyond_eight_elastic.png",
                 "table1.md", "accuracy.md", "beam_b.h5", "beam_a.h5", "beam_a_stiff.h5",
                 "beam_a.fe.h5", "beam_a_stiff.fe.h5", "cla.h5", "conversion.h5", "rerun.h5",
                 "report/index.html", "report/peaks.csv", "report/compare.csv",
                 "report/srs.csv", "report/envelope.csv"):
        assert (out / name).stat().st_size > 0
        # Every output, text, figure or HDF5, has an ordinary new file's permissions.
        assert (out / name).stat().st_mode & 0o777 == new_file_mode(), name
    sweep = summary["sweep"]["tip_displacement_max_dev"]
    # With every finite mode and the static modes, every method is exact.
    assert all(sweep[f"{m}+static"][-1] < 1e-8 for m in METHODS)
    # Without the static modes they are not: the interface rotations' slaving changed.
    assert sweep["projection"][-1] > 0.1 and sweep["conversion"][-1] > 0.01
    assert [p.name for p in tmp_path.iterdir()] == ["beam"]  # no temporary folder left
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == []
    # the loads report compares the prediction with the re-run and the original CLA
    page = (out / "report" / "index.html").read_text()
    assert "conversion.h5" in page and "rerun.h5" in page and "cla.h5" in page
    compare = (out / "report" / "compare.csv").read_text()
    assert "rerun.h5,lateral,recovery/ifl_net,3" in compare
