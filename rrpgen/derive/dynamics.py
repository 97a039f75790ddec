"""Stage 3, dynamics: ``Chain`` → ``Dynamics``.

Two derivations give the same quantities on a shared ``Tape``:

- ``newton_euler`` (default): recursive Newton-Euler for τ, g and the bias; M by the
  composite-rigid-body recursion; the Christoffel C column by column, C e_j = Γ(q̇, e_j) for the
  symmetric bilinear form Γ with Γ(q̇, q̇) = C q̇ (module ``newton_euler``).
- ``lagrange``: the seed paper's Lagrange-Euler form, D = Σ Aᵢᵀ mᵢ Aᵢ + Bᵢᵀ Rᵢ Iᵢ Rᵢᵀ Bᵢ,
  g = ∂P/∂q and C from the Christoffel symbols of D (module ``lagrange``).

On a fixed base of three joints or more ``derive`` takes Newton-Euler's C as half the rigid
bodies' ∂τ/∂q̇ instead (``coriolis_by_rates``, in the frame where that is cheapest) where it costs
fewer operations.  It adds what both derivations share: the joints' armature on M's diagonal,
their friction (``Joint.friction``: Fv q̇ + Fc sign(q̇), + Fo sign(q̇)² where the Coulomb force is
asymmetric) in τ and the bias, forward dynamics by an LDLᵀ solve of M q̈ = τ - b (from the leaves
on a tree, and where mimic joints leave M sparse without a parents array, wherever that does less
work), on the tape, the kinematics, and the derivatives (forward mode on the tape, and Carpentier
and Mansard's algorithm in a body's frame where that is cheaper: ``derivatives_by_frames``).
Both derivations work in the base frame, with gravity in it; the potential energy gains the base's
height in the world and the kinematics are reported in the world frame (``Chain.base``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy

from ..errors import SpecError
from ..model import Chain
from . import (
    base_parameters,
    derivatives,
    kinematics,
    lagrange,
    newton_euler,
    regressor,
    rnea_derivatives,
)
from .coupling import Coupling
from .frames import Base, Frames, bodies, floating_base, frames
from .linalg import reversed_pays, solve_sparse, solve_spd
from .tape import Tape
from .types import Dynamics, Rows

METHODS = ("newton_euler", "lagrange")
CORIOLIS_FORMS = ("fewest", "columns")
"""How a build takes C: the form of the fewest operations (half the rigid bodies' ∂τ/∂q̇ where
``rates_may_pay`` and the tape counts fewer for it, ``coriolis_by_rates``), or the derivation's own
C always (what the compiled array back ends run faster: see ``backends.arrays.CORIOLIS``)."""
DERIVATIVE_ALGORITHMS = ("forward", "analytic")
"""∂τ/∂q and ∂τ/∂q̇ by forward mode on the tape (``derivatives``) and by Carpentier and Mansard's
analytical algorithm (``rnea_derivatives``)."""


def derive(chain: Chain, method: str = "newton_euler", with_regressor: bool = False,
           with_derivatives: bool = False, derivative_algorithms: tuple[str, ...] = DERIVATIVE_ALGORITHMS,
           coriolis: str = "fewest") -> Dynamics:
    """Derive every dynamics quantity of ``chain`` with ``method`` (one of ``METHODS``); the
    regressor only ``with_regressor`` and the derivatives only ``with_derivatives`` (they cost
    build time that most users do not need), by those of ``derivative_algorithms`` that may take
    the fewest operations (``derivatives.likely_cheapest``); C in the form of ``coriolis`` (one
    of ``CORIOLIS_FORMS``)."""

    derivations = {"newton_euler": newton_euler.derive, "lagrange": lagrange.derive}
    if method not in derivations:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    if coriolis not in CORIOLIS_FORMS:
        raise ValueError(f"unknown form of C {coriolis!r}; expected one of {', '.join(CORIOLIS_FORMS)}")
    if chain.floating and method == "lagrange":
        raise SpecError("a floating base does not support method lagrange yet; build it with newton_euler")
    tape = Tape()
    derived = derivations[method](chain, tape)
    joints, qd, qdd = chain.joints, chain.qd, chain.qdd
    offset = 6 if chain.floating else 0  # the floating base's entries come first; armature and friction are the joints'
    M = plus_diagonal(tape, derived.M, [joint.armature for joint in joints], offset)
    friction = tuple(tape.let(joint.friction(rate)) for joint, rate in zip(joints, qd))
    tau = (*derived.tau[:offset], *(tape.let(t + joint.armature * a + f)
                                    for t, joint, a, f in zip(derived.tau[offset:], joints, qdd, friction)))
    bias = (*derived.bias[:offset], *(tape.let(b + f) for b, f in zip(derived.bias[offset:], friction)))
    friction = (sympy.S.Zero,) * offset + friction
    kinetic = tape.let(derived.kinetic + sum((joint.armature * rate**2 for joint, rate in zip(joints, qd)), sympy.S.Zero) / 2)
    potential = derived.potential
    if any(v != 0 for v in chain.base[1]):  # the base's own height in the field, for every mass
        total = sum((joint.mass for joint in joints), sympy.S.Zero)
        potential = tape.let(potential - (chain.gravity.T * chain.base[1])[0] * total)
    C, g = derived.C, derived.g
    coupling = Coupling(chain, tape) if chain.coupled else None
    if coupling:
        C = coupling.substitute_rows(C)
        C = coupling.rows(C) if derived.coordinate_columns else coupling.both(C)
        if derived.coupled_M is None:
            M = coupling.both(coupling.substitute_rows(M), True)
        else:
            M = coupling.substitute_rows(plus_diagonal(tape, derived.coupled_M, coupling.armature(), offset))
        g, friction, tau, bias = (coupling.forces(coupling.substitute(v)) for v in (g, friction, tau, bias))
        kinetic, potential = coupling.substitute([kinetic, potential])
    coordinates = chain.coordinates
    tau_in = tuple(sympy.Symbol(f"_tau{i}", real=True) for i in range(coordinates.n))
    rhs = [tape.let(t - b) for t, b in zip(tau_in, bias)]
    if coupling and reversed_pays(M):  # mimic joints: M keeps most of the tree's zeros, not its parents array
        solution = solve_sparse(tape, M, rhs)
    else:
        solution = solve_spd(tape, M, rhs, coordinates.parents)
    names, values = regressor.inertial_parameters(chain)
    kin = frames(chain, tape)
    Y = regressor.regressor(chain, tape, kin) if with_regressor else None
    if coupling and Y:
        Y = coupling.rows(coupling.substitute_rows(Y))
    base = base_parameters.find(chain, tape, Y, names) if with_regressor else None
    floating = floating_base(chain, tape)
    pose = floating and (floating.rotation, floating.position)
    forward = None
    if with_derivatives and "forward" in derivative_algorithms:
        forward = derivatives.inverse_dynamics_derivatives(coordinates, tape, tau, pose)
        forward = (*forward, *derivatives.forward_dynamics_derivatives(coordinates, tape, M, forward, solution))
    poses = kinematics.body_poses(chain, tape, kin, pose)
    tools = kinematics.tool_poses(chain, tape, poses)
    tool_pose = tuple(entry for tool in tools for entry in kinematics.flat(tool))
    link_poses = kinematics.link_poses(chain, tape, poses)
    J = kinematics.jacobians(chain, tape, poses, tools)
    if coupling:
        tool_pose, link_poses = (tuple(coupling.substitute(v)) for v in (tool_pose, link_poses))
        J = coupling.columns(coupling.substitute_rows(J))
    jacobian_dot_qd = kinematics.jacobian_dot_qd(coordinates, tape, J, poses[-1])
    reference = ()  # C's frames, where it is half the rate derivatives (after the rest, as without it)
    analytic = with_derivatives and "analytic" in derivative_algorithms
    by_rates = coriolis == "fewest" and method == "newton_euler" and rates_may_pay(chain)
    if by_rates:
        reference, rates = coriolis_by_rates(chain, tape, kin, 2 if analytic or chain.n <= SHORT_CHAIN else 0)
        rates = coupling.both(coupling.substitute_rows(rates)) if coupling else rates
        costs = [derivatives.tape_cost(tape, [entry for row in matrix for entry in row]) for matrix in (rates, C)]
        C = rates if costs[0] < (1 - CORIOLIS_MARGIN) * costs[1] else C
    sets = [forward] if forward else []
    if analytic:
        analytic = derivatives_by_frames(chain, tape, kin, floating, reference)
        analytic = (analytic[0], plus_diagonal(tape, analytic[1], [joint.viscous for joint in joints], offset))
        if coupling:  # in joint space: Gᵀ D G at q_joints = G q + offsets
            analytic = tuple(coupling.both(coupling.substitute_rows(D)) for D in analytic)
        kept = derivatives.likely_cheapest(tape, [s[:2] for s in sets] + [analytic])
        sets = [sets[k] if k < len(sets) else (*analytic, *derivatives.forward_dynamics_derivatives(
            coordinates, tape, M, analytic, solution)) for k in kept]
    sets += [None, None]
    return Dynamics(chain, coordinates, method, tape, tau_in, M, C, g, friction, tau, bias, tuple(solution),
                    kinetic, potential, Y, base, sets[0], names, values, tool_pose,
                    link_poses, J, jacobian_dot_qd, sets[1])


def plus_diagonal(tape: Tape, M: Rows, values: Sequence[sympy.Expr], offset: int) -> Rows:
    """``M`` with ``values[i]`` added to its diagonal entry ``offset + i`` (after a floating base's six)."""
    return tuple(tuple(tape.let(entry + values[i - offset]) if i == j and i >= offset else entry
                       for j, entry in enumerate(row)) for i, row in enumerate(M))


CORIOLIS_MARGIN = 0.05
"""How much fewer operations the tape must count for C as half the rate derivatives than for
Newton-Euler's Christoffel columns before a build takes it (on example and random arms the ratio
of the two counts after optimization is within 0.04 of the tape's)."""


RATES_FROM = 3
"""The fewest joints for which a build records C as half the rate derivatives to compare it with
the columns (on one and two joints the columns are a handful of operations)."""

SHORT_CHAIN = 5
"""Up to how many joints every build tries C in the two best-scored bodies' frames besides the
base's (``rnea_derivatives.reference_candidates``; a few hundredths of a second each there).
Beyond, only a build with the derivatives does (the Panda's C 2,518 → 2,248 operations): each
frame costs the Panda's dynamics stage about 0.15 s, which the cold build's 1.5 s for its
symbolic stages has no room for."""


def rates_may_pay(chain: Chain) -> bool:
    """Whether C as half the rate derivatives may take fewer operations than the columns: a tree of
    at least ``RATES_FROM`` joints on a fixed base."""
    return not chain.floating and chain.n >= RATES_FROM


def coriolis_by_rates(chain: Chain, tape: Tape, kin: Frames, bodies_tried: int) -> tuple[tuple[int, ...], Rows]:
    """C(q, q̇) of the joints of a tree on a fixed base as half the derivative in q̇ of its rigid
    bodies' τ: τ's rate terms C q̇ are quadratic in q̇, so that derivative is 2 C.  Carpentier and
    Mansard's algorithm with the bodies' inertia halved, each subtree of the base in the frame of
    the ``rnea_derivatives.reference_candidates`` (the base's and ``bodies_tried`` bodies') where
    the tape counts the fewest operations for its block: (those frames, C)."""
    half = bodies(chain, tape, sympy.S.Half)

    def rates(reference: tuple[int, ...]) -> tuple[Rows]:
        return rnea_derivatives.inverse_dynamics_derivatives(chain, tape, kin, half, positions=False,
                                                             reference=reference)[1:]

    reference, (C,) = cheapest_frames(chain, tape, rates, rnea_derivatives.reference_candidates(chain, bodies_tried))
    return reference, C


def derivatives_by_frames(chain: Chain, tape: Tape, kin: Frames, floating: Base | None,
                          reference: tuple[int, ...]) -> tuple[Rows, Rows]:
    """The rigid bodies' ∂τ/∂q and ∂τ/∂q̇ by Carpentier and Mansard's algorithm: on a floating base
    in the base's frame; on a fixed one each subtree of the base in C's frame (``reference``, its
    own where C is half the rate derivatives, else the base's) or, where that is the base's, in its
    best-scored body's (``rnea_derivatives.reference_candidates``) if the tape counts fewer
    operations for its block of the two there: the UR5's ∂τ 3,044 → 2,779; the Panda's and the
    Stanford arm's C, in a body's frame, leave nothing to gain."""
    rigid = bodies(chain, tape)

    def run(frames: tuple[int, ...]) -> tuple[Rows, Rows]:
        return rnea_derivatives.inverse_dynamics_derivatives(chain, tape, kin, rigid, floating, reference=frames)

    if chain.floating:
        return run(())
    base, best = rnea_derivatives.reference_candidates(chain, 1)
    reference = reference or base
    alternative = tuple(body if frame < 0 else frame for frame, body in zip(reference, best))
    return cheapest_frames(chain, tape, run, [reference, alternative])[1]


def cheapest_frames(chain: Chain, tape: Tape, run: Callable[[tuple[int, ...]], tuple[Rows, ...]],
                    candidates: list[tuple[int, ...]]) -> tuple[tuple[int, ...], tuple[Rows, ...]]:
    """``run(frames)`` (a tuple of matrices over the joints) for each of the ``candidates`` (frames,
    one per subtree of the base); for each subtree the frame whose block of the matrices the tape
    counts the fewest operations for (the earliest candidate's where it ties), and ``run`` there."""
    runs = {frames: run(frames) for frames in dict.fromkeys(candidates)}
    chosen = []
    for k, root in enumerate(chain.roots):  # the subtrees do not share a joint: each takes its own frame
        joints = chain.subtree(root)
        costs: dict[int, int] = {}
        for frames, matrices in runs.items():
            costs.setdefault(frames[k], derivatives.tape_cost(tape, [m[i][j] for m in matrices for i in joints
                                                                     for j in joints]))
        chosen.append(min(costs, key=costs.__getitem__))
    frames = tuple(chosen)
    if frames not in runs:
        runs[frames] = run(frames)
    return frames, runs[frames]
