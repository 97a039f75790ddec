"""Inverse dynamics of the Panda over 10^7 states held as a dask.array, on a Dask cluster.

The module that ``rrpgen.build`` returns, and each of its functions, pickle as the robot's
description and build options (``rrpgen.remote``): a worker that receives
``panda.inverse_dynamics`` builds the same robot once, from its own rrpgen cache (on one machine,
the cache the driver filled) or by compiling it, and then calls the compiled C on its blocks.

By default the script starts a ``dask.distributed.LocalCluster`` of worker processes on this
machine; ``--scheduler tcp://host:8786`` runs the same code on a real cluster (its workers need
rrpgen and a C compiler, or a warm cache).  It draws random states block by block on the workers,
evaluates ``inverse_dynamics`` block by block with ``map_blocks`` (``threads=1`` inside a worker:
Dask's workers are the parallelism), reduces the result to a checksum, checks a sample of states
against a local call, and prints the throughput.

    python examples/dask_sweep.py                          # 10^7 states, 2 worker processes
    python examples/dask_sweep.py --states 100000 --workers 2
    python examples/dask_sweep.py --scheduler tcp://10.0.0.5:8786

Exits with status 1 if the sample disagrees with the local call (beyond 1e-12 relative).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

import rrpgen

try:
    import dask.array as da
    from dask.distributed import Client, LocalCluster
except ImportError:
    sys.exit("dask_sweep.py needs dask and distributed: pip install '.[dask]'")

HERE = Path(__file__).resolve().parent
SPEC = HERE / "panda.yaml"


def states(count: int, chunk: int, n: int, seed: int) -> tuple:
    """q, qd, qdd as dask arrays of shape (count, n), drawn on the workers block by block."""
    generator = da.random.default_rng(seed)
    return tuple(generator.uniform(low, high, size=(count, n), chunks=(chunk, n))
                 for low, high in ((-np.pi, np.pi), (-2.0, 2.0), (-5.0, 5.0)))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=10_000_000, help="states to evaluate (default 10^7)")
    parser.add_argument("--chunk", type=int, default=250_000, help="states per block (default 250,000)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 2, help="LocalCluster worker processes")
    parser.add_argument("--scheduler", help="address of a running scheduler instead of a LocalCluster")
    parser.add_argument("--sample", type=int, default=1000, help="states checked against a local call")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    panda = rrpgen.build(SPEC)
    cluster = None if args.scheduler else LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                                       dashboard_address=None)
    with Client(args.scheduler or cluster) as client:
        workers = len(client.scheduler_info()["workers"])
        q, qd, qdd = states(args.states, min(args.chunk, args.states), panda.n, args.seed)
        tau = da.map_blocks(panda.inverse_dynamics, q, qd, qdd, threads=1, dtype=float)
        start = time.perf_counter()
        warm = tau[: min(workers * args.chunk, args.states)].sum().compute()  # a block per worker: each loads the robot
        warm_up = time.perf_counter() - start
        start = time.perf_counter()
        checksum = float(tau.sum().compute())
        elapsed = time.perf_counter() - start
        rows = np.random.default_rng(args.seed).choice(args.states, size=min(args.sample, args.states), replace=False)
        rows.sort()
        sample = [array[rows].compute() for array in (q, qd, qdd, tau)]
    if cluster is not None:
        cluster.close()
    local = panda.inverse_dynamics(*sample[:3])
    error = float(np.abs(sample[3] - local).max() / max(1.0, np.abs(local).max()))
    print(f"robot {panda.__name__.rsplit('_', 1)[0]}: {panda.n} joints; {workers} Dask workers"
          f"{' (LocalCluster processes)' if cluster else ' at ' + args.scheduler}")
    print(f"states: {args.states:,} in blocks of {min(args.chunk, args.states):,}; first blocks (workers load the robot): "
          f"{warm_up:.2f} s (checksum {warm:.6g})")
    print(f"inverse dynamics of all states (drawn on the workers, summed): {elapsed:.2f} s, "
          f"{args.states / elapsed / 1e6:.2f} million states/s, checksum {checksum:.9g}")
    print(f"sample of {len(rows)} states against a local call: max relative difference {error:.2e}")
    return 0 if error <= 1e-12 else 1


if __name__ == "__main__":
    raise SystemExit(main())
