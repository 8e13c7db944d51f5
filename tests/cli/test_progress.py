"""Progress of long steps: messages and bars on a terminal only, nothing into a file or a pipe
(so that a failed command's stderr is its one error line)."""

from __future__ import annotations

import io

from recla.cli.common import TerminalProgress
from recla.progress import track


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_plain_callable_hears_once_per_sequence():
    heard: list[str] = []
    assert list(track(heard.append, [1, 2, 3], "sweep")) == [1, 2, 3]
    assert heard == ["sweep: 3 steps"]
    assert list(track(None, [1], "x")) == [1]


def test_nothing_into_a_pipe():
    stream = io.StringIO()
    progress = TerminalProgress("demo", stream)
    progress("start")
    assert list(track(progress, range(5), "sweep over 5 truncations")) == list(range(5))
    assert stream.getvalue() == ""


def test_a_bar_with_a_time_estimate_on_a_terminal():
    stream = Terminal()
    progress = TerminalProgress("demo", stream)
    assert list(track(progress, range(5), "sweep")) == list(range(5))
    text = stream.getvalue()
    assert "[demo] sweep" in text and "5/5" in text and "100%" in text
    assert "<" in text  # tqdm's elapsed<remaining estimate
