"""Operations of the derivative kernels: forward mode on the tape against Carpentier and Mansard's
analytical algorithm, and what the build keeps.

For each arm (example specs by name, or paths; random arms of our own with ``--random``) it derives
(∂τ/∂q, ∂τ/∂q̇) both ways on one tape, then ∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹ from each (the
``forward_dynamics_derivatives`` kernel), counts each kernel's operations after the optimizer's
program pass, and prints them beside the build's kernels (``rrpgen.compiler``'s pipeline, which keeps
the cheaper a kernel at a time).  A robot the analytical algorithm does not cover (a floating base,
mimic joints) shows forward mode only.  Operation counts are exact and the same on every machine.

    python benchmarks/derivatives.py                          # the example arms and random arms
    python benchmarks/derivatives.py --arms panda --random 7 12
"""

from __future__ import annotations

import argparse

from arms import find_specs, table

from rrpgen.arithmetic import count_ops
from rrpgen.derive import derivatives, rnea_derivatives
from rrpgen.derive.dynamics import derive
from rrpgen.derive.frames import bodies, frames
from rrpgen.frontends.robot import as_robot
from rrpgen.frontends.spec import parse_spec
from rrpgen.kernels.optimize import optimize, program
from rrpgen.testing import random_arm

ARMS = ("rrp", "puma560", "stanford", "ur5", "panda", "twin_rrp")


def ops(tape, outputs: list) -> int:
    """Operations of ``outputs``' straight-line program (the count a kernel reports)."""
    temps, results = program(tape, outputs)
    return sum(count_ops(e) for _, e in temps) + sum(count_ops(e) for e in results)


def flat(matrices) -> list:
    return [entry for matrix in matrices for row in matrix for entry in row]


def counts(chain) -> list:
    """[n, ∂τ forward, analytic, kept, ∂q̈ forward, analytic, kept] for ``chain``."""
    dynamics = derive(chain, with_derivatives=True)
    kept = {k.name: k.ops for k in optimize(dynamics).kernels}
    tape, coordinates = dynamics.tape, dynamics.coordinates
    candidates = [derivatives.inverse_dynamics_derivatives(coordinates, tape, dynamics.tau)]
    if rnea_derivatives.applies(chain):
        candidates.append(rnea_derivatives.inverse_dynamics_derivatives(chain, tape, frames(chain, tape), bodies(chain, tape)))
    dtau = [ops(tape, flat(c)) for c in candidates]
    dqdd = [ops(tape, flat(derivatives.forward_dynamics_derivatives(coordinates, tape, dynamics.M, c, dynamics.qdd)))
            for c in candidates]
    missing = ["-"] * (2 - len(candidates))
    return [coordinates.n, *dtau, *missing, kept["inverse_dynamics_derivatives"], *dqdd, *missing,
            kept["forward_dynamics_derivatives"]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", nargs="*", help=f"example names or spec paths (default: {' '.join(ARMS)})")
    parser.add_argument("--random", type=int, nargs="*", default=[4, 6, 7, 9, 12],
                        help="random arms of these sizes, both conventions (default 4 6 7 9 12)")
    args = parser.parse_args()
    specs, notes = find_specs(args.arms, ARMS)
    rows = []
    for name, path in specs:
        rows.append([name, *counts(as_robot(path).numeric(()))])
    for n in args.random:
        for convention in ("standard", "modified"):
            rows.append([f"random {n} {convention}", *counts(as_robot(parse_spec(random_arm(n, n, convention))).numeric(()))])
    headers = ["arm", "n", "∂τ forward", "∂τ analytic", "∂τ kept", "∂q̈ forward", "∂q̈ analytic", "∂q̈ kept"]
    print(table(headers, rows))
    for note in notes:
        print(note)


if __name__ == "__main__":
    main()
