"""Reanalysis: the coupled response of a changed component from the original CLA package.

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
  :class:`~recla.residual.ResidualFlexibility`; **residual-guyan** (Eq. 34) condenses them
  statically; **residual-vectors** adds their residual mass (Engels), a true Galerkin
  projection on ``[Phi, X]``.
* **enriched**: the modes with their q rows zeroed plus unit vectors on q (METHOD.md,
  "Extensions"), from the package alone.

Linearly dependent directions are dropped (:func:`independent_directions`). With every system
mode kept (and the static modes) the basis is complete and every method reproduces the re-run
CLA to roundoff.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.checks import InputError
from recla.cla import ClaPackage, superpose
from recla.craig_bampton import CraigBampton, check_craig_bampton
from recla.integrate import Response, solve_coupled, solve_modal, static_response
from recla.modal import Modes, normal_modes
from recla.recovery import CaseResponse, case_response

DAMPING_RULES = ("modal", "projected")


@dataclass(frozen=True, eq=False)
class ChangedCoordinates:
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
    return ChangedCoordinates(changed.M, changed.K, changed.C, np.eye(changed.n_c))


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
    return ChangedCoordinates(T @ changed.M @ T, T @ changed.K @ T, T @ changed.C @ T, T)


COORDINATES: Mapping[str, Callable[[CraigBampton, CraigBampton], ChangedCoordinates]] = {
    "projection": projection,
    "conversion": conversion,
}
"""The component coordinates of the two paper methods: each writes the changed component in
its own coordinates."""


@dataclass(frozen=True, eq=False)
class Galerkin:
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
    """

    B: NDArray[np.float64]
    main_M: NDArray[np.float64]
    main_K: NDArray[np.float64]
    main_C: NDArray[np.float64]
    to_outputs: NDArray[np.float64]
    force: NDArray[np.float64]
    coords: ChangedCoordinates
    condense: int = 0


def _package_basis(package: ClaPackage) -> tuple[NDArray[np.float64], ...]:
    """The package's modes ``[phi, Psi]`` at c and o, and the original system in them."""
    n_c, n_s = package.component.n_c, package.n_static
    B = np.hstack([package.phi_component, package.static_component.reshape(n_c, n_s)])
    O = np.hstack([package.phi_outputs, package.static_outputs.reshape(package.outputs.size, n_s)])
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


def _paper_method(package: ClaPackage, changed: CraigBampton, name: str) -> Galerkin:
    B, O, M0, K0, C0 = _package_basis(package)
    coords = COORDINATES[name](package.component, changed)
    main_M, main_K, main_C = _minus_component(package, B, (M0, K0, C0))
    return Galerkin(B, main_M, main_K, main_C, O, np.eye(B.shape[1]), coords)


def _residual_basis(
    package: ClaPackage, changed: CraigBampton, residual_mass: bool, condense: bool
) -> Galerkin:
    """The package's modes plus the residual vectors (module notes, "Residual flexibility")."""
    if package.residual is None:
        raise InputError(
            "package/residual",
            "is missing: the residual methods need `recla cla --residual-flexibility`",
        )
    B, O, M0, K0, C0 = _package_basis(package)
    G = package.residual.flexibility
    g, U = la.eigh(G)
    keep = g > RESIDUAL_RTOL * max(float(g.max(initial=0.0)), 1e-300)
    V = U[:, keep] / np.sqrt(g[keep])
    n_w = V.shape[1]
    H = V.T @ package.residual.mass @ V if residual_mass else np.zeros((n_w, n_w))
    B = np.hstack([B, G @ V])
    M0, K0, C0 = la.block_diag(M0, H), la.block_diag(K0, np.eye(n_w)), la.block_diag(C0, 0 * H)
    O = np.hstack([O, package.residual.outputs @ V])
    n_m = B.shape[1] - n_w
    force = np.vstack([np.eye(n_m), np.zeros((n_w, n_m))])
    main_M, main_K, main_C = _minus_component(package, B, (M0, K0, C0))
    return Galerkin(
        B,
        main_M,
        main_K,
        main_C,
        O,
        force,
        projection(package.component, changed),
        n_w if condense else 0,
    )


def _enriched_basis(package: ClaPackage, changed: CraigBampton) -> Galerkin:
    """``[phi_hat, E]``: the modes with their q rows zeroed, plus unit vectors on q."""
    B0, O, M0, K0, C0 = _package_basis(package)
    n_i, n_r = changed.n_modes, B0.shape[1]
    main_M, main_K, main_C = _minus_component(package, B0, (M0, K0, C0))
    B = np.hstack([B0, np.vstack([np.eye(n_i), np.zeros((changed.n_b, n_i))])])
    B[:n_i, :n_r] = 0.0
    force = np.vstack([np.eye(n_r), np.zeros((n_i, n_r))])
    zero = np.zeros((n_i, n_i))
    return Galerkin(
        B,
        la.block_diag(main_M, zero),
        la.block_diag(main_K, zero),
        la.block_diag(main_C, zero),
        np.hstack([O, np.zeros((O.shape[0], n_i))]),
        force,
        projection(package.component, changed),
    )


METHODS: Mapping[str, Callable[[ClaPackage, CraigBampton], Galerkin]] = {
    "projection": lambda package, changed: _paper_method(package, changed, "projection"),
    "conversion": lambda package, changed: _paper_method(package, changed, "conversion"),
    "residual": lambda package, changed: _residual_basis(package, changed, False, False),
    "residual-guyan": lambda package, changed: _residual_basis(package, changed, False, True),
    "residual-vectors": lambda package, changed: _residual_basis(package, changed, True, False),
    "enriched": _enriched_basis,
}
"""Reanalysis methods by name: each builds its Galerkin basis from the package (a hook)."""

NEEDS_RESIDUAL = ("residual", "residual-guyan", "residual-vectors")
"""Methods that need the vendor's residual flexibility in the package."""

RESIDUAL_RTOL = 1e-12
"""Residual-flexibility eigenvalues below this fraction of the largest are dropped."""

DEPENDENT_RTOL = 1e-10
"""Basis directions whose scaled ``M + K`` eigenvalue is below this are linearly dependent."""

NEGATIVE_RTOL = 1e-9
"""Reduced mass or damping eigenvalues below ``-NEGATIVE_RTOL`` times the largest are negative."""


class IndefiniteMassWarning(UserWarning):
    """A method's reduced mass has negative directions (Eq. 8 with a mass reduction)."""


def _negative_directions(A: NDArray[np.float64]) -> tuple[int, float]:
    """How many eigenvalues of ``A`` are negative beyond roundoff, and the most negative one
    relative to the largest."""
    lam = la.eigvalsh(A)
    scale = max(float(np.abs(lam).max(initial=0.0)), 1e-300)
    negative = lam < -NEGATIVE_RTOL * scale
    return int(negative.sum()), float(lam.min(initial=0.0) / scale)


@dataclass(frozen=True, eq=False)
class ReducedSystem:
    """The changed system projected on a method's basis, and its own modes.

    Attributes
    ----------
    M, C, K : ndarray, shape (n_r, n_r)
        Reduced matrices, linearly dependent directions dropped.
    modes : Modes
        Modes of the reduced pencil ``(K, M)``, in the same coordinates.
    to_component : ndarray, shape (n_c, n_r)
        Reduced coordinates to the changed component's CB coordinates.
    to_outputs : ndarray, shape (n_o, n_r)
        Reduced coordinates to the main-structure outputs.
    force : ndarray, shape (n_r, n_j + n_s)
        Reduced force from the package's ``[f_j; f_s]``.
    """

    M: NDArray[np.float64]
    C: NDArray[np.float64]
    K: NDArray[np.float64]
    modes: Modes
    to_component: NDArray[np.float64]
    to_outputs: NDArray[np.float64]
    force: NDArray[np.float64]

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Frequencies of the reduced changed system (Hz)."""
        return self.modes.frequency_hz


@dataclass(frozen=True, eq=False)
class Reanalysis:
    """A reanalysis result.

    Attributes
    ----------
    method, damping : str
    frequency_hz : ndarray
        Frequencies of the reduced changed system (Hz).
    responses : mapping of str to CaseResponse
        In the changed component's CB coordinates.
    """

    method: str
    damping: str
    frequency_hz: NDArray[np.float64]
    responses: Mapping[str, CaseResponse]


def check_changed(package: ClaPackage, changed: CraigBampton, where: str = "changed") -> None:
    """Raise InputError unless ``changed`` can replace the package's component slot by slot."""
    check_craig_bampton(changed, where)
    original = package.component
    if changed.n_modes != original.n_modes:
        raise InputError(
            f"{where}/@n_modes",
            f"is {changed.n_modes} but the CLA component has {original.n_modes} modes",
        )
    if changed.n_b != original.n_b:
        raise InputError(
            f"{where}/M",
            f"has {changed.n_b} boundary DOFs but the CLA component has {original.n_b}",
        )


def independent_directions(M: NDArray[np.float64], K: NDArray[np.float64]) -> NDArray[np.float64]:
    """A basis of the directions in which ``M`` or ``K`` is not zero (n, n_k).

    Notes
    -----
    A combination of basis vectors that is zero in the physical coordinates has zero mass and
    zero stiffness. Scaling ``A = M / max|M| + K / max|K|`` to unit diagonal (Jacobi) makes
    the test independent of each coordinate's units; eigenvalues below
    :data:`DEPENDENT_RTOL` of the largest mark the dependent combinations.
    """
    A = M / max(np.abs(M).max(initial=0.0), 1e-300) + K / max(np.abs(K).max(initial=0.0), 1e-300)
    d = np.sqrt(np.maximum(np.diag(A), 1e-300))
    lam, U = la.eigh(A / np.outer(d, d))
    keep = lam > DEPENDENT_RTOL * max(float(lam.max(initial=0.0)), 1e-300)
    if keep.all():
        return np.eye(M.shape[0])
    return (U[:, keep].T / d).T


def _guyan(K: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """Static condensation of the trailing ``n`` coordinates: ``[I; -K_ww^-1 K_wq]``."""
    m = K.shape[0] - n
    return np.vstack([np.eye(m), -la.solve(K[m:, m:], K[m:, :m], assume_a="sym")])


def reduce_changed_system(
    package: ClaPackage, changed: CraigBampton, method: str = "projection"
) -> ReducedSystem:
    """Project the changed system on ``method``'s basis.

    Parameters
    ----------
    package : ClaPackage
        The original CLA.
    changed : CraigBampton
        The changed component; its slot k replaces the original slot k.
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    ReducedSystem
    """
    if method not in METHODS:
        raise InputError("method", f"unknown method {method!r}; choose from {', '.join(METHODS)}")
    check_changed(package, changed)
    g = METHODS[method](package, changed)
    c = g.coords
    M_r, K_r, C_r = (
        main + g.B.T @ X @ g.B for main, X in ((g.main_M, c.M), (g.main_K, c.K), (g.main_C, c.C))
    )
    T = _guyan(K_r, g.condense) if g.condense else np.eye(K_r.shape[0])
    M_r, K_r, C_r = (T.T @ A @ T for A in (M_r, K_r, C_r))
    T_k = independent_directions(M_r, K_r)
    M_r, K_r, C_r = (T_k.T @ A @ T_k for A in (M_r, K_r, C_r))
    T = T @ T_k
    M_r, K_r, C_r = ((A + A.T) / 2 for A in (M_r, K_r, C_r))
    n_negative, worst = _negative_directions(M_r)
    if n_negative:
        warnings.warn(
            f"{method}: the reduced mass has {n_negative} negative direction(s) (down to "
            f"{worst:.2g} of the largest), treated as massless: Eq. 8 gives the residual "
            "coordinates only the mass change, and this change removes mass; "
            "residual-vectors keeps their inertia and stays positive definite",
            IndefiniteMassWarning,
            stacklevel=2,
        )
    return ReducedSystem(
        M_r, C_r, K_r, normal_modes(M_r, K_r), c.T @ g.B @ T, g.to_outputs @ T, T.T @ g.force
    )


def nearest_damping(
    frequency_hz: NDArray[np.float64], zeta: NDArray[np.float64], new_hz: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each new mode's damping ratio: that of the original mode nearest in frequency."""
    if frequency_hz.size == 0:
        return np.zeros_like(new_hz)
    nearest = np.argmin(np.abs(new_hz[:, None] - frequency_hz[None, :]), axis=1)
    return zeta[nearest]


def _solve_reduced(
    reduced: ReducedSystem, package: ClaPackage, force: NDArray[np.float64], h: float, damping: str
) -> Response:
    """Response of the reduced coordinates ``[Q; Q_s]`` to the reduced force (n_r, n_t)."""
    modes = reduced.modes
    Phi, Psi = modes.Phi, modes.Psi
    if damping == "modal":
        zeta = nearest_damping(package.frequency_hz, package.zeta, modes.frequency_hz)
        Q = solve_modal(modes.omega, zeta, Phi.T @ force, h)
    else:
        C = Phi.T @ reduced.C @ Phi
        if _negative_directions(C)[0]:
            raise InputError(
                "damping",
                "the projected damping of this basis is indefinite (the original component's "
                "damping subtracted through the modes); use --damping modal",
            )
        on_static = np.abs(reduced.C @ Psi).max(initial=0.0)
        if on_static > 1e-12 * max(np.abs(reduced.C).max(initial=0.0), 1e-300):
            raise InputError(
                "damping",
                "projected damping acts on massless coordinates; use --damping modal",
            )
        Q = solve_coupled(np.eye(Phi.shape[1]), C, np.diag(modes.omega**2), Phi.T @ force, h)
    return superpose(Q, static_response(Psi.T @ force, h), Phi, Psi)


def reanalyze(
    package: ClaPackage,
    changed: CraigBampton,
    *,
    method: str = "projection",
    damping: str = "modal",
) -> Reanalysis:
    """Predict the coupled response of the system with the ``changed`` component.

    Parameters
    ----------
    package : ClaPackage
        The original CLA: modes at the component, modal forces, the original component.
    changed : CraigBampton
        The changed component, same number of modes and boundary DOFs.
    method : {"projection", "conversion"}
        See :data:`METHODS`.
    damping : {"modal", "projected"}
        ``"modal"`` gives each mode of the reduced system the damping ratio of the original
        mode nearest in frequency, the rule the re-run CLA follows. ``"projected"`` uses the
        literal ``c_j + B^T dC B`` with ``C_c`` from each component's ``zeta``; the reduced
        equations are then coupled through damping and solved as such.

    Returns
    -------
    Reanalysis
        Responses in the changed component's CB coordinates and at the main outputs.
    """
    if damping not in DAMPING_RULES:
        raise InputError("damping", f"unknown rule {damping!r}; choose 'modal' or 'projected'")
    reduced = reduce_changed_system(package, changed, method)
    responses: dict[str, CaseResponse] = {}
    for name, load in package.loads.items():
        force = reduced.force @ np.vstack([load.modal_force, load.static_force])
        x = _solve_reduced(reduced, package, force, load.dt, damping)
        responses[name] = case_response(
            changed, load.time, x.map(reduced.to_component), x.map(reduced.to_outputs)
        )
    return Reanalysis(method, damping, reduced.frequency_hz, responses)
