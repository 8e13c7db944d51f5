"""Readers and writers of the result files of FORMATS.md: the CLA package and a reanalysis.

=================  ==============================  ======================================
file               reader                          writer
=================  ==============================  ======================================
CLA package        :func:`read_package`            :func:`write_package`
responses          :func:`read_responses`          (in both writers)
row labels         :func:`read_response_labels`    (in both writers)
reanalysis result  :func:`read_responses`          :func:`write_result`
=================  ==============================  ======================================

Extensions to the contract, all optional: ``/modes/static_component``,
``/modes/static_outputs`` and ``/loads/<case>/static_force`` (static modes, written when every
mode is kept); ``/loads/<case>/@initial`` (how the case starts, ``"rest"`` if absent); the
rigid-body share of the responses (``/rigid``, ``/responses/<case>/rigid``,
:mod:`recla.io.rigid`); ``/residual/{flexibility,mass,outputs}`` and
``/loads/<case>/residual_force`` (the truncation's residual vectors and the loads on them,
:mod:`recla.io.residual`); ``/responses/<case>/time``; provenance attributes on ``/``; and in
a result, ``/trust`` (:mod:`recla.reanalysis.trust`), ``/pairing``
(:mod:`recla.reanalysis.pairing`) and the row labels (``/recovery/<name>/{@on, labels}``,
``/component_labels``, ``/outputs``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, get_args

import h5py
import numpy as np
from numpy.typing import NDArray

from recla.checks import (
    fault,
    require_damping_ratios,
    require_shape,
)
from recla.cla.coupling import check_time
from recla.cla.package import ClaPackage, ModalLoad
from recla.cms.component import RECOVERY_ON, CraigBampton, RecoveryOn
from recla.cms.recovery import CaseResponse
from recla.dynamics.integrate import Response
from recla.io.hdf5 import (
    Provenance,
    atomic_output,
    open_input,
    read_array,
    read_attribute,
    read_labels,
    read_optional_array,
    require_group,
    stamp,
    subgroups,
    write_array,
    write_labels,
)
from recla.io.models import read_cb_group, read_initial, write_cb_group
from recla.io.residual import read_residual, read_residual_force, write_residual
from recla.io.rigid import read_rigid, write_rigid
from recla.reanalysis.methods import RESIDUAL_ENRICHED
from recla.reanalysis.pairing import Pairing
from recla.reanalysis.solve import Reanalysis
from recla.reanalysis.verdict import Trust
from recla.results.labels import ResponseLabels, component_coordinate_labels, response_labels
from recla.values import Value

# --------------------------------------------------------------------------- responses


Storage = Literal["full", "lean"]
"""What a package or result stores of its responses: ``"full"`` every group of the contract
(the default); ``"lean"`` leaves out the velocities (``outputs/v``) and the CB-coordinate
histories (``component/{d,v,a}``), keeping ``outputs/{d,a}`` and every recovered output. The
modal forces and modes always stay, so the responses left out can be recomputed."""

STORAGE: tuple[Storage, ...] = get_args(Storage)

LEFT_OUT: Mapping[Storage, frozenset[str]] = {
    "full": frozenset(),
    "lean": frozenset({"component/d", "component/v", "component/a", "outputs/v"}),
}
"""The response groups each storage leaves out."""


def _write_responses(
    f: h5py.File, responses: Mapping[str, CaseResponse], storage: Storage = "full"
) -> None:
    if storage not in STORAGE:
        raise fault("storage", f"is {storage!r}; choose from {', '.join(STORAGE)}")
    left_out = LEFT_OUT[storage]
    for case, response in responses.items():
        group = f.create_group(f"responses/{case}")
        write_array(group, "time", response.time)
        for part in ("component", "outputs"):
            for q in ("d", "v", "a"):
                if f"{part}/{q}" not in left_out | response.absent:
                    write_array(group, f"{part}/{q}", getattr(getattr(response, part), q))
        for name, y in response.recovered.items():
            write_array(group, f"recovery/{name}", y)
    write_rigid(f, responses)


def _read_history(group: h5py.Group, name: str, n_t: int) -> NDArray[np.float64]:
    y = read_array(group, name, 2)
    require_shape(y, (None, n_t), f"{group.name}/{name}")
    return y


def _read_response_group(group: h5py.Group, n_t: int) -> tuple[Response, set[str]]:
    """The group's response, and which of ``d, v, a`` it did not store (NaN placeholders)."""
    stored = {q: _read_history(group, q, n_t) for q in ("d", "v", "a") if q in group}
    if not stored:
        raise fault(f"{group.name}/d", "is missing")
    first = next(iter(stored))
    rows = stored[first].shape[0]
    for q, y in stored.items():
        if y.shape[0] != rows:
            raise fault(f"{group.name}/{q}", f"has {y.shape[0]} rows, but {group.name}/{first} "
                                             f"has {rows}")
    absent = {q for q in ("d", "v", "a") if q not in stored}
    for q in absent:
        stored[q] = np.full((rows, n_t), np.nan)
    return Response(**stored), absent


def _read_time(f: h5py.File, case: str) -> NDArray[np.float64]:
    if f"responses/{case}/time" in f:
        return read_array(f[f"responses/{case}"], "time", 1)
    if f"loads/{case}/time" in f:
        return read_array(f[f"loads/{case}"], "time", 1)
    raise fault(f"/responses/{case}", "has no sample times (time or /loads/<case>/time)")


def _write_labels(
    f: h5py.File, component: CraigBampton | None, outputs: NDArray[np.int64] | None,
    output_labels: Sequence[str] = (),
) -> None:
    """A result's row labels: ``/recovery/<name>/{@on, labels}``, ``/component_labels``,
    ``/outputs`` and ``/output_labels`` (what :func:`read_response_labels` reads)."""
    if component is not None:
        for name, rec in component.recovery.items():
            sub = f.create_group(f"recovery/{name}")
            sub.attrs["on"] = rec.on
            write_labels(sub, "labels", tuple(rec.labels))
        write_labels(f, "component_labels", component_coordinate_labels(component))
    if outputs is not None and np.size(outputs):
        f.create_dataset("outputs", data=np.asarray(outputs, dtype=np.int64))
        _write_output_labels(f, outputs, output_labels)


def _write_output_labels(f: h5py.File, outputs: NDArray[np.int64],
                         output_labels: Sequence[str]) -> None:
    """``/output_labels``: one per output DOF (``"grid 8 T1"``), where known."""
    if output_labels and len(output_labels) == np.size(outputs):
        write_labels(f, "output_labels", tuple(output_labels))


def read_response_labels(path: str | Path) -> ResponseLabels:
    """The row labels of every response group of a CLA package or a reanalysis result.

    A package's come from its ``/component`` and ``/outputs``; a result's from
    ``/recovery/<name>/{@on, labels}``, ``/component_labels`` and ``/outputs``. Groups the file
    says nothing about get ``"row k"`` labels (:meth:`ResponseLabels.of`).
    """
    with open_input(path) as f:
        outputs = read_optional_array(f, "outputs", 1, "i")
        output_labels = read_labels(f, "output_labels")
        sources = {f"outputs/{q}": ("/output_labels", len(output_labels))
                   for q in ("d", "v", "a") if output_labels}
        if "component" in f:
            component = read_cb_group(require_group(f, "component"))
            _warn_unmatched(f, path, sources)
            return response_labels(component, outputs, output_labels)
        base = response_labels(None, outputs, output_labels)
        labels = dict(base.labels)
        on: dict[str, RecoveryOn] = {}
        for name, sub in subgroups(f, "recovery").items():
            value = str(read_attribute(sub, "on"))
            if value not in RECOVERY_ON:
                raise fault(f"{sub.name}/@on", f"is {value!r}; expected 'd', 'v', 'a' or 'ad'")
            on[name] = value
            names = read_labels(sub, "labels")
            if names:
                labels[f"recovery/{name}"] = names
                sources[f"recovery/{name}"] = (f"{sub.name}/labels", len(names))
        coordinates = read_labels(f, "component_labels")
        if coordinates:
            for q in ("d", "v", "a"):
                labels[f"component/{q}"] = coordinates
                sources[f"component/{q}"] = ("/component_labels", len(coordinates))
        _warn_unmatched(f, path, sources)
        return ResponseLabels(labels=labels, on=on)


class LabelWarning(UserWarning):
    """A file's row labels do not match its rows: the rows are labelled ``row k`` instead."""


def _warn_unmatched(f: h5py.File, path: str | Path, sources: Mapping[str, tuple[str, int]]
                    ) -> None:
    """Warn, once per labels dataset, where its count differs from the rows of a response
    group it labels (``sources``: group -> (labels dataset, count))."""
    warned: set[str] = set()
    for case in f["responses"] if isinstance(f.get("responses"), h5py.Group) else {}:
        for group, (where, count) in sources.items():
            node = f.get(f"responses/{case}/{group}")
            rows = node.shape[0] if isinstance(node, h5py.Dataset) and node.ndim else count
            if rows != count and where not in warned:
                warned.add(where)
                warnings.warn(LabelWarning(f"{path}:{where}: has {count} labels for the {rows} "
                                           f"rows of /responses/{case}/{group}; its rows are "
                                           "labelled 'row k' instead"), stacklevel=3)


@dataclass(frozen=True, eq=False, kw_only=True)
class FileSummary(Value):
    """What a response file says about itself: its kind, method, provenance and trust.

    Attributes
    ----------
    kind : {"package", "result"}
        A CLA package (it holds ``/component``) or a reanalysis result.
    method, damping : str
        The reanalysis method and damping rule (``""`` for a package).
    recla_version : str
        The version that wrote the file (``""`` if unknown).
    inputs : mapping of role to (file name, SHA-256)
        The provenance attributes ``<role>_file`` and ``<role>_sha256``.
    trust : mapping of str to str
        ``verdict``, ``estimate`` and ``explanation`` of ``/trust`` (empty without it).
    """

    kind: Literal["package", "result"]
    method: str = ""
    damping: str = ""
    recla_version: str = ""
    inputs: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    trust: Mapping[str, str] = field(default_factory=dict)


def read_summary(path: str | Path) -> FileSummary:
    """The :class:`FileSummary` of a CLA package or a reanalysis result."""
    with open_input(path) as f:
        attrs = {key: _text(value) for key, value in f.attrs.items()}
        roles = sorted(key[: -len("_file")] for key in attrs if key.endswith("_file"))
        inputs = {role: (attrs[f"{role}_file"], attrs.get(f"{role}_sha256", ""))
                  for role in roles}
        trust = {}
        if "trust" in f:
            group = require_group(f, "trust")
            trust = {key: _text(group.attrs[key]) for key in ("verdict", "estimate",
                                                              "explanation")
                     if key in group.attrs}
        return FileSummary(
            kind="package" if "component" in f else "result",
            method=attrs.get("method", ""), damping=attrs.get("damping", ""),
            recla_version=attrs.get("recla_version", ""), inputs=inputs, trust=trust,
        )


def _text(value: object) -> str:
    if isinstance(value, bytes):
        return value.decode(errors="replace")
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    return str(value)


def read_responses(path: str | Path) -> dict[str, CaseResponse]:
    """Every load case's responses from a CLA package or a reanalysis result."""
    with open_input(path) as f:
        if "responses" not in f:
            raise fault("/responses", "is missing: the file holds no responses")
        if not subgroups(f, "responses"):
            raise fault("/responses", "holds no load case: the file holds no responses")
        out: dict[str, CaseResponse] = {}
        for case, group in subgroups(f, "responses").items():
            time = _read_time(f, case)
            empty = Response(d=np.zeros((0, time.size)), v=np.zeros((0, time.size)),
                             a=np.zeros((0, time.size)))
            parts, absent = {}, set()
            for part in ("component", "outputs"):
                if part not in group:
                    parts[part] = empty
                    continue
                parts[part], missing = _read_response_group(require_group(group, part),
                                                            time.size)
                absent |= {f"{part}/{q}" for q in missing}
            recovery = require_group(group, "recovery") if "recovery" in group else None
            recovered = {
                name: _read_history(recovery, name, time.size) for name in recovery or ()
            }
            out[case] = CaseResponse(
                time=time, component=parts["component"], outputs=parts["outputs"],
                recovered=recovered, absent=frozenset(absent),
            )
        return read_rigid(f, out)


# --------------------------------------------------------------------------- CLA package


def write_package(
    path: str | Path,
    package: ClaPackage,
    inputs: Provenance | None = None,
    component_file: str | Path | None = None,
    storage: Storage = "full",
    output_labels: Sequence[str] = (),
) -> None:
    """Write a CLA package (FORMATS.md), static modes and provenance included.

    ``/component`` is ``component_file`` copied whole (every dataset and attribute, also
    those recla does not read) when it is given, else written from ``package.component``.
    ``storage`` says which response groups are written (:data:`Storage`). ``output_labels``
    (one per output DOF, ``"grid 8 T1"``) are written as ``/output_labels``.
    """
    with atomic_output(path) as f:
        modes = f.create_group("modes")
        write_array(modes, "frequency_hz", package.frequency_hz)
        write_array(modes, "zeta", package.zeta)
        write_array(modes, "phi_component", package.phi_component)
        write_array(modes, "phi_outputs", package.phi_outputs)
        if package.n_static:
            write_array(modes, "static_component", package.static_component)
            write_array(modes, "static_outputs", package.static_outputs)
        write_array(f, "outputs", package.outputs, np.int64)
        _write_output_labels(f, package.outputs, output_labels)
        for name, load in package.loads.items():
            group = f.create_group(f"loads/{name}")
            write_array(group, "time", load.time)
            write_array(group, "modal_force", load.modal_force)
            group.attrs["initial"] = load.initial
            if package.n_static:
                write_array(group, "static_force", load.static_force)
        if component_file is None:
            write_cb_group(f.create_group("component"), package.component)
        else:
            _copy_whole(component_file, f.create_group("component"))
        write_residual(f, package)
        _write_responses(f, package.responses, storage)
        f.attrs["storage"] = storage
        stamp(f, inputs or {})


def _copy_whole(source: str | Path, group: h5py.Group) -> None:
    """Copy every object and root attribute of the HDF5 file ``source`` into ``group``."""
    with h5py.File(source, "r") as src:
        for name in src:
            src.copy(src[name], group)
        for key, value in src.attrs.items():
            group.attrs[key] = value


def read_package(path: str | Path) -> ClaPackage:
    """Read and check a CLA package: everything ``reanalyze`` needs (not the responses)."""
    with open_input(path) as f:
        component = read_cb_group(require_group(f, "component"))
        modes = require_group(f, "modes")
        frequency = read_array(modes, "frequency_hz", 1)
        n_j, n_c = frequency.size, component.n_c
        if np.any(frequency < 0) or np.any(np.diff(frequency) < 0):
            raise fault("/modes/frequency_hz", "must be non-negative and ascending")
        zeta = read_array(modes, "zeta", 1)
        require_shape(zeta, (n_j,), "/modes/zeta")
        require_damping_ratios(zeta, "/modes/zeta")
        phi_c = read_array(modes, "phi_component", 2)
        require_shape(phi_c, (n_c, n_j), "/modes/phi_component")
        outputs = read_array(f, "outputs", 1, "i") if "outputs" in f else np.zeros(0, np.int64)
        phi_o = read_array(modes, "phi_outputs", 2)
        require_shape(phi_o, (outputs.size, n_j), "/modes/phi_outputs")
        static_c = read_optional_array(modes, "static_component", 2)
        n_s = 0 if static_c is None else static_c.shape[1]
        if static_c is not None:
            require_shape(static_c, (n_c, None), "/modes/static_component")
            static_o = read_array(modes, "static_outputs", 2)
            require_shape(static_o, (outputs.size, n_s), "/modes/static_outputs")
        else:
            static_c, static_o = np.zeros((n_c, 0)), np.zeros((outputs.size, 0))
        loads: dict[str, ModalLoad] = {}
        require_group(f, "loads")
        if not subgroups(f, "loads"):
            raise fault("/loads", "holds no load case: a package needs at least one")
        for name, group in subgroups(f, "loads").items():
            where = f"/loads/{name}"
            time = read_array(group, "time", 1)
            check_time(time, f"{where}/time")
            force = read_array(group, "modal_force", 2)
            require_shape(force, (n_j, time.size), f"{where}/modal_force")
            static = read_optional_array(group, "static_force", 2)
            static = np.zeros((n_s, time.size)) if static is None else static
            require_shape(static, (n_s, time.size), f"{where}/static_force")
            loads[name] = ModalLoad(
                time=time, modal_force=force, static_force=static, initial=read_initial(group),
                residual_force=read_residual_force(group, where, n_c, time.size),
                residual_force_2=read_residual_force(group, where, n_c, time.size,
                                                     "residual_force_2"))
        residual = read_residual(f, n_c, outputs.size)
        return ClaPackage(
            frequency_hz=frequency,
            zeta=zeta,
            phi_component=phi_c,
            phi_outputs=phi_o,
            outputs=outputs,
            loads=loads,
            component=component,
            static_component=static_c,
            static_outputs=static_o,
            residual=residual,
        )


# --------------------------------------------------------------------------- result


def write_result(
    path: str | Path,
    result: Reanalysis,
    inputs: Provenance | None = None,
    trust: Trust | None = None,
    pairing: Pairing | None = None,
    storage: Storage = "full",
    component: CraigBampton | None = None,
    outputs: NDArray[np.int64] | None = None,
    output_labels: Sequence[str] = (),
    rigid_shapes_held: float = 0.0,
) -> None:
    """Write a reanalysis result: reduced frequencies, responses, method and provenance.

    With ``component`` (the changed one) and ``outputs`` (the package's main-structure output
    DOFs, labelled ``output_labels``) the file also holds the row labels of its groups
    (:func:`read_response_labels`). ``/@method`` is the method asked for; for ``auto``,
    ``/@chosen_method`` names the method it ran (read both with :func:`read_method`).

    With ``trust``, ``/trust`` holds the indicator: attributes ``verdict``, ``estimate``,
    ``explanation``, ``coarser_modes`` and ``load_above``, and per case and group
    (``labels``, ``"case/group"``) the datasets ``spread``, ``truncation``,
    ``extrapolation``, ``tail`` and ``estimate``. With
    ``pairing``, ``/pairing`` holds ``order``, ``sign`` and ``mac`` (slot k holds the changed
    mode ``order[k]`` times ``sign[k]``) and the attribute ``threshold``. A non-zero
    ``rigid_shapes_held`` (how far the package's rigid-body modes were from rigid where the
    methods held them rigid, :func:`recla.cla.rigid_shapes.rigid_shapes`) is recorded as
    ``/@rigid_shapes_held``.
    """
    with atomic_output(path) as f:
        write_array(f, "modes/frequency_hz", result.frequency_hz)
        _write_responses(f, result.responses, storage)
        f.attrs["storage"] = storage
        f.attrs["method"] = result.method
        if result.chosen_method is not None:
            f.attrs["chosen_method"] = result.chosen_method
        if result.basis in RESIDUAL_ENRICHED:
            f.attrs["residual_forced"] = result.residual_forced
        if rigid_shapes_held:
            f.attrs["rigid_shapes_held"] = rigid_shapes_held
        f.attrs["damping"] = result.damping
        _write_labels(f, component, outputs, output_labels)
        if trust is not None:
            group = f.create_group("trust")
            group.attrs["verdict"] = trust.verdict
            group.attrs["estimate"] = trust.estimate
            group.attrs["explanation"] = trust.explain()
            group.attrs["coarser_modes"] = trust.coarser_modes
            group.attrs["load_above"] = trust.load_above
            write_labels(group, "labels", tuple(f"{r.case}/{r.group}" for r in trust.rows))
            for name in ("spread", "truncation", "extrapolation", "tail", "estimate"):
                group.create_dataset(
                    name, data=np.array([getattr(r, name) for r in trust.rows], dtype=float)
                )
        if pairing is not None:
            group = f.create_group("pairing")
            write_array(group, "order", pairing.order, np.int64)
            write_array(group, "sign", pairing.sign.astype(float))
            write_array(group, "mac", pairing.mac)
            group.attrs["threshold"] = pairing.threshold
        stamp(f, inputs or {})


def read_method(path: str | Path) -> tuple[str, str]:
    """A result's ``(method, chosen_method)``; the two are equal unless the method is
    ``auto``."""
    with open_input(path) as f:
        if "method" not in f.attrs:
            raise fault("/@method", "is missing: the file is not a reanalysis result")
        method = str(f.attrs["method"])
        return method, str(f.attrs.get("chosen_method", method))
