"""The accuracy case set: every method and the trust indicator against full re-runs.

Run with ``nice -n 10 .venv/bin/python benchmarks/accuracy.py [--models beam sclv real]
[--json rows.json]``; it prints the Markdown tables of docs/accuracy.md. Deterministic: the
same code and data give the same numbers. The real model needs pyyeti (``pip install
'recla[nastran]'``), whose installed package holds its data; recla's Nastran import reads it
(:func:`recla.demos.accuracy_cases.real_cases`). The full set takes about 2 minutes on
2 cores (the SC-LV model dominates).

``--refine 10 --interpolation cubic`` runs the models on every load case sampled ten times
finer through a cubic spline through its samples (:mod:`recla.studies.resample`); with
``--interpolation linear`` the same force sampled finer. docs/accuracy.md, "The loads'
kinks", gives the real model's counts both ways (80-105 s for it at ten times).

``--digits 8`` rounds each truncation's package as a punch file holds it (``--digits
float32`` as a single-precision op4)
(:func:`recla.studies.precision.rounded_package`); the re-runs and the floor's all-mode CLA
stay exact (docs/accuracy.md, "A package at eight significant digits"). ``--carried-noise-factor
1`` runs them without the rule of docs/accuracy.md, "Rounding a block hands on", and
``--round-frequencies`` rounds the packages' frequencies as well ("The frequencies rounded
too"). ``--extrapolation-spectrum amplitude`` reads the trust indicator's extrapolation on the
loads' amplitude spectrum, as it did until 2026-12-25 ("The load spectrum of the rate"), and
``--flat-extrapolation`` without the spacecraft's transmissibility weight. ``--coarser-fraction
F`` cuts the trust's coarser companion to that share of the elastic modes ("Over-estimates that
were tried and not fixed"). ``--unforced`` drops the loads' residual forces from every package,
as from a vendor who writes the residual flexibility but not its forces ("Packages without the
residual forces"). ``--quasi-static-cut nyquist`` solves the reduced modes above the loads'
Nyquist frequency quasi-statically too, not only those above ten times the data's highest
frequency ("The second block of residual vectors"); ``--quasi-static-cut nyquist-residual
--residual-share S`` only those of them whose share in the residual vectors' columns exceeds
``S`` ("The loads' kinks": the residual vectors' own Ritz modes).

Set ``OMP_NUM_THREADS=1`` on a shared machine: BLAS threads fighting over 2 cores made a
178 x 178 ``eigh`` 30 times slower here.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from recla.cla.coupling import time_step
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.demos.accuracy_report import report
from recla.dynamics.modal import Modes
from recla.io.atomic import write_json
from recla.reanalysis import convergence, orthogonal, solve
from recla.reanalysis.convergence import LOAD_SPECTRA
from recla.reanalysis.solve import IndefiniteMassWarning
from recla.studies.accuracy import PACKAGE_SOURCES, CaseRow, run_cases
from recla.studies.precision import Precision
from recla.studies.resample import INTERPOLATIONS, with_loads_resampled

MODELS = {"beam": beam_cases, "sclv": sclv_cases, "real": real_cases}


def precision(text: str) -> Precision:
    """``--digits``: a number of significant digits, or ``float32``."""
    return "float32" if text == "float32" else int(text)


def residual_modes_cut(library: Callable[[Modes, float], Modes], nyquist_hz: float,
                       share: float) -> Callable[[Modes, float], Modes]:
    """The library's quasi-static cut, and also every reduced mode above ``nyquist_hz`` whose
    share in the basis' residual-vector columns exceeds ``share`` (a probe: it reads the
    Galerkin basis and the reduction ``T`` from the calling
    :func:`recla.reanalysis.solve.reduce_changed_system`'s frame)."""
    def cut(modes: Modes, cutoff_hz: float) -> Modes:
        modes = library(modes, cutoff_hz)
        caller: dict[str, Any] = sys._getframe(1).f_locals
        kept = caller["g"].residual_vectors[0]
        if not kept:
            return modes
        Z = caller["T"] @ modes.Phi
        ratio = np.sum(Z[-kept:] ** 2, axis=0) / np.sum(Z**2, axis=0)
        high = (modes.omega > 2 * np.pi * nyquist_hz) & (ratio > share)
        Psi = np.hstack([modes.Psi, modes.Phi[:, high] / modes.omega[high]])
        return Modes(modes.omega[~high], modes.Phi[:, ~high], Psi)
    return cut


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    parser.add_argument("--json", type=Path, help="also write every row here")
    parser.add_argument("--refine", type=int, default=1,
                        help="sample every load case this many times finer (default 1)")
    parser.add_argument("--interpolation", choices=INTERPOLATIONS, default="linear",
                        help="between the original samples, with --refine (default linear)")
    parser.add_argument("--packages", choices=PACKAGE_SOURCES, default="summed",
                        help="each truncation's package cut from the all-mode CLA (summed, the "
                             "default) or run by the vendor with that many modes (vendor)")
    parser.add_argument("--digits", type=precision, default=None,
                        help="round each truncation's package to this many significant digits, "
                             "or to float32, as Nastran files hold it (default: full "
                             "precision)")
    parser.add_argument("--round-frequencies", action="store_true",
                        help="with --digits, round the packages' frequencies too")
    parser.add_argument("--carried-noise-factor", type=float, default=None,
                        help="replace recla.tolerances.CARRIED_NOISE_FACTOR (100): how much "
                             "harder a block of a Ritz basis that later blocks follow is cut "
                             "at its rounding level (1: as hard as the last)")
    parser.add_argument("--extrapolation-spectrum", choices=list(LOAD_SPECTRA),
                        default="rate",
                        help="the load spectrum the trust indicator's extrapolation reads: the "
                             "rate's (the library's) or the load's own amplitude (until "
                             "2026-12-25)")
    parser.add_argument("--coarser-fraction", type=float, default=None,
                        help="replace recla.reanalysis.convergence.COARSER_FRACTION (0.5): the "
                             "share of the elastic modes the trust's coarser cut keeps")
    parser.add_argument("--flat-extrapolation", action="store_true",
                        help="the extrapolation without the spacecraft's transmissibility weight")
    parser.add_argument("--unforced", action="store_true",
                        help="drop the loads' residual forces from every package, as a vendor "
                             "who writes the residual flexibility but not its forces")
    parser.add_argument("--quasi-static-cut", choices=("data", "nyquist", "nyquist-residual"),
                        default="data",
                        help="the reduced modes solved quasi-statically: above ten times the "
                             "data's highest frequency (the library's), or above the lower of "
                             "that and the loads' Nyquist frequency (of those, with "
                             "nyquist-residual, only the residual vectors' own)")
    parser.add_argument("--residual-share", type=float, default=0.95,
                        help="nyquist-residual: the share in the residual vectors' columns "
                             "above which a mode counts as theirs")
    args = parser.parse_args()
    if args.carried_noise_factor is not None:
        orthogonal.CARRIED_NOISE_FACTOR = args.carried_noise_factor
    if args.coarser_fraction is not None:
        convergence.COARSER_FRACTION = args.coarser_fraction
    library_cut = solve.quasi_static_above
    start = time.perf_counter()
    everything: list[CaseRow] = []
    for name in args.models:
        model = MODELS[name]().with_(packages=args.packages, digits=args.digits,
                                     round_frequencies=args.round_frequencies,
                                     extrapolation_spectrum=args.extrapolation_spectrum,
                                     extrapolation_weighted=not args.flat_extrapolation,
                                     residual_forces=not args.unforced)
        nyquist = 0.5 / min(time_step(case.time) for case in model.main.loads.values())
        if args.quasi_static_cut == "nyquist":
            solve.quasi_static_above = lambda modes, cut, f=nyquist: library_cut(
                modes, min(cut, f))
        elif args.quasi_static_cut == "nyquist-residual":
            solve.quasi_static_above = residual_modes_cut(library_cut, nyquist,
                                                          args.residual_share)
        if args.refine > 1:
            model = model.with_(main=with_loads_resampled(model.main, args.refine,
                                                          args.interpolation))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IndefiniteMassWarning)  # Eq. 8, expected
            rows = run_cases(model, progress=lambda m: print(
                f"[{time.perf_counter() - start:5.0f} s] {m}", file=sys.stderr))
        everything.extend(rows)
        print(f"## {model.name}\n\n{report(rows, list(model.methods))}")
    if args.json:
        write_json(args.json, [dataclasses.asdict(r) for r in everything])
    print(f"total {time.perf_counter() - start:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
