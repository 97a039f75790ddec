"""The back ends' printers find their methods and precedences once per type of expression
(``rrpgen.backends.common``): what they print must be what sympy's own dispatch prints."""

from __future__ import annotations

import random

import pytest
import sympy
from sympy.printing.printer import Printer
from sympy.printing.str import StrPrinter

from rrpgen.backends.arrays import ArrayPrinter
from rrpgen.backends.common import ArithmeticPrinting
from rrpgen.backends.c.printer import KernelPrinter, LanePrinter
from rrpgen.backends.casadi.emit import CasadiPrinter

Q = sympy.symbols("q0:3", real=True)
TEMPS = sympy.symbols("x0:4", real=True)
NAMES = {symbol: f"q[{k}]" for k, symbol in enumerate(Q)}
COEFFICIENTS = (sympy.Integer(2), sympy.Integer(-1), sympy.Float(1.0), sympy.Float(-1.0), sympy.Float(0.25),
                sympy.Float(-3.5), sympy.Rational(1, 2), sympy.Rational(-2, 3), sympy.pi)


def expressions(count: int, seed: int) -> list[sympy.Expr]:
    """Random sums, products, powers, sines, cosines and signs of inputs and temps, with
    coefficients of every kind (negative, unit floats, rationals)."""
    rng = random.Random(seed)
    leaves = [*Q, *TEMPS]

    def build(depth: int) -> sympy.Expr:
        if depth == 0:
            return rng.choice(leaves)
        kind = rng.choice(("add", "mul", "pow", "sin", "cos", "sign", "scale"))
        if kind == "add":
            return sympy.Add(*[build(depth - 1) for _ in range(rng.randint(2, 4))])
        if kind == "mul":
            return sympy.Mul(*[build(depth - 1) for _ in range(rng.randint(2, 3))])
        if kind == "pow":
            return build(depth - 1) ** rng.choice((2, 3, -1, -2, sympy.S.Half, -sympy.S.Half))
        if kind == "scale":
            return rng.choice(COEFFICIENTS) * build(depth - 1)
        return {"sin": sympy.sin, "cos": sympy.cos, "sign": sympy.sign}[kind](build(depth - 1))

    return [build(rng.randint(1, 4)) for _ in range(count)]


PRINTERS = {
    "kernel": lambda: KernelPrinter(NAMES),
    "kernel with an angle table": lambda: KernelPrinter(NAMES, (Q[0], Q[2])),
    "lane": lambda: LanePrinter(NAMES, ("q",)),
    "jax": lambda: ArrayPrinter(NAMES, "jnp"),
    "torch": lambda: ArrayPrinter(NAMES, "torch"),
    "casadi": lambda: CasadiPrinter(NAMES),
}


@pytest.mark.parametrize("printer", PRINTERS)
def test_each_printer_prints_what_sympys_dispatch_prints(monkeypatch, printer):
    """The same text, node for node, as with sympy's ``Printer._print`` (the MRO searched at every
    node) and ``StrPrinter.parenthesize`` in their place; the C printers record the same arrays."""
    exprs = expressions(300, seed=1)
    fast = PRINTERS[printer]()
    texts = [fast.doprint(expr) for expr in exprs]
    monkeypatch.setattr(ArithmeticPrinting, "_print", lambda self, expr, **kwargs: Printer._print(self, expr, **kwargs))
    monkeypatch.setattr(ArithmeticPrinting, "parenthesize", StrPrinter.parenthesize)
    reference = PRINTERS[printer]()
    for expr, text in zip(exprs, texts):
        assert text == reference.doprint(expr), expr
    assert getattr(fast, "printed", None) == getattr(reference, "printed", None)


def test_what_cannot_be_printed_is_refused():
    with pytest.raises(TypeError, match="cannot print"):
        KernelPrinter(NAMES).doprint(sympy.Function("f")(Q[0]))
    with pytest.raises(TypeError, match="assignments"):
        KernelPrinter(NAMES).doprint(Q[0], assign_to="y")
