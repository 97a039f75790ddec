"""Throughput of rrpgen's compiled kernels: time per state scalar vs SIMD vs threads, against the
machine's peak, and how the cost grows with the number of joints (issue 11, part 4).

For one arm (default the Panda, ``examples/panda.yaml``), every kernel of the default build:

- **ops per state**: rrpgen's count of the kernel as emitted (``Kernel.ops``: binary ``+ - * /``
  and math calls; each sin or cos counts one, although the SIMD path spends about 30 flops on
  one), and how many sin/cos calls it makes.
- **ns per state** in a batch of ``--batch`` states (default 20,000), median over rounds that
  alternate the variants:
  - *scalar*: the generated C library (``<name>.c``) compiled with the extension's flags and
    ``-march=native`` but without ``-DRRPGEN_SIMD``: the portable batch loop over the scalar
    kernel, called through ctypes into a preallocated output;
  - *SIMD*: the module's batch on one thread (``threads=1``) into a preallocated ``out=``;
  - *SIMD new*: the same returning a new array (what ``module.M(Q)`` costs: allocation and the
    first touch of its pages included);
  - *default threads*: the module's batch with the default ``threads=None`` (one thread per
    2.5 ms of estimated work, up to every core), ``out=``;
- **GFLOP/s** achieved (ops per state / ns per state) and its share of the machine's peak,
  measured in the same run by a small C loop of independent operations on the widest vector
  registers ``-march=native`` gives: the peak with fused multiply-adds, and the peak of separate
  multiplies and adds, which is the one the kernels can reach (ISO C mode keeps contraction off).
- **Pinocchio** per call from Python (``crba``, ``computeCoriolisMatrix``,
  ``computeGeneralizedGravity``, ``rnea``, ``aba``) on the same DH rows, for M, C, g, ID, FD, and
  the ratio rrpgen SIMD per state / Pinocchio per call; and rrpgen's own single-call time.

Then **threads**: M, C, g, ID and FD on ``--scaling-batch`` states (default 10^6) into ``out=``,
one thread against every core this process may use (``threads=None``, the default), and the
speedup.

Then **growth with joints**: random arms of n = 3 .. 20 joints (``rrpgen.testing.random_arm``,
standard DH, revolute and prismatic joints, full inertia tensors): the build time in this process
with an empty cache (derive, optimize, emit, compile; sympy already imported), and ops and SIMD ns
per state (batch of ``--growth-batch``) of M, C, g, ID and FD.

Tables go to stdout and a plot (matplotlib, if installed) to ``benchmarks/results/throughput.png``.
Timings are never asserted.  Run from the repository root::

    python benchmarks/throughput.py                          # Panda, batch 20,000, n = 3 .. 20
    python benchmarks/throughput.py --quick                  # a smoke test: small batches, n = 3, 6, 9
    python benchmarks/throughput.py --joints 3 6 12 --no-plot
    python benchmarks/throughput.py --optimize 0 --joints --scaling-batch 0   # the kernels at -O0
"""

from __future__ import annotations

import argparse
import ctypes
import inspect
import os
import shlex
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
DEFAULT_PLOT = ROOT / "benchmarks" / "results" / "throughput.png"
PEERS = {"M": "crba", "C": "computeCoriolisMatrix", "g": "computeGeneralizedGravity", "inverse_dynamics": "rnea",
         "forward_dynamics": "aba"}
SHORT = {"inverse_dynamics": "ID", "forward_dynamics": "FD", "kinetic_energy": "T", "potential_energy": "P",
         "forward_kinematics": "FK", "link_poses": "link poses", "jacobian": "J", "jacobian_dot_qd": "Jdot qd"}
GROWTH_KERNELS = ("M", "C", "g", "inverse_dynamics", "forward_dynamics")

from arms import find_specs, table  # noqa: E402  (benchmarks/, beside this script)


# ----------------------------------------------------------------------------------------------
# The machine's peak
# ----------------------------------------------------------------------------------------------

PEAK_SOURCE = r"""
#if defined(__AVX512F__)
#define BYTES 64
#elif defined(__AVX__)
#define BYTES 32
#else
#define BYTES 16
#endif
typedef double vector __attribute__((vector_size(BYTES)));

int lanes(void) { return BYTES / 8; }

/* 12 independent chains a = a * m + b, each step one vector multiply and one add (fused into one
 * FMA when compiled with -ffp-contract=fast); returns a sum so that nothing is optimized away. */
double run(long steps, double seed)
{
    vector a0 = {0}, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, m = a0 + 0.999999, b = a0 + seed, s;
    double total = 0;
    long k;
    unsigned i;
    a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = a10 = a11 = a0;
    for (k = 0; k < steps; ++k) {
        a0 = a0 * m + b; a1 = a1 * m + b; a2 = a2 * m + b; a3 = a3 * m + b;
        a4 = a4 * m + b; a5 = a5 * m + b; a6 = a6 * m + b; a7 = a7 * m + b;
        a8 = a8 * m + b; a9 = a9 * m + b; a10 = a10 * m + b; a11 = a11 * m + b;
    }
    s = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7 + a8 + a9 + a10 + a11;
    for (i = 0; i < BYTES / 8; ++i) {
        total += s[i];
    }
    return total;
}
"""


def compiler() -> list[str]:
    return shlex.split(sysconfig.get_config_var("CC") or "cc")


def peak(folder: Path) -> dict:
    """GFLOP/s of one core: with FMA, and with separate multiplies and adds."""
    source = folder / "peak.c"
    source.write_text(PEAK_SOURCE)
    result = {}
    for label, contract in (("fma", "fast"), ("mul+add", "off")):
        library = folder / f"peak_{label.replace('+', '_')}.so"
        subprocess.run([*compiler(), "-O2", "-march=native", f"-ffp-contract={contract}", "-shared", "-fPIC", "-o",
                        str(library), str(source)], check=True, capture_output=True)
        lib = ctypes.CDLL(str(library))
        lib.run.restype, lib.run.argtypes = ctypes.c_double, (ctypes.c_long, ctypes.c_double)
        lanes = lib.lanes()
        steps, best = 2_000_000, float("inf")
        for _ in range(7):
            start = time.perf_counter()
            lib.run(steps, 1e-3)
            best = min(best, time.perf_counter() - start)
        result[label] = 12 * steps * lanes * 2 / best / 1e9  # two flops a step, fused or not
        result["lanes"] = lanes
    return result


# ----------------------------------------------------------------------------------------------
# Kernels and their timings
# ----------------------------------------------------------------------------------------------

def kernel_inputs(module) -> dict[str, tuple[str, ...]]:
    found = {}
    for name in module.__all__:
        function = getattr(module, name)
        if callable(function) and name != "base_parameters":
            found[name] = tuple(p for p in inspect.signature(function).parameters if p not in ("out", "threads", "params"))
    return found


def make_states(n: int, count: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"q": rng.uniform(-np.pi, np.pi, (count, n)), "qd": rng.uniform(-2, 2, (count, n)),
            "qdd": rng.uniform(-5, 5, (count, n)), "tau": rng.uniform(-20, 20, (count, n))}


def scalar_library(package: Path, name: str, folder: Path, optimize: int) -> ctypes.CDLL:
    """The package's C library compiled as the extension is (at level ``optimize``), but without the SIMD batch."""
    from rrpgen.backends.c.build import SIMD_FLAGS, compile_flags

    flags = [flag for flag in compile_flags(optimize, False) if flag not in SIMD_FLAGS]
    library = folder / f"lib{name}_scalar.so"
    subprocess.run([*compiler(), *flags, "-shared", "-fPIC", "-o", str(library), str(package / f"{name}.c"),
                    "-lm"], check=True, capture_output=True)
    return ctypes.CDLL(str(library))


def median_rounds(candidates: dict, rounds: int) -> dict:
    """{label: function of no arguments} → {label: median seconds per call}, timed in alternating rounds."""
    for function in candidates.values():
        function()
    samples: dict = {label: [] for label in candidates}
    for _ in range(rounds):
        for label, function in candidates.items():
            start = time.perf_counter()
            function()
            samples[label].append(time.perf_counter() - start)
    return {label: statistics.median(values) for label, values in samples.items()}


def per_call(function, budget: float = 0.2, repeats: int = 5) -> float:
    timer = timeit.Timer(function)
    number = max(1, int(budget / repeats / max(timer.timeit(1), 1e-7)))
    return statistics.median(timer.timeit(number) / number for _ in range(repeats))


def trig_calls(kernel) -> set:
    """The distinct sin and cos calls of a kernel."""
    import sympy

    return set().union(*(sympy.sympify(e).atoms(sympy.sin, sympy.cos) for e in [*(e for _, e in kernel.temps), *kernel.results]))


def kernel_table(module, kernels, package: Path, name: str, count: int, rounds: int, folder: Path,
                 optimize: int) -> list[dict]:
    """Per kernel: ops, sin/cos calls, ns per state scalar / SIMD / SIMD new / threads, single call."""
    scalar = scalar_library(package, name, folder, optimize)
    data = make_states(module.n, count)
    pointer = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    by_name = {k.name: k for k in kernels.kernels}
    rows = []
    for kernel, inputs in kernel_inputs(module).items():
        function = getattr(module, kernel)
        args = [data[i] for i in inputs]
        size = len(by_name[kernel].results)
        sample = function(*[a[:1] for a in args], threads=1)  # a tuple of views for a kernel with several results
        out = np.empty((count, size))
        out_view = out if isinstance(sample, tuple) else out.reshape(count, *np.shape(sample)[1:])
        c_batch = getattr(scalar, f"{name}_{kernel}_batch")
        c_args = [ctypes.c_size_t(count), *(pointer(a) for a in args), pointer(out)]
        times = median_rounds({
            "scalar": lambda: c_batch(*c_args),
            "simd": lambda: function(*args, threads=1, out=out_view),
            "simd_new": lambda: function(*args, threads=1),
            "threads": lambda: function(*args, out=out_view),
        }, rounds)
        one = [a[0].copy() for a in args]
        rows.append({"kernel": kernel, "ops": by_name[kernel].ops, "trig": len(trig_calls(by_name[kernel])), "outputs": size,
                     **{label: seconds / count for label, seconds in times.items()},
                     "single": per_call(lambda: function(*one))})
    return rows


def pinocchio_times(path: Path, n: int) -> dict[str, float]:
    """Pinocchio per call from Python on the same DH rows (YAML specs only)."""
    import pinocchio as pin
    from rrpgen.testing.pinocchio import PinocchioArm

    import rrpgen

    spec = rrpgen.load_spec(path)
    arm = PinocchioArm(spec)
    model, data = arm.model, arm.data
    q, qd, x = (np.random.default_rng(5).uniform(-1, 1, n) for _ in range(3))
    calls = {"M": lambda: pin.crba(model, data, q), "C": lambda: pin.computeCoriolisMatrix(model, data, q, qd),
             "g": lambda: pin.computeGeneralizedGravity(model, data, q), "inverse_dynamics": lambda: pin.rnea(model, data, q, qd, x),
             "forward_dynamics": lambda: pin.aba(model, data, q, qd, x)}
    return {kernel: per_call(call) for kernel, call in calls.items()}


def scaling(module, count: int, rounds: int) -> list[dict]:
    """Per kernel of ``GROWTH_KERNELS``: seconds per state on one thread and on every core (the
    default ``threads``), a batch of ``count`` states into a preallocated ``out=``."""
    data = make_states(module.n, count, seed=9)
    inputs = kernel_inputs(module)
    rows = []
    for kernel in GROWTH_KERNELS:
        function = getattr(module, kernel)
        args = [data[i] for i in inputs[kernel]]
        out = np.empty((count, *np.shape(function(*[a[0] for a in args]))))
        times = median_rounds({"one": lambda: function(*args, threads=1, out=out),
                               "all": lambda: function(*args, out=out)}, rounds)
        rows.append({"kernel": kernel, "one": times["one"] / count, "all": times["all"] / count,
                     "megabytes": out.nbytes / 1e6})
    return rows


# ----------------------------------------------------------------------------------------------
# Growth with joints
# ----------------------------------------------------------------------------------------------

def growth(joints: list[int], count: int, rounds: int, folder: Path, optimize: int) -> list[dict]:
    from rrpgen.testing import random_arm

    from rrpgen.compiler import Options, build
    from rrpgen.packages import load_package

    rows = []
    for n in joints:
        spec = folder / f"growth{n}.yaml"
        spec.write_text(random_arm(300 + n, n, "standard").replace(f"name: arm{300 + n}", f"name: growth{n}"))
        os.environ["RRPGEN_CACHE_DIR"] = str(folder / f"cache{n}")
        print(f"  n = {n}: building ...", file=sys.stderr, flush=True)
        result = build(spec, Options(optimize=optimize))
        module = load_package(result.package, result.key)
        stages = dict(result.timings)
        by_name = {k.name: k for k in result.kernels.kernels}
        data = make_states(n, count, seed=n)
        inputs = kernel_inputs(module)
        row = {"n": n, "build": sum(stages.values()), "compile": stages.get("build", 0.0)}
        candidates = {}
        for kernel in GROWTH_KERNELS:
            args = [data[i] for i in inputs[kernel]]
            out = np.empty_like(getattr(module, kernel)(*args, threads=1))
            candidates[kernel] = lambda f=getattr(module, kernel), args=args, out=out: f(*args, threads=1, out=out)
            row[f"ops {kernel}"] = by_name[kernel].ops
            row[f"angles {kernel}"] = len({call.args[0] for call in trig_calls(by_name[kernel])})
            row[f"outputs {kernel}"] = len(by_name[kernel].results)
        for kernel, seconds in median_rounds(candidates, rounds).items():
            row[f"ns {kernel}"] = seconds / count * 1e9
        rows.append(row)
        print(f"  n = {n}: built in {row['build']:.1f} s (compile {row['compile']:.1f} s)", file=sys.stderr, flush=True)
    return rows


# ----------------------------------------------------------------------------------------------
# Report and plot
# ----------------------------------------------------------------------------------------------


def ns(seconds: float) -> str:
    value = seconds * 1e9
    return f"{value:.0f}" if value >= 100 else f"{value:.1f}"


def report(name: str, count: int, rows: list[dict], peaks: dict, pin: dict, cores: int) -> str:
    out = [f"\n## {name}: per state in a batch of {count:,} (ns, median over alternating rounds)\n"]
    headers = ["kernel", "ops", "sin/cos", "scalar", "SIMD", "SIMD new", f"default threads ({cores} cores)", "SIMD / scalar",
               "GFLOP/s scalar", "GFLOP/s SIMD", "% of mul+add peak", "single call"]
    lines = []
    for r in rows:
        rate = r["ops"] / (r["simd"] * 1e9)
        lines.append([SHORT.get(r["kernel"], r["kernel"]), r["ops"], r["trig"], ns(r["scalar"]), ns(r["simd"]),
                      ns(r["simd_new"]), ns(r["threads"]), f"{r['simd'] / r['scalar']:.2f}",
                      f"{r['ops'] / (r['scalar'] * 1e9):.2f}", f"{rate:.2f}", f"{100 * rate / peaks['mul+add']:.1f}",
                      ns(r["single"])])
    out.append(table(headers, lines))
    out.append(f"\nPeak of one core, {peaks['lanes']} doubles a vector: {peaks['fma']:.1f} GFLOP/s with FMA, "
               f"{peaks['mul+add']:.1f} GFLOP/s as separate multiplies and adds (the kernels' arithmetic: no "
               "contraction).  GFLOP/s counts rrpgen's ops, a sin or cos as one (the SIMD path spends ~30 flops on one).")
    if pin:
        out.append(f"\n## {name}: rrpgen per state (batch of {count:,}, one thread) against Pinocchio per call from Python\n")
        headers = ["kernel", "Pinocchio", "Pinocchio per call", "rrpgen SIMD", "ratio", "rrpgen SIMD new", "ratio",
                   "rrpgen single call", "ratio"]
        lines = []
        by_kernel = {r["kernel"]: r for r in rows}
        for kernel, seconds in pin.items():
            r = by_kernel[kernel]
            lines.append([SHORT.get(kernel, kernel), PEERS[kernel], ns(seconds), ns(r["simd"]), f"{r['simd'] / seconds:.3f}",
                          ns(r["simd_new"]), f"{r['simd_new'] / seconds:.3f}", ns(r["single"]), f"{r['single'] / seconds:.2f}"])
        out.append(table(headers, lines))
        out.append("\nratio = rrpgen time / Pinocchio time per call (< 1: rrpgen is faster).")
    return "\n".join(out)


def scaling_report(name: str, count: int, rows: list[dict], cores: int) -> str:
    out = [f"\n## {name}: threads, a batch of {count:,} states into out= (ns per state, median)\n"]
    headers = ["kernel", "output MB", "1 thread", f"{cores} threads (default)", "speedup"]
    out.append(table(headers, [[SHORT.get(r["kernel"], r["kernel"]), f"{r['megabytes']:.0f}", ns(r["one"]), ns(r["all"]),
                                f"{r['one'] / r['all']:.2f}"] for r in rows]))
    return "\n".join(out)


def growth_report(rows: list[dict]) -> str:
    out = ["\n## Growth with joints: random standard-DH arms (R and P joints)\n"]
    headers = ["n", "build s", "compile s", *(f"ops {SHORT.get(k, k)}" for k in GROWTH_KERNELS),
               *(f"ns {SHORT.get(k, k)}" for k in GROWTH_KERNELS)]
    lines = [[r["n"], f"{r['build']:.1f}", f"{r['compile']:.1f}", *(r[f"ops {k}"] for k in GROWTH_KERNELS),
              *(f"{r[f'ns {k}']:.1f}" for k in GROWTH_KERNELS)] for r in rows]
    out.append(table(headers, lines))
    if len(rows) >= 3:
        terms = np.array([[r[f"{what} {k}"] for what in ("ops", "angles", "outputs")] for r in rows for k in GROWTH_KERNELS],
                         float)
        times = np.array([r[f"ns {k}"] for r in rows for k in GROWTH_KERNELS])
        (per_op, per_angle, per_output), *_ = np.linalg.lstsq(terms, times, rcond=None)
        fitted = terms @ [per_op, per_angle, per_output]
        spread = np.percentile(np.abs(fitted / times - 1), [50, 90])
        exponents = {k: np.polyfit(np.log([r["n"] for r in rows]), np.log([r[f"ops {k}"] for r in rows]), 1)[0]
                     for k in GROWTH_KERNELS}
        out.append(f"\nCost model (least squares over every kernel and n): SIMD ns per state ≈ {per_op * 1000:.1f} ps × ops "
                   f"+ {per_angle:.2f} ns × sin/cos arguments + {per_output:.2f} ns × output doubles (median error "
                   f"{100 * spread[0]:.0f}%, 90th percentile {100 * spread[1]:.0f}%).  Ops grow as n^p: "
                   + ", ".join(f"{SHORT.get(k, k)} p = {p:.1f}" for k, p in exponents.items()) + ".")
    out.append("\nbuild s: rrpgen.compiler.build in this process with an empty cache (sympy imported, its caches warm "
               "after the first arm); compile s: its C compile stage.  ns: SIMD batch, one thread, out=.")
    return "\n".join(out)


def plot(name: str, rows: list[dict], pin: dict, peaks: dict, grown: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, 2, figsize=(13, 9))
    labels = [SHORT.get(r["kernel"], r["kernel"]) for r in rows]
    x = np.arange(len(rows))
    axis = axes[0][0]
    for k, (key, label, color) in enumerate((("scalar", "scalar", "tab:gray"), ("simd", "SIMD", "tab:green"),
                                             ("threads", "SIMD, default threads", "tab:olive"))):
        axis.bar(x + (k - 1) * 0.27, [r[key] * 1e9 for r in rows], 0.27, label=label, color=color)
    if pin:
        index = {r["kernel"]: i for i, r in enumerate(rows)}
        axis.scatter([index[k] for k in pin], [s * 1e9 for s in pin.values()], marker="_", s=300, color="tab:blue",
                     label="Pinocchio per call (Python)", zorder=3)
    axis.set_yscale("log")
    axis.set_xticks(x, labels, rotation=30, ha="right")
    axis.set_ylabel("ns per state (log)")
    axis.set_title(f"{name}: per state, batch, one thread")
    axis.legend(fontsize=8)
    axis.grid(axis="y", alpha=0.3, which="both")
    axis = axes[0][1]
    axis.bar(x - 0.2, [r["ops"] / (r["scalar"] * 1e9) for r in rows], 0.4, label="scalar", color="tab:gray")
    axis.bar(x + 0.2, [r["ops"] / (r["simd"] * 1e9) for r in rows], 0.4, label="SIMD", color="tab:green")
    axis.axhline(peaks["mul+add"], color="tab:red", linestyle="--", label=f"peak, mul+add ({peaks['mul+add']:.0f})")
    axis.axhline(peaks["fma"], color="tab:purple", linestyle=":", label=f"peak, FMA ({peaks['fma']:.0f})")
    axis.set_yscale("log")
    axis.set_xticks(x, labels, rotation=30, ha="right")
    axis.set_ylabel("GFLOP/s (rrpgen's ops, log)")
    axis.set_title("achieved rate against the core's peak")
    axis.legend(fontsize=8)
    axis.grid(axis="y", alpha=0.3, which="both")
    if grown:
        n = [r["n"] for r in grown]
        axis = axes[1][0]
        for kernel in GROWTH_KERNELS:
            axis.plot(n, [r[f"ops {kernel}"] for r in grown], marker="o", label=f"ops {SHORT.get(kernel, kernel)}")
        axis.set_yscale("log")
        axis.set_xlabel("joints n")
        axis.set_ylabel("ops per state (log)")
        axis.set_title("random arms: operations")
        axis.legend(fontsize=8)
        axis.grid(alpha=0.3, which="both")
        axis = axes[1][1]
        for kernel in GROWTH_KERNELS:
            axis.plot(n, [r[f"ns {kernel}"] for r in grown], marker="o", label=f"ns {SHORT.get(kernel, kernel)} (SIMD)")
        axis.set_yscale("log")
        axis.set_xlabel("joints n")
        axis.set_ylabel("ns per state (log)")
        twin = axis.twinx()
        twin.plot(n, [r["build"] for r in grown], color="black", linestyle="--", marker="s", label="build s")
        twin.set_ylabel("build time, s")
        axis.set_title("random arms: time per state and build time")
        lines = axis.get_legend_handles_labels()
        more = twin.get_legend_handles_labels()
        axis.legend(lines[0] + more[0], lines[1] + more[1], fontsize=8)
        axis.grid(alpha=0.3, which="both")
    else:
        axes[1][0].axis("off")
        axes[1][1].axis("off")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    print(f"\nplot written to {path}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--arm", default="panda", help="an arm in examples/ or a spec path (default panda)")
    parser.add_argument("--batch", type=int, default=20_000, metavar="N", help="states in a batch (default 20000)")
    parser.add_argument("--rounds", type=int, default=15, help="alternating timing rounds (default 15)")
    parser.add_argument("--joints", type=int, nargs="*", default=list(range(3, 21)), metavar="N",
                        help="joint counts of the random arms (default 3 .. 20; none to skip)")
    parser.add_argument("--scaling-batch", type=int, default=1_000_000, metavar="N",
                        help="states in the batch of the thread table (default 1000000; 0 to skip)")
    parser.add_argument("--growth-batch", type=int, default=5000, metavar="N", help="states a batch for the random arms")
    parser.add_argument("--quick", action="store_true", help="a smoke test: small batches, few rounds, n = 3, 6, 9")
    parser.add_argument("--optimize", type=int, choices=(0, 1, 2, 3), default=2, metavar="LEVEL",
                        help="the C compiler's optimisation level of every build (default 2, rrpgen's default)")
    parser.add_argument("--plot", type=Path, default=DEFAULT_PLOT, metavar="PATH")
    parser.add_argument("--no-plot", action="store_true")
    args = parser.parse_args(argv)
    if args.quick:
        args.batch, args.rounds, args.growth_batch = min(args.batch, 2000), 3, 1000
        args.scaling_batch = min(args.scaling_batch, 100_000)
        args.joints = [n for n in args.joints if n in (3, 6, 9)]

    from rrpgen.compiler import Options, build
    from rrpgen.backends.c.build import machine_flags
    from rrpgen.packages import load_package

    specs, notes = find_specs([args.arm], ("panda",))
    for note in notes:
        print(f"note: {note}")
    if not specs:
        return 1
    name, path = specs[0]
    with tempfile.TemporaryDirectory(prefix="rrpgen-throughput-") as tmp:
        folder = Path(tmp)
        saved = os.environ.get("RRPGEN_CACHE_DIR")
        os.environ["RRPGEN_CACHE_DIR"] = str(folder / "cache")
        try:
            print(f"building {name} ...", file=sys.stderr, flush=True)
            result = build(path, Options(optimize=args.optimize))
            module = load_package(result.package, result.key)
            print("measuring the peak ...", file=sys.stderr, flush=True)
            peaks = peak(folder)
            print("timing the kernels ...", file=sys.stderr, flush=True)
            rows = kernel_table(module, result.kernels, result.package, result.robot.name, args.batch, args.rounds, folder,
                                args.optimize)
            pin = {}
            if path.suffix in (".yaml", ".yml"):
                try:
                    pin = pinocchio_times(path, module.n)
                except ImportError as error:
                    print(f"note: Pinocchio not available ({error})")
            print("timing threads ...", file=sys.stderr, flush=True)
            scaled = scaling(module, args.scaling_batch, max(3, args.rounds // 3)) if args.scaling_batch else []
            grown = growth(args.joints, args.growth_batch, max(3, args.rounds // 3), folder, args.optimize) \
                if args.joints else []
        finally:
            if saved is None:
                os.environ.pop("RRPGEN_CACHE_DIR", None)
            else:
                os.environ["RRPGEN_CACHE_DIR"] = saved
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    print(f"\nrrpgen throughput, Python {sys.version.split()[0]}, numpy {np.__version__}, {cores} cores, "
          f"-O{args.optimize}, flags {' '.join(machine_flags()[0]) or '(none)'}")
    print(report(name, args.batch, rows, peaks, pin, cores))
    if scaled:
        print(scaling_report(name, args.scaling_batch, scaled, cores))
    if grown:
        print(growth_report(grown))
    if not args.no_plot:
        try:
            plot(name, rows, pin, peaks, grown, args.plot)
        except ImportError:
            print("\nno plot: matplotlib is not installed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
