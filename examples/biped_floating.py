"""A floating base: the biped of examples/biped.urdf (a torso free in the world, two legs of a hip
and a knee each) in free fall, and the joint torques and foot forces that hold it standing.

1. Free fall.  With no joint torque and nothing touching it, the robot's centre of mass falls as
   z_c(0) + ż_c(0) t - g t²/2 whatever its legs do, and its energy stays constant.  The motion is integrated with
   semi-implicit Euler on the configuration space: v += dt forward_dynamics(q, v, 0), then
   q = integrate(q, v, dt) (the base's pose by the exponential of its twist).  The centre of mass
   height is read from the potential energy, P = m g z_c, with m the robot's mass (M's first entry),
   and its initial rate by a central difference of it along the motion.
2. Standing.  Both feet flat on the ground, at rest: the generalized gravity g(q) must be balanced
   by the joint torques τ and the ground's wrench on each foot w = (force, moment; world axes, at
   the foot frame's origin), g = Sᵀ τ + Σ J_footᵀ w, with J_foot each foot frame's Jacobian.  Two
   feet give more unknowns (16) than equations (10): the smallest solution in the least-squares
   sense is taken.

    python examples/biped_floating.py                 # 0.5 s of free fall, then the standing torques
    python examples/biped_floating.py --time 1.0

Prints a summary; exits with status 1 if the fall leaves that of a point by more than 1 mm, the energy
drifts by more than 0.1 %, or the standing balance leaves a residual above 1e-9 N.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import rrpgen

URDF = Path(__file__).resolve().parent / "biped.urdf"
GRAVITY = 9.81


def free_fall(robot, duration: float, step: float = 1e-4) -> tuple[float, float, float]:
    """(drop of the centre of mass, the drop of a point thrown as it was, relative energy drift)
    after ``duration`` seconds."""
    q = np.concatenate([[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], [0.4, -0.8, -0.2, -0.5]])  # legs bent, at rest
    v = np.zeros(robot.nv)
    v[3:6] = [0.0, 0.5, 0.0]  # the torso pitching: the legs swing, the centre of mass still falls straight
    mass = robot.M(q)[0, 0]
    height = robot.potential_energy(q) / (mass * GRAVITY)
    h = 1e-6
    rising = (robot.potential_energy(robot.integrate(q, v, h)) - robot.potential_energy(robot.integrate(q, v, -h))) / (
        2 * h * mass * GRAVITY)
    energy = robot.kinetic_energy(q, v) + robot.potential_energy(q)
    zero = np.zeros(robot.nv)
    steps = int(round(duration / step))
    for _ in range(steps):
        v = v + step * robot.forward_dynamics(q, v, zero)
        q = robot.integrate(q, v, step)
    t = steps * step
    drop = height - robot.potential_energy(q) / (mass * GRAVITY)
    drift = abs(robot.kinetic_energy(q, v) + robot.potential_energy(q) - energy) / abs(energy)
    return drop, GRAVITY * t**2 / 2 - rising * t, drift


def standing(robot) -> tuple[np.ndarray, np.ndarray, float]:
    """(joint torques, foot wrenches (2, 6), residual) that hold the biped at rest on both feet."""
    joints = np.array([0.3, -0.6, 0.3, -0.6])
    q = np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], joints])
    q[2] = -robot.forward_kinematics(q)[:, 2, 3].min()  # lift the torso until the feet touch z = 0
    J = robot.jacobian(q)  # (feet, 6, nv): each foot's velocity and angular velocity, world axes
    selection = np.vstack([np.zeros((6, 4)), np.eye(4)])  # joint torques act on the joints' rows only
    A = np.hstack([selection, J[0].T, J[1].T])
    gravity = robot.g(q)
    solution = np.linalg.lstsq(A, gravity, rcond=None)[0]
    return solution[:4], solution[4:].reshape(2, 6), float(np.abs(A @ solution - gravity).max())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time", type=float, default=0.5, help="seconds of free fall (default 0.5)")
    args = parser.parse_args(argv)
    robot = rrpgen.build(URDF, floating_base=True)
    print(f"biped: {len(robot.joint_names)} joints ({', '.join(robot.joint_names)}) on a floating base, "
          f"nq = {robot.nq}, nv = {robot.nv}, frames {', '.join(robot.frame_names)}")
    drop, expected, drift = free_fall(robot, args.time)
    print(f"free fall for {args.time:g} s: the centre of mass dropped {drop:.6f} m (g t^2/2 - z_c'(0) t = "
          f"{expected:.6f} m), energy drift {drift:.1e}")
    torques, wrenches, residual = standing(robot)
    weight = robot.M(np.r_[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0])[0, 0] * GRAVITY
    print("standing: joint torques " + ", ".join(f"{name} {tau:+.3f} N m" for name, tau in zip(robot.joint_names, torques)))
    for side, wrench in zip(("left", "right"), wrenches):
        print(f"  ground on the {side} foot: force {wrench[:3].round(3)} N, moment {wrench[3:].round(3)} N m")
    print(f"  vertical forces {wrenches[:, 2].sum():.3f} N = weight {weight:.3f} N; residual {residual:.1e}")
    ok = (abs(drop - expected) < 1e-3 and drift < 1e-3 and residual < 1e-9
          and abs(wrenches[:, 2].sum() - weight) < 1e-9 * weight)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
