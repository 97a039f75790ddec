"""What the back ends share: the expression printing (inputs by their names, numbers as exact
literals, integer powers as products and products as ``coeff*a*b/(c*d)``, the form ``count_ops``
counts), so that every back end performs the same operations in the same order; the jinja2
environment of their templates (``templates/<back end>/``); and the template context that every
generated package's preamble and constants come from."""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from pathlib import Path

import jinja2
import sympy
from sympy.printing.precedence import precedence

from .._version import __version__
from ..arithmetic import split_mul
from ..kernels.optimize import Kernels

GENERATED_NOTE = "generated: do not edit"
"""The preamble's words in every generated file."""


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


def template_root() -> Path:
    """The folder of the templates: ``rrpgen/templates/`` in an installed package (the wheel maps
    the repository's ``templates/`` there), else ``templates/`` beside the package in a checkout."""
    installed = Path(str(resources.files("rrpgen"))) / "templates"
    return installed if installed.is_dir() else Path(__file__).resolve().parents[2] / "templates"


def templates(folder: str) -> jinja2.Environment:
    """The templates of one back end (``templates/<folder>/``): strict about undefined names, no
    escaping, block tags taking their own lines."""
    source = template_root() / folder
    return jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: (source / name).read_text(encoding="utf-8")),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )


def context(kernels: Kernels, text_hash: str, literal: Callable[[float], str]) -> dict:
    """The template values every back end has: the robot's name, joints, derivation method, the
    runtime parameters and their spec values, the inertial parameters π and the base parameters
    (name and "(column, coefficient), ..." of each), the rrpgen version, the spec's hash and the
    preamble's note; numbers written by the back end's ``literal``."""
    return {
        "name": kernels.name,
        "n": kernels.n,
        "joint_names": kernels.joint_names,
        "frame_names": kernels.frame_names,
        "method": kernels.method,
        "runtime_names": kernels.runtime_names,
        "runtime_values": [literal(v) for v in kernels.runtime_values],
        "parameter_names": kernels.parameter_names,
        "parameter_values": [literal(v) for v in kernels.parameter_values],
        "base_parameters": [(name, ", ".join(f"({k}, {literal(v)})" for k, v in enumerate(row) if v != 0))
                            for name, row in zip(kernels.base_parameter_names, kernels.base_parameter_map)],
        "version": __version__,
        "text_hash": text_hash,
        "note": GENERATED_NOTE,
    }
