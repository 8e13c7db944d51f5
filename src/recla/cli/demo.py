"""``recla demo``: the demonstrations."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import command, not_an_input, progress
from recla.errors import InputError


def _demo(args: argparse.Namespace) -> None:
    if args.size is not None and args.name != "sclv":
        raise InputError(f"applies to the sclv demonstration only, not to {args.name}",
                         parameter="size")
    if args.output.parent.is_dir():  # else the demo makes it
        not_an_input(args.output, folder=True)
    if args.name == "beam":
        from recla.demos import beam_report

        beam_report.main(args.output, sweep=args.sweep, progress=progress("beam"))
    elif args.name == "nastran":
        from recla.demos import nastran_report

        nastran_report.main(args.output, sweep=args.sweep, progress=progress("nastran"))
    else:
        from recla.demos import sclv_report

        sclv_report.main(args.output, size=args.size or "full", sweep=args.sweep,
                         progress=progress("sclv"))


def register(sub: Any) -> None:
    """Add ``demo`` to the subcommands."""
    p = command(
        sub, "demo",
        help="run the paper's demonstrations and write their tables, figures and files",
        description="beam: the paper's two-beam example (Tables 1-2, Figs. 2-3). sclv: the "
        "spacecraft on a launch vehicle (Tables 3-4, Figs. 5-6). nastran: pyyeti's real outboard "
        "(a Nastran CB set) on the real inboard, a 30 % stiffer outboard under TOES (needs "
        "pyyeti). Each writes its tables, "
        "summary.json, figures and model files into DIR, built in a temporary folder beside "
        "it and renamed into place when complete.",
        examples="  recla demo beam -o demo-output/beam\n"
                 "  recla demo sclv --size small -o /tmp/sclv\n"
                 "  recla demo nastran -o demo-output/nastran",
        run=_demo,
    )
    p.add_argument("name", choices=["beam", "sclv", "nastran"],
                   help="which demonstration: beam (the paper's two beams), sclv (the "
                        "spacecraft on a launch vehicle; --size small for a quick look) or "
                        "nastran (pyyeti's real outboard on the real inboard)")
    p.add_argument("--size", choices=["full", "small"],
                   help="sclv only: the paper's model size (full, the default), or a coarse "
                        "one for a quick look")
    p.add_argument("--sweep", action=argparse.BooleanOptionalAction, default=True,
                   help="also sweep the number of retained modes, for the error and trust "
                        "figures (default; --no-sweep skips it, the slow part)")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="DIR",
                   help="the folder to write (replaced only when the new one is complete)")
