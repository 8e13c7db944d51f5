"""Structured shell meshes: a flat rectangle and a circular cylinder of 4-node quads."""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from recla.checks import fault, require_finite, require_shape
from recla.fe.shells import AREA_RTOL, ShellModel, ShellSection


def _require_count(n: int, where: str, least: int) -> None:
    if isinstance(n, bool) or not isinstance(n, int | np.integer):
        raise fault(where, f"is {n!r}, expected an integer")
    if n < least:
        raise fault(where, f"is {n}, expected at least {least}")


def rectangle_mesh(
    origin: ArrayLike,
    a_vec: ArrayLike,
    b_vec: ArrayLike,
    n_a: int,
    n_b: int,
    section: ShellSection,
) -> ShellModel:
    """A structured mesh of the parallelogram ``origin + s a_vec + r b_vec``, s, r in [0, 1].

    Parameters
    ----------
    origin, a_vec, b_vec : array_like, shape (3,)
        A corner and the two edge vectors from it, m; they must not be parallel.
    n_a, n_b : int
        Number of elements along ``a_vec`` and ``b_vec``, at least 1.
    section : ShellSection
        The section of every element.

    Returns
    -------
    model : ShellModel
        ``(n_a + 1)(n_b + 1)`` nodes; node ``j (n_a + 1) + i`` is at
        ``origin + (i/n_a) a_vec + (j/n_b) b_vec``. Quads run counter-clockwise about
        ``a_vec × b_vec``, row by row along ``a_vec``.
    """
    origin, a_vec, b_vec = (np.asarray(v, dtype=float) for v in (origin, a_vec, b_vec))
    for name, vector in (("origin", origin), ("a_vec", a_vec), ("b_vec", b_vec)):
        require_shape(vector, (3,), name)
        require_finite(vector, name)
    _require_count(n_a, "n_a", 1)
    _require_count(n_b, "n_b", 1)
    area = float(np.linalg.norm(np.cross(a_vec, b_vec)))
    if not area > AREA_RTOL * float(np.linalg.norm(a_vec) * np.linalg.norm(b_vec)):
        raise fault("a_vec, b_vec", f"{a_vec.tolist()} and {b_vec.tolist()} are parallel")
    s, r = np.meshgrid(np.linspace(0, 1, n_a + 1), np.linspace(0, 1, n_b + 1))
    nodes = origin + s.reshape(-1, 1) * a_vec + r.reshape(-1, 1) * b_vec
    i, j = np.meshgrid(np.arange(n_a), np.arange(n_b))
    first = (j * (n_a + 1) + i).reshape(-1).astype(np.int64)
    quads = np.column_stack([first, first + 1, first + n_a + 2, first + n_a + 1])
    return ShellModel(nodes=nodes, quads=quads, sections=(section,) * len(quads))


def cylinder_mesh(
    radius: float,
    length: float,
    n_circ: int,
    n_axial: int,
    section: ShellSection,
    axis: Literal["x", "y", "z"] = "z",
    z0: float = 0.0,
) -> ShellModel:
    """A faceted circular cylinder of flat quads, open at both ends.

    Parameters
    ----------
    radius : float
        Radius of the circle through the nodes, m.
    length : float
        Length along the axis, m.
    n_circ : int
        Number of facets around, at least 3.
    n_axial : int
        Number of elements along the axis, at least 1.
    section : ShellSection
        The section of every element.
    axis : {"x", "y", "z"}
        The global axis of the cylinder, through the origin.
    z0 : float
        Axial coordinate of the first ring, m; the last is at ``z0 + length``.

    Returns
    -------
    model : ShellModel
        ``n_circ (n_axial + 1)`` nodes; node ``j n_circ + k`` is on ring ``j`` at angle
        ``2 π k / n_circ``. For ``axis="z"`` that is ``(r cos, r sin, z0 + j length/n_axial)``;
        for x and y the coordinates are permuted cyclically, (z, x, y) and (y, z, x). The
        quads' normals point outward.
    """
    for name, value in (("radius", radius), ("length", length)):
        if not (np.isfinite(value) and value > 0):
            raise fault(name, f"is {value}, expected a positive length")
    if not np.isfinite(z0):
        raise fault("z0", f"is {z0}, expected a finite number")
    _require_count(n_circ, "n_circ", 3)
    _require_count(n_axial, "n_axial", 1)
    if axis not in ("x", "y", "z"):
        raise fault("axis", f"is {axis!r}, expected 'x', 'y' or 'z'")
    angle = 2 * np.pi * np.arange(n_circ) / n_circ
    ring = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    s = z0 + length * np.arange(n_axial + 1) / n_axial
    local = np.column_stack([np.tile(ring, (n_axial + 1, 1)), np.repeat(s, n_circ)])
    nodes = np.roll(local, "zxy".index(axis), axis=1)
    k = np.tile(np.arange(n_circ), n_axial)
    j = np.repeat(np.arange(n_axial), n_circ)
    quads = np.column_stack(
        [
            j * n_circ + k,
            j * n_circ + (k + 1) % n_circ,
            (j + 1) * n_circ + (k + 1) % n_circ,
            (j + 1) * n_circ + k,
        ]
    ).astype(np.int64)
    return ShellModel(nodes=nodes, quads=quads, sections=(section,) * len(quads))
