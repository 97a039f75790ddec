"""The regressor Y(q, qd, qdd) and base regressor Y_b against Pinocchio's
``computeJointTorqueRegressor``, and what runtime parameters cost, from Python.

For each arm (default panda, from ``examples/``): rrpgen's ``regressor`` and ``base_regressor``
on one state, and per state in one batched call of N states (``threads=1``, with and without a
preallocated ``out=``); Pinocchio's call on one state and in a Python loop over the states, with a
model built from the same DH rows (``rrpgen.testing.pinocchio``).  Then ``inverse_dynamics`` of the
constant build against a build with every spec parameter at run time (``runtime: all``, for the
Panda its lengths: the kernels keep them as inputs), single call and per state in a batch.  Medians over repeats; ratio = Pinocchio / rrpgen (> 1: rrpgen
is faster).  The two are checked against each other first (modified DH: column for column).
Timings are printed, never asserted.

    python benchmarks/regressor.py                 # panda, batch of 20,000
    python benchmarks/regressor.py --arms rrp panda --batch 5000
"""

from __future__ import annotations

import argparse
import statistics
import sys
import timeit
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from arms import find_specs  # noqa: E402


def per_call(function, number: int, repeat: int = 7) -> float:
    """Median seconds per call over ``repeat`` loops of ``number`` calls."""
    return statistics.median(timeit.repeat(function, number=number, repeat=repeat)) / number


def bench(name: str, path: Path, batch: int) -> list[str]:
    import pinocchio as pin
    from rrpgen.testing.pinocchio import PinocchioArm

    import rrpgen

    spec = rrpgen.load_spec(path)
    module, arm = rrpgen.build(path, regressor=True), PinocchioArm(spec)
    n = module.n
    rng = np.random.default_rng(0)
    Q, QD, QDD = (rng.uniform(-1, 1, (batch, n)) for _ in range(3))
    q, qd, qdd = Q[0], QD[0], QDD[0]
    ours = module.regressor(q, qd, qdd)
    theirs = pin.computeJointTorqueRegressor(arm.model, arm.data, q, qd, qdd)
    same = (f"{np.abs(ours[:, :theirs.shape[1]] - theirs).max():.1e}" if spec.convention == "modified"
            else "frames differ (standard DH)")
    out = np.empty((batch, n, len(module.inertial_parameter_names)))
    single = per_call(lambda: module.regressor(q, qd, qdd), 20000)
    pin_single = per_call(lambda: pin.computeJointTorqueRegressor(arm.model, arm.data, q, qd, qdd), 20000)
    per_state = per_call(lambda: module.regressor(Q, QD, QDD, threads=1), 3, 5) / batch
    per_state_out = per_call(lambda: module.regressor(Q, QD, QDD, out=out, threads=1), 3, 5) / batch
    count = min(batch, 2000)

    def loop():
        for k in range(count):
            pin.computeJointTorqueRegressor(arm.model, arm.data, Q[k], QD[k], QDD[k])

    pin_loop = per_call(loop, 1, 5) / count
    base_out = np.empty((batch, n, len(module.base_parameter_names)))
    base_single = per_call(lambda: module.base_regressor(q, qd, qdd), 20000)
    base_state = per_call(lambda: module.base_regressor(Q, QD, QDD, out=base_out, threads=1), 3, 5) / batch
    ops = {kernel: _ops(module, kernel) for kernel in ("regressor", "base_regressor")}
    return [
        f"{name}: n = {n}, p = {len(module.inertial_parameter_names)}, rrpgen vs Pinocchio max |diff| {same}",
        f"  single call:      rrpgen {single * 1e9:8.0f} ns   Pinocchio {pin_single * 1e9:8.0f} ns   ratio {pin_single / single:5.1f}",
        f"  per state, batch: rrpgen {per_state * 1e9:8.0f} ns   (out= {per_state_out * 1e9:6.0f} ns)   "
        f"Pinocchio loop {pin_loop * 1e9:8.0f} ns   rrpgen/Pinocchio {per_state / pin_loop:5.3f} (out= {per_state_out / pin_loop:5.3f})",
        f"  base regressor (r = {len(module.base_parameter_names)}, {ops['base_regressor']:,} ops vs {ops['regressor']:,}): "
        f"single {base_single * 1e9:6.0f} ns (ratio {pin_single / base_single:4.1f}), per state with out= "
        f"{base_state * 1e9:5.0f} ns ({base_state / pin_loop:5.3f} of Pinocchio's regressor)",
        *runtime_cost(name, path, batch),
    ]


def _ops(module, kernel: str) -> int:
    """The operation count that the generated C states for ``kernel``."""
    import re

    source = next(p for p in Path(module.__file__).parent.glob("*.c") if not p.name.endswith("_python.c")).read_text()
    return int(re.search(rf"\. (\d+) operations\. \*/\nvoid \w+?_{kernel}\(", source).group(1))


def runtime_cost(name: str, path: Path, batch: int) -> list[str]:
    """inverse_dynamics of the constant build against one with every parameter at run time."""
    import rrpgen

    constant, runtime = rrpgen.build(path), rrpgen.build(path, runtime="all")
    if not runtime.parameter_names:
        return [f"  runtime parameters: {name} has none"]
    n = constant.n
    rng = np.random.default_rng(1)
    Q, QD, QDD = (rng.uniform(-1, 1, (batch, n)) for _ in range(3))
    out = np.empty((batch, n))
    rows = []
    for label, module in (("constant", constant), (f"runtime ({', '.join(runtime.parameter_names)})", runtime)):
        single = per_call(lambda: module.inverse_dynamics(Q[0], QD[0], QDD[0]), 20000)
        state = per_call(lambda: module.inverse_dynamics(Q, QD, QDD, out=out, threads=1), 3, 5) / batch
        rows.append(f"  inverse_dynamics, {label}: {_ops(module, 'inverse_dynamics'):,} ops, single {single * 1e9:5.0f} ns, "
                    f"per state {state * 1e9:5.0f} ns")
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", nargs="+", metavar="ARM", help="example names or spec paths (default: panda)")
    parser.add_argument("--batch", type=int, default=20000, metavar="N", help="states in a batch (default 20,000)")
    parser.add_argument("--quick", action="store_true", help="a smoke test: the RRP arm, a batch of 1,000")
    args = parser.parse_args(argv)
    if args.quick:
        args.arms, args.batch = args.arms or ["rrp"], 1000
    specs, notes = find_specs(args.arms, ("panda",))
    for line in notes:
        print(line)
    for name, path in specs:
        print("\n".join(bench(name, path, args.batch)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
