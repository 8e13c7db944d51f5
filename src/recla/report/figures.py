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


_STYLES = {"reference": dict(color="black", lw=2.2), "default": dict(lw=1.2)}


def history_figure(
    time: NDArray[np.float64],
    panels: Sequence[tuple[str, Mapping[str, NDArray[np.float64]]]],
    title: str,
) -> Figure:
    """Overlaid time histories, one panel per ``(ylabel, {label: y})``.

    The first series of each panel is the reference and is drawn thick and black.
    """
    fig = Figure(figsize=(9, 2.8 * len(panels) + 0.6), layout="constrained")
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (ylabel, series) in zip(axes, panels, strict=True):
        for k, (label, y) in enumerate(series.items()):
            style = _STYLES["reference"] if k == 0 else _STYLES["default"]
            ax.plot(time, y, label=label, **style)  # type: ignore[arg-type]
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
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
    dashed: Sequence[str] = (),
) -> Figure:
    """Error against the number of retained modes, one line per method, log scale.

    Lines are coloured in order; the labels in ``dashed`` are drawn dashed, in the colour of
    the line before them (a method's variant, say with static modes).
    """
    fig = Figure(figsize=(11, 4.5), layout="constrained")
    ax = fig.subplots()
    colour = -1
    for label, e in errors.items():
        variant = label in dashed
        colour += 0 if variant and colour >= 0 else 1
        ax.semilogy(n_modes, np.maximum(e, 1e-16), marker="o", ms=3, label=label,
                    color=f"C{colour % 10}", ls="--" if variant else "-")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, which="both")
    fig.legend(loc="outside right upper", fontsize="small")
    ax.set_title(title)
    return fig


def trust_figure(
    points: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]], title: str
) -> Figure:
    """The trust estimate against the true error, one marker per method, log-log.

    ``points[label] = (true_error, estimate)``. Points above the diagonal overestimate the
    error (the safe side); the band between the dotted lines is within a factor of 10.
    """
    fig = Figure(figsize=(6, 5.5), layout="constrained")
    ax = fig.subplots()
    floor = 1e-12
    values = [np.maximum(np.asarray(v, dtype=float), floor) for pair in points.values()
              for v in pair]
    finite = np.concatenate([v[np.isfinite(v)] for v in values]) if values else np.ones(1)
    lo, hi = max(float(finite.min()) / 3, floor), float(finite.max()) * 3
    line = np.array([lo, hi])
    ax.loglog(line, line, color="black", lw=1, label="estimate = true error")
    ax.loglog(line, 10 * line, color="grey", lw=0.8, ls=":")
    ax.loglog(line, line / 10, color="grey", lw=0.8, ls=":")
    for k, (label, (true, estimate)) in enumerate(points.items()):
        ax.loglog(np.maximum(true, floor), np.maximum(estimate, floor), ls="none",
                  marker="os^vD<>"[k % 7], ms=5, color=f"C{k % 10}", label=label)
    ax.set_xlabel("true error: max_dev vs full re-run CLA")
    ax.set_ylabel("trust estimate (no launch-vehicle data)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small")
    ax.set_title(title)
    return fig
