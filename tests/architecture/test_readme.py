"""The README's numbers are checked, not typed by hand: the test count against collection."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]


def _full_run(config: pytest.Config) -> bool:
    """Whether this session collected the whole default suite (``pytest`` with no selection)."""
    tests = (ROOT / "tests").resolve()
    args = [Path(a).resolve() for a in config.args]
    return (args == [tests] and not config.getoption("keyword")
            and config.getoption("markexpr") == "not benchmark")


def test_readme_states_the_number_of_tests(request):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    stated = re.search(r"ruff, mypy and the (\d+) tests of the suite", text)
    assert stated, "the README's Development section no longer states the test count"
    if not _full_run(request.config):
        pytest.skip("the count is checked only when the whole suite is collected")
    assert int(stated.group(1)) == len(request.session.items), (
        f"README.md says {stated.group(1)} tests; the suite has {len(request.session.items)}"
    )
