"""What the back ends' expression printers share: inputs by their names, numbers as exact
literals, integer powers as products and products as ``coeff*a*b/(c*d)`` (the form ``count_ops``
counts), so that every back end performs the same operations in the same order; and the jinja2
environment of their templates."""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources

import jinja2
import sympy
from sympy.printing.precedence import precedence

from .tape import split_mul


class ArithmeticPrinting:
    """A mixin for a sympy code printer; a subclass sets ``names`` (input symbol → its spelling),
    ``literal`` (float → literal text), and the spellings of ``sqrt`` and ``power``."""

    names: dict[sympy.Symbol, str]
    literal: Callable[[float], str]
    sqrt = "sqrt"
    power = "pow"

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        return self.names.get(expr, expr.name)

    def _print_Float(self, expr: sympy.Float) -> str:
        return self.literal(float(expr))

    _print_Rational = _print_Integer = _print_Float

    def _print_Pi(self, expr) -> str:
        return self.literal(float(sympy.pi))

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        base, exponent = expr.base, expr.exp
        if exponent.is_Integer and exponent > 0:
            factor = self._print(base) if base.is_Atom or base.is_Function else f"({self._print(base)})"
            return "*".join([factor] * int(exponent))
        if exponent.is_Integer:
            return f"1.0/({self._print(base ** (-exponent))})"
        if exponent == sympy.S.Half:
            return f"{self.sqrt}({self._print(base)})"
        if exponent == -sympy.S.Half:
            return f"1.0/{self.sqrt}({self._print(base)})"
        return f"{self.power}({self._print(base)}, {self._print(exponent)})"

    def _print_Mul(self, expr: sympy.Mul) -> str:
        coefficient, numerator, denominator = split_mul(expr)
        mul = precedence(expr)
        factors = [self.parenthesize(f, mul) for f in numerator]
        if abs(coefficient) != 1 or not factors:
            factors.insert(0, self.literal(abs(float(coefficient))))
        text = "*".join(factors)
        if denominator:
            below = "*".join(self.parenthesize(f, mul) for f in denominator)
            text += f"/{below}" if len(denominator) == 1 and not denominator[0].is_Pow else f"/({below})"
        return f"-{text}" if coefficient < 0 else text


def templates(folder: str) -> jinja2.Environment:
    """The templates of one back end (``templates/<folder>/``): strict about undefined names, no
    escaping, block tags taking their own lines."""
    source = resources.files("rrpgen.templates").joinpath(folder)
    return jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: source.joinpath(name).read_text(encoding="utf-8")),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
