"""Evaluation speed of rrpgen's compiled dynamics against the peers, from Python.

For each arm (default rrp, puma560, panda, from ``examples/``) and each function M, C, g,
inverse dynamics (ID) and forward dynamics (FD), it times:

- **rrpgen**: the generated module (``rrpgen.build(spec)``), one call on arrays of shape (n,);
  and one batched call on (N, n) arrays (``threads=1``).
- **Pinocchio** (``pin``), a model built from the same DH rows (``rrpgen.testing.pinocchio``):
  ``crba`` (upper triangle only), ``computeCoriolisMatrix``, ``computeGeneralizedGravity``,
  ``rnea``, ``aba``.  Batch: a Python loop over the N states.
- **Robotics Toolbox for Python** (RTB): the toolbox's own DH models ``rtb.models.DH.Puma560()``
  and ``rtb.models.DH.Panda()`` (their own inertial data, with motor inertia and friction), and
  for the RRP arm (no toolbox model) a ``DHRobot`` of ``RevoluteMDH``/``PrismaticMDH`` links from
  the same rows: ``inertia``, ``coriolis``, ``gravload``, ``rne``, ``accel``.  Batch: the
  toolbox's own trajectory call on (N, n) arrays (it loops internally); where a state costs
  milliseconds the batch is timed on a subset and quoted per state (the table says so).
- **sympy.lambdify** of the same expressions rrpgen compiles: for a kernel small enough to write
  out in full (<= ``--inline-limit`` operations unshared) the fully inlined expressions with
  ``cse=True``; otherwise rrpgen's own straight-line program (its CSE temps, handed to lambdify
  as the ``cse`` result), because the inlined expressions are far too large (the table says
  which).  Single call: ``modules="math"`` on Python floats; batch: ``modules="numpy"`` over the
  columns of the (N, n) arrays, stacked into an (N, ...) array.

Single-call times are medians over repeats of timeit-style loops; batch times are per state,
median over repeats.  Ratios are peer time / rrpgen time (> 1: rrpgen is faster).  It also
measures the Python overhead of one rrpgen call: the wrapper's time vs. the raw cffi call vs. the
C time per state (from the batch).  Before timing, every same-rows peer is checked against rrpgen
at a few random states (max abs difference; the RTB stock models have other inertial data and are
not compared, a same-rows RTB model is compared instead).  Timings are never asserted.

A second table, for the kernels controllers and optimizers call (a build with ``derivatives=True,
terms=True``): ``jacobian`` against Pinocchio's ``computeFrameJacobian`` (LOCAL_WORLD_ALIGNED, a
frame at the tool), ``inverse_dynamics_derivatives`` against ``computeRNEADerivatives``,
``forward_dynamics_derivatives`` against ``computeABADerivatives``, ``mass_matrix_inverse``
against ``computeMinverse``, and ``terms`` against ``computeAllTerms`` and against rrpgen's own M,
C and g called one after another; single call and per state in a batch (rrpgen ``threads=1``,
Pinocchio a Python loop).  Skip it with ``--no-controllers``.

Run from the repository root::

    python benchmarks/vs_peers.py                         # rrp, puma560, panda; batch of 20,000
    python benchmarks/vs_peers.py --quick                 # smoke test, a few seconds per arm
    python benchmarks/vs_peers.py --arms panda --batch 5000 --plot /tmp/vs.png
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import timeit
import warnings
from pathlib import Path

from arms import find_specs, table

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_ARMS = ("rrp", "puma560", "panda")
FUNCTIONS = ("M", "C", "g", "ID", "FD")
KERNEL_OF = {"M": "M", "C": "C", "g": "g", "ID": "inverse_dynamics", "FD": "forward_dynamics"}
TOOLS = ("rrpgen", "pinocchio", "rtb", "lambdify")
DEFAULT_PLOT = ROOT / "benchmarks" / "results" / "vs_peers.png"


# ----------------------------------------------------------------------------------------------
# Timing helpers
# ----------------------------------------------------------------------------------------------

class Timer:
    """Median of ``repeats`` timeit loops, each sized to take about ``budget / repeats`` seconds."""

    def __init__(self, budget: float, repeats: int):
        self.budget, self.repeats = budget, repeats

    def per_call(self, function) -> float:
        timer = timeit.Timer(function)
        once = timer.timeit(1)
        number = max(1, int(self.budget / self.repeats / max(once, 1e-7)))
        return statistics.median(timer.timeit(number) / number for _ in range(self.repeats))

    def per_state(self, function, count: int, repeats: int | None = None, warm_up: bool = True) -> float:
        """``function()`` processes ``count`` states; the median time per state."""
        if warm_up:
            function()
        return statistics.median(_wall(function) for _ in range(repeats or self.repeats)) / count


    def interleaved(self, candidates: dict) -> dict:
        """{name: (function, states per call)} → {name: median time per state}, timed in alternating rounds."""
        numbers = {}
        for name, (function, count) in candidates.items():
            once = timeit.Timer(function).timeit(1)
            numbers[name] = max(1, int(self.budget / self.repeats / max(once, 1e-7)))
        samples: dict = {name: [] for name in candidates}
        for _ in range(self.repeats):
            for name, (function, count) in candidates.items():
                samples[name].append(timeit.Timer(function).timeit(numbers[name]) / numbers[name] / count)
        return {name: statistics.median(values) for name, values in samples.items()}


def _wall(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def fmt(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    if seconds < 1e-6:
        return f"{seconds * 1e9:.0f} ns"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.2f} µs"
    if seconds < 1:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


# ----------------------------------------------------------------------------------------------
# Specs and models
# ----------------------------------------------------------------------------------------------


def rtb_from_spec(spec):
    """A roboticstoolbox ``DHRobot`` from the same DH rows and inertial data as ``spec``."""
    import roboticstoolbox as rtb

    spec = spec.numeric()
    modified = spec.convention == "modified"
    links = []
    for link in spec.links:
        a, alpha, d, theta = (float(v) for v in (link.a, link.alpha, link.d, link.theta))
        xx, yy, zz, xy, xz, yz = (float(v) for v in link.inertia)
        dynamics = dict(m=float(link.mass), r=[float(c) for c in link.com],
                        I=np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]), Jm=0.0, G=1.0, B=0.0, Tc=[0.0, 0.0])
        if link.joint == "revolute":
            kind = rtb.RevoluteMDH if modified else rtb.RevoluteDH
            links.append(kind(d=d, a=a, alpha=alpha, offset=theta, **dynamics))
        else:
            kind = rtb.PrismaticMDH if modified else rtb.PrismaticDH
            links.append(kind(theta=theta, a=a, alpha=alpha, offset=d, **dynamics))
    robot = rtb.DHRobot(links, name=spec.name)
    robot.gravity = np.array([float(g) for g in spec.gravity])
    return robot


RTB_STOCK = {"puma560": "Puma560", "panda": "Panda", "stanford": "Stanford"}


def rtb_model(name: str, spec):
    """(robot, label): the toolbox's own DH model where it has one, else one from the same rows."""
    import roboticstoolbox as rtb

    if name in RTB_STOCK and hasattr(rtb.models.DH, RTB_STOCK[name]):
        robot = getattr(rtb.models.DH, RTB_STOCK[name])()
        if robot.n == spec.n:
            return robot, f"rtb.models.DH.{RTB_STOCK[name]}()"
    return rtb_from_spec(spec), "DHRobot from the same rows"


def rtb_functions(robot) -> dict:
    return {
        "M": lambda q: robot.inertia(q),
        "C": lambda q, qd: robot.coriolis(q, qd),
        "g": lambda q: robot.gravload(q),
        "ID": lambda q, qd, qdd: robot.rne(q, qd, qdd),
        "FD": lambda q, qd, tau: robot.accel(q, qd, tau),
    }


def pin_functions(arm) -> dict:
    import pinocchio as pin

    model, data = arm.model, arm.data
    return {
        "M": lambda q: pin.crba(model, data, q),
        "C": lambda q, qd: pin.computeCoriolisMatrix(model, data, q, qd),
        "g": lambda q: pin.computeGeneralizedGravity(model, data, q),
        "ID": lambda q, qd, qdd: pin.rnea(model, data, q, qd, qdd),
        "FD": lambda q, qd, tau: pin.aba(model, data, q, qd, tau),
    }


def rrpgen_functions(module) -> dict:
    return {"M": module.M, "C": module.C, "g": module.g, "ID": module.inverse_dynamics, "FD": module.forward_dynamics}


ARITY = {"M": 1, "C": 2, "g": 1, "ID": 3, "FD": 3}


def lambdify_kernels(spec, inline_limit: int) -> tuple[dict, dict, dict, float]:
    """sympy.lambdify functions (math and numpy) per function, the mode of each, and the setup time."""
    import sympy

    from rrpgen.compiler import Options, generate

    start = time.perf_counter()
    kernels, _ = generate(spec, Options())
    by_name = {k.name: k for k in kernels.kernels}
    arrays: dict[str, list] = {}
    for symbol, name in kernels.input_names.items():
        array, index = name.rstrip("]").split("[")
        arrays.setdefault(array, {})[int(index)] = symbol
    single, batch, mode = {}, {}, {}
    for function in FUNCTIONS:
        kernel = by_name[KERNEL_OF[function]]
        arguments = [arrays[a][i] for a in kernel.inputs for i in range(kernels.n)]
        if kernel.ops_unshared <= inline_limit:
            values: dict = {}
            for symbol, expr in kernel.temps:
                values[symbol] = expr.xreplace(values)
            exprs = [sympy.sympify(e).xreplace(values) for e in kernel.results]
            cse = True
            mode[function] = f"inlined ({kernel.ops_unshared} ops) + cse=True"
        else:
            exprs = list(kernel.results)
            temps = list(kernel.temps)
            cse = lambda _exprs, temps=temps, exprs=exprs: (temps, exprs)  # noqa: E731
            mode[function] = f"straight-line program ({kernel.ops} ops; inlined: {kernel.ops_unshared:.3g})"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            f_math = sympy.lambdify(arguments, exprs, modules="math", cse=cse)
            f_numpy = sympy.lambdify(arguments, exprs, modules="numpy", cse=cse)
        single[function] = f_math
        batch[function] = f_numpy
    return single, batch, mode, time.perf_counter() - start


def lambdify_batch(f_numpy, shape: tuple):
    """A batch call: columns in, an (N, *shape) array out."""
    def call(*arrays):
        columns = [c for a in arrays for c in a.T]
        values = np.broadcast_arrays(*f_numpy(*columns))
        return np.stack(values, axis=-1).reshape(arrays[0].shape[0], *shape)
    return call


# ----------------------------------------------------------------------------------------------
# The benchmark of one arm
# ----------------------------------------------------------------------------------------------

def bench_arm(name: str, path: Path, args, timer: Timer) -> dict:
    import rrpgen
    from rrpgen.testing.pinocchio import PinocchioArm

    spec = rrpgen.load_spec(path)
    n = spec.n
    module = rrpgen.build(path)
    arm = PinocchioArm(spec)
    tools = {"rrpgen": rrpgen_functions(module), "pinocchio": pin_functions(arm)}
    notes: list[str] = []
    try:
        robot, rtb_label = rtb_model(name, spec)
        tools["rtb"] = rtb_functions(robot)
        rtb_same = rtb_functions(rtb_from_spec(spec))
    except Exception as error:  # RTB missing or cannot model this arm
        rtb_label, rtb_same = f"not available: {error}", None
    notes.append(f"RTB model: {rtb_label}")
    single_l, batch_l, modes, setup = lambdify_kernels(spec, args.inline_limit)
    tools["lambdify"] = {f: (lambda *xs, fn=single_l[f]: fn(*[v for x in xs for v in x])) for f in FUNCTIONS}
    notes.append(f"lambdify setup (derive + optimize + lambdify, all 5): {setup:.1f} s")
    for f in FUNCTIONS:
        notes.append(f"lambdify {f}: {modes[f]}")

    rng = np.random.default_rng(0)
    N = args.batch
    states = {key: rng.uniform(-1, 1, (N, n)) for key in ("q", "qd", "qdd")}
    states["tau"] = rng.uniform(-5, 5, (N, n))
    inputs = {"M": ("q",), "C": ("q", "qd"), "g": ("q",), "ID": ("q", "qd", "qdd"), "FD": ("q", "qd", "tau")}
    shape = {"M": (n, n), "C": (n, n), "g": (n,), "ID": (n,), "FD": (n,)}

    # Agreement with rrpgen on the same rows, at a few states.
    agreement: dict[tuple[str, str], float | None] = {}
    check = {"pinocchio": tools["pinocchio"], "rtb (same rows)": rtb_same, "lambdify": tools["lambdify"]}
    for f in FUNCTIONS:
        for tool, functions in check.items():
            if functions is None:
                agreement[tool, f] = None
                continue
            worst = 0.0
            for k in range(5):
                xs = [states[key][k] for key in inputs[f]]
                mine = np.asarray(tools["rrpgen"][f](*xs))
                theirs = np.asarray(functions[f](*(x.copy() for x in xs)), dtype=float).reshape(mine.shape)
                if tool == "pinocchio" and f == "M":
                    theirs = np.triu(theirs) + np.triu(theirs, 1).T
                worst = max(worst, float(np.max(np.abs(mine - theirs))))
            agreement[tool, f] = worst

    single: dict[tuple[str, str], float | None] = {}
    per_state: dict[tuple[str, str], float | None] = {}
    batch_notes: dict[tuple[str, str], str] = {}
    lists = {key: [x.tolist() for x in value[:1]] for key, value in states.items()}
    for f in FUNCTIONS:
        xs = [states[key][0].copy() for key in inputs[f]]
        for tool, functions in tools.items():
            function = functions[f]
            call_args = [lists[key][0] for key in inputs[f]] if tool == "lambdify" else xs
            try:
                single[tool, f] = timer.per_call(lambda: function(*call_args))
            except Exception as error:
                single[tool, f] = None
                batch_notes[tool, f] = f"fails: {type(error).__name__}: {error}"[:80]
        # Batches.
        arrays = [states[key] for key in inputs[f]]
        batch_call = tools["rrpgen"][f]
        per_state["rrpgen", f] = timer.per_state(lambda: batch_call(*arrays, threads=1), N)
        pin_f = tools["pinocchio"][f]
        rows = list(zip(*arrays))

        def pin_loop(rows=rows, pin_f=pin_f):
            for row in rows:
                pin_f(*row)
        per_state["pinocchio", f] = timer.per_state(pin_loop, N, repeats=3)
        if "rtb" in tools and single.get(("rtb", f)) is not None:
            # The toolbox takes (N, n) trajectories itself; cap the states so one pass takes ~2 s.
            count = int(min(N, max(50, args.rtb_budget / single["rtb", f])))
            subset = [a[:count] for a in arrays]
            rtb_f = tools["rtb"][f]
            try:
                slow = count * single["rtb", f] > args.rtb_budget / 4
                per_state["rtb", f] = timer.per_state(lambda: rtb_f(*subset), count, repeats=1 if slow else 3, warm_up=not slow)
                if count < N:
                    batch_notes["rtb", f] = f"on {count} states"
            except Exception as error:
                per_state["rtb", f] = None
                batch_notes["rtb", f] = f"batch fails: {type(error).__name__}"
        else:
            per_state["rtb", f] = None
        lam = lambdify_batch(batch_l[f], shape[f])
        per_state["lambdify", f] = timer.per_state(lambda: lam(*arrays), N, repeats=3)
        check_batch = np.asarray(lam(*[a[:3] for a in arrays]))
        mine = np.asarray(batch_call(*[a[:3] for a in arrays]))
        agreement["lambdify (numpy batch)", f] = float(np.max(np.abs(check_batch - mine)))

    # Python overhead of one rrpgen call: the wrapper, the raw cffi call on prebuilt pointers and
    # the C time per state (a batched call on a cache-resident batch with out=), measured
    # interleaved in rounds so that the machine's drift hits all three alike.
    overhead = {}
    lib, ffi = getattr(module, "_lib", None), getattr(module, "_ffi", None)
    small = min(N, 1000)
    for f in FUNCTIONS:
        symbol = f"{spec.name}_{KERNEL_OF[f]}"
        xs = [states[key][0].copy() for key in inputs[f]]
        wrapper = tools["rrpgen"][f]
        subset = [states[key][:small].copy() for key in inputs[f]]
        out_batch = np.empty((small, *shape[f]))
        candidates = {"wrapper": (lambda: wrapper(*xs), 1),
                      "c": (lambda: wrapper(*subset, out=out_batch), small)}
        if lib is not None and ffi is not None and hasattr(lib, symbol):
            out = np.empty(shape[f])
            pointers = [ffi.from_buffer("double[]", x) for x in xs] + [ffi.from_buffer("double[]", out, require_writable=True)]
            c_function = getattr(lib, symbol)
            candidates["cffi"] = (lambda: c_function(*pointers), 1)
        overhead[f] = {"cffi": None, **timer.interleaved(candidates)}
    q0 = states["q"][0].copy()
    overhead["trivial"] = {"name": "potential_energy(q)", **timer.interleaved({"wrapper": (lambda: module.potential_energy(q0), 1)})}
    return {"name": name, "n": n, "single": single, "batch": per_state, "batch_notes": batch_notes,
            "agreement": agreement, "overhead": overhead, "notes": notes, "N": N}


# ----------------------------------------------------------------------------------------------
# Report and plot
# ----------------------------------------------------------------------------------------------

def bench_controllers(name: str, path: Path, args, timer: Timer) -> list[list[str]]:
    """Rows of the controller-kernel table for one arm (DH specs only: Pinocchio from the same rows)."""
    import pinocchio as pin
    from rrpgen.testing.pinocchio import PinocchioArm

    import rrpgen

    spec = rrpgen.load_spec(path)
    if not isinstance(spec, rrpgen.RobotSpec):
        return []
    module = rrpgen.build(path, derivatives=True, terms=True)
    arm = PinocchioArm(spec)
    model, data = arm.model, arm.data
    tool = module.forward_kinematics(np.zeros(module.n))
    pin.forwardKinematics(model, data, np.zeros(module.n))
    placement = data.oMi[model.njoints - 1].inverse() * pin.SE3(tool[:3, :3], tool[:3, 3])
    frame = model.addFrame(pin.Frame("tool", model.njoints - 1, 0, placement, pin.FrameType.OP_FRAME))
    data = model.createData()
    n, count = module.n, min(args.batch, 2000)
    rng = np.random.default_rng(3)
    Q, QD, X = (rng.uniform(-1, 1, (args.batch, n)) for _ in range(3))
    q, qd, x = Q[0], QD[0], X[0]
    J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
    assert np.abs(module.jacobian(q) - J).max() < 1e-9, "the tool frames differ"
    assert np.abs(module.inverse_dynamics_derivatives(q, qd, x)[0]
                  - pin.computeRNEADerivatives(model, data, q, qd, x)[0]).max() < 1e-8
    cases = [
        ("jacobian", lambda: module.jacobian(q), lambda: pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED),
         lambda: module.jacobian(Q, threads=1), lambda k: pin.computeFrameJacobian(model, data, Q[k], frame, pin.LOCAL_WORLD_ALIGNED)),
        ("ID derivatives", lambda: module.inverse_dynamics_derivatives(q, qd, x),
         lambda: pin.computeRNEADerivatives(model, data, q, qd, x),
         lambda: module.inverse_dynamics_derivatives(Q, QD, X, threads=1),
         lambda k: pin.computeRNEADerivatives(model, data, Q[k], QD[k], X[k])),
        ("FD derivatives", lambda: module.forward_dynamics_derivatives(q, qd, x),
         lambda: pin.computeABADerivatives(model, data, q, qd, x),
         lambda: module.forward_dynamics_derivatives(Q, QD, X, threads=1),
         lambda k: pin.computeABADerivatives(model, data, Q[k], QD[k], X[k])),
        ("M^-1", lambda: module.mass_matrix_inverse(q), lambda: pin.computeMinverse(model, data, q),
         lambda: module.mass_matrix_inverse(Q, threads=1), lambda k: pin.computeMinverse(model, data, Q[k])),
        ("terms", lambda: module.terms(q, qd), lambda: pin.computeAllTerms(model, data, q, qd),
         lambda: module.terms(Q, QD, threads=1), lambda k: pin.computeAllTerms(model, data, Q[k], QD[k])),
        ("M, C, g apart", lambda: (module.M(q), module.C(q, qd), module.g(q)), lambda: pin.computeAllTerms(model, data, q, qd),
         lambda: (module.M(Q, threads=1), module.C(Q, QD, threads=1), module.g(Q, threads=1)),
         lambda k: pin.computeAllTerms(model, data, Q[k], QD[k])),
    ]
    rows = []
    for label, ours, theirs, ours_batch, theirs_one in cases:
        single, pin_single = timer.per_call(ours), timer.per_call(theirs)
        batch = timer.per_state(ours_batch, args.batch)

        def loop(theirs_one=theirs_one):
            for k in range(count):
                theirs_one(k)

        pin_batch = timer.per_state(loop, count)
        rows.append([name, label, fmt(pin_single), fmt(single), f"{pin_single / single:.2f}",
                     fmt(pin_batch), fmt(batch), f"{pin_batch / batch:.1f}"])
    return rows


def ratio_cell(value: float | None, base: float | None, note: str = "") -> str:
    if value is None:
        return f"n/a ({note})" if note else "n/a"
    text = fmt(value)
    if base:
        text += f" (×{value / base:.1f})" if value / base >= 1.95 else f" (×{value / base:.2f})"
    return text + (f" [{note}]" if note else "")


def report(results: list[dict]) -> str:
    out: list[str] = []
    for kind, label in (("single", "Single call, time per call (median)"), ("batch", None)):
        if kind == "batch":
            label = (f"Batch of {results[0]['N']:,} states, time per state (rrpgen: one batched call; "
                     "Pinocchio: Python loop; RTB: its own (N, n) call; lambdify: numpy over columns)")
        out.append(f"\n## {label}\n")
        headers = ["arm", "function", "rrpgen", "Pinocchio", "RTB", "sympy.lambdify"]
        rows = []
        for r in results:
            for f in FUNCTIONS:
                base = r[kind]["rrpgen", f]
                notes = r["batch_notes"] if kind == "batch" else {k: v for k, v in r["batch_notes"].items() if "fails" in v}
                rows.append([r["name"], f, fmt(base),
                             *(ratio_cell(r[kind].get((tool, f)), base, notes.get((tool, f), ""))
                               for tool in TOOLS[1:])])
        out.append(table(headers, rows, text_columns=2))
    out.append("\n(×k) = peer time / rrpgen time: k > 1 means rrpgen is faster.")

    out.append("\n## Python overhead of one rrpgen call\n")
    headers = ["arm", "function", "wrapper call", "raw cffi call", "C per state", "wrapper - C", "cffi - C", "wrapper / C"]
    rows = []
    for r in results:
        for f in FUNCTIONS:
            o = r["overhead"][f]
            rows.append([r["name"], f, fmt(o["wrapper"]), fmt(o["cffi"]), fmt(o["c"]),
                         fmt(o["wrapper"] - o["c"]) if o["wrapper"] else "-",
                         fmt(o["cffi"] - o["c"]) if o["cffi"] else "-", f"{o['wrapper'] / o['c']:.0f}"])
        t = r["overhead"]["trivial"]
        rows.append([r["name"], t["name"], fmt(t["wrapper"]), "", "", "", "", ""])
    out.append(table(headers, rows, text_columns=2))
    out.append("\nwrapper call: module.M(q) etc. on float64 arrays (argument checks, output allocation, cffi); "
               "raw cffi call: lib.<robot>_M on prebuilt pointers; C per state: one batched call with out= on "
               "1,000 states (cache-resident) / 1,000.  The three are timed interleaved, in rounds.")

    out.append("\n## Agreement with rrpgen on the same DH rows (max |peer - rrpgen| over 5 random states)\n")
    tools = ["pinocchio", "rtb (same rows)", "lambdify", "lambdify (numpy batch)"]
    headers = ["arm", "function", *tools]
    rows = []
    for r in results:
        for f in FUNCTIONS:
            cells = []
            for tool in tools:
                value = r["agreement"].get((tool, f))
                cells.append("-" if value is None else f"{value:.1e}")
            rows.append([r["name"], f, *cells])
    out.append(table(headers, rows, text_columns=2))
    out.append("\nC: Pinocchio's computeCoriolisMatrix and RTB's coriolis are each one valid Coriolis matrix; they "
               "need not equal rrpgen's Christoffel matrix entry by entry (C q̇ agrees when ID agrees).")
    out.append("\n## Notes\n")
    for r in results:
        for note in r["notes"]:
            out.append(f"- {r['name']}: {note}")
    return "\n".join(out)


def plot(results: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, len(results), figsize=(4.5 * len(results), 7), squeeze=False)
    colors = {"rrpgen": "tab:green", "pinocchio": "tab:blue", "rtb": "tab:orange", "lambdify": "tab:purple"}
    width = 0.2
    for column, r in enumerate(results):
        for row, kind in enumerate(("single", "batch")):
            axis = axes[row][column]
            for i, tool in enumerate(TOOLS):
                values = [r[kind].get((tool, f)) or np.nan for f in FUNCTIONS]
                axis.bar([k + (i - 1.5) * width for k in range(len(FUNCTIONS))], [v * 1e6 for v in values],
                         width, label=tool, color=colors[tool])
            axis.set_yscale("log")
            axis.set_xticks(range(len(FUNCTIONS)), FUNCTIONS)
            axis.set_title(f"{r['name']}: " + ("one call" if kind == "single" else f"per state, batch {r['N']:,}"))
            axis.set_ylabel("µs (log)")
            axis.grid(axis="y", alpha=0.3, which="both")
    axes[0][0].legend(fontsize=8)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    print(f"\nplot written to {path}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--arms", nargs="+", metavar="ARM", help=f"arm names in examples/ or spec paths (default {' '.join(DEFAULT_ARMS)})")
    parser.add_argument("--batch", type=int, default=20_000, metavar="N", help="states in a batch (default 20000)")
    parser.add_argument("--quick", action="store_true", help="short run for smoke tests (small batch, short loops)")
    parser.add_argument("--plot", type=Path, default=DEFAULT_PLOT, metavar="PATH", help=f"PNG to write (default {DEFAULT_PLOT.relative_to(ROOT)})")
    parser.add_argument("--no-plot", action="store_true", help="write no plot")
    parser.add_argument("--no-controllers", action="store_true", help="skip the table of controller kernels")
    parser.add_argument("--inline-limit", type=int, default=5000, metavar="OPS",
                        help="lambdify a kernel's fully inlined expressions when they have at most this many ops (default 5000)")
    parser.add_argument("--rtb-budget", type=float, default=2.0, metavar="S",
                        help="seconds one RTB batch pass may take; slower calls are timed on fewer states (default 2)")
    args = parser.parse_args(argv)
    if args.quick:
        args.batch = min(args.batch, 1000)
        args.rtb_budget = min(args.rtb_budget, 0.2)
        timer = Timer(budget=0.02, repeats=3)
    else:
        timer = Timer(budget=0.3, repeats=5)
    specs, notes = find_specs(args.arms, DEFAULT_ARMS)
    for note in notes:
        print(f"note: {note}")
    results = []
    for name, path in specs:
        print(f"benchmarking {name} ({path}) ...", file=sys.stderr, flush=True)
        start = time.perf_counter()
        results.append(bench_arm(name, path, args, timer))
        print(f"  {name} done in {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
    if not results:
        print("no specs to benchmark")
        return 1
    import pinocchio
    import sympy
    versions = [f"numpy {np.__version__}", f"pin {pinocchio.__version__}", f"sympy {sympy.__version__}"]
    try:
        import roboticstoolbox
        versions.append(f"roboticstoolbox {roboticstoolbox.__version__}")
    except ImportError:
        versions.append("roboticstoolbox not installed")
    print(f"\nrrpgen vs peers, from Python {sys.version.split()[0]} ({', '.join(versions)}), {os.cpu_count()} cpus")
    print(report(results))
    if not args.no_controllers:
        rows = []
        for name, path in specs:
            print(f"benchmarking the controller kernels of {name} ...", file=sys.stderr, flush=True)
            rows += bench_controllers(name, path, args, timer)
        print("\nController kernels (single call, and per state in a batch; ratio = Pinocchio / rrpgen)")
        print(table(["arm", "kernel", "Pinocchio", "rrpgen", "ratio", "Pin. batch", "rrpgen batch", "ratio"], rows, text_columns=2))
    if not args.no_plot:
        plot(results, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
