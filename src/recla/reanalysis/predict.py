"""The spacecraft side's whole step: pair, reanalyze, and judge the answer.

:func:`predict` is what ``recla reanalyze`` runs, for Python users in one call::

    prediction = predict(package, changed, method="conversion", pair="mac")
    prediction.result.responses["liftoff"].recovered["atm"]
    prediction.trust.verdict

The trust indicator is a side computation: if one of its companion solves fails, the answer
is still returned, with the verdict "unknown" and the reason (:meth:`Trust.unavailable`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

from recla.cla.package import ClaPackage
from recla.cms.component import CraigBampton
from recla.errors import ReclaError
from recla.reanalysis.methods import Galerkin, Method
from recla.reanalysis.pairing import Pairing, pair_modes, paired
from recla.reanalysis.solve import DampingRule, Reanalysis, check_changed, reanalyze
from recla.reanalysis.trust import Rows, TrustReference, assess
from recla.reanalysis.verdict import Trust
from recla.values import Value

PairRule = Literal["slot", "mac"]
"""How changed modes fill the original slots: slot k by mode k, or by MAC."""


class ReorderedModesWarning(UserWarning):
    """Slot by slot, some changed modes no longer resemble the original mode of their slot."""


class WeakPairWarning(UserWarning):
    """A MAC pair is weak: the changed mode resembles no original mode well."""


@dataclass(frozen=True, eq=False, kw_only=True)
class Prediction(Value):
    """A reanalysis with its pairing and its trust indicator.

    Attributes
    ----------
    result : Reanalysis
    pairing : Pairing or None
        The MAC pairing applied (``pair="mac"``), else None.
    trust : Trust or None
        The trust indicator (None when it was not asked for).
    """

    result: Reanalysis
    pairing: Pairing | None = None
    trust: Trust | None = None


def _check_slots(package: ClaPackage, changed: CraigBampton, basis: str) -> None:
    """Warn when slot-by-slot reanalysis compares modes that MAC pairs elsewhere."""
    if basis not in package.component.recovery or basis not in changed.recovery:
        return
    pairing = pair_modes(package.component, changed, basis=basis)
    moved = pairing.reordered
    if moved.size:
        k = int(moved[0])
        warnings.warn(ReorderedModesWarning(
            f"slot by slot, {moved.size} changed mode(s) do not resemble the original in their"
            f" slot (slot {k + 1}: MAC {pairing.full_mac[k, k]:.2f}) and MAC pairs them"
            " elsewhere; consider pairing by MAC"), stacklevel=3)


def predict(
    package: ClaPackage,
    changed: CraigBampton,
    *,
    method: Method = "projection",
    damping: DampingRule = "modal",
    pair: PairRule = "slot",
    pair_basis: str = "dtm",
    trust: bool = True,
    reference: TrustReference | None = None,
    trust_rows: Rows = "all",
    basis: Galerkin | None = None,
) -> Prediction:
    """Pair the changed modes, reanalyze, and form the trust indicator.

    Parameters
    ----------
    package : ClaPackage
        The original CLA.
    changed : CraigBampton
        The changed component.
    method, damping
        As for :func:`recla.reanalysis.solve.reanalyze`.
    pair : {"slot", "mac"}
        ``"slot"`` keeps changed mode k in slot k (FORMATS.md's default) and warns
        (:class:`ReorderedModesWarning`) when MAC shows the modes reordered; ``"mac"`` pairs
        them by MAC with sign alignment (:func:`recla.reanalysis.pairing.pair_modes`) and
        warns about each weak pair (:class:`WeakPairWarning`).
    pair_basis : str
        The recovery matrix whose shapes MAC compares, or ``"mass"``.
    trust : bool
        Form the trust indicator (two more reduced solves).
    reference : TrustReference, optional
        The package's :func:`recla.reanalysis.trust.trust_reference`, if already computed
        (a sweep computes it once for every variant).
    trust_rows : {"all", "judged"}
        The indicator's rows: every case and group, or only the groups its verdict reads
        (the same verdict and estimate, for less work).
    basis : Galerkin, optional
        The method's :func:`recla.reanalysis.methods.package_basis`, if already built.

    Returns
    -------
    Prediction
    """
    check_changed(package, changed)
    pairing = None
    if pair == "mac":
        pairing = pair_modes(package.component, changed, basis=pair_basis)
        for k in pairing.weak:
            warnings.warn(WeakPairWarning(
                f"weak pair: slot {k + 1} <- mode {pairing.order[k] + 1}, MAC "
                f"{pairing.mac[k]:.2f} < {pairing.threshold}"), stacklevel=2)
        changed = paired(changed, pairing)
    else:
        _check_slots(package, changed, pair_basis)
    result = reanalyze(package, changed, method=method, damping=damping, check=False,
                       basis=basis)
    indicator = None
    if trust:
        try:
            indicator = assess(package, changed, result, reference=reference, rows=trust_rows)
        except ReclaError as error:
            indicator = Trust.unavailable(method, error.problem)
    return Prediction(result=result, pairing=pairing, trust=indicator)
