"""The reanalysis methods: each is a hook that builds a Galerkin basis from the package.

Every method is a Galerkin projection of the changed system on a basis that a small hook
(:data:`METHODS`) builds from the package. The hook returns a :class:`Galerkin`: the basis at
the component's coordinates ``B`` (in the method's coordinates ``p = T p~``), the main
structure seen through the basis, and the basis at the outputs. Then always::

    M_r = main_M + B^T M~_c B,   K_r = main_K + B^T K~_c B,   C_r = main_C + B^T C~_c B
    M_r z'' + C_r z' + K_r z = force [f_j; f_s],    p = T B z

``main_X`` is the original system in the basis minus the original component, so the sum swaps
the original component for the changed one.

* **projection** (MP, Eq. 12): ``B = [phi_c, Psi_c]``, ``T = I``.
* **conversion** (CONV, Eq. 23 and 28-33): the same basis, with ``q = S eta`` and
  ``S = diag(sqrt(k_i / k_i'))``. Since ``S k_i' S = k_i``, each component mode's stiffness
  change becomes a mass change, which the truncated basis represents far better. For a pure
  stiffness change this is the paper's Eq. 32 exactly.
* **residual** (Eq. 8): the package's modes plus the residual-flexibility vectors ``G V`` at
  the component (unit stiffness, no inertia of their own), which need the vendor's
  :class:`~recla.cla.residual.ResidualFlexibility`; **residual-guyan** (Eq. 34) condenses them
  statically; **residual-vectors** adds their residual mass (Engels), a true Galerkin
  projection on ``[Phi, X]``.
* **enriched**: the modes plus unit vectors on q (METHOD.md, "Extensions"), from the package
  alone, orthogonalised block by block so that the modes are kept whole
  (:mod:`recla.reanalysis.orthogonal`); **enriched-residual** adds the residual vectors;
  **enriched-residual-2** adds their second block, the dropped modes' inertia
  (:class:`~recla.cla.residual.SecondResidual`); **auto** runs the most complete of the
  three the package allows (:func:`chosen_method`).

The reduction and the solve are in :mod:`recla.reanalysis.solve`, which drops linearly dependent
directions (:func:`~recla.reanalysis.solve.independent_directions`). With every system
mode kept (and the static modes) the basis is complete and every method reproduces the re-run
CLA to roundoff.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.cla.frequencies import with_refined_frequencies
from recla.cla.package import ClaPackage
from recla.cla.rigid_shapes import with_rigid_shapes
from recla.cms.component import CraigBampton
from recla.errors import InputError
from recla.reanalysis.orthogonal import orthogonal_blocks
from recla.reanalysis.residual_block import residual_block, uses_second_block
from recla.tolerances import (
    ENRICH_BEFORE_RESIDUAL_RTOL,
    ENRICH_RTOL,
    ROUNDOFF_NOISE_FACTOR,
    SEMIDEFINITE_RTOL,
)
from recla.values import Value

Method = Literal[
    "projection",
    "conversion",
    "residual",
    "residual-guyan",
    "residual-vectors",
    "enriched",
    "enriched-residual",
    "enriched-residual-2",
    "auto",
]
"""The name of a reanalysis method (:data:`METHODS`)."""

@dataclass(frozen=True, eq=False, kw_only=True)
class ChangedCoordinates(Value):
    """The changed component in a method's coordinates ``p~``, with ``p = T p~``.

    Attributes
    ----------
    M, K, C : ndarray, shape (n_c, n_c)
        ``T^T M_c' T`` and likewise.
    T : ndarray, shape (n_c, n_c)
        Back to the changed component's CB coordinates.
    """

    M: NDArray[np.float64]
    K: NDArray[np.float64]
    C: NDArray[np.float64]
    T: NDArray[np.float64]


def projection(original: CraigBampton, changed: CraigBampton) -> ChangedCoordinates:
    """Mode projection (Eq. 12): the changed component in its own CB coordinates."""
    return ChangedCoordinates(M=changed.M, K=changed.K, C=changed.C, T=np.eye(changed.n_c))


def conversion_scale(original: CraigBampton, changed: CraigBampton) -> NDArray[np.float64]:
    """``S = sqrt(1 - zeta) = sqrt(k_i / k_i')`` (n_i,), zeta as in Eq. 23."""
    return np.sqrt(original.k_i / changed.k_i)


def conversion(original: CraigBampton, changed: CraigBampton) -> ChangedCoordinates:
    """Modal mass-stiffness conversion (Eq. 33): ``q = S eta``, so ``S k_i' S = k_i``.

    Notes
    -----
    With ``T = blkdiag(S, I)`` the changed component in ``[eta; u_b]`` is::

        M~_c = [[S m_i' S, S M_ib'], [M_ib'^T S, M_bb']]
        K~_c = [[k_i, 0], [0, K_bb']]
        C~_c = [[S c_i' S, 0], [0, 0]]

    For ``m_i' = m_i`` and ``M_ib' = M_ib`` the mass difference is the paper's Eq. 32,
    ``[[-zeta m_i, (S - I) M_ib], [M_ib^T (S - I), 0]]``, and ``dK~`` keeps only the boundary
    stiffness change ``K_bb' - K_bb``, projected as in the paper's "Effect of Boundary Elements".
    """
    T = np.eye(changed.n_c)
    T[: changed.n_modes, : changed.n_modes] = np.diag(conversion_scale(original, changed))
    return ChangedCoordinates(M=T @ changed.M @ T, K=T @ changed.K @ T, C=T @ changed.C @ T, T=T)


COORDINATES: Mapping[Method, Callable[[CraigBampton, CraigBampton], ChangedCoordinates]] = {
    "projection": projection,
    "conversion": conversion,
}
"""The component coordinates of the two paper methods: each writes the changed component in
its own coordinates."""


@dataclass(frozen=True, eq=False, kw_only=True)
class Galerkin(Value):
    """A method's Ritz basis for the changed system, and the rest of the system seen through it.

    The reduced matrices are ``main_X + B^T X~_c B`` for ``X = M, K, C``: the main structure
    (everything but the component) in the basis, plus the changed component in the method's
    coordinates.

    Attributes
    ----------
    B : ndarray, shape (n_c, n_r)
        The basis at the component's coordinates ``p~``.
    main_M, main_K, main_C : ndarray, shape (n_r, n_r)
        The main structure in the basis.
    to_outputs : ndarray, shape (n_o, n_r)
        The basis at the main-structure outputs.
    force : ndarray, shape (n_r, n_j + n_s)
        Reduced force from the package's modal forces ``[f_j; f_s]``.
    coords : ChangedCoordinates
        The changed component in ``p~``.
    condense : int
        The trailing coordinates to eliminate by Guyan (static) condensation, 0 for none.
    residual_vectors : tuple of int
        ``(kept, offered)``: how many of the package's residual vectors the basis kept, of
        how many it was offered (``enriched-residual``; ``(0, 0)`` for the other methods).
    residual_force : ndarray, shape (n_r, n_c), or None
        Reduced force from each load's residual force ``X^T F``
        (:attr:`recla.cla.package.ModalLoad.residual_force`), where the method uses it
        (``enriched-residual`` on a package whose loads carry it); None otherwise.
    residual_force_2 : ndarray, shape (n_r, n_c), or None
        The same from each load's ``X_2^T F``, where the basis has the second block of
        residual vectors (:mod:`recla.reanalysis.residual_block`).
    """

    B: NDArray[np.float64]
    main_M: NDArray[np.float64]
    main_K: NDArray[np.float64]
    main_C: NDArray[np.float64]
    to_outputs: NDArray[np.float64]
    force: NDArray[np.float64]
    coords: ChangedCoordinates
    condense: int = 0
    residual_vectors: tuple[int, int] = (0, 0)
    residual_force: NDArray[np.float64] | None = None
    residual_force_2: NDArray[np.float64] | None = None


def _package_basis(package: ClaPackage) -> tuple[NDArray[np.float64], ...]:
    """The package's modes ``[phi, Psi]`` at c and o, and the original system in them; the
    rigid-body modes held rigid at the component where the data's rounding explains their
    deviation (:func:`recla.cla.rigid_shapes.with_rigid_shapes`), and the frequencies
    refined from the shapes where those know them better
    (:func:`recla.cla.frequencies.with_refined_frequencies`)."""
    n_s = package.n_static
    B = np.hstack([with_rigid_shapes(package).phi_component, package.static_component])
    O = np.hstack([package.phi_outputs, package.static_outputs])
    package = with_refined_frequencies(package)
    n_j = package.frequency_hz.size
    M0 = la.block_diag(np.eye(n_j), np.zeros((n_s, n_s)))
    K0 = la.block_diag(np.diag(package.omega**2), np.eye(n_s))
    C0 = la.block_diag(np.diag(2 * package.zeta * package.omega), np.zeros((n_s, n_s)))
    return B, O, M0, K0, C0


Triple = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def _minus_component(package: ClaPackage, B: NDArray[np.float64], system: Triple) -> Triple:
    """``X - B^T X_c B`` for the system's ``(M, K, C)`` in the basis: the main structure."""
    c = package.component
    M, K, C = system
    return M - B.T @ c.M @ B, K - B.T @ c.K @ B, C - B.T @ c.C @ B


def _paper_method(
    package: ClaPackage, changed: CraigBampton, name: Literal["projection", "conversion"]
) -> Galerkin:
    B, O, M0, K0, C0 = _package_basis(package)
    coords = COORDINATES[name](package.component, changed)
    main_M, main_K, main_C = _minus_component(package, B, (M0, K0, C0))
    return Galerkin(
        B=B, main_M=main_M, main_K=main_K, main_C=main_C, to_outputs=O,
        force=np.eye(B.shape[1]), coords=coords,
    )


def _residual_basis(
    package: ClaPackage, changed: CraigBampton, residual_mass: bool, condense: bool
) -> Galerkin:
    """The package's modes plus the residual vectors (module notes, "Residual flexibility")."""
    block = residual_block(package)
    X, X_o, H = block.at_component, block.at_outputs, block.M
    B, O, M0, K0, C0 = _package_basis(package)
    n_w = X.shape[1]
    if not residual_mass:
        H = np.zeros((n_w, n_w))
    B = np.hstack([B, X])
    M0, K0, C0 = la.block_diag(M0, H), la.block_diag(K0, np.eye(n_w)), la.block_diag(C0, 0 * H)
    O = np.hstack([O, X_o])
    n_m = B.shape[1] - n_w
    force = np.vstack([np.eye(n_m), np.zeros((n_w, n_m))])
    main_M, main_K, main_C = _minus_component(package, B, (M0, K0, C0))
    return Galerkin(
        B=B, main_M=main_M, main_K=main_K, main_C=main_C, to_outputs=O, force=force,
        coords=projection(package.component, changed), condense=n_w if condense else 0,
    )


def _enriched_basis(package: ClaPackage, changed: CraigBampton, residual: bool,
                    enrich: NDArray[np.intp] | None = None, second: bool = False) -> Galerkin:
    """``[Phi, Psi] + E_perp (+ X_perp)``: the package's modes, unit vectors on q and (with
    ``residual``) the residual vectors, orthogonalised in that order; with ``second``, the
    residual vectors' second block too (:mod:`recla.reanalysis.residual_block`), last.

    Notes
    -----
    The raw columns are the modes ``[Phi, Psi]``, the unit vectors ``E`` on the component's
    modal coordinates and the residual vectors ``X``. The original system's mass and
    stiffness in them are known from the package without the main structure: ``I`` and
    ``diag(omega^2)`` on the modes, ``M_c`` and ``K_c`` on ``E`` (only the component has q),
    ``H`` and ``I`` on ``X``, and zero between modes and ``X`` (``X`` is the residual of the
    dropped modes). :func:`~recla.reanalysis.orthogonal.orthogonal_blocks` makes them
    orthogonal in ``N = M + K / max(k_i)`` block by block: ``E`` against the modes, then ``X``
    against both, keeping the modes whole (see that module for why). The second block
    ``X_2`` (:mod:`recla.reanalysis.residual_block`) comes last, against all three, as a block
    Lanczos process takes each Krylov block: orthogonalised with ``X`` in one block instead, its
    directions nearly parallel to ``X`` were resolved worse, and on the real model at 6 + 51
    modes 14 more rows of the case set came above the floor, 28 more above half of it
    (docs/accuracy.md, "The second block of residual vectors"). Its rounding need not show in
    its own Gram matrix, so it also takes its moments' unit roundoff as a least noise
    (:data:`~recla.tolerances.ROUNDOFF_NOISE_FACTOR`). The first block's directions that are
    dropped only because ``X_2`` follows (the carried-noise rule) are deferred to the end of
    the basis instead (:func:`~recla.reanalysis.orthogonal.orthogonal_blocks`' ``deferred``;
    docs/accuracy.md, "The first block deferred").

    Forces: a load on the main structure does nothing to ``E`` (``E^T F = 0``), so the
    orthogonalised ``E`` get the exact generalised force ``-a^T f_j``. The orthogonalised
    ``X_perp = X - [Phi, E] c`` gets ``V^T (X^T F) - c^T [f_j; 0]`` where the loads carry their
    residual force ``X^T F`` (:attr:`recla.cla.package.ModalLoad.residual_force`): the exact
    generalised force of every basis vector; ``X_2`` likewise from ``X_2^T F``. A package
    without them does not say how hard the load drives the dropped modes, and ``X_perp``
    then gets no force, like every residual method (docs/accuracy.md, "The residual vectors
    forced").

    ``enrich`` restricts ``E`` to those component modes (all by default): the issue's
    "enrichment restricted to the modes the retained ones cannot represent", measured and not
    kept (:func:`enriched_subset`; docs/accuracy.md, "Enrichment restricted to some modes").
    """
    c = package.component
    E = np.vstack([np.eye(c.n_modes), np.zeros((c.n_b, c.n_modes))])
    if enrich is not None:
        E = E[:, enrich]
    n_i = E.shape[1]
    B0, O0, M0, K0, C0 = _package_basis(package)
    n_p = B0.shape[1]
    parts_c, parts_o = [B0, E], [O0, np.zeros((O0.shape[0], n_i))]
    sizes = [n_p, n_i]
    M0x, K0x, C0x = M0, K0, C0
    if residual:
        block = residual_block(package, second=second)
        parts_c.append(block.at_component)
        parts_o.append(block.at_outputs)
        sizes.extend([block.n_w] * block.orders)
        M0x, K0x = la.block_diag(M0, block.M), la.block_diag(K0, block.K)
        C0x = la.block_diag(C0, 0 * block.M)
    R_c, R_o = np.hstack(parts_c), np.hstack(parts_o)
    known = np.r_[np.arange(n_p), n_p + n_i + np.arange(R_c.shape[1] - n_p - n_i)]
    e = n_p + np.arange(n_i)
    n = R_c.shape[1]
    main = []
    for system, comp in ((M0x, c.M), (K0x, c.K), (C0x, c.C)):
        A = np.zeros((n, n))
        A[np.ix_(known, known)] = system - R_c[:, known].T @ comp @ R_c[:, known]
        main.append(A)  # the main structure does not see q: zero on E
    scale = float(np.max(c.k_i, initial=1.0)) or 1.0
    N = np.zeros((n, n))
    N[np.ix_(known, known)] = M0x + K0x / scale
    N[:, e] = R_c.T @ (c.M + c.K / scale) @ E
    N[e, :] = N[:, e].T
    blocks = np.split(np.arange(n), np.cumsum(sizes)[:-1])
    # The enrichment is cut harder before residual vectors the loads force (the tolerance's
    # notes); unforced ones keep the enrichment whole, as ``enriched`` does.
    forced = residual and package.has_residual_forces
    rtol = ((ENRICH_BEFORE_RESIDUAL_RTOL,) + (ENRICH_RTOL,) * len(sizes[2:]) if forced
            else (ENRICH_RTOL,) * len(sizes[1:]))
    floor, deferred = [0.0] * (len(sizes) - 1), set[int]()
    if residual and block.orders == 2:  # the second block's rounding need not show in it
        floor[-1] = ROUNDOFF_NOISE_FACTOR * block.roundoff
        deferred = {2}  # the first block's carried cut defers, not drops
    T, kept = orthogonal_blocks((N + N.T) / 2, blocks, floor=floor, rtol=rtol,
                                deferred=deferred)
    force = T[:n_p].T.copy()
    residual_force = residual_force_2 = None
    if forced and sum(kept[2:]) > 0:
        rows = T[n_p + n_i:]
        residual_force = rows[:block.n_w].T @ block.V.T
        if block.orders == 2:
            residual_force_2 = rows[block.n_w:].T @ block.V.T
    else:
        force[kept[0] + kept[1]:] = 0.0
    B = R_c @ T
    main_M, main_K = (_without_rounding(T.T @ A @ T, B.T @ X @ B)
                      for A, X in zip(main[:2], (c.M, c.K), strict=True))
    main_C = T.T @ main[2] @ T  # modal damping seen through the basis may be indefinite
    return Galerkin(
        B=B, main_M=main_M, main_K=main_K, main_C=main_C, to_outputs=R_o @ T,
        force=force, coords=projection(package.component, changed),
        residual_vectors=(sum(kept[2:]), sum(sizes[2:])) if residual else (0, 0),
        residual_force=residual_force, residual_force_2=residual_force_2,
    )


def _without_rounding(
    A: NDArray[np.float64], component: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The main structure's part ``A`` (n_r, n_r) of a reduced mass or stiffness without its
    rounding, ``component`` (n_r, n_r) being the original component's part.

    Notes
    -----
    Through an enriched basis the main's part is a difference like ``I - phi_c^T M_c phi_c``
    scaled up in nearly dependent directions, whose rounding shows as negative eigenvalues
    (-6e-7 of the largest on the paper's beam, in a massless direction). The main's mass
    alone need not be semidefinite, though: a Nastran residual less its superelement is
    indefinite on the interface (docs/nastran.md), and clipping that to zero made the answer
    depend on how the interface mass is split between the two parts (on the real model,
    enriched-residual's displacements at 6 + 51 modes moved by 60 times their floor). So:

    1. an eigenvalue within :data:`~recla.tolerances.SEMIDEFINITE_RTOL` of the largest is
       set to zero; a more negative one is kept as far as the component's part along its
       eigenvector outweighs it, and no further;
    2. the original system's part, ``A + component``, is semidefinite (``cla`` refuses an
       indefinite system): what is left below zero of it is rounding, and is removed from
       ``A`` along those directions alone.
    """
    lam, U = la.eigh((A + A.T) / 2)
    support = np.einsum("ij,ij->j", U, ((component + component.T) / 2) @ U)
    noise = SEMIDEFINITE_RTOL * float(np.abs(lam).max(initial=0.0))
    lowest = np.where(lam < -noise, -np.maximum(support, 0.0), 0.0)
    main = (U * np.maximum(lam, lowest)) @ U.T
    mu, V = la.eigh(main + (component + component.T) / 2)
    negative = mu < 0
    return main - (V[:, negative] * mu[negative]) @ V[:, negative].T


def enriched_subset(package: ClaPackage, changed: CraigBampton, enrich: NDArray[np.intp],
                    residual: bool = False) -> Galerkin:
    """``enriched`` (``enriched-residual`` with ``residual``) with only the component modes
    ``enrich`` among its unit vectors on q: a basis for comparison, not a method
    (``benchmarks/enrichment_subset.py``).

    Parameters
    ----------
    package : ClaPackage
    changed : CraigBampton
    enrich : array of int
        Indices of the component's fixed-interface modes whose unit vectors enrich the basis.
    residual : bool
        Add the residual vectors, as ``enriched-residual`` does.

    Returns
    -------
    Galerkin
    """
    subset = np.asarray(enrich, dtype=np.intp)
    n = package.component.n_modes
    outside = np.any((subset < 0) | (subset >= n))
    if subset.ndim != 1 or outside or np.unique(subset).size < subset.size:
        raise InputError(f"is {enrich!r}; give distinct indices of the component's {n} modes",
                         parameter="enrich")
    return _enriched_basis(package, changed, residual, subset)


def chosen_method(package: ClaPackage) -> Method:
    """The method ``auto`` runs on ``package``: the most complete basis it allows,
    ``enriched-residual-2`` with both blocks of the vendor's residual vectors
    (:func:`~recla.reanalysis.residual_block.uses_second_block`), ``enriched-residual`` with
    the first, else ``enriched``."""
    return "enriched-residual-2" if uses_second_block(package) else first_order_method(package)


def first_order_method(package: ClaPackage) -> Method:
    """``enriched-residual`` with the vendor's residual flexibility, else ``enriched``: the
    trust indicator's companion (:mod:`recla.reanalysis.trust`, Notes)."""
    return "enriched-residual" if package.residual is not None else "enriched"


METHODS: Mapping[Method, Callable[[ClaPackage, CraigBampton], Galerkin]] = {
    "projection": lambda package, changed: _paper_method(package, changed, "projection"),
    "conversion": lambda package, changed: _paper_method(package, changed, "conversion"),
    "residual": lambda package, changed: _residual_basis(package, changed, False, False),
    "residual-guyan": lambda package, changed: _residual_basis(package, changed, False, True),
    "residual-vectors": lambda package, changed: _residual_basis(package, changed, True, False),
    "enriched": lambda package, changed: _enriched_basis(package, changed, residual=False),
    "enriched-residual": lambda package, changed: _enriched_basis(package, changed, True),
    "enriched-residual-2": lambda package, changed: _enriched_basis(
        package, changed, True, second=True),
    "auto": lambda package, changed: METHODS[chosen_method(package)](package, changed),
}
"""Reanalysis methods by name: each builds its Galerkin basis from the package (a hook)."""

def package_basis(package: ClaPackage, method: Method) -> Galerkin:
    """``method``'s Galerkin basis for ``package``, with the original component in its
    coordinates: all of it but :attr:`Galerkin.coords` depends on the package alone, so a
    sweep or a study builds it once and :func:`for_changed` puts each changed component in.
    """
    return METHODS[method](package, package.component)


def for_changed(basis: Galerkin, package: ClaPackage, changed: CraigBampton,
                method: Method) -> Galerkin:
    """A :func:`package_basis` with the ``changed`` component in the method's coordinates:
    what ``METHODS[method](package, changed)`` builds."""
    rule: Method = "conversion" if method == "conversion" else "projection"
    return basis.with_(coords=COORDINATES[rule](package.component, changed))


RESIDUAL_ENRICHED: tuple[Method, ...] = ("enriched-residual", "enriched-residual-2")
"""The enriched methods with the package's residual vectors, forced by the loads' residual
forces where the package has them."""

NEEDS_RESIDUAL: tuple[Method, ...] = (
    "residual", "residual-guyan", "residual-vectors", "enriched-residual", "enriched-residual-2"
)
"""Methods that need the vendor's residual flexibility in the package."""


DESCRIPTIONS: Mapping[Method, str] = {
    "projection": "mode projection, Eq. 12: the original system modes are the Ritz basis",
    "conversion": "modal mass-stiffness conversion, Eq. 33: each component mode's stiffness "
    "change becomes a mass change through q = S eta",
    "residual": "residual flexibility, Eq. 8: the modes plus the vendor's residual vectors",
    "residual-guyan": "residual flexibility in its Guyan form, Eq. 34",
    "residual-vectors": "Eq. 8 plus the residual vectors' own inertia (Engels' residual mass)",
    "enriched": "the system modes plus unit vectors on the component's modal coordinates",
    "enriched-residual": "enriched plus the vendor's residual vectors (the main structure's "
    "missing flexibility at the interface)",
    "enriched-residual-2": "enriched-residual plus the residual vectors' second block (the "
    "dropped modes' inertia)",
    "auto": "the most complete basis the package allows: enriched-residual-2 with both "
    "blocks of residual vectors, enriched-residual with the first, else enriched",
}
"""One line on each method, for help texts and reports."""
