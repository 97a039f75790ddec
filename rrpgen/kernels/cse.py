"""``sympy.cse(exprs, symbols, order="none")``'s result, found faster for kernels' expressions.

sympy's ``cse`` first looks for its opportunities (``opt_cse``: negated sums and products, negative
powers, arguments that sums or products share), then pulls out what repeats (``tree_cse``),
rebuilding every expression from its reduced arguments.  Most of its time goes to asking each sum
and product whether it could extract a minus sign, to building negations and to rebuilding, all
through sympy's general constructors, which query assumptions.  For the expressions kernels hold
(sums, products, powers and functions of real symbols and finite numbers), ``cse`` here reads the
signs from the terms' numeric coefficients, builds negations, and sums and products whose terms
cannot combine, from their arguments in sympy's canonical order, and leaves the rest to sympy's
constructors and to sympy's own ``match_common_args``: the same replacements and reduced
expressions, node for node.  An expression outside that (a coefficient that is not a finite number,
a single-argument or noncommutative product) is asked of sympy as ``opt_cse`` asks it.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Sequence

import sympy
from sympy.core.containers import OrderedSet
from sympy.simplify.cse_main import Unevaluated, match_common_args, opt_cse

Expr = sympy.Expr

CANONICAL = functools.cmp_to_key(sympy.Basic.compare)
"""The order of the terms of sympy's sums and products (``Add.flatten``, ``Mul.flatten``)."""


def canonical(func, args: list[Expr], commutative: bool = True) -> Expr:
    """The sum or product (``func``) of ``args``, none of which combine, as sympy stores it: a
    leading number first, the other terms or factors in ``CANONICAL`` order."""
    first = 1 if args and args[0].is_Number else 0
    return func._from_args(args[:first] + sorted(args[first:], key=CANONICAL), commutative)

Replacements = list[tuple[sympy.Symbol, Expr]]


def cse(exprs: Sequence[Expr], symbols: Iterator[sympy.Symbol]) -> tuple[Replacements, list[Expr]]:
    """(replacements, reduced expressions), as ``sympy.cse(exprs, symbols=symbols, order="none")``."""
    exprs = list(exprs)
    return _reduce(exprs, symbols, _opportunities(exprs))


def _reduce(exprs: list[Expr], symbols: Iterator[sympy.Symbol], substitutions: dict) -> tuple[Replacements, list[Expr]]:
    """``tree_cse(exprs, symbols, substitutions, "none")``: each subexpression met twice becomes
    the next of ``symbols`` (those not named like a symbol of ``exprs``), the others rebuilt from
    their reduced arguments."""
    repeated, seen, names = set(), set(), set()

    def find(expr) -> None:  # a sympy expression or an ``Unevaluated`` one of the substitutions
        if not isinstance(expr, (sympy.Basic, Unevaluated)):
            return
        if isinstance(expr, sympy.Basic) and expr.is_Atom:
            if expr.is_Symbol:
                names.add(expr.name)
            return
        if expr in seen:
            repeated.add(expr)
            return
        seen.add(expr)
        for argument in substitutions.get(expr, expr).args:
            find(argument)

    for expr in exprs:
        find(expr)
    fresh = (symbol for symbol in symbols if symbol.name not in names)
    replacements: Replacements = []
    done: dict[Expr, Expr] = {}

    def rebuild(expr):
        if not isinstance(expr, (sympy.Basic, Unevaluated)) or not expr.args:
            return expr
        if expr in done:
            return done[expr]
        original = expr
        expr = substitutions.get(expr, expr)
        value = _build(expr.func, [rebuild(argument) for argument in expr.args])
        if original in repeated:
            symbol = next(fresh)
            done[original] = symbol
            replacements.append((symbol, value))
            return symbol
        return value

    return replacements, [rebuild(expr) for expr in exprs]


def replace(expr: Expr, mapping: dict[Expr, Expr]) -> Expr:
    """``expr.xreplace(mapping)``, its changed sums and products rebuilt by ``_build``."""
    if expr in mapping:
        return mapping[expr]
    if not expr.args:
        return expr
    args = [replace(argument, mapping) for argument in expr.args]
    if all(new is old for new, old in zip(args, expr.args)):
        return expr
    return _build(expr.func, args)


def _build(func, args: list[Expr]) -> Expr:
    """``func(*args)``: a sum or product of distinct terms or factors put in sympy's order without
    its general constructor where nothing would combine, anything else by the constructor."""
    built = _sum(args) if func is sympy.Add else _product(args) if func is sympy.Mul else None
    return func(*args) if built is None else built


def _sum(terms: list[Expr]) -> Expr | None:
    numbers = [term for term in terms if term.is_Number]
    if len(numbers) > 1 or (numbers and (not _finite(numbers[0]) or _sign(numbers[0]) == 0)):
        return None
    others = [term for term in terms if not term.is_Number]
    if any(term.is_Add for term in others) or len({term.as_coeff_Mul()[1] for term in others}) < len(others):
        return None
    return canonical(sympy.Add, numbers + others)


def _product(factors: list[Expr]) -> Expr | None:
    coefficient, others = sympy.S.One, []
    for factor in factors:
        for part in factor.args if factor.is_Mul else (factor,):
            if part.is_Number:  # one coefficient, times -1 or 1 at most: a product sympy rounds is left to it
                if not _finite(part) or not (_unit(coefficient) or _unit(part)):
                    return None
                coefficient = coefficient * part
            elif part.is_Symbol or part.is_Add or (part.is_Pow and part.base.is_Symbol and part.exp.is_Integer) \
                    or (isinstance(part, _FUNCTIONS) and part.args[0].is_Symbol):
                others.append(part)
            else:
                return None
    if coefficient is sympy.S.NegativeOne and len(others) == 1 and others[0].is_Add:
        return _negated_sum(others[0])  # -(a + b) distributed, as sympy's product does
    bases = {part.base if part.is_Pow else part for part in others}
    distributed = coefficient is not sympy.S.One and len(others) == 1 and others[0].is_Add  # 2 (a + b) = 2 a + 2 b
    if len(bases) < len(others) or _sign(coefficient) == 0 or distributed:
        return None
    return canonical(sympy.Mul, ([] if coefficient is sympy.S.One else [coefficient]) + others)


_FUNCTIONS = (sympy.sin, sympy.cos, sympy.sign, sympy.Abs)


def _unit(number: Expr) -> bool:
    """Whether ``number`` is sympy's 1 or -1 (not a Float equal to one)."""
    return number is sympy.S.One or number is sympy.S.NegativeOne


def _finite(number: Expr) -> bool:
    """Whether a sympy number is a finite Rational or Float (a Float's infinities and NaN have a
    zero mantissa and a nonzero exponent in mpmath's (sign, mantissa, exponent, bits) form)."""
    if number.is_Rational:
        return True
    return number.is_Float and (number._mpf_[1] != 0 or number._mpf_[2] == 0)


def _sign(number: Expr) -> int:
    """-1, 0 or 1: the sign of a finite number, read from its value (not sympy's assumptions)."""
    if number.is_Rational:
        return (number.p > 0) - (number.p < 0)
    sign, mantissa = number._mpf_[:2]
    return 0 if mantissa == 0 else -1 if sign else 1


def _minus(expr: Expr) -> bool:
    """``expr.could_extract_minus_sign()``."""
    if expr.is_Mul:
        first = expr.args[0]
        if not first.is_Number:
            return False
        return _sign(first) < 0 if _finite(first) else expr.could_extract_minus_sign()
    if expr.is_Add:
        negative = sum(1 for term in expr.args if _minus(term))
        positive = len(expr.args) - negative
        if positive != negative:
            return negative > positive
        return bool(expr.sort_key() < _negated_sum(expr).sort_key())
    if expr.is_Number:
        return _sign(expr) < 0 if _finite(expr) else bool(expr.is_extended_negative)
    return False


def _negated_term(term: Expr) -> Expr:
    """``-term`` for a term of a sum."""
    if term.is_Mul:
        return _negated_product(term)
    if term.is_Number:
        return -term
    return sympy.Mul._from_args((sympy.S.NegativeOne, term), True)


def _negated_product(expr: Expr) -> Expr:
    """``-expr`` for a product (``Mul.__neg__``: the coefficient negated, -1 put in front of a
    product without one), without asking the product's assumptions."""
    first, rest = expr.args[0], expr.args[1:]
    if not first.is_Number:
        return sympy.Mul._from_args((sympy.S.NegativeOne, *expr.args), True)
    if not _finite(first):
        return -expr
    coefficient = -first
    return sympy.Mul._from_args(rest if coefficient is sympy.S.One else (coefficient, *rest), True)


def _negated_sum(expr: Expr) -> Expr:
    """``Add(*(-t for t in expr.args))``: each term negated, in sympy's order (a bijection of the
    terms, so nothing combines)."""
    return canonical(sympy.Add, [_negated_term(term) for term in expr.args])


def _opportunities(exprs: list[Expr]) -> dict:
    """``opt_cse(exprs, "none")``: the substitutions that let ``tree_cse`` share more."""
    substitutions: dict = {}
    adds, muls = OrderedSet(), OrderedSet()
    seen: set[Expr] = set()

    def find(expr: Expr) -> None:
        if not isinstance(expr, sympy.Basic) or expr.is_Atom or expr in seen:
            return
        seen.add(expr)
        for argument in expr.args:
            find(argument)
        if (expr.is_Add or expr.is_Mul) and len(expr.args) < 2:
            raise _Unusual
        if _minus(expr):
            negated = _negated_sum(expr) if expr.is_Add else _negated_product(expr) if expr.is_Mul else -expr
            if not negated.is_Atom:
                substitutions[expr] = Unevaluated(sympy.Mul, (sympy.S.NegativeOne, negated))
                seen.add(negated)
                expr = negated
        if expr.is_Mul:
            muls.add(expr)
        elif expr.is_Add:
            adds.add(expr)
        elif expr.is_Pow and expr.exp.could_extract_minus_sign():
            substitutions[expr] = Unevaluated(sympy.Pow, (sympy.Pow(expr.base, -expr.exp), -1))

    try:
        for expr in exprs:
            find(expr)
        if any(not m.is_commutative for m in muls):
            raise _Unusual
    except _Unusual:
        return opt_cse(exprs, "none")
    match_common_args(sympy.Add, adds, substitutions)
    match_common_args(sympy.Mul, muls, substitutions)  # opt_cse's commutative products: each product itself
    return substitutions


class _Unusual(Exception):
    """An expression outside what ``_opportunities`` answers for: sympy's ``opt_cse`` answers."""
