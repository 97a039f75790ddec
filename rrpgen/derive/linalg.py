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


def solve_sparse(tape: Tape, matrix: Rows, rhs: list[Expr]) -> list[Expr]:
    """x with M x = ``rhs`` by the LᵀDL factorisation of ``solve_tree`` over M's own nonzeros (an
    entry that is structurally zero stays zero unless the elimination fills it in): for the mass
    matrix of a tree whose coordinates are not its joints' (mimic joints), where M keeps most of
    the branch sparsity but not the form of a ``parents`` array.  On a tree's M it is
    ``solve_tree``, operation for operation."""
    n = len(rhs)
    H = {(i, j): matrix[i][j] for i in range(n) for j in range(i + 1) if matrix[i][j] != 0}
    row: list[set[int]] = [{j for j in range(i) if (i, j) in H} for i in range(n)]  # nonzeros left of the diagonal
    inverse_pivot: list[Expr] = [sympy.S.Zero] * n
    columns: list[list[int]] = [[] for _ in range(n)]
    for k in reversed(range(n)):
        pivot = tape.let(H.get((k, k), sympy.S.Zero))
        inverse_pivot[k] = sympy.nan if pivot == 0 else tape.let(1 / pivot)
        columns[k] = sorted(row[k], reverse=True)
        for position, i in enumerate(columns[k]):
            a = tape.let(H[k, i] * inverse_pivot[k])
            for j in columns[k][position:]:
                H[i, j] = tape.let(H.get((i, j), sympy.S.Zero) - a * H[k, j])
                if j < i:
                    row[i].add(j)
            H[k, i] = a
    y = list(rhs)
    for i in reversed(range(n)):
        y[i] = tape.let(y[i])
        for j in columns[i]:
            y[j] = y[j] - H[i, j] * y[i]
    x: list[Expr] = [sympy.S.Zero] * n
    for i in range(n):
        x[i] = tape.let(y[i] * inverse_pivot[i] - sum((H[i, j] * x[j] for j in columns[i]), sympy.S.Zero))
    return x


def reversed_pays(matrix: Rows) -> bool:
    """Whether ``solve_sparse`` (elimination from the last coordinate) does less work on the
    nonzeros of ``matrix`` than ``solve_spd``'s LDLᵀ (from the first), counting the updates each
    makes with its fill-in; a tie keeps LDLᵀ."""
    n = len(matrix)
    forward = {(i, j) for i in range(n) for j in range(i) if matrix[i][j] != 0}
    work_forward = 0
    for j in range(n):
        for i in range(j + 1, n):
            shared = sum(1 for k in range(j) if (i, k) in forward and (j, k) in forward)
            work_forward += shared
            if shared:
                forward.add((i, j))
    row = [{j for j in range(i) if matrix[i][j] != 0} for i in range(n)]
    work_reversed = 0
    for k in reversed(range(n)):
        columns = sorted(row[k], reverse=True)
        work_reversed += len(columns) * (len(columns) + 1) // 2
        for position, i in enumerate(columns):
            row[i].update(j for j in columns[position + 1:])
    return work_reversed < work_forward
