"""Readers and writers of the model files of FORMATS.md: FE component, component, main.

=================  =========================  ============================================
file               reader                     writer
=================  =========================  ============================================
FE component       :func:`read_fe_component`  :func:`write_fe_component`
component (CB)     :func:`read_component`     :func:`write_component`
main structure     :func:`read_main`          :func:`write_main`
=================  =========================  ============================================

Readers validate everything they return: the model checks of the numerical modules run inside
the open file, so their errors name it and the dataset. Writers are atomic. Extension to the
contract: ``/output_labels``, ``/xyz`` and ``/dof_components`` in the FE file, and recovery
items on accelerations and displacements together (``@on = "ad"``, ``matrix_a`` and
``matrix_d``) in a component.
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
from recla.cms.component import CraigBampton, FEComponent, Recovery, check_craig_bampton
from recla.errors import inside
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
    write_labels,
    write_matrix,
)

# --------------------------------------------------------------------------- FE component


def read_fe_component(path: str | Path) -> FEComponent:
    """Read an FE component file (the physical model before reduction)."""
    with open_input(path) as f:
        M, K = read_matrix(f, "M"), read_matrix(f, "K")
        n = require_structural_pair(M, K)
        boundary = read_array(f, "boundary", 1, "i")
        require_indices(boundary, n, "/boundary")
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
        f.create_dataset("boundary", data=np.asarray(fe.boundary, dtype=np.int64))
        if fe.outputs.size:
            f.create_dataset("outputs", data=np.asarray(fe.outputs, dtype=np.int64))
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
    recovery: dict[str, Recovery] = {}
    for name, sub in subgroups(group, "recovery").items():
        on = str(read_attribute(sub, "on"))
        parts = ("matrix_a", "matrix_d") if on == "ad" else ("matrix",)
        matrices = {part: read_array(sub, part, 2) for part in parts}
        labels = read_labels(sub, "labels")
        with inside(sub.name):
            recovery[name] = Recovery(on=on, labels=labels, **matrices)  # type: ignore[arg-type]
    with inside(prefix):
        cb = CraigBampton(
            M=M, K=K, n_modes=n_i, zeta=np.zeros(max(n_i, 0)) if zeta is None else zeta,
            recovery=recovery,
        )
        check_craig_bampton(cb)
    return cb


def write_cb_group(group: h5py.Group, cb: CraigBampton) -> None:
    """Write the Craig-Bampton model ``cb`` into ``group``."""
    write_matrix(group, "M", cb.M)
    write_matrix(group, "K", cb.K)
    group.attrs["n_modes"] = np.int64(cb.n_modes)
    group.create_dataset("zeta", data=np.asarray(cb.zeta, dtype=np.float64))
    for name, rec in cb.recovery.items():
        sub = group.create_group(f"recovery/{name}")
        for q, R in rec.terms.items():
            part = f"matrix_{q}" if rec.on == "ad" else "matrix"
            sub.create_dataset(part, data=np.asarray(R, dtype=np.float64))
        sub.attrs["on"] = rec.on
        write_labels(sub, "labels", rec.labels)


def read_component(path: str | Path) -> CraigBampton:
    """Read and check a component (Craig-Bampton) file."""
    with open_input(path) as f:
        return read_cb_group(f)


def write_component(path: str | Path, cb: CraigBampton, inputs: Provenance | None = None) -> None:
    """Write a component (Craig-Bampton) file, with the provenance of its ``inputs``."""
    with atomic_output(path) as f:
        write_cb_group(f, cb)
        stamp(f, inputs or {})


# --------------------------------------------------------------------------- main structure


def read_main(path: str | Path) -> MainStructure:
    """Read and check a main-structure file with its load cases."""
    with open_input(path) as f:
        outputs = read_optional_array(f, "outputs", 1, "i")
        loads: dict[str, LoadCase] = {}
        for name, group in subgroups(f, "loads").items():
            time, dofs = read_array(group, "time", 1), read_array(group, "dofs", 1, "i")
            force = read_array(group, "force", 2)
            with inside(group.name):
                loads[name] = LoadCase(time=time, dofs=dofs, force=force)
        main = MainStructure(
            M=read_matrix(f, "M"),
            K=read_matrix(f, "K"),
            boundary=read_array(f, "boundary", 1, "i"),
            zeta=as_float(read_attribute(f, "zeta", 0.0), "/@zeta"),
            outputs=np.zeros(0, dtype=np.int64) if outputs is None else outputs,
            loads=loads,
        )
        check_main_structure(main)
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
