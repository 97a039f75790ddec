"""What one call from Python costs over its C kernel.

For each arm (default rrp and panda) and each single-result kernel, it times, interleaved in
rounds so that the machine's drift hits them alike:

- **C kernel**: the scalar C function itself, called in a loop from C (a harness compiled from the
  module's own ``<name>.c`` with the extension's flags and loaded with ctypes);
- **call**: ``module.M(q)`` etc. from Python on float64 arrays of shape (n,), the result a new array
  (or one the function returned before that nothing refers to any more);
- **call, out=**: the same with a preallocated ``out=``, which allocates nothing;
- **general path**: the Python path that batches, conversions and errors take (``module._GENERAL``);
- **Python's floor**: ``len(q)``, the cost of calling a builtin that does nothing from the same loop.

Overhead = call - C kernel: argument checks, the result array and Python's own call (which the
floor measures).  Times are the median over rounds of the best of a few timeit-style loops.
Timings are never asserted.

Run from the repository root::

    python benchmarks/call_overhead.py                 # rrp and panda
    python benchmarks/call_overhead.py --arms puma560 --rounds 15
    python benchmarks/call_overhead.py --quick         # a smoke test
"""

from __future__ import annotations

import argparse
import ctypes
import inspect
import shlex
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import timeit
from pathlib import Path

from arms import find_specs, table

import numpy as np

import rrpgen
from rrpgen.backends.c.build import DEFAULT_OPTIMIZATION, compile_flags, machine_flags

KERNELS = ("g", "M", "C", "inverse_dynamics", "forward_dynamics", "jacobian", "forward_kinematics")
"""The kernels timed: each returns one array (energies return floats, ``terms`` a tuple)."""

HARNESS = """
#include <time.h>
#include "{name}.h"

static double seconds(void)
{{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}}
{functions}
"""

TIMED = """
double time_{kernel}(long calls, const double *state, double *out)
{{
    double inputs[3][{n}], start;
    long k;
    int i, j;
    for (i = 0; i < 3; ++i) {{
        for (j = 0; j < {n}; ++j) {{
            inputs[i][j] = state[j];
        }}
    }}
    start = seconds();
    for (k = 0; k < calls; ++k) {{
        inputs[0][0] += 1e-12; /* a new state each call: nothing to hoist out of the loop */
        {symbol}({arguments}out);
    }}
    return (seconds() - start) / calls * 1e9;
}}
"""


def state_arguments(function) -> list[str]:
    """The names of ``function``'s state arguments (q, qd, ...): those before its keywords."""
    return [p.name for p in inspect.signature(function).parameters.values() if p.kind is p.POSITIONAL_OR_KEYWORD]


def harness(module, kernels: list[str], folder: Path) -> ctypes.CDLL:
    """The module's ``<name>.c`` and a timing loop per kernel, compiled as the extension is."""
    source = Path(module.__file__).parent
    name = source.name
    functions = []
    for kernel in kernels:
        inputs = len(state_arguments(getattr(module, kernel)))
        functions.append(TIMED.format(kernel=kernel, n=module.n, symbol=f"{name}_{kernel}",
                                      arguments="".join(f"inputs[{i}], " for i in range(inputs))))
    (folder / "harness.c").write_text(HARNESS.format(name=name, functions="".join(functions)))
    library = folder / "harness.so"
    compiler = shlex.split(sysconfig.get_config_var("CC") or "cc")
    subprocess.run([*compiler, *compile_flags(DEFAULT_OPTIMIZATION, False), "-Wno-error", "-D_POSIX_C_SOURCE=199309L",
                    "-shared", "-fPIC", "-I", str(source), "-o", str(library), str(folder / "harness.c"),
                    str(source / f"{name}.c"), "-lm"], check=True)
    return ctypes.CDLL(str(library))


def best(statement: str, names: dict, number: int, repeat: int = 3) -> float:
    """ns per call: the best of ``repeat`` loops of ``number`` runs of ``statement`` (Python source,
    so that the call is spelled as a user's would be, in ``names``)."""
    return min(timeit.repeat(statement, globals=names, number=number, repeat=repeat)) / number * 1e9


def measure(name: str, path: Path, rounds: int, number: int) -> list[list[str]]:
    module = rrpgen.build(path)
    kernels = [k for k in KERNELS if hasattr(module, k)]
    rng = np.random.default_rng(0)
    state = rng.uniform(-1, 1, module.n)
    general = {f.__name__: f for f in module._GENERAL}
    with tempfile.TemporaryDirectory() as folder:
        lib = harness(module, kernels, Path(folder))
        times: dict[tuple[str, str], list[float]] = {}
        pointer = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
        for _ in range(rounds):
            times.setdefault(("", "floor"), []).append(best("len(q0)", {"q0": state.copy()}, number))
            for kernel in kernels:
                function = getattr(module, kernel)
                count = len(state_arguments(function))
                names = {"f": function, "general": general[kernel], **{f"x{i}": state.copy() for i in range(count)}}
                names["out"] = np.empty_like(function(*(names[f"x{i}"] for i in range(count))))
                arguments = ", ".join(f"x{i}" for i in range(count))
                timed = getattr(lib, f"time_{kernel}")
                timed.restype = ctypes.c_double
                timed.argtypes = [ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]
                times.setdefault((kernel, "c"), []).append(
                    min(timed(number, pointer(state), pointer(names["out"])) for _ in range(3)))
                times.setdefault((kernel, "call"), []).append(best(f"f({arguments})", names, number))
                times.setdefault((kernel, "out"), []).append(best(f"f({arguments}, out=out)", names, number))
                times.setdefault((kernel, "general"), []).append(best(f"general({arguments})", names, max(number // 10, 1)))
    median = {key: statistics.median(value) for key, value in times.items()}
    floor = median["", "floor"]
    rows = []
    for kernel in kernels:
        c, call, out, path_ = (median[kernel, kind] for kind in ("c", "call", "out", "general"))
        rows.append([name, kernel, f"{c:.1f}", f"{call:.1f}", f"{out:.1f}", f"{path_:.0f}",
                     f"{call - c:.1f}", f"{out - c:.1f}", f"{floor:.1f}"])
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", nargs="+", help="arms in examples/ or spec/URDF paths (default: rrp panda)")
    parser.add_argument("--rounds", type=int, default=9, help="interleaved rounds (default 9)")
    parser.add_argument("--number", type=int, default=100_000, help="calls in each timed loop (default 100,000)")
    parser.add_argument("--quick", action="store_true", help="a smoke test: rrp, 2 rounds of 2,000 calls")
    args = parser.parse_args(argv)
    if args.quick:
        args.arms, args.rounds, args.number = args.arms or ["rrp"], 2, 2000
    specs, notes = find_specs(args.arms, ("rrp", "panda"))
    rows = [row for name, path in specs for row in measure(name, path, args.rounds, args.number)]
    print(f"# One call from Python against its C kernel (ns, median of {args.rounds} rounds; Python {sys.version.split()[0]}, "
          f"numpy {np.__version__}, flags {' '.join(machine_flags()[0]) or 'none'})\n")
    print(table(["arm", "kernel", "C kernel", "call", "call, out=", "general path", "call - C", "out= - C",
                 "Python's floor"], rows, text_columns=2))
    print("\ncall: module.f(q, ...) on float64 arrays of shape (n,); out=: the same into a preallocated array; "
          "general path: module._GENERAL's Python function; Python's floor: len(q) in the same loop.")
    for note in notes:
        print(f"note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
