"""Computed-torque control of both arms of the tree in examples/twin_rrp.yaml (two RRP arms on a
turning torso), with the module rrpgen generates from it.

Each arm follows its own smooth reference while the torso turns; the torso joint carries both arms,
so the arms' torques couple through it.  The controller is

    tau = inverse_dynamics(q, qd, qdd_r + Kd (qd_r - qd) + Kp (q_r - q)),

which, the model being exact, makes every joint's error obey e'' + Kd e' + Kp e = 0.  The plant is
the same model's forward_dynamics, integrated with a fixed-step fourth-order Runge-Kutta scheme
(numpy only).  The robot starts off its reference; the error decays exponentially.

    python examples/twin_rrp_control.py            # 3 s of motion, prints the tracking error
    python examples/twin_rrp_control.py --time 5

Prints a summary; exits with status 1 if the final tracking error exceeds 1e-4.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import rrpgen

SPEC = Path(__file__).resolve().parent / "twin_rrp.yaml"
KP, KD = 100.0, 20.0  # e'' + 20 e' + 100 e = 0: critically damped, time constant 0.1 s


def reference(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_r, qd_r, qdd_r at time t: the torso sways, each arm waves its own way (7 joints)."""
    amplitude = np.array([0.6, 0.8, 0.5, 0.1, -0.8, 0.4, 0.12])
    rate = np.array([1.0, 2.0, 1.5, 3.0, 1.7, 2.5, 2.2])
    offset = np.array([0.0, 0.0, 0.3, 0.3, 0.0, -0.3, 0.3])
    return (offset + amplitude * np.sin(rate * t), amplitude * rate * np.cos(rate * t),
            -amplitude * rate**2 * np.sin(rate * t))


def simulate(robot, duration: float, step: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Times and the tracking error |q - q_r| (max over the joints) along the closed loop."""

    def derivative(t: float, x: np.ndarray) -> np.ndarray:
        q, qd = x[:robot.n], x[robot.n:]
        q_r, qd_r, qdd_r = reference(t)
        tau = robot.inverse_dynamics(q, qd, qdd_r + KD * (qd_r - qd) + KP * (q_r - q))
        return np.concatenate([qd, robot.forward_dynamics(q, qd, tau)])

    q0, qd0, _ = reference(0.0)
    x = np.concatenate([q0 + 0.2, qd0])  # start 0.2 off the reference on every joint
    times = np.arange(0.0, duration + step / 2, step)
    errors = np.empty(len(times))
    for k, t in enumerate(times):
        errors[k] = np.abs(x[:robot.n] - reference(t)[0]).max()
        k1 = derivative(t, x)
        k2 = derivative(t + step / 2, x + step / 2 * k1)
        k3 = derivative(t + step / 2, x + step / 2 * k2)
        k4 = derivative(t + step, x + step * k3)
        x = x + step / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return times, errors


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--time", type=float, default=3.0, help="seconds of motion (default 3)")
    args = parser.parse_args(argv)
    robot = rrpgen.build(SPEC)
    times, errors = simulate(robot, args.time)
    print(f"{robot.n} joints ({', '.join(robot.joint_names)}), frames {', '.join(robot.frame_names)}")
    for t in (0.0, 0.25, 0.5, 1.0, args.time):
        print(f"  t = {t:4.2f} s: max tracking error {errors[np.searchsorted(times, t - 1e-9)]:.2e}")
    hands = robot.forward_kinematics(reference(args.time)[0])
    print(f"  hands at the end: left {hands[0][:3, 3].round(3)}, right {hands[1][:3, 3].round(3)}")
    return 0 if errors[-1] <= 1e-4 else 1


if __name__ == "__main__":
    sys.exit(main())
