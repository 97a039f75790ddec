"""What the array back ends (JAX and PyTorch) share: the printer of kernel expressions as Python
over an array namespace (``jnp.sin``, ``torch.sin``), and the layout of each generated function.

Every input array is unpacked once at the top of a function into one local name per entry
(``q_0, q_1, q_2``), so that a kernel's temps, one ``x12 = ...`` line each, are scalar (JAX) or
elementwise over a batch (PyTorch) operations, the C kernel's operations in the same order.  A
function or power of numbers alone is printed as its value, so that no call ever receives a bare
Python float.  Output is deterministic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy
from sympy.printing.pycode import PythonCodePrinter

from ..kernels.optimize import Kernel, Kernels
from .common import PythonPrinting, of_inputs, python_literal, trigonometric_arguments

CORIOLIS = "columns"
"""The form of C the array back ends take (``derive.dynamics.CORIOLIS_FORMS``): Newton-Euler's
columns even where half the rate derivatives has fewer operations.  Compiled, the columns run
faster (the Panda at 10⁴ states: ``jax.jit(jax.vmap(C))`` 3.5-4.5 against 6.7-9.9 ms, its jit 4.1-4.4
against 6.8-8.1 s; ``torch.compile`` 12.5 against 21.7 ms), as they do on a 12-joint chain with a
third fewer operations in the other form; XLA and Inductor keep the other form's world-frame
temporaries, which every entry reads, live across all of C's loops."""

CALLS = {"sin": "sin", "cos": "cos", "sign": "sign", "Abs": "abs", "tan": "tan", "exp": "exp", "log": "log"}
"""The array namespace's function for each sympy function a kernel may hold (sin, cos and sign occur today)."""


def local_name(text: str) -> str:
    """The local name of an input entry spelled ``q[2]`` in the kernels: ``q_2``."""
    array, index = text.rstrip("]").split("[")
    return f"{array}_{index}"


class ArrayPrinter(PythonPrinting, PythonCodePrinter):
    """Python over the array namespace ``module`` (``jnp``, ``torch``): inputs by their local names
    (``q_0``), exact float literals (``repr``), integer powers as products, NaN and infinity as
    ``math.nan`` and ``math.inf``, a function or power of numbers alone as its value.  Products
    and powers are written as the C back end writes them; ``calls`` names the package's own
    function for some sympy functions (sympy name → Python call); the sine and cosine of the k-th
    angle of ``table`` are the locals ``sine_k`` and ``cosine_k``."""

    nan, inf = "math.nan", "math.inf"

    def __init__(self, names: dict[sympy.Symbol, str], module: str, calls: dict[str, str] | None = None,
                 table: tuple[sympy.Expr, ...] = ()):
        super().__init__({"strict": False})
        self.names = {symbol: local_name(text) for symbol, text in names.items()}
        self.backend = module
        self.calls = {function: f"{module}.{name}" for function, name in CALLS.items()} | (calls or {})
        self.sqrt, self.power = f"{module}.sqrt", f"{module}.pow" if module == "torch" else f"{module}.power"
        self.table = {angle: k for k, angle in enumerate(table)}

    def _print(self, expr, **kwargs) -> str:
        if isinstance(expr, (sympy.sin, sympy.cos)) and expr.args[0] in self.table:
            return f"{'sine' if isinstance(expr, sympy.sin) else 'cosine'}_{self.table[expr.args[0]]}"
        if isinstance(expr, (sympy.Function, sympy.Pow)) and not expr.free_symbols:
            return self.literal(float(expr))
        return super()._print(expr, **kwargs)


def literal(value: float) -> str:
    """A Python float literal that reads back as exactly ``value`` (``math.nan``, ``math.inf`` if not finite)."""
    return python_literal(value, ArrayPrinter.nan, ArrayPrinter.inf)


@dataclass(frozen=True)
class Output:
    """One result of a function: its name, its kind (``catalogue.RESULT_KINDS``), its array shape
    and its entries in row-major order."""

    name: str
    kind: str
    shape: tuple[int, ...]
    entries: tuple[str, ...]

    @property
    def rows(self) -> list[tuple[str, ...]]:
        """The entries in rows of the last axis's length (one row for a vector or a scalar)."""
        width = self.shape[-1] if self.shape else 1
        return [self.entries[k:k + width] for k in range(0, len(self.entries), width)]


@dataclass(frozen=True)
class Function:
    """What a template needs of one kernel: names, the unpacking of each input, shapes and the printed body."""

    name: str
    inputs: tuple[str, ...]
    unpack: tuple[tuple[str, tuple[str, ...]], ...]
    outputs: tuple[Output, ...]
    doc: str
    temps: tuple[tuple[str, str], ...]
    ops: int
    angles: tuple[str, ...] = ()  # the angles of sine_k and cosine_k, printed, where the function has a table

    @property
    def table(self) -> list[str]:
        """The names of the sines, then the cosines, of ``angles``."""
        return [f"{name}_{k}" for name in ("sine", "cosine") for k in range(len(self.angles))]

    @property
    def signature(self) -> str:
        outputs = ", ".join(f"{o.name} {o.shape}" for o in self.outputs)
        return f"{self.name}({', '.join(self.inputs)}) -> {outputs}"


def functions(kernels: Kernels, module: str, calls: dict[str, str] | None = None, table: bool = False) -> list[Function]:
    """The layout of every kernel, its expressions printed over the namespace ``module`` (and the
    package's own functions ``calls``, as ``ArrayPrinter``'s); with ``table``, each function with
    more than one distinct result that is not a number reads the sines and cosines of the angles
    that its inputs alone give from a table (``angles``)."""
    return [_function(kernels, kernel, module, calls, table) for kernel in kernels.kernels]


def _function(kernels: Kernels, kernel: Kernel, module: str, calls: dict[str, str] | None, table: bool) -> Function:
    plain = ArrayPrinter(kernels.input_names, module, calls)
    listed: tuple[sympy.Expr, ...] = ()
    if table and len({r for r in map(sympy.sympify, kernel.results) if not r.is_number}) > 1:
        expressions = [sympy.sympify(e) for e in (*(e for _, e in kernel.temps), *kernel.results)]
        listed = tuple(sorted((a for a in trigonometric_arguments(expressions) if of_inputs(kernels, a)), key=plain.doprint))
    printer = ArrayPrinter(kernels.input_names, module, calls, listed)
    kinds = kernel.shape if isinstance(kernel.shape, tuple) else (kernel.shape,)
    names = kernel.part_names if isinstance(kernel.shape, tuple) else (kernel.output,)
    if len(names) != len(kinds):
        raise ValueError(f"kernel {kernel.name}: {len(kinds)} results but {len(names)} part names")
    results = [printer.doprint(expr) for expr in kernel.results]
    outputs, start = [], 0
    for name, kind in zip(names, kinds):
        shape = kernels.shape(kind)
        size = math.prod(shape)
        outputs.append(Output(name, kind, shape, tuple(results[start:start + size])))
        start += size
    inputs = (*kernel.inputs, *("params",) * bool(kernels.runtime_names))
    unpack = tuple((label, tuple(f"{label}_{k}" for k in range(kernels.size(label)))) for label in inputs)
    return Function(
        name=kernel.name,
        inputs=inputs,
        unpack=unpack,
        outputs=tuple(outputs),
        doc=kernel.doc,
        temps=tuple((symbol.name, printer.doprint(expr)) for symbol, expr in kernel.temps),
        ops=kernel.ops,
        angles=tuple(plain.doprint(angle) for angle in listed),
    )
