"""Data recovery: the responses a loads analyst reads, from the coupled solution.

A coupled solution gives the response of the component's CB coordinates ``p = [q; u_b]`` and of
the main structure's output DOFs. Physical outputs of the component (tip accelerations,
interface forces, member loads) follow from its recovery matrices, each applied to the response
vector it names (``y = R p``, ``R p'`` or ``R p''``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from recla.checks import require_shape
from recla.cms.component import CraigBampton, Recovery
from recla.dynamics.integrate import Response
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class CaseResponse(Value):
    """Everything recla reports for one load case.

    Attributes
    ----------
    time : ndarray, shape (n_t,)
        Sample times (s).
    component : Response
        The component's CB coordinates, each (n_c, n_t).
    outputs : Response
        The main structure's output DOFs, each (n_o, n_t).
    recovered : mapping of str to ndarray
        Each component recovery matrix applied, (n_r, n_t) per name.
    absent : frozenset of str
        Groups (``"outputs/v"``, ...) a file did not store: their arrays are placeholders
        (NaN) and comparisons skip them.
    """

    time: NDArray[np.float64]
    component: Response
    outputs: Response
    recovered: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    absent: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        n_t = np.size(self.time)
        require_shape(self.time, (n_t,), "/time")
        for part, response in (("component", self.component), ("outputs", self.outputs)):
            for q in ("d", "v", "a"):
                require_shape(getattr(response, q), (None, n_t), f"/{part}/{q}")
        for name, y in self.recovered.items():
            require_shape(y, (None, n_t), f"/recovery/{name}")


def recover(component: CraigBampton, response: Response) -> dict[str, NDArray[np.float64]]:
    """Apply every recovery matrix of ``component`` to the CB response it multiplies.

    Parameters
    ----------
    component : CraigBampton
        The component whose coordinates ``response`` is in.
    response : Response
        Response of the CB coordinates ``p``, each (n_c, n_t).

    Returns
    -------
    dict of str to ndarray
        ``{name: matrix @ response.<on>}``, each (n_r, n_t); for an item on ``"ad"``,
        ``matrix_a @ response.a + matrix_d @ response.d``.
    """
    return {name: apply(rec, response) for name, rec in component.recovery.items()}


def apply(recovery: Recovery, response: Response) -> NDArray[np.float64]:
    """One recovery item applied to a CB response: the sum of its terms, (n_r, n_t)."""
    terms = [R @ getattr(response, q) for q, R in recovery.terms.items()]
    return terms[0] if len(terms) == 1 else terms[0] + terms[1]


def case_response(
    component: CraigBampton, time: NDArray[np.float64], p: Response, outputs: Response
) -> CaseResponse:
    """Bundle a load case's component and output responses with their recovered outputs."""
    return CaseResponse(time=time, component=p, outputs=outputs, recovered=recover(component, p))
