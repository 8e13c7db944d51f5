"""The package's rigid-body modes at the component, held rigid.

A rigid-body mode of the coupled system strains no part of it. At a Craig-Bampton component
(METHOD.md, Eq. 4-5) it is therefore a rigid motion of the boundary carried rigidly inside:
its fixed-interface modal coordinates are zero, ``q = 0``, and its boundary displacements lie
in the null space of the boundary stiffness, ``u_b = R_b a`` with ``K_bb R_b = 0``. That is
kinematics, not data: it holds for any launch vehicle.

A package read from files of limited precision (eight significant digits in a punch file,
float32 in a single-precision op4) holds these shapes rounded, off rigid by about the
rounding ``u`` of each entry. The methods recover the component's forces through its
stiffness, and ``K_bb`` turns an offset ``delta`` of a rigid shape into boundary forces
``K_bb delta`` that the liftoff's large rigid-body motion multiplies. On pyyeti's outboard
(four interface grids) at 57 modes, a package rounded to seven digits put ``auto``'s boundary
forces 6.9 % of their peak and its element forces 0.12 % off the exact package's answer
(``conversion``: 11 % and 0.15 %); held rigid, 0.068 % and 3.3e-6 (0.026 % and 3.5e-6).
An interface of one grid is statically determinate: every boundary motion is rigid there,
and rounding cannot strain it (``benchmarks/rigid_shapes.py``; docs/accuracy.md, "Rigid-body
shapes held rigid").

:func:`rigid_shapes` measures how far the shapes are from rigid, and
:func:`with_rigid_shapes` replaces them by their projection on the component's rigid motions
where the data's rounding explains the difference. A package whose shapes are further from
rigid than that is left as it is, with a :class:`RigidShapeWarning`: its component is likely
not the one the CLA coupled (another model, other units), which no correction should hide.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from recla.checks import ModelWarning
from recla.cla.package import ClaPackage
from recla.cms.component import rigid_body_modes
from recla.dynamics.rigid import unit_roundoff
from recla.tolerances import ENRICH_NOISE_FACTOR, RIGID_SHAPE_RTOL
from recla.values import Value


class RigidShapeWarning(ModelWarning):
    """The package's rigid-body modes strain its component beyond the data's rounding."""


@dataclass(frozen=True, kw_only=True)
class RigidShapes(Value):
    """How far a package's rigid-body modes are from rigid at its component.

    Attributes
    ----------
    n_rigid : int
        The package's rigid-body modes (zero frequency).
    deviation : float
        ``max |phi_r - P phi_r| / max |phi_r|`` over the rigid columns ``phi_r`` of
        ``phi_component``, ``P`` the projection on the component's rigid motions (``q = 0``,
        ``u_b`` in the null space of ``K_bb``); 0 without rigid-body modes.
    unit_roundoff : float
        The unit roundoff of the numbers ``phi_component`` was stored with
        (:func:`recla.dynamics.rigid.unit_roundoff`).
    shapes : ndarray, shape (n_c, n_rigid)
        The rigid columns projected, ``P phi_r``.
    """

    n_rigid: int
    deviation: float
    unit_roundoff: float
    shapes: NDArray[np.float64]

    @property
    def allowed(self) -> float:
        """What the rounding of the shapes explains:
        :data:`~recla.tolerances.ENRICH_NOISE_FACTOR` times their unit roundoff."""
        return ENRICH_NOISE_FACTOR * self.unit_roundoff

    @property
    def held(self) -> bool:
        """True where the projection replaces the shapes: they deviate, by no more than the
        rounding explains."""
        return 0.0 < self.deviation <= self.allowed

    @property
    def suspect(self) -> bool:
        """True where the shapes are further from rigid than the rounding explains and than
        :data:`~recla.tolerances.RIGID_SHAPE_RTOL`: used as given, and reported."""
        return self.deviation > max(self.allowed, RIGID_SHAPE_RTOL)


def rigid_shapes(package: ClaPackage) -> RigidShapes:
    """Measure the package's rigid-body modes against the component's rigid motions.

    Parameters
    ----------
    package : ClaPackage

    Returns
    -------
    RigidShapes

    Notes
    -----
    The component's rigid motions are an orthonormal basis ``R_b`` of the null space of its
    boundary stiffness (:func:`recla.cms.component.rigid_body_modes`, recla's rigid-body rule
    at the stiffness's own precision). The projection of a rigid column
    ``phi_r = [phi_q; phi_b]`` is ``[0; R_b R_b^T phi_b]``: the nearest rigid motion in the
    Euclidean norm, which is the natural one for an offset made of each entry's rounding.
    A component with no rigid motion (grounded) gives a deviation of 1 for any non-zero
    rigid column: nothing is projected, and the warning says so.
    """
    c = package.component
    rigid = package.frequency_hz == 0
    phi = package.phi_component[:, rigid]
    n_r = int(np.count_nonzero(rigid))
    u = unit_roundoff(package.phi_component)
    if n_r == 0 or not np.any(phi):
        return RigidShapes(n_rigid=n_r, deviation=0.0, unit_roundoff=u, shapes=phi)
    R = rigid_body_modes(c.K[c.n_modes:, c.n_modes:], float(np.abs(c.K).max()),
                         c.stiffness_roundoff)
    shapes = np.zeros_like(phi)
    shapes[c.n_modes:] = R @ (R.T @ phi[c.n_modes:])
    deviation = float(np.abs(phi - shapes).max() / np.abs(phi).max())
    return RigidShapes(n_rigid=n_r, deviation=deviation, unit_roundoff=u, shapes=shapes)


def with_rigid_shapes(package: ClaPackage) -> ClaPackage:
    """The package with its rigid-body modes held rigid at the component where the data's
    rounding explains their deviation (:func:`rigid_shapes`); otherwise the package itself,
    with a :class:`RigidShapeWarning` when the deviation exceeds
    :data:`~recla.tolerances.RIGID_SHAPE_RTOL` as well.

    Packages computed in float64 are left as they are: their rigid shapes are rigid to the
    eigen-solution's accuracy (1.9e-10 on pyyeti's outboard), below anything the forces show.
    """
    found = rigid_shapes(package)
    if found.held:
        phi = package.phi_component.copy()
        phi[:, package.frequency_hz == 0] = found.shapes
        return package.with_(phi_component=phi)
    if found.suspect:
        warnings.warn(RigidShapeWarning(
            f"its {found.n_rigid} rigid-body modes are {found.deviation:.2g} from rigid at the "
            f"component, where the data's rounding explains {found.allowed:.2g}: the "
            "component may not be the one the CLA coupled (another model or other units); "
            "the shapes are used as they are",
            model="package", dataset="/modes/phi_component"), stacklevel=2)
    return package
