"""Subcommands on results: ``recla compare``."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from recla.cli.common import command


def _finite(value: Any) -> Any:
    """JSON-safe: non-finite floats (a reference group that is all zero) become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _compare(args: argparse.Namespace) -> None:
    from recla.io.results import read_responses
    from recla.results.compare import compare

    window = tuple(args.window) if args.window else None
    result, reference = read_responses(args.result), read_responses(args.reference)
    rows = compare(result, reference, window)
    if args.json:
        print(json.dumps([_finite(row.__dict__) for row in rows], indent=1))
        return
    print(f"{'case':<16} {'group':<24} {'max_dev':>11} {'peak_err':>11}  at row")
    for row in rows:
        print(f"{row.case:<16} {row.group:<24} {row.max_dev:>11.4g} {row.peak_err:>+11.4g}"
              f"  {row.at_row}")


def register(sub: Any) -> None:
    """Add ``compare`` to the subcommands."""
    p = command(
        sub, "compare",
        help="max_dev and peak_err of a result against a reference",
        description="Compare every response group of RESULT with REFERENCE, case by case, "
        "over the samples in the time window. A group is one response array (component/d, "
        "outputs/a, recovery/dtm, ...); with y the result and y_ref the reference, its "
        "maxima run over every row and sample:\n\n"
        "  max_dev   max|y - y_ref| / max|y_ref|: the worst deviation, as a fraction of the "
        "reference's peak\n"
        "  peak_err  (max|y| - max|y_ref|) / max|y_ref|: the error of the peak, signed; "
        "negative under-predicts it (the unconservative side)\n"
        "  at row    the row of the group where the deviation is largest, counted from 0 as "
        "in the file's arrays\n\n"
        "Both files must hold the same load cases, sampled at the same times.",
        examples="  recla compare conv.h5 rerun.h5\n  recla compare conv.h5 rerun.h5 --json",
        run=_compare,
        files={"result": "result", "reference": "reference"},
    )
    p.add_argument("result", type=Path, metavar="RESULT.h5",
                   help="a reanalysis result or a CLA package")
    p.add_argument("reference", type=Path, metavar="REFERENCE.h5",
                   help="the file to compare with, typically the full re-run CLA")
    p.add_argument("--json", action="store_true",
                   help="print JSON instead of the table, with every row's max_dev")
    p.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"),
                   help="compare only samples with T0 <= t <= T1 (s)")
