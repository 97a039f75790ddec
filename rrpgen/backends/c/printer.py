"""C99 for kernel expressions: ``KernelPrinter`` for the scalar kernels, ``LanePrinter`` for one
lane of a SIMD block (inputs from the block's structure-of-arrays buffers, the block's own sin and
cos)."""

from __future__ import annotations

import sympy
from sympy.printing.c import C99CodePrinter

from ..common import ArithmeticPrinting


def literal(value: float) -> str:
    """A C double literal that reads back as exactly ``value``."""
    text = repr(value)
    return text if any(c in text for c in ".en") else text + ".0"


class KernelPrinter(ArithmeticPrinting, C99CodePrinter):
    """C99 for kernel expressions: inputs as array elements, exact float literals, powers as products;
    the sine and cosine of the k-th of ``angles`` as ``sine[k]`` and ``cosine[k]`` (the kernel's
    table of them, computed together).  ``printed`` collects the arrays it has printed elements of."""

    call_prefix, table_prefix, lane_index = "", "", ""  # of a sin/cos call, of the table's name; a lane

    def __init__(self, names: dict[sympy.Symbol, str], angles: tuple[sympy.Expr, ...] = ()):
        super().__init__({"strict": False})
        self.names = names
        self.arrays = {symbol: name.partition("[")[0] for symbol, name in names.items()}
        self.angles = {angle: k for k, angle in enumerate(angles)}
        self.printed: set[str] = set()

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        array = self.arrays.get(expr)
        if array is None:  # a temp of the kernel
            return expr.name
        self.printed.add(array)
        return self.names[expr]

    def _print_sin(self, expr: sympy.sin) -> str:
        return self._trigonometry(expr, "sin", "sine")

    def _print_cos(self, expr: sympy.cos) -> str:
        return self._trigonometry(expr, "cos", "cosine")

    def _trigonometry(self, expr: sympy.Expr, function: str, entries: str) -> str:
        """sin or cos of ``expr``'s argument: its entry of the table of angles, else a call."""
        k = self.angles.get(expr.args[0])
        if k is None:
            return f"{self.call_prefix}{function}({self._print(expr.args[0])})"
        self.printed.add(self.table_prefix + entries)
        return f"{self.table_prefix}{entries}[{k}]{self.lane_index}"

    @staticmethod
    def literal(value: float) -> str:
        return literal(value)

    def _print_NaN(self, expr) -> str:
        return "NAN"


class LanePrinter(KernelPrinter):
    """The same C on lane ``l`` of a SIMD block: an input element ``q[3]`` of one of ``arrays`` is
    ``soa_q[3][l]``; sin and cos are the block's vector ``rrpgen_sin`` and ``rrpgen_cos``, or, of the
    k-th of ``angles``, the block's table of them, ``soa_sine[k][l]`` and ``soa_cosine[k][l]``."""

    call_prefix, table_prefix, lane_index = "rrpgen_", "soa_", "[l]"

    def __init__(self, names: dict[sympy.Symbol, str], arrays: tuple[str, ...], angles: tuple[sympy.Expr, ...] = ()):
        lanes = {}
        for symbol, name in names.items():
            array, _, index = name.partition("[")
            lanes[symbol] = f"soa_{array}[{index}[l]" if array in arrays else name
        super().__init__(lanes, angles)
