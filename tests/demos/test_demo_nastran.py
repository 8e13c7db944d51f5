"""``recla demo nastran`` (docs/nastran-demo.md): pyyeti's real outboard on its inboard, and the
real model's accuracy case set among its outputs, checked against a direct computation and
against the claims of docs/accuracy.md."""

from __future__ import annotations

import json
from collections import defaultdict

import numpy as np
import pytest

pytest.importorskip("pyyeti")

from recla.cli.main import main as recla
from recla.demos import nastran
from recla.demos.accuracy_cases import REAL_MODES, real_cases
from recla.demos.accuracy_report import CSV_HEADER, criteria, csv_rows
from recla.demos.nastran_report import AUTO, case_set_text
from recla.io.atomic import new_file_mode
from recla.io.models import read_component
from recla.report.loads import read_csv
from recla.studies.accuracy import CaseRow, run_cases
from recla.studies.study import STUDY_METHODS

CASES = [f"toes_{k + 1}" for k in nastran.CASES]
GROUPS = {f"recovery/{g}" for g in ("dtm", "atm", "ltm", "ifl", "ifl_net")}
CHANGES = {"stiffness", "mass", "interface mass", "local mode"}


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "nastran"
    assert recla(["demo", "nastran", "--no-sweep", "-o", str(out)]) == 0
    return out


def _rows(lines: list[dict[str, str]]) -> list[CaseRow]:
    """The case rows back from ``case_set.csv``, in its order."""
    grouped: dict[tuple[str, ...], list[dict[str, str]]] = defaultdict(list)
    for line in lines:
        grouped[(line["change"], line["n_modes"], line["load_case"], line["group"])].append(line)
    rows = []
    for (change, n_modes, case, group), ls in grouped.items():
        first = ls[0]
        rows.append(CaseRow(
            model=first["model"], change=change, n_modes=int(n_modes),
            n_rigid=int(first["modes"].split("+")[0]), load_case=case, group=group,
            floor=float(first["floor"]), same_truncation=float(first["same_truncation"]),
            error={x["method"]: float(x["error"]) for x in ls},
            estimate={x["method"]: float(x["estimate"] or "nan") for x in ls},
            verdict={x["method"]: x["verdict"] for x in ls},
        ))
    return rows


@pytest.fixture(scope="module")
def rows(demo):
    return _rows(read_csv(demo / "case_set.csv"))


def test_demo_writes_its_outputs(demo):
    for name in ("toes.toml", "summary.json", "check.md", "system.md", "accuracy.md",
                 "case_set.md", "case_set.csv", "outboard.h5", "outboard_stiff.h5",
                 "inboard.h5", "cla.h5", "rerun.h5", "reanalysis_enriched-residual_16.h5"):
        assert (demo / name).stat().st_size > 0, name
        assert (demo / name).stat().st_mode & 0o777 == new_file_mode(), name
    header = (demo / "case_set.csv").read_text().splitlines()[0]
    assert header == ",".join(CSV_HEADER)


def test_the_accuracy_table_puts_each_estimate_beside_the_error_it_estimates(demo):
    """accuracy.md: the trust estimate sits beside the true error it estimates (the judged
    groups' largest ``max_dev``), which it is at least, and that is what the legend says to
    compare it with; an output's own ``max_dev`` may exceed it."""
    text = (demo / "accuracy.md").read_text()
    assert "compare the estimate with the true error beside it" in text
    first_table = text.split("\n\n")[2]  # title, legend, then the table
    lines = first_table.splitlines()
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    estimate, true = header.index("trust estimate"), header.index("true error (groups)")
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in lines[2:]]
    assert len(rows) == 2 * 8 * 4  # truncations x methods x outputs
    for row in rows:
        assert float(row[estimate]) >= float(row[true]), row


def test_the_stiffer_outboard_carries_its_forces_with_it(demo):
    """The change scales the element forces and the interface forces' stiffness term too."""
    original = read_component(demo / "outboard.h5")
    stiff = read_component(demo / "outboard_stiff.h5")
    np.testing.assert_array_equal(stiff.K, nastran.STIFFNESS_CHANGE * original.K)
    np.testing.assert_allclose(stiff.recovery["ltm"].matrix,
                               nastran.STIFFNESS_CHANGE * original.recovery["ltm"].matrix,
                               rtol=1e-15)
    n_i = original.n_modes
    np.testing.assert_allclose(stiff.recovery["ifl"].terms["d"][:, n_i:],
                               nastran.STIFFNESS_CHANGE * original.K[n_i:, n_i:], rtol=1e-15)
    np.testing.assert_array_equal(stiff.recovery["ifl"].terms["a"],
                                  original.recovery["ifl"].terms["a"])


def test_the_case_set_covers_every_change_truncation_method_and_group(rows):
    labels = {f"{nastran.N_RIGID}+{n - nastran.N_RIGID}" for n in REAL_MODES}
    assert {r.change for r in rows} == CHANGES
    assert {r.label for r in rows} == labels == {"6+15", "6+19", "6+51"}
    assert {r.load_case for r in rows} == set(CASES)
    assert {r.group for r in rows} == GROUPS
    assert len(rows) == len(CHANGES) * len(labels) * len(CASES) * len(GROUPS)
    assert all(set(r.error) == set(STUDY_METHODS) for r in rows)


def test_the_tables_and_the_summary_are_the_csv_rows(demo, rows):
    assert (demo / "case_set.md").read_text() == case_set_text(rows, CASES)
    summary = json.loads((demo / "summary.json").read_text())
    assert summary["case_set"] == criteria(rows, AUTO)


@pytest.mark.filterwarnings("ignore::recla.checks.IndefinitePartWarning")  # the real main
def test_the_case_set_is_what_the_library_computes(demo):
    """One change at one truncation, from recla's Nastran import of pyyeti's data directly (the
    loads spec kept in memory), gives the demonstration's lines digit for digit."""
    cases = real_cases(n_modes=(21,), load_cases=nastran.CASES)
    only = cases.with_(changes={"interface mass": cases.changes["interface mass"]})
    expected = csv_rows(run_cases(only))
    lines = [list(line.values()) for line in read_csv(demo / "case_set.csv")
             if line["change"] == "interface mass" and line["n_modes"] == "21"]
    assert len(lines) == len(expected) == len(CASES) * len(GROUPS) * len(STUDY_METHODS)
    for got, want in zip(lines, expected, strict=True):
        assert got[:6] == want[:6] and got[8] == want[8] and got[11] == want[11]
        numbers = [float(v or "nan") for v in (*got[6:8], *got[9:11])]
        reference = [float(v or "nan") for v in (*want[6:8], *want[9:11])]
        np.testing.assert_allclose(numbers, reference, rtol=1e-9, atol=0)


def test_auto_is_at_or_below_the_floor_but_on_the_net_interface_loads(rows):
    """docs/accuracy.md: auto is at most the floor in every group but the net interface loads,
    whose floor (4e-5) is the rigid-body inertia's and where it stays below 1e-3; at most half
    the floor on the element and interface forces, the groups the truncation limits."""
    for r in rows:
        error = r.error[AUTO]
        if r.group == "recovery/ifl_net":
            assert error < 1e-3, r
        else:
            assert error <= r.floor, r
        if r.group in ("recovery/ltm", "recovery/ifl"):
            assert error <= r.floor / 2, r


def test_no_choice_among_the_methods_would_do_better_on_half_the_floor(rows):
    """The rows auto leaves above half the floor are above it for every method (the best
    method per row, chosen knowing the re-run: docs/accuracy.md, "What no choice among the
    methods reaches"); above the floor itself the bound is lower (the net interface loads)."""
    counts = criteria(rows, AUTO)
    assert counts["above_half_floor"] == counts["best_method_above_half_floor"]
    assert counts["best_method_above_floor"] < counts["above_floor"]


def test_trust_is_never_optimistic(rows):
    """docs/accuracy.md: every trust estimate is at least the true error (the boundary forces
    of the enriched bases too, since the extrapolation term), and no verdict is better than
    the true error's; no estimate exceeds 3 times a true error above 1 %."""
    counts = criteria(rows, AUTO)
    assert counts["optimistic_verdicts"] == 0
    assert counts["beyond_three"] == 0
    assert counts["optimistic_estimates"] == 0
    for r in rows:
        for method, error in r.error.items():
            estimate = r.estimate[method]
            if np.isfinite(estimate):
                assert estimate >= error, (r, method)
