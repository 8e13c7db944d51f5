"""The coupled loads analysis (CLA), and the package it hands to the component's owner.

The vendor couples the component to the main structure, solves the system modes, keeps the
lowest ``n_j`` of them and integrates the modal equations (METHOD.md, Eq. 2-3)::

    Q'' + c_j Q' + k_j Q = f_j,    f_j = phi^T F,    x = phi Q

with ``k_j = diag(omega_j^2)`` and ``c_j = diag(2 zeta omega_j)``: the modal damping rule, one
ratio ``zeta`` for every system mode. Each load case starts from rest or, for an event that
begins under load (an engine cutoff), with the elastic modes in static equilibrium with its
first force sample, ``Q_e(0) = f_e(0) / omega_e^2``, and the rigid-body modes at rest
(``initial``, pyyeti's ``static_ic``). Keeping every mode (and the static modes of the massless
directions) makes this the full, exact CLA: the reference for every reanalysis.

Only the rows of phi at the component's coordinates, the modal data and the modal forces leave
the vendor: that is the :class:`ClaPackage`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault, require_shape
from recla.cla.coupling import MainStructure, couple, loaded_rows, time_step
from recla.cla.residual import (
    ResidualFlexibility,
    flexibility_of,
    residual_solver,
    residual_vectors,
    second_residual_vectors,
    with_dropped_load,
    with_dropped_load_2,
    with_dropped_modes,
)
from recla.cms.component import CraigBampton, check_craig_bampton
from recla.cms.recovery import CaseResponse, case_response, rigid_part
from recla.dynamics.integrate import solve_modal, static_response
from recla.dynamics.modal import Modes, normal_modes, require_rigid_kept, warn_if_cluster_split
from recla.dynamics.response import Initial, require_initial
from recla.dynamics.rigid import unit_roundoff
from recla.dynamics.superposition import superpose
from recla.errors import InputError
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class ModalLoad(Value):
    """A load case in modal coordinates.

    Attributes
    ----------
    time : ndarray, shape (n_t,)
        Sample times (s).
    modal_force : ndarray, shape (n_j, n_t)
        ``phi^T F``.
    static_force : ndarray, shape (n_s, n_t)
        ``Psi^T F`` on the static modes (``n_s = 0`` for a truncated CLA).
    initial : {"rest", "static"}
        How the response starts (:data:`recla.dynamics.response.Initial`); a reanalysis
        starts its own modes the same way.
    residual_force : ndarray, shape (n_c, n_t), or None
        ``X^T F`` on the package's residual vectors (:mod:`recla.cla.residual`), where the
        vendor computed the residual flexibility with this load: the static displacement the
        dropped modes give the component's coordinates.
    residual_force_2 : ndarray, shape (n_c, n_t), or None
        ``X_2^T F`` on the second block of residual vectors
        (:class:`recla.cla.residual.SecondResidual`), where the package has it.
    """

    time: NDArray[np.float64]
    modal_force: NDArray[np.float64]
    static_force: NDArray[np.float64]
    initial: Initial = "rest"
    residual_force: NDArray[np.float64] | None = None
    residual_force_2: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        n_t = np.size(self.time)
        require_shape(self.time, (n_t,), "/time")
        require_shape(self.modal_force, (None, n_t), "/modal_force")
        require_shape(self.static_force, (None, n_t), "/static_force")
        for name, force in (("residual_force", self.residual_force),
                            ("residual_force_2", self.residual_force_2)):
            if force is not None:
                require_shape(force, (None, n_t), f"/{name}")
        require_initial(self.initial, "/@initial")

    @property
    def dt(self) -> float:
        """The time step (s), the mean step of :attr:`time`."""
        return time_step(self.time)


@dataclass(frozen=True, eq=False, kw_only=True)
class ClaPackage(Value):
    """What the vendor hands back: truncated system modes at the component, and the loads.

    Attributes
    ----------
    frequency_hz : ndarray, shape (n_j,)
        Retained system modes (Hz), ascending, rigid modes included.
    zeta : ndarray, shape (n_j,)
        Their damping ratios.
    phi_component : ndarray, shape (n_c, n_j)
        Mass-normalised system modes at the component's CB coordinates.
    phi_outputs : ndarray, shape (n_o, n_j)
        The same modes at the main-structure output DOFs.
    outputs : ndarray of int, shape (n_o,)
        The main-structure output DOFs.
    loads : mapping of str to ModalLoad
    component : CraigBampton
        The component that was coupled.
    responses : mapping of str to CaseResponse
        The CLA's own responses.
    static_component, static_outputs : ndarray, shapes (n_c, n_s), (n_o, n_s)
        Static modes at the component and at the outputs; ``n_s = 0`` unless every mode was
        kept (or they were asked for).
    residual : ResidualFlexibility or None
        The residual vectors of the truncation at the component and the outputs
        (:mod:`recla.cla.residual`), if the vendor computed them. Every load then carries
        its :attr:`ModalLoad.residual_force`, or none does (a package from before it).
    """

    frequency_hz: NDArray[np.float64]
    zeta: NDArray[np.float64]
    phi_component: NDArray[np.float64]
    phi_outputs: NDArray[np.float64]
    outputs: NDArray[np.int64]
    loads: Mapping[str, ModalLoad]
    component: CraigBampton
    static_component: NDArray[np.float64]
    static_outputs: NDArray[np.float64]
    responses: Mapping[str, CaseResponse] = field(default_factory=dict)
    residual: ResidualFlexibility | None = None

    def __post_init__(self) -> None:
        n_j, n_c, n_o = np.size(self.frequency_hz), self.component.n_c, np.size(self.outputs)
        require_shape(self.frequency_hz, (n_j,), "/modes/frequency_hz")
        require_shape(self.zeta, (n_j,), "/modes/zeta")
        require_shape(self.phi_component, (n_c, n_j), "/modes/phi_component")
        require_shape(self.phi_outputs, (n_o, n_j), "/modes/phi_outputs")
        n_s = np.shape(self.static_component)[-1] if np.ndim(self.static_component) == 2 else -1
        require_shape(self.static_component, (n_c, max(n_s, 0)), "/modes/static_component")
        require_shape(self.static_outputs, (n_o, max(n_s, 0)), "/modes/static_outputs")
        for name, load in self.loads.items():
            require_shape(load.modal_force, (n_j, None), f"/loads/{name}/modal_force")
            require_shape(load.static_force, (n_s, None), f"/loads/{name}/static_force")
        if self.residual is not None:
            require_shape(self.residual.flexibility, (n_c, n_c), "/residual/flexibility")
            require_shape(self.residual.outputs, (n_o, n_c), "/residual/outputs")
        forced = [name for name, load in self.loads.items() if load.residual_force is not None]
        unforced = [name for name in self.loads if name not in forced]
        for name in forced:
            require_shape(self.loads[name].residual_force, (n_c, None),
                          f"/loads/{name}/residual_force")
        if forced and (self.residual is None or unforced):
            missing = ("/residual" if self.residual is None
                       else f"/loads/{unforced[0]}/residual_force")
            raise fault(f"/loads/{forced[0]}/residual_force",
                        f"needs {missing} too: residual forces go with the residual "
                        "flexibility, for every load case")
        self._check_second_forces(forced)

    def _check_second_forces(self, forced: list[str]) -> None:
        """The second residual forces go with ``/residual/second``, on every forced case."""
        second = [name for name, load in self.loads.items() if load.residual_force_2 is not None]
        for name in second:
            if name not in forced:
                raise fault(f"/loads/{name}/residual_force_2",
                            f"needs /loads/{name}/residual_force too")
            require_shape(self.loads[name].residual_force_2, (self.component.n_c, None),
                          f"/loads/{name}/residual_force_2")
        has_block = self.residual is not None and self.residual.second is not None
        if second and (not has_block or len(second) < len(forced)):
            missing = ("/residual/second" if not has_block else
                       f"/loads/{sorted(set(forced) - set(second))[0]}/residual_force_2")
            raise fault(f"/loads/{second[0]}/residual_force_2",
                        f"needs {missing} too: second residual forces go with the second "
                        "block of residual vectors, for every load case")

    @property
    def has_residual_forces(self) -> bool:
        """Whether the loads carry their residual forces (:attr:`ModalLoad.residual_force`)."""
        return bool(self.loads) and all(
            load.residual_force is not None for load in self.loads.values())

    @property
    def has_second_residual_forces(self) -> bool:
        """Whether the loads carry their forces on the second block of residual vectors
        (:attr:`ModalLoad.residual_force_2`)."""
        return self.has_residual_forces and all(
            load.residual_force_2 is not None for load in self.loads.values())

    @property
    def unit_roundoff(self) -> float:
        """The unit roundoff of the numbers the package's frequencies, mode shapes at the
        component and residual flexibility were stored with, the coarsest of them
        (:func:`recla.dynamics.rigid.unit_roundoff`): ``eps / 2`` for float64 data.

        The frequencies count as much as the shapes: rounded to float32 as well (as a
        Nastran eigenvalue table may hold them) they moved the SC-LV case set from 19 to 30
        rows above the floor on float32 shapes, until the methods took them from the shapes
        (:mod:`recla.cla.frequencies`; docs/accuracy.md, "The frequencies rounded too")."""
        arrays = [self.frequency_hz, self.phi_component]
        if self.residual is not None:
            arrays.append(self.residual.flexibility)
        return max(unit_roundoff(a) for a in arrays)

    @property
    def omega(self) -> NDArray[np.float64]:
        """Circular frequencies (rad/s)."""
        return 2 * np.pi * self.frequency_hz

    @property
    def n_static(self) -> int:
        """The number of static modes in the package."""
        return int(self.static_component.shape[1])

    @property
    def n_modes(self) -> int:
        """The number of retained system modes, n_j."""
        return int(self.frequency_hz.size)

    @property
    def n_rigid(self) -> int:
        """The number of rigid-body modes among them."""
        return int(np.count_nonzero(self.frequency_hz == 0.0))


def run_cla(
    main: MainStructure,
    component: CraigBampton,
    *,
    n_modes: int | None = None,
    fmax: float | None = None,
    static: bool = False,
    residual: bool = False,
    initial: Initial | None = None,
) -> ClaPackage:
    """Run the CLA of ``component`` on ``main`` and package the result.

    Parameters
    ----------
    main : MainStructure
        The main structure with its load cases.
    component : CraigBampton
        The component in CB form.
    n_modes, fmax : optional
        Keep the lowest ``n_modes`` system modes, or every mode up to ``fmax`` Hz. With neither
        option every mode is kept (with the static modes): the full, exact CLA.
    static : bool
        Keep the static modes of the massless directions with a truncated set too. They do
        not change the CLA's own response to loads on massive DOFs, but they let a reanalysis
        follow how a changed component changes the static coupling of massless coordinates
        (beam rotations at the interface).
    residual : bool
        Also compute the residual flexibility of the truncation at the component and the
        outputs (:func:`recla.cla.residual.residual_flexibility`), for the residual methods.
    initial : {"rest", "static"}, optional
        How every load case starts (:data:`recla.dynamics.response.Initial`); by default as
        each case says (:attr:`LoadCase.initial <recla.cla.coupling.LoadCase.initial>`). The
        package records it per case, and a reanalysis follows it.

    Returns
    -------
    ClaPackage
        Each case's responses carry the rigid-body modes' share
        (:class:`~recla.cms.recovery.RigidPart`).
    """
    check_craig_bampton(component)
    if initial is not None:
        require_initial(initial, "initial")
    if not main.loads:
        raise InputError(
            "holds no load case: a CLA package needs at least one (/loads/<case>/{time, dofs, "
            "force})", model="main", dataset="/loads",
        )
    system = couple(component, main)
    modes: Modes = normal_modes(system.M, system.K, n_modes=n_modes, fmax=fmax, static=static,
                                rounding=system.rounding)
    zeta = np.full(modes.omega.size, main.zeta)
    n_c = system.n_c
    out_rows = system.main_to_system[main.outputs]
    solve = residual_solver(system.M, system.K, modes) if residual else None
    X, G = (residual_vectors(system.M, system.K, modes, np.arange(n_c), solve) if residual
            else (None, None))
    X_2 = None if X is None else second_residual_vectors(system.M, system.K, modes, X, solve)
    phi_c, phi_o = modes.Phi[:n_c], modes.Phi[out_rows]
    psi_c, psi_o = modes.Psi[:n_c], modes.Psi[out_rows]
    loads: dict[str, ModalLoad] = {}
    responses: dict[str, CaseResponse] = {}
    rigid = slice(0, modes.n_rigid)
    for name, case in main.loads.items():
        rows = loaded_rows(system, case)
        load = ModalLoad(
            time=case.time,
            modal_force=modes.Phi[rows].T @ case.force,
            static_force=modes.Psi[rows].T @ case.force,
            initial=initial or case.initial,
            residual_force=None if X is None else X[rows].T @ case.force,
            residual_force_2=None if X_2 is None else X_2[rows].T @ case.force,
        )
        Q = solve_modal(modes.omega, zeta, load.modal_force, load.dt, initial=load.initial,
                        rigid=modes.omega == 0)
        Q_s = static_response(load.static_force, load.dt)
        loads[name] = load
        responses[name] = case_response(
            component, case.time, superpose(Q, Q_s, phi_c, psi_c), superpose(Q, Q_s, phi_o, psi_o),
            rigid_part(component, Q.rows(rigid), phi_c[:, rigid], phi_o[:, rigid]),
        )
    flexibility = (None if X is None or G is None
                   else flexibility_of(X, G, system.M, out_rows, X_2))
    return ClaPackage(
        frequency_hz=modes.frequency_hz,
        zeta=zeta,
        phi_component=phi_c,
        phi_outputs=phi_o,
        outputs=np.asarray(main.outputs, dtype=np.int64),
        loads=loads,
        component=component,
        static_component=psi_c,
        static_outputs=psi_o,
        responses=responses,
        residual=flexibility,
    )


def truncated(
    package: ClaPackage, n_modes: int, static: bool = False, residual: bool = False
) -> ClaPackage:
    """The package a CLA keeping only the lowest ``n_modes`` modes would hand back.

    Parameters
    ----------
    package : ClaPackage
        A package with at least ``n_modes`` modes (typically every mode).
    n_modes : int
        Modes to keep, rigid ones included.
    static : bool
        Keep the package's static modes.
    residual : bool
        Carry the package's residual flexibility over, with the dropped modes added to it
        (:func:`recla.cla.residual.with_dropped_modes`), and its loads' residual forces
        (:func:`recla.cla.residual.with_dropped_load`). A complete package with residual
        flexibility (zero) so gives the exact residual of any truncation.

    Returns
    -------
    ClaPackage
        Without responses (those of ``package`` belong to its own truncation).
    """
    if not 1 <= n_modes <= package.frequency_hz.size:
        raise fault("n_modes", f"cannot keep {n_modes} of {package.frequency_hz.size} modes")
    require_rigid_kept(package.omega, n_modes)
    warn_if_cluster_split(package.omega, n_modes)
    n_s = package.n_static if static else 0
    drop, dropped_static = slice(n_modes, None), slice(n_s, None)
    flexibility = None
    if residual:
        if package.residual is None:
            raise InputError(
                "is missing: cannot add the dropped modes to it", model="package",
                dataset="/residual",
            )
        flexibility = with_dropped_modes(
            package.residual,
            package.phi_component[:, drop],
            package.phi_outputs[:, drop],
            package.omega[drop],
            package.static_component[:, dropped_static],
            package.static_outputs[:, dropped_static],
        )

    def residual_force(load: ModalLoad) -> NDArray[np.float64] | None:
        if not residual or load.residual_force is None:
            return None
        return with_dropped_load(
            load.residual_force, package.phi_component[:, drop], package.omega[drop],
            load.modal_force[drop], package.static_component[:, dropped_static],
            load.static_force[dropped_static])

    def residual_force_2(load: ModalLoad) -> NDArray[np.float64] | None:
        if not residual or load.residual_force_2 is None:
            return None
        return with_dropped_load_2(load.residual_force_2, package.phi_component[:, drop],
                                   package.omega[drop], load.modal_force[drop])

    loads = {
        name: load.with_(modal_force=load.modal_force[:n_modes],
                         static_force=load.static_force[:n_s],
                         residual_force=residual_force(load),
                         residual_force_2=residual_force_2(load))
        for name, load in package.loads.items()
    }
    return package.with_(
        frequency_hz=package.frequency_hz[:n_modes],
        zeta=package.zeta[:n_modes],
        phi_component=package.phi_component[:, :n_modes],
        phi_outputs=package.phi_outputs[:, :n_modes],
        loads=loads,
        responses={},
        static_component=package.static_component[:, :n_s],
        static_outputs=package.static_outputs[:, :n_s],
        residual=flexibility,
    )


def without_residual_forces(package: ClaPackage) -> ClaPackage:
    """``package`` with its loads' residual forces left out: what a vendor who gives only the
    residual flexibility hands back (the methods then leave the residual vectors unforced)."""
    return package.with_(loads={name: load.with_(residual_force=None, residual_force_2=None)
                                for name, load in package.loads.items()})
