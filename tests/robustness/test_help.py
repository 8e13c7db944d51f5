"""The help, walked programmatically: every command, argument and option says what it is,
each command ends with examples, ``--version`` works; and progress stays off a non-terminal.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import re

import pytest

from recla.cli import common
from recla.cli.main import build_parser, main
from recla.reanalysis.methods import METHODS, NEEDS_RESIDUAL
from recla.version import __version__


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {"": parser, **sub.choices}


def _help(argv: list[str], columns: int = 80) -> str:
    out = io.StringIO()
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("COLUMNS", str(columns))
        with contextlib.redirect_stdout(out):
            assert main([*argv, "--help"]) == 0
    return out.getvalue()


COMMANDS = sorted(name for name in _commands() if name)


def test_every_command_has_a_help_line_a_description_and_examples():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    summaries = {action.dest: action.help for action in sub._choices_actions}
    assert set(summaries) == set(COMMANDS)
    for name, command in _commands().items():
        if name:
            assert summaries[name] and len(summaries[name]) > 20, name
        assert command.description and len(command.description) > 60, name
        assert command.epilog and command.epilog.startswith("examples:\n"), name
        examples = command.epilog.splitlines()[1:]
        assert examples and all(line.startswith(f"  recla {name}".rstrip()) or
                                line.startswith("  recla ") for line in examples), name


def test_every_argument_and_option_has_a_sentence():
    for name, command in _commands().items():
        for action in command._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            what = action.option_strings or [action.dest]
            assert action.help and action.help != argparse.SUPPRESS, (name, what)
            assert len(action.help.split()) >= 4, (name, what, action.help)


def test_the_help_has_no_markup_and_fits_the_terminal():
    for name in ["", *COMMANDS]:
        text = _help([name] if name else [])
        assert "`" not in text and ":class:" not in text and "``" not in text, name
        body = text.split("\n\n", 1)[1]  # past the usage, which argparse lays out itself
        long = [line for line in body.splitlines() if len(line) > 80
                and not line.lstrip().startswith("{")]
        assert not long, (name, long)


def test_version():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["--version"]) == 0
    assert out.getvalue() == f"recla {__version__}\n"


def test_the_help_says_how_things_are_numbered_and_what_the_metrics_are():
    top = _help([])
    assert "Mode and slot numbers in messages and tables count from 1" in top
    compare = " ".join(_help(["compare"]).split())
    assert "max_dev max|y - y_ref| / max|y_ref|" in compare
    assert "peak_err (max|y| - max|y_ref|) / max|y_ref|" in compare
    assert "counted from 0" in compare


def test_the_methods_are_explained_with_what_they_need():
    text = " ".join(_help(["reanalyze"]).split())
    for method in METHODS:
        assert re.search(rf"\b{re.escape(method)}\b", text)
    for method in NEEDS_RESIDUAL:
        entry = text.split(f" {method} ", 1)[1]
        assert "(needs cla --residual-flexibility)" in entry.split(" residual")[0] or \
            "(needs cla --residual-flexibility)" in entry[:200], method
    assert "modal (default)" in text and "projected:" in text
    assert "(default 0" in " ".join(_help(["reduce"]).split())


# --------------------------------------------------------------------------- progress


class _Stream(io.StringIO):
    def __init__(self, tty: bool) -> None:
        super().__init__()
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


@pytest.mark.parametrize("tty", [False, True])
def test_progress_draws_only_on_a_terminal(monkeypatch, tty):
    stream = _Stream(tty)
    monkeypatch.setattr(common.sys, "stderr", stream)
    common.progress("beam")("solving")
    assert list(common.progress_bar(range(3), desc="cases")) == [0, 1, 2]
    text = stream.getvalue()
    if tty:
        assert "[beam] solving" in text and "cases" in text
    else:
        assert text == ""


def test_the_worst_default_in_the_help_is_the_reports():
    """``recla report --worst`` states its default without importing the report (matplotlib)
    for ``--help``; it must be ReportOptions' own."""
    from recla.cli.results import DEFAULT_WORST
    from recla.report.build import ReportOptions

    assert DEFAULT_WORST == ReportOptions().worst
    assert f"(default {DEFAULT_WORST})" in " ".join(_help(["report"], columns=200).split())
