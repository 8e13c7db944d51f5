"""The package's residual vectors as a block of a Ritz basis, known through moments alone.

The vendor's residual vectors (:mod:`recla.cla.residual`) are never seen whole: the package
gives them at the component's coordinates and at the outputs, and the original system's mass
and stiffness in them. :func:`residual_block` turns that into basis columns:

* the first block ``X V``, with ``V = U g^-1/2`` from the residual flexibility's eigen-
  decomposition ``G = U diag(g) U^T`` (its range above its rounding), has unit stiffness and
  the mass ``H = V^T m_2 V``;
* the second block ``X_2 V``, where the package carries it
  (:class:`~recla.cla.residual.SecondResidual`), has ``m_2 V`` at the component and the
  moments ``V^T m_3 V``, ``V^T m_4 V`` for its own stiffness and mass, and ``H`` and
  ``V^T m_3 V`` for its stiffness and mass with the first.

Both are mass- and stiffness-orthogonal to the retained modes. The load on the columns is
``V^T (X^T F)`` and ``V^T (X_2^T F)``, from each load's residual forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.cla.package import ClaPackage
from recla.dynamics.rigid import unit_roundoff
from recla.errors import InputError
from recla.tolerances import ENRICH_NOISE_FACTOR, RESIDUAL_RTOL
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class ResidualBlock(Value):
    """The residual vectors as basis columns: ``n_w`` per order, ``orders`` of them.

    Attributes
    ----------
    at_component : ndarray, shape (n_c, orders * n_w)
        The columns at the component's CB coordinates.
    at_outputs : ndarray, shape (n_o, orders * n_w)
        The columns at the main-structure outputs.
    M, K : ndarray, shape (orders * n_w, orders * n_w)
        The original system's mass and stiffness in the columns.
    V : ndarray, shape (n_c, n_w)
        The columns' combination of unit loads: order ``k``'s load is ``V^T`` times the
        load's ``k``-th residual force.
    orders : int
        1 for ``X V``, 2 for ``[X V, X_2 V]``.
    roundoff : float
        The unit roundoff of the moments the second order is built from (``m_1`` to ``m_4``,
        :func:`recla.dynamics.rigid.unit_roundoff`), its least noise in the orthogonalisation
        (:data:`~recla.tolerances.ROUNDOFF_NOISE_FACTOR`); 0 for the first order alone.
    """

    at_component: NDArray[np.float64]
    at_outputs: NDArray[np.float64]
    M: NDArray[np.float64]
    K: NDArray[np.float64]
    V: NDArray[np.float64]
    orders: int = 1
    roundoff: float = 0.0

    @property
    def n_w(self) -> int:
        """Columns per order."""
        return int(self.V.shape[1])


def uses_second_block(package: ClaPackage) -> bool:
    """Whether ``auto`` takes the second block of residual vectors (``enriched-residual-2``):
    where the package carries it and its loads' forces on both blocks.

    Notes
    -----
    Unforced, the second block helps one model and harms another: on the case set without
    the residual forces, ``enriched-residual-2`` leaves 16 of the SC-LV model's 60 rows above
    the floor where ``enriched-residual`` leaves 23, and 63 of the real model's 420 where it
    leaves 51 (docs/accuracy.md, "The second block of residual vectors"). ``auto`` keeps the
    first-order basis there, as before the block.
    """
    r = package.residual
    return r is not None and r.second is not None and package.has_second_residual_forces


def require_second_block(package: ClaPackage) -> None:
    """Refuse a package without the second block, or whose loads force the first block but
    not the second (InputError naming the dataset)."""
    if package.residual is None or package.residual.second is None:
        raise InputError(
            "is missing: enriched-residual-2 needs the second block of residual vectors "
            "(`recla cla --residual-flexibility` writes it)", model="package",
            dataset="/residual/second" if package.residual is not None else "/residual")
    if package.has_residual_forces and not package.has_second_residual_forces:
        name = next(iter(package.loads))
        raise InputError(
            "is missing: the loads force the first block of residual vectors but not the "
            "second", model="package", dataset=f"/loads/{name}/residual_force_2")


def residual_block(package: ClaPackage, second: bool = False) -> ResidualBlock:
    """The package's residual vectors as basis columns (module notes).

    Parameters
    ----------
    package : ClaPackage
        With its :attr:`~recla.cla.package.ClaPackage.residual`.
    second : bool
        Add the second block ``X_2 V`` (the package must carry it).

    Returns
    -------
    ResidualBlock

    Notes
    -----
    A flexibility is semidefinite: its most negative eigenvalue is the rounding level of the
    data (a package read at eight digits), and a direction within
    :data:`~recla.tolerances.ENRICH_NOISE_FACTOR` times it is noise; so is one below
    :data:`~recla.tolerances.RESIDUAL_RTOL` of the largest.
    """
    r = package.residual
    if r is None:
        raise InputError(
            "is missing: the residual methods need the vendor's residual flexibility",
            model="package", dataset="/residual",
        )
    g, U = la.eigh(r.flexibility)
    noise = ENRICH_NOISE_FACTOR * max(-float(g.min(initial=0.0)), 0.0)
    keep = g > max(RESIDUAL_RTOL * max(float(g.max(initial=0.0)), 1e-300), noise)
    V = U[:, keep] / np.sqrt(g[keep])
    H = V.T @ r.mass @ V
    at_component, at_outputs = r.flexibility @ V, r.outputs @ V
    if not second:
        return ResidualBlock(at_component=at_component, at_outputs=at_outputs, M=H,
                             K=np.eye(V.shape[1]), V=V)
    require_second_block(package)
    assert r.second is not None
    H_3, H_4 = V.T @ r.second.coupling @ V, V.T @ r.second.mass @ V
    moments = (r.flexibility, r.mass, r.second.coupling, r.second.mass)
    return ResidualBlock(
        at_component=np.hstack([at_component, r.mass @ V]),
        at_outputs=np.hstack([at_outputs, r.second.outputs @ V]),
        M=np.block([[H, H_3], [H_3.T, H_4]]),
        K=np.block([[np.eye(V.shape[1]), H], [H.T, H_3]]),
        V=V, orders=2, roundoff=max(unit_roundoff(m) for m in moments),
    )
