"""The rigid-body modes' share of a file's responses: written with them, read back with them.

A package or a result of a free-free system stores, beside its responses, what the rigid-body
modes contribute to each response group (:class:`recla.cms.recovery.RigidPart`), so that
``recla compare --elastic`` can compare the elastic parts alone. Compactly: the shapes once
per file and the rigid-body modal coordinates per load case, ``n_r`` rows each (6 for a free
vehicle, 0 for a grounded system)::

    /rigid/component                     (n_c, n_r)  the rigid-body modes at the CB coordinates
    /rigid/outputs                       (n_o, n_r)  ... at the main-structure outputs
    /rigid/recovery/<name>/<d|v|a>       (n_rows, n_r) each term of recovery item <name> times
                                                     /rigid/component (both terms for "ad")
    /responses/<case>/rigid/{d, v, a}    (n_r, n_t)  the rigid-body modal coordinates q_r,
                                                     q_r', q_r''

A group's rigid share is its shapes times ``q_r``, ``q_r'`` or ``q_r''`` (the quantity its
name or recovery term says). A file without ``/rigid`` (written before recla stored it) reads
with the share unknown.
"""

from __future__ import annotations

from collections.abc import Mapping

import h5py
import numpy as np
from numpy.typing import NDArray

from recla.checks import fault
from recla.cms.component import Quantity
from recla.cms.recovery import CaseResponse, RigidPart
from recla.dynamics.response import Response
from recla.errors import inside
from recla.io.hdf5 import read_array, require_group, subgroups, write_array

QUANTITIES: tuple[Quantity, ...] = ("d", "v", "a")


def write_rigid(f: h5py.File, responses: Mapping[str, CaseResponse]) -> None:
    """Write ``/rigid`` and each case's ``/responses/<case>/rigid`` (module notes), if the
    responses carry their rigid share."""
    parts = {case: r.rigid for case, r in responses.items() if r.rigid is not None}
    if not parts or len(parts) != len(responses):
        return
    first = next(iter(parts.values()))
    for case, response in responses.items():
        if set(parts[case].recovered) != set(response.recovered):
            raise ValueError(f"case {case!r}: the rigid share's recovery items "
                             f"{sorted(parts[case].recovered)} are not the responses' "
                             f"{sorted(response.recovered)} (use CaseResponse.recovered_by)")
    group = f.create_group("rigid")
    write_array(group, "component", first.component)
    write_array(group, "outputs", first.outputs)
    for name, terms in first.recovered.items():
        for q, shapes in terms.items():
            write_array(group, f"recovery/{name}/{q}", shapes)
    for case, rigid in parts.items():
        for q in QUANTITIES:
            write_array(f, f"responses/{case}/rigid/{q}", getattr(rigid.modal, q))


def _shapes(f: h5py.File) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                   dict[str, dict[Quantity, NDArray[np.float64]]]]:
    group = require_group(f, "rigid")
    component = read_array(group, "component", 2)
    outputs = read_array(group, "outputs", 2)
    recovered: dict[str, dict[Quantity, NDArray[np.float64]]] = {}
    for name, item in subgroups(group, "recovery").items():
        terms: dict[Quantity, NDArray[np.float64]] = {}
        for q in item:
            if q not in QUANTITIES:
                raise fault(f"{item.name}/{q}", "is not one of d, v, a")
            terms[q] = read_array(item, q, 2)
        recovered[name] = terms
    return component, outputs, recovered


def read_rigid(f: h5py.File, responses: dict[str, CaseResponse]) -> dict[str, CaseResponse]:
    """``responses`` with the rigid share of each case from the file, where it holds one.

    The shapes must match the responses' rows (the component's CB coordinates, the outputs,
    each recovery item's rows) and the modal histories the samples.
    """
    if "rigid" not in f:
        return responses
    component, outputs, recovered = _shapes(f)
    out: dict[str, CaseResponse] = {}
    for case, response in responses.items():
        where = f"/responses/{case}/rigid"
        group = require_group(f, where)
        modal = Response(**{q: read_array(group, q, 2) for q in QUANTITIES})
        with inside(where):
            rigid = RigidPart(modal=modal, component=component, outputs=outputs,
                              recovered=recovered)
        _check_rows(rigid, response, where)
        out[case] = response.with_(rigid=rigid)
    return out


def _check_rows(rigid: RigidPart, response: CaseResponse, where: str) -> None:
    n_t = response.time.size
    if rigid.modal.d.shape[1] != n_t:
        raise fault(f"{where}/d", f"has {rigid.modal.d.shape[1]} samples, the responses {n_t}")
    expected = {"/rigid/component": response.component.d.shape[0],
                "/rigid/outputs": response.outputs.d.shape[0]}
    actual = {"/rigid/component": rigid.component.shape[0],
              "/rigid/outputs": rigid.outputs.shape[0]}
    for name, y in response.recovered.items():
        if name not in rigid.recovered:
            raise fault(f"/rigid/recovery/{name}", "is missing")
        for q, shapes in rigid.recovered[name].items():
            expected[f"/rigid/recovery/{name}/{q}"] = y.shape[0]
            actual[f"/rigid/recovery/{name}/{q}"] = shapes.shape[0]
    for path, rows in expected.items():
        if rows and actual[path] != rows:
            raise fault(path, f"has {actual[path]} rows, the responses {rows}")
