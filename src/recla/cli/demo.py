"""``recla demo``: the demonstrations."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import command, not_an_input, progress
from recla.errors import InputError

DEFAULT_DOF = 100_000
"""``demo lv --dof``'s default."""


APPLIES_TO = {"size": ("sclv",), "case_set": ("beam", "sclv"), "dof": ("lv",)}
"""The demonstrations each option is for: given to another, it is refused, not ignored."""


def check_options(args: argparse.Namespace) -> None:
    """Refuse an option given for a demonstration it does not apply to."""
    for name, demos in APPLIES_TO.items():
        value = getattr(args, name)
        if value not in (None, False) and args.name not in demos:
            raise InputError(f"applies to the {' and '.join(demos)} demonstration"
                             f"{'s' if len(demos) > 1 else ''} only, not to {args.name}",
                             parameter=name)


def _demo(args: argparse.Namespace) -> None:
    check_options(args)
    if args.output.parent.is_dir():  # else the demo makes it
        not_an_input(args.output, folder=True)
    if args.name == "beam":
        from recla.demos import beam_report

        beam_report.main(args.output, sweep=args.sweep, progress=progress("beam"),
                         case_set=args.case_set)
    elif args.name == "nastran":
        from recla.demos import nastran_report

        nastran_report.main(args.output, sweep=args.sweep, progress=progress("nastran"))
    elif args.name == "lv":
        from recla.demos import lv_report

        lv_report.main(args.output, dof=args.dof or DEFAULT_DOF, progress=progress("lv"))
    else:
        from recla.demos import sclv_report

        sclv_report.main(args.output, size=args.size or "full", sweep=args.sweep,
                         progress=progress("sclv"), case_set=args.case_set)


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
        "it and renamed into place when complete. lv: a launch vehicle at scale, a shell "
        "model of about --dof DOFs carrying the SC-LV spacecraft, with two load cases; it "
        "writes the model files (lv.h5, sc.h5, sc_changed.h5) and summary.json, ready for "
        "recla cla and recla reanalyze.",
        examples="  recla demo beam -o demo-output/beam --case-set\n"
                 "  recla demo sclv --size small -o /tmp/sclv\n"
                 "  recla demo nastran -o demo-output/nastran\n"
                 "  recla demo lv --dof 100000 -o /tmp/lv && "
                 "recla cla /tmp/lv/lv.h5 /tmp/lv/sc.h5 -o /tmp/cla.h5 --modes 100",
        run=_demo,
    )
    p.add_argument("name", choices=["beam", "sclv", "nastran", "lv"],
                   help="which demonstration: beam (the paper's two beams), sclv (the "
                        "spacecraft on a launch vehicle; --size small for a quick look), "
                        "nastran (pyyeti's real outboard on the real inboard) or lv (a shell "
                        "launch vehicle of --dof DOFs, for scale)")
    p.add_argument("--size", choices=["full", "small"],
                   help="sclv only: the paper's model size (full, the default), or a coarse "
                        "one for a quick look")
    p.add_argument("--sweep", action=argparse.BooleanOptionalAction, default=True,
                   help="also sweep the number of retained modes, for the error and trust "
                        "figures (default; --no-sweep skips it, the slow part)")
    p.add_argument("--dof", type=int, metavar="N",
                   help=f"lv only: the launch vehicle's size in DOFs, about (default "
                        f"{DEFAULT_DOF}; 1000 to 2000000)")
    p.add_argument("--case-set", action="store_true",
                   help="beam and sclv only: also run the model's accuracy case set (every change, "
                        "truncation and method against full re-runs, docs/accuracy.md) and "
                        "write case_set.md; about a minute for beam, five for sclv")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="DIR",
                   help="the folder to write (replaced only when the new one is complete)")
