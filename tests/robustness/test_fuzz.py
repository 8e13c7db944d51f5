"""Property-based fuzzing of the readers and the command line (hypothesis).

Each example takes a command of the registry (:mod:`cases`) with valid inputs and changes one
thing: an input corrupted (:mod:`corruptions`), option values drawn at random, or the output
path made bad. The oracle (:mod:`oracle`) then requires a clean refusal or a verified answer.
``make test`` runs a fixed, fast subset; ``pytest -m benchmark`` runs at least 500 cases and
prints how many of each kind (the count is recorded in docs/robustness.md).
"""

from __future__ import annotations

from collections import Counter

import pytest
from cases import ALL_CASES, CASES, NEWER_CASES, Case
from fuzzer import Fuzzer, plans
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from workspace import shared

FAST_EXAMPLES = 40
"""Fuzz cases in ``make test`` (a few seconds)."""

FAST_NEWER_EXAMPLES = 40
"""Fuzz cases of the commands added since issue 10 in ``make test`` (a few seconds)."""

BENCHMARK_EXAMPLES = 600
"""Fuzz cases in the benchmark run (at least 500, the issue's floor)."""


@pytest.fixture(scope="module")
def fuzzer(tmp_path_factory) -> Fuzzer:
    return Fuzzer(shared(tmp_path_factory), tmp_path_factory.mktemp("fuzz"))


def _fuzz(fuzzer: Fuzzer, examples: int, derandomize: bool,
          cases: tuple[Case, ...] = CASES) -> None:
    @settings(max_examples=examples, deadline=None, database=None, derandomize=derandomize,
              suppress_health_check=list(HealthCheck), print_blob=True)
    @given(data=st.data())
    def one(data: st.DataObject) -> None:
        fuzzer.execute(data.draw(plans(fuzzer.files, cases), label="plan"))

    one()


def test_every_case_runs_clean_on_valid_inputs(fuzzer):
    """The registry's commands answer on the uncorrupted files (the oracle's references)."""
    for case in ALL_CASES:
        if case.name == "demo":
            continue
        outcome = fuzzer.baseline(case)[0]
        assert outcome.status == 0 and not outcome.error_lines, outcome.stderr


def test_fuzz_fast_subset(fuzzer):
    """A fixed sample (derandomized): the same cases on every run, in seconds."""
    _fuzz(fuzzer, FAST_EXAMPLES, derandomize=True)
    assert fuzzer.counts["total"] >= FAST_EXAMPLES


def test_fuzz_newer_commands(fuzzer):
    """A fixed sample of the commands added since issue 10 (check, peaks, export, report,
    import cb, import main), on recla's files and on pyyeti's real Nastran files."""
    _fuzz(fuzzer, FAST_NEWER_EXAMPLES, derandomize=True, cases=NEWER_CASES)
    newer = {case.name for case in NEWER_CASES}
    assert sum(v for k, v in fuzzer.counts.items()
               if k.split(" / ")[0] in newer) >= FAST_NEWER_EXAMPLES


@pytest.mark.benchmark
def test_fuzz_benchmark(fuzzer, capsys):
    """At least 500 random cases; prints the count of each kind and verdict."""
    _fuzz(fuzzer, BENCHMARK_EXAMPLES, derandomize=False, cases=ALL_CASES)
    counts = fuzzer.counts
    assert counts["total"] >= 500
    by_kind: Counter[tuple[str, str]] = Counter()
    by_command: Counter[tuple[str, str]] = Counter()
    for key, value in counts.items():
        if key != "total":
            command, kind, verdict = key.split(" / ")
            by_kind[(kind, verdict)] += value
            by_command[(command, verdict)] += value
    with capsys.disabled():
        print(f"\nfuzz cases run: {counts['total']}")
        for title, table in (("by kind", by_kind), ("by command", by_command)):
            print(f"{title}:")
            for name in sorted({k for k, _ in table}):
                print(f"  {name:<36} refused {table[(name, 'refused')]:4d}   "
                      f"answered {table[(name, 'answered')]:4d}")
