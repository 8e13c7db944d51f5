"""The ``recla`` command: a thin layer over the library and the file contract.

Each subcommand reads its inputs, calls the library and writes one output atomically. Any
library error (:class:`recla.errors.ReclaError`: bad input or a failed computation) and any
bad argument prints one line on stderr and exits with status 2, leaving no output file.

SIGINT and SIGTERM end a command with one line and status 130 or 143 (128 + the signal),
after the writers have removed their temporary files. Python's default SIGTERM action kills
the process without running ``finally`` blocks, so :func:`main` installs a handler that raises
:class:`Terminated` instead (and restores the previous one when it returns). Any other
exception is a bug: one line naming it, status 1, and the traceback only with
``RECLA_TRACEBACK=1``.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import FrameType
from typing import Any

from recla.cli import analysis, demo, model, nastran, results, sweep
from recla.cli.common import EXIT_USER_ERROR, Parser, input_files, warned_files
from recla.cli.errors import describe, describe_warning
from recla.errors import ReclaError
from recla.version import __version__

DESCRIPTION = """\
Coupled loads reanalysis of a changed spacecraft from the original CLA's truncated modes.

The workflow: the spacecraft team reduces its model (reduce); the launch-vehicle vendor runs
the CLA and hands back a package (cla); after a design change the spacecraft team predicts
the new coupled response from the package alone (reanalyze) and judges it (compare, against
a re-run when one exists).

Mode and slot numbers in messages and tables count from 1; DOF and row indices count from 0,
as in the files. A bad input or option gets one line on stderr naming the file and dataset
(or the option) and exit status 2, and leaves no output behind.
"""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``recla`` command."""
    parser = Parser(prog="recla", description=DESCRIPTION,
                    epilog="examples:\n  recla demo beam -o demo-output/beam\n"
                           "  recla reanalyze --help")
    parser.add_argument("--version", action="version", version=f"recla {__version__}",
                        help="print recla's version and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser,
                                metavar="COMMAND")
    for module in (nastran, model, analysis, results, sweep, demo):
        module.register(sub)
    return parser


_SHOWN: set[str] = set()
"""The warnings already printed in this run: each is printed once."""

_FILES: dict[str, Any] = {}
"""The files of the models the running command reads, by model name (for warnings)."""


def _show_warning(message: Warning | str, category: type[Warning], *_: Any, **__: Any) -> None:
    text = describe_warning(message, category, _FILES)
    if text in _SHOWN:
        return
    _SHOWN.add(text)
    print(f"recla: warning: {text}", file=sys.stderr)


EXIT_BUG = 1
"""The exit status of an unexpected exception (a bug in recla)."""


class Terminated(BaseException):
    """SIGTERM, raised as an exception so that ``finally`` blocks clean up (like
    :class:`KeyboardInterrupt` for SIGINT). A BaseException: ``except Exception`` keeps out."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum: int, _frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Turn SIGTERM into :class:`Terminated` in the block (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``recla`` command; return its exit status (also for bad arguments and --help)."""
    warnings.showwarning = _show_warning
    _SHOWN.clear()
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:
        code = exit_.code
        return code if isinstance(code, int) else 0 if code is None else EXIT_USER_ERROR
    name = " ".join(["recla", args.command, *([args.kind] if args.command == "import" else [])])
    _FILES.clear()
    _FILES.update(warned_files(args))
    try:
        with _sigterm_raises():
            args.run(args)
    except ReclaError as error:
        files = input_files(args)
        context = " + ".join(str(path) for path in files.values())
        print(f"{name}: error: {describe(error, files, context)}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # e.g. `recla compare ... | head`: the reader left, nothing to say
        sys.stderr.close()
        return 0
    except (KeyboardInterrupt, Terminated) as interrupt:
        signum = interrupt.signum if isinstance(interrupt, Terminated) else signal.SIGINT
        note = getattr(args, "interrupt_note", "no partial output is left")
        print(f"{name}: interrupted by {signal.Signals(signum).name}; {note}", file=sys.stderr)
        return 128 + int(signum)
    except Exception as bug:
        if os.environ.get("RECLA_TRACEBACK"):
            raise
        text = " ".join(str(bug).split()) or "no message"
        print(f"{name}: internal error: {type(bug).__name__}: {text} (a bug in recla; "
              "please report it; RECLA_TRACEBACK=1 shows the traceback)", file=sys.stderr)
        return EXIT_BUG
    return 0


if __name__ == "__main__":
    sys.exit(main())
