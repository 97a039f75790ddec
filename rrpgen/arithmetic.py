"""The arithmetic every stage counts and prints the same way: a product split as
``coeff*a*b/(c*d)``, operations counted as the C printer writes them, and an expression evaluated
with numpy (for the numeric checks of built kernels)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import sympy

Expr = sympy.Expr


_FUNCTIONS = {sympy.sin: np.sin, sympy.cos: np.cos, sympy.sign: np.sign}


def evaluate_expression(expr: Expr, values: Mapping[sympy.Symbol, np.ndarray]):
    """Evaluate one expression tree with numpy, symbols taken from ``values``."""
    if expr.is_Symbol:
        return values[expr]
    if expr.is_Number or expr is sympy.pi:
        return float(expr)
    if expr.is_Add:
        result = 0.0
        for arg in expr.args:
            result = result + evaluate_expression(arg, values)
        return result
    if expr.is_Mul:
        result = 1.0
        for arg in expr.args:
            result = result * evaluate_expression(arg, values)
        return result
    if expr.is_Pow:
        return np.power(evaluate_expression(expr.base, values), float(expr.exp))
    function = _FUNCTIONS.get(expr.func)
    if function is None:
        raise TypeError(f"cannot evaluate {expr.func.__name__}")
    return function(evaluate_expression(expr.args[0], values))


def split_mul(expr: Expr) -> tuple[Expr, list[Expr], list[Expr]]:
    """A product as (numeric coefficient, numerator factors, denominator factors).

    The C printer writes ``coeff*a*b/(c*d)`` from these parts, and ``count_ops`` counts them.
    """
    coefficient, rest = expr.as_coeff_Mul()
    numerator: list[Expr] = []
    denominator: list[Expr] = []
    for factor in sympy.Mul.make_args(rest):
        if factor.is_Pow and factor.exp.is_Number and factor.exp < 0:
            denominator.append(factor.base ** (-factor.exp))
        elif not (factor.is_Number and factor == 1):
            numerator.append(factor)
    return coefficient, numerator, denominator


def count_ops(expr: Expr) -> int:
    """Operations in one expression as the C printer writes it.

    Binary ``+ - * /`` and math-function calls count one each; unary minus, signs of
    coefficients and copies count nothing; ``x**k`` for integer k is written as products.
    """
    if expr.is_Atom:
        return 0
    if expr.is_Add:
        return len(expr.args) - 1 + sum(count_ops(a) for a in expr.args)
    if expr.is_Mul:
        coefficient, numerator, denominator = split_mul(expr)
        factors = len(numerator) + (abs(coefficient) != 1)
        own = max(factors - 1, 0) + (len(denominator) if denominator else 0)
        return own + sum(count_ops(a) for a in numerator + denominator)
    if expr.is_Pow:
        exponent = expr.exp
        if exponent.is_Integer and exponent > 0:
            own = int(exponent) - 1
        elif exponent.is_Integer:
            own = -int(exponent)
        elif exponent == -sympy.S.Half:
            own = 2
        else:
            own = 1
        return own + count_ops(expr.base)
    return 1 + sum(count_ops(a) for a in expr.args)
