"""Exact derivatives of the dynamics, on the tape: what trajectory optimisation and MPC call.

- ∂τ/∂q and ∂τ/∂q̇ of inverse dynamics (∂τ/∂q̈ is M): each column is the forward-mode derivative
  of τ along one joint coordinate or rate (on a floating base, along one of the base's six
  tangent directions, as Pinocchio's: the pose moved by a unit twist in its own frame).  Coulomb
  friction's sign(q̇) counts as constant.  Carpentier and Mansard's analytical algorithm
  (``rnea_derivatives``) gives them too, with fewer operations on most arms of general geometry
  with six joints or more; ``likely_cheapest`` says which may be the cheaper.
- ∂q̈/∂q, ∂q̈/∂q̇ of forward dynamics and ∂q̈/∂τ = M⁻¹, as Pinocchio's ABA derivatives (Carpentier
  and Mansard, RSS 2018) give them: differentiating M(q) q̈ + b(q, q̇) = τ at the solution
  q̈ = FD(q, q̇, τ) gives ∂q̈/∂x = -M⁻¹ ∂τ/∂x |_{q̈ = FD}, solved with the LDLᵀ factors of forward
  dynamics (shared on the tape), and M⁻¹ from the same factors (no general inverse).
"""

from __future__ import annotations

import sympy

from ..arithmetic import count_ops
from ..model import Coordinates
from .kinematics import Pose, configuration_rates
from .linalg import solve_spd
from .tape import Tape
from .types import Rows, Vector


def jacobian_columns(tape: Tape, outputs: Vector, inputs: Vector) -> Rows:
    """∂outputs/∂inputs as rows of outputs, one forward-mode pass per input."""
    columns = [tape.derivative(outputs, {symbol: 1}) for symbol in inputs]
    return tuple(tuple(column[i] for column in columns) for i in range(len(outputs)))


def inverse_dynamics_derivatives(coordinates: Coordinates, tape: Tape, tau: Vector,
                                 base: Pose | None = None) -> tuple[Rows, Rows]:
    """(∂τ/∂q, ∂τ/∂q̇), each n x n (``base``: a floating base's world pose)."""
    if not coordinates.floating:
        return jacobian_columns(tape, tau, coordinates.q), jacobian_columns(tape, tau, coordinates.qd)
    units = [[int(i == k) for i in range(coordinates.n)] for k in range(coordinates.n)]
    columns = [tape.derivative(tau, configuration_rates(coordinates, tape, unit, base)) for unit in units]
    return tuple(tuple(column[i] for column in columns) for i in range(len(tau))), jacobian_columns(tape, tau, coordinates.qd)


MARGIN = 0.15
"""How much fewer operations the tape counts for one set of derivatives than for another before the
other is dropped unoptimized: within it, the optimizer's counts decide (measured on example and
random arms: the tape's count is 4-8 % above the optimized one and picked wrong only within 2 %)."""


def likely_cheapest(tape: Tape, candidates: list[tuple[Rows, Rows]]) -> list[int]:
    """The indices of ``candidates`` (the same derivatives, as (∂τ/∂q, ∂τ/∂q̇)) that may take the
    fewest operations, the likeliest first: those whose tape count is within ``MARGIN`` of the least."""
    costs = [tape_cost(tape, [entry for matrix in candidate for row in matrix for entry in row]) for candidate in candidates]
    order = sorted(range(len(candidates)), key=costs.__getitem__)
    return [k for k in order if costs[k] <= (1 + MARGIN) * costs[order[0]]]


def tape_cost(tape: Tape, entries: list[sympy.Expr]) -> int:
    """The operations of ``entries`` and of the statements they need on the tape, each once."""
    return sum(count_ops(tape.definitions[s]) for s in tape.dependencies(entries)) + sum(map(count_ops, entries))


def mass_matrix_inverse(tape: Tape, M: Rows, parents: tuple[int, ...] = ()) -> Rows:
    """M⁻¹, column by column from the LDLᵀ factors (symmetric: rows are columns); ``parents`` of a tree."""
    n = len(M)
    columns = [solve_spd(tape, M, [sympy.S.One if i == j else sympy.S.Zero for i in range(n)], parents) for j in range(n)]
    return tuple(tuple(columns[j][i] for j in range(n)) for i in range(n))


def forward_dynamics_derivatives(coordinates: Coordinates, tape: Tape, M: Rows, dtau: tuple[Rows, Rows],
                                 qdd: Vector) -> tuple[Rows, Rows, Rows]:
    """(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹) at q̈ = ``qdd`` (forward dynamics' solution), from ``dtau`` = (∂τ/∂q, ∂τ/∂q̇)."""
    n = coordinates.n
    at_solution = dict(zip(coordinates.qdd, qdd))
    results = []
    for matrix in dtau:
        flat = tape.substitute([entry for row in matrix for entry in row], at_solution)
        columns = [solve_spd(tape, M, [-flat[i * n + j] for i in range(n)], coordinates.parents) for j in range(n)]
        results.append(tuple(tuple(columns[j][i] for j in range(n)) for i in range(n)))
    return results[0], results[1], mass_matrix_inverse(tape, M, coordinates.parents)
