"""Emit (the CasADi back end): ``Kernels`` → the files of the Python package ``<name>_casadi/``.

The package needs only casadi: every kernel becomes a ``casadi.Function`` of the same name, built
at import on ``casadi.SX`` symbols from the kernel's temps, one ``x12 = ...`` line each, so it
performs the operations the C kernel performs, in the same order (less the few that casadi's
on-the-fly simplification drops, such as ``(a + b) - b`` → ``a``).  Expressions are printed here,
in Python, by ``CasadiPrinter`` (a ``PythonCodePrinter``); the jinja2 templates in
``templates/casadi/`` only lay out structure.  Output is deterministic, with the same preamble as
the C back end's (the spec's hash, the rrpgen version, "generated: do not edit").

Shapes (rows x columns; inputs are column vectors ``q``, ``qd``, ``qdd``, ``tau`` of n entries and
``params`` of the runtime parameters when the build has any): M, C and the other matrices n x n,
vectors n x 1, energies 1 x 1, the tool pose 4 x 4, the link poses (n + 1) 4 x 4 matrices stacked
into 4(n + 1) x 4 (rows 4k to 4k + 3 are pose k), the Jacobian 6 x n, J-dot qd 6 x 1, regressors n x p.
A kernel with several results (``terms``, the derivatives) has one output per result.  On a
floating base the package has ``integrate(q, v, dt)`` and ``difference(q0, q1)`` as casadi Functions
too, Pinocchio's (the same arithmetic as the C module's package, ``configuration``).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy.printing.pycode import PythonCodePrinter

from ...kernels.optimize import Kernel, Kernels
from .. import configuration
from ..common import PythonPrinting, context, exported, python_literal, templates

CALLS = {"sin": "ca.sin", "cos": "ca.cos", "sign": "ca.sign", "Abs": "ca.fabs", "tan": "ca.tan", "exp": "ca.exp",
         "log": "ca.log"}
"""The casadi function for each sympy function a kernel may hold (sin, cos and sign occur today)."""


class CasadiPrinter(PythonPrinting, PythonCodePrinter):
    """Python over casadi for kernel expressions: inputs as elements of the SX input vectors (``q[0]``),
    exact float literals (``repr``), integer powers as products, NaN as ``_NAN`` (the package's
    ``float("nan")``: casadi has no ``nan`` constant), infinity as ``ca.inf``.

    Products and powers are written as the C back end writes them, so that casadi records the
    same operations in the same order."""

    sqrt, power = "ca.sqrt", "ca.power"
    calls, nan, inf, backend = CALLS, "_NAN", "ca.inf", "CasADi"

    def __init__(self, names: dict[sympy.Symbol, str]):
        super().__init__({"strict": False})
        self.names = names


def literal(value: float) -> str:
    """A Python float literal that reads back as exactly ``value`` (``_NAN``, ``ca.inf`` if not finite)."""
    return python_literal(value, CasadiPrinter.nan, CasadiPrinter.inf)


@dataclass(frozen=True)
class Output:
    """One result of a function: its name, its matrix shape and its entries printed row by row."""

    name: str
    rows: int
    columns: int
    entries: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Function:
    """What the template needs of one kernel: names, shapes and the printed body."""

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[Output, ...]
    doc: str
    temps: tuple[tuple[str, str], ...]
    ops: int

    @property
    def signature(self) -> str:
        outputs = ", ".join(f"{o.name} ({o.rows}x{o.columns})" for o in self.outputs)
        return f"{self.name}({', '.join(self.inputs)}) -> {outputs}"


def package_name(kernels: Kernels) -> str:
    """The name of the package folder and of its import: ``<name>_casadi``."""
    return f"{kernels.name}_casadi"


def emit(kernels: Kernels, text_hash: str) -> dict[str, str]:
    """Render the files of the package ``<name>_casadi/`` (file name → text)."""
    functions = [_function(kernels, kernel) for kernel in kernels.kernels]
    values = context(kernels, text_hash, literal) | {
        "package": package_name(kernels),
        "functions": functions,
        "exported": exported(kernels, [f.name for f in functions] + ["integrate", "difference"] * kernels.floating),
        "configuration": configuration.source("casadi") if kernels.floating else "",
    }
    environment = templates("casadi")
    return {"__init__.py": environment.get_template("__init__.py.jinja").render(values)}


def _function(kernels: Kernels, kernel: Kernel) -> Function:
    printer = CasadiPrinter(kernels.input_names)
    kinds = kernel.shape if isinstance(kernel.shape, tuple) else (kernel.shape,)
    names = kernel.part_names if isinstance(kernel.shape, tuple) else (kernel.output,)
    if len(names) != len(kinds):
        raise ValueError(f"kernel {kernel.name}: {len(kinds)} results but {len(names)} part names")
    results = [printer.doprint(expr) for expr in kernel.results]
    outputs, start = [], 0
    for name, kind in zip(names, kinds):
        rows, columns = _shape(kernels, kind)
        entries = tuple(tuple(results[start + r * columns: start + (r + 1) * columns]) for r in range(rows))
        outputs.append(Output(name, rows, columns, entries))
        start += rows * columns
    return Function(
        name=kernel.name,
        inputs=(*kernel.inputs, *("params",) * bool(kernels.runtime_names)),
        outputs=tuple(outputs),
        doc=kernel.doc,
        temps=tuple((symbol.name, printer.doprint(expr)) for symbol, expr in kernel.temps),
        ops=kernel.ops,
    )


def _shape(kernels: Kernels, kind: str) -> tuple[int, int]:
    """The matrix (rows, columns) of one result of ``kind``: a scalar 1 x 1, a vector a column, a
    stack of poses (bodies + 1) 4 x 4 blocks one above another."""
    shape = kernels.shape(kind)
    if len(shape) < 2:
        return (shape[0] if shape else 1), 1
    return (shape[0] * shape[1], shape[2]) if len(shape) == 3 else shape
