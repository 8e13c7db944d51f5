"""What every subcommand shares: the parser class, output checks, progress, option groups."""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO, TypeVar

from recla.errors import InputError

EXIT_USER_ERROR = 2
"""The exit status of every user error: bad arguments, bad input, a failed computation."""

EXIT_INTERRUPTED = 130
"""The exit status of an interrupted command (as for Ctrl-C in a shell)."""

Run = Callable[[argparse.Namespace], None]
T = TypeVar("T")


class Formatter(argparse.RawDescriptionHelpFormatter):
    """Help that wraps the description's and epilog's paragraphs to the terminal and keeps
    indented lines (lists, examples, formulas) as written, wrapping a long one under its
    own indent."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        lines: list[str] = []
        for paragraph in text.split("\n\n"):
            if lines:
                lines.append("")
            plain: list[str] = []
            for line in paragraph.splitlines():
                if line.startswith(" "):
                    lines.extend(_wrap(" ".join(plain), width, indent, indent))
                    plain = []
                    body = line.lstrip()
                    hang = indent + " " * (len(line) - len(body) + _label_width(body))
                    lines.extend(_wrap(body, width, indent + line[: len(line) - len(body)],
                                       hang))
                else:
                    plain.append(line)
            lines.extend(_wrap(" ".join(plain), width, indent, indent))
        return "\n".join(lines)


def _label_width(line: str) -> int:
    """The width of a list item's label (``name   text``: up to the text), else 2."""
    head, gap, _ = line.partition("  ")
    if not gap:
        return 2
    rest = line[len(head):]
    return len(head) + len(rest) - len(rest.lstrip())


def _wrap(text: str, width: int, first: str, rest: str) -> list[str]:
    if not text.strip():
        return []
    return textwrap.wrap(text, width, initial_indent=first, subsequent_indent=rest,
                         break_on_hyphens=False, break_long_words=False)


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, and whose help keeps its layout."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", Formatter)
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
    warning_files: Mapping[str, str] | None = None,
) -> argparse.ArgumentParser:
    """Add a subcommand with its help, examples epilog and run function.

    ``files`` maps the model names the library's errors use to the argument that holds each
    model's file (``{"main": "main", "component": "component"}``): the command's errors are
    then located in the user's files. ``warning_files`` adds files that only warnings name
    (an import's output: a warning on the main structure's ``/M`` names the file written).
    """
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=help, description=description, epilog="examples:\n" + examples.rstrip()
    )
    parser.set_defaults(run=run, files=dict(files or {}),
                        warning_files=dict(warning_files or {}))
    return parser


def input_files(args: argparse.Namespace) -> dict[str, Path]:
    """The files of the models a command read, by model name (see :func:`command`)."""
    return {model: getattr(args, attr) for model, attr in args.files.items()}


def warned_files(args: argparse.Namespace) -> dict[str, Path]:
    """The files a command's warnings name, by model name: its inputs and its
    ``warning_files`` (see :func:`command`)."""
    return {**input_files(args),
            **{model: getattr(args, attr) for model, attr in args.warning_files.items()}}


def not_an_input(output: Path, *inputs: Path, folder: bool = False) -> None:
    """Refuse an output that is one of the inputs (also through a link or another spelling),
    or that cannot be written (no such directory; a folder where a file goes, or the
    reverse), before the command computes anything."""
    from recla.io.atomic import check_destination

    check_destination(output, folder=folder)
    for path in inputs:
        if output.exists() and path.exists() and os.path.samefile(output, path):
            raise InputError(f"is also an input ({path}); refusing to overwrite it",
                             file=str(output))
        if folder and inside(path, output):
            raise InputError(f"holds the input {path}, which replacing the folder would "
                             "delete; write the output elsewhere", file=str(output))


def inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` lies inside ``folder`` (also through a link or another spelling)."""
    return Path(folder).resolve() in Path(path).resolve().parents


def add_truncation(parser: argparse.ArgumentParser, what: str) -> None:
    """``--modes N`` or ``--fmax HZ`` (mutually exclusive)."""
    group = parser.add_mutually_exclusive_group()
    rigid = ", rigid-body modes included (N must keep them all)" if what == "system" else ""
    group.add_argument("--modes", type=int, metavar="N",
                       help=f"keep the lowest N {what} modes, N >= 1{rigid}")
    group.add_argument("--fmax", type=float, metavar="HZ",
                       help=f"keep every {what} mode up to HZ hertz, a finite HZ > 0")


def add_output(parser: argparse.ArgumentParser, metavar: str, what: str) -> None:
    """The required ``-o/--output``."""
    parser.add_argument("-o", "--output", type=Path, required=True, metavar=metavar,
                        help=f"{what}, written atomically (an existing file is replaced only "
                             "on success)")


def draws_progress(stream: TextIO | None = None) -> bool:
    """Whether progress is shown: only when stderr (or ``stream``) is a terminal, so that
    what a script or a log captures of a failed command is its one error line."""
    isatty = getattr(stream or sys.stderr, "isatty", None)
    return bool(isatty and isatty())


class TerminalProgress:
    """Progress on stderr: ``[tag] message`` lines, and a tqdm bar over like steps.

    Both are drawn only when stderr is a terminal; into a file or a pipe nothing is written,
    so an error stays one line.
    """

    def __init__(self, tag: str, stream: TextIO | None = None) -> None:
        self.tag = tag
        self.stream = stream

    @property
    def _stream(self) -> TextIO:
        return self.stream or sys.stderr

    def __call__(self, message: str) -> None:
        """Print ``[tag] message`` (above a bar being drawn), on a terminal."""
        if not draws_progress(self._stream):
            return
        from tqdm import tqdm

        tqdm.write(f"[{self.tag}] {message}", file=self._stream)
        self._stream.flush()

    def track(self, items: Sequence[T], what: str) -> Iterable[T]:
        """``items``, with a progress bar and its time estimate on a terminal."""
        if not draws_progress(self._stream):
            return items
        from tqdm import tqdm

        return tqdm(items, desc=f"[{self.tag}] {what}", file=self._stream, leave=True,
                    dynamic_ncols=True, unit="step")


def progress(tag: str) -> TerminalProgress:
    """The progress reporter of a command tagged ``tag`` (:class:`TerminalProgress`)."""
    return TerminalProgress(tag)


def progress_bar(iterable: Iterable[T] | None = None, **options: Any) -> Any:
    """A tqdm progress bar on stderr, drawn only when stderr is a terminal.

    ``options`` go to :class:`tqdm.tqdm` (``total``, ``desc``, ``unit``, ...); the bar is
    created disabled otherwise, so it can be used the same way in every case::

        for case in progress_bar(cases, desc="cases"):
            ...
    """
    from tqdm import tqdm

    options.setdefault("file", sys.stderr)
    options.setdefault("leave", False)
    return tqdm(iterable, disable=not draws_progress(), **options)
