"""One variant of a sweep: its reanalysis, peaks and trust verdict, as a plain outcome.

:func:`run_variant` is what a dask worker runs for each variant. It is
:func:`recla.reanalysis.predict.predict`, the computation of ``recla reanalyze``, followed by
the peak table of every case, group and row (:func:`recla.results.peaks.case_peaks`). Any
failure (a component that does not fit the package, a singular solve, a bug) becomes an
outcome with ``status="failed"`` and the error's text, so that one bad variant never stops a
sweep.
"""

from __future__ import annotations

import functools
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from recla.cla.package import ClaPackage
from recla.cms.component import CraigBampton
from recla.cms.recovery import CaseResponse
from recla.errors import ReclaError
from recla.reanalysis.methods import Galerkin, Method, package_basis
from recla.reanalysis.predict import PairRule, predict
from recla.reanalysis.solve import DampingRule
from recla.reanalysis.trust import TrustReference, trust_reference
from recla.results.peaks import Peaks, case_peaks
from recla.sweep.spec import Variant, scaled_component
from recla.values import Value

Status = Literal["ok", "failed"]
"""A recorded variant's status."""


@dataclass(frozen=True, eq=False, kw_only=True)
class SweepOptions(Value):
    """The reanalysis options of every variant of a sweep (``recla reanalyze``'s options).

    Attributes
    ----------
    method : Method
    damping : {"modal", "projected"}
    pair : {"slot", "mac"}
    pair_basis : str
    histories : bool
        Also keep every variant's full time histories (large).
    """

    method: Method
    damping: DampingRule = "modal"
    pair: PairRule = "slot"
    pair_basis: str = "dtm"
    histories: bool = False

    def as_dict(self) -> dict[str, Any]:
        """The options as JSON-ready values (the resume check compares them)."""
        return {"method": self.method, "damping": self.damping, "pair": self.pair,
                "pair_basis": self.pair_basis, "histories": self.histories}


@dataclass(frozen=True, eq=False, kw_only=True)
class Outcome(Value):
    """What one variant gives.

    Attributes
    ----------
    name : str
    status : {"ok", "failed"}
    error : str
        Why it failed ("" when it did not).
    peaks : tuple of Peaks
        Every case, group and row (empty when it failed).
    trust : str
        The trust verdict ("" when it failed).
    trust_estimate : float
        The trust estimate, a fraction of the peak (NaN when none can be formed).
    trust_explanation : str
    frequency_hz : ndarray
        The reduced changed system's frequencies (Hz).
    warnings : tuple of str
        The warnings the reanalysis raised.
    responses : mapping of str to CaseResponse, or None
        The full histories, when the options ask for them.
    seconds : float
        Compute time of the variant (not written to any file).
    """

    name: str
    status: Status
    error: str = ""
    peaks: tuple[Peaks, ...] = ()
    trust: str = ""
    trust_estimate: float = float("nan")
    trust_explanation: str = ""
    frequency_hz: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    warnings: tuple[str, ...] = ()
    responses: Mapping[str, CaseResponse] | None = None
    seconds: float = 0.0

    @classmethod
    def failed(cls, name: str, error: BaseException | str, seconds: float = 0.0) -> Outcome:
        """The outcome of a variant that could not be computed."""
        if isinstance(error, ReclaError):
            text = error.message
        elif isinstance(error, BaseException):
            text = f"{type(error).__name__}: {error}"
        else:
            text = error
        return cls(name=name, status="failed", error=text, seconds=seconds)


@dataclass(frozen=True, eq=False, kw_only=True)
class Prepared(Value):
    """What every variant of a sweep shares, built once from the package (:func:`prepare`).

    Attributes
    ----------
    basis : Galerkin or None
        The method's :func:`recla.reanalysis.methods.package_basis`.
    trust : TrustReference or None
        The trust indicator's package-only terms
        (:func:`recla.reanalysis.trust.trust_reference`).

    None where it could not be built: each variant then builds its own and records why it
    failed, if it does.
    """

    basis: Galerkin | None = None
    trust: TrustReference | None = None


def prepare(package: ClaPackage, options: SweepOptions) -> Prepared:
    """Build what every variant shares: the method's basis and the trust indicator's
    package-only terms (about half a variant's work on the SC-LV model)."""
    try:
        basis: Galerkin | None = package_basis(package, options.method)
    except Exception:  # each variant builds it again, and records the failure
        basis = None
    try:
        trust: TrustReference | None = trust_reference(package)
    except Exception:  # a side computation: each variant's indicator says why not
        trust = None
    return Prepared(basis=basis, trust=trust)


def changed_component(package: ClaPackage, variant: Variant,
                      component: CraigBampton | None = None) -> CraigBampton:
    """The variant's changed component: ``component`` (read from its file), or the
    package's component scaled by the variant's factors."""
    if component is not None:
        return component
    if variant.stiffness is None or variant.mass is None:
        raise ReclaError("has no factors and no component", parameter="variant")
    return scaled_component(package.component, variant.stiffness, variant.mass)


def run_variant(
    package: ClaPackage,
    variant: Variant,
    options: SweepOptions,
    component: CraigBampton | None = None,
    prepared: Prepared | None = None,
) -> Outcome:
    """Reanalyse one variant and tabulate its peaks; a failure becomes a failed outcome.

    Parameters
    ----------
    package : ClaPackage
        The original CLA.
    variant : Variant
        The variant (its factors, for a spec variant).
    options : SweepOptions
    component : CraigBampton, optional
        The changed component of a folder variant, read by the caller.
    prepared : Prepared, optional
        What the variants share (:func:`prepare`), built once per sweep (else here). The
        trust indicator forms only the rows its verdict reads: a sweep records the verdict,
        the estimate and the explanation, which are the same.
    """
    start = time.perf_counter()
    prepared = prepared or Prepared()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            changed = changed_component(package, variant, component)
            prediction = predict(package, changed, method=options.method,
                                 damping=options.damping, pair=options.pair,
                                 pair_basis=options.pair_basis, trust=True,
                                 reference=prepared.trust, trust_rows="judged",
                                 basis=prepared.basis)
    except Exception as error:  # any failure is recorded, and the sweep goes on
        return Outcome.failed(variant.name, error, time.perf_counter() - start)
    result, trust = prediction.result, prediction.trust
    labels = {f"recovery/{name}": rec.labels for name, rec in changed.recovery.items()}
    seen: list[str] = []
    for w in caught:
        text = f"{w.category.__name__}: {w.message}"
        if text not in seen:
            seen.append(text)
    assert trust is not None
    return Outcome(
        name=variant.name,
        status="ok",
        peaks=tuple(case_peaks(result.responses, labels)),
        trust=trust.verdict,
        trust_estimate=float(trust.estimate),
        trust_explanation=trust.explain(),
        frequency_hz=result.frequency_hz,
        warnings=tuple(seen),
        responses=result.responses if options.histories else None,
        seconds=time.perf_counter() - start,
    )


def run_batch(
    package: ClaPackage,
    batch: tuple[tuple[Variant, CraigBampton | None], ...],
    options: SweepOptions,
    pin_blas: bool = True,
    prepared: Prepared | None = None,
) -> list[Outcome]:
    """:func:`run_variant` on each ``(variant, component)`` of a batch: one dask task.

    With ``pin_blas`` (on a worker), BLAS runs on one thread (threadpoolctl), so that a
    worker is one process using one core and its results do not depend on the machine's
    thread pools.
    """
    if not pin_blas:
        return [run_variant(package, v, options, c, prepared) for v, c in batch]
    with thread_pools().limit(limits=1):
        return [run_variant(package, v, options, c, prepared) for v, c in batch]


@functools.cache
def thread_pools() -> Any:
    """This process's ``threadpoolctl.ThreadpoolController``, built on first use.

    Building one scans the process's loaded libraries for thread pools (BLAS, OpenMP): 2 ms
    in a sweep's worker, which ``threadpool_limits`` paid at every task, as much as a sixth
    of a one-variant task. A controller built once sets a limit in about 10 us. It is built
    in the first task, when numpy's and scipy's libraries are loaded (this module imports
    them).
    """
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()
