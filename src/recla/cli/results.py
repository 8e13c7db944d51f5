"""Subcommands on results: ``recla compare``, ``recla peaks`` and ``recla report``."""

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


def _labels(*paths: Path) -> Any:
    """The row labels of the first of ``paths`` that knows a group's (a result, then its
    reference)."""
    from recla.io.results import read_response_labels
    from recla.results.labels import ResponseLabels

    found = [read_response_labels(path) for path in paths]
    labels: dict[str, tuple[str, ...]] = {}
    on: dict[str, Any] = {}
    for item in reversed(found):
        labels.update(item.labels)
        on.update(item.on)
    return ResponseLabels(labels=labels, on=on)


def _compare(args: argparse.Namespace) -> None:
    from recla.io.results import read_responses
    from recla.results.compare import compare

    window = tuple(args.window) if args.window else None
    result, reference = read_responses(args.result), read_responses(args.reference)
    rows = compare(result, reference, window)
    labels = _labels(args.result, args.reference)
    if args.json:
        out = []
        for row in rows:
            names = labels.of(row.group, len(row.row_max_dev))
            item = dict(row.__dict__, label=names[row.at_row])
            item["rows"] = [{"row": k, "label": name, "max_dev": value}
                            for k, (name, value) in enumerate(zip(names, row.row_max_dev,
                                                                  strict=True))]
            out.append(_finite(item))
        print(json.dumps(out, indent=1))
        return
    print(f"{'case':<16} {'group':<24} {'max_dev':>11} {'peak_err':>11}  {'at row':>6}  label")
    for row in rows:
        name = labels.of(row.group, len(row.row_max_dev))[row.at_row]
        print(f"{row.case:<16} {row.group:<24} {row.max_dev:>11.4g} {row.peak_err:>+11.4g}"
              f"  {row.at_row:>6}  {name}")


def register(sub: Any) -> None:
    """Add ``compare`` to the subcommands."""
    p = command(
        sub, "compare",
        help="max_dev and peak_err of a result against a reference",
        description="Compare every response group of RESULT with REFERENCE, case by case. "
        "Over the time window, with y the result and y_ref the reference, over every row and "
        "sample of a group:\n"
        "  max_dev  = max|y - y_ref| / max|y_ref|  (the worst deviation, a fraction of the "
        "peak)\n"
        "  peak_err = (max|y| - max|y_ref|) / max|y_ref|  (signed; negative under-predicts)\n"
        "'at row' is the row (0-based) where the largest deviation occurs and 'label' its "
        "label (from the result's component, else the reference's). --json gives every "
        "row's max_dev with its label.",
        examples="  recla compare conv.h5 rerun.h5\n  recla compare conv.h5 rerun.h5 --json",
        run=_compare,
        files={"result": "result", "reference": "reference"},
    )
    p.add_argument("result", type=Path, metavar="RESULT.h5",
                   help="a reanalysis result or a CLA package")
    p.add_argument("reference", type=Path, metavar="REFERENCE.h5",
                   help="the file to compare with, typically the full re-run CLA")
    p.add_argument("--json", action="store_true",
                   help="print JSON, with per-row max_dev and labels")
    p.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"),
                   help="compare only samples with T0 <= t <= T1 (s)")
