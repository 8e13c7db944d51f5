"""What a CLA package supports, checked before any reanalysis (``recla check CLA.h5``).

A spacecraft team receiving a package wants to know, before it changes anything, what the
package can carry. :func:`check_package` gathers, from the package alone:

* the **precision** each stored array holds (:func:`recla.dynamics.rigid.unit_roundoff`):
  at eight digits or in float32 the enriched bases' answers depend on the rounding
  (docs/accuracy.md, "The case set on packages at eight digits");
* how far its **rigid-body modes** are from rigid at the component
  (:func:`recla.cla.rigid_shapes.rigid_shapes`): within the rounding they are held rigid,
  beyond it the component is likely not the one the CLA coupled;
* how closely the **elastic modes** satisfy the component's modal rows
  (:func:`recla.cla.frequencies.modal_row_fit`): beyond
  :data:`~recla.tolerances.MODAL_ROW_RTOL` the component is likely not the one the CLA
  coupled, whatever the interface;
* which **frequencies** the reanalysis takes from the shapes instead
  (:func:`recla.cla.frequencies.refined_frequencies`), where they were rounded on their own;
* the **residual flexibility**'s eigenvalue range, whose most negative eigenvalue is the
  rounding level of the data (a flexibility is semidefinite);
* per load case, the share of the **load resultants' rate spectrum** above the highest
  retained mode (:func:`recla.reanalysis.convergence.rate_spectrum`): above a quarter
  (:data:`~recla.reanalysis.verdict.LOAD_ABOVE_POOR`) every verdict is "poor", whatever the
  method, and more modes are what would help.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import scipy.linalg as la

from recla.cla.frequencies import RefinedFrequencies, modal_row_fit, refined_frequencies
from recla.cla.package import ClaPackage
from recla.cla.rigid_shapes import RigidShapes, rigid_shapes
from recla.dynamics.rigid import unit_roundoff
from recla.reanalysis.convergence import band, rate_spectrum
from recla.values import Value


@dataclass(frozen=True, kw_only=True)
class PackageCheck(Value):
    """The checks of one package (:func:`check_package`).

    Attributes
    ----------
    package : ClaPackage
    precision : mapping of str to float
        The unit roundoff of each stored array that the methods read, by dataset
        (``/modes/frequency_hz``, ``/modes/phi_component``, ``/modes/phi_outputs``,
        ``/residual/flexibility``, ``/residual/mass``).
    rigid : RigidShapes
        The rigid-body modes against the component's rigid motions.
    frequencies : RefinedFrequencies
        The frequencies the reanalysis uses, refined from the shapes where they know them
        better.
    modal_fit : float
        How far the elastic modes miss the component's modal rows
        (:func:`recla.cla.frequencies.modal_row_fit`).
    residual_eigenvalues : (float, float) or None
        The smallest and largest eigenvalue of the residual flexibility (None without one).
    rate_above : mapping of str to float
        Per load case, the share of the load resultants' rate spectrum above the highest
        retained mode (empty without rigid-body or elastic modes).
    nyquist_hz : mapping of str to float
        Per load case, half its sampling rate (Hz).
    """

    package: ClaPackage
    precision: Mapping[str, float]
    rigid: RigidShapes
    frequencies: RefinedFrequencies
    modal_fit: float
    residual_eigenvalues: tuple[float, float] | None
    rate_above: Mapping[str, float]
    nyquist_hz: Mapping[str, float]


def check_package(package: ClaPackage) -> PackageCheck:
    """Check what ``package`` supports (see the module notes).

    Parameters
    ----------
    package : ClaPackage

    Returns
    -------
    PackageCheck
    """
    arrays = {"/modes/frequency_hz": package.frequency_hz,
              "/modes/phi_component": package.phi_component,
              "/modes/phi_outputs": package.phi_outputs}
    eigenvalues = None
    r = package.residual
    if r is not None:
        arrays["/residual/flexibility"] = r.flexibility
        arrays["/residual/mass"] = r.mass
        if r.second is not None:
            arrays["/residual/second/coupling"] = r.second.coupling
            arrays["/residual/second/mass"] = r.second.mass
        g = la.eigvalsh(r.flexibility)
        eigenvalues = (float(g.min(initial=0.0)), float(g.max(initial=0.0)))
    f_max = float(package.frequency_hz.max(initial=0.0))
    return PackageCheck(
        package=package,
        precision={name: unit_roundoff(a) for name, a in arrays.items()},
        rigid=rigid_shapes(package),
        frequencies=refined_frequencies(package),
        modal_fit=modal_row_fit(package),
        residual_eigenvalues=eigenvalues,
        rate_above={case: band(s, f_max) for case, s in rate_spectrum(package).items()},
        nyquist_hz={case: 0.5 / load.dt for case, load in package.loads.items()},
    )


def worst_rate_above(check: PackageCheck) -> float:
    """The largest share of :attr:`PackageCheck.rate_above` (0 if none)."""
    return max(check.rate_above.values(), default=0.0)


def residual_noise(check: PackageCheck) -> float:
    """The residual flexibility's most negative eigenvalue over its largest (0 if it is
    semidefinite or absent): the rounding level of the data, below which its directions are
    not in the package."""
    if check.residual_eigenvalues is None:
        return 0.0
    low, high = check.residual_eigenvalues
    return float(max(-low, 0.0) / high) if high > 0 else 0.0

