"""The loads deliverables as files: peak, envelope, comparison and spectrum tables (CSV).

Every table is RFC 4180 CSV (the :mod:`csv` module: fields with commas, quotes or line breaks
are quoted, lines end in CRLF), one header line, then one line per row. Numbers are written in
full precision (Python's shortest round-trip form); a missing number (a filtered percent
difference) is an empty field. Rows count from 0 within their group, as in the files.

=============  =========================================================================
file           columns
=============  =========================================================================
peaks.csv      case, group, row, label, max, t_max, min, t_min
envelope.csv   group, row, label, max, case_max, min, case_min
compare.csv    reference, case, group, row, label, peak, reference_peak, pct_diff
srs.csv        case, group, row, label, Q, frequency_hz, srs
=============  =========================================================================
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from recla.cms.recovery import CaseResponse
from recla.io.atomic import Together, write_text
from recla.results.compare import response_groups
from recla.results.labels import ResponseLabels
from recla.results.peaks import Envelope, Peaks, case_peaks
from recla.results.percent import PercentDiff
from recla.results.srs import Spectra

PEAKS_HEADER = ("case", "group", "row", "label", "max", "t_max", "min", "t_min")
ENVELOPE_HEADER = ("group", "row", "label", "max", "case_max", "min", "case_min")
COMPARE_HEADER = ("reference", "case", "group", "row", "label", "peak", "reference_peak",
                  "pct_diff")
SRS_HEADER = ("case", "group", "row", "label", "Q", "frequency_hz", "srs")


def number(value: Any) -> str:
    """A float in full precision, or ``""`` for NaN."""
    x = float(value)
    return "" if math.isnan(x) else repr(x)


def labelled_peaks(
    responses: Mapping[str, CaseResponse], labels: ResponseLabels
) -> list[Peaks]:
    """:func:`recla.results.peaks.case_peaks` with every group's labels (``"row k"`` where
    the file has none)."""
    names: dict[str, tuple[str, ...]] = {}
    for response in responses.values():
        for group, y in response_groups(response).items():
            names.setdefault(group, labels.of(group, y.shape[0]))
    return case_peaks(responses, names)


def peaks_rows(peaks: Iterable[Peaks]) -> list[list[str]]:
    """The lines of ``peaks.csv``."""
    return [[p.case, p.group, str(k), p.labels[k], number(p.max[k]), number(p.t_max[k]),
             number(p.min[k]), number(p.t_min[k])] for p in peaks for k in range(p.n_rows)]


def envelope_rows(envelopes: Iterable[Envelope]) -> list[list[str]]:
    """The lines of ``envelope.csv``."""
    return [[e.group, str(k), e.labels[k], number(e.max[k]), e.case_max[k], number(e.min[k]),
             e.case_min[k]] for e in envelopes for k in range(len(e.labels))]


def compare_rows(reference: str, diffs: Iterable[PercentDiff]) -> list[list[str]]:
    """The lines of ``compare.csv`` for one reference (named as the user gave it)."""
    return [[reference, d.case, d.group, str(k), d.labels[k], number(d.peak[k]),
             number(d.reference_peak[k]), number(d.pct[k])]
            for d in diffs for k in range(len(d.labels))]


def srs_rows(spectra: Iterable[Spectra]) -> list[list[str]]:
    """The lines of ``srs.csv``: one per case, group, row, Q and frequency."""
    out = []
    for s in spectra:
        for q, Q in enumerate(s.Q):
            for k, label in enumerate(s.labels):
                out += [[s.case, s.group, str(k), label, number(Q), number(f), number(v)]
                        for f, v in zip(s.frequency_hz, s.srs[q, k], strict=True)]
    return out


def csv_text(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """RFC 4180 text of a header and rows."""
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer, lineterminator="\r\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


def write_csv(path: str | Path, header: Sequence[str], rows: Iterable[Sequence[str]],
              group: Together | None = None) -> None:
    """Write one CSV table atomically (in ``group``: :func:`recla.io.atomic.together`)."""
    write_text(path, csv_text(header, rows), group)


def read_csv(path: str | Path) -> list[dict[str, str]]:
    """A CSV table as one dict per line (for checks and tests)."""
    with open(path, newline="", encoding="utf-8") as stream:
        return list(csv.DictReader(stream))


def peaks_text(peaks: Sequence[Peaks], envelopes: Sequence[Envelope]) -> str:
    """The peak table and the envelope for people: fixed-width text."""
    width = max([12, *(len(label) for p in peaks for label in p.labels)])
    head = (f"{'case':<12} {'group':<18} {'row':>4}  {'label':<{width}} {'max':>12} "
            f"{'t_max':>8} {'min':>12} {'t_min':>8}")
    lines = [head]
    for p in peaks:
        for k in range(p.n_rows):
            lines.append(f"{p.case:<12} {p.group:<18} {k:>4}  {p.labels[k]:<{width}} "
                         f"{p.max[k]:>12.5g} {p.t_max[k]:>8.4f} {p.min[k]:>12.5g} "
                         f"{p.t_min[k]:>8.4f}")
    if len({p.case for p in peaks}) > 1:
        lines += ["", f"envelope over cases\n{'group':<18} {'row':>4}  {'label':<{width}} "
                      f"{'max':>12} {'case_max':<12} {'min':>12} case_min"]
        for e in envelopes:
            for k in range(len(e.labels)):
                lines.append(f"{e.group:<18} {k:>4}  {e.labels[k]:<{width}} {e.max[k]:>12.5g} "
                             f"{e.case_max[k]:<12} {e.min[k]:>12.5g} {e.case_min[k]}")
    return "\n".join(lines) + "\n"


def finite_or_none(values: Iterable[float]) -> list[float | None]:
    """JSON-safe floats: NaN and infinities become None."""
    return [float(v) if np.isfinite(v) else None for v in values]
