"""Subcommands on results: ``recla compare``, ``recla peaks`` and ``recla report``."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from recla.cli.common import command, not_an_input, progress
from recla.errors import InputError

DEFAULT_WORST = 3
"""``--worst``'s default: ``ReportOptions().worst`` (not imported here, to keep ``recla --help``
free of matplotlib; tests/robustness/test_help.py holds the two equal)."""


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
    rows = compare(result, reference, window, elastic=args.elastic)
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


def _peaks(args: argparse.Namespace) -> None:
    from recla.io.atomic import together
    from recla.io.results import read_responses
    from recla.report.loads import (
        ENVELOPE_HEADER,
        PEAKS_HEADER,
        envelope_rows,
        labelled_peaks,
        peaks_rows,
        peaks_text,
        write_csv,
    )
    from recla.results.peaks import envelope

    if args.output is None and args.envelope is not None:
        raise InputError("needs -o PEAKS.csv: without it the tables are printed",
                         parameter="envelope")
    envelope_path = None
    if args.output is not None:
        envelope_path = args.envelope or args.output.with_name("envelope.csv")
        not_an_input(args.output, args.result)
        not_an_input(envelope_path, args.result)
        if envelope_path.absolute() == args.output.absolute() or (
                envelope_path.exists() and args.output.exists()
                and envelope_path.samefile(args.output)):
            raise InputError("is also the envelope's file; give --envelope another name",
                             file=str(args.output))
    responses = read_responses(args.result)
    peaks = labelled_peaks(responses, _labels(args.result))
    envelopes = envelope(peaks)
    if args.output is None or envelope_path is None:
        print(peaks_text(peaks, envelopes), end="")
        return
    with together() as group:  # both tables, or neither
        write_csv(args.output, PEAKS_HEADER, peaks_rows(peaks), group)
        write_csv(envelope_path, ENVELOPE_HEADER, envelope_rows(envelopes), group)
    rows = sum(p.n_rows for p in peaks)
    print(f"{args.output}: {rows} rows of {len(peaks)} case group(s); {envelope_path}: the "
          f"envelope over {len(responses)} case(s)")


def _report(args: argparse.Namespace) -> None:
    from recla.report.build import ReportOptions, write_report

    references = list(args.reference or [])
    not_an_input(args.output, args.result, *references, folder=True)
    options = ReportOptions(srs=not args.no_srs, srs_q=tuple(args.srs_q),
                            srs_band=tuple(args.srs_band) if args.srs_band else None,
                            srs_rows=args.srs_rows, worst=args.worst, title=args.title or "")
    report = write_report(args.result, args.output, references, options,
                          progress=progress("report"))
    print(f"{report.folder / 'index.html'}: {len(report.figures)} figures; "
          + ", ".join(p.name for p in report.files[1:]))


def register(sub: Any) -> None:
    """Add ``compare``, ``peaks`` and ``report`` to the subcommands."""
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
        "in the file's arrays, and its label (from the result's component, else the "
        "reference's)\n\n"
        "Both files must hold the same load cases, sampled at the same times. With "
        "--elastic, y and y_ref are the elastic parts: each file's rigid-body modes' share "
        "(stored beside its responses) is taken out first.",
        examples="  recla compare conv.h5 rerun.h5\n  recla compare conv.h5 rerun.h5 --json\n"
                 "  recla compare proj.h5 rerun.h5 --elastic",
        run=_compare,
        files={"result": "result", "reference": "reference"},
    )
    p.add_argument("result", type=Path, metavar="RESULT.h5",
                   help="a reanalysis result or a CLA package")
    p.add_argument("reference", type=Path, metavar="REFERENCE.h5",
                   help="the file to compare with, typically the full re-run CLA")
    p.add_argument("--json", action="store_true",
                   help="print JSON instead of the table, with every row's max_dev and label")
    p.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"),
                   help="compare only samples with T0 <= t <= T1 (s)")
    p.add_argument("--elastic", action="store_true",
                   help="compare the elastic parts: the rigid-body motion of a free-free "
                        "system taken out of both files' histories first (it grows without "
                        "bound under a net thrust)")

    p = command(
        sub, "peaks",
        help="labelled peak table of every recovered item, with times, and the envelope",
        description="For each load case, response group and row of RESULT: the label, the "
        "maximum and its time, the minimum and its time (ties go to the first sample), and "
        "the envelope over the cases (the largest maximum and the smallest minimum, with the "
        "case that set each). Without -o the tables are printed; with -o they are written as "
        "RFC 4180 CSV: PEAKS.csv (case,group,row,label,max,t_max,min,t_min) and the envelope "
        "(group,row,label,max,case_max,min,case_min). Rows count from 0 within their group.",
        examples="  recla peaks conv.h5\n  recla peaks conv.h5 -o peaks.csv\n"
                 "  recla peaks conv.h5 -o out/peaks.csv --envelope out/env.csv",
        run=_peaks,
        files={"result": "result"},
    )
    p.add_argument("result", type=Path, metavar="RESULT.h5",
                   help="a reanalysis result or a CLA package")
    p.add_argument("-o", "--output", type=Path, metavar="PEAKS.csv",
                   help="write the peak table as CSV (atomically) instead of printing it")
    p.add_argument("--envelope", type=Path, metavar="ENVELOPE.csv",
                   help="where the envelope CSV goes with -o (default: envelope.csv beside "
                        "PEAKS.csv)")

    p = command(
        sub, "report",
        help="the loads report: peak tables, percent differences, spectra, as offline HTML",
        description="Write DIR/index.html, readable offline (no network, no script), with a "
        "summary (method, trust verdict, inputs and their SHA-256), labelled peak tables per "
        "group, per-row percent differences against each --reference (pyyeti's rptpct: "
        "100 (absmax - absmax_ref) / absmax_ref; a row whose reference peak is below 1e-6 of "
        "its group's largest gets none, flagged), their histogram and magnitude-against-"
        "percent plot, overlays of the worst rows with their difference, and the shock "
        "response spectra of the acceleration rows (outputs/a and recovery items on a) over "
        "the references'. Beside it: peaks.csv, envelope.csv, compare.csv, srs.csv and "
        "figures/. DIR is built in a temporary folder beside it and renamed into place. See "
        "docs/report.md.",
        examples="  recla report conv.h5 -o report\n"
                 "  recla report conv.h5 --reference rerun.h5 --reference cycle1.h5 -o report\n"
                 "  recla report conv.h5 --reference rerun.h5 --srs-band 5 100 -o report",
        run=_report,
        files={"result": "result"},
    )
    p.add_argument("result", type=Path, metavar="RESULT.h5",
                   help="a reanalysis result or a CLA package")
    p.add_argument("--reference", type=Path, action="append", metavar="REF.h5",
                   help="a file to compare with (a previous cycle, a re-run CLA); repeat it "
                        "for several")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="DIR",
                   help="the report folder (replaced only when the new one is complete)")
    p.add_argument("--srs-q", type=float, nargs="+", default=[10.0, 25.0, 50.0], metavar="Q",
                   help="quality factors of the shock response spectra (default 10 25 50)")
    p.add_argument("--srs-band", type=float, nargs=2, metavar=("FMIN", "FMAX"),
                   help="the spectra's band in Hz, 24 frequencies an octave (default: "
                        "max(2 Hz, 2/T) to min(sr/5, 200 Hz))")
    p.add_argument("--srs-rows", type=int, default=3, metavar="N",
                   help="spectrum figures per acceleration group and case, for the rows of "
                        "largest peak (default 3; srs.csv holds every row)")
    p.add_argument("--no-srs", action="store_true",
                   help="leave out the shock response spectra (they need pyyeti)")
    p.add_argument("--worst", type=int, default=DEFAULT_WORST, metavar="N",
                   help="history overlays per reference, for the rows of largest |pct_diff| "
                        f"(default {DEFAULT_WORST})")
    p.add_argument("--title", metavar="TEXT",
                   help="the page's title (default: 'Loads report: ' and RESULT's file name)")
