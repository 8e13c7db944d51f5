"""Data recovery: the responses a loads analyst reads, from the coupled solution.

A coupled solution gives the response of the component's CB coordinates ``p = [q; u_b]`` and of
the main structure's output DOFs. Physical outputs of the component (tip accelerations,
interface forces, member loads) follow from its recovery matrices, each applied to the response
vector it names (``y = R p``, ``R p'`` or ``R p''``).

A free-free system's response holds the rigid-body motion of the whole vehicle; under a net
thrust it grows as ``t^2`` and can be many times the elastic response. :class:`RigidPart` keeps
the rigid-body modes' share of every response group, so that the elastic part
(:meth:`CaseResponse.elastic`) can be compared on its own.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from recla.checks import require_shape
from recla.cms.component import CraigBampton, Quantity, Recovery
from recla.dynamics.response import Response
from recla.errors import InputError
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class RigidPart(Value):
    """The rigid-body modes' share of one load case's responses.

    With the rigid-body modal coordinates ``q_r`` (n_r, n_t), a group's rigid share is its
    rigid shapes times ``q_r``, ``q_r'`` or ``q_r''``: ``Phi_r[c] q_r`` for ``component/d``,
    ``R_a Phi_r[c] q_r'' + R_d Phi_r[c] q_r`` for a recovery item on ``"ad"``.

    Attributes
    ----------
    modal : Response
        ``q_r``, ``q_r'`` and ``q_r''``, each (n_r, n_t); ``n_r = 0`` for a grounded system.
    component : ndarray, shape (n_c, n_r)
        The rigid-body modes at the component's CB coordinates.
    outputs : ndarray, shape (n_o, n_r)
        The same at the main-structure outputs.
    recovered : mapping of str to mapping of Quantity to ndarray
        Per recovery item, each term's matrix times ``component`` (n_rows, n_r).
    """

    modal: Response
    component: NDArray[np.float64]
    outputs: NDArray[np.float64]
    recovered: Mapping[str, Mapping[Quantity, NDArray[np.float64]]] = field(
        default_factory=dict)

    def __post_init__(self) -> None:
        n_r = np.shape(self.modal.d)[0]
        require_shape(self.component, (None, n_r), "/rigid/component")
        require_shape(self.outputs, (None, n_r), "/rigid/outputs")
        for name, terms in self.recovered.items():
            for q, shapes in terms.items():
                require_shape(shapes, (None, n_r), f"/rigid/recovery/{name}/{q}")

    @property
    def n_rigid(self) -> int:
        """The number of rigid-body modes."""
        return int(np.shape(self.modal.d)[0])

    def share(self, group: str) -> NDArray[np.float64]:
        """The rigid share of a response group (``"outputs/a"``, ``"recovery/atm"``, ...)."""
        part, _, name = group.partition("/")
        if part == "recovery":
            terms = self.recovered[name]
        else:
            shapes = self.component if part == "component" else self.outputs
            terms = {name: shapes}  # type: ignore[dict-item]
        items = [S @ getattr(self.modal, q) for q, S in terms.items()]
        return items[0] if len(items) == 1 else items[0] + items[1]


def rigid_part(component: CraigBampton, modal: Response, at_component: NDArray[np.float64],
               at_outputs: NDArray[np.float64]) -> RigidPart:
    """The :class:`RigidPart` of rigid-body modal coordinates ``modal`` (n_r, n_t) whose
    shapes at the component's CB coordinates and at the outputs are given."""
    recovered = {name: {q: R @ at_component for q, R in rec.terms.items()}
                 for name, rec in component.recovery.items()}
    return RigidPart(modal=modal, component=at_component, outputs=at_outputs,
                     recovered=recovered)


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
    rigid : RigidPart or None
        The rigid-body modes' share of every group (None where unknown: a file written before
        recla stored it).
    """

    time: NDArray[np.float64]
    component: Response
    outputs: Response
    recovered: Mapping[str, NDArray[np.float64]] = field(default_factory=dict)
    absent: frozenset[str] = frozenset()
    rigid: RigidPart | None = None

    def __post_init__(self) -> None:
        n_t = np.size(self.time)
        require_shape(self.time, (n_t,), "/time")
        for part, response in (("component", self.component), ("outputs", self.outputs)):
            for q in ("d", "v", "a"):
                require_shape(getattr(response, q), (None, n_t), f"/{part}/{q}")
        for name, y in self.recovered.items():
            require_shape(y, (None, n_t), f"/recovery/{name}")
        if self.rigid is not None:
            require_shape(self.rigid.modal.d, (None, n_t), "/rigid/d")

    def recovered_by(self, component: CraigBampton) -> CaseResponse:
        """The same response with every recovery item of ``component`` (the same model,
        other recovery items) applied, in ``recovered`` and in the rigid share."""
        rigid = self.rigid
        if rigid is not None:
            rigid = rigid_part(component, rigid.modal, rigid.component, rigid.outputs)
        return self.with_(recovered=recover(component, self.component), rigid=rigid)

    def elastic(self) -> CaseResponse:
        """The same responses with the rigid-body modes' share taken out of every group.

        Raises
        ------
        InputError
            If the rigid share is unknown (``rigid`` is None).
        """
        if self.rigid is None:
            raise InputError("is missing: the file does not hold the rigid-body modes' share "
                             "of its responses (a file written before recla stored it)",
                             dataset="/rigid")
        rigid = self.rigid
        if not rigid.n_rigid:
            return self
        parts = {  # a group a file left out has no rows: nothing to take out
            part: Response(**{q: getattr(getattr(self, part), q) - rigid.share(f"{part}/{q}")
                              for q in ("d", "v", "a")})
            if getattr(self, part).d.shape[0] else getattr(self, part)
            for part in ("component", "outputs")
        }
        recovered = {name: y - rigid.share(f"recovery/{name}")
                     for name, y in self.recovered.items()}
        return self.with_(component=parts["component"], outputs=parts["outputs"],
                          recovered=recovered, rigid=None)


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
    component: CraigBampton, time: NDArray[np.float64], p: Response, outputs: Response,
    rigid: RigidPart | None = None,
) -> CaseResponse:
    """Bundle a load case's component and output responses with their recovered outputs (and
    the rigid-body modes' share of them, if given)."""
    return CaseResponse(time=time, component=p, outputs=outputs, recovered=recover(component, p),
                        rigid=rigid)
