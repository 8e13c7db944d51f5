"""Figures for people: overlaid time histories, error against modes, the trust indicator.

Figures are drawn on :class:`matplotlib.figure.Figure` objects (no pyplot, no global state) and
saved atomically (:mod:`recla.io.atomic`), like every other output.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from recla.io.atomic import atomic_file


def save_figure(fig: Figure, path: str | Path, dpi: int = 130) -> None:
    """Save a figure atomically (PNG at ``dpi``, or the format of ``path``'s suffix)."""
    path = Path(path)
    with atomic_file(path) as temporary:
        fig.savefig(temporary, dpi=dpi, format=path.suffix.lstrip(".") or "png")


MARKERS = "os^vD<>pXh"
"""One marker per method, in order (with the colours ``C0``, ``C1``, ...)."""


def history_figure(
    time: NDArray[np.float64],
    panels: Sequence[tuple[str, Mapping[str, NDArray[np.float64]]]],
    title: str,
    difference: bool = True,
) -> Figure:
    """Overlaid time histories, one panel per ``(ylabel, {label: y})``.

    The first series of each panel is the reference and is drawn thick and black. With
    ``difference``, a panel under each shows every other series minus the reference (in the
    series' colours), so that no curve hides another.
    """
    rows = 2 * len(panels) if difference else len(panels)
    ratios = [2.2, 1.0] * len(panels) if difference else [1.0] * len(panels)
    fig = Figure(figsize=(9, (3.9 if difference else 2.8) * len(panels) + 0.8),
                 layout="constrained")
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False, height_ratios=ratios)[:, 0]
    for k, (ylabel, series) in enumerate(panels):
        ax = axes[2 * k] if difference else axes[k]
        items = list(series.items())
        for j, (label, y) in enumerate(items):
            ax.plot(time, y, label=label, color="black" if j == 0 else f"C{j - 1}",
                    lw=2.2 if j == 0 else 1.2)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if difference:
            below = axes[2 * k + 1]
            reference = items[0][1]
            for j, (_, y) in enumerate(items[1:]):
                below.plot(time, y - reference, color=f"C{j}", lw=1.0)
            below.axhline(0.0, color="black", lw=0.8)
            below.set_ylabel("minus reference", fontsize="small")
            below.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", fontsize="small",
               ncols=min(3, len(labels)))
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    return fig


def error_figure(
    n_modes: NDArray[np.int64],
    errors: Mapping[str, NDArray[np.float64]],
    xlabel: str,
    ylabel: str,
    title: str,
    variants: Mapping[str, NDArray[np.float64]] | None = None,
    variant_label: str = "",
) -> Figure:
    """Error against the number of retained modes, one colour and marker per method, log scale.

    ``variants[label]`` is a variant of the method ``label`` (say with static modes), drawn
    dashed with hollow markers in the method's colour; the legend names the methods once and
    the two line styles once (``variant_label``).
    """
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    variants = variants or {}
    fig = Figure(figsize=(9, 6.2), layout="constrained")
    ax = fig.subplots()
    handles = []
    for k, (label, e) in enumerate(errors.items()):
        colour, marker = f"C{k % 10}", MARKERS[k % len(MARKERS)]
        ax.semilogy(n_modes, np.maximum(e, 1e-16), marker=marker, ms=4, color=colour, lw=1.4)
        if label in variants:
            ax.semilogy(n_modes, np.maximum(variants[label], 1e-16), marker=marker, ms=4,
                        color=colour, ls="--", lw=1.1, mfc="none")
        handles.append(Line2D([], [], color=colour, marker=marker, ms=5, label=label))
    if variants:
        handles += [Line2D([], [], color="grey", ls="-", label="modes only"),
                    Line2D([], [], color="grey", ls="--", marker="o", mfc="none",
                           label=variant_label or "variant")]
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    fig.legend(handles=handles, loc="outside lower center", fontsize="small", ncols=2)
    ax.set_title(title)
    return fig


def trust_figure(
    points: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]], title: str
) -> Figure:
    """The trust estimate against the true error, one marker per method, log-log.

    ``points[label] = (true_error, estimate)``. Points above the diagonal overestimate the
    error (the safe side); the shaded band between the dotted lines is within a factor of 10
    (a legend entry of its own).
    """
    fig = Figure(figsize=(6.4, 6.4), layout="constrained")
    ax = fig.subplots()
    floor = 1e-12
    values = [np.maximum(np.asarray(v, dtype=float), floor) for pair in points.values()
              for v in pair]
    finite = np.concatenate([v[np.isfinite(v)] for v in values]) if values else np.ones(1)
    lo, hi = max(float(finite.min()) / 3, floor), float(finite.max()) * 3
    line = np.array([lo, hi])
    ax.loglog(line, line, color="black", lw=1, label="estimate = true error")
    ax.fill_between(line, line / 10, 10 * line, color="grey", alpha=0.15, lw=0,
                    label="within a factor of 10 of the true error")
    ax.loglog(line, 10 * line, color="grey", lw=0.8, ls=":")
    ax.loglog(line, line / 10, color="grey", lw=0.8, ls=":")
    for k, (label, (true, estimate)) in enumerate(points.items()):
        ax.loglog(np.maximum(true, floor), np.maximum(estimate, floor), ls="none",
                  marker=MARKERS[k % len(MARKERS)], ms=5, color=f"C{k % 10}", label=label)
    ax.set_xlabel("true error: max_dev vs full re-run CLA")
    ax.set_ylabel("trust estimate (no launch-vehicle data)")
    ax.grid(alpha=0.3, which="both")
    ax.text(0.03, 0.97, "above the diagonal: safe side", transform=ax.transAxes, va="top",
            fontsize="small", color="dimgrey")
    fig.legend(loc="outside lower center", fontsize="small", ncols=2)
    ax.set_title(title)
    return fig
