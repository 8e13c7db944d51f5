"""Residual flexibility of a truncated CLA at the component's coordinates (vendor side).

A CLA that keeps the lowest ``n_j`` system modes drops the quasi-static response of the
others. For a force ``f`` applied at the component's coordinates c, what the retained modes
miss is, to first order, ``G f`` with the *residual flexibility*::

    G_e = sum_{all elastic modes} phi phi^T / omega^2 + Psi Psi^T     (inertia-relief flexibility)
    G   = G_e - sum_{retained elastic modes} phi phi^T / omega^2 - [Psi Psi^T if Psi is retained]

``Psi`` are the static modes of the massless directions (:mod:`recla.dynamics.modal`); the
rigid-body modes contribute nothing. Only the vendor, who has the main structure, can form
``G``. The package stores three blocks of the *residual vectors*
``X = G_e E_c - (retained part)``, the system's residual response to a unit load on each
component coordinate (n, n_c):

* ``flexibility = X[c]`` (n_c, n_c), symmetric positive semidefinite: ``G`` at c;
* ``mass = X^T M X`` (n_c, n_c): the residual mass (Engels), ``sum_truncated phi_c phi_c^T /
  omega^4``;
* ``outputs = X[o]`` (n_o, n_c): the residual response at the main-structure outputs.

and, with each load case, its *residual force* ``X^T F`` (n_c, n_t)
(:attr:`recla.cla.package.ModalLoad.residual_force`): the load's generalised force on the
residual vectors, which by reciprocity is the static displacement the dropped modes give the
component's coordinates under the load. It tells a reanalysis how hard the load drives what the
truncation dropped, as seen from the component (:func:`with_dropped_load`).

``Z``, the paper's residual stiffness (Eq. 8 and 34), is the inverse of ``flexibility`` on
its range; recla never forms it. Directions in which ``G`` is rounding noise (below
:data:`NOISE_RTOL` of its own largest) are removed, and so is all of ``G`` when it is below
that fraction of ``G_e``, so a package that keeps every mode has ``G = 0``.

How ``G_e`` is computed without every mode
------------------------------------------
With ``Phi_r`` the (mass-normalised) rigid-body modes, ``A = I - Phi_r Phi_r^T M`` removes a
displacement's rigid-body part and ``A^T`` removes the inertia-relief load from a force, so::

    G_e = A G_s A^T

where ``G_s`` is the flexibility of the structure supported on a statically determinate set of
``n_r`` DOFs (any set where ``Phi_r`` is non-singular: chosen by pivoted QR). ``G_s`` is one
sparse LU of the supported stiffness. This is the classical inertia-relief flexibility
(Nastran's SUPORT with inertia relief), and it equals the modal sum above exactly.

Without the cancellation
------------------------
``G_e E - sum_retained phi phi^T E / omega^2`` subtracts from each static response the
retained modes' share, which is most of it: in the directions of small ``G`` the two terms
agree to many digits, and what is left is the static solve's rounding. On the real model
(pyyeti's outboard on its inboard, 16-30 modes) the residual vectors so formed erred, in
their weakest kept direction, by up to 6e-3 of themselves at the component and 4.5e-5 at the
outputs, and ``auto`` lost 0.18 % of the boundary forces' peak to it at 16 modes. With
``P = I - Phi_j Phi_j^T M`` (``Phi_j`` the retained elastic modes, mass-normalised) and
``G_e M phi = phi / omega^2`` for an elastic mode::

    P G_e P^T E = G_e E - Phi_j Omega_j^-2 Phi_j^T E

exactly, so :func:`residual_vectors` forms the left side instead: the load less its
retained-mode part is solved for, and the retained-mode part of the answer, where the
rounding of the solve is largest, is removed. Then, on the real model, every direction above
1e-9 of ``G``'s largest agrees with the sum over the dropped modes to 1.3e-4 of itself at the
component and 6.7e-6 at the outputs, and the weaker ones a reanalysis takes (down to 1e-12
of it) to 8.8e-3 and 6.7e-6 (``tests/studies/test_real_model.py``); ``G``'s eigenvalues agree
with the sum's down to about 1e-14 of its largest (:data:`NOISE_RTOL`). The retained static
modes' part ``Psi Psi^T E`` (no mass to project with) is subtracted as before.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from recla.checks import Matrix, require_shape
from recla.dynamics.modal import Modes
from recla.errors import InputError, NumericalError
from recla.tolerances import NOISE_RTOL
from recla.values import Value


@dataclass(frozen=True, eq=False, kw_only=True)
class ResidualFlexibility(Value):
    """The residual vectors of a truncated CLA at the component and at the outputs.

    Attributes
    ----------
    flexibility : ndarray, shape (n_c, n_c)
        Residual flexibility ``G`` at the component's CB coordinates (m/N and the like).
    mass : ndarray, shape (n_c, n_c)
        Residual mass ``X^T M X``: the inertia of the residual vectors.
    outputs : ndarray, shape (n_o, n_c)
        Residual response at the main-structure outputs to a unit load on each component
        coordinate.
    """

    flexibility: NDArray[np.float64]
    mass: NDArray[np.float64]
    outputs: NDArray[np.float64]
    second: SecondResidual | None = None

    def __post_init__(self) -> None:
        n_c = int(np.shape(self.flexibility)[0]) if np.ndim(self.flexibility) == 2 else -1
        require_shape(self.flexibility, (n_c, n_c), "/residual/flexibility")
        require_shape(self.mass, (n_c, n_c), "/residual/mass")
        require_shape(self.outputs, (None, n_c), "/residual/outputs")
        if self.second is not None:
            require_shape(self.second.coupling, (n_c, n_c), "/residual/second/coupling")
            require_shape(self.second.outputs, (np.shape(self.outputs)[0], n_c),
                          "/residual/second/outputs")


@dataclass(frozen=True, eq=False, kw_only=True)
class SecondResidual(Value):
    """The second block of residual vectors, ``X_2 = G_e M X`` (n, n_c): the dropped modes'
    inertia, as ``X`` is their flexibility.

    Attributes
    ----------
    coupling : ndarray, shape (n_c, n_c)
        ``X^T M X_2 = X_2^T K X_2``, the third moment ``m_3`` of the dropped modes.
    mass : ndarray, shape (n_c, n_c)
        ``X_2^T M X_2``, the fourth moment ``m_4``.
    outputs : ndarray, shape (n_o, n_c)
        ``X_2[o]``.

    Notes
    -----
    With the dropped elastic modes mass-normalised, at the component ``phi_d,c`` (n_c, n_d),
    ``X = Phi_d Omega_d^-2 phi_d,c^T`` (plus the dropped static modes' ``Psi_d psi_d,c^T``)
    and ``X_2 = Phi_d Omega_d^-4 phi_d,c^T`` (the static modes have no mass). Write
    ``m_k = phi_d,c Omega_d^-2k phi_d,c^T``. Then the system's matrices in ``[X, X_2]`` are
    moments alone::

        M: [[m_2, m_3], [m_3, m_4]]      K: [[G, m_2], [m_2, m_3]]

    with ``G = m_1`` (plus ``psi_d,c psi_d,c^T``) the residual flexibility, ``m_2`` the
    residual mass, and ``X_2[c] = m_2``. Both blocks are mass- and stiffness-orthogonal to
    the retained modes. ``X_2`` is the next block of the Krylov sequence ``G_e M`` that
    ``X`` starts: a Ritz basis with it represents the first two terms of the dropped modes'
    dynamic response, ``phi phi^T / (omega^2 - w^2)``, expanded in ``w^2 / omega^2``.
    """

    coupling: NDArray[np.float64]
    mass: NDArray[np.float64]
    outputs: NDArray[np.float64]

    def __post_init__(self) -> None:
        n_c = int(np.shape(self.coupling)[0]) if np.ndim(self.coupling) == 2 else -1
        require_shape(self.coupling, (n_c, n_c), "/residual/second/coupling")
        require_shape(self.mass, (n_c, n_c), "/residual/second/mass")
        require_shape(self.outputs, (None, n_c), "/residual/second/outputs")


def support_dofs(Phi_r: NDArray[np.float64]) -> NDArray[np.int64]:
    """A statically determinate support: the ``n_r`` DOFs where ``Phi_r`` is best conditioned.

    Parameters
    ----------
    Phi_r : ndarray, shape (n, n_r)
        Rigid-body modes.

    Returns
    -------
    ndarray of int64, shape (n_r,)
        Pivots of a column-pivoted QR of ``Phi_r^T``.
    """
    _, _, pivots = la.qr(Phi_r.T, mode="economic", pivoting=True)
    return np.sort(pivots[: Phi_r.shape[1]]).astype(np.int64)


def elastic_flexibility(
    M: Matrix, K: Matrix, Phi_r: NDArray[np.float64], columns: NDArray[np.int64]
) -> NDArray[np.float64]:
    """Columns of the inertia-relief elastic flexibility, ``G_e[:, columns]`` (n, m): the
    :func:`elastic_response` to a unit load on each of ``columns`` (m,)."""
    return elastic_response(M, K, Phi_r, _unit_columns(K.shape[0], columns))


def _unit_columns(n: int, rows: NDArray[np.int64]) -> NDArray[np.float64]:
    """``E`` (n, m): a unit load on each of ``rows``."""
    E = np.zeros((n, rows.size))
    E[rows, np.arange(rows.size)] = 1.0
    return E


Solve = Callable[[NDArray[np.float64]], NDArray[np.float64]]
"""``F -> G_e F`` (n, m) for load columns ``F`` (n, m): :func:`elastic_solver`."""


def elastic_response(
    M: Matrix, K: Matrix, Phi_r: NDArray[np.float64], F: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The inertia-relief elastic response ``G_e F`` to the loads ``F`` (n, m):
    :func:`elastic_solver` applied once."""
    return elastic_solver(M, K, Phi_r)(F)


def elastic_solver(M: Matrix, K: Matrix, Phi_r: NDArray[np.float64]) -> Solve:
    """The inertia-relief elastic flexibility ``G_e`` as a function of the loads, factored
    once: one sparse LU of the supported stiffness serves every later solve.

    Parameters
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        The system's mass and stiffness.
    Phi_r : ndarray, shape (n, n_r)
        Its mass-normalised rigid-body modes (``n_r`` may be 0).

    Returns
    -------
    callable
        ``F -> A G_s A^T F`` (n, m) for load columns ``F`` (n, m) (module notes), each
        answer mass-orthogonal to the rigid-body modes.

    Notes
    -----
    ``G_s`` is the flexibility of the *deflated* stiffness ``K~ = A^T K A``, which has the
    rigid-body modes as an exact null space and the same elastic modes as ``K``. With data
    rounded to 8 digits or float32, ``K Phi_r`` is not zero but of the order of the rounding
    (``u max|K|``), and a support under ``K`` itself would carry that as a reaction: the
    residual flexibility of such data then differs from double precision's by per cent. ``K~``
    differs from ``K`` by a rank-``2 n_r`` term, ``K~ = K + W C W^T`` with
    ``W = [K Phi_r, M Phi_r]`` and ``C = [[0, -I], [-I, Phi_r^T K Phi_r]]``, which the
    supported solve takes by the Woodbury identity (one sparse LU of ``K_ff`` as before).
    """
    n = K.shape[0]
    fixed = support_dofs(Phi_r) if Phi_r.shape[1] else np.zeros(0, dtype=np.int64)
    free = np.setdiff1d(np.arange(n), fixed)
    K_ff = sp.csc_array(sp.csr_array(K)[free][:, free])
    try:
        solve = spla.splu(K_ff).solve
    except RuntimeError:
        raise NumericalError(
            "is singular beyond its rigid-body modes (a mechanism?)", model="system",
            dataset="/K",
        ) from None
    deflated = _deflated_solver(solve, K, M, Phi_r, free)

    def apply(F: NDArray[np.float64]) -> NDArray[np.float64]:
        Y = F - M @ (Phi_r @ (Phi_r.T @ F))
        X = np.zeros((n, F.shape[1]))
        X[free] = deflated(Y[free])
        return np.asarray(X - Phi_r @ (Phi_r.T @ (M @ X)))

    return apply


def _deflated_solver(solve: Solve, K: Matrix, M: Matrix, Phi_r: NDArray[np.float64],
                     free: NDArray[np.int64]) -> Solve:
    """``B -> (K~_ff)^-1 B`` by Woodbury from ``K_ff``'s factor ``solve`` (see
    :func:`elastic_solver`), its rank-``2 n_r`` correction formed once."""
    n_r = Phi_r.shape[1]
    if n_r == 0:
        return lambda B: np.asarray(solve(B))
    K_r, M_r = np.asarray(K @ Phi_r), np.asarray(M @ Phi_r)
    W = np.hstack([K_r, M_r])[free]
    lam_r = Phi_r.T @ K_r
    C_inv = np.block([[-(lam_r + lam_r.T) / 2, -np.eye(n_r)], [-np.eye(n_r), np.zeros((n_r, n_r))]])
    Z = np.asarray(solve(W))
    S = la.lu_factor(C_inv + W.T @ Z)

    def apply(B: NDArray[np.float64]) -> NDArray[np.float64]:
        X = np.asarray(solve(B))
        return X - Z @ la.lu_solve(S, W.T @ X)

    return apply


def residual_solver(M: Matrix, K: Matrix, modes: Modes) -> Solve:
    """:func:`elastic_solver` for the system whose retained ``modes`` include its rigid-body
    modes: what :func:`residual_vectors` and :func:`second_residual_vectors` share."""
    return elastic_solver(M, K, modes.Phi[:, modes.omega == 0.0])


def residual_vectors(
    M: Matrix, K: Matrix, modes: Modes, component_rows: NDArray[np.int64],
    solve: Solve | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The residual vectors ``X`` (n, n_c) of the retained ``modes`` of the system ``(M, K)``,
    and ``G = X[c]``.

    Parameters
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        The coupled system.
    modes : Modes
        The retained modes, every rigid-body mode included (and static modes, if retained).
    component_rows : ndarray of int, shape (n_c,)
        Rows of the component's coordinates c in ``x``.
    solve : callable, optional
        The system's :func:`residual_solver`, if already factored.

    Returns
    -------
    X : ndarray, shape (n, n_c)
        ``X = (G_e - retained part) E_c``, formed as ``P G_e P^T E_c`` (module notes,
        "Without the cancellation"), on the range of ``G = X[c]`` above its own rounding
        (:data:`~recla.tolerances.NOISE_RTOL`).
    G : ndarray, shape (n_c, n_c)
        ``X[c]``, formed from its eigen-decomposition (exactly symmetric).
    """
    rigid = modes.omega == 0.0
    Phi_r, Phi_j = modes.Phi[:, rigid], modes.Phi[:, ~rigid]
    E = _unit_columns(K.shape[0], component_rows)
    # P G_e P^T E with P = I - Phi_j Phi_j^T M (module notes, "Without the cancellation")
    solve = solve or elastic_solver(M, K, Phi_r)
    X = solve(E - M @ (Phi_j @ Phi_j[component_rows].T))
    X = X - Phi_j @ (Phi_j.T @ (M @ X)) - modes.Psi @ modes.Psi[component_rows].T
    if not np.all(np.isfinite(X)):
        raise NumericalError("gives a non-finite flexibility", model="system", dataset="/K")
    G = X[component_rows]
    g, U = la.eigh((G + G.T) / 2)
    c = component_rows
    G_e = G + (Phi_j[c] / modes.omega[~rigid] ** 2) @ Phi_j[c].T + modes.Psi[c] @ modes.Psi[c].T
    scale = max(float(np.abs(la.eigvalsh((G_e + G_e.T) / 2)).max(initial=0.0)), 1e-300)
    top = float(g.max(initial=0.0))
    # G as a whole is the solve's rounding below NOISE_RTOL of G_e (every mode kept); above
    # it, each direction is resolved to the rounding of G itself (tolerances notes).
    keep = g > NOISE_RTOL * top if top > NOISE_RTOL * scale else np.zeros(g.size, dtype=bool)
    U_r = U[:, keep]
    return X @ U_r @ U_r.T, U_r @ np.diag(g[keep]) @ U_r.T


def second_residual_vectors(
    M: Matrix, K: Matrix, modes: Modes, X: NDArray[np.float64], solve: Solve | None = None
) -> NDArray[np.float64]:
    """The second block of residual vectors, ``X_2 = G_e M X`` (n, n_c), of the
    :func:`residual_vectors` ``X`` of the retained ``modes`` (:class:`SecondResidual`);
    ``solve`` is the system's :func:`residual_solver`, if already factored.

    Notes
    -----
    ``X`` lies in the dropped modes' span, so ``G_e M X`` does too in exact arithmetic. It is
    formed as ``X`` is, ``P G_e P^T (M X)`` with ``P = I - Phi_j Phi_j^T M`` (module notes,
    "Without the cancellation"), so that the solve's rounding in the retained modes' span is
    removed; the retained static modes take no part (they carry no mass).
    """
    rigid = modes.omega == 0.0
    Phi_r, Phi_j = modes.Phi[:, rigid], modes.Phi[:, ~rigid]
    F = M @ X
    solve = solve or elastic_solver(M, K, Phi_r)
    X_2 = solve(F - M @ (Phi_j @ (Phi_j.T @ F)))
    X_2 = X_2 - Phi_j @ (Phi_j.T @ (M @ X_2)) - modes.Psi @ (modes.Psi.T @ F)
    if not np.all(np.isfinite(X_2)):
        raise NumericalError("gives non-finite residual vectors", model="system", dataset="/K")
    return np.asarray(X_2)


def residual_flexibility(
    M: Matrix,
    K: Matrix,
    modes: Modes,
    component_rows: NDArray[np.int64],
    output_rows: NDArray[np.int64],
) -> ResidualFlexibility:
    """The residual vectors of the retained ``modes`` of the system ``(M, K)`` at the
    component and the outputs, both blocks: :func:`flexibility_of` the
    :func:`residual_vectors` and :func:`second_residual_vectors`."""
    solve = residual_solver(M, K, modes)
    X, G = residual_vectors(M, K, modes, component_rows, solve)
    return flexibility_of(X, G, M, output_rows, second_residual_vectors(M, K, modes, X, solve))


def flexibility_of(
    X: NDArray[np.float64], G: NDArray[np.float64], M: Matrix, output_rows: NDArray[np.int64],
    X_2: NDArray[np.float64] | None = None,
) -> ResidualFlexibility:
    """What the package keeps of the :func:`residual_vectors` ``X, G``: ``G``, ``X^T M X``
    and ``X[o]``; and of the :func:`second_residual_vectors` ``X_2``, if given, ``X^T M X_2``,
    ``X_2^T M X_2`` and ``X_2[o]``."""
    def symmetric(A: NDArray[np.float64], B: NDArray[np.float64]) -> NDArray[np.float64]:
        product = A.T @ (M @ B)
        return np.asarray((product + product.T) / 2)

    second = None if X_2 is None else SecondResidual(
        coupling=symmetric(X, X_2), mass=symmetric(X_2, X_2), outputs=X_2[output_rows])
    return ResidualFlexibility(flexibility=G, mass=symmetric(X, X), outputs=X[output_rows],
                               second=second)


def with_dropped_modes(
    residual: ResidualFlexibility,
    phi_component: NDArray[np.float64],
    phi_outputs: NDArray[np.float64],
    omega: NDArray[np.float64],
    static_component: NDArray[np.float64],
    static_outputs: NDArray[np.float64],
) -> ResidualFlexibility:
    """The residual vectors after some more modes are dropped from the truncation.

    Parameters
    ----------
    residual : ResidualFlexibility
        The residual vectors of the larger truncation (zero for a complete package).
    phi_component, phi_outputs : ndarray, shapes (n_c, n_d), (n_o, n_d)
        The dropped modes at the component and the outputs.
    omega : ndarray, shape (n_d,)
        Their circular frequencies (rad/s), none of them rigid.
    static_component, static_outputs : ndarray, shapes (n_c, n_s), (n_o, n_s)
        The dropped static modes at c and o (``n_s`` may be 0).

    Returns
    -------
    ResidualFlexibility

    Notes
    -----
    Each dropped elastic mode adds ``phi_c phi_c^T / omega^2`` to the residual flexibility,
    ``phi_c phi_c^T / omega^4`` to the residual mass and ``phi_o phi_c^T / omega^2`` to the
    outputs; a dropped static mode adds ``psi_c psi_c^T`` and ``psi_o psi_c^T`` (it carries no
    mass). Where the package has the :class:`SecondResidual` block, a dropped elastic mode
    adds ``phi_c phi_c^T / omega^6``, ``phi_c phi_c^T / omega^8`` and
    ``phi_o phi_c^T / omega^4`` to it, and a static mode nothing. Starting from a complete
    package (zero residual) this is the vendor's result computed the long way: the tests use
    it to check :func:`residual_flexibility`, and the demonstrations use it to truncate one
    complete package many times.
    """
    if np.any(omega == 0.0):
        raise InputError("the truncation drops a rigid-body mode", parameter="n_modes")
    scaled = phi_component / omega**2
    second = residual.second
    if second is not None:
        scaled_2 = scaled / omega**2
        second = SecondResidual(
            coupling=second.coupling + (scaled_2 / omega**2) @ phi_component.T,
            mass=second.mass + (scaled_2 / omega**4) @ phi_component.T,
            outputs=second.outputs + phi_outputs @ scaled_2.T,
        )
    return ResidualFlexibility(
        flexibility=residual.flexibility
        + scaled @ phi_component.T
        + static_component @ static_component.T,
        mass=residual.mass + (scaled / omega**2) @ phi_component.T,
        outputs=residual.outputs + phi_outputs @ scaled.T + static_outputs @ static_component.T,
        second=second,
    )


def with_dropped_load(
    residual_force: NDArray[np.float64],
    phi_component: NDArray[np.float64],
    omega: NDArray[np.float64],
    modal_force: NDArray[np.float64],
    static_component: NDArray[np.float64],
    static_force: NDArray[np.float64],
) -> NDArray[np.float64]:
    """A load's residual force ``X^T F`` after some more modes are dropped from the truncation.

    Parameters
    ----------
    residual_force : ndarray, shape (n_c, n_t)
        ``X^T F`` of the larger truncation (zero for a complete package).
    phi_component : ndarray, shape (n_c, n_d)
        The dropped modes at the component.
    omega : ndarray, shape (n_d,)
        Their circular frequencies (rad/s), none of them rigid.
    modal_force : ndarray, shape (n_d, n_t)
        Their modal forces ``phi^T F``.
    static_component, static_force : ndarray, shapes (n_c, n_s), (n_s, n_t)
        The dropped static modes at c and their forces ``psi^T F``.

    Returns
    -------
    ndarray, shape (n_c, n_t)

    Notes
    -----
    Column k of ``X`` is the dropped modes' static response to a unit load on coordinate
    ``c_k``, so ``X^T F = sum_dropped phi_c (phi^T F) / omega^2 + psi_c (psi^T F)``: by
    reciprocity, the static displacement the dropped modes give the component's coordinates
    under the load. Each dropped mode adds its term, as in :func:`with_dropped_modes`.
    """
    return (residual_force + (phi_component / omega**2) @ modal_force
            + static_component @ static_force)


def with_dropped_load_2(
    residual_force_2: NDArray[np.float64],
    phi_component: NDArray[np.float64],
    omega: NDArray[np.float64],
    modal_force: NDArray[np.float64],
) -> NDArray[np.float64]:
    """A load's force ``X_2^T F`` (n_c, n_t) on the :class:`SecondResidual` vectors after
    some more modes are dropped: each adds ``phi_c (phi^T F) / omega^4`` (arguments as in
    :func:`with_dropped_load`; the static modes carry no mass, and add nothing)."""
    return residual_force_2 + (phi_component / omega**4) @ modal_force
