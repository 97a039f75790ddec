"""Generation cost of rrpgen: cold build time and operation counts, next to the peers' figures.

What it measures, for each example arm (``examples/*.yaml``):

- **Cold build time**: a fresh Python process with a fresh, empty ``RRPGEN_CACHE_DIR`` (a temp
  folder), so that the sympy import, sympy's caches and the rrpgen build cache are all cold.  It
  reports the wall time from spec file to importable module (``import rrpgen`` + every stage +
  importing the compiled module), rrpgen's own per-stage times (read, model, dynamics,
  optimize, emit, build = C compile), and the whole process's wall time (interpreter start
  included).  ``--repeat N`` runs N cold builds and quotes medians.
- **Peak memory** of the build (the child's maximum resident set, and the compiler processes'),
  the **C size** (bytes of the generated ``.c`` files), and a **warm rebuild**: the same robot
  built again with ``--regressor`` added (not for ``ARM+all``, which has it), whose package is new
  but whose unchanged kernels come from the object cache: its compile time, as a share of the cold
  build's (which lacks the regressor's kernels), and the C units it compiled.
- **Random chains** (``--random 10 15 20``: ``rrpgen.testing.random_arm``, standard DH) and the
  **growth exponent** of the cold build time with the number of joints (least squares of
  log time on log n over the random chains).
- **Operation counts** of M, C, g, inverse_dynamics, forward_dynamics as generated, counted twice:
  the numbers rrpgen reports (``Kernel.ops``), and an independent counter in this file that parses
  the generated C function bodies (binary ``+ - * /`` and math-function calls such as ``sin cos
  sqrt``; unary minus, signs of literals and plain copies count nothing).  The two should agree.

The tables put them next to the peers' figures from ``shared/reference/peers.md`` (SymPyBotics on
the Panda, a naive sympy Lagrange derivation on the PUMA 560) and next to the build targets
(``TARGETS``: the Panda cold, its symbolic stages, the Panda with every optional kernel, a 20-joint
chain and its peak memory, the warm rebuild), each with its verdict.  Timings are never asserted.

Run from the repository root::

    python benchmarks/generation.py                      # all example arms, median of 3 cold builds
    python benchmarks/generation.py --arms rrp panda panda+all twin_rrp --random 10 15 20 --repeat 1
    python benchmarks/generation.py --plot benchmarks/results/generation.png
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from arms import find_specs, table

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_ARMS = ("rrp", "puma560", "stanford", "panda", "panda+all", "ur5", "panda_urdf", "twin_rrp")
ALL_OPTIONS = {"derivatives": True, "regressor": True, "terms": True}
"""What an ``ARM+all`` build adds: every optional kernel."""
KERNELS = ("M", "C", "g", "inverse_dynamics", "forward_dynamics")
STAGES = ("read", "model", "dynamics", "optimize", "emit", "build")

# shared/reference/peers.md: SymPyBotics on the Panda (7R, modified DH), same op counter.
SYMPYBOTICS_PANDA = {"M": (1315, 1.8), "C": (9778, 19.7), "g": (226, 0.3), "inverse_dynamics": (798, 0.3)}
NAIVE_LAGRANGE_PUMA = (45.0, 10491)  # seconds, ops after CSE (D, Christoffel C, g)
PANDA_C_OPS = 3259
TARGETS = (  # (what, arm, measure, target, goal, unit): the build targets, medians of the cold builds
    ("Panda cold build, spec → module", "panda", "total", 5.0, 3.0, "s"),
    ("Panda symbolic stages (dynamics + optimize + emit)", "panda", "symbolic", 1.5, 0.5, "s"),
    ("Panda with every optional kernel, cold", "panda+all", "total", 15.0, 6.0, "s"),
    ("20-joint random chain, cold", "random20", "total", 30.0, 10.0, "s"),
    ("20-joint random chain, peak memory (build or compiler)", "random20", "peak", 2000.0, None, "MB"),
    ("Panda warm rebuild with --regressor / cold compile of the same", "panda", "warm_share", 0.40, None, ""),
)


# ----------------------------------------------------------------------------------------------
# Which specs
# ----------------------------------------------------------------------------------------------


# ----------------------------------------------------------------------------------------------
# An independent op counter over the generated C
# ----------------------------------------------------------------------------------------------

MATH_FUNCTIONS = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "log",
    "log10", "sqrt", "cbrt", "pow", "fabs", "hypot", "fmin", "fmax", "floor", "ceil",
}
_TOKEN = re.compile(
    r"\s*(?:"
    r"(?P<number>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"  # 1, 1.0, .5, 1e-05, 2.5E+10
    r"|(?P<name>[A-Za-z_]\w*)"
    r"|(?P<op>[-+*/])"
    r"|(?P<punct>[()\[\],])"
    r")"
)
_FUNCTION = re.compile(r"^(?:static RRPGEN_NOINLINE )?void\s+(\w+)\s*\(([^)]*)\)\s*\{(.*?)^\}", re.S | re.M)
_SECTION_CALL = re.compile(r"\w+_section\d+\([\w, ]*\)")
_ANGLE_TABLE = re.compile(r"double angle\[\d+\], sine\[\d+\], cosine\[\d+\];.*?cosine\[k\] = cos\(angle\[k\]\);\s*\}\s*\}",
                          re.S)
"""A kernel's table of sines and cosines, computed together at its top; each ``sine[k]`` and
``cosine[k]`` the body reads counts as the one sin or cos call it stands for."""


def tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    position = 0
    text = text.rstrip()
    while position < len(text):
        match = _TOKEN.match(text, position)
        if not match or match.end() == position:
            raise ValueError(f"cannot tokenize {text[position:position + 30]!r}")
        kind = match.lastgroup
        out.append((kind, match.group(kind)))
        position = match.end()
    return out


def count_expression(text: str) -> int:
    """Binary + - * / and math-function calls in one C expression."""
    count = 0
    previous: tuple[str, str] | None = None
    items = tokens(text)
    for index, (kind, value) in enumerate(items):
        if kind == "op":
            # Binary only after an operand: a number, a name, ')' or ']'.  After '(' ',' '=' another
            # operator or at the start it is a unary sign.
            if previous is not None and (previous[0] in ("number", "name") or previous[1] in (")", "]")):
                count += 1
        elif kind == "name" and index + 1 < len(items) and items[index + 1][1] == "(":
            if value not in MATH_FUNCTIONS:
                raise ValueError(f"unexpected call to {value!r} in {text[:60]!r}")
            count += 1
        previous = (kind, value)
    return count


def count_c_ops(c_source: str) -> dict[str, int]:
    """Ops of every non-batch function in a generated C file, keyed by C symbol; a long kernel's
    sections (``<symbol>_section<k>``) count as part of their kernel."""
    bodies: dict[str, str] = {}
    for match in _FUNCTION.finditer(c_source):
        symbol, body = match.group(1), match.group(3)
        if not symbol.endswith("_batch"):
            kernel = re.sub(r"_section\d+$", "", symbol)
            bodies[kernel] = bodies.get(kernel, "") + ";" + body
    counts: dict[str, int] = {}
    for symbol, body in bodies.items():
        body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
        body, tables = _ANGLE_TABLE.subn("", body)
        total = len(set(re.findall(r"\b(?:sine|cosine)\[\d+\]", body))) if tables else 0
        for statement in body.split(";"):
            statement = statement.strip()
            if not statement or statement.startswith(("(void)", "double w[")) or _SECTION_CALL.fullmatch(statement):
                continue
            if "=" not in statement:
                raise ValueError(f"unexpected statement in {symbol}: {statement[:60]!r}")
            total += count_expression(statement.split("=", 1)[1])
        counts[symbol] = total
    return counts


def _self_test() -> None:
    """The counter on tricky cases (run with every benchmark; cheap)."""
    cases = {
        "-x0": 0, "x0": 0, "1e-05*x1": 1, "-1.5e-05*x1 - 2.0": 2, "(-x0 + x1)*-x2": 2,
        "sin(q[0])": 1, "-cos(-q[1])*x3": 2, "1.0/sqrt(x4)": 2, "x5*x5*x5": 2,
        "pow(x0, -2.5e+1)": 1, "x1 - -x2": 1, "2.0e-3 - x6/(x7*x8)": 3,
    }
    for text, expected in cases.items():
        got = count_expression(text)
        if got != expected:
            raise SystemExit(f"op counter self-test failed on {text!r}: {got} != {expected}")


# ----------------------------------------------------------------------------------------------
# One cold build, in a child process
# ----------------------------------------------------------------------------------------------

def child(spec_path: str, method: str, everything: bool) -> None:
    """Run in a fresh process with an empty cache: build, import, rebuild with one option more
    (the object cache warm), print one JSON line."""
    import resource

    start = time.perf_counter()
    import sympy  # noqa: F401  (the first import of sympy is part of a cold build)

    sympy_import = time.perf_counter() - start
    import rrpgen
    from rrpgen.compiler import Options, build

    imported = time.perf_counter() - start
    options = Options(method=method, **(ALL_OPTIONS if everything else {}))
    result = build(spec_path, options, force=True)
    built = time.perf_counter() - start
    module = rrpgen.build(spec_path, method=method, **(ALL_OPTIONS if everything else {}))  # a cache hit
    module.M([0.0] * module.n)
    total = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    compiler_peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    warm = None if everything else build(spec_path, Options(method=method, regressor=True))
    warm_cold = cold_compile(warm) if warm else None
    c_files = list(Path(result.package).glob("*.c"))
    c_file = Path(result.package) / f"{result.robot.name}.c"
    print("RESULT " + json.dumps({
        "name": result.robot.name,
        "n": result.robot.n,
        "sympy_import": sympy_import,
        "import": imported,
        "built": built,
        "total": total,
        "stages": dict(result.timings),
        "units": result.units,
        "peak_mb": peak,
        "compiler_peak_mb": compiler_peak,
        "c_bytes": sum(path.stat().st_size for path in c_files),
        "warm_stages": dict(warm.timings) if warm else {},
        "warm_units": warm.units if warm else None,
        "warm_cold_build": warm_cold,
        "ops": {k.name: k.ops for k in result.kernels.kernels},
        "ops_unshared": {k.name: k.ops_unshared for k in result.kernels.kernels},
        "c_ops": count_c_ops(c_file.read_text()),
        "c_lines": len(c_file.read_text().splitlines()),
    }))


def cold_compile(result) -> float:
    """Seconds to compile the package of ``result`` (a ``Result`` with kernels) as a cold build's
    ``build`` stage does, its units all compiled (an empty object cache) on the same cores."""
    from unittest import mock

    from rrpgen.backends.c import build as c_build
    from rrpgen.backends.c.emit import emit

    sources = emit(result.kernels, result.robot.key)
    with tempfile.TemporaryDirectory(prefix="rrpgen-cold-compile-") as scratch, \
            mock.patch.dict(os.environ, {"RRPGEN_CACHE_DIR": scratch}):
        start = time.perf_counter()
        c_build.compile_package(sources, [], None, c_build.compile_flags(c_build.default_optimization(), False),
                                Path(scratch) / "out" / result.robot.name)
        return time.perf_counter() - start


def cold_build(spec: Path, method: str, everything: bool = False) -> dict:
    cache = tempfile.mkdtemp(prefix="rrpgen-cold-")
    try:
        env = dict(os.environ, RRPGEN_CACHE_DIR=cache, PYTHONDONTWRITEBYTECODE="1")
        start = time.perf_counter()
        done = subprocess.run(
            [sys.executable, str(Path(__file__).resolve()), "--_child", str(spec), "--method", method,
             *(["--_everything"] if everything else [])],
            env=env, capture_output=True, text=True, cwd=ROOT,
        )
        wall = time.perf_counter() - start
        lines = [line for line in done.stdout.splitlines() if line.startswith("RESULT ")]
        if done.returncode != 0 or not lines:
            raise RuntimeError(f"cold build of {spec} failed (exit {done.returncode}):\n{done.stderr[-3000:]}")
        data = json.loads(lines[-1][len("RESULT "):])
        data["process"] = wall
        return data
    finally:
        shutil.rmtree(cache, ignore_errors=True)


# ----------------------------------------------------------------------------------------------
# Report
# ----------------------------------------------------------------------------------------------


def median(runs: list[dict], get) -> float:
    return statistics.median(get(r) for r in runs)


def report(results: dict[str, list[dict]], repeat: int) -> str:
    out: list[str] = []
    out.append(f"## Cold build: spec file -> importable module (median of {repeat}, fresh process and cache each)\n")
    headers = ["arm", "n", "spec→module s", "process s", "sympy import", *STAGES]
    rows = []
    for name, runs in results.items():
        rows.append([
            name, str(runs[0]["n"]),
            f"{median(runs, lambda r: r['total']):.2f}", f"{median(runs, lambda r: r['process']):.2f}",
            f"{median(runs, lambda r: r['sympy_import']):.2f}",
            *(f"{median(runs, lambda r, s=s: r['stages'].get(s, 0.0)):.2f}" for s in STAGES),
        ])
    out.append(table(headers, rows))
    if repeat > 1:
        spread = ", ".join(f"{name} {min(r['total'] for r in runs):.2f}-{max(r['total'] for r in runs):.2f} s"
                           for name, runs in results.items())
        out.append(f"\nrange of spec→module over the {repeat} runs: {spread}")
    out.append("\nspec→module: `import rrpgen` (sympy included) + all stages + import of the compiled module, "
               "measured inside the child; process: the child's whole wall time, interpreter start included.")

    out.append("\n## Memory, C size and a warm rebuild (one option more, unchanged kernels from the object cache)\n")
    headers = ["arm", "peak MB", "compiler peak MB", "C bytes", "C units", "warm: added", "warm build s",
               "warm / cold build with it", "warm / cold build without it", "warm units compiled"]
    rows = []
    for name, runs in results.items():
        cold = median(runs, lambda r: r["stages"].get("build", 0.0))
        units, warm_units = runs[0]["units"] or (0, 0), runs[0]["warm_units"]
        cells = ["-"] * 5
        if warm_units:
            warm = median(runs, lambda r: r["warm_stages"].get("build", 0.0))
            cold_with = median(runs, lambda r: r["warm_cold_build"])
            cells = ["--regressor", f"{warm:.2f}", f"{warm / cold_with:.0%}", f"{warm / cold:.0%}" if cold else "-",
                     f"{warm_units[0]} of {warm_units[1]}"]
        rows.append([name, f"{median(runs, lambda r: r['peak_mb']):.0f}", f"{median(runs, lambda r: r['compiler_peak_mb']):.0f}",
                     f"{runs[0]['c_bytes']:,}", str(units[1]), *cells])
    out.append(table(headers, rows))
    out.append("\nwarm / cold build with it: the C compile of the rebuild (its `build` stage: the added "
               "kernels' units and their fast path, and cffi's wrapper) over the compile of the same sources with an "
               "empty object cache; without it: over the cold build's, which has no regressor. Peak: "
               "maximum resident set of the build process and of its largest compiler process.")
    growth = [(runs[0]["n"], median(runs, lambda r: r["total"])) for name, runs in results.items()
              if name.startswith("random")]
    if len(growth) >= 2:
        import math

        xs, ys = [math.log(n) for n, _ in growth], [math.log(t) for _, t in growth]
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        out.append(f"\nGrowth of the cold build with joints over the random chains ({', '.join(f'n = {n}: {t:.1f} s' for n, t in growth)}): "
                   f"time ~ n^{slope:.2f}")

    out.append("\n## Operations per kernel as generated (rrpgen's count / independent count of the C bodies)\n")
    headers = ["arm", *KERNELS, "all kernels", "counts agree"]
    rows = []
    for name, runs in results.items():
        r = runs[0]
        cells, agree = [], True
        for kernel in KERNELS:
            own, c = r["ops"].get(kernel), r["c_ops"].get(f"{r['name']}_{kernel}")
            agree &= own == c
            cells.append(f"{own} / {c}" if own != c else f"{own}")
        total_own = sum(r["ops"].values())
        total_c = sum(r["c_ops"].values())
        agree &= total_own == total_c
        rows.append([name, *cells, f"{total_own}" if total_own == total_c else f"{total_own} / {total_c}",
                     "yes" if agree else "NO"])
    out.append(table(headers, rows))
    out.append("\nOne number where both counters agree; `rrpgen / C-parse` where they differ.")

    out.append("\n## Next to the peers (shared/reference/peers.md) and the issue targets\n")
    headers = ["what", "peer", "peer figure", "rrpgen", "rrpgen / peer"]
    rows = []
    if "panda" in results:
        runs = results["panda"]
        r = runs[0]
        for kernel, (ops, seconds) in SYMPYBOTICS_PANDA.items():
            own = r["ops"][kernel]
            rows.append([f"Panda {kernel} ops", "SymPyBotics", f"{ops} ops (~{seconds} s)", str(own), f"{own / ops:.2f}"])
        total = median(runs, lambda x: x["total"])
        rows.append(["Panda M+C+g+tau ops", "SymPyBotics", f"{sum(v[0] for v in SYMPYBOTICS_PANDA.values())} ops",
                     str(sum(r["ops"][k] for k in SYMPYBOTICS_PANDA)),
                     f"{sum(r['ops'][k] for k in SYMPYBOTICS_PANDA) / sum(v[0] for v in SYMPYBOTICS_PANDA.values()):.2f}"])
        peer_time = sum(v[1] for v in SYMPYBOTICS_PANDA.values())
        rows.append(["Panda generation time", "SymPyBotics (derive M, C, g, tau)", f"~{peer_time:.1f} s",
                     f"{total:.2f} s (all kernels, compiled)", f"{total / peer_time:.2f}"])
        rows.append(["Panda C ops", "target", f"<= {PANDA_C_OPS}", str(r["ops"]["C"]),
                     "met" if r["ops"]["C"] <= PANDA_C_OPS else "NOT met"])
    else:
        rows.append(["Panda", "SymPyBotics / issue targets", "-", "not built in this run (--arms panda)", "-"])
    if "puma560" in results:
        runs = results["puma560"]
        r = runs[0]
        mcg = sum(r["ops"][k] for k in ("M", "C", "g"))
        total = median(runs, lambda x: x["total"])
        seconds, ops = NAIVE_LAGRANGE_PUMA
        rows.append(["PUMA 560 M+C+g ops", "naive sympy Lagrange + cse", f"{ops} ops", str(mcg), f"{mcg / ops:.2f}"])
        rows.append(["PUMA 560 generation time", "naive sympy Lagrange + cse", f"~{seconds:.0f} s",
                     f"{total:.2f} s (all kernels, compiled)", f"{total / seconds:.2f}"])
    else:
        rows.append(["PUMA 560", "naive sympy Lagrange", "~45 s, 10491 ops", "not built in this run (--arms puma560)", "-"])
    out.append(table(headers, rows))
    out.append("\nPeer figures were measured elsewhere on a similar 2-core machine: compare orders of magnitude, "
               "not digits.  rrpgen's time includes the C compile and the import; the peers' do not.")
    out.append("\n## Build targets (medians of the cold builds)\n")
    out.append(table(["target", "measured", "at most", "goal", "verdict"], targets(results)))
    return "\n".join(out)


def measure(runs: list[dict], what: str) -> float:
    """The median over ``runs`` of one target's measure (``TARGETS``)."""
    if what == "symbolic":
        return median(runs, lambda r: sum(r["stages"].get(s, 0.0) for s in ("dynamics", "optimize", "emit")))
    if what == "warm_share":
        return median(runs, lambda r: r["warm_stages"].get("build", 0.0)) / median(runs, lambda r: r["warm_cold_build"])
    if what == "peak":
        return median(runs, lambda r: max(r["peak_mb"], r["compiler_peak_mb"]))
    return median(runs, lambda r: r[what])


def shown(value: float, unit: str) -> str:
    """A target's figure: seconds to 2 places, megabytes whole, a share (no unit) in percent."""
    return f"{value:.2f} s" if unit == "s" else f"{value:,.0f} {unit}" if unit else f"{value:.0%}"


def targets(results: dict[str, list[dict]]) -> list[list[str]]:
    """One row per target of ``TARGETS``: the measured median, the target, the goal and the verdict."""
    rows = []
    for label, arm, what, limit, goal, unit in TARGETS:
        runs = results.get(arm)
        if not runs or (what == "warm_share" and not runs[0]["warm_units"]):
            rows.append([label, f"not built in this run (--arms {arm})", "", "", "-"])
            continue
        value = measure(runs, what)
        verdict = ("met" if value <= limit else "NOT met") + ("" if goal is None else ", goal met" if value <= goal else ", goal not met")
        rows.append([label, shown(value, unit), shown(limit, unit), "-" if goal is None else shown(goal, unit), verdict])
    return rows


def plot(results: dict[str, list[dict]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    figure, (left, right) = plt.subplots(1, 2, figsize=(12, 4.5))
    bottom = [0.0] * len(names)
    for stage in STAGES:
        values = [median(results[n], lambda r, s=stage: r["stages"].get(s, 0.0)) for n in names]
        left.bar(names, values, bottom=bottom, label=stage)
        bottom = [b + v for b, v in zip(bottom, values)]
    rest = [median(results[n], lambda r: r["total"]) - b for n, b in zip(names, bottom)]
    left.bar(names, rest, bottom=bottom, label="imports + load", color="lightgrey")
    left.axhline(TARGETS[0][3], color="red", ls="--", lw=1, label=f"Panda target {TARGETS[0][3]:.0f} s")
    left.axhline(TARGETS[0][4], color="orange", ls=":", lw=1, label=f"Panda goal {TARGETS[0][4]:.0f} s")
    left.set_ylabel("cold build, s (median)")
    left.set_title("rrpgen cold build: spec → importable module")
    left.legend(fontsize=8)

    kernels = ["M", "C", "g", "inverse_dynamics"]
    x = range(len(kernels))
    width = 0.8 / (len(names) + 1)
    for i, name in enumerate(names):
        right.bar([k + i * width for k in x], [results[name][0]["ops"][k] for k in kernels], width, label=f"rrpgen {name}")
    right.bar([k + len(names) * width for k in x], [SYMPYBOTICS_PANDA[k][0] for k in kernels], width,
              label="SymPyBotics panda", color="black")
    right.set_xticks([k + width * len(names) / 2 for k in x], ["M", "C", "g", "tau"])
    right.set_yscale("log")
    right.set_ylabel("operations (log)")
    right.set_title("operations per kernel")
    right.legend(fontsize=8)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    print(f"\nplot written to {path}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--arms", nargs="+", metavar="ARM",
                        help="arm names in examples/ (or spec paths); default: all examples plus "
                             + ", ".join(DEFAULT_ARMS))
    parser.add_argument("--repeat", type=int, default=3, metavar="N", help="cold builds per arm; medians are quoted (default 3)")
    parser.add_argument("--method", default="newton_euler", help="rrpgen derivation method (default newton_euler)")
    parser.add_argument("--plot", type=Path, metavar="PATH", help="also write a PNG plot here")
    parser.add_argument("--quick", action="store_true", help="a smoke test: one cold build of rrp and puma560")
    parser.add_argument("--random", type=int, nargs="*", default=[10, 15, 20], metavar="N",
                        help="random standard-DH chains of these joint counts (default 10 15 20; none to skip)")
    parser.add_argument("--_child", help=argparse.SUPPRESS)
    parser.add_argument("--_everything", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.quick:
        args.arms, args.repeat, args.random = args.arms or ["rrp", "puma560"], 1, []
    if args._child:
        child(args._child, args.method, args._everything)
        return 0
    _self_test()
    jobs, notes = [], []
    for name in args.arms or DEFAULT_ARMS:  # ARM+all: the arm with every optional kernel
        found, missing = find_specs([name.removesuffix("+all")], ())
        jobs += [(name, path) for _, path in found]
        notes += missing
    folder = Path(tempfile.mkdtemp(prefix="rrpgen-generation-"))
    from rrpgen.testing import random_arm

    for n in args.random:
        path = folder / f"random{n}.yaml"
        path.write_text(random_arm(n, n, "standard").replace(f"name: arm{n}", f"name: random{n}"))
        jobs.append((f"random{n}", path))
    for note in notes:
        print(f"note: {note}")
    results: dict[str, list[dict]] = {}
    for name, path in jobs:
        runs = []
        for k in range(max(1, args.repeat)):
            print(f"cold build {k + 1}/{args.repeat}: {name} ({path})", file=sys.stderr, flush=True)
            runs.append(cold_build(path, args.method, name.endswith("+all")))
        results[name] = runs
    shutil.rmtree(folder, ignore_errors=True)
    if not results:
        print("no specs to build")
        return 1
    print(f"\nrrpgen generation benchmark ({args.method}); python {sys.version.split()[0]}, {os.cpu_count()} cpus\n")
    print(report(results, max(1, args.repeat)))
    if args.plot:
        plot(results, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
