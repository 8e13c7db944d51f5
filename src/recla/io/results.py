"""Readers and writers of the result files of FORMATS.md: the CLA package and a reanalysis.

=================  =========================  ============================================
file               reader                     writer
=================  =========================  ============================================
CLA package        :func:`read_package`       :func:`write_package`
responses          :func:`read_responses`     (in both writers)
reanalysis result  :func:`read_responses`     :func:`write_result`
=================  =========================  ============================================

Extensions to the contract, all optional: ``/modes/static_component``,
``/modes/static_outputs`` and ``/loads/<case>/static_force`` (static modes, written when every
mode is kept); ``/residual/{flexibility,mass,outputs}`` (the truncation's residual vectors,
:mod:`recla.cla.residual`); ``/responses/<case>/time``; provenance attributes on ``/``; and in
a result, ``/trust`` (:mod:`recla.reanalysis.trust`) and ``/pairing``
(:mod:`recla.reanalysis.pairing`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import h5py
import numpy as np
from numpy.typing import NDArray

from recla.checks import fault, require_semidefinite, require_shape, require_symmetric
from recla.cla.coupling import check_time
from recla.cla.package import ClaPackage, ModalLoad
from recla.cla.residual import ResidualFlexibility
from recla.cms.recovery import CaseResponse
from recla.dynamics.integrate import Response
from recla.io.hdf5 import (
    Provenance,
    atomic_output,
    open_input,
    read_array,
    read_optional_array,
    require_group,
    stamp,
    subgroups,
    write_labels,
)
from recla.io.models import read_cb_group, write_cb_group
from recla.reanalysis.pairing import Pairing
from recla.reanalysis.solve import Reanalysis
from recla.reanalysis.trust import Trust

# --------------------------------------------------------------------------- responses


def _write_responses(f: h5py.File, responses: Mapping[str, CaseResponse]) -> None:
    for case, response in responses.items():
        group = f.create_group(f"responses/{case}")
        group.create_dataset("time", data=response.time)
        for part in ("component", "outputs"):
            for q in ("d", "v", "a"):
                group.create_dataset(f"{part}/{q}", data=getattr(getattr(response, part), q))
        for name, y in response.recovered.items():
            group.create_dataset(f"recovery/{name}", data=y)


def _read_history(group: h5py.Group, name: str, n_t: int) -> NDArray[np.float64]:
    y = read_array(group, name, 2)
    require_shape(y, (None, n_t), f"{group.name}/{name}")
    return y


def _read_response_group(group: h5py.Group, n_t: int) -> Response:
    d, v, a = (_read_history(group, q, n_t) for q in ("d", "v", "a"))
    return Response(d=d, v=v, a=a)


def _read_time(f: h5py.File, case: str) -> NDArray[np.float64]:
    if f"responses/{case}/time" in f:
        return read_array(f[f"responses/{case}"], "time", 1)
    if f"loads/{case}/time" in f:
        return read_array(f[f"loads/{case}"], "time", 1)
    raise fault(f"/responses/{case}", "has no sample times (time or /loads/<case>/time)")


def read_responses(path: str | Path) -> dict[str, CaseResponse]:
    """Every load case's responses from a CLA package or a reanalysis result."""
    with open_input(path) as f:
        if "responses" not in f:
            raise fault("/responses", "is missing: the file holds no responses")
        out: dict[str, CaseResponse] = {}
        for case, group in subgroups(f, "responses").items():
            time = _read_time(f, case)
            empty = Response(d=np.zeros((0, time.size)), v=np.zeros((0, time.size)),
                             a=np.zeros((0, time.size)))
            parts = {
                part: _read_response_group(require_group(group, part), time.size)
                if part in group
                else empty
                for part in ("component", "outputs")
            }
            recovery = require_group(group, "recovery") if "recovery" in group else None
            recovered = {
                name: _read_history(recovery, name, time.size) for name in recovery or ()
            }
            out[case] = CaseResponse(
                time=time, component=parts["component"], outputs=parts["outputs"],
                recovered=recovered,
            )
    return out


# --------------------------------------------------------------------------- CLA package


def write_package(
    path: str | Path,
    package: ClaPackage,
    inputs: Provenance | None = None,
    component_file: str | Path | None = None,
) -> None:
    """Write a CLA package (FORMATS.md), static modes and provenance included.

    ``/component`` is ``component_file`` copied whole (every dataset and attribute, also
    those recla does not read) when it is given, else written from ``package.component``.
    """
    with atomic_output(path) as f:
        modes = f.create_group("modes")
        modes.create_dataset("frequency_hz", data=package.frequency_hz)
        modes.create_dataset("zeta", data=package.zeta)
        modes.create_dataset("phi_component", data=package.phi_component)
        modes.create_dataset("phi_outputs", data=package.phi_outputs)
        if package.n_static:
            modes.create_dataset("static_component", data=package.static_component)
            modes.create_dataset("static_outputs", data=package.static_outputs)
        f.create_dataset("outputs", data=package.outputs)
        for name, load in package.loads.items():
            group = f.create_group(f"loads/{name}")
            group.create_dataset("time", data=load.time)
            group.create_dataset("modal_force", data=load.modal_force)
            if package.n_static:
                group.create_dataset("static_force", data=load.static_force)
        if component_file is None:
            write_cb_group(f.create_group("component"), package.component)
        else:
            _copy_whole(component_file, f.create_group("component"))
        if package.residual is not None:
            residual = f.create_group("residual")
            residual.create_dataset("flexibility", data=package.residual.flexibility)
            residual.create_dataset("mass", data=package.residual.mass)
            residual.create_dataset("outputs", data=package.residual.outputs)
        _write_responses(f, package.responses)
        stamp(f, inputs or {})


def _read_residual(f: h5py.File, n_c: int, n_o: int) -> ResidualFlexibility | None:
    """``/residual``, checked: square symmetric semidefinite blocks of the right sizes."""
    if "residual" not in f:
        return None
    group = require_group(f, "residual")
    blocks = []
    for name, shape in (("flexibility", (n_c, n_c)), ("mass", (n_c, n_c)), ("outputs", (n_o, n_c))):
        A = read_array(group, name, 2)
        require_shape(A, shape, f"/residual/{name}")
        blocks.append(A)
    for name, A in zip(("flexibility", "mass"), blocks, strict=False):
        require_symmetric(A, f"/residual/{name}")
        require_semidefinite(A, f"/residual/{name}")
    flexibility, mass, outputs = blocks
    return ResidualFlexibility(flexibility=flexibility, mass=mass, outputs=outputs)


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
        if np.any(zeta < 0):
            raise fault("/modes/zeta", "has negative damping ratios")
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
        for name, group in subgroups(f, "loads").items():
            where = f"/loads/{name}"
            time = read_array(group, "time", 1)
            check_time(time, f"{where}/time")
            force = read_array(group, "modal_force", 2)
            require_shape(force, (n_j, time.size), f"{where}/modal_force")
            static = read_optional_array(group, "static_force", 2)
            static = np.zeros((n_s, time.size)) if static is None else static
            require_shape(static, (n_s, time.size), f"{where}/static_force")
            loads[name] = ModalLoad(time=time, modal_force=force, static_force=static)
        residual = _read_residual(f, n_c, outputs.size)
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
) -> None:
    """Write a reanalysis result: reduced frequencies, responses, method and provenance.

    ``/@method`` is the method asked for; for ``auto``, ``/@chosen_method`` names the method
    it ran (read both with :func:`read_method`).

    With ``trust``, ``/trust`` holds the indicator: attributes ``verdict``, ``estimate``,
    ``explanation``, ``coarser_modes`` and ``load_above``, and per case and group
    (``labels``, ``"case/group"``) the datasets ``spread``, ``truncation``, ``tail`` and
    ``estimate``. With
    ``pairing``, ``/pairing`` holds ``order``, ``sign`` and ``mac`` (slot k holds the changed
    mode ``order[k]`` times ``sign[k]``) and the attribute ``threshold``.
    """
    with atomic_output(path) as f:
        f.create_dataset("modes/frequency_hz", data=result.frequency_hz)
        _write_responses(f, result.responses)
        f.attrs["method"] = result.method
        if result.chosen_method is not None:
            f.attrs["chosen_method"] = result.chosen_method
        f.attrs["damping"] = result.damping
        if trust is not None:
            group = f.create_group("trust")
            group.attrs["verdict"] = trust.verdict
            group.attrs["estimate"] = trust.estimate
            group.attrs["explanation"] = trust.explain()
            group.attrs["coarser_modes"] = trust.coarser_modes
            group.attrs["load_above"] = trust.load_above
            write_labels(group, "labels", tuple(f"{r.case}/{r.group}" for r in trust.rows))
            for name in ("spread", "truncation", "tail", "estimate"):
                group.create_dataset(
                    name, data=np.array([getattr(r, name) for r in trust.rows], dtype=float)
                )
        if pairing is not None:
            group = f.create_group("pairing")
            group.create_dataset("order", data=pairing.order)
            group.create_dataset("sign", data=pairing.sign.astype(float))
            group.create_dataset("mac", data=pairing.mac)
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
