"""The ``recla`` command: a thin layer over the library and the file contract.

Each subcommand reads its inputs, calls the library and writes one output atomically. Any
library error (:class:`recla.errors.ReclaError`: bad input or a failed computation) and any
bad argument prints one line on stderr and exits with status 2, leaving no output file. An
interrupt (Ctrl-C) exits with status 130.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from typing import Any

from recla.cli import analysis, demo, model, results, sweep
from recla.cli.common import EXIT_INTERRUPTED, EXIT_USER_ERROR, Parser, input_files
from recla.cli.errors import describe, describe_warning
from recla.errors import ReclaError
from recla.version import __version__

DESCRIPTION = """\
Coupled loads reanalysis of a changed spacecraft from the original CLA's truncated modes.

The workflow: the spacecraft team reduces its model (reduce); the launch-vehicle vendor runs
the CLA and hands back a package (cla); after a design change the spacecraft team predicts
the new coupled response from the package alone (reanalyze) and judges it (compare, against
a re-run when one exists). Mode numbers in messages and tables count from 1.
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
    for module in (model, analysis, results, sweep, demo):
        module.register(sub)
    return parser


def _show_warning(message: Warning | str, category: type[Warning], *_: Any, **__: Any) -> None:
    print(f"recla: warning: {describe_warning(message, category)}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``recla`` command; return its exit status (also for bad arguments and --help)."""
    warnings.showwarning = _show_warning
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:
        code = exit_.code
        return code if isinstance(code, int) else 0 if code is None else EXIT_USER_ERROR
    try:
        args.run(args)
    except ReclaError as error:
        files = input_files(args)
        context = " + ".join(str(path) for path in files.values())
        print(f"recla {args.command}: error: {describe(error, files, context)}",
              file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. `recla compare ... | head`: the reader left, nothing to say
        sys.stderr.close()
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
