"""The component's modal rows on the case set: how well each package's modes satisfy them,
and what the frequencies taken from the shapes give back.

Run with ``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/modal_rows.py [--models beam sclv
real]``. For every truncation of the case set (docs/accuracy.md, "The case set") it prints,
for the exact package, the package at eight digits and in float32 (frequencies rounded too,
``rounded_package(..., frequencies=True)``), and the exact package with the first changed
component in the original's place:

* :func:`recla.cla.frequencies.modal_row_fit`, the worst miss of the modal rows over the
  modes that keep 1 % of their mass in the component (what ``MODAL_ROW_RTOL`` judges);
* how many elastic frequencies :func:`recla.cla.frequencies.refined_frequencies` takes from
  the shapes, and their largest relative difference from the exact package's.

It gives the figures of docs/accuracy.md, "The frequencies rounded too", and of
``recla.tolerances.MODAL_ROW_RTOL`` (about 20 s). Deterministic.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from recla.cla.frequencies import modal_row_fit, refined_frequencies
from recla.cla.package import ClaPackage, run_cla, truncated
from recla.demos.accuracy_cases import beam_cases, real_cases, sclv_cases
from recla.studies.accuracy import ModelCases
from recla.studies.precision import rounded_package

MODELS = {"beam": beam_cases, "sclv": sclv_cases, "real": real_cases}


def line(label: str, package: ClaPackage, exact: ClaPackage) -> str:
    """One package's fit and refined frequencies, against the exact package's frequencies."""
    found = refined_frequencies(package)
    text = f"  {label:<22} fit {modal_row_fit(package):.2g}"
    if found.n_refined:
        r = found.refined
        worst = float(np.abs(found.frequency_hz[r] / exact.frequency_hz[r] - 1).max())
        given = float(np.abs(package.frequency_hz[r] / exact.frequency_hz[r] - 1).max())
        text += (f"; {found.n_refined} of {found.n_elastic} frequencies from the shapes, "
                 f"{worst:.2g} from the exact ones (as given {given:.2g})")
    return text


def model_lines(model: ModelCases) -> list[str]:
    """Every truncation of ``model``."""
    full = run_cla(model.main, model.original, residual=True)
    other = next(iter(model.changes.values()))
    out = []
    for n in model.n_modes:
        exact = truncated(full, n, residual=True)
        out.append(f"{model.name}, {n} modes")
        out.append(line("float64", exact, exact))
        for digits in (8, "float32"):
            out.append(line(f"{digits}, frequencies too",
                            rounded_package(exact, digits, frequencies=True), exact))
        out.append(line("another component", exact.with_(component=other), exact))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    args = parser.parse_args()
    start = time.perf_counter()
    for name in args.models:
        print("\n".join(model_lines(MODELS[name]())), flush=True)
    print(f"{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
