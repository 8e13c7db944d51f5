"""A package's residual vectors in its file: written with it, read back with it.

The vendor's residual flexibility (:mod:`recla.cla.residual`) is stored as three blocks of the
residual vectors ``X`` and, per load case, the load on them::

    /residual/flexibility              (n_c, n_c)  G = X[c], symmetric positive semidefinite
    /residual/mass                     (n_c, n_c)  X^T M X, symmetric positive semidefinite
    /residual/outputs                  (n_o, n_c)  X[o]
    /loads/<case>/residual_force       (n_c, n_t)  X^T F: the static displacement the dropped
                                                   modes give the component's coordinates

and, optionally, the second block ``X_2 = G_e M X`` (:class:`recla.cla.residual.SecondResidual`)::

    /residual/second/coupling          (n_c, n_c)  X^T M X_2 = X_2^T K X_2, semidefinite
    /residual/second/mass              (n_c, n_c)  X_2^T M X_2, semidefinite
    /residual/second/outputs           (n_o, n_c)  X_2[o]
    /loads/<case>/residual_force_2     (n_c, n_t)  X_2^T F

A package written before the residual forces were (or by a vendor who gives only ``G``) has
``/residual`` alone and reads with no residual forces: the methods then leave the residual
vectors unforced. Residual forces without ``/residual``, or on some load cases only, are
refused by :class:`recla.cla.package.ClaPackage`, naming the dataset; so are second residual
forces without ``/residual/second`` or without the first ones.
"""

from __future__ import annotations

import h5py
import numpy as np
from numpy.typing import NDArray

from recla.checks import require_semidefinite, require_shape, require_symmetric
from recla.cla.package import ClaPackage
from recla.cla.residual import ResidualFlexibility, SecondResidual
from recla.io.hdf5 import read_array, read_optional_array, require_group, write_array


def write_residual(f: h5py.File, package: ClaPackage) -> None:
    """Write ``/residual`` and each ``/loads/<case>/residual_force`` of ``package``, where
    it has them (the load groups exist already)."""
    if package.residual is None:
        return
    group = f.create_group("residual")
    write_array(group, "flexibility", package.residual.flexibility)
    write_array(group, "mass", package.residual.mass)
    write_array(group, "outputs", package.residual.outputs)
    second = package.residual.second
    if second is not None:
        inner = group.create_group("second")
        for key, A in (("coupling", second.coupling), ("mass", second.mass),
                       ("outputs", second.outputs)):
            write_array(inner, key, A)
    for name, load in package.loads.items():
        for key, force in (("residual_force", load.residual_force),
                           ("residual_force_2", load.residual_force_2)):
            if force is not None:
                write_array(f[f"loads/{name}"], key, force)


def read_residual(f: h5py.File, n_c: int, n_o: int) -> ResidualFlexibility | None:
    """``/residual``, checked: square symmetric semidefinite blocks of the right sizes."""
    if "residual" not in f:
        return None
    group = require_group(f, "residual")
    flexibility, mass, outputs = _read_blocks(group, ("flexibility", "mass", "outputs"), n_c, n_o)
    second = None
    if "second" in group:
        coupling, mass_2, outputs_2 = _read_blocks(require_group(group, "second"),
                                                   ("coupling", "mass", "outputs"), n_c, n_o)
        second = SecondResidual(coupling=coupling, mass=mass_2, outputs=outputs_2)
    return ResidualFlexibility(flexibility=flexibility, mass=mass, outputs=outputs,
                               second=second)


def _read_blocks(group: h5py.Group, names: tuple[str, str, str], n_c: int,
                 n_o: int) -> list[NDArray[np.float64]]:
    """Two square symmetric semidefinite blocks (n_c, n_c) and one (n_o, n_c), checked."""
    blocks = []
    for k, name in enumerate(names):
        A = read_array(group, name, 2)
        where = f"{group.name}/{name}"
        require_shape(A, (n_o, n_c) if k == 2 else (n_c, n_c), where)
        if k < 2:
            require_symmetric(A, where)
            require_semidefinite(A, where)
        blocks.append(A)
    return blocks


def read_residual_force(group: h5py.Group, where: str, n_c: int, n_t: int,
                        name: str = "residual_force") -> NDArray[np.float64] | None:
    """A load case's ``residual_force`` (or ``residual_force_2``) (n_c, n_t), checked, or
    None if it has none."""
    force = read_optional_array(group, name, 2)
    if force is not None:
        require_shape(force, (n_c, n_t), f"{where}/{name}")
    return force
