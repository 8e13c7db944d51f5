"""A component's models: the physical FE model, its Craig-Bampton form, and their checks.

A Craig-Bampton (CB) component has coordinates ``p = [q; u_b]``: ``n_i`` fixed-interface modal
coordinates first, then the ``n_b`` boundary DOFs. Its matrices (METHOD.md, Eq. 4-5) are::

    M_c = [[m_i, M_ib], [M_ib^T, M_bb]],    K_c = [[k_i, 0], [0, K_bb]]

with ``m_i = I`` and ``k_i = diag(omega_i^2)`` for mass-normalised modes. ``K_bb`` is the Guyan
boundary stiffness; its null space holds the component's rigid-body motions.
:func:`check_craig_bampton` checks exactly these properties.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import scipy.linalg as la
from numpy.typing import NDArray

from recla.checks import (
    Matrix,
    fault,
    require_damping_ratios,
    require_finite,
    require_semidefinite,
    require_shape,
    require_structural_pair,
)
from recla.dynamics import rigid
from recla.errors import within
from recla.tolerances import (
    CB_RTOL,
    FRAME_RTOL,
    INTERFACE_RTOL,
    MASS_NORMAL_RTOL,
    RIGID_RTOL,
)
from recla.values import Value

Quantity = Literal["d", "v", "a"]
"""The response vector a recovery matrix multiplies: displacement, velocity, acceleration."""

QUANTITIES: tuple[Quantity, ...] = ("d", "v", "a")

RecoveryOn = Literal["d", "v", "a", "ad"]
"""What a recovery item multiplies: one response vector, or ``"ad"``: accelerations and
displacements together (``y = matrix_a p'' + matrix_d p``, boundary forces, say)."""

RECOVERY_ON: tuple[RecoveryOn, ...] = ("d", "v", "a", "ad")


def _int_vector(values: NDArray[np.int64] | None) -> NDArray[np.int64]:
    return np.zeros(0, dtype=np.int64) if values is None else np.asarray(values, dtype=np.int64)


@dataclass(frozen=True, eq=False, kw_only=True)
class Recovery(Value):
    """An output transformation (DTM, ATM, LTM, interface forces, ...).

    Either one matrix on one response vector (``on`` in ``"d"``, ``"v"``, ``"a"``)::

        y = matrix @ p,    matrix @ p',    or    matrix @ p''

    or, with ``on="ad"``, two matrices on the accelerations and the displacements::

        y = matrix_a @ p'' + matrix_d @ p

    which is what an interface force needs (:mod:`recla.cms.interface`).

    Attributes
    ----------
    matrix : ndarray, shape (n_r, n_c), or None
        For ``on`` in ``"d"``, ``"v"``, ``"a"``: maps that response of the CB coordinates to
        ``n_r`` outputs. None for ``on="ad"``.
    on : {"d", "v", "a", "ad"}
        The response vector the matrix multiplies, or ``"ad"`` for two matrices.
    labels : tuple of str
        One label per row (may be empty).
    matrix_a, matrix_d : ndarray, shape (n_r, n_c), or None
        For ``on="ad"`` only: the acceleration and the displacement parts.
    """

    on: RecoveryOn
    matrix: NDArray[np.float64] | None = None
    labels: tuple[str, ...] = ()
    matrix_a: NDArray[np.float64] | None = None
    matrix_d: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if self.on not in RECOVERY_ON:
            raise fault("/@on", f"is {self.on!r}; expected 'd', 'v', 'a' or 'ad'")
        if self.on == "ad":
            if self.matrix is not None:
                raise fault("/matrix", "is given with @on = 'ad'; expected matrix_a and matrix_d")
            if self.matrix_a is None or self.matrix_d is None:
                missing = "/matrix_a" if self.matrix_a is None else "/matrix_d"
                raise fault(missing, "is missing: @on = 'ad' needs matrix_a and matrix_d")
            require_shape(self.matrix_a, (None, None), "/matrix_a")
            require_shape(self.matrix_d, np.shape(self.matrix_a), "/matrix_d")
        else:
            if self.matrix_a is not None or self.matrix_d is not None:
                raise fault("/@on", f"is {self.on!r}, but matrix_a or matrix_d is given; "
                                    "expected 'ad'")
            if self.matrix is None:
                raise fault("/matrix", "is missing")
            require_shape(self.matrix, (None, None), "/matrix")
        if self.labels and len(self.labels) != self.n_rows:
            raise fault("/labels", f"has {len(self.labels)} labels for {self.n_rows} rows")

    @property
    def terms(self) -> dict[Quantity, NDArray[np.float64]]:
        """``{quantity: matrix}``: one term, or ``{"a": matrix_a, "d": matrix_d}``."""
        if self.on == "ad":
            assert self.matrix_a is not None and self.matrix_d is not None
            return {"a": self.matrix_a, "d": self.matrix_d}
        assert self.matrix is not None
        return {self.on: self.matrix}

    @property
    def n_rows(self) -> int:
        """n_r, the number of outputs."""
        return int(next(iter(self.terms.values())).shape[0])

    @property
    def n_columns(self) -> int:
        """The number of CB coordinates the matrices multiply."""
        return int(next(iter(self.terms.values())).shape[1])

    def single(self, name: str = "recovery") -> NDArray[np.float64]:
        """The one matrix of a single-quantity item; InputError for ``on="ad"``."""
        if self.matrix is None:
            raise fault(f"/recovery/{name}", "combines accelerations and displacements "
                                             "(@on = 'ad'); expected one matrix")
        return self.matrix

    def mapped(self, f: Callable[[NDArray[np.float64]], NDArray[np.float64]]) -> Recovery:
        """A new item with ``f`` applied to each of its matrices (a change of coordinates)."""
        if self.on == "ad":
            return self.with_(matrix_a=f(self.terms["a"]), matrix_d=f(self.terms["d"]))
        return self.with_(matrix=f(self.single()))


@dataclass(frozen=True, eq=False, kw_only=True)
class BoundaryGeometry(Value):
    """Where each boundary coordinate sits and in which frame it points.

    Attributes
    ----------
    ids : ndarray of int64, shape (n_b, 2)
        ``[grid, component]`` of each boundary coordinate, component 1-6 (Nastran's
        T1, T2, T3, R1, R2, R3 in the grid's output frame).
    xyz : ndarray, shape (n_b, 3)
        The coordinate's grid location in the basic frame.
    frames : ndarray, shape (n_b, 3, 3)
        The grid's output frame: ``u_basic = frames[k] @ u_local`` for the translation (or
        rotation) triple the coordinate belongs to.
    """

    ids: NDArray[np.int64]
    xyz: NDArray[np.float64]
    frames: NDArray[np.float64]

    def __post_init__(self) -> None:
        object.__setattr__(self, "ids", np.asarray(self.ids, dtype=np.int64))
        n_b = int(np.shape(self.ids)[0]) if np.ndim(self.ids) == 2 else -1
        require_shape(self.ids, (n_b, 2), "/boundary_ids")
        require_shape(self.xyz, (n_b, 3), "/boundary_xyz")
        require_shape(self.frames, (n_b, 3, 3), "/boundary_frames")
        if n_b and not np.all((self.ids[:, 1] >= 1) & (self.ids[:, 1] <= 6)):
            raise fault("/boundary_ids", "has a component outside 1..6")
        _check_frames(self.ids, np.asarray(self.frames, dtype=float))

    @property
    def n_b(self) -> int:
        """The number of boundary coordinates."""
        return int(self.ids.shape[0])


def _check_frames(ids: NDArray[np.int64], frames: NDArray[np.float64]) -> None:
    """Refuse a boundary coordinate named twice, or an output frame that is not orthonormal
    (to :data:`~recla.tolerances.FRAME_RTOL`; a NaN frame is refused too)."""
    seen: dict[tuple[int, int], int] = {}
    for k, (grid, component) in enumerate(ids.tolist()):
        if (grid, component) in seen:
            raise fault("/boundary_ids", f"row {k} repeats grid {grid} component {component} "
                                         f"(row {seen[grid, component]})")
        seen[grid, component] = k
    if not frames.size:
        return
    gap = np.abs(np.einsum("kji,kjl->kil", frames, frames) - np.eye(3)).max(axis=(1, 2))
    bad = ~(gap <= FRAME_RTOL)
    if bad.any():
        k = int(np.argmax(bad))
        raise fault("/boundary_frames", f"frame {k} (grid {int(ids[k, 0])}) is not "
                                        f"orthonormal: max|T^T T - I| = {gap[k]:.3g}")


@dataclass(frozen=True, eq=False, kw_only=True)
class FEComponent(Value):
    """A component's physical model before reduction (the FE component file).

    Attributes
    ----------
    M, K : ndarray or csr_array, shape (n, n)
        Mass and stiffness, constraints applied (any consistent units).
    boundary : ndarray of int, shape (n_b,)
        Interface DOFs, in the order of the boundary coordinates ``u_b``.
    outputs : ndarray of int, shape (n_o,)
        DOFs whose displacement and acceleration recovery matrices the reduction writes.
    output_labels : tuple of str
        Labels of ``outputs`` (may be empty).
    xyz : ndarray, shape (n, 3), or None
        Where each DOF's grid sits, in the basic frame (the model's length unit); with
        ``components``, what the net interface loads need.
    components : ndarray of int64, shape (n,), or None
        Which motion each DOF is: 1-6 for translation x, y, z and rotation about x, y, z of
        the basic frame. Given with ``xyz`` and only with it.
    """

    M: Matrix
    K: Matrix
    boundary: NDArray[np.int64]
    outputs: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    output_labels: tuple[str, ...] = ()
    xyz: NDArray[np.float64] | None = None
    components: NDArray[np.int64] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "boundary", _int_vector(self.boundary))
        object.__setattr__(self, "outputs", _int_vector(self.outputs))
        if self.output_labels and len(self.output_labels) != self.outputs.size:
            count = f"{len(self.output_labels)} labels for {self.outputs.size} outputs"
            raise fault("/output_labels", f"has {count}")
        if (self.xyz is None) != (self.components is None):
            raise fault("/xyz", "and its DOF components come together (both or neither)")
        if self.xyz is not None and self.components is not None:
            n = int(np.shape(self.M)[0])
            require_shape(self.xyz, (n, 3), "/xyz")
            object.__setattr__(self, "components", _int_vector(self.components))
            require_shape(self.components, (n,), "/dof_components")
            if not np.all((self.components >= 1) & (self.components <= 6)):
                raise fault("/dof_components", "has a component outside 1..6")


@dataclass(frozen=True, eq=False, kw_only=True)
class CraigBampton(Value):
    """A component in Craig-Bampton form, coordinates ``p = [q; u_b]``.

    Attributes
    ----------
    M, K : ndarray, shape (n_c, n_c)
        CB mass and stiffness, modal coordinates first.
    n_modes : int
        n_i, the number of fixed-interface modes.
    zeta : ndarray, shape (n_i,)
        Damping ratios of the fixed-interface modes.
    recovery : mapping of str to Recovery
        Output transformations, by name, each with ``n_c`` columns.
    geometry : BoundaryGeometry or None
        The boundary's grids, locations and frames, where known (a Nastran import).
    units : str or None
        The consistent units of the model (``"kg-mm-s"``), where known.
    """

    M: NDArray[np.float64]
    K: NDArray[np.float64]
    n_modes: int
    zeta: NDArray[np.float64]
    recovery: Mapping[str, Recovery] = field(default_factory=dict)
    geometry: BoundaryGeometry | None = None
    units: str | None = None

    def __post_init__(self) -> None:
        n_c = require_square_pair(self.M, self.K)
        if not 0 <= self.n_modes <= n_c:
            raise fault("/@n_modes", f"is {self.n_modes}, outside [0, {n_c}]")
        require_shape(self.zeta, (self.n_modes,), "/zeta")
        for name, rec in self.recovery.items():
            for q, R in rec.terms.items():
                suffix = f"_{q}" if rec.on == "ad" else ""
                require_shape(R, (None, n_c), f"/recovery/{name}/matrix{suffix}")
        if self.geometry is not None and self.geometry.n_b != n_c - self.n_modes:
            raise fault("/boundary_ids", f"has {self.geometry.n_b} rows for "
                                         f"{n_c - self.n_modes} boundary coordinates")

    @property
    def n_c(self) -> int:
        """Number of CB coordinates, n_i + n_b."""
        return int(self.M.shape[0])

    @property
    def n_b(self) -> int:
        """Number of boundary DOFs."""
        return self.n_c - self.n_modes

    @property
    def k_i(self) -> NDArray[np.float64]:
        """Modal stiffnesses ``diag(K_qq)`` (rad^2/s^2 for unit modal mass)."""
        return np.diag(self.K)[: self.n_modes].copy()

    @property
    def omega(self) -> NDArray[np.float64]:
        """Fixed-interface circular frequencies (rad/s), ``sqrt(k_i / m_i)``."""
        m_i = np.diag(self.M)[: self.n_modes]
        return np.sqrt(self.k_i / m_i)

    @property
    def frequency_hz(self) -> NDArray[np.float64]:
        """Fixed-interface frequencies (Hz)."""
        return self.omega / (2 * np.pi)

    @property
    def C(self) -> NDArray[np.float64]:
        """Modal damping ``C_c = [[diag(2 zeta_i omega_i m_i), 0], [0, 0]]``."""
        C = np.zeros_like(self.M)
        i = np.arange(self.n_modes)
        C[i, i] = 2 * self.zeta * self.omega * np.diag(self.M)[: self.n_modes]
        return C

    @cached_property
    def stiffness_roundoff(self) -> float:
        """The unit roundoff of the numbers ``K`` was stored with
        (:func:`recla.dynamics.rigid.unit_roundoff`): found once per component, as every
        reduced solve with it asks (a sweep's three solves per variant, a study's dozens)."""
        return rigid.unit_roundoff(self.K)


def require_square_pair(M: Matrix, K: Matrix) -> int:
    """Raise unless ``M`` and ``K`` are square matrices of one order; return it."""
    require_shape(M, (None, None), "/M")
    n = int(M.shape[0])
    require_shape(M, (n, n), "/M")
    require_shape(K, (n, n), "/K")
    return n


def rigid_body_modes(
    K_bb: NDArray[np.float64], scale: float, unit_roundoff: float | None = None
) -> NDArray[np.float64]:
    """Orthonormal basis (n_b, n_r) of the null space of the boundary stiffness ``K_bb``.

    The rule is recla's one rigid-body rule (:mod:`recla.dynamics.rigid`) with the absolute
    floor ``RIGID_RTOL * scale``: ``scale`` is that of the whole CB stiffness, because a
    statically determinate ``K_bb`` is nothing but rounding noise of the condensation.
    ``unit_roundoff`` is that of the stored ``K_bb`` (inferred from its numbers if omitted).
    """
    if K_bb.size == 0:
        return np.zeros((0, 0))
    lam, V = la.eigh(K_bb)
    u = rigid.unit_roundoff(K_bb) if unit_roundoff is None else unit_roundoff
    part = rigid.RoundedPart(K=K_bb, unit_roundoff=u, coordinates=np.arange(K_bb.shape[0]))
    return V[:, rigid.is_rigid(np.abs(lam), V, K_bb, RIGID_RTOL * scale, (part,))]


def check_craig_bampton(
    cb: CraigBampton, model: str = "component", *, blame_n_modes: bool = True
) -> None:
    """Check that ``cb`` is a valid Craig-Bampton model; raise InputError naming what fails.

    Parameters
    ----------
    cb : CraigBampton
    model : str
        The model's name in error messages (``"component"``, ``"changed"``, ...).
    blame_n_modes : bool
        Name a defect that a wrong ``/@n_modes`` explains as that attribute's (a file's
        attribute the user can get wrong). False where ``n_modes`` is not the user's number
        (an import, whose b-set the ``.asm`` gives): the matrices are blamed.

    Notes
    -----
    Checks, in this order so that the message names the first real defect: ``M`` and ``K``
    finite and symmetric; ``M_qq = I`` (mass-normalised modes); ``K_qq`` diagonal with
    positive entries; ``K_qb = 0``; ``M`` and ``K_bb`` positive semidefinite (with the checks
    above, so is ``K``); at most six rigid-body modes in ``K_bb``, each carrying mass; finite,
    non-negative damping ratios and finite recovery matrices.
    """
    with within(model=model):
        _check(cb, blame_n_modes)


def modal_extent(M: NDArray[np.float64], K: NDArray[np.float64]) -> int:
    """How many leading coordinates of a CB model look like fixed-interface modes.

    A coordinate ``k`` looks modal when it has unit mass, is mass-orthogonal to the modal
    coordinates before it, and is uncoupled in ``K`` with a positive stiffness. The count
    tells a wrong ``@n_modes`` from wrong matrices: it is what ``n_modes`` should be when the
    matrices are right. Only error messages use it.
    """
    scale = float(np.max(np.abs(K), initial=0.0)) or 1.0
    n = int(M.shape[0])
    for k in range(n):
        orthogonal = np.abs(M[k, :k]).max(initial=0.0) <= MASS_NORMAL_RTOL
        if not (orthogonal and _looks_modal(M, K, k, scale)):
            return k
    return n


def _looks_modal(M: NDArray[np.float64], K: NDArray[np.float64], k: int, scale: float) -> bool:
    """Whether coordinate ``k`` alone looks like a fixed-interface mode: unit mass, uncoupled
    in ``K``, positive stiffness."""
    coupled = np.abs(np.delete(K[k], k)).max(initial=0.0) > CB_RTOL * scale
    return bool(abs(M[k, k] - 1.0) <= MASS_NORMAL_RTOL and not coupled and K[k, k] > 0)


def _blame_n_modes(M: NDArray[np.float64], K: NDArray[np.float64], n_i: int) -> None:
    """Raise at ``/@n_modes`` if the modal block's defect is an ``n_modes`` too large: the
    leading coordinates are modes, and those from the first defect up to ``n_i`` all have
    the mass of boundary DOFs, not a mode's unit mass."""
    extent = modal_extent(M, K)
    tail = np.abs(np.diag(M)[extent:n_i] - 1.0)
    if 0 < extent < n_i and np.all(tail > MASS_NORMAL_RTOL):
        which = (f"coordinate {n_i} has the mass of a boundary DOF" if extent + 1 == n_i
                 else f"coordinates {extent + 1} to {n_i} have the masses of boundary DOFs")
        raise fault("/@n_modes", f"is {n_i}, but the matrices hold {extent} fixed-interface modes"
                                 f" ({which}, not a mode's unit mass)")


def _check(cb: CraigBampton, blame_n_modes: bool = True) -> None:
    require_structural_pair(cb.M, cb.K, definite=False)
    n_i = cb.n_modes
    M, K = cb.M, cb.K
    scale = float(np.max(np.abs(K))) or 1.0
    deviation = float(np.max(np.abs(M[:n_i, :n_i] - np.eye(n_i)), initial=0.0))
    if deviation > MASS_NORMAL_RTOL:
        if blame_n_modes:
            _blame_n_modes(M, K, n_i)
        raise fault("/M", f"modes are not mass-normalised: max|M_qq - I| = {deviation:.3g}")
    K_qq = K[:n_i, :n_i]
    off = float(np.max(np.abs(K_qq - np.diag(np.diag(K_qq))), initial=0.0))
    if off > CB_RTOL * scale:
        raise fault("/K", f"K_qq is not diagonal: max off-diagonal {off:.3g}")
    K_qb = float(np.max(np.abs(K[:n_i, n_i:]), initial=0.0))
    if K_qb > CB_RTOL * scale:
        raise fault("/K", f"K_qb is not zero: max|K_qb| = {K_qb:.3g}")
    k_i = np.diag(K_qq)
    if np.any(k_i <= 0):
        k = int(np.argmax(k_i <= 0))
        raise fault("/K", f"fixed-interface mode {k + 1} has stiffness {k_i[k]:.3g} <= 0")
    require_semidefinite(M, "/M")
    require_semidefinite(K[n_i:, n_i:], "/K", scale=scale)
    R = rigid_body_modes(K[n_i:, n_i:], scale)
    if R.shape[1] > 6:
        raise fault("/K", f"K_bb has {R.shape[1]} rigid-body modes; a body has at most 6")
    if R.size:
        rigid_mass = la.eigvalsh(R.T @ M[n_i:, n_i:] @ R)
        if rigid_mass[0] <= MASS_NORMAL_RTOL * max(float(rigid_mass[-1]), 0.0):
            raise fault("/M", "a rigid-body mode of K_bb carries no mass")
    require_damping_ratios(cb.zeta, "/zeta")
    for name, rec in cb.recovery.items():
        for q, R in rec.terms.items():
            require_finite(R, f"/recovery/{name}/matrix" + (f"_{q}" if rec.on == "ad" else ""))
    _check_boundary_forces(cb, blame_n_modes)


def _check_boundary_forces(cb: CraigBampton, blame_n_modes: bool) -> None:
    """Refuse a boundary-force recovery ``ifl`` (``recla.cms.interface``) that is not
    ``[M_bq M_bb] p'' + [0 K_bb] p`` of this component's own ``M`` and ``K``: one formed
    before a change of ``K`` or ``M`` (``cb.with_(K=1.3 * cb.K)``) would recover the forces
    of the old component without a word."""
    rec = cb.recovery.get("ifl")
    if rec is None or rec.on != "ad" or rec.matrix_a is None or rec.matrix_d is None:
        return
    n_i = cb.n_modes
    if rec.matrix_a.shape != (cb.n_b, cb.n_c):
        n_rows = rec.matrix_a.shape[0]
        if blame_n_modes and 0 <= cb.n_c - n_rows and modal_extent(cb.M, cb.K) == cb.n_c - n_rows:
            raise fault("/@n_modes", f"is {n_i}, but the matrices hold {cb.n_c - n_rows} "
                                     f"fixed-interface modes and /recovery/ifl has {n_rows} "
                                     "rows, one per boundary DOF")
        raise fault("/recovery/ifl/matrix_a", f"has shape {rec.matrix_a.shape}, expected "
                                              f"({cb.n_b}, {cb.n_c}): one row per boundary DOF")
    expected_d = np.zeros((cb.n_b, cb.n_c))
    expected_d[:, n_i:] = cb.K[n_i:, n_i:]
    for q, got, want, whole, of in (("a", rec.matrix_a, cb.M[n_i:, :], cb.M, "M"),
                                    ("d", rec.matrix_d, expected_d, cb.K, "K")):
        gap = float(np.max(np.abs(got - want), initial=0.0))
        scale = float(np.max(np.abs(whole), initial=0.0)) or 1.0
        if gap > INTERFACE_RTOL * scale:
            rows = "[M_bq M_bb]" if q == "a" else "[0 K_bb]"
            raise fault(f"/recovery/ifl/matrix_{q}",
                        f"is not the boundary rows {rows} of /{of} (max difference {gap:.3g}, "
                        f"{gap / scale:.2g} of max|{of}|): the boundary forces were formed for "
                        f"another {of}; form them anew from this one "
                        "(recla.with_interface_recovery)")
