"""Stage 3, dynamics: ``Chain`` → ``Dynamics``.

Two derivations give the same quantities on a shared ``Tape``:

- ``newton_euler`` (default): recursive Newton-Euler for τ, g and the bias; M by the
  composite-rigid-body recursion; the Christoffel C column by column, C e_j = Γ(q̇, e_j) for the
  symmetric bilinear form Γ with Γ(q̇, q̇) = C q̇ (module ``newton_euler``).
- ``lagrange``: the seed paper's Lagrange-Euler form, D = Σ Aᵢᵀ mᵢ Aᵢ + Bᵢᵀ Rᵢ Iᵢ Rᵢᵀ Bᵢ,
  g = ∂P/∂q and C from the Christoffel symbols of D (module ``lagrange``).

``derive`` adds what both share: the joints' armature on M's diagonal, their friction
Fv q̇ + Fc sign(q̇) in τ and the bias, and forward dynamics by an LDLᵀ solve of M q̈ = τ - b, on the
tape.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from .base_parameters import BaseParameters
from .model import Chain
from .tape import Tape

Expr = sympy.Expr
Vector = tuple[Expr, ...]
Matrix = tuple[tuple[Expr, ...], ...]

METHODS = ("newton_euler", "lagrange")


@dataclass(frozen=True)
class Dynamics:
    """Symbolic dynamics of one chain, as outputs of ``tape``.

    ``M`` mass matrix (armature included), ``C`` Christoffel Coriolis matrix, ``g`` gravity vector,
    ``friction`` the joint friction Fv q̇ + Fc sign(q̇), ``tau`` inverse dynamics (over q̈),
    ``bias`` = C q̇ + g + friction, ``qdd`` forward dynamics (over ``tau_in``),
    ``kinetic``/``potential`` energies (the rotors' ½ Ia q̇² included), ``regressor`` Y (None
    unless asked for) with τ = Y π for the inertial parameters π named ``parameter_names`` with
    values ``parameter_values``, and ``base`` its base parameters (None without the regressor);
    ``derivatives`` (None unless asked for) holds ∂τ/∂q, ∂τ/∂q̇, ∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹.
    All are expressions in q, q̇, q̈, ``tau_in`` and temps.
    """

    chain: Chain
    method: str
    tape: Tape
    tau_in: Vector
    M: Matrix
    C: Matrix
    g: Vector
    friction: Vector
    tau: Vector
    bias: Vector
    qdd: Vector
    kinetic: Expr
    potential: Expr
    regressor: Matrix | None
    base: BaseParameters | None
    derivatives: tuple[Matrix, Matrix, Matrix, Matrix, Matrix] | None
    parameter_names: tuple[str, ...]
    parameter_values: Vector
    tool_pose: Vector
    link_poses: Vector
    jacobian: Matrix
    jacobian_dot_qd: Vector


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


def derive(chain: Chain, method: str = "newton_euler", with_regressor: bool = False,
           with_derivatives: bool = False) -> Dynamics:
    """Derive every dynamics quantity of ``chain`` with ``method`` (one of ``METHODS``); the
    regressor only ``with_regressor`` and the derivatives only ``with_derivatives`` (they cost
    build time that most users do not need)."""
    from . import base_parameters, derivatives, kinematics, lagrange, newton_euler, regressor

    derivations = {"newton_euler": newton_euler.derive, "lagrange": lagrange.derive}
    if method not in derivations:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    tape = Tape()
    derived = derivations[method](chain, tape)
    joints, qd, qdd = chain.joints, chain.qd, chain.qdd
    M = tuple(tuple(tape.let(entry + joints[i].armature) if i == j else entry for j, entry in enumerate(row))
              for i, row in enumerate(derived.M))
    friction = tuple(tape.let(joint.viscous * rate + joint.coulomb * sympy.sign(rate)) for joint, rate in zip(joints, qd))
    tau = tuple(tape.let(t + joint.armature * a + f) for t, joint, a, f in zip(derived.tau, joints, qdd, friction))
    bias = tuple(tape.let(b + f) for b, f in zip(derived.bias, friction))
    kinetic = tape.let(derived.kinetic + sum((joint.armature * rate**2 for joint, rate in zip(joints, qd)), sympy.S.Zero) / 2)
    tau_in = tuple(sympy.Symbol(f"_tau{i}", real=True) for i in range(chain.n))
    solution = solve_spd(tape, M, [tape.let(t - b) for t, b in zip(tau_in, bias)])
    names, values = regressor.inertial_parameters(chain)
    kin = newton_euler.frames(chain, tape)
    Y = regressor.regressor(chain, tape, kin) if with_regressor else None
    base = base_parameters.find(chain, tape, Y, names) if with_regressor else None
    if with_derivatives:
        dtau = derivatives.inverse_dynamics_derivatives(chain, tape, tau)
        derived_derivatives = (*dtau, *derivatives.forward_dynamics_derivatives(chain, tape, M, dtau, solution))
    else:
        derived_derivatives = None
    poses = kinematics.body_poses(chain, tape, kin)
    tool = kinematics.tool_pose(chain, tape, poses)
    J = kinematics.jacobian(chain, tape, poses, tool)
    return Dynamics(chain, method, tape, tau_in, M, derived.C, derived.g, friction, tau, bias, tuple(solution),
                    kinetic, derived.potential, Y, base, derived_derivatives, names, values, kinematics.flat(tool),
                    kinematics.link_poses(chain, tape, poses), J, kinematics.jacobian_dot_qd(chain, tape, J))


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
