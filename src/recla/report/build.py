"""``recla report``: the loads report of a result, against references, as an offline folder.

:func:`write_report` reads a reanalysis result or a CLA package (and any references, each a
previous cycle or a re-run CLA), and writes a folder::

    DIR/index.html      summary, peak tables, percent differences, figures (docs/report.md)
    DIR/peaks.csv       case, group, row, label, max, t_max, min, t_min
    DIR/envelope.csv    group, row, label, max, case_max, min, case_min
    DIR/compare.csv     reference, case, group, row, label, peak, reference_peak, pct_diff
    DIR/srs.csv         case, group, row, label, Q, frequency_hz, srs
    DIR/figures/*.png

built in a temporary folder beside ``DIR`` and renamed into place when complete
(:func:`recla.io.atomic.atomic_folder`). The page fetches nothing and runs no script.

The spectra and the figures are side computations: one that fails on the data (a record too
short for the default band, sample times that are not uniform, a figure that cannot be drawn)
is left out with a :class:`ReportWarning` naming the file and dataset, and the rest of the
report is written. Options the user gave (``srs_q``, ``srs_band``) are still refused when
wrong, and so is a missing pyyeti (``--no-srs`` leaves the spectra out).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from recla.checks import fault
from recla.cms.recovery import CaseResponse
from recla.errors import ReclaError
from recla.io.atomic import atomic_folder, write_text
from recla.io.hdf5 import sha256
from recla.io.results import FileSummary, read_response_labels, read_responses, read_summary
from recla.progress import Progress, track
from recla.report import html
from recla.report.figures import save_figure
from recla.report.loads import (
    COMPARE_HEADER,
    ENVELOPE_HEADER,
    PEAKS_HEADER,
    SRS_HEADER,
    compare_rows,
    envelope_rows,
    labelled_peaks,
    peaks_rows,
    srs_rows,
    write_csv,
)
from recla.report.plots import overlay_figure, pct_figure, srs_figure
from recla.results.compare import response_groups
from recla.results.labels import ResponseLabels, is_physical
from recla.results.peaks import Envelope, Peaks, envelope
from recla.results.percent import PercentDiff, compare_peaks, statistics, within
from recla.results.srs import (
    DEFAULT_Q,
    Spectra,
    case_spectra,
    check_quality_factors,
    shock_response_spectra,
)
from recla.tolerances import PCT_FILTER_RTOL
from recla.values import Value

FIGURE_DPI = 100
"""Resolution of the report's figures (they are many; the page shows them ~900 px wide)."""

Save = Callable[[Callable[[], Figure], str], str | None]
"""Draws a figure and saves it under a name in the report's figures/; returns its path from
the page, or None if it could not be drawn (with a :class:`ReportWarning`)."""


class ReportWarning(UserWarning):
    """A part of the report (a group's spectra, a figure) was left out; the rest is written."""


USER_OPTIONS = ("srs", "srs_q")
"""Parameters whose errors stop the report: they are the user's to change (``srs_band`` too,
when the user gave it)."""


@dataclass(frozen=True, eq=False, kw_only=True)
class ReportOptions(Value):
    """What the report shows.

    Attributes
    ----------
    srs : bool
        Compute the shock response spectra of the acceleration rows.
    srs_q : tuple of float
        Their quality factors.
    srs_band : (fmin, fmax) or None
        Their band (Hz); the default grid of :func:`recla.results.srs.default_frequencies`.
    srs_rows : int
        Spectrum figures per acceleration group and case: the rows of largest peak.
    worst : int
        History overlays per reference: the rows of largest ``|pct_diff|`` (3).
    title : str
        The page title (default: the result's file name).
    """

    srs: bool = True
    srs_q: tuple[float, ...] = DEFAULT_Q
    srs_band: tuple[float, float] | None = None
    srs_rows: int = 3
    worst: int = 3
    title: str = ""

    def __post_init__(self) -> None:
        for name in ("srs_rows", "worst"):
            if getattr(self, name) < 0:
                raise fault(name, f"is {getattr(self, name)}; expected 0 or more")
        if not self.srs_q:
            raise fault("srs_q", "is empty; give at least one Q")
        if self.srs:
            check_quality_factors(self.srs_q)
        if self.srs_band is not None and not 0 < self.srs_band[0] < self.srs_band[1] < math.inf:
            lo, hi = self.srs_band
            raise fault("srs_band", f"is [{lo:.4g}, {hi:.4g}] Hz: expected finite "
                                    "0 < fmin < fmax")


@dataclass(frozen=True, eq=False, kw_only=True)
class Source(Value):
    """One file of the report: a result or a reference, read."""

    path: Path
    name: str
    sha256: str
    summary: FileSummary
    responses: Mapping[str, CaseResponse]
    labels: ResponseLabels
    peaks: tuple[Peaks, ...] = ()


@dataclass(frozen=True, eq=False, kw_only=True)
class Report(Value):
    """What :func:`write_report` wrote (paths inside the finished folder)."""

    folder: Path
    files: tuple[Path, ...]
    figures: tuple[Path, ...]
    diffs: Mapping[str, tuple[PercentDiff, ...]] = field(default_factory=dict)


def _read(path: Path, labels: ResponseLabels | None = None) -> Source:
    responses = read_responses(path)
    own = read_response_labels(path)
    merged = ResponseLabels(labels={**(labels.labels if labels else {}), **own.labels},
                            on={**(labels.on if labels else {}), **own.on})
    return Source(path=path, name=str(path), sha256=sha256(path), summary=read_summary(path),
                  responses=responses, labels=merged,
                  peaks=tuple(labelled_peaks(responses, merged)))


def _slug(*parts: str) -> str:
    return "_".join(re.sub(r"[^A-Za-z0-9]+", "-", p).strip("-") for p in parts)


def write_report(
    result: str | Path,
    output: str | Path,
    references: Sequence[str | Path] = (),
    options: ReportOptions | None = None,
    progress: Progress | None = None,
    names: Sequence[str] | None = None,
) -> Report:
    """Write the loads report of ``result`` into the folder ``output`` (module notes).

    Parameters
    ----------
    result : path
        A reanalysis result or a CLA package.
    output : path
        The folder to write; replaced only when the new one is complete.
    references : sequence of paths
        Files to compare with (a previous cycle, a re-run CLA), named in ``compare.csv`` as
        given.
    options : ReportOptions, optional
    progress : callable, optional
        Called with a message at each long step (:mod:`recla.progress`).
    names : sequence of str, optional
        How the result and each reference are named on the page and in ``compare.csv``
        (default: their paths as given).

    Returns
    -------
    Report
    """
    options = options or ReportOptions()
    say = progress or (lambda message: None)
    given = list(names) if names is not None else [str(p) for p in (result, *references)]
    if len(given) != 1 + len(references):
        raise ValueError("names: one for the result and one for each reference")
    main = _read(Path(result)).with_(name=given[0])
    refs = [_read(Path(r), main.labels).with_(name=n) for r, n in zip(references, given[1:],
                                                                       strict=True)]
    envelopes = envelope(main.peaks)
    diffs = {ref.name: tuple(compare_peaks(main.peaks, ref.peaks)) for ref in refs}
    spectra: list[Spectra] = []
    if options.srs:
        groups = [(case, g) for case, r in main.responses.items() for g in response_groups(r)
                  if main.labels.is_acceleration(g)]
        say(f"shock response spectra of {len(groups)} acceleration group(s), "
            f"Q = {', '.join(f'{q:g}' for q in options.srs_q)}")
        for case, group in track(progress, groups, "shock response spectra"):
            with _side(main.name, case, group, options):
                spectra += case_spectra({case: main.responses[case]}, main.labels,
                                        _grid(main.responses[case], options), options.srs_q,
                                        groups=[group])
    output = Path(output)
    with atomic_folder(output) as folder:
        (folder / "figures").mkdir()
        write_csv(folder / "peaks.csv", PEAKS_HEADER, peaks_rows(main.peaks))
        write_csv(folder / "envelope.csv", ENVELOPE_HEADER, envelope_rows(envelopes))
        write_csv(folder / "compare.csv", COMPARE_HEADER,
                  [row for name, d in diffs.items() for row in compare_rows(name, d)])
        write_csv(folder / "srs.csv", SRS_HEADER, srs_rows(spectra))
        say("figures and index.html")
        body, figures = _body(folder, main, refs, envelopes, diffs, spectra, options)
        nav = [("summary", "summary"), ("peaks", "peaks")]
        nav += [("compare", "percent differences")] if refs else []
        nav += [("worst", "worst rows")] if refs else []
        nav += [("srs", "shock spectra")] if spectra else []
        nav += [("files", "files")]
        write_text(folder / "index.html",
                   html.page(options.title or f"Loads report: {main.path.name}", body, nav))
        names = ("index.html", "peaks.csv", "envelope.csv", "compare.csv", "srs.csv")
    return Report(folder=output, files=tuple(output / n for n in names),
                  figures=tuple(output / "figures" / f for f in figures), diffs=diffs)


@contextmanager
def _side(file: str, case: str, group: str, options: ReportOptions) -> Iterator[None]:
    """Leave out the spectra of ``group`` of ``case`` if they fail on the data, with a
    :class:`ReportWarning` naming the file and dataset at fault (the group, or the case's
    ``time``); errors of the user's options (:data:`USER_OPTIONS`) go through."""
    try:
        yield
    except ReclaError as error:
        given_band = error.parameter == "srs_band" and options.srs_band is not None
        if error.parameter in USER_OPTIONS or given_band:
            raise
        at_fault = "time" if error.parameter == "time" else group
        warnings.warn(ReportWarning(f"{file}:/responses/{case}/{at_fault}: {error.problem}; "
                                    f"the shock response spectra of {group} are left out of "
                                    "the report"), stacklevel=3)


def _grid(response: CaseResponse, options: ReportOptions) -> np.ndarray | None:
    if options.srs_band is None:
        return None
    from recla.results.srs import default_frequencies

    time = response.time
    return default_frequencies(1.0 / float(time[1] - time[0]), float(time[-1] - time[0]),
                               *options.srs_band)


def _body(
    folder: Path, main: Source, refs: Sequence[Source], envelopes: Sequence[Envelope],
    diffs: Mapping[str, tuple[PercentDiff, ...]], spectra: Sequence[Spectra],
    options: ReportOptions,
) -> tuple[list[str], list[str]]:
    figures: list[str] = []

    def save(draw: Callable[[], Figure], name: str) -> str | None:
        try:
            save_figure(draw(), folder / "figures" / f"{name}.png", dpi=FIGURE_DPI)
        except Exception as error:  # a figure is a side computation: the report goes on
            text = " ".join(str(error).split())[:160]
            warnings.warn(ReportWarning(f"figure {name}.png is left out of the report "
                                        f"({type(error).__name__}: {text})"), stacklevel=2)
            return None
        figures.append(f"{name}.png")
        return f"figures/{name}.png"

    body = _summary(main, refs)
    body += _peak_tables(main, envelopes)
    if refs:
        body += _comparisons(main, refs, diffs, save)
        body += _worst(main, refs, diffs, options, save)
    if spectra:
        body += _spectra(main, refs, spectra, options, save)
    body += [html.heading(2, "Files", "files"), html.paragraph(
        "Beside this page: peaks.csv, envelope.csv, compare.csv and srs.csv (RFC 4180 CSV, "
        "rows counted from 0 within their group), and the figures in figures/.")]
    return body, figures


def _summary(main: Source, refs: Sequence[Source]) -> list[str]:
    s = main.summary
    rows: list[list[object]] = [["file", main.name], ["kind", s.kind]]
    if s.method:
        rows += [["method", s.method], ["damping", s.damping]]
    if s.trust:
        verdict = s.trust.get("verdict", "")
        explanation = s.trust.get("explanation", "").removeprefix(f"{verdict}: ")
        rows.append(["trust verdict", html.Markup(
            f'<span class="verdict-{html.escape(verdict)}"><b>{html.escape(verdict)}</b></span>'
            f": {html.escape(explanation)}")])
    elif s.kind == "result":
        rows.append(["trust verdict", "not formed (reanalyze --no-trust)"])
    rows += [["cases", ", ".join(main.responses)], ["written by recla", s.recla_version or "?"]]
    inputs: list[list[object]] = [["result", main.name, html.Markup(
        f'<span class="code">{main.sha256}</span>')]]
    inputs += [["reference", r.name, html.Markup(f'<span class="code">{r.sha256}</span>')]
               for r in refs]
    for source in (main, *refs):
        for role, (file, digest) in source.summary.inputs.items():
            inputs.append([f"{source.path.name}: {role}", file,
                           html.Markup(f'<span class="code">{html.escape(digest)}</span>')])
    return [html.heading(2, "Summary", "summary"), html.table([], rows, "summary"),
            html.heading(3, "Inputs (SHA-256)"),
            html.table(["role", "file", "SHA-256"], inputs, "inputs")]


def _peak_tables(main: Source, envelopes: Sequence[Envelope]) -> list[str]:
    body = [html.heading(2, "Peaks", "peaks"), html.paragraph(
        "Each row's maximum and minimum with their times, case by case, for the recovered "
        "items and the main structure's outputs (the Craig-Bampton coordinates are in "
        "peaks.csv). Rows count from 0 within their group.", "note")]
    for p in main.peaks:
        if not is_physical(p.group):
            continue
        body.append(html.heading(3, f"{p.case}: {p.group}"))
        rows = [[k, p.labels[k], p.max[k], p.t_max[k], p.min[k], p.t_min[k]]
                for k in range(p.n_rows)]
        body.append(html.table(["row", "label", "max", "t_max (s)", "min", "t_min (s)"], rows,
                               f"peaks-{_slug(p.case, p.group)}"))
    if len(main.responses) > 1:
        body.append(html.heading(3, "Envelope over the cases"))
        for e in envelopes:
            if not is_physical(e.group):
                continue
            rows = [[k, e.labels[k], e.max[k], e.case_max[k], e.min[k], e.case_min[k]]
                    for k in range(len(e.labels))]
            body.append(html.heading(4, e.group))
            body.append(html.table(["row", "label", "max", "case", "min", "case"], rows,
                                   f"envelope-{_slug(e.group)}"))
    return body


def _comparisons(main: Source, refs: Sequence[Source],
                 diffs: Mapping[str, tuple[PercentDiff, ...]], save: Save) -> list[str]:
    body = [html.heading(2, "Percent differences", "compare"), html.paragraph(
        "pct_diff = 100 (peak - reference_peak) / reference_peak of each row's peak magnitude "
        "max(|max|, |min|) (pyyeti's rptpct with doabsmax): positive where the result "
        "exceeds the reference. Rows are matched by index within a group. A row whose "
        f"reference peak is below {PCT_FILTER_RTOL:g} of its group's largest has no "
        "pct_diff (flagged ⚑).", "note")]
    for k, ref in enumerate(refs):
        body.append(html.heading(3, f"Against {ref.name}"))
        physical = [d for d in diffs[ref.name] if is_physical(d.group)]
        src = None
        if any(d.compared.size for d in physical):
            src = save(partial(pct_figure, physical, f"{main.path.name} against "
                                                     f"{ref.path.name}"), _slug("pct", str(k)))
        if src is not None:
            body.append(html.figure(src, "Histogram of the percent differences of every "
                                         "compared row, and each row's difference against "
                                         "its reference peak (relative to its group's "
                                         "largest)"))
        for d in physical:
            body.append(html.heading(4, f"{d.case}: {d.group}"))
            rows, classes = [], []
            for r in range(len(d.labels)):
                pct: object = d.pct[r]
                if d.filtered[r]:
                    pct = html.Markup('<span class="flag" title="reference peak below the '
                                      'filter: no percent difference">⚑</span>')
                rows.append([r, d.labels[r], d.peak[r], d.reference_peak[r], pct])
                classes.append("filtered" if d.filtered[r] else "")
            body.append(html.table(["row", "label", "peak", "reference peak", "pct_diff (%)"],
                                   rows, f"compare-{k}-{_slug(d.case, d.group)}", classes))
            compared = d.compared
            if compared.size == 0:
                body.append(html.paragraph("No row has a reference peak above the filter.",
                                           "note"))
                continue
            lo, hi, mean, std = statistics(compared)
            shares = "; ".join(f"{v:.1f} % within {x} %" for x, v in within(compared))
            body.append(html.paragraph(
                f"{compared.size} rows compared, {int(d.filtered.sum())} filtered. "
                f"[min, max, mean, std] = [{lo:.2f}, {hi:.2f}, {mean:.4f}, {std:.4f}] %. "
                f"{shares}.", "note"))
    return body


def _history(source: Source, case: str, group: str, row: int) -> tuple[np.ndarray, np.ndarray]:
    response = source.responses[case]
    return response.time, response_groups(response)[group][row]


def _worst(main: Source, refs: Sequence[Source], diffs: Mapping[str, tuple[PercentDiff, ...]],
           options: ReportOptions, save: Save) -> list[str]:
    body = [html.heading(2, f"Worst rows (up to {options.worst} per reference)", "worst"),
            html.paragraph("The rows of largest |pct_diff| against each reference: the "
                           "histories overlaid, their difference below.", "note")]
    for k, ref in enumerate(refs):
        candidates = [(abs(float(d.pct[r])), d, r) for d in diffs[ref.name]
                      if is_physical(d.group) for r in range(len(d.labels)) if not d.filtered[r]]
        candidates.sort(key=lambda c: -c[0])
        for rank, (_, d, r) in enumerate(candidates[: options.worst]):
            time, y = _history(main, d.case, d.group, r)
            reference = {ref.path.name: _history(ref, d.case, d.group, r)}
            title = (f"{d.case}: {d.group} row {r} ({d.labels[r]}), "
                     f"{float(d.pct[r]):+.2f} % against {ref.path.name}")
            src = save(partial(overlay_figure, time, y, reference, title, main.path.name),
                       _slug("worst", str(k), str(rank)))
            if src is not None:
                body.append(html.figure(src, title))
    return body


def _spectra(main: Source, refs: Sequence[Source], spectra: Sequence[Spectra],
             options: ReportOptions, save: Save) -> list[str]:
    s0 = spectra[0]
    band = f"{s0.frequency_hz[0]:.3g} to {s0.frequency_hz[-1]:.4g} Hz"
    body = [html.heading(2, "Shock response spectra", "srs"), html.paragraph(
        "Absolute-acceleration shock response spectra (pyyeti.srs) of the acceleration rows "
        f"(outputs/a and recovery items on a), Q = {', '.join(f'{q:g}' for q in s0.Q)}, "
        f"{s0.frequency_hz.size} frequencies from {band} (24 an octave). srs.csv holds "
        f"every row; shown here: the {options.srs_rows} rows of largest peak per group and "
        f"case (none below {PCT_FILTER_RTOL:g} of the group's largest), over the references' "
        "spectra of the same rows (dashed).", "note")]
    for s in spectra:
        response = main.responses[s.case]
        y = response_groups(response)[s.group]
        peak = np.max(np.abs(y), axis=1)
        order = np.argsort(-peak, kind="stable")[: options.srs_rows]
        for r in order[peak[order] >= PCT_FILTER_RTOL * peak.max(initial=0.0)]:
            series = {main.path.name: s.srs[:, r]}
            for ref in refs:
                if s.case in ref.responses:
                    ref_response = ref.responses[s.case]
                    ref_y = response_groups(ref_response).get(s.group)
                    if ref_y is not None and r < ref_y.shape[0]:
                        with _side(ref.name, s.case, s.group, options):
                            series[ref.path.name] = shock_response_spectra(
                                ref_response.time, ref_y[r : r + 1], s.frequency_hz, s.Q)[:, 0]
            title = f"{s.case}: {s.group} row {r} ({s.labels[r]})"
            src = save(partial(srs_figure, s.frequency_hz, series, s.Q, title),
                       _slug("srs", s.case, s.group, str(r)))
            if src is not None:
                body.append(html.figure(src, f"Shock response spectra, {title}"))
    return body
