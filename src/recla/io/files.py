"""Readers and writers for the files of FORMATS.md.

=================  =========================  ============================================
file               reader                     writer
=================  =========================  ============================================
FE component       :func:`read_fe_component`  :func:`write_fe_component`
component (CB)     :func:`read_component`     :func:`write_component`
main structure     :func:`read_main`          :func:`write_main`
CLA package        :func:`read_package`       :func:`write_package`
reanalysis result  :func:`read_responses`     :func:`write_result`
=================  =========================  ============================================

Readers validate everything they return (the model checks of the numerical modules run inside
the open file, so their errors name it). Writers are atomic. Extensions to the contract, all
optional: ``/output_labels`` in the FE file; ``/modes/static_component``,
``/modes/static_outputs`` and ``/loads/<case>/static_force`` (static modes, written when every
mode is kept); ``/residual/{flexibility,mass,outputs}`` (the truncation's residual vectors,
:mod:`recla.residual`); ``/responses/<case>/time``; provenance attributes on ``/``; and in a
result, ``/trust`` (:mod:`recla.trust`) and ``/pairing`` (:mod:`recla.pairing`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import NDArray

from recla import __version__
from recla.checks import (
    InputError,
    as_dense,
    require_indices,
    require_shape,
    require_structural_pair,
)
from recla.cla import ClaPackage, ModalLoad
from recla.coupling import LoadCase, MainStructure, check_main_structure, check_time
from recla.craig_bampton import CraigBampton, FEComponent, Recovery, check_craig_bampton
from recla.integrate import Response
from recla.io.hdf5 import (
    atomic_output,
    open_input,
    read_array,
    read_attribute,
    read_labels,
    read_matrix,
    read_optional_array,
    require_group,
    sha256,
    subgroups,
    write_labels,
    write_matrix,
)
from recla.pairing import Pairing
from recla.reanalysis import Reanalysis
from recla.recovery import CaseResponse
from recla.residual import ResidualFlexibility
from recla.trust import Trust

Provenance = Mapping[str, str | Path]
"""Input files by role, e.g. ``{"main": "lv.h5", "component": "sc.h5"}``."""


def _stamp(handle: h5py.File, inputs: Provenance) -> None:
    handle.attrs["recla_version"] = __version__
    for role, path in inputs.items():
        handle.attrs[f"{role}_file"] = Path(path).name
        handle.attrs[f"{role}_sha256"] = sha256(path)


def _integer(value: Any, where: str) -> int:
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise InputError(where, f"is {value!r}, expected an integer")
    return int(value)


def _float(value: Any, where: str) -> float:
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
        raise InputError(where, f"is {value!r}, expected a number")
    return float(value)


# --------------------------------------------------------------------------- FE component


def read_fe_component(path: str | Path) -> FEComponent:
    """Read an FE component file (the physical model before reduction)."""
    with open_input(path) as f:
        M, K = read_matrix(f, "M"), read_matrix(f, "K")
        n = require_structural_pair(M, K, "")
        boundary = read_array(f, "boundary", 1, "i")
        require_indices(boundary, n, "/boundary")
        outputs = read_optional_array(f, "outputs", 1, "i")
        outputs = np.zeros(0, dtype=np.int64) if outputs is None else outputs
        require_indices(outputs, n, "/outputs")
        fe = FEComponent(M, K, boundary, outputs, read_labels(f, "output_labels"))
        if fe.output_labels and len(fe.output_labels) != fe.outputs.size:
            count = f"{len(fe.output_labels)} labels for {fe.outputs.size} outputs"
            raise InputError("/output_labels", f"has {count}")
    return fe


def write_fe_component(path: str | Path, fe: FEComponent) -> None:
    """Write an FE component file."""
    with atomic_output(path) as f:
        write_matrix(f, "M", fe.M)
        write_matrix(f, "K", fe.K)
        f.create_dataset("boundary", data=np.asarray(fe.boundary, dtype=np.int64))
        if fe.outputs.size:
            f.create_dataset("outputs", data=np.asarray(fe.outputs, dtype=np.int64))
        write_labels(f, "output_labels", fe.output_labels)


# --------------------------------------------------------------------------- component


def _read_cb(group: h5py.Group) -> CraigBampton:
    where = group.name.rstrip("/")
    M, K = as_dense(read_matrix(group, "M")), as_dense(read_matrix(group, "K"))
    n_i = _integer(read_attribute(group, "n_modes"), f"{where}/@n_modes")
    zeta = read_optional_array(group, "zeta", 1)
    recovery: dict[str, Recovery] = {}
    for name, sub in subgroups(group, "recovery").items():
        on = str(read_attribute(sub, "on"))
        recovery[name] = Recovery(read_array(sub, "matrix", 2), on, read_labels(sub, "labels"))  # type: ignore[arg-type]
    cb = CraigBampton(M, K, n_i, np.zeros(max(n_i, 0)) if zeta is None else zeta, recovery)
    check_craig_bampton(cb, where)
    return cb


def _write_cb(group: h5py.Group, cb: CraigBampton) -> None:
    write_matrix(group, "M", cb.M)
    write_matrix(group, "K", cb.K)
    group.attrs["n_modes"] = np.int64(cb.n_modes)
    group.create_dataset("zeta", data=np.asarray(cb.zeta, dtype=np.float64))
    for name, rec in cb.recovery.items():
        sub = group.create_group(f"recovery/{name}")
        sub.create_dataset("matrix", data=np.asarray(rec.matrix, dtype=np.float64))
        sub.attrs["on"] = rec.on
        write_labels(sub, "labels", rec.labels)


def read_component(path: str | Path) -> CraigBampton:
    """Read and check a component (Craig-Bampton) file."""
    with open_input(path) as f:
        return _read_cb(f)


def write_component(path: str | Path, cb: CraigBampton, inputs: Provenance | None = None) -> None:
    """Write a component (Craig-Bampton) file."""
    with atomic_output(path) as f:
        _write_cb(f, cb)
        _stamp(f, inputs or {})


# --------------------------------------------------------------------------- main structure


def read_main(path: str | Path) -> MainStructure:
    """Read and check a main-structure file with its load cases."""
    with open_input(path) as f:
        outputs = read_optional_array(f, "outputs", 1, "i")
        loads: dict[str, LoadCase] = {}
        for name, group in subgroups(f, "loads").items():
            loads[name] = LoadCase(
                read_array(group, "time", 1),
                read_array(group, "dofs", 1, "i"),
                read_array(group, "force", 2),
            )
        zeta = _float(read_attribute(f, "zeta", 0.0), "/@zeta")
        main = MainStructure(
            read_matrix(f, "M"),
            read_matrix(f, "K"),
            read_array(f, "boundary", 1, "i"),
            zeta,
            np.zeros(0, dtype=np.int64) if outputs is None else outputs,
            loads,
        )
        check_main_structure(main, "")
    return main


def write_main(path: str | Path, main: MainStructure) -> None:
    """Write a main-structure file."""
    with atomic_output(path) as f:
        write_matrix(f, "M", main.M)
        write_matrix(f, "K", main.K)
        f.create_dataset("boundary", data=np.asarray(main.boundary, dtype=np.int64))
        f.attrs["zeta"] = float(main.zeta)
        if main.outputs.size:
            f.create_dataset("outputs", data=np.asarray(main.outputs, dtype=np.int64))
        for name, case in main.loads.items():
            group = f.create_group(f"loads/{name}")
            group.create_dataset("time", data=np.asarray(case.time, dtype=np.float64))
            group.create_dataset("dofs", data=np.asarray(case.dofs, dtype=np.int64))
            group.create_dataset("force", data=np.asarray(case.force, dtype=np.float64))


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
    return Response(*(_read_history(group, q, n_t) for q in ("d", "v", "a")))


def _read_time(f: h5py.File, case: str) -> NDArray[np.float64]:
    if f"responses/{case}/time" in f:
        return read_array(f[f"responses/{case}"], "time", 1)
    if f"loads/{case}/time" in f:
        return read_array(f[f"loads/{case}"], "time", 1)
    raise InputError(f"/responses/{case}", "has no sample times (time or /loads/<case>/time)")


def read_responses(path: str | Path) -> dict[str, CaseResponse]:
    """Every load case's responses from a CLA package or a reanalysis result."""
    with open_input(path) as f:
        if "responses" not in f:
            raise InputError("/responses", "is missing: the file holds no responses")
        out: dict[str, CaseResponse] = {}
        for case, group in subgroups(f, "responses").items():
            time = _read_time(f, case)
            empty = Response(*(np.zeros((0, time.size)) for _ in range(3)))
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
            out[case] = CaseResponse(time, parts["component"], parts["outputs"], recovered)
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
            _write_cb(f.create_group("component"), package.component)
        else:
            _copy_whole(component_file, f.create_group("component"))
        if package.residual is not None:
            residual = f.create_group("residual")
            residual.create_dataset("flexibility", data=package.residual.flexibility)
            residual.create_dataset("mass", data=package.residual.mass)
            residual.create_dataset("outputs", data=package.residual.outputs)
        _write_responses(f, package.responses)
        _stamp(f, inputs or {})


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
        require_semidefinite_block(A, f"/residual/{name}")
    return ResidualFlexibility(*blocks)


def require_semidefinite_block(A: NDArray[np.float64], where: str) -> None:
    """Raise InputError unless ``A`` is symmetric positive semidefinite (to roundoff)."""
    scale = max(float(np.abs(A).max(initial=0.0)), 1e-300)
    if np.abs(A - A.T).max(initial=0.0) > 1e-9 * scale:
        raise InputError(where, "is not symmetric")
    if A.size and np.linalg.eigvalsh((A + A.T) / 2).min() < -1e-9 * scale:
        raise InputError(where, "is not positive semidefinite")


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
        component = _read_cb(require_group(f, "component"))
        modes = require_group(f, "modes")
        frequency = read_array(modes, "frequency_hz", 1)
        n_j, n_c = frequency.size, component.n_c
        if np.any(frequency < 0) or np.any(np.diff(frequency) < 0):
            raise InputError("/modes/frequency_hz", "must be non-negative and ascending")
        zeta = read_array(modes, "zeta", 1)
        require_shape(zeta, (n_j,), "/modes/zeta")
        if np.any(zeta < 0):
            raise InputError("/modes/zeta", "has negative damping ratios")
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
            loads[name] = ModalLoad(time, force, static)
        residual = _read_residual(f, n_c, outputs.size)
        return ClaPackage(
            frequency,
            zeta,
            phi_c,
            phi_o,
            outputs,
            loads,
            component,
            {},
            static_c,
            static_o,
            residual,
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

    With ``trust``, ``/trust`` holds the indicator: attributes ``verdict``, ``estimate``,
    ``explanation`` and ``coarser_modes``, and per case and group (``labels``,
    ``"case/group"``) the datasets ``spread``, ``truncation`` and ``estimate``. With
    ``pairing``, ``/pairing`` holds ``order``, ``sign`` and ``mac`` (slot k holds the changed
    mode ``order[k]`` times ``sign[k]``) and the attribute ``threshold``.
    """
    with atomic_output(path) as f:
        f.create_dataset("modes/frequency_hz", data=result.frequency_hz)
        _write_responses(f, result.responses)
        f.attrs["method"] = result.method
        f.attrs["damping"] = result.damping
        if trust is not None:
            group = f.create_group("trust")
            group.attrs["verdict"] = trust.verdict
            group.attrs["estimate"] = trust.estimate
            group.attrs["explanation"] = trust.explain()
            group.attrs["coarser_modes"] = trust.coarser_modes
            write_labels(group, "labels", tuple(f"{r.case}/{r.group}" for r in trust.rows))
            for name in ("spread", "truncation", "estimate"):
                group.create_dataset(
                    name, data=np.array([getattr(r, name) for r in trust.rows], dtype=float)
                )
        if pairing is not None:
            group = f.create_group("pairing")
            group.create_dataset("order", data=pairing.order)
            group.create_dataset("sign", data=pairing.sign.astype(float))
            group.create_dataset("mac", data=pairing.mac)
            group.attrs["threshold"] = pairing.threshold
        _stamp(f, inputs or {})
