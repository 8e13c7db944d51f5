"""``recla sweep``: reanalyse many variants of the component from one package, on dask."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from recla.cli.common import add_output, command, not_an_input


def _bar(total: int, done: int, phase: str) -> Callable[[int], None]:
    """A tqdm bar of one phase of the sweep on stderr, drawn only when stderr is a terminal."""
    from tqdm import tqdm

    bar = tqdm(total=total, initial=done, unit="variant", desc=phase, file=sys.stderr,
               disable=not sys.stderr.isatty(), dynamic_ncols=True)

    def update(n: int) -> None:
        bar.update(n)
        if bar.n >= total:
            bar.close()  # the next phase's bar takes its line
    return update


def _sweep(args: argparse.Namespace) -> None:
    from recla.errors import InputError
    from recla.sweep.parts import parts_folder
    from recla.sweep.run import run_sweep
    from recla.sweep.variant import SweepOptions

    not_an_input(args.output, args.package, args.variants)
    if args.workers is not None and args.scheduler is not None:
        raise InputError("give --workers or --scheduler, not both", parameter="workers")
    if args.workers is not None and args.workers < 0:
        raise InputError(f"is {args.workers}, expected 0 or more", parameter="workers")
    options = SweepOptions(method=args.method, damping=args.damping, pair=args.pair,
                           pair_basis=args.pair_basis, histories=args.histories)
    # What the command line says if the sweep is interrupted (recla.cli.main).
    args.interrupt_note = (f"the finished variants are kept in {parts_folder(args.output)}; "
                           "run the same command again to resume")
    summary = run_sweep(args.package, args.variants, args.output, options,
                        workers=args.workers, scheduler=args.scheduler, progress=_bar)
    verdicts = ", ".join(f"{n} {v}" for v, n in sorted(summary.verdicts.items()))
    ok = summary.n_variants - len(summary.failed)
    print(f"{args.output}: {summary.n_variants} variants ({summary.resumed} resumed), "
          f"{ok} ok, {len(summary.failed)} failed; trust: {verdicts or 'none'}")
    for name, error in summary.failed.items():
        print(f"  failed: {name}: {error}")


def register(sub: Any) -> None:
    """Add ``sweep`` to the subcommands."""
    from recla.reanalysis.methods import METHODS
    from recla.reanalysis.solve import DAMPING_RULES

    p = command(
        sub, "sweep",
        help="reanalyse many design variants of the component from one package (dask)",
        description="Reanalyse every variant of VARIANTS from the CLA package, on "
        "dask.distributed, and write per variant the peaks of every case, group and row "
        "(max and min with their times) and the trust verdict, and the envelopes across the "
        "variants. VARIANTS is a folder of changed component files (each a variant named by "
        "its file's stem) or a TOML spec of scale factors on the package component's modes, "
        "fixed or Monte Carlo draws (docs/sweep.md).\n\n"
        "Each finished variant is recorded at once in the side folder SWEEP.h5.parts/; an "
        "interrupted sweep run again with the same arguments computes only what is missing "
        "(and refuses if an input or argument changed). A variant that fails is recorded "
        "with its error and the sweep goes on.\n\n"
        "--scheduler joins an existing dask cluster: dask sends the package and the tasks to "
        "its workers by pickling them, so join only a cluster you trust as your own machine.",
        examples="  recla sweep cla.h5 variants/ -o sweep.h5 --method conversion\n"
                 "  recla sweep cla.h5 mc.toml -o mc.h5 --method conversion --workers 2\n"
                 "  recla sweep cla.h5 mc.toml -o mc.h5 --method conversion "
                 "--scheduler tcp://scheduler.example:8786",
        run=_sweep,
        files={"package": "package"},
    )
    p.add_argument("package", type=Path, metavar="CLA.h5",
                   help="the CLA package that recla cla wrote")
    p.add_argument("variants", type=Path, metavar="VARIANTS",
                   help="a folder of changed component files (*.h5), or a TOML spec of "
                        "parametric variants")
    add_output(p, "SWEEP.h5", "the sweep file to write")
    p.add_argument("--method", required=True, choices=list(METHODS), metavar="METHOD",
                   help="the reanalysis method of every variant: "
                        f"{', '.join(METHODS)} (see recla reanalyze --help)")
    p.add_argument("--damping", default="modal", choices=list(DAMPING_RULES),
                   help="the damping rule, as for recla reanalyze (default modal)")
    p.add_argument("--pair", default="slot", choices=["slot", "mac"],
                   help="slot (default) or mac pairing of each variant's modes, as for "
                        "recla reanalyze")
    p.add_argument("--pair-basis", default="dtm", metavar="NAME",
                   help="recovery matrix whose shapes the MAC compares, or 'mass' (default "
                        "dtm)")
    p.add_argument("--histories", action="store_true",
                   help="also write every variant's full time histories (large)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local worker processes, one thread each (default: one per core; "
                            "0 computes in this process without dask)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="join the dask scheduler at ADDRESS instead of starting workers "
                            "(trusts that cluster: see above)")
