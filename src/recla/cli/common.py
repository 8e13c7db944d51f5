"""What every subcommand shares: the parser class, output checks, progress, option groups."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NoReturn

from recla.errors import InputError

EXIT_USER_ERROR = 2
"""The exit status of every user error: bad arguments, bad input, a failed computation."""

EXIT_INTERRUPTED = 130
"""The exit status of an interrupted command (as for Ctrl-C in a shell)."""

Run = Callable[[argparse.Namespace], None]


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, and whose help keeps its layout."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USER_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def command(
    sub: Any,
    name: str,
    *,
    help: str,
    description: str,
    examples: str,
    run: Run,
    files: Mapping[str, str] | None = None,
) -> argparse.ArgumentParser:
    """Add a subcommand with its help, examples epilog and run function.

    ``files`` maps the model names the library's errors use to the argument that holds each
    model's file (``{"main": "main", "component": "component"}``): the command's errors are
    then located in the user's files.
    """
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=help, description=description, epilog="examples:\n" + examples.rstrip()
    )
    parser.set_defaults(run=run, files=dict(files or {}))
    return parser


def input_files(args: argparse.Namespace) -> dict[str, Path]:
    """The files of the models a command read, by model name (see :func:`command`)."""
    return {model: getattr(args, attr) for model, attr in args.files.items()}


def not_an_input(output: Path, *inputs: Path) -> None:
    """Refuse an output that is one of the inputs (also through a link or another spelling)."""
    for path in inputs:
        if output.exists() and path.exists() and os.path.samefile(output, path):
            raise InputError(f"is also an input ({path}); refusing to overwrite it",
                             file=str(output))


def add_truncation(parser: argparse.ArgumentParser, what: str) -> None:
    """``--modes N`` or ``--fmax HZ`` (mutually exclusive)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--modes", type=int, metavar="N",
                       help=f"keep the lowest N {what} modes (rigid-body modes included)")
    group.add_argument("--fmax", type=float, metavar="HZ",
                       help=f"keep every {what} mode up to HZ hertz")


def add_output(parser: argparse.ArgumentParser, metavar: str, what: str) -> None:
    """The required ``-o/--output``."""
    parser.add_argument("-o", "--output", type=Path, required=True, metavar=metavar,
                        help=f"{what}, written atomically (an existing file is replaced only "
                             "on success)")


def progress(tag: str) -> Callable[[str], None]:
    """A progress callback that prints ``[tag] message`` on stderr."""

    def say(message: str) -> None:
        print(f"[{tag}] {message}", file=sys.stderr, flush=True)

    return say
