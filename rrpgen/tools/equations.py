"""The equations ``rrpgen show`` writes: a robot's link transforms ⁱ⁻¹Tᵢ and M(q), C(q, q̇), g(q)
(and τ) derived by Lagrange-Euler, symbolic for a DH spec (its own parameter names stay sympy
symbols), tidied for a reader; and its base parameters.  Each output entry is expanded and tidied (sin² + cos²
reduced, terms grouped by their trig and joint-rate factors, coefficients factored) when its
written-out size is within a budget; a quantity that is too large, or that the time budget runs
out on, is written with common-subexpression temporaries instead (the derivation tape's shared
terms plus one ``sympy.cse`` pass), so that the command stays fast for 6-7 joint arms.
"""

from __future__ import annotations

import re
import time
from collections import Counter, defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import sympy
from sympy import ImmutableMatrix as Matrix

from ..arithmetic import count_ops
from ..derive.dynamics import Dynamics, derive
from ..derive.tape import Tape
from ..frontends.dh import chain_from_dh, dh_transform
from ..frontends.robot import Robot
from ..frontends.spec import RobotSpec
from ..kernels.catalogue import result_shape
from ..kernels.optimize import program
from ..model import Chain, Coordinates, homogeneous

Expr = sympy.Expr
Temps = tuple[tuple[sympy.Symbol, Expr], ...]

SIZE_BUDGET = 3000  # operations of one output entry written out in full, beyond which it is not expanded
CSE_BUDGET = 5000  # operations of a fallback program beyond which the tape's own sharing is used as is
TIME_BUDGET = 4.0  # seconds of simplification per model, after which the rest falls back to temporaries
@dataclass(frozen=True)
class Quantity:
    """One displayed output: ``key`` (M, C, g or tau) and its matrix (column for vectors).

    ``simplified`` says whether the entries are written out in full; if not they use the model's
    ``temps``.
    """

    key: str
    value: Matrix
    simplified: bool

    @property
    def symmetric(self) -> bool:
        return self.key == "M"


@dataclass(frozen=True)
class Model:
    """What ``show`` prints: the robot (its DH ``spec`` where it has one, symbolic or numeric as
    shown), the ``chain`` derived, its link transforms, the quantities and shared temporaries."""

    robot: Robot
    spec: RobotSpec | None
    chain: Chain
    q: tuple[sympy.Symbol, ...]
    qd: tuple[sympy.Symbol, ...]
    qdd: tuple[sympy.Symbol, ...]
    transforms: tuple[Matrix, ...]
    quantities: tuple[Quantity, ...]
    temps: Temps

    def __getitem__(self, key: str) -> Matrix:
        """The matrix of quantity ``key`` (M, C, g or tau)."""
        for quantity in self.quantities:
            if quantity.key == key:
                return quantity.value
        raise KeyError(key)


def base_parameters(robot: Robot) -> str:
    """The base parameters of ``robot`` as text: β_k = π_i + Σ c_kj π_j in the regressor's names, with
    β_k's value for the spec's parameters, and the standard parameters that no β contains."""
    from ..derive.base_parameters import TOLERANCE, find
    from ..derive.frames import frames
    from ..derive.regressor import inertial_parameters, regressor

    chain = robot.chain.numeric()
    tape = Tape()
    names, values = inertial_parameters(chain)
    base = find(chain, tape, regressor(chain, tape, frames(chain, tape)), names)
    pi = [float(v) for v in values]
    lines = [f"{chain.name}: {len(base.names)} base parameters of {len(names)} (β = π_b + K π_d: the columns of the "
             f"regressor that are combinations of earlier ones, to {TOLERANCE:g} of their norm, regrouped)"]
    width = max(len(name) for name in base.names)
    for name, row in zip(base.names, base.map):
        terms = " ".join(_term(coefficient, names[k], first=not i)
                         for i, (k, coefficient) in enumerate((k, c) for k, c in enumerate(row) if c != 0))
        value = sum(c * v for c, v in zip(row, pi))
        lines.append(f"  {name:<{width}} = {terms} = {value:.6g}")
    lost = [names[k] for k in range(len(names)) if not any(row[k] for row in base.map)]
    if lost:
        lines.append(f"  not identifiable (no effect on τ): {', '.join(lost)}")
    return "\n".join(lines) + "\n"


def _term(coefficient: float, name: str, first: bool) -> str:
    """``+ c name`` (or ``name``, ``- name``) of one β's sum."""
    sign = "-" if coefficient < 0 else "+"
    size = abs(coefficient)
    text = name if size == 1 else f"{size:.12g} {name}"
    if first:
        return text if sign == "+" else f"-{text}"
    return f"{sign} {text}"


def model(robot: Robot | RobotSpec, tau: bool = False, method: str = "lagrange", numeric: bool = False,
          size_budget: int = SIZE_BUDGET, time_budget: float = TIME_BUDGET) -> Model:
    """Derive the transforms, M, C, g (and τ if ``tau``) of ``robot``, tidied within the budgets;
    ``numeric`` substitutes the parameters' values."""
    robot = Robot(chain_from_dh(robot), robot) if isinstance(robot, RobotSpec) else robot
    spec = robot.spec.numeric() if numeric and robot.spec else robot.spec
    chain = chain_from_dh(spec) if spec else robot.chain.numeric()
    dynamics = derive(chain, "newton_euler" if chain.floating else method)  # Lagrange-Euler has no floating base
    if spec:
        transforms = tuple(Matrix(dh_transform(link, spec.convention, q)).applyfunc(sympy.simplify)
                           for link, q in zip(spec.links, chain.q))
    else:
        mimic = chain.mimic_values()
        transforms = tuple(homogeneous(*chain.motion(i)).xreplace(mimic).applyfunc(sympy.simplify) for i in range(chain.n))
    masses = frozenset().union(*(sympy.sympify(joint.mass).free_symbols for joint in chain.joints))
    coordinates = dynamics.coordinates
    rates = frozenset(coordinates.qd + coordinates.qdd)
    deadline = time.perf_counter() + time_budget
    keys = ("M", "C", "g", "tau") if tau else ("M", "C", "g")
    simplified: dict[str, list[Expr]] = {}
    pending: dict[str, list[Expr]] = {}
    for key in keys:
        entries = _entries(dynamics, key)
        if key == "C" and "M" in simplified and not chain.floating:  # a floating base's C is not M's Christoffel
            done = _tidy_each(_christoffel(simplified["M"], coordinates), masses, rates, deadline)
        elif key == "tau" and simplified.keys() >= {"M", "C", "g"}:
            done = _tidy_each(_inverse_dynamics(simplified, dynamics), masses, rates, deadline)
        else:
            done = _tidy_all(dynamics.tape, entries, masses, rates, size_budget, deadline)
        if done is None:
            pending[key] = entries
        else:
            simplified[key] = done
    names = set(chain.joint_names) | {symbol.name for symbol, _ in chain.parameters}
    prefix = next(p for p in ("x", "t", "u", "w", "_x") if not any(re.fullmatch(p + r"\d+", n) for n in names))
    temps, reduced = _temporaries(dynamics.tape, [e for entries in pending.values() for e in entries], prefix)
    quantities = []
    for key in keys:
        if key in simplified:
            quantities.append(Quantity(key, _shape(key, simplified[key], coordinates.n), True))
        else:
            size = len(pending[key])
            quantities.append(Quantity(key, _shape(key, reduced[:size], coordinates.n), False))
            reduced = reduced[size:]
    return Model(robot, spec, chain, coordinates.q, coordinates.qd, coordinates.qdd, transforms, tuple(quantities), temps)


def _entries(dynamics: Dynamics, key: str) -> list[Expr]:
    value = getattr(dynamics, key)
    if key in ("M", "C"):
        return [sympy.sympify(e) for row in value for e in row]
    return [sympy.sympify(e) for e in value]


def _shape(key: str, entries: Sequence[Expr], n: int) -> Matrix:
    """The entries of quantity ``key`` as a matrix: M and C are matrices, g and τ columns."""
    rows, *columns = result_shape("matrix" if key in ("M", "C") else "vector", n, 0, 0)
    return Matrix(rows, columns[0] if columns else 1, list(entries))


# -- simplification ------------------------------------------------------------------------------


def _tidy_all(tape: Tape, entries: list[Expr], masses: frozenset, rates: frozenset,
              size_budget: int, deadline: float) -> list[Expr] | None:
    """Every tape entry written out and tidied, or None if one is over budget or time runs out."""
    if any(size > size_budget for size in tape.unshared_ops(entries)):
        return None
    return _tidy_each([tape.inline(entry) for entry in entries], masses, rates, deadline)


def _tidy_each(exprs: list[Expr], masses: frozenset, rates: frozenset, deadline: float) -> list[Expr] | None:
    """Each expression tidied (equal ones once), or None if time runs out."""
    result: dict[Expr, Expr] = {}
    for expr in exprs:
        if expr not in result:
            if time.perf_counter() > deadline:
                return None
            result[expr] = tidy(expr, masses, rates)
    return [result[expr] for expr in exprs]


def _christoffel(M: list[Expr], coordinates: Coordinates) -> list[Expr]:
    """C (row-major) from the entries of M: C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j - ∂M_jk/∂q_i) q̇_k."""
    n, q, qd = coordinates.n, coordinates.q, coordinates.qd
    slope = [[[sympy.diff(M[i * n + j], q[k]) for k in range(n)] for j in range(n)] for i in range(n)]
    return [
        sum(((slope[i][j][k] + slope[i][k][j] - slope[j][k][i]) * qd[k] for k in range(n)), sympy.S.Zero) / 2
        for i in range(n) for j in range(n)
    ]


def _inverse_dynamics(simplified: dict[str, list[Expr]], dynamics: Dynamics) -> list[Expr]:
    """τ = M q̈ + C q̇ + g + the friction, from the entries of M, C and g."""
    coordinates, M, C, g = dynamics.coordinates, simplified["M"], simplified["C"], simplified["g"]
    n, qd, qdd = coordinates.n, coordinates.qd, coordinates.qdd
    friction = [dynamics.tape.inline(f) for f in dynamics.friction]
    return [sum((M[i * n + j] * qdd[j] + C[i * n + j] * qd[j] for j in range(n)), g[i] + friction[i]) for i in range(n)]


def tidy(expr: Expr, masses: Iterable[sympy.Symbol] = (), rates: Iterable[sympy.Symbol] = ()) -> Expr:
    """``expr`` expanded, then regrouped for reading.

    Terms with the same parameter factor have their trig parts reduced by sin² + cos² = 1 where
    that shortens them; then terms are grouped by their joint-rate monomial (from ``rates``) and
    within that by their trig monomial, and each group's coefficient is factored or collected over
    the ``masses`` (whichever is shortest).
    """
    rates = frozenset(rates)
    masses = sorted(masses, key=sympy.default_sort_key)
    by_rest: dict[Expr, list[Expr]] = defaultdict(list)
    for term in sympy.Add.make_args(sympy.expand(expr)):
        number, trig, rest = _split(term, _is_trig)
        by_rest[rest].append(number * trig)
    by_monomial: dict[tuple[Expr, Expr], list[Expr]] = defaultdict(list)
    for rest, trigs in by_rest.items():
        for term in sympy.Add.make_args(_pythagoras(sympy.Add(*trigs))):
            number, rate, others = _split(term * rest, lambda f: bool(f.free_symbols) and f.free_symbols <= rates)
            _, trig, parameters = _split(others, _is_trig)
            by_monomial[rate, trig].append(number * parameters)
    by_rate: dict[Expr, list[Expr]] = defaultdict(list)
    for (rate, trig), coefficients in by_monomial.items():
        by_rate[rate].append(trig * _compact(sympy.Add(*coefficients), masses))
    grouped = sympy.Add(*(rate * sympy.Add(*terms) for rate, terms in by_rate.items()))
    return min((grouped, sympy.factor_terms(grouped)), key=count_ops)


def _split(term: Expr, select: Callable[[Expr], bool]) -> tuple[Expr, Expr, Expr]:
    """A product as (numeric coefficient, product of the selected factors, product of the rest)."""
    number, rest = term.as_coeff_Mul()
    chosen, others = [], []
    for factor in sympy.Mul.make_args(rest):
        (chosen if select(factor) else others).append(factor)
    return number, sympy.Mul(*chosen), sympy.Mul(*others)


def _is_trig(factor: Expr) -> bool:
    base = factor.base if factor.is_Pow else factor
    return isinstance(base, (sympy.sin, sympy.cos))


def _pythagoras(poly: Expr) -> Expr:
    """A polynomial in sines and cosines, shortened by sin(u)² + cos(u)² = 1 where that helps."""
    best = sympy.expand(poly)
    for s in sorted(best.atoms(sympy.sin), key=sympy.default_sort_key):
        c = sympy.cos(s.args[0])
        if not best.has(c):
            continue
        candidates = [best] + [sympy.expand(_reduce_square(best, x, 1 - y**2)) for x, y in ((c, s), (s, c))]
        best = min(candidates, key=lambda e: (len(sympy.Add.make_args(e)), count_ops(e)))
    return best


def _reduce_square(expr: Expr, x: Expr, square: Expr) -> Expr:
    """``expr`` with each x**k (k ≥ 2) written as x**(k mod 2) · square**(k div 2)."""
    return expr.replace(
        lambda e: e.is_Pow and e.base == x and e.exp.is_Integer and e.exp >= 2,
        lambda e: x ** (e.exp % 2) * square ** (e.exp // 2),
    )


def _compact(coefficient: Expr, masses: Sequence[sympy.Symbol]) -> Expr:
    """The shortest of ``coefficient``, its factorisation and its collection over ``masses``."""
    candidates = [sympy.factor(coefficient), coefficient]
    if masses:
        collected = sympy.collect(coefficient, masses, evaluate=False)
        candidates.append(sympy.Add(*(k * sympy.factor(v) for k, v in collected.items())))
    return min(candidates, key=lambda e: (count_ops(e), len(sympy.Add.make_args(e))))


# -- temporaries ---------------------------------------------------------------------------------


def _temporaries(tape: Tape, outputs: list[Expr], prefix: str = "x") -> tuple[Temps, list[Expr]]:
    """``outputs`` as a straight-line program: (temps x1, x2, ... in evaluation order, outputs).

    Temps are named ``prefix`` and a number.  The tape's statements for ``outputs`` (already shared
    by hash-consing) get one ``sympy.cse`` pass when they are within ``CSE_BUDGET``; then temps
    used only once, and cheap ones, are written in place, so every temp that remains is shared.
    """
    if not outputs:
        return (), []
    shared = sum(count_ops(tape.definitions[s]) for s in tape.dependencies(outputs)) <= CSE_BUDGET
    ordered, outputs = program(tape, outputs, shared)
    definitions = dict(ordered)
    uses = Counter(s for e in [*definitions.values(), *outputs] for s in _temp_occurrences(e, definitions))
    values: dict[sympy.Symbol, Expr] = {}
    temps: list[tuple[sympy.Symbol, Expr]] = []
    for symbol, definition in ordered:
        expr = definition.xreplace(values)
        if uses[symbol] <= 1 or _cheap(expr):
            values[symbol] = expr
        else:
            values[symbol] = sympy.Symbol(f"{prefix}{len(temps) + 1}")
            temps.append((values[symbol], expr))
    return tuple(temps), [sympy.sympify(e).xreplace(values) for e in outputs]


def _cheap(expr: Expr) -> bool:
    """Whether ``expr`` reads as easily as a temp's name: at most one operation, or sin/cos of an atom."""
    if isinstance(expr, (sympy.sin, sympy.cos)):
        return expr.args[0].is_Atom
    return count_ops(expr) <= 1


def _temp_occurrences(expr: Expr, definitions: dict) -> Iterable[sympy.Symbol]:
    """Each temp in ``expr``, once per occurrence."""
    return (node for node in sympy.preorder_traversal(expr) if node in definitions)
