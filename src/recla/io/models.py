"""Readers and writers of the model files of FORMATS.md: FE component, component, main.

=================  =========================  ============================================
file               reader                     writer
=================  =========================  ============================================
FE component       :func:`read_fe_component`  :func:`write_fe_component`
component (CB)     :func:`read_component`     :func:`write_component`
main structure     :func:`read_main`          :func:`write_main`
=================  =========================  ============================================

Readers validate everything they return: the model checks of the numerical modules run inside
the open file, so their errors name it and the dataset. Writers are atomic, and large
datasets are chunked and compressed (:func:`recla.io.hdf5.write_array`). Extensions to the
contract, all optional: ``/output_labels``, ``/xyz`` and ``/dof_components`` in the FE file;
``/boundary_ids``, ``/boundary_xyz``, ``/boundary_frames`` and ``/@units`` in a component
file, and recovery items on accelerations and displacements together (``@on = "ad"``,
``matrix_a`` and ``matrix_d``); ``/dof_ids``, ``/@units`` and ``/loads/<case>/@initial`` in
a main-structure file.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
from numpy.typing import NDArray

from recla.checks import (
    as_dense,
    fault,
    require_indices,
    require_shape,
    require_structural_pair,
)
from recla.cla.coupling import LoadCase, MainStructure, check_main_structure
from recla.cms.component import (
    BoundaryGeometry,
    CraigBampton,
    FEComponent,
    Recovery,
    check_craig_bampton,
    modal_extent,
)
from recla.dynamics.response import INITIAL, Initial
from recla.errors import InputError, inside
from recla.io.hdf5 import (
    Provenance,
    as_float,
    as_integer,
    atomic_output,
    open_input,
    read_array,
    read_attribute,
    read_labels,
    read_matrix,
    read_optional_array,
    stamp,
    subgroups,
    write_array,
    write_labels,
    write_matrix,
)

# --------------------------------------------------------------------------- file kinds

KIND_NAMES = {
    "fe": "an FE component file",
    "component": "a component (Craig-Bampton) file",
    "main": "a main-structure file",
    "package": "a CLA package",
    "result": "a reanalysis result",
}


def file_kind(f: h5py.File) -> str | None:
    """Which file of the contract ``f`` looks like, from the nodes only that kind has (None:
    none of them). Readers use it to say that a file was given in the wrong role."""
    if "modes" in f and "component" in f:
        return "package"
    if "method" in f.attrs and "responses" in f:
        return "result"
    if "n_modes" in f.attrs:
        return "component"
    if "loads" in f:
        return "main"
    if "boundary" in f:
        return "fe"
    return None


def require_kind(f: h5py.File, kind: str) -> None:
    """Raise InputError (the whole file) if ``f`` is recognisably another kind of file.

    A main-structure file without load cases has exactly the nodes of an FE file, so a main
    reader takes an FE-looking file for a main structure (and finds no load case later).
    """
    found = file_kind(f)
    if found is not None and found != kind and not (kind == "main" and found == "fe"):
        raise InputError(f"is {KIND_NAMES[found]}, not {KIND_NAMES[kind]}")


# --------------------------------------------------------------------------- FE component


def read_fe_component(path: str | Path) -> FEComponent:
    """Read an FE component file (the physical model before reduction)."""
    with open_input(path) as f:
        require_kind(f, "fe")
        M, K = read_matrix(f, "M"), read_matrix(f, "K")
        n = require_structural_pair(M, K)
        boundary = read_array(f, "boundary", 1, "i")
        require_indices(boundary, n, "/boundary")
        if boundary.size == 0:
            raise fault("/boundary", "is empty: a component needs boundary DOFs to be coupled")
        outputs = read_optional_array(f, "outputs", 1, "i")
        outputs = np.zeros(0, dtype=np.int64) if outputs is None else outputs
        require_indices(outputs, n, "/outputs")
        xyz, components = _read_xyz(f, n)
        return FEComponent(
            M=M, K=K, boundary=boundary, outputs=outputs,
            output_labels=read_labels(f, "output_labels"), xyz=xyz, components=components,
        )


def _read_xyz(f: h5py.File, n: int) -> tuple[NDArray[np.float64] | None,
                                            NDArray[np.int64] | None]:
    """``/xyz`` per DOF with ``/dof_components``, or per node for 6 DOFs a node (formats.md)."""
    xyz = read_optional_array(f, "xyz", 2)
    components = read_optional_array(f, "dof_components", 1, "i")
    if xyz is None:
        if components is not None:
            raise fault("/dof_components", "is given without /xyz")
        return None, None
    if xyz.shape[1:] != (3,):
        raise fault("/xyz", f"has shape {xyz.shape}, expected (n_dofs, 3) or (n_nodes, 3)")
    if components is None:
        if 6 * xyz.shape[0] != n:
            raise fault("/xyz", f"has {xyz.shape[0]} rows: per node it needs 6 DOFs a node "
                                f"({n} / 6), per DOF it needs /dof_components")
        return np.repeat(xyz, 6, axis=0), np.tile(np.arange(1, 7, dtype=np.int64), xyz.shape[0])
    require_shape(xyz, (n, 3), "/xyz")
    require_shape(components, (n,), "/dof_components")
    return xyz, components


def write_fe_component(path: str | Path, fe: FEComponent) -> None:
    """Write an FE component file."""
    with atomic_output(path) as f:
        write_matrix(f, "M", fe.M)
        write_matrix(f, "K", fe.K)
        write_array(f, "boundary", fe.boundary, np.int64)
        if fe.outputs.size:
            write_array(f, "outputs", fe.outputs, np.int64)
        write_labels(f, "output_labels", fe.output_labels)
        if fe.xyz is not None and fe.components is not None:
            f.create_dataset("xyz", data=np.asarray(fe.xyz, dtype=np.float64))
            f.create_dataset("dof_components", data=np.asarray(fe.components, dtype=np.int64))


# --------------------------------------------------------------------------- component


def read_cb_group(group: h5py.Group) -> CraigBampton:
    """The Craig-Bampton model stored in ``group`` (a file's root or a package's
    ``/component``), checked; errors name datasets by their path in the file."""
    prefix = group.name.rstrip("/")
    M, K = as_dense(read_matrix(group, "M")), as_dense(read_matrix(group, "K"))
    n_i = as_integer(read_attribute(group, "n_modes"), f"{prefix}/@n_modes")
    zeta = read_optional_array(group, "zeta", 1)
    if zeta is not None and zeta.size != n_i and 0 <= n_i <= M.shape[0] == K.shape[0]:
        if modal_extent(M, K) == zeta.size:
            raise fault(f"{prefix}/@n_modes", f"is {n_i}, but {prefix}/zeta holds {zeta.size} "
                                              f"ratios and the matrices hold {zeta.size} "
                                              "fixed-interface modes")
    recovery: dict[str, Recovery] = {}
    for name, sub in subgroups(group, "recovery").items():
        on = str(read_attribute(sub, "on"))
        parts = ("matrix_a", "matrix_d") if on == "ad" else ("matrix",)
        matrices = {part: read_array(sub, part, 2) for part in parts}
        labels = read_labels(sub, "labels")
        with inside(sub.name):
            recovery[name] = Recovery(on=on, labels=labels, **matrices)  # type: ignore[arg-type]
    geometry = _read_geometry(group)
    with inside(prefix):
        cb = CraigBampton(
            M=M, K=K, n_modes=n_i, zeta=np.zeros(max(n_i, 0)) if zeta is None else zeta,
            recovery=recovery, geometry=geometry, units=read_units(group),
        )
        check_craig_bampton(cb)
    return cb


def read_units(group: h5py.Group) -> str | None:
    """The attribute ``units`` of ``group``, or None if absent."""
    if "units" not in group.attrs:
        return None
    value = read_attribute(group, "units")
    if not isinstance(value, str) or not value.strip():
        raise fault(f"{group.name.rstrip('/')}/@units", f"is {value!r}, expected a text")
    return value


def _read_geometry(group: h5py.Group) -> BoundaryGeometry | None:
    """``/boundary_ids`` with ``/boundary_xyz`` and ``/boundary_frames`` (all optional)."""
    ids = read_optional_array(group, "boundary_ids", 2, "i")
    if ids is None:
        return None
    prefix = group.name.rstrip("/")
    n_b = ids.shape[0]
    xyz = read_optional_array(group, "boundary_xyz", 2)
    frames = read_optional_array(group, "boundary_frames", 3)
    xyz = np.full((n_b, 3), np.nan) if xyz is None else xyz
    if frames is None:
        frames = np.broadcast_to(np.eye(3), (n_b, 3, 3)).copy()
    with inside(prefix):
        return BoundaryGeometry(ids=ids, xyz=xyz, frames=frames)


def write_cb_group(group: h5py.Group, cb: CraigBampton) -> None:
    """Write the Craig-Bampton model ``cb`` into ``group``."""
    write_matrix(group, "M", cb.M)
    write_matrix(group, "K", cb.K)
    group.attrs["n_modes"] = np.int64(cb.n_modes)
    write_array(group, "zeta", cb.zeta)
    for name, rec in cb.recovery.items():
        sub = group.create_group(f"recovery/{name}")
        for q, R in rec.terms.items():
            write_array(sub, f"matrix_{q}" if rec.on == "ad" else "matrix", R)
        sub.attrs["on"] = rec.on
        write_labels(sub, "labels", rec.labels)
    if cb.geometry is not None:
        write_array(group, "boundary_ids", cb.geometry.ids, np.int64)
        if np.all(np.isfinite(cb.geometry.xyz)):
            write_array(group, "boundary_xyz", cb.geometry.xyz)
        write_array(group, "boundary_frames", cb.geometry.frames)
    if cb.units:
        group.attrs["units"] = cb.units


def read_component(path: str | Path) -> CraigBampton:
    """Read and check a component (Craig-Bampton) file."""
    with open_input(path) as f:
        require_kind(f, "component")
        return read_cb_group(f)


def write_component(path: str | Path, cb: CraigBampton, inputs: Provenance | None = None) -> None:
    """Write a component (Craig-Bampton) file, with the provenance of its ``inputs``."""
    with atomic_output(path) as f:
        write_cb_group(f, cb)
        stamp(f, inputs or {})


# --------------------------------------------------------------------------- main structure


def read_initial(group: h5py.Group) -> Initial:
    """A load case's ``@initial`` (``"rest"`` when absent), checked."""
    value = read_attribute(group, "initial", "rest")
    if value not in INITIAL:
        raise fault(f"{group.name.rstrip('/')}/@initial",
                    f"is {value!r}; expected one of {', '.join(INITIAL)}")
    return value


def read_main(path: str | Path) -> MainStructure:
    """Read and check a main-structure file with its load cases."""
    with open_input(path) as f:
        require_kind(f, "main")
        outputs = read_optional_array(f, "outputs", 1, "i")
        loads: dict[str, LoadCase] = {}
        for name, group in subgroups(f, "loads").items():
            time, dofs = read_array(group, "time", 1), read_array(group, "dofs", 1, "i")
            force = read_array(group, "force", 2)
            with inside(group.name):
                loads[name] = LoadCase(time=time, dofs=dofs, force=force,
                                       initial=read_initial(group))
        main = MainStructure(
            M=read_matrix(f, "M"),
            K=read_matrix(f, "K"),
            boundary=read_array(f, "boundary", 1, "i"),
            zeta=as_float(read_attribute(f, "zeta", 0.0), "/@zeta"),
            outputs=np.zeros(0, dtype=np.int64) if outputs is None else outputs,
            loads=loads,
            dof_ids=read_optional_array(f, "dof_ids", 2, "i"),
            units=read_units(f),
        )
        check_main_structure(main)
    return main


def write_main(path: str | Path, main: MainStructure, inputs: Provenance | None = None) -> None:
    """Write a main-structure file, with the provenance of its ``inputs`` if given."""
    with atomic_output(path) as f:
        if inputs:
            stamp(f, inputs)
        write_matrix(f, "M", main.M)
        write_matrix(f, "K", main.K)
        write_array(f, "boundary", main.boundary, np.int64)
        f.attrs["zeta"] = float(main.zeta)
        if main.outputs.size:
            write_array(f, "outputs", main.outputs, np.int64)
        for name, case in main.loads.items():
            group = f.create_group(f"loads/{name}")
            write_array(group, "time", case.time)
            write_array(group, "dofs", case.dofs, np.int64)
            write_array(group, "force", case.force)
            group.attrs["initial"] = case.initial
        if main.dof_ids is not None:
            write_array(f, "dof_ids", main.dof_ids, np.int64)
        if main.units:
            f.attrs["units"] = main.units
