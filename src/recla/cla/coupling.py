"""The main structure (the launch vehicle), its load cases, and coupling a component to it.

The coupled coordinates are ``x = [q; u_b; u_e]`` (see :mod:`recla`): the component's CB
coordinates first, then the main structure's DOFs that are not on the boundary, in the main
model's order. Coupling is assembly on the shared ``u_b`` (METHOD.md, Eq. 6)::

    M = L_c^T M_c L_c + L_m^T M_m L_m,    K likewise

with ``L_c`` and ``L_m`` Boolean maps from ``x`` to each model's coordinates.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from recla.checks import (
    Matrix,
    fault,
    require_damping_ratios,
    require_finite,
    require_indices,
    require_semidefinite,
    require_shape,
    require_structural_pair,
    warn_if_indefinite,
)
from recla.cms.component import CraigBampton, modal_extent
from recla.dynamics.response import Initial, require_initial
from recla.dynamics.rigid import RoundedPart, unit_roundoff
from recla.errors import InputError, within
from recla.tolerances import PART_INDEFINITE_RTOL, TIME_RESOLUTION_RTOL, UNIFORM_RTOL
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class LoadCase(Value):
    """Force histories on main-structure DOFs, piecewise linear between samples.

    Attributes
    ----------
    time : ndarray, shape (n_t,)
        Uniformly spaced sample times (s).
    dofs : ndarray of int, shape (n_f,)
        Loaded main-structure DOFs.
    force : ndarray, shape (n_f, n_t)
        Force (N) or moment (N m) histories.
    initial : {"rest", "static"}
        How the response starts (:data:`recla.dynamics.response.Initial`): from rest (a lift
        off), or with the elastic modes in static equilibrium with the first force sample (an
        event that begins under load, such as an engine cutoff).
    """

    time: NDArray[np.float64]
    dofs: NDArray[np.int64]
    force: NDArray[np.float64]
    initial: Initial = "rest"

    def __post_init__(self) -> None:
        object.__setattr__(self, "dofs", np.asarray(self.dofs, dtype=np.int64))
        require_shape(self.time, (None,), "/time")
        require_shape(self.force, (self.dofs.size, np.size(self.time)), "/force")
        require_initial(self.initial, "/@initial")

    @property
    def dt(self) -> float:
        """The time step (s), the mean step of :attr:`time` (see :func:`time_step`)."""
        return time_step(self.time)


@dataclass(frozen=True, eq=False, kw_only=True)
class MainStructure(Value):
    """The main structure, held by the vendor.

    Attributes
    ----------
    M, K : ndarray or csr_array, shape (n_m, n_m)
        Mass and stiffness, boundary DOFs included.
    boundary : ndarray of int, shape (n_b,)
        The main DOF that each of the component's boundary coordinates joins.
    zeta : float
        Damping ratio of every system mode.
    outputs : ndarray of int, shape (n_o,)
        Main DOFs whose response is reported.
    loads : mapping of str to LoadCase
    dof_ids : ndarray of int64, shape (n_m, 2), optional
        ``[grid, component]`` of each DOF (component 0 for scalar points and modal
        coordinates), where known.
    units : str or None
        The consistent units of the model, where known.
    """

    M: Matrix
    K: Matrix
    boundary: NDArray[np.int64]
    zeta: float = 0.0
    outputs: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    loads: Mapping[str, LoadCase] = field(default_factory=dict)
    dof_ids: NDArray[np.int64] | None = None
    units: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "boundary", np.asarray(self.boundary, dtype=np.int64))
        object.__setattr__(self, "outputs", np.asarray(self.outputs, dtype=np.int64))
        if self.dof_ids is not None:
            object.__setattr__(self, "dof_ids", np.asarray(self.dof_ids, dtype=np.int64))
            require_shape(self.dof_ids, (self.K.shape[0], 2), "/dof_ids")

    @property
    def n_dofs(self) -> int:
        """The order of the main structure, n_m."""
        return int(self.K.shape[0])


@dataclass(frozen=True, eq=False, kw_only=True)
class CoupledSystem(Value):
    """A component coupled to the main structure.

    Attributes
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        System matrices in ``x = [q; u_b; u_e]``; sparse when the main structure is.
    n_c : int
        Number of component coordinates, which come first in ``x``.
    main_to_system : ndarray of int, shape (n_m,)
        Position in ``x`` of each main-structure DOF.
    rounding : tuple of RoundedPart
        The component's and the main structure's stiffness with the unit roundoff of their
        numbers (:func:`recla.dynamics.rigid.unit_roundoff`), for the rigid-body rule.
    """

    M: Matrix
    K: Matrix
    n_c: int
    main_to_system: NDArray[np.int64]
    rounding: tuple[RoundedPart, ...] = ()


def time_step(time: NDArray[np.float64]) -> float:
    """The step of uniformly sampled ``time`` (s): the mean step ``(t[-1] - t[0]) / (n_t - 1)``,
    which rounding of the stored times (8 digits, float32) barely moves."""
    return float((time[-1] - time[0]) / (np.size(time) - 1))


def check_time(time: NDArray[np.float64], where: str) -> None:
    """Raise InputError unless ``time`` is increasing and uniformly sampled, 2+ samples.

    The step may spread by :data:`~recla.tolerances.UNIFORM_RTOL` of itself plus twice the
    resolution of the stored times, :data:`~recla.tolerances.TIME_RESOLUTION_RTOL` of ``max|t|``.
    """
    time = np.asarray(time)
    if time.ndim != 1 or time.size < 2:
        raise fault(where, f"has shape {time.shape}; need at least 2 samples")
    require_finite(time, where)
    steps = np.diff(time)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise fault(where, f"is not increasing: sample {k + 2} is at {time[k + 1]:.9g} s, "
                           f"sample {k + 1} at {time[k]:.9g} s")
    resolution = TIME_RESOLUTION_RTOL * float(np.max(np.abs(time)))
    spread = float(np.ptp(steps))
    if spread > UNIFORM_RTOL * float(steps.mean()) + 2 * resolution:
        raise fault(where, f"is not uniformly sampled: the step varies from {steps.min():.6g} "
                           f"to {steps.max():.6g} s")


def check_load_case(case: LoadCase, n_m: int, where: str) -> None:
    """Raise InputError unless ``case`` is a valid load case on a model of order ``n_m``.

    ``where`` is the case's dataset path (``/loads/<case>``).
    """
    check_time(case.time, f"{where}/time")
    require_indices(case.dofs, n_m, f"{where}/dofs")
    require_finite(case.force, f"{where}/force")


def check_main_structure(main: MainStructure, model: str = "main") -> int:
    """Raise InputError unless ``main`` is a valid main structure; return its order.

    ``M`` and ``K`` need not be semidefinite on their own: a main structure from a Nastran
    run (the residual less a superelement's contribution) is typically slightly indefinite on
    the interface DOFs, and becomes definite once the component is added. A part indefinite
    by up to ``PART_INDEFINITE_RTOL`` of its largest eigenvalue gets an
    :class:`~recla.checks.IndefinitePartWarning` naming it and by how much (beyond, it is
    refused); :func:`couple` refuses an indefinite coupled system.
    """
    with within(model=model):
        n_m = require_structural_pair(main.M, main.K, definite=False)
        for name, A in (("/M", main.M), ("/K", main.K)):
            require_semidefinite(A, name, rtol=PART_INDEFINITE_RTOL)
            warn_if_indefinite(A, name, model)
        require_indices(main.boundary, n_m, "/boundary")
        require_indices(main.outputs, n_m, "/outputs")
        require_damping_ratios(main.zeta, "/@zeta")
        for name, case in main.loads.items():
            check_load_case(case, n_m, f"/loads/{name}")
    return n_m


def check_units(component: CraigBampton, main: MainStructure) -> None:
    """Refuse a component and a main structure that say they hold different units."""
    if component.units and main.units and component.units != main.units:
        raise InputError(
            f"is {component.units!r} but the main structure's is {main.units!r}: convert one "
            "of them, the coupled matrices would mix units",
            model="component", dataset="/@units",
        )


def system_index(main: MainStructure, n_i: int) -> NDArray[np.int64]:
    """Position in ``x = [q; u_b; u_e]`` of every main-structure DOF."""
    n_m = main.K.shape[0]
    n_b = main.boundary.size
    index = np.empty(n_m, dtype=np.int64)
    other = np.setdiff1d(np.arange(n_m), main.boundary)
    index[main.boundary] = n_i + np.arange(n_b)
    index[other] = n_i + n_b + np.arange(other.size)
    return index


def couple(component: CraigBampton, main: MainStructure) -> CoupledSystem:
    """Join a CB component to the main structure on the shared boundary DOFs.

    Parameters
    ----------
    component : CraigBampton
        Coordinates ``[q; u_b]``, ``n_b`` boundary coordinates.
    main : MainStructure
        ``main.boundary[k]`` is the main DOF joined to the component's boundary coordinate k.

    Returns
    -------
    CoupledSystem

    Raises
    ------
    InputError
        If the units differ, the boundary sizes differ, or the coupled ``M`` or ``K`` is
        indefinite (the system is what the analysis uses; its parts may each be slightly
        indefinite, with a warning).
    """
    check_units(component, main)
    n_m = check_main_structure(main)
    if main.boundary.size != component.n_b:
        surplus = component.n_b - main.boundary.size
        if surplus > 0 and modal_extent(component.M, component.K) == component.n_modes + surplus:
            raise InputError(
                f"is {component.n_modes}, but the matrices hold {component.n_modes + surplus} "
                f"fixed-interface modes and the main structure has {main.boundary.size} "
                "boundary DOFs", model="component", dataset="/@n_modes",
            )
        raise InputError(
            f"has {main.boundary.size} DOFs but the component has {component.n_b} boundary DOFs",
            model="main", dataset="/boundary",
        )
    index = system_index(main, component.n_modes)
    n = component.n_modes + n_m
    L_m = sp.csr_array((np.ones(n_m), (np.arange(n_m), index)), shape=(n_m, n))
    L_c = sp.eye_array(component.n_c, n, format="csr")

    def assemble(A_c: NDArray[np.float64], A_m: Matrix) -> Matrix:
        total = L_c.T @ sp.csr_array(A_c) @ L_c + L_m.T @ sp.csr_array(A_m) @ L_m
        return sp.csr_array(total) if sp.issparse(main.K) else total.toarray()

    rounding = (
        RoundedPart(K=component.K, unit_roundoff=unit_roundoff(component.K),
                    coordinates=np.arange(component.n_c)),
        RoundedPart(K=main.K, unit_roundoff=unit_roundoff(main.K), coordinates=index),
    )
    M, K = assemble(component.M, main.M), assemble(component.K, main.K)
    with within(model="system"):
        require_semidefinite(M, "/M")
        require_semidefinite(K, "/K")
    return CoupledSystem(
        M=M,
        K=K,
        n_c=component.n_c,
        main_to_system=index,
        rounding=rounding,
    )


def loaded_rows(system: CoupledSystem, case: LoadCase) -> NDArray[np.int64]:
    """Positions in ``x`` of the DOFs that ``case`` loads: ``F[rows] = case.force``."""
    return system.main_to_system[case.dofs]
