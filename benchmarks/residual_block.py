"""The residual vectors of enriched-residual: how many its basis keeps, and why so few.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/residual_block.py [--models beam
small sclv real] [--floor] [--digits 8|float32 --noise columns|outliers]``. It prints the
figures of docs/accuracy.md, "A fragile block" (54-75 s on 2 cores for every model with
``--floor``, on 2026-12-24's machine):

1. the README's real-data example (the outboard on the inboard as ``recla import`` reads
   them, 6 + 10 modes, residual flexibility, the 30 % stiffer outboard): each block's kept
   and offered directions, the whole Gram matrix's noise and each block's, the smallest
   kept and the largest dropped ``mu``, and the errors of ``enriched`` and
   ``enriched-residual`` against the full re-run on the boundary and element forces;
2. for each model of the case set, over every enriched-residual basis the case set builds:
   the residual vectors kept of those offered, how many bases keep none, and the residual
   block's own noise against the whole matrix's;
3. with ``--floor``, the same case sets again with the whole matrix's noise as a floor of
   every block's (the rule tried and not kept), and the criteria of both
   (:func:`recla.studies.accuracy.check`);
4. with ``--noise``, the case sets on packages rounded to ``--digits``, the last block of
   every orthogonalisation judging its noise by one of two rules tried and not kept
   (:class:`Noise`; docs/accuracy.md, "The residual block's own rounding"), and the
   criteria (a few seconds for the beam).

The orthogonalisation's Gram matrices are seen by wrapping
:func:`recla.reanalysis.orthogonal.orthogonal_blocks` where the methods call it, and its
:func:`~recla.reanalysis.orthogonal.orthogonal_block`; the numbers depend on the machine's
rounding, which is the point.
"""

from __future__ import annotations

import argparse
import warnings
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as la

from recla.cla.package import run_cla
from recla.demos import nastran
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.reanalysis import methods, orthogonal
from recla.reanalysis.solve import reanalyze
from recla.results.compare import compare
from recla.studies import changes
from recla.studies.accuracy import CaseRow, check, run_cases
from recla.tolerances import ENRICH_NOISE_FACTOR, ENRICH_RTOL

FIRST_ORDER = "enriched-residual"
"""The first-order basis whose residual vectors this counts: what ``auto`` ran on the case
set until the second block of residual vectors (2026-12-25), and the trust's companion."""

MODELS: dict[str, Callable[[], Any]] = {
    "beam": beam_cases,
    "small": lambda: sclv_cases("small", n_modes=(45,)),
    "sclv": sclv_cases,
    "real": real_cases,
}
"""The case sets: the beam, the small SC-LV model at 5 + 40 (make test's), the full SC-LV
model and the real model."""


@dataclass(frozen=True)
class Block:
    """One block of an orthogonalisation, after the first."""

    offered: int
    kept: int
    noise: float  # the magnitude of its Gram matrix's most negative (scaled) eigenvalue
    smallest_kept: float
    largest_dropped: float


@dataclass(frozen=True)
class Call:
    """One orthogonalisation: the whole matrix's noise and its blocks."""

    floor: float
    blocks: tuple[Block, ...]


def scaled_noise(A: np.ndarray) -> float:
    d = np.sqrt(np.maximum(np.diag(A), 1e-300))
    return max(-float(la.eigvalsh(A / np.outer(d, d)).min(initial=0.0)), 0.0)


class Watch:
    """Record every three-block orthogonalisation (enriched-residual's) for as long as the
    block lasts: the methods' ``orthogonal_blocks`` and its ``orthogonal_block`` are wrapped
    to note each block's eigenvalues. With ``floor`` the whole ``N``'s noise is passed as
    every block's least noise (the rule tried and not kept)."""

    def __init__(self, floor: bool = False) -> None:
        self.floor, self.calls, self.blocks = floor, list[Call](), list[Block]()

    def __enter__(self) -> Watch:
        self.library = methods.orthogonal_blocks, orthogonal.orthogonal_block
        library_blocks, library_block = self.library

        def block(N: np.ndarray, T: np.ndarray, gram: np.ndarray, cols: np.ndarray,
                  floor: float = 0.0, rtol: float | None = None, carried: bool = False
                  ) -> tuple[np.ndarray, np.ndarray]:
            columns, mu = library_block(N, T, gram, cols, floor, rtol, carried)
            k = columns.shape[1]
            self.blocks.append(Block(cols.size, k, max(0.0, -float(mu[0])),
                                     float(mu[-k]) if k else np.nan,
                                     float(mu[-k - 1]) if k < mu.size else np.nan))
            return columns, mu

        def blocks(N: np.ndarray, raw: Sequence[np.ndarray],
                   floor: float | Sequence[float] = 0.0, rtol: Sequence[float] | None = None,
                   deferred: Collection[int] = ()) -> Any:
            self.blocks = []
            whole = scaled_noise(N)
            result = library_blocks(N, raw, whole if self.floor else floor, rtol, deferred)
            if len(raw) == 3:
                self.calls.append(Call(whole, tuple(self.blocks)))
            return result

        orthogonal.orthogonal_block = block
        methods.orthogonal_blocks = blocks
        return self

    def __exit__(self, *exc: object) -> None:
        methods.orthogonal_blocks, orthogonal.orthogonal_block = self.library


class Noise:
    """The last block of every orthogonalisation judges its noise by ``rule`` (probes, not
    the library's): where its most negative scaled eigenvalue is beyond ``sqrt(u)`` (``u`` the
    package's unit roundoff), ``"columns"`` drops, one at a time, the raw column that
    dominates that eigenvalue, and ``"outliers"`` takes the largest negative eigenvalue
    within ``sqrt(u)`` as the noise instead. The library's rule then keeps what is above
    :data:`~recla.tolerances.ENRICH_NOISE_FACTOR` times the noise."""

    def __init__(self, rule: str) -> None:
        self.rule, self.u = rule, 0.0

    def __enter__(self) -> Noise:
        self.library = methods._enriched_basis, orthogonal.orthogonal_block
        library_basis, library_block = self.library

        def basis(package: Any, changed: Any, residual: bool, enrich: Any = None,
                  second: bool = False) -> Any:
            self.u = package.unit_roundoff
            return library_basis(package, changed, residual, enrich, second)

        def block(N: np.ndarray, T: np.ndarray, gram: np.ndarray, cols: np.ndarray,
                  floor: float = 0.0, rtol: float | None = None, carried: bool = False
                  ) -> tuple[np.ndarray, np.ndarray]:
            if carried:
                return library_block(N, T, gram, cols, floor, rtol, carried)
            coef = la.solve(gram, T.T @ N[:, cols], assume_a="sym")
            own = N[np.ix_(cols, cols)]
            positive = np.diag(own) > 0
            d = np.where(positive, np.sqrt(np.abs(np.diag(own))), 1.0)
            G = own - (T.T @ N[:, cols]).T @ coef
            S = (G + G.T) / 2 / np.outer(d, d)
            S[~positive], S[:, ~positive] = 0.0, 0.0
            beyond = np.sqrt(self.u)
            mu, W = la.eigh(S)
            if self.rule == "columns":
                while -mu[0] > beyond and positive.sum() > 1:
                    worst = int(np.argmax(np.abs(W[:, 0]) * positive))
                    positive[worst], S[worst], S[:, worst] = False, 0.0, 0.0
                    mu, W = la.eigh(S)
                noise = max(-float(mu[0]), 0.0)
            else:
                negative = -mu[mu < 0]
                noise = float(negative[negative <= beyond].max(initial=0.0))
            keep = mu > max(ENRICH_RTOL if rtol is None else rtol, ENRICH_NOISE_FACTOR * noise)
            V = (W[:, keep] / np.sqrt(mu[keep])) / d[:, None]
            E = np.zeros((N.shape[0], cols.size))
            E[cols, np.arange(cols.size)] = 1.0
            return (E - T @ coef) @ V, mu

        methods._enriched_basis, orthogonal.orthogonal_block = basis, block
        return self

    def __exit__(self, *exc: object) -> None:
        methods._enriched_basis, orthogonal.orthogonal_block = self.library


def readme_example() -> None:
    """The README's real-data example, built as its commands build it."""
    main, original = nastran.imported_models()
    package = run_cla(main, original, n_modes=16, residual=True)
    stiff = changes.stiffer(original, nastran.STIFFNESS_CHANGE)
    rerun = run_cla(main, stiff)
    for label, floor in (("as recla does", False), ("with the floor", True)):
        with Watch(floor) as watch:
            answers = {m: reanalyze(package, stiff, method=m)
                       for m in ("enriched", "enriched-residual")}
        call = watch.calls[0]
        blocks = "; ".join(f"{b.kept} of {b.offered} kept (noise {b.noise:.2g}, smallest kept "
                           f"{b.smallest_kept:.2g}, largest dropped {b.largest_dropped:.2g})"
                           for b in call.blocks)
        errors = {m: {d.group: d.max_dev for d in compare(
            a.responses, rerun.responses, groups={"recovery/ifl", "recovery/ltm"})
            if d.case == "toes_1"} for m, a in answers.items()}
        print(f"README example, {label}: the whole N's noise {call.floor:.2g}; E: {blocks}; "
              f"{answers['enriched-residual'].frequency_hz.size} reduced modes; toes_1 max_dev "
              + ", ".join(f"{m} ifl {e['recovery/ifl']:.3g} ltm {e['recovery/ltm']:.3g}"
                          for m, e in errors.items()), flush=True)


def summary(name: str, calls: Sequence[Call]) -> str:
    residual = [c.blocks[1] for c in calls]
    ratio = [b.noise / max(c.floor, 1e-300) for c, b in zip(calls, residual, strict=True)]
    return (f"{name}: {len(calls)} enriched-residual bases; residual vectors kept "
            f"{min(b.kept for b in residual)}-{max(b.kept for b in residual)} of "
            f"{min(b.offered for b in residual)}-{max(b.offered for b in residual)}, none in "
            f"{sum(b.kept == 0 for b in residual)}; their block's noise up to "
            f"{max(b.noise for b in residual):.2g}, {min(ratio):.2g}-{max(ratio):.2g} times the "
            f"whole matrix's ({min(c.floor for c in calls):.2g}-{max(c.floor for c in calls):.2g})")


def criteria(rows: Sequence[CaseRow]) -> str:
    c = check(rows)
    low = [r.estimate[m] / r.error[m] for r, m in c.optimistic]
    worse = [r for r in rows if r.error[FIRST_ORDER] > max(r.floor, r.same_truncation)]
    return (f"auto above the floor {len(c.above_floor)} of {c.rows}, above half "
            f"{len(c.above_half_floor)}, above the worse of the floor and the same-truncation "
            f"CLA {len(worse)}; estimates below the true error {len(c.optimistic)} of {c.judged}"
            + (f" ({min(low):.3f}-{max(low):.3f} of it)" if low else "")
            + f", beyond 3x {len(c.beyond_three)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    parser.add_argument("--floor", action="store_true",
                        help="also run the case sets with the whole matrix's noise as a floor")
    parser.add_argument("--noise", choices=("columns", "outliers"),
                        help="with --digits, only the case sets with the last block's noise "
                             "judged by this rule (Noise)")
    parser.add_argument("--digits", choices=("8", "float32"), default="8",
                        help="the packages' precision for --noise (default 8)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    if args.noise:
        digits = "float32" if args.digits == "float32" else 8
        for name in args.models:
            cases = MODELS[name]().with_(digits=digits)
            print(f"{name} at {args.digits} digits, as committed: "
                  + criteria(run_cases(cases)), flush=True)
            with Noise(args.noise):
                rows = run_cases(cases)
            print(f"{name} at {args.digits} digits, noise by {args.noise}: " + criteria(rows),
                  flush=True)
        return
    readme_example()
    for name in args.models:
        cases = MODELS[name]()
        with Watch() as watch:
            rows = run_cases(cases)
        print(summary(name, watch.calls) + "; " + criteria(rows), flush=True)
        if args.floor:
            with Watch(floor=True) as watch:
                rows = run_cases(cases)
            print(f"{name} with the floor: " + summary(name, watch.calls) + "; "
                  + criteria(rows), flush=True)


if __name__ == "__main__":
    main()
