"""Optimize: ``Dynamics`` → ``Kernels``.

For each public function of the generated module, the statements its outputs need (dead code is
dropped), one ``sympy.cse`` pass over them (its result, found faster by ``cse``) to share what the
tape's hash-consing missed, then the temps that cost nothing (copies, constants, negated atoms)
and those that one expression alone reads written into their readers where that saves operations
(``x + (-x)`` and ``(a + b) - b`` cancel), temps renumbered ``x0, x1, ...`` in a dependency order,
and operation counts before and after sharing.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import sympy

from ..arithmetic import count_ops
from ..derive.tape import Tape, is_free
from ..derive.types import Dynamics
from .catalogue import KERNEL_SPECS, KernelSpec, result_shape
from .cse import canonical, cse, replace

Expr = sympy.Expr


@dataclass(frozen=True)
class Kernel:
    """One function's straight-line program.

    ``temps`` are ``(symbol, expression)`` in evaluation order; ``results`` give each output entry;
    ``ops`` counts operations as emitted, ``ops_unshared`` as if every temp were written out;
    ``part_names`` name the results of a kernel with several (a tuple ``shape``).
    """

    name: str
    inputs: tuple[str, ...]
    output: str
    shape: str | tuple[str, ...]
    doc: str
    temps: tuple[tuple[sympy.Symbol, Expr], ...]
    results: tuple[Expr, ...]
    ops: int
    ops_unshared: int
    part_names: tuple[str, ...] = ()


@dataclass(frozen=True)
class Kernels:
    """All kernels of one robot of ``n`` velocity coordinates (``nq`` positions) and ``bodies``
    bodies (more than n with mimic joints, fewer on a floating base), and the C name of each input symbol (``q[0]``, ``qd[2]``, ``params[1]``...);
    ``runtime_names``/``runtime_values`` the parameters every kernel takes in ``params`` and their
    spec values; ``parameter_values`` the inertial parameters π at those."""

    name: str
    n: int
    bodies: int
    joint_names: tuple[str, ...]
    method: str
    kernels: tuple[Kernel, ...]
    input_names: dict[sympy.Symbol, str]
    parameter_names: tuple[str, ...]
    parameter_values: tuple[float, ...]
    base_parameter_names: tuple[str, ...] = ()
    base_parameter_map: tuple[tuple[float, ...], ...] = ()
    runtime_names: tuple[str, ...] = ()
    runtime_values: tuple[float, ...] = ()
    frame_names: tuple[str, ...] = ("tool",)
    nq: int | None = None  # entries of q: n, or n + 1 on a floating base (its quaternion)

    @property
    def floating(self) -> bool:
        """Whether the robot has a floating base (then q has nq = n + 1 entries)."""
        return self.nq is not None and self.nq != self.n

    def size(self, name: str) -> int:
        """The entries of one state of input ``name``: q has nq, qd, qdd and tau n (nv), params
        the runtime parameters."""
        if name == "params":
            return len(self.runtime_names)
        return self.nq if name == "q" and self.nq is not None else self.n

    def __post_init__(self) -> None:
        for kernel in self.kernels:
            kinds = kernel.shape if isinstance(kernel.shape, tuple) else (kernel.shape,)
            if sum(math.prod(self.shape(kind)) for kind in kinds) != len(kernel.results):
                raise ValueError(f"kernel {kernel.name}: {len(kernel.results)} results for the shape of {kernel.shape}")

    def shape(self, kind: str) -> tuple[int, ...]:
        """The array shape of one result of a kernel of ``kind`` (see ``catalogue.result_shape``)."""
        return result_shape(kind, self.n, len(self.parameter_names), len(self.base_parameter_names), len(self.frame_names),
                            self.bodies)


def optimize(dynamics: Dynamics, shared: bool = True, terms: bool = False,
             tick: Callable[[int, int], None] | None = None) -> Kernels:
    """Kernels for every public function (``terms`` only if asked for, the regressor and the
    derivatives where the dynamics has them); ``shared=False`` skips the final ``sympy.cse`` pass.
    ``tick(done, total)`` is called after each kernel."""
    chain, coordinates = dynamics.chain, dynamics.coordinates
    input_names: dict[sympy.Symbol, str] = {}
    for array, symbols in (("q", coordinates.q), ("qd", coordinates.qd), ("qdd", coordinates.qdd), ("tau", dynamics.tau_in)):
        input_names.update({symbol: f"{array}[{i}]" for i, symbol in enumerate(symbols)})
    input_names.update({symbol: f"params[{i}]" for i, (symbol, _) in enumerate(chain.parameters)})
    defaults = dict(chain.parameters)
    present = {"": True, "terms": terms, "regressor": dynamics.regressor is not None, "derivatives": dynamics.derivatives is not None}
    specs = [spec for spec in KERNEL_SPECS if present[spec.group]]
    kernels = []
    other = dynamics.alternative_derivatives and dataclasses.replace(dynamics, derivatives=dynamics.alternative_derivatives)
    for spec in specs:
        kernel = _kernel(dynamics, spec, shared)
        if other and spec.group == "derivatives" and spec.select(other) != spec.select(dynamics):
            kernel = min(kernel, _kernel(other, spec, shared), key=lambda k: k.ops)  # a tie keeps the first
        kernels.append(kernel)
        if tick:
            tick(len(kernels), len(specs))
    kernels = tuple(kernels)
    base = dynamics.base
    return Kernels(chain.name, coordinates.n, chain.n, coordinates.names, dynamics.method, kernels, input_names,
                   dynamics.parameter_names, tuple(float(v.xreplace(defaults)) for v in dynamics.parameter_values),
                   base.names if base else (), base.map if base else (),
                   tuple(symbol.name for symbol, _ in chain.parameters), tuple(float(v) for _, v in chain.parameters),
                   tuple(name for name, _, _ in chain.tool_frames), coordinates.nq)


def _kernel(dynamics: Dynamics, spec: KernelSpec, shared: bool) -> Kernel:
    tape = dynamics.tape
    outputs = [sympy.sympify(e) for e in spec.select(dynamics)]
    unshared = sum(tape.unshared_ops(outputs))
    ordered, outputs = program(tape, outputs, shared)
    joints = dynamics.chain.joints
    armature, friction = any(j.armature != 0 for j in joints), any(j.viscous != 0 or j.coulomb != 0 for j in joints)
    offset = " {} Fco sign(qd)^2" if any(j.coulomb_offset != 0 for j in joints) else ""
    doc = spec.doc.format(armature=" (armature Ia on the diagonal)" if armature else "",
                          friction=" + Fv qd + Fc sign(qd)" + offset.format("+") if friction else "",
                          minus_friction=" - Fv qd - Fc sign(qd)" + offset.format("-") if friction else "",
                          rotors=" (rotors included)" if armature else "",
                          frame="world" if dynamics.chain.placed else "base",
                          frames=" (of each frame of frame_names, one after another)" if len(dynamics.chain.tool_frames) > 1 else "",
                          bodies=f" (n = {len(joints)} bodies, the mimic joints' too)" if dynamics.chain.coupled else "")
    prefix = _temp_prefix(dynamics)
    renaming: dict[Expr, Expr] = {old: sympy.Symbol(f"{prefix}{k}", real=True) for k, (old, _) in enumerate(ordered)}
    temps = tuple((renaming[old], renamed(expr, renaming)) for old, expr in ordered)
    results = tuple(renamed(sympy.sympify(e), renaming) for e in outputs)
    ops = sum(count_ops(e) for _, e in temps) + sum(count_ops(e) for e in results)
    return Kernel(spec.name, spec.inputs, spec.output, spec.shape, doc, temps, results, ops, unshared, spec.part_names)


def program(tape: Tape, outputs: list[Expr], shared: bool = True) -> tuple[list[tuple[sympy.Symbol, Expr]], list[Expr]]:
    """The straight-line program of ``outputs``: the tape's statements they need (dead code
    dropped), one ``sympy.cse`` pass over them unless ``shared`` is off, temps written into their
    readers where that saves (``merged``), each statement after the ones it uses; returns
    (statements, outputs in terms of them)."""
    definitions = {symbol: tape.definitions[symbol] for symbol in tape.dependencies(outputs)}
    if shared and definitions:
        symbols = list(definitions)
        generator = sympy.numbered_symbols("_c", real=True)
        replacements, reduced = cse([definitions[s] for s in symbols] + outputs, generator)
        definitions = dict(replacements) | dict(zip(symbols, reduced[: len(symbols)]))
        outputs = reduced[len(symbols):]
    ordered, outputs = merged(_order(definitions, outputs), outputs)
    return _order(dict(ordered), outputs), outputs


def merged(ordered: list[tuple[sympy.Symbol, Expr]], outputs: list[Expr]) -> tuple[list[tuple[sympy.Symbol, Expr]], list[Expr]]:
    """``ordered`` (statements in a dependency order, none dead) and ``outputs`` with temps written
    into the expressions that read them, in order, so that sympy's sums and products combine and
    cancel what meets: a temp whose value is free (``is_free``: a copy, a constant, a negated atom,
    as ``sympy.cse`` leaves some) wherever that costs no more (``x + (-x)`` is 0, and what becomes
    free so is written on in turn), and a temp that one expression alone reads where that costs
    fewer operations than the two apart (``(a + b) - b`` is ``a``, ``0.75 (-2 x)`` is ``-1.5 x``).
    Only the temps an expression read at first are written in, so that no temp is written into
    two expressions; a temp written in is left for ``_order`` to drop."""
    readers = Counter(s for _, expr in ordered for s in expr.free_symbols)
    readers.update(s for expr in outputs for s in sympy.sympify(expr).free_symbols)
    values: dict[sympy.Symbol, tuple[Expr, int]] = {}  # the single reader's temps and the free ones, with their ops

    def merge(expr: Expr) -> Expr:
        ops = None
        for symbol in sorted(expr.free_symbols & values.keys(), key=lambda symbol: symbol.name):
            value, cost = values[symbol]
            free = is_free(value)
            candidate = replace(expr, {symbol: value})
            ops = count_ops(expr) if ops is None else ops
            merged_ops = count_ops(candidate)
            if merged_ops < ops + cost or (free and merged_ops <= ops):
                expr, ops = candidate, merged_ops
        return expr

    statements = []
    for symbol, expr in ordered:
        expr = merge(expr)
        if readers[symbol] == 1 or is_free(expr):
            values[symbol] = (expr, count_ops(expr))
        statements.append((symbol, expr))
    return statements, [merge(sympy.sympify(e)) for e in outputs]


def renamed(expr: Expr, renaming: dict[Expr, Expr]) -> Expr:
    """``expr.xreplace(renaming)`` for a ``renaming`` of symbols to new symbols, the same expression
    made faster: a sum or product only has its terms put back in sympy's canonical order (a
    one-to-one renaming leaves nothing to combine), instead of being built again.  ``renaming``
    also memoizes the subexpressions renamed."""
    done = renaming.get(expr)
    if done is not None:
        return done
    if not expr.args:
        return expr
    args = [renamed(arg, renaming) for arg in expr.args]
    if all(new is old for new, old in zip(args, expr.args)):
        result = expr
    elif expr.is_Add or expr.is_Mul:
        result = canonical(expr.func, args, expr.is_commutative)
    else:
        result = expr.func(*args)
    renaming[expr] = result
    return result


def _temp_prefix(dynamics: Dynamics) -> str:
    """``x`` for temps x0, x1, ..., or the first other letter that no input symbol is named like."""
    chain = dynamics.chain
    names = {symbol.name for symbol in (*chain.q, *chain.qd, *chain.qdd, *(s for s, _ in chain.parameters))}
    return next(p for p in ("x", "t", "u", "w", "v", "xt") if not any(re.fullmatch(p + r"\d+", n) for n in names))


def _order(definitions: dict[sympy.Symbol, Expr], outputs: list[Expr]) -> list[tuple[sympy.Symbol, Expr]]:
    """Definitions reachable from ``outputs``, each after the ones it uses (depth first, stable)."""
    ordered: list[tuple[sympy.Symbol, Expr]] = []
    done: set[sympy.Symbol] = set()
    position = {symbol: index for index, symbol in enumerate(definitions)}
    for root in outputs:
        stack = [(s, False) for s in sorted(_temps(root, definitions), key=position.get, reverse=True)]
        while stack:
            symbol, expanded = stack.pop()
            if symbol in done:
                continue
            if expanded:
                done.add(symbol)
                ordered.append((symbol, definitions[symbol]))
                continue
            stack.append((symbol, True))
            children = [s for s in _temps(definitions[symbol], definitions) if s not in done]
            stack.extend((s, False) for s in sorted(children, key=position.get, reverse=True))
    return ordered


def _temps(expr: Expr, definitions: dict[sympy.Symbol, Expr]) -> set[sympy.Symbol]:
    return {s for s in sympy.sympify(expr).free_symbols if s in definitions}

