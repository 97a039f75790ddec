"""Linear algebra on the tape: symmetric positive definite solves by LDLᵀ, sparse where M is."""

from __future__ import annotations

import sympy

from .tape import Tape
from .types import Expr, Rows


def solve_spd(tape: Tape, matrix: Rows, rhs: list[Expr]) -> list[Expr]:
    """x with ``matrix`` x = ``rhs`` for a symmetric positive definite matrix, by LDLᵀ on the tape.

    U = L D is kept beside L, so each pivot is inverted once; structural zeros of the matrix stay
    zeros (no work is recorded for them).  A pivot that is identically zero (a joint that moves no
    mass or inertia) makes the matrix singular for every state: the solution is then NaN throughout.
    """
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
