"""A beam mesh, its global DOF numbering, sparse assembly and constraints by deletion.

Node ``n`` owns the global DOFs ``6 n + c`` with ``c`` = 0..5 for ``ux, uy, uz, rx, ry, rz``
(see :mod:`recla.fe.elements`)::

    model = line_mesh([0, 0, 0], [0, 0, 0.45], 4, section)
    K, M = assemble(model)
    K_f, M_f, free = remove_dofs(K, M, dofs_of([4], COMPONENTS))
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import overload

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from recla.checks import (
    Matrix,
    fault,
    require_finite,
    require_indices,
    require_shape,
    require_square,
)
from recla.errors import InputError
from recla.fe.elements import BeamSection, MassKind, beam_element

COMPONENTS = ("ux", "uy", "uz", "rx", "ry", "rz")
"""Names of a node's six DOFs, in their order."""


@dataclass(frozen=True, eq=False)
class BeamModel:
    """A mesh of 3-D beam elements.

    Parameters
    ----------
    nodes : ndarray, shape (n_nodes, 3)
        Node coordinates, m.
    elements : ndarray of int64, shape (n_el, 2)
        The two node indices of each element; the element axis runs from the first to the
        second.
    sections : tuple of BeamSection, length n_el
        The section of each element.
    up : ndarray, shape (3,)
        One orientation vector for every element: local y lies in the plane of the element
        axis and ``up`` (see :func:`recla.fe.elements.direction_cosines`).
    mass : {"lumped", "consistent"}
        The mass model of every element.
    """

    nodes: NDArray[np.float64]
    elements: NDArray[np.int64]
    sections: tuple[BeamSection, ...]
    up: NDArray[np.float64]
    mass: MassKind = "lumped"

    def with_sections(self, sections: Iterable[BeamSection]) -> BeamModel:
        """The same mesh with new element sections (one per element)."""
        return replace(self, sections=tuple(sections))


def line_mesh(
    start: ArrayLike,
    end: ArrayLike,
    n_elements: int,
    section: BeamSection,
    up: ArrayLike | None = None,
    mass: MassKind = "lumped",
) -> BeamModel:
    """A straight, uniform beam of equal elements.

    Parameters
    ----------
    start, end : array_like, shape (3,)
        End points, m. Node 0 is at ``start`` and node ``n_elements`` at ``end``.
    n_elements : int
        Number of elements, at least 1.
    section : BeamSection
        The section of every element.
    up : array_like, shape (3,), optional
        Orientation vector. By default the global axis most nearly perpendicular to the beam
        (the first of x, y, z on a tie): x for a beam along z, y for a beam along x.
    mass : {"lumped", "consistent"}
        The mass model.

    Returns
    -------
    model : BeamModel
        ``n_elements + 1`` nodes, numbered from ``start`` to ``end``.
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    require_shape(start, (3,), "start")
    require_shape(end, (3,), "end")
    if isinstance(n_elements, bool) or not isinstance(n_elements, int | np.integer):
        raise fault("n_elements", f"is {n_elements!r}, expected an integer")
    if n_elements < 1:
        raise fault("n_elements", f"is {n_elements}, expected at least 1")
    if up is None:
        up = np.eye(3)[np.argmin(np.abs(end - start))]
    t = np.linspace(0.0, 1.0, n_elements + 1)
    nodes = start + t[:, None] * (end - start)
    n = np.arange(n_elements, dtype=np.int64)
    return BeamModel(
        nodes=nodes,
        elements=np.column_stack([n, n + 1]),
        sections=(section,) * n_elements,
        up=np.asarray(up, dtype=float),
        mass=mass,
    )


def _component(component: int | str) -> int:
    if isinstance(component, str):
        if component not in COMPONENTS:
            raise fault("component", f"is {component!r}, expected one of {COMPONENTS}")
        return COMPONENTS.index(component)
    if not (isinstance(component, int | np.integer) and 0 <= component < 6):
        raise fault("component", f"is {component!r}, expected 0..5 or a name")
    return int(component)


def dof(node: int, component: int | str) -> int:
    """Global DOF number ``6 node + c`` of a node's component.

    Parameters
    ----------
    node : int
        Node index, from 0.
    component : int or str
        0..5, or one of ``"ux", "uy", "uz", "rx", "ry", "rz"``.

    Returns
    -------
    int
        The global DOF number.
    """
    if node < 0:
        raise fault("node", f"is {node}, expected >= 0")
    return 6 * int(node) + _component(component)


def dofs_of(nodes: Iterable[int], components: int | str | Sequence[int | str]) -> NDArray[np.int64]:
    """Global DOF numbers of some components of some nodes.

    Parameters
    ----------
    nodes : iterable of int
        Node indices.
    components : int, str or sequence of them
        Components as in :func:`dof`, e.g. ``"rz"`` or ``("ux", "uy")``.

    Returns
    -------
    ndarray of int64, shape (n_nodes * n_components,)
        Node by node, each node's components in the order given. For example
        ``dofs_of(range(n), "rz")`` lists the twist DOFs of a beam along z.
    """
    if isinstance(components, int | str):
        components = [components]
    return np.array([dof(node, c) for node in nodes for c in components], dtype=np.int64).reshape(
        -1
    )


def _require_model(model: BeamModel) -> int:
    require_shape(model.nodes, (None, 3), "model.nodes")
    require_finite(model.nodes, "model.nodes")
    n_nodes = len(model.nodes)
    elements = np.asarray(model.elements)
    require_shape(elements, (None, 2), "model.elements")
    if elements.dtype.kind not in "iu":
        raise fault("model.elements", f"has dtype {elements.dtype}, expected integers")
    if elements.size and (elements.min() < 0 or elements.max() >= n_nodes):
        raise fault("model.elements", f"refers to a node outside [0, {n_nodes})")
    if len(model.sections) != len(elements):
        raise fault(
            "model.sections", f"has {len(model.sections)} sections for {len(elements)} elements"
        )
    return n_nodes


def assemble(model: BeamModel) -> tuple[sp.csr_array, sp.csr_array]:
    """Global stiffness and mass matrices of a beam model.

    Parameters
    ----------
    model : BeamModel
        The mesh.

    Returns
    -------
    K : scipy.sparse.csr_array, shape (6 n_nodes, 6 n_nodes)
        Stiffness, symmetric positive semidefinite; N/m, N/rad, N m/rad.
    M : scipy.sparse.csr_array, shape (6 n_nodes, 6 n_nodes)
        Mass, symmetric positive semidefinite; kg, kg m, kg m^2.

    Raises
    ------
    InputError
        For a malformed mesh, or an element of zero length, with ``up`` along its axis, or with
        a bad section; the message names the element.

    Notes
    -----
    Element ``e`` with nodes ``(a, b)`` maps its 12 DOFs to ``[6a .. 6a+5, 6b .. 6b+5]``.
    The global matrices are the sums of the element matrices scattered on those DOFs: one COO
    triplet per element entry, with duplicates summed on conversion to CSR. Entries that are
    exactly zero are dropped, so a lumped mass stays diagonal.
    """
    n_nodes = _require_model(model)
    n_dof = 6 * n_nodes
    n_el = len(model.elements)
    K_e = np.zeros((n_el, 12, 12))
    M_e = np.zeros((n_el, 12, 12))
    for e, ((a, b), section) in enumerate(zip(model.elements, model.sections, strict=True)):
        try:
            K_e[e], M_e[e] = beam_element(
                section, model.nodes[a], model.nodes[b], model.up, model.mass
            )
        except InputError as error:
            raise InputError(f"{error}", parameter=f"element {e}") from None
    return scatter(K_e, model.elements, n_dof), scatter(M_e, model.elements, n_dof)


def scatter(A_e: NDArray[np.float64], connectivity: ArrayLike, n_dof: int) -> sp.csr_array:
    """Sum element matrices into a global sparse matrix (6 DOFs per node).

    Parameters
    ----------
    A_e : ndarray, shape (n_el, 6 k, 6 k)
        Element matrices, node by node in the order of ``connectivity``.
    connectivity : array_like of int, shape (n_el, k)
        The k node indices of each element.
    n_dof : int
        Size of the global matrix.

    Returns
    -------
    scipy.sparse.csr_array, shape (n_dof, n_dof)
        One COO triplet per element entry, duplicates summed, exact zeros dropped (so a
        lumped mass stays diagonal).
    """
    nodes = np.asarray(connectivity, dtype=np.int64)
    n_el, size = len(nodes), 6 * nodes.shape[1]
    element_dofs = (6 * nodes[:, :, None] + np.arange(6)).reshape(n_el, size)
    rows = np.broadcast_to(element_dofs[:, :, None], (n_el, size, size)).ravel()
    cols = np.broadcast_to(element_dofs[:, None, :], (n_el, size, size)).ravel()
    A = sp.coo_array((A_e.ravel(), (rows, cols)), shape=(n_dof, n_dof)).tocsr()
    A.sum_duplicates()
    A.eliminate_zeros()
    return A


@overload
def remove_dofs(
    K: NDArray[np.float64], M: NDArray[np.float64], fixed: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]: ...
@overload
def remove_dofs(
    K: sp.csr_array, M: sp.csr_array, fixed: ArrayLike
) -> tuple[sp.csr_array, sp.csr_array, NDArray[np.int64]]: ...
def remove_dofs(
    K: Matrix, M: Matrix, fixed: ArrayLike
) -> tuple[Matrix, Matrix, NDArray[np.int64]]:
    """Constrain DOFs to zero by deleting their rows and columns.

    Parameters
    ----------
    K, M : ndarray or scipy.sparse.csr_array, shape (n, n)
        Stiffness and mass.
    fixed : array_like of int, shape (n_fixed,)
        Distinct global DOF numbers in ``[0, n)``, in any order.

    Returns
    -------
    K_f, M_f : same storage as the input, shape (n - n_fixed, n - n_fixed)
        Stiffness and mass on the free DOFs.
    free : ndarray of int64, shape (n - n_fixed,)
        The kept global DOFs, ascending: row ``k`` of ``K_f`` is global DOF ``free[k]``.
    """
    n = require_square(K, "K")
    if require_square(M, "M") != n:
        raise fault("M", f"has order {M.shape[0]}, but K has order {n}")
    fixed = np.asarray(fixed)
    if fixed.size == 0:
        fixed = fixed.astype(np.int64).reshape(0)
    require_indices(fixed, n, "fixed DOFs")
    free = np.setdiff1d(np.arange(n, dtype=np.int64), fixed)
    return K[free][:, free], M[free][:, free], free
