"""Operations of the derivative kernels: forward mode on the tape against Carpentier and Mansard's
analytical algorithm, and what the build keeps.

For each arm (example specs by name, or paths; random arms of our own with ``--random``) it builds
the kernels (derive and optimize) three times: with (∂τ/∂q, ∂τ/∂q̇) by forward mode alone, by the
analytical algorithm alone, and by both as every build does (it keeps the cheaper a kernel at a
time), and prints the operations of ``inverse_dynamics_derivatives`` and
``forward_dynamics_derivatives`` (∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹) of each.  Operation counts are exact
and the same on every machine.

    python benchmarks/derivatives.py                          # the example arms and random arms
    python benchmarks/derivatives.py --arms panda --random 7 12
    python benchmarks/derivatives.py --floating path/to/solo12.urdf
"""

from __future__ import annotations

import argparse
from pathlib import Path

from arms import EXAMPLES, find_specs, table

from rrpgen.derive.dynamics import DERIVATIVE_ALGORITHMS, derive
from rrpgen.frontends.robot import as_robot
from rrpgen.frontends.spec import parse_spec
from rrpgen.kernels.optimize import optimize
from rrpgen.testing import random_arm

ARMS = ("rrp", "puma560", "stanford", "ur5", "panda", "twin_rrp")


def counts(chain) -> list:
    """[n, ∂τ forward, analytic, kept, ∂q̈ forward, analytic, kept] for ``chain``: the kernels of a
    build by forward mode alone, by the analytical algorithm alone and by both."""
    def kernels(algorithms: tuple[str, ...]) -> dict[str, int]:
        dynamics = derive(chain, with_derivatives=True, derivative_algorithms=algorithms)
        return {k.name: k.ops for k in optimize(dynamics).kernels}

    builds = [kernels(("forward",)), kernels(("analytic",)), kernels(DERIVATIVE_ALGORITHMS)]
    return [chain.coordinates.n, *(build[name] for name in ("inverse_dynamics_derivatives", "forward_dynamics_derivatives")
                                   for build in builds)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", nargs="*", help=f"example names or spec paths (default: {' '.join(ARMS)})")
    parser.add_argument("--floating", nargs="*", default=["biped.urdf"],
                        help="URDF files (in examples/ or paths) built on a floating base (default biped.urdf)")
    parser.add_argument("--random", type=int, nargs="*", default=[4, 6, 7, 9, 12],
                        help="random arms of these sizes, both conventions (default 4 6 7 9 12)")
    args = parser.parse_args()
    specs, notes = find_specs(args.arms, ARMS)
    rows = []
    for name, path in specs:
        rows.append([name, *counts(as_robot(path).numeric(()))])
    for name in args.floating:
        path = name if Path(name).is_file() else EXAMPLES / name
        rows.append([f"{Path(name).stem} (floating)", *counts(as_robot(path, floating_base=True).numeric(()))])
    for n in args.random:
        for convention in ("standard", "modified"):
            rows.append([f"random {n} {convention}", *counts(as_robot(parse_spec(random_arm(n, n, convention))).numeric(()))])
    headers = ["arm", "n", "∂τ forward", "∂τ analytic", "∂τ built", "∂q̈ forward", "∂q̈ analytic", "∂q̈ built"]
    print(table(headers, rows))
    for note in notes:
        print(note)


if __name__ == "__main__":
    main()
