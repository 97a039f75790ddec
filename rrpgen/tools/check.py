"""``rrpgen check``: the two derivations against each other, and the properties that must hold.

Both derivations run on the numeric spec; their outputs are evaluated on the tape (numpy) at random
states.  Where the expressions are small, the Lagrange-Euler and Newton-Euler mass matrices and
gravity vectors are also compared symbolically.  On a floating base only Newton-Euler is derived
(Lagrange-Euler has none): Ṁ is taken along the motion (the base's pose moved by its twist) and g
against ∂P along each of the base's six tangent directions.  Each line of the report is one
property with its worst deviation, relative to max(1, |reference|).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy

from ..derive.dynamics import Dynamics, derive
from ..derive.frames import floating_base
from ..derive.kinematics import configuration_rates
from ..frontends.robot import Robot

TOLERANCE = 1e-9
_SYMBOLIC_BUDGET = 400


@dataclass(frozen=True)
class Finding:
    """One checked property: what, the worst deviation seen, and whether it is within tolerance."""

    name: str
    deviation: float
    ok: bool
    how: str


def check(robot: Robot, states: int = 50, seed: int = 0) -> list[Finding]:
    """Derive ``robot`` both ways and check agreement and the structural properties."""
    chain = robot.numeric()
    fast = derive(chain, "newton_euler")
    paper = None if chain.floating else derive(chain, "lagrange")  # Lagrange-Euler has no floating base
    coordinates = fast.coordinates
    n = coordinates.n
    rng = np.random.default_rng(seed)
    inputs = {s: rng.uniform(-np.pi, np.pi, states) for s in coordinates.q}
    inputs |= {s: rng.uniform(-2, 2, states) for s in (*coordinates.qd, *coordinates.qdd, *fast.tau_in,
                                                         *(paper.tau_in if paper else ()))}
    base = floating_base(chain, fast.tape)
    pose = base and (base.rotation, base.position)
    where = f"{states} random states"

    def values(dynamics: Dynamics, exprs) -> np.ndarray:
        return np.stack(dynamics.tape.evaluate(list(exprs), inputs))

    def flat(matrix) -> list:
        return [e for row in matrix for e in row]

    M, C, g = values(fast, flat(fast.M)), values(fast, flat(fast.C)), values(fast, fast.g)
    findings = []
    if paper is not None:
        findings += _lagrange_findings(fast, paper, values, where)

    matrices = M.T.reshape(states, n, n)
    asymmetry = float(np.max(np.abs(matrices - matrices.transpose(0, 2, 1))))
    smallest = float(np.min(np.linalg.eigvalsh(matrices)))
    findings.append(Finding("M symmetric", asymmetry, asymmetry == 0.0, where))
    findings.append(Finding("M positive definite (smallest eigenvalue)", smallest, smallest > 0, where))

    qd = np.stack([inputs[s] for s in coordinates.qd])
    rate = values(fast, fast.tape.derivative(flat(fast.M), configuration_rates(coordinates, fast.tape, coordinates.qd, pose)))
    skew = (rate - 2 * C).T.reshape(states, n, n)
    findings.append(_compare("dM/dt - 2C skew-symmetric", skew + skew.transpose(0, 2, 1), 0 * skew, where + ", dM/dt exact"))

    coriolis = np.einsum("ijs,js->is", C.reshape(n, n, states), qd)
    friction = values(fast, fast.friction)
    bias = values(fast, fast.bias) - g - friction
    findings.append(_compare("C qd = Newton-Euler bias", coriolis, bias, where))
    if any(j.viscous != 0 or j.coulomb != 0 or j.armature != 0 for j in chain.joints):
        offset = " + Fco sign(qd)^2" if any(j.coulomb_offset != 0 for j in chain.joints) else ""
        findings.append(_compare("tau - (M qdd + C qd + g) = Ia qdd + Fv qd + Fc sign(qd)" + offset,
                                 _joint_terms(fast, inputs, M, coriolis, g),
                                 _friction_and_armature(chain, inputs), where))
    units = np.eye(n, dtype=int).tolist()
    gradient = values(fast, [fast.tape.derivative([fast.potential], configuration_rates(coordinates, fast.tape, unit, pose))[0]
                             for unit in units])
    findings.append(_compare("g = dP/dq", g, gradient, where + ", dP/dq exact" + " (the base's along its twists)" * bool(base)))
    findings.append(_compare("forward dynamics inverts inverse dynamics",
                             _forward_of_inverse(fast, inputs), np.stack([inputs[s] for s in coordinates.qdd]), where))
    return findings


def _lagrange_findings(fast: Dynamics, paper: Dynamics, values, where: str) -> list[Finding]:
    """Newton-Euler against Lagrange-Euler: M and g symbolically where they are small enough, M, C,
    g and τ at the states."""

    def flat(matrix) -> list:
        return [e for row in matrix for e in row]

    findings = []
    symbolic = _symbolic_difference(fast, paper)
    if symbolic is not None:
        findings.append(Finding("M, g: Lagrange-Euler = Newton-Euler", symbolic, symbolic <= 1e-12,
                                "symbolic, expanded and reduced by sin² + cos² = 1"))
    for label, left, right in [
        ("M: Lagrange-Euler = Newton-Euler", fast.M, paper.M),
        ("C: Lagrange-Euler = Newton-Euler", fast.C, paper.C),
    ]:
        findings.append(_compare(label, values(fast, flat(left)), values(paper, flat(right)), where))
    findings.append(_compare("g: Lagrange-Euler = Newton-Euler", values(fast, fast.g), values(paper, paper.g), where))
    findings.append(_compare("tau: Lagrange-Euler = Newton-Euler", values(fast, fast.tau), values(paper, paper.tau), where))
    return findings


def _joint_terms(dynamics: Dynamics, inputs: dict, M: np.ndarray, coriolis: np.ndarray, g: np.ndarray) -> np.ndarray:
    """τ minus the rigid-body terms M q̈ + C q̇ + g, with M's armature taken out again."""
    chain, n = dynamics.chain, dynamics.coordinates.n
    qdd = np.stack([inputs[s] for s in dynamics.coordinates.qdd])
    G = np.array(chain.coupling, dtype=float)
    armature = np.zeros((n, n))
    armature[n - G.shape[1]:, n - G.shape[1]:] = G.T @ np.diag([float(j.armature) for j in chain.joints]) @ G  # the joints'
    rigid = M.reshape(n, n, -1) - armature[:, :, None]
    tau = np.stack(dynamics.tape.evaluate(list(dynamics.tau), inputs))
    return tau - np.einsum("ijs,js->is", rigid, qdd) - coriolis - g


def _friction_and_armature(chain, inputs: dict) -> np.ndarray:
    """Gᵀ(Ia q̈ + Fv q̇ + Fc sign(q̇) + Fco sign(q̇)²) from the joints' coefficients at the joints'
    rates and accelerations G q̇, G q̈, with numpy."""
    G = np.array(chain.coupling, dtype=float)
    coordinates = chain.coordinates
    base = coordinates.n - G.shape[1]  # a floating base's six entries first: no friction, no armature
    rates, accelerations = (G @ np.stack([inputs[s] for s in symbols[base:]]) for symbols in (coordinates.qd, coordinates.qdd))
    joints = G.T @ np.stack([float(j.armature) * a + float(j.viscous) * v + float(j.coulomb) * np.sign(v)
                             + float(j.coulomb_offset) * np.sign(v) ** 2 for j, v, a in zip(chain.joints, rates, accelerations)])
    return np.concatenate([np.zeros((base, joints.shape[1])), joints])


def _compare(name: str, value: np.ndarray, reference: np.ndarray, how: str) -> Finding:
    scale = np.maximum(1.0, np.max(np.abs(reference), axis=0))
    deviation = float(np.max(np.abs(value - reference) / scale))
    return Finding(name, deviation, deviation <= TOLERANCE, how)


def _forward_of_inverse(dynamics: Dynamics, inputs: dict) -> np.ndarray:
    tau = dynamics.tape.evaluate(list(dynamics.tau), inputs)
    replaced = dict(inputs) | dict(zip(dynamics.tau_in, tau))
    return np.stack(dynamics.tape.evaluate(list(dynamics.qdd), replaced))


def _symbolic_difference(fast: Dynamics, paper: Dynamics) -> float | None:
    """The largest coefficient left in (Newton-Euler - Lagrange-Euler) for M and g, once expanded and
    reduced modulo sin² + cos² = 1; None when the expressions are too big to compare this way (or
    a mimic joint's angle is a multiple of its driver's)."""
    chain = fast.chain
    if chain.coupled:
        return None
    sines = [sympy.Symbol(f"_s{i}") for i in range(chain.n)]
    cosines = [sympy.Symbol(f"_c{i}") for i in range(chain.n)]
    trig = {f(q): v for q, s, c in zip(chain.q, sines, cosines) for f, v in ((sympy.sin, s), (sympy.cos, c))}
    identities = [s**2 + c**2 - 1 for s, c in zip(sines, cosines)]
    generators = [*sines, *cosines, *chain.q]
    pairs = [(a, b) for ra, rb in zip(fast.M, paper.M) for a, b in zip(ra, rb)] + list(zip(fast.g, paper.g))
    largest = 0.0
    for a, b in pairs:
        left, right = fast.tape.inline(a), paper.tape.inline(b)
        if sympy.count_ops(left) + sympy.count_ops(right) > _SYMBOLIC_BUDGET:
            return None
        difference = sympy.expand(sympy.expand_trig(left - right)).xreplace(trig)
        if difference == 0:
            continue
        remainder = sympy.reduced(difference, identities, *generators)[1]
        coefficients = sympy.Poly(remainder, *generators).coeffs() if remainder != 0 else []
        largest = max([largest, *(abs(float(c)) for c in coefficients)])
    return largest


def report(robot: Robot, findings: list[Finding]) -> str:
    """The findings as a table, one line per property."""
    width = max(len(f.name) for f in findings)
    mimic = robot.chain.n - robot.n
    coupled = f" and {mimic} mimic joint{'s' * (mimic > 1)}" if mimic else ""
    coupled += f" on a floating base ({robot.chain.floating.name!r})" if robot.chain.floating else ""
    lines = [f"{robot.name}: {robot.n} joints{coupled}, {robot.chain.source}; tolerance {TOLERANCE:g} relative",
             f"  {'property':<{width}}  {'worst deviation':>15}  result  how"]
    for f in findings:
        lines.append(f"  {f.name:<{width}}  {f.deviation:>15.3e}  {'ok' if f.ok else 'FAILED':<6}  {f.how}")
    failed = sum(not f.ok for f in findings)
    lines.append(f"{len(findings) - failed} passed, {failed} failed")
    return "\n".join(lines)
