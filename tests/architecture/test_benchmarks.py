"""The benchmarks still run: every script answers ``--help``, and the ones that wrap library
functions to measure a variant reproduce their documented beam rows.

Benchmarks are where docs/accuracy.md's numbers come from, and several of them replace a
library function with a wrapper of the same signature (the one-block orthogonalisation, the
quasi-static cut, the residual block's watch). A change of that signature breaks them
silently: ``benchmarks/residual_block.py`` stopped running for a while on 2026-12-25, when
``orthogonal_blocks`` took a floor per block, and nothing in the suite noticed.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
SCRIPTS = sorted((ROOT / "benchmarks").glob("*.py"))


def _run(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=timeout, check=False)


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_every_benchmark_answers_help(script):
    done = _run(str(script), "--help", timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "usage:" in done.stdout


def test_the_one_block_variant_reproduces_its_beam_row():
    """docs/accuracy.md, "The second block of residual vectors": the beam, one block."""
    done = _run("benchmarks/second_block.py", "--models", "beam", "--variants", "one-block")
    assert done.returncode == 0, done.stderr[-2000:]
    assert "| beam (24) | one-block | 0 / 1 | 0 / 0 | 0 of 128 | 0 (0) |" in done.stdout


def test_the_residual_block_watch_reproduces_its_beam_counts():
    """docs/accuracy.md, "A fragile block": the beam's residual vectors as recla keeps them."""
    done = _run("benchmarks/residual_block.py", "--models", "beam")
    assert done.returncode == 0, done.stderr[-2000:]
    assert ("beam: 32 enriched-residual bases;" in done.stdout
            and "auto above the floor 0 of 24, above half 0" in done.stdout), done.stdout


def test_the_residual_modes_cut_runs_where_no_mode_qualifies():
    """docs/accuracy.md, "The loads' kinks": on the beam no residual Ritz mode is above the
    loads' Nyquist frequency, so the probe's cut leaves the library's counts."""
    done = _run("benchmarks/accuracy.py", "--models", "beam", "--quasi-static-cut",
                "nyquist-residual")
    assert done.returncode == 0, done.stderr[-2000:]
    assert ("enriched-residual-2 above the floor in 0, above half the floor in 0"
            in done.stdout), done.stdout[-2000:]
