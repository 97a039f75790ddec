"""``rrpgen show``: a robot's model written out for a reader.

Takes a ``Robot`` (symbolic for a DH spec: the spec's own parameter names stay sympy symbols) and
gives its DH table (or, for a URDF, each joint's placement and axis), inertial data, link
transforms ⁱ⁻¹Tᵢ and M(q), C(q, q̇), g(q) (and τ) derived by Lagrange-Euler, as text, LaTeX or
Markdown.  Each output entry is expanded and tidied (sin² + cos²
reduced, terms grouped by their trig and joint-rate factors, coefficients factored) when its
written-out size is within a budget; a quantity that is too large, or that the time budget runs
out on, is written with common-subexpression temporaries instead (the derivation tape's shared
terms plus one ``sympy.cse`` pass), so that the command stays fast for 6-7 joint arms.
"""

from __future__ import annotations

import graphlib
import re
import time
from collections import Counter, defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import sympy
from sympy import ImmutableMatrix as Matrix

from .dh import chain_from_dh, dh_transform
from .dynamics import Dynamics, derive
from .model import Chain, homogeneous
from .robot import Robot, load_robot
from .spec import INERTIA_KEYS, RobotSpec, SpecError
from .tape import Tape, count_ops

Expr = sympy.Expr
Temps = tuple[tuple[sympy.Symbol, Expr], ...]

FORMATS = ("text", "latex", "markdown")
SIZE_BUDGET = 3000  # operations of one output entry written out in full, beyond which it is not expanded
CSE_BUDGET = 5000  # operations of a fallback program beyond which the tape's own sharing is used as is
TIME_BUDGET = 4.0  # seconds of simplification per model, after which the rest falls back to temporaries
_LINE = 160  # characters of LaTeX per line of a long equation
_BLOCK = 40  # equations per LaTeX environment

_TITLES = {
    "M": "Mass matrix M(q)",
    "C": "Coriolis matrix C(q, q̇) (Christoffel symbols of M)",
    "g": "Gravity vector g(q)",
    "tau": "Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (+ Fv q̇ + Fc sign(q̇))",
}
_LATEX_TITLES = {
    "M": r"Mass matrix $M(q)$",
    "C": r"Coriolis matrix $C(q, \dot q)$ (Christoffel symbols of $M$)",
    "g": r"Gravity vector $g(q)$",
    "tau": r"Inverse dynamics $\tau = M(q)\,\ddot q + C(q, \dot q)\,\dot q + g(q)$",
}
_CONVENTIONS = {
    "modified": ("Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)", r"R_x(\alpha_{i-1})\,T_x(a_{i-1})\,R_z(\theta_i)\,T_z(d_i)"),
    "standard": ("Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)", r"R_z(\theta_i)\,T_z(d_i)\,T_x(a_i)\,R_x(\alpha_i)"),
    None: ("T(p_i) R_i, then a rotation by q_i about the axis (revolute) or a translation by q_i along it (prismatic)",
           r"T(p_i)\,R_i\,\mathrm{Rot}(\mathrm{axis}_i, q_i)\ \text{or}\ T(p_i)\,R_i\,T(q_i\,\mathrm{axis}_i)"),
}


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


def show(robot: Robot | str | Path, format: str = "text", numeric: bool = False, tau: bool = False,
         fragment: bool = False, method: str = "lagrange") -> tuple[Model, str]:
    """Give the model of ``robot`` (or of the file at that path) and the model rendered in ``format``."""
    if format not in FORMATS:
        raise SpecError(f"unknown format {format!r}; expected one of {', '.join(FORMATS)}")
    robot = robot if isinstance(robot, Robot) else load_robot(robot)
    result = model(robot, tau=tau, method=method, numeric=numeric)
    return result, render(result, format, fragment)


def base_parameters(robot: Robot) -> str:
    """The base parameters of ``robot`` as text: β_k = π_i + Σ c_kj π_j in the regressor's names, with
    β_k's value for the spec's parameters, and the standard parameters that no β contains."""
    from .base_parameters import TOLERANCE, find
    from .newton_euler import frames
    from .regressor import inertial_parameters, regressor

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
    dynamics = derive(chain, method)
    if spec:
        transforms = tuple(Matrix(dh_transform(link, spec.convention, q)).applyfunc(sympy.simplify)
                           for link, q in zip(spec.links, chain.q))
    else:
        transforms = tuple(homogeneous(*chain.motion(i)).applyfunc(sympy.simplify) for i in range(chain.n))
    masses = frozenset().union(*(sympy.sympify(joint.mass).free_symbols for joint in chain.joints))
    rates = frozenset(chain.qd + chain.qdd)
    deadline = time.perf_counter() + time_budget
    keys = ("M", "C", "g", "tau") if tau else ("M", "C", "g")
    simplified: dict[str, list[Expr]] = {}
    pending: dict[str, list[Expr]] = {}
    for key in keys:
        entries = _entries(dynamics, key)
        if key == "C" and "M" in simplified:
            done = _tidy_each(_christoffel(simplified["M"], chain), masses, rates, deadline)
        elif key == "tau" and simplified.keys() >= {"M", "C", "g"}:
            done = _tidy_each(_inverse_dynamics(simplified, chain), masses, rates, deadline)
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
            quantities.append(Quantity(key, _shape(key, simplified[key], chain.n), True))
        else:
            size = len(pending[key])
            quantities.append(Quantity(key, _shape(key, reduced[:size], chain.n), False))
            reduced = reduced[size:]
    return Model(robot, spec, chain, chain.q, chain.qd, chain.qdd, transforms, tuple(quantities), temps)


def _entries(dynamics: Dynamics, key: str) -> list[Expr]:
    value = getattr(dynamics, key)
    if key in ("M", "C"):
        return [sympy.sympify(e) for row in value for e in row]
    return [sympy.sympify(e) for e in value]


def _shape(key: str, entries: Sequence[Expr], n: int) -> Matrix:
    return Matrix(n, n, list(entries)) if key in ("M", "C") else Matrix(n, 1, list(entries))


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


def _christoffel(M: list[Expr], chain: Chain) -> list[Expr]:
    """C (row-major) from the entries of M: C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j - ∂M_jk/∂q_i) q̇_k."""
    n, q, qd = chain.n, chain.q, chain.qd
    slope = [[[sympy.diff(M[i * n + j], q[k]) for k in range(n)] for j in range(n)] for i in range(n)]
    return [
        sum(((slope[i][j][k] + slope[i][k][j] - slope[j][k][i]) * qd[k] for k in range(n)), sympy.S.Zero) / 2
        for i in range(n) for j in range(n)
    ]


def _inverse_dynamics(simplified: dict[str, list[Expr]], chain: Chain) -> list[Expr]:
    """τ = M q̈ + C q̇ + g from the entries of M, C and g."""
    n, M, C, g = chain.n, simplified["M"], simplified["C"], simplified["g"]
    friction = [j.viscous * rate + j.coulomb * sympy.sign(rate) for j, rate in zip(chain.joints, chain.qd)]
    return [
        sum((M[i * n + j] * chain.qdd[j] + C[i * n + j] * chain.qd[j] for j in range(n)), g[i] + friction[i])
        for i in range(n)
    ]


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
    symbols = tape.dependencies(outputs)
    definitions = {s: tape.definitions[s] for s in symbols}
    if sum(count_ops(e) for e in definitions.values()) <= CSE_BUDGET:
        generator = sympy.numbered_symbols("_s", real=True)
        replacements, reduced = sympy.cse([*definitions.values(), *outputs], symbols=generator, order="none")
        definitions = dict(replacements) | dict(zip(symbols, reduced[: len(symbols)]))
        outputs = reduced[len(symbols):]
    order = graphlib.TopologicalSorter(
        {s: sorted(e.free_symbols & definitions.keys(), key=str) for s, e in definitions.items()}
    ).static_order()
    uses = Counter(s for e in [*definitions.values(), *outputs] for s in _temp_occurrences(e, definitions))
    values: dict[sympy.Symbol, Expr] = {}
    temps: list[tuple[sympy.Symbol, Expr]] = []
    for symbol in order:
        expr = definitions[symbol].xreplace(values)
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


# -- rendering -----------------------------------------------------------------------------------


def render(model: Model, format: str = "text", fragment: bool = False) -> str:
    """``model`` as ``format`` text (text, latex or markdown); ``fragment``: LaTeX equations only."""
    if format == "text":
        return _Text(model).document()
    if format == "latex":
        writer = _Latex(model)
        return writer.fragment() if fragment else writer.document()
    if format == "markdown":
        return _Markdown(model).document()
    raise SpecError(f"unknown format {format!r}; expected one of {', '.join(FORMATS)}")


def _index(i: int, j: int | None, n: int) -> str:
    """1-based subscript of an entry: 12 for row 1 column 2 (with a comma once n > 9)."""
    if j is None:
        return str(i + 1)
    return f"{i + 1}{j + 1}" if n <= 9 else f"{i + 1},{j + 1}"


def _cells(model: Model, quantity: Quantity) -> list[tuple[str, Expr]]:
    """(subscript, expression) for each entry shown: the upper triangle of a symmetric matrix."""
    value, n = quantity.value, model.chain.n
    if value.cols == 1:
        return [(_index(i, None, n), value[i, 0]) for i in range(n)]
    return [(_index(i, j, n), value[i, j]) for i in range(n) for j in range(n) if j >= i or not quantity.symmetric]


def _joint_rows(model: Model) -> tuple[str, list[str], list[tuple]]:
    """The table of joints: its title, column names and, per joint, (name, type, values...): the DH
    table in convention order, or for a URDF each joint's placement and axis."""
    spec = model.spec
    if spec is None:
        rows = [(j.name, j.kind, j.translation, j.rotation, j.axis) for j in model.chain.joints]
        return "Joint placements and axes", ["p_i", "R_i", "axis_i"], rows
    rows = []
    for link, q in zip(spec.links, model.q):
        theta = link.theta + q if link.joint == "revolute" else link.theta
        d = link.d + q if link.joint == "prismatic" else link.d
        values = {"a": link.a, "alpha": link.alpha, "d": d, "theta": theta}
        order = ("alpha", "a", "d", "theta") if spec.convention == "modified" else ("theta", "d", "a", "alpha")
        rows.append((link.name, link.joint, *(sympy.sympify(values[k]) for k in order)))
    if spec.convention == "modified":
        return "DH table", ["α_{i-1}", "a_{i-1}", "d_i", "θ_i"], rows
    return "DH table", ["θ_i", "d_i", "a_i", "α_i"], rows


def _plain(value):
    """A column vector as a flat list and a matrix as a list of rows, for text; others as they are."""
    if isinstance(value, Matrix):
        return list(value) if value.cols == 1 else value.tolist()
    return value


def _inertials(model: Model) -> list[tuple[Expr, tuple, tuple]]:
    """Per link (mass, centre of mass, (xx, yy, zz, xy, xz, yz) about it): as the DH spec writes
    them (link frame i), or as the URDF's bodies were merged (body frame i)."""
    if model.spec is not None:
        return [(link.mass, tuple(link.com), tuple(link.inertia)) for link in model.spec.links]
    return [(j.mass, tuple(j.com), tuple(j.inertia[a, b] for a, b in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))))
            for j in model.chain.joints]


_JOINT_TERMS = ("armature I_a", "viscous F_v", "Coulomb F_c")


def _joint_terms(model: Model) -> list[tuple[Expr, Expr, Expr]]:
    """Per joint (armature, viscous, Coulomb friction), or nothing when every one is zero."""
    source = model.spec.links if model.spec is not None else model.chain.joints
    rows = [(j.armature, j.viscous, j.coulomb) for j in source]
    return rows if any(v != 0 for row in rows for v in row) else []


def _frame_rule(model: Model, latex: bool) -> str:
    return _CONVENTIONS[model.spec.convention if model.spec else None][latex]


class _Writer:
    """What the three formats share: the order of sections and the words around them."""

    def __init__(self, model: Model):
        self.model = model

    def summary(self) -> str:
        chain = self.model.chain
        joints = ", ".join(f"{joint.name} ({joint.kind})" for joint in chain.joints)
        return f"{chain.name}: {chain.n} joint{'s' * (chain.n != 1)}, {joints}; {chain.source}"

    def notes(self, quantity: Quantity) -> str:
        parts = []
        if quantity.symmetric:
            parts.append("symmetric: the upper triangle is shown")
        if not quantity.simplified:
            parts.append("too large to write out: in terms of the common subexpressions")
        return "; ".join(parts)

    @staticmethod
    def inertia_pairs(inertia: tuple) -> list[tuple[str, Expr]]:
        return [(key, value) for key, value in zip(INERTIA_KEYS, inertia) if value != 0]


class _Text(_Writer):
    def expr(self, value) -> str:
        return sympy.sstr(value, full_prec=False)

    def document(self) -> str:
        model, chain = self.model, self.model.chain
        out = [self.summary(), f"  frame i from frame i-1: {_frame_rule(model, False)}",
               f"  gravity: {self.expr(list(chain.gravity))}"]
        out += [f"  {note}" for note in model.robot.notes]
        if chain.parameters:
            out.append("  parameters: " + ", ".join(f"{s} = {self.expr(v)}" for s, v in chain.parameters))
        out.append("  joint variables q = (" + ", ".join(map(str, model.q)) + "), rates "
                   + ", ".join(map(str, model.qd)) + ("; accelerations " + ", ".join(map(str, model.qdd))
                                                       if "tau" in {q.key for q in model.quantities} else ""))
        title, columns, rows = _joint_rows(model)
        table = [["i", "joint", "type", *columns]] + [
            [str(i + 1), name, kind, *(self.expr(_plain(v)) for v in values)]
            for i, (name, kind, *values) in enumerate(rows)
        ]
        out += ["", title, *_align(table)]
        table = [["i", "mass", "com", "inertia about the com"]] + [
            [str(i + 1), self.expr(mass), self.expr(list(com)),
             ", ".join(f"{k} = {self.expr(v)}" for k, v in self.inertia_pairs(inertia))]
            for i, (mass, com, inertia) in enumerate(_inertials(model))
        ]
        out += ["", "Inertial parameters", *_align(table)]
        terms = _joint_terms(model)
        if terms:
            table = [["i", *_JOINT_TERMS]] + [[str(i + 1), *(self.expr(v) for v in row)] for i, row in enumerate(terms)]
            out += ["", "Joint friction and armature (tau gains Ia qdd + Fv qd + Fc sign(qd))", *_align(table)]
        out += ["", "Link transforms"]
        for i, transform in enumerate(model.transforms):
            cells = [[self.expr(transform[r, c]) for c in range(4)] for r in range(4)]
            widths = [max(len(row[c]) for row in cells) for c in range(4)]
            out += [f"  {i}T{i + 1} ="] + ["    [" + "  ".join(x.rjust(w) for x, w in zip(row, widths)) + "]"
                                          for row in cells]
        if model.temps:
            out += ["", "Common subexpressions"] + [f"  {s} = {self.expr(e)}" for s, e in model.temps]
        for quantity in model.quantities:
            note = self.notes(quantity)
            out += ["", _TITLES[quantity.key] + (f" ({note})" if note else "")]
            out += [f"  {quantity.key}{index} = {self.expr(e)}" for index, e in _cells(model, quantity)]
        return "\n".join(out) + "\n"


def _align(table: list[list[str]]) -> list[str]:
    widths = [max(len(row[k]) for row in table) for k in range(len(table[0]))]
    return ["  " + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in table]


class _LatexMath(_Writer):
    """LaTeX for expressions, with joint rates as dotted symbols."""

    def __init__(self, model: Model):
        super().__init__(model)
        names = {}
        for q, qd, qdd in zip(model.q, model.qd, model.qdd):
            base = sympy.latex(q)
            match = re.fullmatch(r"(.*?)(_\{.*\})", base)
            head, tail = (match.group(1), match.group(2)) if match else (base, "")
            names[qd] = rf"\dot{{{head}}}{tail}"
            names[qdd] = rf"\ddot{{{head}}}{tail}"
        for symbol, _ in model.chain.parameters:
            match = re.fullmatch(r"I(xx|yy|zz|xy|xz|yz)_?(\w*)", symbol.name)
            if match:
                names[symbol] = f"I_{{{match.group(1)}{match.group(2)}}}"
        self.names = names

    def expr(self, value) -> str:
        return sympy.latex(value, symbol_names=self.names, full_prec=False)

    def symbol(self, key: str) -> str:
        return r"\tau" if key == "tau" else key

    def equation(self, lhs: str, expr: Expr) -> str:
        """``lhs &= expr``, broken before a + or - into lines of about ``_LINE`` characters."""
        lines = [""]
        for k, term in enumerate(expr.as_ordered_terms() if expr.is_Add else [expr]):
            text = self.expr(term)
            if k:
                text = f"- {self.expr(-term)}" if text.startswith("-") else f"+ {text}"
            if lines[-1] and len(lines[-1]) + len(text) > _LINE:
                lines.append("")
            lines[-1] = f"{lines[-1]} {text}".strip()
        return f"{lhs} &= " + " \\\\\n    &\\quad ".join(lines)

    def equations(self, quantity: Quantity) -> list[str]:
        return [self.equation(f"{self.symbol(quantity.key)}_{{{index}}}", e) for index, e in _cells(self.model, quantity)]

    def transform_lines(self) -> list[str]:
        return [f"{{}}^{{{i}}}T_{{{i + 1}}} &= {self.expr(t)}" for i, t in enumerate(self.model.transforms)]

    def temp_lines(self) -> list[str]:
        return [self.equation(self.expr(s), e) for s, e in self.model.temps]

    def row(self, values) -> str:
        return self.expr(tuple(values))


def _aligned(lines: list[str], environment: str = "align*", wrap: tuple[str, str] = ("", "")) -> str:
    """``lines`` (equations with ``&=``) in ``environment``s of at most ``_BLOCK`` each, each inside ``wrap``."""
    blocks = [lines[k:k + _BLOCK] for k in range(0, len(lines), _BLOCK)]
    return "\n\n".join(
        f"{wrap[0]}\\begin{{{environment}}}\n" + " \\\\\n".join(block) + f"\n\\end{{{environment}}}{wrap[1]}"
        for block in blocks
    )


class _Latex(_LatexMath):
    def joint_terms_table(self) -> list[str]:
        terms = _joint_terms(self.model)
        if not terms:
            return []
        return ["", r"\subsection*{Joint friction and armature}",
                r"$\tau$ gains $I_a \ddot q + F_v \dot q + F_c \operatorname{sign}(\dot q)$.", "",
                r"\begin{tabular}{llll}", r"$i$ & $I_a$ & $F_v$ & $F_c$ \\ \hline",
                *(f"{i + 1} & " + " & ".join(f"${self.expr(v)}$" for v in row) + r" \\" for i, row in enumerate(terms)),
                r"\end{tabular}"]

    def fragment(self) -> str:
        blocks = [_aligned(self.transform_lines())]
        if self.model.temps:
            blocks.append(_aligned(self.temp_lines()))
        blocks += [_aligned(self.equations(q)) for q in self.model.quantities]
        return "\n".join(blocks) + "\n"

    def document(self) -> str:
        model, chain = self.model, self.model.chain
        title, columns, rows = _joint_rows(model)
        header = " & ".join(["$i$", "joint", "type", *(f"${_latex_column(c)}$" for c in columns)])
        body = [
            " & ".join([str(i + 1), f"${self.expr(model.q[i])}$", kind, *(f"${self.expr(v)}$" for v in values)])
            for i, (_, kind, *values) in enumerate(rows)
        ]
        inertial = [
            f"{i + 1} & ${self.expr(mass)}$ & ${self.row(com)}$ & $"
            + ", ".join(f"I_{{{k}}} = {self.expr(v)}" for k, v in self.inertia_pairs(inertia)) + "$"
            for i, (mass, com, inertia) in enumerate(_inertials(model))
        ]
        out = [
            r"\documentclass{article}", r"\usepackage[margin=2cm]{geometry}", r"\usepackage{amsmath}",
            r"\allowdisplaybreaks", r"\begin{document}",
            rf"\section*{{{_latex_text(chain.name)}: {chain.n} joints, {chain.source}}}",
            rf"Frame $i$ from frame $i-1$: ${_frame_rule(model, True)}$; gravity ${self.row(chain.gravity)}$.",
            "", rf"\subsection*{{{title}}}", r"\begin{tabular}{" + "l" * (3 + len(columns)) + "}",
            header + r" \\ \hline", *(row + r" \\" for row in body), r"\end{tabular}",
            "", r"\subsection*{Inertial parameters}", r"\begin{tabular}{llll}",
            r"$i$ & mass & centre of mass & inertia about the centre of mass \\ \hline",
            *(row + r" \\" for row in inertial), r"\end{tabular}",
            *self.joint_terms_table(),
            "", r"\subsection*{Link transforms}", _aligned(self.transform_lines()),
        ]
        if model.temps:
            out += ["", r"\subsection*{Common subexpressions}", _aligned(self.temp_lines())]
        for quantity in model.quantities:
            note = self.notes(quantity)
            out += ["", rf"\subsection*{{{_LATEX_TITLES[quantity.key]}}}", *([note.capitalize() + "."] if note else []),
                    _aligned(self.equations(quantity))]
        out.append(r"\end{document}")
        return "\n".join(out) + "\n"


def _latex_column(name: str) -> str:
    return name.replace("α", r"\alpha").replace("θ", r"\theta")


def _latex_text(text: str) -> str:
    return text.replace("_", r"\_")


class _Markdown(_LatexMath):
    def document(self) -> str:
        model, chain = self.model, self.model.chain
        title, columns, rows = _joint_rows(model)
        out = [f"# {chain.name}", "", self.summary() + ".",
               f"Frame $i$ from frame $i-1$: ${_frame_rule(model, True)}$; "
               f"gravity ${self.row(chain.gravity)}$.", "", f"## {title}", "",
               "| $i$ | joint | type | " + " | ".join(f"${_latex_column(c)}$" for c in columns) + " |",
               "|" + "---|" * (3 + len(columns))]
        out += [f"| {i + 1} | ${self.expr(model.q[i])}$ | {kind} | " + " | ".join(f"${self.expr(v)}$" for v in values) + " |"
                for i, (_, kind, *values) in enumerate(rows)]
        out += ["", "## Inertial parameters", "", "| $i$ | mass | centre of mass | inertia about the centre of mass |",
                "|---|---|---|---|"]
        out += [f"| {i + 1} | ${self.expr(mass)}$ | ${self.row(com)}$ | $"
                + ", ".join(f"I_{{{k}}} = {self.expr(v)}" for k, v in self.inertia_pairs(inertia)) + "$ |"
                for i, (mass, com, inertia) in enumerate(_inertials(model))]
        terms = _joint_terms(model)
        if terms:
            out += ["", "## Joint friction and armature", "",
                    r"$\tau$ gains $I_a \ddot q + F_v \dot q + F_c \operatorname{sign}(\dot q)$.", "",
                    "| $i$ | $I_a$ | $F_v$ | $F_c$ |", "|---|---|---|---|"]
            out += [f"| {i + 1} | " + " | ".join(f"${self.expr(v)}$" for v in row) + " |" for i, row in enumerate(terms)]
        out += ["", "## Link transforms", "", _aligned(self.transform_lines(), "aligned", ("$$\n", "\n$$"))]
        if model.temps:
            out += ["", "## Common subexpressions", "", _aligned(self.temp_lines(), "aligned", ("$$\n", "\n$$"))]
        for quantity in model.quantities:
            note = self.notes(quantity)
            out += ["", f"## {_LATEX_TITLES[quantity.key]}", "", *([note.capitalize() + ".", ""] if note else []),
                    _aligned(self.equations(quantity), "aligned", ("$$\n", "\n$$"))]
        return "\n".join(out) + "\n"
