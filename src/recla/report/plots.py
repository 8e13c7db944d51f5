"""The loads report's figures: percent differences, overlaid histories, shock spectra.

Drawn on :class:`matplotlib.figure.Figure` objects (no pyplot). The percent-difference figure
is pyyeti's pair (``rptpct1``'s histogram and ``cla.magpct``), drawn here so that it has no
empty axes: bars and points are blue within 5 %, magenta within 10 %, red beyond.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from numpy.typing import NDArray

from recla.results.percent import PercentDiff, histogram

BANDS = ((5.0, "tab:blue", "|diff| ≤ 5 %"), (10.0, "m", "5 % < |diff| ≤ 10 %"),
         (np.inf, "r", "|diff| > 10 %"))
"""pyyeti's colours of a percent difference, by its size."""


def band_colours(pct: NDArray[np.float64]) -> list[str]:
    """The colour of each percent difference (:data:`BANDS`)."""
    out = []
    for p in np.abs(np.asarray(pct, dtype=float)):
        out.append(next(colour for limit, colour, _ in BANDS if p <= limit))
    return out


def pct_figure(diffs: Sequence[PercentDiff], title: str, inc: float = 1.0) -> Figure:
    """Histogram of the percent differences, and each difference against its reference peak.

    Parameters
    ----------
    diffs : sequence of PercentDiff
        The groups (and cases) to pool; their filtered rows are left out.
    title : str
    inc : float
        Histogram bin width (%); bins are centred on multiples of it.

    Notes
    -----
    The groups hold different units, so the right panel's magnitude is each row's reference
    peak over the largest of its group: rows far below 1 carry little load, and a large
    difference there matters less. One marker shape per group, colours by :data:`BANDS`.
    """
    from matplotlib.artist import Artist
    from matplotlib.lines import Line2D
    from matplotlib.ticker import LogLocator, NullFormatter

    pooled = np.concatenate([d.compared for d in diffs]) if diffs else np.zeros(0)
    fig = Figure(figsize=(10, 4.4))
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.3, top=0.86, wspace=0.25)
    left, right = fig.subplots(1, 2)
    centres, _, share = histogram(pooled, inc)
    left.bar(centres, share, width=inc, color=band_colours(centres), edgecolor="black",
             linewidth=0.4)
    span = max(5.0, float(np.max(np.abs(centres), initial=0.0)) + inc)
    left.set_xlim(-span, span)
    left.set_xlabel("% difference of result vs reference")
    left.set_ylabel("percent occurrence (%)")
    left.set_title(f"histogram of {pooled.size} rows")
    left.grid(alpha=0.3)
    groups = list(dict.fromkeys(d.group for d in diffs))
    markers = {g: "os^vD<>pXh"[k % 10] for k, g in enumerate(groups)}
    for d in diffs:
        keep = ~d.filtered
        if not keep.any():
            continue
        top = float(np.nanmax(d.reference_peak))
        right.scatter(d.reference_peak[keep] / top, d.pct[keep], c=band_colours(d.pct[keep]),
                      marker=markers[d.group], s=30, edgecolors="none")
    right.axhline(0.0, color="black", lw=0.8)
    right.set_xscale("log")
    right.xaxis.set_major_locator(LogLocator(base=10))
    right.xaxis.set_minor_formatter(NullFormatter())
    lows = [float(np.nanmin(d.reference_peak[~d.filtered]) / np.nanmax(d.reference_peak))
            for d in diffs if (~d.filtered).any()]
    right.set_xlim(min([*lows, 0.1]) / 2, 2.0)
    right.set_xlabel("reference peak / largest of its group")
    right.set_ylabel("% difference")
    right.set_title("magnitude against % difference")
    right.grid(alpha=0.3, which="both")
    handles: list[Artist] = [Patch(color=c, label=text) for _, c, text in BANDS]
    handles += [Line2D([], [], ls="none", marker=markers[g], color="grey", label=g)
                for g in groups]
    fig.legend(handles=handles, loc="lower center", ncols=min(5, len(handles)),
               fontsize="small")
    fig.suptitle(title)
    return fig


def overlay_figure(
    time: NDArray[np.float64],
    y: NDArray[np.float64],
    references: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]],
    title: str,
    name: str = "result",
) -> Figure:
    """A history overlaid on reference histories, with their differences in a panel below.

    Parameters
    ----------
    time, y : ndarray, shape (n_t,)
        The result's history.
    references : mapping of name to (time, history)
        Each reference, on its own samples; the difference ``y - y_ref`` is taken at the
        result's samples (the reference interpolated linearly where its samples differ).
    title : str
    name : str
        The result's legend entry.
    """
    fig = Figure(figsize=(9, 5.4))
    fig.subplots_adjust(left=0.11, right=0.98, bottom=0.1, top=0.9, hspace=0.12)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    for k, (ref_name, (t_ref, y_ref)) in enumerate(references.items()):
        top.plot(t_ref, y_ref, color="black" if k == 0 else f"C{k + 1}", lw=2.0 if k == 0
                 else 1.2, label=ref_name)
        on_result = y_ref if np.array_equal(t_ref, time) else np.interp(time, t_ref, y_ref)
        bottom.plot(time, y - on_result, color="black" if k == 0 else f"C{k + 1}", lw=1.0,
                    label=f"{name} - {ref_name}")
    top.plot(time, y, color="C0", lw=1.2, ls="--", label=name)
    top.set_ylabel("history")
    bottom.set_ylabel("difference")
    bottom.set_xlabel("time (s)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", loc="upper right")
    fig.suptitle(title)
    return fig


def srs_figure(
    frequency_hz: NDArray[np.float64],
    series: Mapping[str, NDArray[np.float64]],
    Q: Sequence[float],
    title: str,
) -> Figure:
    """Shock response spectra of one row, one colour per Q and one line style per source.

    ``series[name]`` is (n_Q, n_f); the first source is drawn solid.
    """
    fig = Figure(figsize=(8, 4.8))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.12, top=0.9)
    ax = fig.subplots()
    styles = ("-", "--", ":", "-.")
    for s, (name, srs) in enumerate(series.items()):
        for q, value in enumerate(Q):
            ax.loglog(frequency_hz, np.maximum(srs[q], 1e-300), color=f"C{q}",
                      ls=styles[s % len(styles)], lw=1.6 if s == 0 else 1.1,
                      label=f"{name}, Q = {value:g}")
    ax.set_xlabel("natural frequency (Hz)")
    ax.set_ylabel("peak absolute acceleration")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small", ncols=max(1, len(series)))
    ax.set_title(title)
    return fig
