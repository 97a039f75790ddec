"""Lagrange-Euler derivation, as in the seed paper (Yaren & Küçük, 2019), on a tape.

With base-frame centre-of-mass Jacobians Aᵢ (linear) and Bᵢ (angular) and link orientations Rᵢ:

    D(q) = Σ Aᵢᵀ mᵢ Aᵢ + Bᵢᵀ Rᵢ Iᵢ Rᵢᵀ Bᵢ,     P(q) = -Σ mᵢ gᵀ pᵢ,     g = ∂P/∂q,
    C_ij = Σ_k ½ (∂D_ij/∂q_k + ∂D_ik/∂q_j - ∂D_jk/∂q_i) q̇_k   (Christoffel symbols of D),
    τ = D q̈ + C q̇ + g.

Derivatives are taken through the tape (forward mode), never by expanding D.
"""

from __future__ import annotations

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain
from .frames import column, frames
from .tape import Tape
from .types import Derived


def derive(chain: Chain, tape: Tape) -> Derived:
    """D, C, g, τ, bias and energies of ``chain`` by the Lagrange-Euler equations."""
    n = chain.n
    kin = frames(chain, tape)
    poses = {-1: (Matrix.eye(3), Matrix([0, 0, 0]))}
    axes, origins = [], []
    D = [[sympy.S.Zero] * n for _ in range(n)]
    potential = sympy.S.Zero
    for i, joint in enumerate(chain.joints):
        R, p = poses[chain.parent[i]]
        p = column(tape, p + R * kin.origins[i])
        R = column(tape, R * kin.rotations[i])
        poses[i] = (R, p)
        axes.append(column(tape, R * joint.axis))
        origins.append(p)
        centre = column(tape, p + R * joint.com)
        carriers = sorted(chain.ancestors(i))  # the joints that move body i
        linear = {j: column(tape, axes[j].cross(centre - origins[j])) if chain.joints[j].revolute else axes[j]
                  for j in carriers}
        angular = {j: axes[j] if chain.joints[j].revolute else Matrix([0, 0, 0]) for j in carriers}
        inertia = column(tape, R * column(tape, joint.inertia * R.T))
        for position, j in enumerate(carriers):
            spun = column(tape, inertia * angular[j])
            for k in carriers[position:]:
                term = joint.mass * (linear[j].T * linear[k])[0] + (angular[k].T * spun)[0]
                D[j][k] = tape.let(D[j][k] + tape.let(term))
        potential = tape.let(potential - joint.mass * (chain.base_gravity.T * centre)[0])
    for j in range(n):
        for k in range(j):
            D[j][k] = D[k][j]
    upper = [D[j][k] for j in range(n) for k in range(j, n)]
    slopes = []
    for k in range(n):
        values = iter(tape.derivative(upper, {chain.q[k]: 1}))
        slope = [[sympy.S.Zero] * n for _ in range(n)]
        for j in range(n):
            for m in range(j, n):
                slope[j][m] = slope[m][j] = next(values)
        slopes.append(slope)
    C = tuple(
        tuple(
            tape.let(sum((tape.let(slopes[k][i][j] + slopes[j][i][k] - slopes[i][j][k]) * chain.qd[k] for k in range(n)), sympy.S.Zero) / 2)
            for j in range(n)
        )
        for i in range(n)
    )
    g = tuple(tape.derivative([potential], {chain.q[k]: 1})[0] for k in range(n))
    bias = tuple(tape.let(sum((C[i][j] * chain.qd[j] for j in range(n)), sympy.S.Zero) + g[i]) for i in range(n))
    tau = tuple(tape.let(sum((D[i][j] * chain.qdd[j] for j in range(n)), sympy.S.Zero) + bias[i]) for i in range(n))
    kinetic = tape.let(sum((D[i][j] * chain.qd[i] * chain.qd[j] for i in range(n) for j in range(n)), sympy.S.Zero) / 2)
    return Derived(
        M=tuple(tuple(row) for row in D), C=C, g=g, tau=tau, bias=bias, kinetic=kinetic, potential=potential
    )
