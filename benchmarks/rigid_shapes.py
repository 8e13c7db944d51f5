"""Rigid-body shapes held rigid: the real model's answers from rounded packages, with the
package's rigid-body modes held rigid at the component and as the rounding left them.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/rigid_shapes.py [--modes 21 57]
[--digits 10 8 7 6 float32]``. It prints the table of docs/accuracy.md, "Rigid-body shapes
held rigid" (about 10 s): for pyyeti's outboard on its inboard with the stiffness change,
each truncation's package cut from the all-mode CLA and rounded to each precision, how far
the rounded package's rigid-body modes are from rigid at the outboard
(:func:`recla.cla.rigid_shapes.rigid_shapes`) and how far ``conversion``'s and ``auto``'s
answers move from the exact package's (``max_dev`` per group, the largest over the seven
TOES cases), with the shapes held (the library's rule) and as given. Deterministic.

The shapes "as given" replace :func:`recla.cla.rigid_shapes.with_rigid_shapes` in
:mod:`recla.reanalysis.methods` by the identity for the run.
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections.abc import Callable, Mapping

from recla.cla.package import ClaPackage, run_cla, truncated
from recla.cla.rigid_shapes import rigid_shapes
from recla.cms.recovery import CaseResponse
from recla.demos.accuracy_cases import real_cases
from recla.reanalysis import methods
from recla.reanalysis.solve import reanalyze
from recla.results.compare import compare
from recla.studies.precision import Precision, rounded_package

GROUPS = ("ifl", "ltm", "atm")
METHODS = ("conversion", "auto")


def moved(result: Mapping[str, CaseResponse], reference: Mapping[str, CaseResponse]
          ) -> dict[str, float]:
    """The largest ``max_dev`` of ``result`` against ``reference`` per group of GROUPS."""
    rows = compare(result, reference)
    return {g: max(r.max_dev for r in rows if r.group == f"recovery/{g}") for g in GROUPS}


def answers(package: ClaPackage, changed, method: str,
            hold: Callable[[ClaPackage], ClaPackage]) -> Mapping[str, CaseResponse]:
    """``method``'s responses with ``hold`` as the methods' rule for the rigid shapes."""
    library = methods.with_rigid_shapes
    methods.with_rigid_shapes = hold
    try:
        return reanalyze(package, changed, method=method).responses
    finally:
        methods.with_rigid_shapes = library


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", nargs="+", type=int, default=[21, 57])
    parser.add_argument("--digits", nargs="+", default=["10", "8", "7", "6", "float32"],
                        help="significant digits, or float32 (default 10 8 7 6 float32)")
    args = parser.parse_args()
    start = time.perf_counter()
    warnings.simplefilter("ignore")  # the imported main's indefinite mass, expected
    model = real_cases()
    full = run_cla(model.main, model.original, residual=True)
    changed = model.changes["stiffness"]
    held = methods.with_rigid_shapes
    print("| modes | digits | rigid shapes from rigid | rounding explains | method | "
          + " | ".join(f"`{g}` held / as given" for g in GROUPS) + " |")
    print("|" + " --- |" * (5 + len(GROUPS)))
    for n in args.modes:
        exact = truncated(full, n, residual=True)
        for text in args.digits:
            digits: Precision = "float32" if text == "float32" else int(text)
            package = rounded_package(exact, digits)
            found = rigid_shapes(package)
            for method in METHODS:
                reference = reanalyze(exact, changed, method=method).responses
                a = moved(answers(package, changed, method, held), reference)
                b = moved(answers(package, changed, method, lambda p: p), reference)
                cells = " | ".join(f"{a[g]:.2g} / {b[g]:.2g}" for g in GROUPS)
                print(f"| {n} | {digits} | {found.deviation:.2g} | {found.allowed:.2g} | "
                      f"{method} | {cells} |", flush=True)
    print(f"\n{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
