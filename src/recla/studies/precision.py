"""A package as files of limited precision hold it, for studies of what the methods resolve.

A vendor's package is read from files of about eight significant digits (a punch file's
fields) or of float32 (a single-precision op4). :func:`rounded_package` gives the package a
study computed in float64 as such a file would hold it: its mode shapes at the component and
the outputs, its residual flexibility (matrix, mass, outputs) and its loads' residual
forces rounded to ``digits`` significant decimal digits, and on request its frequencies.
``benchmarks/package_precision.py`` and ``tests/reanalysis/test_rounded_package.py`` use it
(docs/accuracy.md, "A package at eight significant digits").
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import ClaPackage

Precision = int | Literal["float32"]
"""How a file holds its numbers: that many significant decimal digits (a punch file: 8), or
IEEE single precision (a single-precision op4)."""


def rounded(a: NDArray[np.float64], digits: Precision) -> NDArray[np.float64]:
    """``a`` with every entry rounded to ``digits`` significant decimal digits, or to the
    nearest float32 with ``"float32"``.

    Notes
    -----
    Each entry goes through its decimal text (``f"{v:.{digits - 1}e}"``) and back, so the
    result is the double nearest to the decimal a file would hold, as a reader parsing that
    file gets it; a float32 entry is widened back exactly, as a reader of a single-precision
    op4 gets it.
    """
    values = np.asarray(a, dtype=np.float64)
    if digits == "float32":
        return values.astype(np.float32).astype(np.float64)
    flat = [float(f"{v:.{digits - 1}e}") for v in values.ravel()]
    return np.array(flat).reshape(np.shape(a))


def rounded_package(package: ClaPackage, digits: Precision = 8,
                    frequencies: bool = False) -> ClaPackage:
    """The package with its mode shapes (``phi_component``, ``phi_outputs``), residual
    flexibility (``flexibility``, ``mass``, ``outputs``) and its loads' residual forces at
    ``digits`` significant digits (or in float32, :func:`rounded`), and with ``frequencies``
    its ``frequency_hz`` too (as an eigenvalue table of that precision holds them);
    everything else as it is."""
    if frequencies:
        package = package.with_(frequency_hz=rounded(package.frequency_hz, digits))
    r = package.residual
    def maybe(a: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
        return None if a is None else rounded(a, digits)

    loads = {name: load.with_(residual_force=maybe(load.residual_force),
                              residual_force_2=maybe(load.residual_force_2))
             for name, load in package.loads.items()}
    return package.with_(
        loads=loads,
        phi_component=rounded(package.phi_component, digits),
        phi_outputs=rounded(package.phi_outputs, digits),
        residual=None if r is None else r.with_(
            flexibility=rounded(r.flexibility, digits), mass=rounded(r.mass, digits),
            outputs=rounded(r.outputs, digits),
            second=None if r.second is None else r.second.with_(
                coupling=rounded(r.second.coupling, digits),
                mass=rounded(r.second.mass, digits),
                outputs=rounded(r.second.outputs, digits))))
