"""Reanalysis: the coupled response of a changed component from the original CLA package.

A method (:mod:`recla.reanalysis.methods`) gives a :class:`~recla.reanalysis.methods.Galerkin`
basis. :func:`reduce_changed_system` projects the changed system on it::

    M_r = main_M + B^T M~_c B,   K_r = main_K + B^T K~_c B,   C_r = main_C + B^T C~_c B

condenses what the method asks to condense, drops linearly dependent directions
(:func:`independent_directions`) and solves the reduced eigenproblem; modes far above anything
the package or the component describes are solved quasi-statically
(:func:`quasi_static_above`). :func:`reanalyze` then
integrates every load case exactly (modal damping, or the projected damping as a coupled
system), starting as the package says (from rest, or in static equilibrium with the first
force sample), and recovers the component's outputs::

    M_r z'' + C_r z' + K_r z = force [f_j; f_s],    p = T B z

With every system mode kept (and the static modes) every method reproduces the re-run CLA to
roundoff.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.checks import fault
from recla.cla.package import ClaPackage, ModalLoad
from recla.cms.component import CraigBampton, check_craig_bampton
from recla.cms.recovery import CaseResponse, case_response, rigid_part
from recla.dynamics.integrate import (
    ModalRecurrence,
    Response,
    march_modal,
    modal_recurrence,
    solve_coupled,
    static_response,
)
from recla.dynamics.modal import Modes, normal_modes
from recla.dynamics.response import Initial
from recla.dynamics.rigid import RoundedPart
from recla.dynamics.superposition import superpose
from recla.errors import InputError, NumericalError
from recla.reanalysis.methods import METHODS, Galerkin, Method, chosen_method, for_changed
from recla.reanalysis.spurious import SpuriousModeWarning, spurious_directions
from recla.tolerances import (
    DAMPING_ON_STATIC_RTOL,
    DEPENDENT_RTOL,
    QUASI_STATIC_FACTOR,
    SEMIDEFINITE_RTOL,
)
from recla.values import Value

DampingRule = Literal["modal", "projected"]
"""How the reduced changed system is damped (see :func:`reanalyze`)."""

DAMPING_RULES: tuple[DampingRule, ...] = get_args(DampingRule)


SPURIOUS_CHECKED: tuple[Method, ...] = ("residual-vectors", "enriched", "enriched-residual",
                                        "enriched-residual-2", "auto")
"""The methods whose bases are Galerkin projections of the system with more than the package's
modes: the directions giving the original system a mode the package lacks are left out
(:mod:`recla.reanalysis.spurious`)."""


class IndefiniteMassWarning(UserWarning):
    """A method's reduced mass has negative directions (Eq. 8 with a mass reduction)."""


class ResidualVectorsDroppedWarning(UserWarning):
    """The enriched-residual basis kept none of the package's residual vectors: its answer
    is the enriched method's (docs/accuracy.md, "A fragile block")."""


def _negative_directions(lam: NDArray[np.float64]) -> tuple[int, float]:
    """How many of a matrix's eigenvalues ``lam`` are negative beyond roundoff, and the most
    negative one relative to the largest."""
    scale = max(float(np.abs(lam).max(initial=0.0)), 1e-300)
    negative = lam < -SEMIDEFINITE_RTOL * scale
    return int(negative.sum()), float(lam.min(initial=0.0) / scale)


def _require_mass(lam: NDArray[np.float64], method: Method) -> None:
    """Refuse a reduced mass, given by its ascending eigenvalues ``lam``, with no positive
    direction beyond the roundoff of its largest one: no reanalysis of it exists, and the mode
    solver would only say that "M" has no mass. A basis built on rounding noise does this (a
    residual vector on a flexibility eigenvalue of 2e-17 gave a reduced mass of -4.6e294); it
    is the library's basis, not the user's input, that is at fault.

    Raises
    ------
    NumericalError
        Naming the method and the reduced mass's extreme eigenvalues.
    """
    if lam.size and lam[-1] <= SEMIDEFINITE_RTOL * abs(float(lam[0])):
        raise NumericalError(
            f"{method!r} gives a reduced changed system with no positive mass (its "
            f"eigenvalues run from {lam[0]:.3g} to {lam[-1]:.3g}): the method's basis is "
            "degenerate for this package; try another method", parameter="method")


@dataclass(frozen=True, eq=False, kw_only=True)
class ReducedSystem(Value):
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
    residual_force : ndarray, shape (n_r, n_c), or None
        Reduced force from each load's residual force ``X^T F``, where the basis uses it
        (:attr:`recla.reanalysis.methods.Galerkin.residual_force`).
    residual_force_2 : ndarray, shape (n_r, n_c), or None
        The same from ``X_2^T F`` (:attr:`recla.reanalysis.methods.Galerkin.residual_force_2`).
    """

    M: NDArray[np.float64]
    C: NDArray[np.float64]
    K: NDArray[np.float64]
    modes: Modes
    to_component: NDArray[np.float64]
    to_outputs: NDArray[np.float64]
    force: NDArray[np.float64]
    residual_force: NDArray[np.float64] | None = None
    residual_force_2: NDArray[np.float64] | None = None

    def load(self, load: ModalLoad) -> NDArray[np.float64]:
        """The reduced force history (n_r, n_t) of one of the package's load cases."""
        force = self.force @ np.vstack([load.modal_force, load.static_force])
        if self.residual_force is not None and load.residual_force is not None:
            force = force + self.residual_force @ load.residual_force
        if self.residual_force_2 is not None and load.residual_force_2 is not None:
            force = force + self.residual_force_2 @ load.residual_force_2
        return force

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Frequencies of the reduced changed system (Hz)."""
        return self.modes.frequency_hz


@dataclass(frozen=True, eq=False, kw_only=True)
class Reanalysis(Value):
    """A reanalysis result.

    Attributes
    ----------
    method : Method
        The method asked for.
    damping : {"modal", "projected"}
        The damping rule used.
    frequency_hz : ndarray
        Frequencies of the reduced changed system (Hz).
    responses : mapping of str to CaseResponse
        In the changed component's CB coordinates.
    """

    method: Method
    damping: DampingRule
    frequency_hz: NDArray[np.float64]
    responses: Mapping[str, CaseResponse]
    chosen_method: Method | None = None
    """For ``"auto"``, the method it chose (:func:`recla.reanalysis.methods.chosen_method`)."""
    residual_forced: bool = False
    """Whether the basis's residual vectors got the loads' residual forces (``enriched-residual``
    on a package that carries them: :attr:`recla.cla.package.ModalLoad.residual_force`)."""

    @property
    def basis(self) -> Method:
        """The method whose basis was used: ``chosen_method`` for ``"auto"``, else ``method``."""
        return self.chosen_method or self.method


def check_changed(package: ClaPackage, changed: CraigBampton) -> None:
    """Raise InputError unless ``changed`` can replace the package's component slot by slot.

    Errors name the model ``"changed"``; the sizes are compared with the package's component.
    """
    check_craig_bampton(changed, "changed")
    original = package.component
    if changed.n_modes != original.n_modes:
        raise InputError(
            f"is {changed.n_modes} but the package's component has {original.n_modes} modes",
            model="changed", dataset="/@n_modes",
        )
    if changed.n_b != original.n_b:
        raise InputError(
            f"has {changed.n_b} boundary DOFs but the package's component has {original.n_b}",
            model="changed", dataset="/M",
        )
    if changed.units and original.units and changed.units != original.units:
        raise InputError(
            f"is {changed.units!r} but the package's component is in {original.units!r}: "
            "convert the changed component to the package's units",
            model="changed", dataset="/@units",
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
    package: ClaPackage, changed: CraigBampton, method: Method = "projection",
    check: bool = True, basis: Galerkin | None = None,
) -> ReducedSystem:
    """Project the changed system on ``method``'s basis.

    Parameters
    ----------
    package : ClaPackage
        The original CLA.
    changed : CraigBampton
        The changed component; its slot k replaces the original slot k.
    method : Method
        One of :data:`~recla.reanalysis.methods.METHODS`.
    check : bool
        Check the changed component against the package (:func:`check_changed`); False when
        the caller has already (a trust indicator's companions, after the reanalysis).
    basis : Galerkin, optional
        ``package_basis(package, method)`` (:func:`recla.reanalysis.methods.package_basis`),
        if already built: it depends on the package alone.

    Returns
    -------
    ReducedSystem
    """
    if method not in METHODS:
        raise fault("method", f"is {method!r}; choose from {', '.join(METHODS)}")
    if check:
        check_changed(package, changed)
    if basis is None:
        g = METHODS[method](package, changed)
    else:
        g = for_changed(basis, package, changed, method)
    kept, offered = g.residual_vectors
    if offered and not kept:
        ran = chosen_method(package) if method == "auto" else method
        warnings.warn(ResidualVectorsDroppedWarning(
            f"none of the package's {offered} residual vector{'s' if offered > 1 else ''} "
            f"stayed in the {ran} basis: "
            "their part outside the modes and the enrichment is not resolved at the data's "
            "precision (docs/accuracy.md, 'A fragile block'), so this answer is the enriched "
            "method's"), stacklevel=2)
    c = g.coords
    M_r, K_r, C_r = (
        main + g.B.T @ X @ g.B for main, X in ((g.main_M, c.M), (g.main_K, c.K), (g.main_C, c.C))
    )
    diagonal = np.diag(M_r)
    if diagonal.size and diagonal.max() <= SEMIDEFINITE_RTOL * np.abs(diagonal).max():
        # No positive diagonal, which a mass with a positive direction has: look closer
        # before the independent directions, which need one.
        _require_mass(la.eigvalsh((M_r + M_r.T) / 2), method)
    T = _guyan(K_r, g.condense) if g.condense else np.eye(K_r.shape[0])
    M_r, K_r, C_r = (T.T @ A @ T for A in (M_r, K_r, C_r))
    T_k = independent_directions(M_r, K_r)
    M_r, K_r, C_r = (T_k.T @ A @ T_k for A in (M_r, K_r, C_r))
    T = T @ T_k
    if method in SPURIOUS_CHECKED:
        P, hz = spurious_directions(package, g, T)
        if hz.size:
            warnings.warn(SpuriousModeWarning(
                f"{method}: left out {hz.size} direction(s) of the basis in which the original "
                f"system would have a mode below the package's highest "
                f"({package.frequency_hz.max():.4g} Hz) that the package does not have "
                f"({', '.join(f'{f:.4g}' for f in hz)} Hz): rounding, not structure "
                "(recla.reanalysis.spurious)"), stacklevel=2)
            M_r, K_r, C_r = (P.T @ A @ P for A in (M_r, K_r, C_r))
            T = T @ P
    M_r, K_r, C_r = ((A + A.T) / 2 for A in (M_r, K_r, C_r))
    lam = la.eigvalsh(M_r)
    _require_mass(lam, method)  # what the independent directions leave of it
    n_negative, worst = _negative_directions(lam)
    if n_negative:
        warnings.warn(
            f"{method}: the reduced mass has {n_negative} negative direction(s) (down to "
            f"{worst:.2g} of the largest), treated as massless: Eq. 8 gives the residual "
            "coordinates only the mass change, and this change removes mass; "
            "residual-vectors keeps their inertia and stays positive definite",
            IndefiniteMassWarning,
            stacklevel=2,
        )
    to_component = c.T @ g.B @ T
    rounding = (
        RoundedPart(K=changed.K, unit_roundoff=changed.stiffness_roundoff,
                    coordinates=to_component),
        RoundedPart(K=package.component.K, unit_roundoff=package.component.stiffness_roundoff,
                    coordinates=g.B @ T),
    )
    cutoff = QUASI_STATIC_FACTOR * max(
        float(changed.frequency_hz.max(initial=0.0)), float(package.frequency_hz.max(initial=0.0))
    )
    return ReducedSystem(
        M=M_r,
        C=C_r,
        K=K_r,
        modes=quasi_static_above(normal_modes(M_r, K_r, rounding=rounding), cutoff),
        to_component=to_component,
        to_outputs=g.to_outputs @ T,
        force=T.T @ g.force,
        residual_force=None if g.residual_force is None else T.T @ g.residual_force,
        residual_force_2=None if g.residual_force_2 is None else T.T @ g.residual_force_2,
    )


def quasi_static_above(modes: Modes, cutoff_hz: float) -> Modes:
    """The modes above ``cutoff_hz`` moved to the static modes, as ``phi / omega``.

    Notes
    -----
    A static mode ``psi`` with ``psi^T K psi = 1`` follows its force, ``q = psi^T F``
    (:func:`recla.dynamics.integrate.static_response`), so ``psi = phi / omega`` gives the
    mode's quasi-static response ``phi phi^T F / omega^2`` and its acceleration from the
    force's second derivative. A reduced basis can hold directions of almost no mass (the
    residual vectors of massless beam rotations): their Ritz frequencies are thousands of
    times above anything the package or the component describes (7 MHz on the paper's beam,
    whose highest mode is 2.2 kHz), and a load that starts with a step makes them ring at
    the amplitude of the load over their tiny mass. Above :data:`QUASI_STATIC_FACTOR` times the
    highest frequency of the data they are solved quasi-statically instead.
    """
    high = modes.omega > 2 * np.pi * cutoff_hz
    if not high.any():
        return modes
    Psi = np.hstack([modes.Psi, modes.Phi[:, high] / modes.omega[high]])
    return Modes(modes.omega[~high], modes.Phi[:, ~high], Psi)


def nearest_damping(
    frequency_hz: NDArray[np.float64], zeta: NDArray[np.float64], new_hz: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each new mode's damping ratio: that of the original mode nearest in frequency."""
    if frequency_hz.size == 0:
        return np.zeros_like(new_hz)
    nearest = np.argmin(np.abs(new_hz[:, None] - frequency_hz[None, :]), axis=1)
    return zeta[nearest]


def _solve_reduced(
    reduced: ReducedSystem,
    package: ClaPackage,
    force: NDArray[np.float64],
    h: float,
    damping: DampingRule,
    initial: Initial = "rest",
    plans: dict[float, ModalRecurrence] | None = None,
) -> tuple[Response, Response]:
    """The modal response ``Q`` of the reduced system's modes (rigid-body modes first) to the
    reduced force (n_r, n_t), and ``Q_s`` of its static modes: the reduced coordinates are
    ``Phi Q + Psi Q_s`` (:func:`recla.dynamics.superposition.superpose`).

    Both damping rules start the same way (``initial``): the elastic modes from rest or in
    static equilibrium with the first force sample, the rigid-body modes from rest. With the
    projected damping the rigid-body modes are integrated apart from the elastic ones
    (:func:`~recla.dynamics.coupled.coupled_recurrence`), exactly as with modal damping.
    ``plans`` keeps the modal recurrences by time step for the next load case (modal damping).
    """
    modes = reduced.modes
    Phi, Psi = modes.Phi, modes.Psi
    rigid = modes.omega == 0
    if damping == "modal":
        plans = {} if plans is None else plans
        if h not in plans:
            zeta = nearest_damping(package.frequency_hz, package.zeta, modes.frequency_hz)
            plans[h] = modal_recurrence(modes.omega, zeta, h, rigid=rigid)
        Q = march_modal(plans[h], Phi.T @ force, initial=initial)
    else:
        C = Phi.T @ reduced.C @ Phi
        if _negative_directions(la.eigvalsh(C))[0]:
            raise NumericalError(
                "the projected damping of this basis is indefinite (the original component's "
                "damping subtracted through the modes)",
                parameter="damping",
            )
        on_static = np.abs(reduced.C @ Psi).max(initial=0.0)
        if on_static > DAMPING_ON_STATIC_RTOL * max(np.abs(reduced.C).max(initial=0.0), 1e-300):
            raise NumericalError(
                "the projected damping acts on massless coordinates", parameter="damping"
            )
        Q = solve_coupled(np.eye(Phi.shape[1]), C, np.diag(modes.omega**2), Phi.T @ force, h,
                          initial=initial)
    return Q, static_response(Psi.T @ force, h)


def reanalyze(
    package: ClaPackage,
    changed: CraigBampton,
    *,
    method: Method = "projection",
    damping: DampingRule = "modal",
    check: bool = True,
    basis: Galerkin | None = None,
) -> Reanalysis:
    """Predict the coupled response of the system with the ``changed`` component.

    Parameters
    ----------
    package : ClaPackage
        The original CLA: modes at the component, modal forces, the original component.
    changed : CraigBampton
        The changed component, same number of modes and boundary DOFs; its mode k replaces
        the original mode k (pair them first with :func:`recla.reanalysis.pairing.pair_modes`
        if the change reorders them).
    method : Method
        The Galerkin basis (:data:`~recla.reanalysis.methods.METHODS`):

        * ``"projection"``: the original system modes (Eq. 12);
        * ``"conversion"``: the same, with each component mode's stiffness change turned
          into a mass change (Eq. 33);
        * ``"residual"``, ``"residual-guyan"``, ``"residual-vectors"``: the modes plus the
          vendor's residual vectors (Eq. 8; its Guyan form, Eq. 34; with their own residual
          mass); they need the package's residual flexibility;
        * ``"enriched"``: the modes plus unit vectors on the component's modal coordinates;
          ``"enriched-residual"`` adds the residual vectors (needs the residual flexibility);
          ``"enriched-residual-2"`` their second block too (needs ``/residual/second``);
        * ``"auto"``: the most complete of these the package allows
          (:func:`recla.reanalysis.methods.chosen_method`), recorded in ``chosen_method``.
    damping : {"modal", "projected"}
        ``"modal"`` gives each mode of the reduced system the damping ratio of the original
        mode nearest in frequency, the rule the re-run CLA follows. ``"projected"`` uses the
        literal ``c_j + B^T dC B`` with ``C_c`` from each component's ``zeta``; the reduced
        equations are then coupled through damping and solved as such.
    check : bool
        Check the changed component against the package first (:func:`check_changed`);
        False only when the caller has already checked this pair.
    basis : Galerkin, optional
        The method's :func:`recla.reanalysis.methods.package_basis`, if already built (a sweep
        builds it once for all its variants).

    Returns
    -------
    Reanalysis
        Responses in the changed component's CB coordinates and at the main outputs.
    """
    if damping not in DAMPING_RULES:
        raise fault("damping", f"is {damping!r}; choose from {', '.join(DAMPING_RULES)}")
    if not package.loads:
        raise InputError("holds no load case: there is nothing to reanalyze", model="package",
                         dataset="/loads")
    reduced = reduce_changed_system(package, changed, method, check, basis)
    responses: dict[str, CaseResponse] = {}
    plans: dict[float, ModalRecurrence] = {}
    for name, load in package.loads.items():
        force = reduced.load(load)
        Q, Q_s = _solve_reduced(reduced, package, force, load.dt, damping, load.initial,
                                plans)
        p, outputs = (superpose(Q, Q_s, T @ reduced.modes.Phi, T @ reduced.modes.Psi)
                      for T in (reduced.to_component, reduced.to_outputs))
        Phi_r = reduced.modes.Phi[:, reduced.modes.omega == 0]
        rigid = rigid_part(changed, Q.rows(reduced.modes.omega == 0),
                           reduced.to_component @ Phi_r, reduced.to_outputs @ Phi_r)
        responses[name] = case_response(changed, load.time, p, outputs, rigid)
    return Reanalysis(
        method=method, damping=damping, frequency_hz=reduced.frequency_hz, responses=responses,
        chosen_method=chosen_method(package) if method == "auto" else None,
        residual_forced=reduced.residual_force is not None,
    )
