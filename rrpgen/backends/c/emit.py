"""Emit (the C back end): ``Kernels`` → ``Sources`` (C99 header and source, Python wrapper
and its fast path, cffi cdef).

Expressions are printed in Python by ``printer`` (``KernelPrinter``, ``LanePrinter`` for the SIMD lanes); the jinja2
templates in ``templates/c/`` only lay out structure.  Output is deterministic: no timestamps, fixed
temp names, kernels in a fixed order; the preamble names the spec's hash and the rrpgen version.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy

from ...kernels.catalogue import KERNEL_SPECS
from ...kernels.optimize import Kernel, Kernels
from ..common import context, templates
from .printer import KernelPrinter, LanePrinter, literal


@dataclass(frozen=True)
class Unit:
    """A translation unit the extension is compiled from: some kernels of one option group, their
    functions of ``<name>.c`` followed by their batches of ``<name>_simd.c`` (each rendered by the
    same template with those kernels alone) beside a ``<name>.h`` that declares them alone; or the
    fast path ``<name>_python.c`` with the whole header.  Its object depends on nothing else, so it
    is cached by content (``build.compile_units``), and the units of one group are the same
    whichever other groups a build has."""

    filename: str
    text: str
    header: str
    simd: str = ""  # appended where the compiler takes SIMD_FLAGS (the kernels' SIMD batches)

    def source(self, simd: bool) -> str:
        """The unit's text, with its SIMD batches if ``simd``."""
        return self.text + self.simd if simd else self.text


@dataclass(frozen=True)
class Sources:
    """The text of every generated file, keyed by file name, the cffi declarations and the units
    the extension is compiled from."""

    name: str
    files: dict[str, str]
    cdef: str
    units: tuple[Unit, ...]

    @property
    def extension(self) -> str:
        """The cffi extension: every function, batches and conversions."""
        return f"_{self.name}"

    @property
    def fast_extension(self) -> str:
        """The CPython extension of the single-state fast path."""
        return f"_{self.name}_fast"


@dataclass(frozen=True)
class Function:
    """What the templates need of one kernel: its C signature pieces and printed body."""

    name: str
    symbol: str
    inputs: tuple[str, ...]
    output: str
    size: int
    shape: tuple[int, ...]
    parts: tuple[tuple[int, ...], ...]  # the shapes of the results, one after another in the output; () for one
    doc: str
    unused: tuple[str, ...]
    temps: tuple[tuple[str, str], ...]
    results: tuple[str, ...]
    ops: int
    runtime: bool  # takes the runtime parameters in ``params``
    simd_inputs: tuple[str, ...]  # the arrays the SIMD block transposes (used inputs, then "params" if used)
    simd_temps: tuple[tuple[str, str], ...]  # the body again, on one lane of the structure-of-arrays buffers
    simd_results: tuple[str, ...]
    simd_check: str  # per lane: <= RRPGEN_TRIG_BOUND iff every input is finite and the trig arguments in range
    simd_doubles: int  # doubles per lane in the SIMD block's buffers (inputs, output and its transpose)
    cost: float  # estimated ns per state in a SIMD batch (COST_MODEL), which sets the default threads
    angles: tuple[str, ...]  # the angles whose sines and cosines the scalar kernel computes together
    angle_slots: int  # their table's length, a multiple of ANGLE_LANES

    @property
    def docstring(self) -> str:
        """The Python docstring, after a text signature line that ``inspect.signature`` reads."""
        keywords = ("params=None, " if self.runtime else "") + "out=None, threads=None"
        doc = self.doc
        if self.runtime:
            doc += " ``params``: the runtime parameters (parameter_names), shape (p,) or (N, p); default parameter_values."
        if self.parts:
            doc += (f"\n\nReturns the {len(self.parts)} results, for a batch as views of one float64 array of shape "
                    f"(N, {self.shape[0]}), which is what ``out=`` takes (shape ({self.shape[0]},) for one state).")
        return f"{self.name}($robot, {', '.join(self.inputs)}, *, {keywords})\n--\n\n{doc}"

    @property
    def c_doc(self) -> str:
        """``docstring`` as a C string literal (ASCII; other bytes as octal escapes)."""
        out = []
        for byte in self.docstring.encode("utf-8"):
            char = chr(byte)
            if char in '"\\':
                out.append("\\" + char)
            elif char == "\n":
                out.append("\\n")
            elif 32 <= byte < 127:
                out.append(char)
            else:
                out.append(f"\\{byte:03o}")
        return '"' + "".join(out) + '"'

    @property
    def part_slices(self) -> list[tuple[tuple[int, ...], int, int]]:
        """(shape, offset, size) of each result in the output array of a kernel with parts."""
        slices, offset = [], 0
        for shape in self.parts:
            size = 1
            for extent in shape:
                size *= extent
            slices.append((shape, offset, size))
            offset += size
        return slices

    @property
    def signature(self) -> str:
        arguments = ", ".join(f"const double *{name}" for name in (*self.inputs, *("params",) * self.runtime))
        return f"void {self.symbol}({arguments}, double *{self.output})"

    @property
    def batch_signature(self) -> str:
        arguments = ", ".join([*(f"const double *{name}" for name in self.inputs),
                               *("const double *params", "size_t params_step") * self.runtime])
        return f"void {self.symbol}_batch(size_t count, {arguments}, double *{self.output})"


COST_MODEL = (0.050, 4.6, 1.1)
"""ns per state of a SIMD batch ≈ a × ops + b × sin/cos arguments + c × output doubles: the least
squares fit of ``benchmarks/throughput.py`` (M, C, g, ID, FD of random arms, n = 3 .. 20, one
AVX-512 core; median error 9 %, 90th percentile 29 %)."""

ANGLE_TABLE = 4
"""A scalar kernel with at least this many sin/cos arguments computes them all at once (``rrpgen_sincos``
over a table padded to a multiple of ``ANGLE_LANES``, which the compiler vectorizes); one with fewer
calls libm's, which the compiler fuses into ``sincos``.  Measured on the Panda's 7 angles with
AVX2: 54 ns for the table against 106 ns for libm; the two are even at 3 angles."""

ANGLE_LANES = 4
"""The table of angles is padded to a multiple of this many (AVX2's doubles a vector), so that its
loop vectorizes without a remainder."""

UNIT_PARTS = 4
"""Units per option group at most (and no more than the group has kernels), of about equal size:
enough to keep the cores busy, few because each SIMD unit parses the vector intrinsics' headers
(0.25 to 0.5 s of compiler time at any optimisation level)."""

UNIT_OPS = 1500
"""Operations a unit of a group holds at least (where the group has them), so that a small robot's
group is one unit whose compile is not mostly the headers': a group of ``k`` operations is split
into ``min(UNIT_PARTS, ceil(k / UNIT_OPS))`` units."""


def emit(kernels: Kernels, text_hash: str) -> Sources:
    """Render the C header, the portable C source, its SIMD batches and the Python wrapper of
    ``kernels``, and the translation units of the extension: the kernels of each option group
    (``KernelSpec.group``) in up to ``UNIT_PARTS`` units of at least ``UNIT_OPS`` operations, then
    the fast path."""
    functions = [_function(kernels, kernel) for kernel in kernels.kernels]
    values = context(kernels, text_hash, literal) | {"functions": functions}
    environment = templates("c")
    header, source, simd, python = (environment.get_template(f"robot{suffix}.jinja")
                                    for suffix in (".h", ".c", "_simd.c", "_python.c"))
    name = kernels.name
    files = {
        f"{name}.h": header.render(values),
        f"{name}.c": source.render(values),
        f"{name}_simd.c": simd.render(values),
        f"{name}_python.c": python.render(values),
        "__init__.py": environment.get_template("__init__.py.jinja").render(values),
    }
    groups = {spec.name: spec.group for spec in KERNEL_SPECS}
    units = []
    for group in dict.fromkeys(groups[f.name] for f in functions):
        members = [f for f in functions if groups[f.name] == group]
        sizes = [f.ops for f in members]
        parts = _parts(sizes, min(UNIT_PARTS, max(1, math.ceil(sum(sizes) / UNIT_OPS))))
        for part in range(max(parts) + 1):
            alone = values | {"functions": [f for f, p in zip(members, parts) if p == part]}
            declarations = "#include <stddef.h>\n" + "".join(f"{f.signature};\n{f.batch_signature};\n"
                                                           for f in alone["functions"])
            units.append(Unit(f"{name}_{group or 'dynamics'}{part}.c", source.render(alone), declarations,
                              simd.render(alone)))
    units.sort(key=lambda unit: -len(unit.text))  # the longest compile first
    units.append(Unit(f"{name}_python.c", files[f"{name}_python.c"], files[f"{name}.h"]))
    cdef = "\n".join(f"{f.signature};\n{f.batch_signature};" for f in functions) + "\n"
    return Sources(name, files, cdef, tuple(units))


def _parts(sizes: list[int], count: int) -> list[int]:
    """The part of each size, in at most ``count`` parts of about equal sums (largest first, each to
    the smallest part so far; ties to the lower part, so the result is deterministic)."""
    totals = [0] * min(count, len(sizes))
    parts = [0] * len(sizes)
    for index in sorted(range(len(sizes)), key=lambda i: (-sizes[i], i)):
        part = min(range(len(totals)), key=lambda k: (totals[k], k))
        parts[index] = part
        totals[part] += sizes[index]
    return parts


def _function(kernels: Kernels, kernel: Kernel) -> Function:
    plain = KernelPrinter(kernels.input_names)
    used = {name.split("[")[0] for e in [*(e for _, e in kernel.temps), *kernel.results]
            for name in (kernels.input_names.get(s, "") for s in sympy.sympify(e).free_symbols) if name}
    calls = {call.args[0] for e in [*(e for _, e in kernel.temps), *kernel.results]
             for call in sympy.sympify(e).atoms(sympy.sin, sympy.cos)}
    angles = sorted(calls, key=plain.doprint)
    table = tuple(angle for angle in angles if angle.free_symbols <= kernels.input_names.keys())
    table = table if len(table) >= ANGLE_TABLE else ()
    printer = KernelPrinter(kernels.input_names, table)
    temps = tuple((symbol.name, printer.doprint(expr)) for symbol, expr in kernel.temps)
    results = tuple(printer.doprint(expr) for expr in kernel.results)
    arrays = tuple(name for name in (*kernel.inputs, *("params",) * bool(kernels.runtime_names)) if name in used)
    lane = LanePrinter(kernels.input_names, arrays)
    angle_names = {plain.doprint(angle) for angle in angles}
    finite = [symbol for symbol, name in sorted(kernels.input_names.items(), key=lambda item: _input_order(item[1]))
              if name.split("[")[0] in arrays and name not in angle_names]
    check = ([f"fabs({lane.doprint(angle)})" for angle in angles]
             + [f"0.0*({' + '.join(lane.doprint(x) for x in finite)})"] * bool(finite))
    return Function(
        name=kernel.name,
        symbol=f"{kernels.name}_{kernel.name}",
        inputs=kernel.inputs,
        output=kernel.output,
        size=len(kernel.results),
        shape=(len(kernel.results),) if isinstance(kernel.shape, tuple) else kernels.shape(kernel.shape),
        parts=tuple(kernels.shape(kind) for kind in kernel.shape) if isinstance(kernel.shape, tuple) else (),
        doc=kernel.doc,
        unused=tuple(name for name in (*kernel.inputs, *("params",) * bool(kernels.runtime_names)) if name not in used),
        temps=temps,
        results=results,
        ops=kernel.ops,
        runtime=bool(kernels.runtime_names),
        simd_inputs=arrays,
        simd_temps=tuple((symbol.name, lane.doprint(expr)) for symbol, expr in kernel.temps),
        simd_results=tuple(lane.doprint(expr) for expr in kernel.results),
        simd_check=" + ".join(check) or "0.0",
        simd_doubles=2 * len(results) + sum(len(kernels.runtime_names) if name == "params" else kernels.n for name in arrays),
        cost=round(sum(c * x for c, x in zip(COST_MODEL, (kernel.ops, len(angles), len(results)))), 1),
        angles=tuple(plain.doprint(angle) for angle in table),
        angle_slots=-(-len(table) // ANGLE_LANES) * ANGLE_LANES,
    )


def _input_order(name: str) -> tuple[str, int]:
    array, index = name.rstrip("]").split("[")
    return array, int(index)
