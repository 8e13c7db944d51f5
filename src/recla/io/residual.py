"""A package's residual vectors in its file: written with it, read back with it.

The vendor's residual flexibility (:mod:`recla.cla.residual`) is stored as three blocks of the
residual vectors ``X`` and, per load case, the load on them::

    /residual/flexibility              (n_c, n_c)  G = X[c], symmetric positive semidefinite
    /residual/mass                     (n_c, n_c)  X^T M X, symmetric positive semidefinite
    /residual/outputs                  (n_o, n_c)  X[o]
    /loads/<case>/residual_force       (n_c, n_t)  X^T F: the static displacement the dropped
                                                   modes give the component's coordinates

A package written before the residual forces were (or by a vendor who gives only ``G``) has
``/residual`` alone and reads with no residual forces: the methods then leave the residual
vectors unforced. Residual forces without ``/residual``, or on some load cases only, are
refused by :class:`recla.cla.package.ClaPackage`, naming the dataset.
"""

from __future__ import annotations

import h5py
import numpy as np
from numpy.typing import NDArray

from recla.checks import require_semidefinite, require_shape, require_symmetric
from recla.cla.package import ClaPackage
from recla.cla.residual import ResidualFlexibility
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
    for name, load in package.loads.items():
        if load.residual_force is not None:
            write_array(f[f"loads/{name}"], "residual_force", load.residual_force)


def read_residual(f: h5py.File, n_c: int, n_o: int) -> ResidualFlexibility | None:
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


def read_residual_force(group: h5py.Group, where: str, n_c: int,
                        n_t: int) -> NDArray[np.float64] | None:
    """A load case's ``residual_force`` (n_c, n_t), checked, or None if it has none."""
    force = read_optional_array(group, "residual_force", 2)
    if force is not None:
        require_shape(force, (n_c, n_t), f"{where}/residual_force")
    return force
