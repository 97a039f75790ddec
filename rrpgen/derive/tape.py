"""Straight-line programs of sympy expressions: the derivations' working memory.

A ``Tape`` records ``temp = expression`` statements in which every expression is small and refers
to earlier temps, so that derivations never expand the quantities they build (the expression swell
of naive symbolic dynamics).  Identical expressions are recorded once (hash-consing), which is
common-subexpression elimination on the fly.  The tape also differentiates (forward mode, through
the statements with the chain rule), evaluates numerically (numpy, for checks) and counts
operations.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import sympy
from sympy.ntheory.multinomial import multinomial_coefficients_iterator

from ..arithmetic import count_ops, evaluate_expression

Expr = sympy.Expr


class Tape:
    """An append-only list of ``(symbol, expression)`` statements, each expression hash-consed."""

    def __init__(self) -> None:
        self.statements: list[tuple[sympy.Symbol, Expr]] = []
        self.definitions: dict[sympy.Symbol, Expr] = {}
        self.free: dict[sympy.Symbol, set[sympy.Symbol]] = {}  # each definition's free symbols
        self._symbol_of: dict[tuple, sympy.Symbol] = {}
        self._unshared: dict[sympy.Symbol, int] = {}  # each temp's operations written out in full

    def let(self, expr: Expr) -> Expr:
        """A temp (or atom) equal to ``expr``; composite expressions are recorded once, and the
        negation of a recorded one is its temp negated."""
        expr = sympy.sympify(expr)
        if expr.is_Add:
            expr = self._with_temps(expr)
        if is_free(expr):
            return expr
        key, negated_key = _signatures(expr)
        existing = self._symbol_of.get(key)
        if existing is not None:
            return existing
        negated = self._symbol_of.get(negated_key)
        if negated is not None:
            return -negated
        symbol = sympy.Symbol(f"_t{len(self.statements)}", real=True)
        self.statements.append((symbol, expr))
        self.definitions[symbol] = expr
        self.free[symbol] = expr.free_symbols
        self._symbol_of[key] = symbol
        return symbol

    def _with_temps(self, expr: Expr) -> Expr:
        """The sum ``expr`` with each term that a temp (or its negation) holds, up to a constant
        factor, written as that temp, so that the sum combines and cancels what it shares with
        them (``-t + 0.5 x`` is 0 where t = 0.5 x)."""
        terms, changed = [], False
        for term in expr.args:
            coefficient, rest = term.as_coeff_Mul()
            for key, factor in ((("*", coefficient, rest), 1), (("*", -coefficient, rest), -1),
                                (("*", sympy.S.One, rest), coefficient), (("*", sympy.S.NegativeOne, rest), -coefficient)):
                symbol = self._symbol_of.get(key)
                if symbol is not None:
                    term, changed = factor * symbol, True
                    break
            terms.append(term)
        return sympy.Add(*terms) if changed else expr

    def derivative(self, exprs: Sequence[Expr], seeds: Mapping[sympy.Symbol, Expr]) -> list[Expr]:
        """Directional derivatives of ``exprs``: Σ_s ∂e/∂s · seeds[s] over the input symbols s.

        Forward mode through the statements that ``exprs`` depend on; the derivative of each temp
        is itself recorded on the tape.
        """
        tangent: dict[sympy.Symbol, Expr] = {s: sympy.sympify(v) for s, v in seeds.items() if v != 0}
        for symbol in self.dependencies(exprs):
            value = self._differentiate(self.definitions[symbol], tangent, self.free[symbol])
            if value != 0:
                tangent[symbol] = self.let(value)
        exprs = [sympy.sympify(e) for e in exprs]
        return [self.let(self._differentiate(e, tangent, e.free_symbols)) for e in exprs]

    @staticmethod
    def _differentiate(expr: Expr, tangent: Mapping[sympy.Symbol, Expr], free: set[sympy.Symbol]) -> Expr:
        """Σ_s ∂expr/∂s · tangent[s] over the ``free`` symbols of ``expr``; sign(x) has derivative 0
        (Coulomb friction is piecewise constant: the derivative a solver can use, not sympy's DiracDelta)."""
        terms = [partial(expr, s) * tangent[s] for s in free if s in tangent]
        result = sympy.Add(*terms)
        if result.has(sympy.DiracDelta):
            result = result.replace(sympy.DiracDelta, lambda *args: sympy.S.Zero)
        return result

    def substitute(self, exprs: Sequence[Expr], values: Mapping[sympy.Symbol, Expr]) -> list[Expr]:
        """``exprs`` with the input symbols of ``values`` replaced by those values: the temps that
        depend on them are recorded again with the values in (the others are shared)."""
        mapping: dict[sympy.Symbol, Expr] = dict(values)
        for symbol in self.dependencies(exprs):
            definition = self.definitions[symbol]
            if not mapping.keys().isdisjoint(self.free[symbol]):  # walks the smaller of the two, not the mapping
                mapping[symbol] = self.let(definition.xreplace(mapping))
        return [self.let(sympy.sympify(e).xreplace(mapping)) for e in exprs]

    def dependencies(self, exprs: Iterable[Expr]) -> list[sympy.Symbol]:
        """The temps that ``exprs`` need, in tape order."""
        needed: set[sympy.Symbol] = set()
        stack = [s for e in exprs for s in sympy.sympify(e).free_symbols if s in self.definitions]
        while stack:
            symbol = stack.pop()
            if symbol in needed:
                continue
            needed.add(symbol)
            stack.extend(s for s in self.free[symbol] if s in self.definitions and s not in needed)
        return [symbol for symbol, _ in self.statements if symbol in needed]

    def unshared_ops(self, exprs: Sequence[Expr]) -> list[int]:
        """Operations of each expression if every temp were written out in full at each use."""
        size = self._unshared

        def written(expr: Expr) -> int:
            total, stack = count_ops(expr), [expr]
            while stack:
                node = stack.pop()
                total += size.get(node, 0) if node.is_Symbol else 0
                stack.extend(node.args)
            return total

        for symbol in self.dependencies(exprs):
            if symbol not in size:
                size[symbol] = written(self.definitions[symbol])
        return [written(sympy.sympify(e)) for e in exprs]

    def inline(self, expr: Expr) -> Expr:
        """``expr`` with every temp replaced by its full definition (for small outputs only)."""
        values: dict[sympy.Symbol, Expr] = {}
        for symbol in self.dependencies([expr]):
            values[symbol] = self.definitions[symbol].xreplace(values)
        return sympy.sympify(expr).xreplace(values)

    def evaluate(self, exprs: Sequence[Expr], inputs: Mapping[sympy.Symbol, np.ndarray]) -> list[np.ndarray]:
        """Numeric values of ``exprs`` for arrays of input values (broadcast elementwise)."""
        values: dict[sympy.Symbol, np.ndarray] = {s: np.asarray(v, dtype=float) for s, v in inputs.items()}
        for symbol in self.dependencies(exprs):
            values[symbol] = evaluate_expression(self.definitions[symbol], values)
        shape = np.broadcast_shapes(*(np.shape(v) for v in values.values())) if values else ()
        return [np.broadcast_to(evaluate_expression(sympy.sympify(e), values), shape) for e in exprs]


def partial(expr: Expr, symbol: sympy.Symbol) -> Expr:
    """∂expr/∂symbol, the same expression as ``sympy.diff(expr, symbol)``: sympy's rules for sums,
    products (``Mul._eval_derivative_n_times``, its terms in that order), powers and sin/cos, applied
    without building a ``Derivative`` at each node (sympy.diff for any other function)."""
    if expr is symbol:
        return sympy.S.One
    if symbol not in expr.free_symbols:
        return sympy.S.Zero
    if expr.is_Add:
        return sympy.Add(*[partial(term, symbol) for term in expr.args])
    if expr.is_Mul:
        args = expr.args
        return sympy.Add(*[sympy.Mul(*[partial(a, symbol) if k else a for k, a in zip(orders, args)])
                           for orders, _ in multinomial_coefficients_iterator(len(args), 1)])
    if expr.is_Pow and expr.exp.is_Number:
        return expr * (partial(expr.base, symbol) * expr.exp / expr.base)
    if isinstance(expr, (sympy.sin, sympy.cos)):
        inner = partial(expr.args[0], symbol)
        return sympy.S.Zero if inner.is_zero else expr.fdiff(1) * inner
    return sympy.diff(expr, symbol)


def _signatures(expr: Expr) -> tuple[tuple, tuple]:
    """Keys of ``expr`` and of ``-expr`` that name each expression once, without building
    ``-expr`` (sympy's negation of a sum rebuilds it term by term): a sum by its terms as
    (coefficient, rest) pairs, anything else as coefficient × rest."""
    if expr.is_Add:
        terms = [term.as_coeff_Mul() for term in expr.args]
        return ("+", frozenset(terms)), ("+", frozenset((-c, rest) for c, rest in terms))
    coefficient, rest = expr.as_coeff_Mul()
    return ("*", coefficient, rest), ("*", -coefficient, rest)


def is_free(expr: Expr) -> bool:
    """Atoms and negated atoms cost nothing (the C printer writes them in place) and are never recorded."""
    if expr.is_Atom:
        return True
    return expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Atom
