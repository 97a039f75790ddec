"""Stage 3, dynamics: ``Chain`` → ``Dynamics``.

Two derivations give the same quantities on a shared ``Tape``:

- ``newton_euler`` (default): recursive Newton-Euler for τ, g and the bias; M by the
  composite-rigid-body recursion; the Christoffel C column by column, C e_j = Γ(q̇, e_j) for the
  symmetric bilinear form Γ with Γ(q̇, q̇) = C q̇ (module ``newton_euler``).
- ``lagrange``: the seed paper's Lagrange-Euler form, D = Σ Aᵢᵀ mᵢ Aᵢ + Bᵢᵀ Rᵢ Iᵢ Rᵢᵀ Bᵢ,
  g = ∂P/∂q and C from the Christoffel symbols of D (module ``lagrange``).

``finish`` adds what both share: forward dynamics by an LDLᵀ solve of M q̈ = τ - b, on the tape.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from .model import Chain
from .tape import Tape

Expr = sympy.Expr
Vector = tuple[Expr, ...]
Matrix = tuple[tuple[Expr, ...], ...]

METHODS = ("newton_euler", "lagrange")


@dataclass(frozen=True)
class Dynamics:
    """Symbolic dynamics of one chain, as outputs of ``tape``.

    ``M`` mass matrix, ``C`` Christoffel Coriolis matrix, ``g`` gravity vector, ``tau`` inverse
    dynamics (over q̈), ``bias`` = C q̇ + g, ``qdd`` forward dynamics (over ``tau_in``),
    ``kinetic``/``potential`` energies.  All are expressions in q, q̇, q̈, ``tau_in`` and temps.
    """

    chain: Chain
    method: str
    tape: Tape
    tau_in: Vector
    M: Matrix
    C: Matrix
    g: Vector
    tau: Vector
    bias: Vector
    qdd: Vector
    kinetic: Expr
    potential: Expr


@dataclass(frozen=True)
class Derived:
    """What a derivation method produces before ``finish``."""

    M: Matrix
    C: Matrix
    g: Vector
    tau: Vector
    bias: Vector
    kinetic: Expr
    potential: Expr


def derive(chain: Chain, method: str = "newton_euler") -> Dynamics:
    """Derive every dynamics quantity of ``chain`` with ``method`` (one of ``METHODS``)."""
    from . import lagrange, newton_euler

    derivations = {"newton_euler": newton_euler.derive, "lagrange": lagrange.derive}
    if method not in derivations:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    tape = Tape()
    derived = derivations[method](chain, tape)
    tau_in = tuple(sympy.Symbol(f"_tau{i}", real=True) for i in range(chain.n))
    qdd = solve_spd(tape, derived.M, [tape.let(t - b) for t, b in zip(tau_in, derived.bias)])
    return Dynamics(
        chain, method, tape, tau_in, derived.M, derived.C, derived.g, derived.tau, derived.bias,
        tuple(qdd), derived.kinetic, derived.potential,
    )


def solve_spd(tape: Tape, matrix: Matrix, rhs: list[Expr]) -> list[Expr]:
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
