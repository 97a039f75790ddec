"""Mimic joints: the dynamics of every joint carried into the independent coordinates.

A mimic joint moves as m·q_leader (plus its offset, as any joint), so the joint variables are
q_joints = G q + offsets, q̇_joints = G q̇ and q̈_joints = G q̈ with G constant (``Chain.coupling``).
The derivations run over the joints, each with a variable of its own; here a mimic joint's
variables become its leader's, and what is in joint space is carried into the coordinates by the
principle of virtual work: M ← GᵀMG, C ← GᵀCG, g, τ, the bias, the friction and Y ← Gᵀ(·), J ← J G
(a floating base's six velocities pass through G unchanged).
G is constant, so the coupled C is the Christoffel matrix of the coupled M (Ṁ − 2C stays skew) and
the coupled g is ∂P/∂q.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy

from ..model import Chain
from .tape import Tape
from .types import Rows, Vector


class Coupling:
    """The map from ``chain``'s joints to its coordinates, recording on ``tape``."""

    def __init__(self, chain: Chain, tape: Tape):
        self.tape = tape
        self.G = chain.coupling
        if chain.floating:  # a floating base's six velocities come first, each its own coordinate
            one, zero = sympy.S.One, sympy.S.Zero
            width = len(self.G[0])
            self.G = (*(tuple(one if i == k else zero for k in range(6 + width)) for i in range(6)),
                      *((zero,) * 6 + row for row in self.G))
        self.values = chain.mimic_values()
        self.armatures = [joint.armature for joint in chain.joints]

    def substitute(self, exprs: Sequence[sympy.Expr]) -> list[sympy.Expr]:
        """``exprs`` with every mimic joint's variables written as its leader's."""
        return self.tape.substitute(list(exprs), self.values)

    def substitute_rows(self, matrix: Rows) -> Rows:
        """``matrix`` with every mimic joint's variables written as its leader's."""
        width = len(matrix[0]) if matrix else 0
        flat = self.substitute([entry for row in matrix for entry in row])
        return tuple(tuple(flat[r * width:(r + 1) * width]) for r in range(len(matrix)))

    def forces(self, vector: Vector) -> Vector:
        """Gᵀ f: joint forces as generalized forces."""
        return tuple(self._sum(self.G[i][k] * vector[i] for i in range(len(self.G))) for k in range(len(self.G[0])))

    def rows(self, matrix: Rows) -> Rows:
        """Gᵀ A for a matrix A with a row per joint."""
        columns = [self.forces([row[c] for row in matrix]) for c in range(len(matrix[0]))]
        return tuple(tuple(column[k] for column in columns) for k in range(len(self.G[0])))

    def columns(self, matrix: Rows) -> Rows:
        """A G for a matrix A with a column per joint (a Jacobian)."""
        return tuple(tuple(self._sum(row[i] * self.G[i][k] for i in range(len(self.G))) for k in range(len(self.G[0])))
                     for row in matrix)

    def armature(self) -> list[sympy.Expr]:
        """The joint coordinates' rotor inertias (a floating base's six have none): the diagonal of
        Gᵀ diag(Ia) G, which has no other entries (each joint moves with one coordinate)."""
        G, offset = self.G, len(self.G) - len(self.armatures)
        return [sympy.Add(*(G[offset + i][k] ** 2 * a for i, a in enumerate(self.armatures) if a != 0))
                for k in range(offset, len(G[0]))]

    def both(self, matrix: Rows, symmetric: bool = False) -> Rows:
        """Gᵀ A G for a joint-space matrix A (C; M ``symmetric``: each entry above the diagonal is
        computed once and mirrored, so the result is symmetric to the bit)."""
        product = self.rows(self.columns(matrix))
        if not symmetric:
            return product
        return tuple(tuple(product[min(a, b)][max(a, b)] for b in range(len(product))) for a in range(len(product)))

    def _sum(self, terms) -> sympy.Expr:
        return self.tape.let(sympy.Add(*(term for term in terms if term != 0)))
