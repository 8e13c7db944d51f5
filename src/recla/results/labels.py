"""What the rows of each response group are: their labels, and which groups are accelerations.

A response file holds histories by group (``component/a``, ``outputs/d``, ``recovery/atm``;
:func:`recla.results.compare.response_groups`). The labels come from where the rows were
defined: a recovery item's ``labels``, the main structure's output DOFs, the component's CB
coordinates (``q1`` ... for the modal coordinates, counted from 1, then the boundary DOFs).

*Acceleration rows* are those of ``outputs/a`` and of recovery items on ``a``: physical
accelerations, whose shock response spectra a loads report shows. The CB coordinates'
accelerations (``component/a``) mix modal coordinates and are not among them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from recla.cms.component import CraigBampton, RecoveryOn
from recla.values import Value

PHYSICAL_PREFIXES = ("recovery/", "outputs/")
"""Groups of physical outputs: what peak tables and percent differences are about."""


@dataclass(frozen=True, eq=False, kw_only=True)
class ResponseLabels(Value):
    """Row labels by group, and what each recovery item multiplies.

    Attributes
    ----------
    labels : mapping of group to tuple of str
        Where known; a group without labels gets ``"row k"`` (from 0) from :meth:`of`.
    on : mapping of recovery name to {"d", "v", "a", "ad"}
    """

    labels: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    on: Mapping[str, RecoveryOn] = field(default_factory=dict)

    def of(self, group: str, n_rows: int) -> tuple[str, ...]:
        """The ``n_rows`` labels of ``group`` (``"row k"`` where the file has none)."""
        known = self.labels.get(group, ())
        if len(known) == n_rows:
            return tuple(known)
        return tuple(f"row {k}" for k in range(n_rows))

    def is_acceleration(self, group: str) -> bool:
        """True for ``outputs/a`` and recovery items on ``a`` (module notes)."""
        if group == "outputs/a":
            return True
        return group.startswith("recovery/") and self.on.get(group.split("/", 1)[1]) == "a"


def is_physical(group: str) -> bool:
    """True for the main structure's outputs and the recovered items (not CB coordinates)."""
    return group.startswith(PHYSICAL_PREFIXES)


def component_coordinate_labels(cb: CraigBampton) -> tuple[str, ...]:
    """``q1 ... q<n_i>`` then the boundary DOFs (the ``ifl`` labels, else ``u_b1 ...``)."""
    boundary = cb.recovery["ifl"].labels if "ifl" in cb.recovery else ()
    if len(boundary) != cb.n_b:
        boundary = tuple(f"u_b{k + 1}" for k in range(cb.n_b))
    return tuple(f"q{k + 1}" for k in range(cb.n_modes)) + tuple(boundary)


COMPONENT_NAMES = ("T1", "T2", "T3", "R1", "R2", "R3")
"""Nastran's names of a grid's components 1-6."""


def dof_labels(
    dof_ids: NDArray[np.int64] | None, dofs: NDArray[np.int64] | Sequence[int]
) -> tuple[str, ...]:
    """Labels of main-structure DOFs: ``"grid 8 T1"`` (``"spoint 2995001"`` for component 0)
    from the main structure's ``[grid, component]`` ids, else ``"dof 104"`` (the index)."""
    index = np.asarray(dofs, dtype=np.int64).ravel()
    if dof_ids is None:
        return tuple(f"dof {int(k)}" for k in index)
    out = []
    for k in index:
        grid, component = (int(v) for v in dof_ids[k])
        out.append(f"spoint {grid}" if component == 0 else
                   f"grid {grid} {COMPONENT_NAMES[component - 1]}" if 1 <= component <= 6
                   else f"grid {grid} component {component}")
    return tuple(out)


def response_labels(
    component: CraigBampton | None = None,
    outputs: NDArray[np.int64] | Sequence[int] | None = None,
    output_labels: Sequence[str] = (),
) -> ResponseLabels:
    """The labels of every group of the responses of ``component`` coupled with outputs at the
    main-structure DOFs ``outputs`` (labelled ``output_labels`` where given, one per output,
    else ``"dof k"``)."""
    labels: dict[str, tuple[str, ...]] = {}
    on: dict[str, RecoveryOn] = {}
    if component is not None:
        coordinates = component_coordinate_labels(component)
        for q in ("d", "v", "a"):
            labels[f"component/{q}"] = coordinates
        for name, rec in component.recovery.items():
            on[name] = rec.on
            if rec.labels:
                labels[f"recovery/{name}"] = tuple(rec.labels)
    if outputs is not None:
        dofs = dof_labels(None, outputs)
        if len(output_labels) == len(dofs):
            dofs = tuple(output_labels)
        for q in ("d", "v", "a"):
            labels[f"outputs/{q}"] = dofs
    return ResponseLabels(labels=labels, on=on)
