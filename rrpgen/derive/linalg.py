"""Linear algebra on the tape: symmetric positive definite solves by LDLᵀ, sparse where M is."""

from __future__ import annotations

import sympy

from .tape import Tape
from .types import Expr, Rows


def solve_spd(tape: Tape, matrix: Rows, rhs: list[Expr], parents: tuple[int, ...] = ()) -> list[Expr]:
    """x with ``matrix`` x = ``rhs`` for a symmetric positive definite matrix, by LDLᵀ on the tape;
    the mass matrix of a tree (``parents``: the parent of each joint, as ``Chain.parents``) by
    ``solve_tree``, which keeps its branch sparsity.

    U = L D is kept beside L, so each pivot is inverted once; structural zeros of the matrix stay
    zeros (no work is recorded for them).  A pivot that is identically zero (a joint that moves no
    mass or inertia) makes the matrix singular for every state: the solution is then NaN throughout.
    """
    if parents:
        return solve_tree(tape, matrix, rhs, parents)
    n = len(rhs)
    lower: dict[tuple[int, int], Expr] = {}
    scaled: dict[tuple[int, int], Expr] = {}
    inverse_pivot: list[Expr] = []
    for j in range(n):
        pivot = tape.let(matrix[j][j] - _dot(lower, scaled, j, j, j))
        inverse_pivot.append(sympy.nan if pivot == 0 else tape.let(1 / pivot))
        for i in range(j + 1, n):
            scaled[i, j] = tape.let(matrix[i][j] - _dot(scaled, lower, i, j, j))
            lower[i, j] = tape.let(scaled[i, j] * inverse_pivot[j])
    forward: list[Expr] = []
    for i in range(n):
        forward.append(tape.let(rhs[i] - sum((lower[i, k] * forward[k] for k in range(i)), sympy.S.Zero)))
    solution: list[Expr] = [sympy.S.Zero] * n
    for i in reversed(range(n)):
        back = sum((lower[k, i] * solution[k] for k in range(i + 1, n)), sympy.S.Zero)
        solution[i] = tape.let(forward[i] * inverse_pivot[i] - back)
    return solution


def _dot(left: dict, right: dict, i: int, j: int, count: int) -> Expr:
    """Σ_{k < count} left[i, k] · right[j, k]."""
    return sum((left[i, k] * right[j, k] for k in range(count)), sympy.S.Zero)


def solve_tree(tape: Tape, matrix: Rows, rhs: list[Expr], parents: tuple[int, ...]) -> list[Expr]:
    """x with M x = ``rhs`` for the mass matrix M of a tree, by Featherstone's LᵀDL factorisation
    (Rigid Body Dynamics Algorithms, 6.5): from the leaves to the root, so that L has entries only
    where M has them (between a joint and its ancestors) and no work fills in the zeros between
    branches.  A pivot that is identically zero gives NaN throughout, as ``solve_spd``."""
    n = len(rhs)

    def above(i: int) -> list[int]:
        found = []
        while parents[i] >= 0:
            i = parents[i]
            found.append(i)
        return found

    H = {(i, j): matrix[i][j] for i in range(n) for j in [i, *above(i)]}
    inverse_pivot: list[Expr] = [sympy.S.Zero] * n
    for k in reversed(range(n)):
        pivot = tape.let(H[k, k])
        inverse_pivot[k] = sympy.nan if pivot == 0 else tape.let(1 / pivot)
        ancestors = above(k)
        for position, i in enumerate(ancestors):
            a = tape.let(H[k, i] * inverse_pivot[k])
            for j in ancestors[position:]:
                H[i, j] = tape.let(H[i, j] - a * H[k, j])
            H[k, i] = a
    y = list(rhs)
    for i in reversed(range(n)):
        y[i] = tape.let(y[i])
        for j in above(i):
            y[j] = y[j] - H[i, j] * y[i]
    x: list[Expr] = [sympy.S.Zero] * n
    for i in range(n):
        x[i] = tape.let(y[i] * inverse_pivot[i] - sum((H[i, j] * x[j] for j in above(i)), sympy.S.Zero))
    return x
