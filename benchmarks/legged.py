"""Trees on floating bases against Pinocchio: a quadruped (Solo 12) and a humanoid (Talos, full),
as example-robot-data publishes them, each read by rrpgen with ``floating_base=True`` and by
Pinocchio's own parser on a ``JointModelFreeFlyer``.

For M, g, inverse dynamics (ID) and forward dynamics (FD) it times, from Python:

- **rrpgen single**: one call on arrays of shape (nq,) / (nv,), median of timeit loops;
- **rrpgen batch**: one call on (N, ...) arrays with ``threads=1``, per state (its new result is
  the array of the call before, which the loop let go of: docs/functions.md); and the same call
  writing into a preallocated ``out=`` (Pinocchio's calls write into their ``data``);
- **Pinocchio**: ``crba``, ``computeGeneralizedGravity``, ``rnea`` and ``aba`` on its own model of
  the file, one call (a batch would be a Python loop of these).

Ratios are rrpgen's time / Pinocchio's (< 1: rrpgen is faster); the issue's targets are single
calls at most 0.5 (goal 0.25) and batches at most 0.1 (goal 0.05).  Talos has 12 mimic joints
(its grippers): rrpgen's model has them as mimic joints (32 coordinates), Pinocchio's as joints of
their own (44), as Pinocchio reads the file; the agreement check carries Pinocchio's results into
rrpgen's coordinates.  Before timing, every function is checked against Pinocchio at random states.
It also prints each robot's structure: the structural nonzeros of M (the entries between a joint
and its ancestors) against the operations of rrpgen's M kernel, and the cold build's stages (from
the build that made the module, when this run made it; ``--force`` rebuilds); ``--chain`` adds a
random serial chain of as many revolute joints on a floating base (``rrpgen.testing.random_arm``),
whose M is dense, for the operations a nonzero costs without branches.

Run from the repository root (the first run builds both robots: minutes)::

    python benchmarks/legged.py
    python benchmarks/legged.py --robots solo12 --batch 2000 --quick
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
import time
import timeit
from importlib import metadata
from pathlib import Path

import numpy as np
from arms import table

ROBOTS = {"solo12": "solo_description/robots/solo12.urdf", "talos": "talos_data/robots/talos_full_v2.urdf"}


def urdf(name: str) -> Path | None:
    """The file of example-robot-data's ``name`` (ROBOTS), None if the package is missing."""
    try:
        files = metadata.distribution("example-robot-data").files or []
    except metadata.PackageNotFoundError:
        return None
    suffix = "/robots/" + ROBOTS[name]
    return next((Path(f.locate()) for f in files if str(f).endswith(suffix)), None)


def per_call(call, repeat: int, budget: float) -> float:
    """Median seconds of one ``call()``, over ``repeat`` loops of about ``budget`` seconds each."""
    count = max(1, int(budget / max(timeit.timeit(call, number=3) / 3, 1e-9)))
    return statistics.median(timeit.timeit(call, number=count) / count for _ in range(repeat))


def structural_nonzeros(chain) -> int:
    """The entries of M's upper triangle that ``chain``'s tree lets be nonzero: two coordinates
    couple where a joint of one (the coordinate's own or one that mimics it) is a joint of the
    other or an ancestor of one; a floating base's six velocities couple with every coordinate."""
    def lineage(joint: int) -> set[int]:
        line = set()
        while joint >= 0:
            line.add(joint)
            joint = chain.parent[joint]
        return line

    groups = {i: {i} for i, joint in enumerate(chain.joints) if joint.follows is None}
    for i, joint in enumerate(chain.joints):
        if joint.follows is not None:
            groups[joint.follows[0]].add(i)
    lines = [lineage(i) for i in range(chain.n)]
    own = list(groups)
    count = sum(any(a in lines[b] or b in lines[a] for a in groups[x] for b in groups[y])
                for k, x in enumerate(own) for y in own[k:])
    base = 6 if chain.floating else 0
    return count + base * (base + 1) // 2 + base * len(own)


def chain_of(joints: int) -> list:
    """The structure row of a random serial chain of ``joints`` revolute joints on a floating base."""
    from rrpgen.compiler import Options, build
    from rrpgen.testing import random_arm

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"chain{joints}.yaml"
        path.write_text(random_arm(0, joints, "modified", "R" * joints)
                        + "base: {floating: true, mass: 5, inertia: {xx: 0.1, yy: 0.1, zz: 0.1}}\n")
        result = build(path, Options())
    nv = joints + 6
    source = (result.package / f"{result.robot.name}.c").read_text()
    ops = int(re.search(r"Joint-space mass matrix[^*]*?([\d,]+) operations", source).group(1).replace(",", ""))
    nonzeros = nv * (nv + 1) // 2
    return [f"chain of {joints}", f"{joints} + 6", "-", nonzeros, ops, f"{ops / nonzeros:.1f}", "-", "-", "-"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="rrpgen vs Pinocchio on floating-base trees")
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS), choices=list(ROBOTS))
    parser.add_argument("--batch", type=int, default=10_000, help="states in a batch (default 10,000)")
    parser.add_argument("--repeat", type=int, default=7, help="timing loops, median taken (default 7)")
    parser.add_argument("--quick", action="store_true", help="short loops: a smoke test")
    parser.add_argument("--force", action="store_true", help="rebuild (cold) instead of using the cache")
    parser.add_argument("--chain", action="store_true", help="also build a serial chain of the same n (minutes)")
    args = parser.parse_args(argv)
    try:
        import pinocchio as pin
    except ImportError:
        print("Pinocchio is not installed (pip install '.[bench]'); nothing to compare with")
        return 0
    import rrpgen
    from rrpgen.compiler import Options, build
    from rrpgen.testing.pinocchio import PinocchioUrdf

    budget = 0.02 if args.quick else 0.2
    rows, structure = [], []
    for name in args.robots:
        path = urdf(name)
        if path is None:
            print(f"{name}: example-robot-data is not installed (pip install '.[test]'), skipped")
            continue
        start = time.perf_counter()
        result = build(path, Options(), force=args.force, floating_base=True)
        elapsed = time.perf_counter() - start
        module = rrpgen.build(path, floating_base=True)
        text = path.read_text()
        oracle = PinocchioUrdf(text, floating_base=True)
        model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
        data = model.createData()
        rng = np.random.default_rng(0)
        count = args.batch
        q = np.concatenate([rng.uniform(-1, 1, (count, 3)), rng.normal(size=(count, 4)),
                            rng.uniform(-1, 1, (count, module.nq - 7))], axis=1)
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
        v, a = rng.uniform(-1, 1, (2, count, module.nv))
        tau = module.inverse_dynamics(q, v, a)
        worst = 0.0
        for k in range(3):
            for mine, theirs in ((module.M(q[k]), oracle.M(q[k])), (module.g(q[k]), oracle.g(q[k])),
                                 (module.inverse_dynamics(q[k], v[k], a[k]), oracle.tau(q[k], v[k], a[k])),
                                 (module.forward_dynamics(q[k], v[k], tau[k]), a[k])):
                worst = max(worst, float(np.abs(mine - theirs).max() / max(1.0, np.abs(theirs).max())))
        x = oracle.configuration(q[0])
        full_v = oracle.joints(v[0])
        full_tau = pin.rnea(model, data, x, full_v, oracle.joints(a[0]))
        calls = {
            "M": (lambda: module.M(q[0]), lambda out=None: module.M(q, threads=1, out=out), lambda: pin.crba(model, data, x)),
            "g": (lambda: module.g(q[0]), lambda out=None: module.g(q, threads=1, out=out),
                  lambda: pin.computeGeneralizedGravity(model, data, x)),
            "ID": (lambda: module.inverse_dynamics(q[0], v[0], a[0]),
                   lambda out=None: module.inverse_dynamics(q, v, a, threads=1, out=out),
                   lambda: pin.rnea(model, data, x, full_v, full_v)),
            "FD": (lambda: module.forward_dynamics(q[0], v[0], tau[0]),
                   lambda out=None: module.forward_dynamics(q, v, tau, threads=1, out=out),
                   lambda: pin.aba(model, data, x, full_v, full_tau)),
        }
        for function, (single, batch, peer) in calls.items():
            t_single, t_peer = per_call(single, args.repeat, budget), per_call(peer, args.repeat, budget)
            t_batch = per_call(batch, max(3, args.repeat // 2), budget) / count
            out = np.empty_like(batch())  # written once, so its pages are mapped before the timing
            t_out = per_call(lambda: batch(out=out), max(3, args.repeat // 2), budget) / count
            rows.append([name, function, f"{t_single * 1e6:.2f}", f"{t_batch * 1e6:.3f}", f"{t_out * 1e6:.3f}",
                         f"{t_peer * 1e6:.2f}", f"{t_single / t_peer:.2f}", f"{t_batch / t_peer:.3f}",
                         f"{t_out / t_peer:.3f}"])
        chain = result.robot.chain
        coordinates = chain.coordinates
        nonzeros = structural_nonzeros(chain)
        source = (result.package / f"{result.robot.name}.c").read_text()
        ops = int(re.search(r"Joint-space mass matrix[^*]*?([\d,]+) operations", source).group(1).replace(",", ""))
        stages = ", ".join(f"{stage} {seconds:.1f} s" for stage, seconds in result.timings) if not result.cached else "cached"
        structure.append([name, f"{len(coordinates.names)} + 6", f"{model.nv}", nonzeros, ops,
                          f"{ops / nonzeros:.1f}", f"{worst:.1e}",
                          f"{elapsed:.1f}" if not result.cached else "cached", stages])
        if args.chain:
            structure.append(chain_of(len(coordinates.names)))
    if structure:
        print(table(["robot", "rrpgen nv", "Pinocchio nv", "M nonzeros (upper)", "M ops", "ops per nonzero",
                     "worst rel. error", "build s", "stages"], structure, 1))
        print()
        print(table(["robot", "function", "rrpgen single µs", "rrpgen batch µs/state", "batch, out= µs/state",
                     "Pinocchio µs", "single ratio", "batch ratio", "batch out= ratio"], rows, 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
