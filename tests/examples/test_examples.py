"""Examples are tests: every script in examples/ runs, and says what the README says."""

from __future__ import annotations

import contextlib
import io
import runpy
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parents[2] / "examples"


def _run(name: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        runpy.run_path(str(EXAMPLES / name), run_name="__main__")
    return out.getvalue()


def test_every_example_is_tested():
    assert {p.name for p in EXAMPLES.glob("*.py")} == {"worked_example.py"}


@pytest.mark.filterwarnings("ignore::recla.dynamics.modal.TruncationWarning")
def test_worked_example_ranks_the_methods_as_the_readme_says():
    lines = _run("worked_example.py").splitlines()
    assert lines[0] == "package: 13 system modes (5 rigid) up to 63.53 Hz"
    error = {line.split()[0]: float(line.split()[1]) for line in lines[2:]}
    assert set(error) == {"projection", "conversion", "residual", "residual-guyan",
                          "residual-vectors", "enriched", "enriched-residual",
                          "enriched-residual-2", "auto"}
    # Conversion beats projection; the residual vectors beat both; at 5+8 the enriched basis
    # spans the beam's response, so it is exact to roundoff, with or without the residual
    # flexibility; auto runs enriched-residual-2, the package having both blocks of residual
    # vectors.
    assert error["enriched"] < 1e-8 < error["residual-vectors"] < error["conversion"]
    assert error["enriched-residual"] < 1e-8 and error["enriched-residual-2"] < 1e-8
    assert error["auto"] == error["enriched-residual-2"]
    assert error["conversion"] < error["projection"]
    assert error["residual"] == pytest.approx(error["residual-guyan"], rel=1e-6)  # no mass change
