"""``recla demo``: the demonstrations."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import command, progress


def _demo(args: argparse.Namespace) -> None:
    if args.name == "beam":
        from recla.demos import beam_report

        beam_report.main(args.output, progress=progress("beam"), case_set=args.case_set)
    else:
        from recla.demos import sclv_report

        sclv_report.main(args.output, size=args.size, progress=progress("sclv"),
                         case_set=args.case_set)


def register(sub: Any) -> None:
    """Add ``demo`` to the subcommands."""
    p = command(
        sub, "demo",
        help="run the paper's demonstrations and write their tables, figures and files",
        description="beam: the paper's two-beam example (Tables 1-2, Figs. 2-3). sclv: the "
        "spacecraft on a launch vehicle (Tables 3-4, Figs. 5-6). Each writes its tables, "
        "summary.json, figures and model files into DIR, built in a temporary folder beside "
        "it and renamed into place when complete.",
        examples="  recla demo beam -o demo-output/beam --case-set\n"
                 "  recla demo sclv --size small -o /tmp/sclv",
        run=_demo,
    )
    p.add_argument("name", choices=["beam", "sclv"], help="which demonstration")
    p.add_argument("--size", default="full", choices=["full", "small"],
                   help="sclv: the paper's model size (default), or a coarse one for a quick "
                        "look")
    p.add_argument("--case-set", action="store_true",
                   help="also run the model's accuracy case set (every change, truncation and "
                        "method against full re-runs, docs/accuracy.md) and write case_set.md; "
                        "about a minute for beam, five for sclv")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="DIR",
                   help="the folder to write (replaced only when the new one is complete)")
