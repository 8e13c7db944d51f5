"""A small mesh builder for the demonstrations' beam, shell and lumped-mass models."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from recla.fe.assembly import BeamModel, assemble
from recla.fe.elements import BeamSection
from recla.fe.shells import ShellModel, assemble_shells

Up = tuple[float, float, float]
"""A beam orientation vector (see :func:`recla.fe.elements.direction_cosines`)."""
X_UP: Up = (1.0, 0.0, 0.0)
"""Orientation vector of the sticks and the appendage brackets (along z, local y is global x)."""
Z_UP: Up = (0.0, 0.0, 1.0)
"""Orientation vector of the spokes, struts and booster joints, all off the z axis."""


class MeshBuilder:
    """Nodes, beams grouped by orientation vector, and lumped masses ``(node, kg, kg m^2)``.

    The demos' one mutable object: a builder used inside a model function and dropped once
    it has given its matrices.
    """

    def __init__(self, nodes: list[NDArray[np.float64]]) -> None:
        self.nodes = list(nodes)
        self.beams: dict[Up, list[tuple[int, int, BeamSection]]] = {}
        self.masses: list[tuple[int, float, float]] = []

    def node(self, xyz: ArrayLike) -> int:
        self.nodes.append(np.asarray(xyz, dtype=float))
        return len(self.nodes) - 1

    def beam(self, a: int, b: int, section: BeamSection, up: Up) -> None:
        self.beams.setdefault(up, []).append((a, b, section))

    def line(self, a: int, end: ArrayLike, n: int, section: BeamSection, up: Up) -> list[int]:
        """``n`` equal elements from node ``a`` to new nodes up to ``end``; the line's nodes."""
        start = self.nodes[a]
        line = [a] + [self.node(start + (np.asarray(end) - start) * k / n) for k in range(1, n + 1)]
        for p, q in pairwise(line):
            self.beam(p, q, section, up)
        return line

    def nearest(self, xy: ArrayLike, among: list[int]) -> int:
        target = np.asarray(xy, dtype=float)
        return min(among, key=lambda k: float(np.linalg.norm(self.nodes[k][:2] - target)))

    def matrices(self, shells: ShellModel | None = None) -> tuple[sp.csr_array, sp.csr_array]:
        """``(K, M)`` on 6 DOFs per node: shells (first nodes), beams, then lumped masses."""
        n = len(self.nodes)
        K, M = sp.csr_array((6 * n, 6 * n)), sp.csr_array((6 * n, 6 * n))
        if shells is not None:
            K, M = assemble_shells(shells, n_nodes=n)
        for up, els in self.beams.items():
            K_b, M_b = assemble(BeamModel(np.array(self.nodes), np.array([e[:2] for e in els]),
                                          tuple(e[2] for e in els), np.array(up)))
            K, M = K + K_b, M + M_b
        lumped = np.zeros((n, 6))
        for k, mass, inertia in self.masses:
            lumped[k] += [mass] * 3 + [inertia] * 3
        return sp.csr_array(K), sp.csr_array(M + sp.diags_array(lumped.ravel()))
