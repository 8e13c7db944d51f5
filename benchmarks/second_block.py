"""The second block of residual vectors on the case set: the library's way, and two it is not.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/second_block.py [--models beam sclv
real] [--variants library one-block companion] [--digits 8|float32] [--unforced]``. It
prints the table of docs/accuracy.md, "The second block of residual vectors" (about 45 s
per variant for the three models on 2 cores, 2026-12-25).

``enriched-residual-2`` (``auto`` on a package with both blocks and their forces) adds
``X_2 = G_e M X``, the dropped modes' inertia, to ``enriched-residual``'s basis
(:mod:`recla.reanalysis.residual_block`). The variants:

* **library**: ``X_2`` orthogonalised as a block of its own, after ``X``; the trust
  indicator's companion stays ``enriched-residual``
  (:func:`recla.reanalysis.methods.first_order_method`);
* **one-block**: ``X`` and ``X_2`` orthogonalised together, as one block of the
  orthogonalisation (:func:`recla.reanalysis.orthogonal.orthogonal_blocks`);
* **companion**: the library's basis, with the trust indicator's companion the second-order
  basis itself (``auto``'s choice, :func:`recla.reanalysis.methods.chosen_method`).

``--roundoff-factor F`` replaces :data:`recla.tolerances.ROUNDOFF_NOISE_FACTOR` (the second
block's least noise, docs/accuracy.md, "The second block's own rounding"), and
``--no-defer`` drops the first block's directions that only its carried cut drops instead of
deferring them ("The first block deferred").

Per model it gives the rows above the floor / above half of it for both enriched-residual
bases, the trust estimates below their true error (every method's), and those beyond 3 times
a true error above 1 % (every method's; in brackets the second-order basis's own).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable, Collection, Sequence
from typing import Any

import numpy as np

from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.reanalysis import methods, trust
from recla.reanalysis.orthogonal import orthogonal_blocks
from recla.studies.accuracy import CaseRow, check, run_cases
from recla.studies.precision import Precision

MODELS: dict[str, Callable[[], Any]] = {"beam": beam_cases, "sclv": sclv_cases,
                                        "real": real_cases}

VARIANTS = ("library", "one-block", "companion")

FIRST, SECOND = "enriched-residual", "enriched-residual-2"


def one_block(N: Any, blocks: Sequence[Any], floor: float | Sequence[float] = 0.0,
              rtol: Sequence[float] | None = None,
              deferred: Collection[int] = ()) -> tuple[Any, list[int]]:
    """:func:`orthogonal_blocks` with the two residual blocks of the second-order basis (its
    last two of four) merged into one, which takes the larger of their least noises and,
    being last, defers nothing."""
    if len(blocks) < 4:
        return orthogonal_blocks(N, blocks, floor, rtol, deferred)
    merged = [*blocks[:2], np.concatenate(blocks[2:])]
    if not isinstance(floor, (int, float)):
        floor = [floor[0], max(floor[1:])]
    T, kept = orthogonal_blocks(N, merged, floor, None if rtol is None else list(rtol)[:2])
    return T, [*kept, 0]


def without_deferral(library: Callable[..., Any]) -> Callable[..., Any]:
    """:func:`orthogonal_blocks` with no block deferred (``--no-defer``)."""
    def blocks(N: Any, raw: Sequence[Any], floor: float | Sequence[float] = 0.0,
               rtol: Sequence[float] | None = None,
               deferred: Collection[int] = ()) -> tuple[Any, list[int]]:
        result: tuple[Any, list[int]] = library(N, raw, floor, rtol)
        return result
    return blocks


def counts(rows: Sequence[CaseRow]) -> str:
    """One table row's cells for a model's rows (:func:`recla.studies.accuracy.check`)."""
    first, second = check(rows, FIRST), check(rows, SECOND)
    beyond_second = sum(method == SECOND for _, method in second.beyond_three)
    return (f"{len(first.above_floor)} / {len(first.above_half_floor)} | "
            f"{len(second.above_floor)} / {len(second.above_half_floor)} | "
            f"{len(second.optimistic)} of {second.judged} | "
            f"{len(second.beyond_three)} ({beyond_second})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    parser.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    parser.add_argument("--digits", default=None,
                        help="round each package to this many digits, or to float32")
    parser.add_argument("--unforced", action="store_true",
                        help="drop the loads' residual forces from every package")
    parser.add_argument("--roundoff-factor", type=float, default=None,
                        help="replace ROUNDOFF_NOISE_FACTOR, the second block's least noise "
                             "over its moments' unit roundoff (0: none)")
    parser.add_argument("--no-defer", action="store_true",
                        help="drop the first block's carried cut instead of deferring it")
    args = parser.parse_args()
    if args.roundoff_factor is not None:
        methods.ROUNDOFF_NOISE_FACTOR = args.roundoff_factor
    digits: Precision | None = (None if args.digits is None else
                                "float32" if args.digits == "float32" else int(args.digits))
    start = time.perf_counter()
    library_blocks, library_companion = methods.orthogonal_blocks, trust.first_order_method
    print("| model | variant | enriched-residual above the floor / half | "
          "enriched-residual-2 above the floor / half | estimates below the true error | "
          "beyond 3 x (enriched-residual-2's) |\n| --- | --- | --- | --- | --- | --- |")
    blocks = without_deferral(library_blocks) if args.no_defer else library_blocks
    for variant in args.variants:
        methods.orthogonal_blocks = one_block if variant == "one-block" else blocks
        trust.first_order_method = (methods.chosen_method if variant == "companion"
                                    else library_companion)
        for name in args.models:
            model = MODELS[name]().with_(digits=digits, residual_forces=not args.unforced)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # Eq. 8's indefinite mass, expected
                rows = run_cases(model)
            print(f"| {name} ({len(rows)}) | {variant} | {counts(rows)} |", flush=True)
            print(f"[{time.perf_counter() - start:5.0f} s] {variant} {name}", file=sys.stderr)


if __name__ == "__main__":
    main()
