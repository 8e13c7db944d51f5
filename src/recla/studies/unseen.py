"""Loads that a truncated package cannot see: what its data leave undetermined.

A package of ``n_j`` retained system modes holds, of a load case's force ``F`` (n_m, n_t) on
the main structure, only its modal forces ``Phi_j^T F`` on the retained modes (and, if it
keeps the static modes of the massless directions, their forces ``Psi^T F``; a truncated
package drops them by default). Any part of the load orthogonal to those
shapes on the main structure's DOFs is invisible in the package, however hard it drives the
dropped modes. So two launch vehicles with the same modes but loads that differ by such a
part hand the spacecraft side the same package, while their coupled responses, and so the
true error of any reanalysis, differ.

:func:`unseen_loads` builds that family on a model whose main structure is known (the
demonstrations, the real model): the load of each case with its unseen part scaled by
``scale``. ``scale = 1`` is the case itself, ``0`` removes the unseen part, ``2`` doubles it.
Every member gives the same truncated package to rounding, and so the same reanalysis and the
same trust estimate (:mod:`recla.reanalysis.trust`); only the re-run differs. The spread of
the true error over the family is what no indicator built from the package can resolve:
an indicator never below the true error for every member is at least the family's largest
true error, so within 3 times of a member's only if the family's errors span less than 3.

Notes
-----
With ``S`` the main structure's DOFs other than the interface (the loads a launch vehicle
applies), ``Phi_S`` (n_S, n_j) the retained system modes there and ``Q`` an orthonormal basis
of their span (with the static modes of the massless directions, ``Psi_S``, added to it for a
package that keeps them: it sees their forces too), a load ``F_S`` splits into::

    F_S = Q Q^T F_S + (I - Q Q^T) F_S = F_seen + F_unseen,    Phi_S^T F_unseen = 0.

``F(scale) = F_seen + scale F_unseen`` has the same modal forces on every retained mode,
rigid-body modes included, so the same load resultants. The unseen part is Euclidean, not
mass-orthogonal: ``scale = 0`` does not leave the dropped modes unloaded, it leaves them the
share of ``F_seen`` they see. Loads on the interface DOFs are left out of ``S`` since a
changed component moves them; a case loading only the interface has no unseen part.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault
from recla.cla.coupling import LoadCase, MainStructure, couple
from recla.cms.component import CraigBampton
from recla.dynamics.modal import normal_modes, splits_cluster

EPS = float(np.finfo(float).eps)


def seen_basis(main: MainStructure, component: CraigBampton, n_modes: int,
               static: bool = False) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """The launch vehicle's DOFs ``S`` and an orthonormal basis of what a package of the
    lowest ``n_modes`` system modes sees of a load on them (module Notes); with ``static``,
    of a package that keeps the static modes too (:func:`recla.cla.package.run_cla`'s
    ``static``).

    Returns
    -------
    support : ndarray of int, shape (n_S,)
        The main-structure DOFs other than the interface, ascending.
    Q : ndarray, shape (n_S, r)
        Orthonormal columns spanning the retained modes (and static modes) on ``support``.

    Raises
    ------
    InputError
        If ``n_modes`` is not between 1 and the system's order, or cuts a cluster of modes
        (the retained span would then be arbitrary, parameter ``n_modes``).

    Notes
    -----
    Every mode of the coupled system is solved (the dense path of
    :func:`recla.dynamics.modal.normal_modes`), as the all-mode re-run that the study
    compares against does anyway: this is for models of a few thousand DOFs (the
    demonstrations, the real model), not for the 100,000-DOF launch vehicle.
    """
    system = couple(component, main)
    modes = normal_modes(system.M, system.K, rounding=system.rounding)
    if not 0 < n_modes <= modes.omega.size:
        raise fault("n_modes", f"is {n_modes}; choose 1 to {modes.omega.size}")
    if splits_cluster(modes.omega, n_modes):
        raise fault("n_modes", f"is {n_modes}, which cuts a cluster of equal frequencies")
    support = np.setdiff1d(np.arange(main.n_dofs), main.boundary)
    rows = system.main_to_system[support]
    shapes = np.hstack([modes.Phi[rows, :n_modes], *([modes.Psi[rows]] if static else [])])
    U, s, _ = np.linalg.svd(shapes, full_matrices=False)
    rank = int(np.count_nonzero(s > s.max(initial=0.0) * max(shapes.shape) * EPS))
    return support, U[:, :rank]


def _on_main(case: LoadCase, n_m: int) -> NDArray[np.float64]:
    """A load case's force on every main-structure DOF, (n_m, n_t) (repeated DOFs add)."""
    force = np.zeros((n_m, case.time.size))
    np.add.at(force, case.dofs, case.force)
    return force


def unseen_part(force: NDArray[np.float64], Q: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(I - Q Q^T) F``: the part of a load on the support that the package does not see.

    Parameters
    ----------
    force : ndarray, shape (n_S, n_t)
        The load on :func:`seen_basis`'s support.
    Q : ndarray, shape (n_S, r)
        Its orthonormal basis.
    """
    return force - Q @ (Q.T @ force)


def unseen_loads(main: MainStructure, component: CraigBampton, n_modes: int, scale: float,
                 static: bool = False) -> MainStructure:
    """The main structure with each load case's unseen part scaled by ``scale``.

    Parameters
    ----------
    main : MainStructure
        The launch vehicle, with its load cases.
    component : CraigBampton
        The component the package was made with (the retained modes are the coupled
        system's).
    n_modes : int
        The package's truncation, rigid-body modes included.
    scale : float
        The factor on the unseen part (1: the case as given).
    static : bool
        The package keeps the static modes too (their forces are then seen).

    Returns
    -------
    MainStructure
        ``main`` with every load case on the support DOFs (module Notes), each
        ``F_seen + scale F_unseen``; a package of ``n_modes`` modes made from it equals one
        made from ``main`` to rounding.

    Raises
    ------
    InputError
        If ``scale`` is not finite, or ``n_modes`` is unusable (:func:`seen_basis`).
    """
    if not np.isfinite(scale):
        raise fault("scale", f"is {scale}; give a finite number")
    support, Q = seen_basis(main, component, n_modes, static)
    interface = np.unique(main.boundary)
    loads = {}
    for name, case in main.loads.items():
        force = _on_main(case, main.n_dofs)
        seen_and_unseen = force[support] + (scale - 1.0) * unseen_part(force[support], Q)
        loaded = np.flatnonzero(np.any(force[interface] != 0.0, axis=1))
        loads[name] = LoadCase(  # interface loads are kept as they are
            time=case.time, dofs=np.concatenate([support, interface[loaded]]),
            force=np.vstack([seen_and_unseen, force[interface[loaded]]]),
            initial=case.initial)
    return main.with_(loads=loads)


def unseen_share(main: MainStructure, component: CraigBampton, n_modes: int,
                 static: bool = False) -> dict[str, float]:
    """Per load case, ``||F_unseen|| / ||F_S||`` (Frobenius norms over DOFs and time): how
    much of the launch vehicle's load a package of ``n_modes`` modes (and the static modes,
    with ``static``) does not see."""
    support, Q = seen_basis(main, component, n_modes, static)
    out = {}
    for name, case in main.loads.items():
        force = _on_main(case, main.n_dofs)[support]
        total = float(np.linalg.norm(force))
        out[name] = float(np.linalg.norm(unseen_part(force, Q))) / total if total else 0.0
    return out
