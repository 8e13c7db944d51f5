"""Reanalysis: the coupled response of a changed component from the original CLA package.

Every method here is a Galerkin projection of the changed system onto the original system's
modes, after writing the changed component in coordinates of the method's choosing (a small
hook, :data:`METHODS`)::

    p = T p~                       (the method's coordinates p~ for the changed component)
    M_r = diag(I, 0) + B^T (M~_c - M_c) B
    K_r = diag(k_j, I) + B^T (K~_c - K_c) B
    C_r = diag(c_j, 0) + B^T (C~_c - C_c) B          (damping "projected")
    M_r Q'' + C_r Q' + K_r Q = [f_j; f_s],    p = T B Q

with ``B = [phi_c, Psi_c]`` the package's system modes (and static modes, if it has them) at
the component's coordinates. The first terms are the original system in its own modes; the
projected differences swap the original component for the changed one.

* **projection** (MP, Eq. 12): ``T = I``, so ``M~_c = M_c'`` and so on.
* **conversion** (CONV, Eq. 23 and 28-33): ``q = S eta`` with ``S = diag(sqrt(k_i / k_i'))``.
  Since ``S k_i' S = k_i`` the modal stiffness is unchanged and the change of each component
  mode's stiffness becomes a change of its mass, which the truncated basis represents far
  better. For a pure stiffness change this is the paper's Eq. 32 exactly.

With every system mode kept (and the static modes), ``B`` is a complete basis and both methods
reproduce the re-run CLA to roundoff.
"""

from __future__ import annotations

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


METHODS: Mapping[str, Callable[[CraigBampton, CraigBampton], ChangedCoordinates]] = {
    "projection": projection,
    "conversion": conversion,
}
"""Reanalysis methods by name: each writes the changed component in its own coordinates."""


@dataclass(frozen=True, eq=False)
class ReducedSystem:
    """The changed system projected on the package's modes, and its own modes.

    Attributes
    ----------
    M, C, K : ndarray, shape (n_r, n_r)
        Reduced matrices in the coordinates ``[Q; Q_s]``, ``n_r = n_j + n_s``.
    modes : Modes
        Modes of the reduced pencil ``(K, M)``, in the same coordinates.
    to_component : ndarray, shape (n_c, n_r)
        ``T B``: reduced coordinates to the changed component's CB coordinates.
    to_outputs : ndarray, shape (n_o, n_r)
        Reduced coordinates to the main-structure outputs.
    """

    M: NDArray[np.float64]
    C: NDArray[np.float64]
    K: NDArray[np.float64]
    modes: Modes
    to_component: NDArray[np.float64]
    to_outputs: NDArray[np.float64]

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


def reduce_changed_system(
    package: ClaPackage, changed: CraigBampton, method: str = "projection"
) -> ReducedSystem:
    """Project the changed system on the package's modes with ``method``.

    Parameters
    ----------
    package : ClaPackage
        The original CLA.
    changed : CraigBampton
        The changed component; its slot k replaces the original slot k.
    method : {"projection", "conversion"}

    Returns
    -------
    ReducedSystem
    """
    if method not in METHODS:
        raise InputError("method", f"unknown method {method!r}; choose from {', '.join(METHODS)}")
    check_changed(package, changed)
    original = package.component
    coords = METHODS[method](original, changed)
    n_j, n_s = package.frequency_hz.size, package.n_static
    B = np.hstack([package.phi_component, package.static_component.reshape(original.n_c, n_s)])
    M_r = la.block_diag(np.eye(n_j), np.zeros((n_s, n_s))) + B.T @ (coords.M - original.M) @ B
    K_r = la.block_diag(np.diag(package.omega**2), np.eye(n_s)) + B.T @ (coords.K - original.K) @ B
    c_j = np.diag(2 * package.zeta * package.omega)
    C_r = la.block_diag(c_j, np.zeros((n_s, n_s))) + B.T @ (coords.C - original.C) @ B
    M_r, K_r, C_r = ((A + A.T) / 2 for A in (M_r, K_r, C_r))
    to_outputs = np.hstack(
        [package.phi_outputs, package.static_outputs.reshape(package.outputs.size, n_s)]
    )
    return ReducedSystem(M_r, C_r, K_r, normal_modes(M_r, K_r), coords.T @ B, to_outputs)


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
        force = np.vstack([load.modal_force, load.static_force])
        x = _solve_reduced(reduced, package, force, load.dt, damping)
        responses[name] = case_response(
            changed, load.time, x.map(reduced.to_component), x.map(reduced.to_outputs)
        )
    return Reanalysis(method, damping, reduced.frequency_hz, responses)
