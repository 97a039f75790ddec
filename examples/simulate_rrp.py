"""Simulate the paper's RRP arm with the module rrpgen generates from examples/rrp.yaml.

Two experiments, both integrated with scipy's DOP853 at tight tolerances:

1. Free motion under gravity (tau = 0) through ``forward_dynamics``.  Nothing dissipates energy, so
   the total energy ``kinetic_energy + potential_energy`` must stay constant; its relative drift,
   max |E(t) - E(0)| / |E(0)| over the integrator's steps, measures the integrator and the
   consistency of the generated M, C, g and energies together.  The prismatic joint d3 has no
   limits: under gravity it slides, and after a second or two it would have left the arm.  The
   default initial state throws it outward while link 2 swings, and the default horizon (1.2 s)
   ends while d3 is still between 0.2 and 0.7 m.
2. Computed-torque tracking of a smooth reference q_r(t) through ``inverse_dynamics``:
   tau = ID(q, qd, qdd_r + Kd (qd_r - qd) + Kp (q_r - q)), which with an exact model makes the error
   obey e'' + Kd e' + Kp e = 0.  The arm starts off the reference; the error decays exponentially.

    python examples/simulate_rrp.py                 # plots into examples/output/
    python examples/simulate_rrp.py --out /tmp/rrp  # elsewhere
    python examples/simulate_rrp.py --no-plots      # numbers only

Prints a summary; exits with status 1 if the energy drift exceeds 1e-6 or the settled tracking
error exceeds 1e-3.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import rrpgen

try:
    from scipy.integrate import solve_ivp
except ImportError:
    sys.exit("simulate_rrp.py needs scipy (and matplotlib for its plots): pip install '.[examples]'")

HERE = Path(__file__).resolve().parent
SPEC = HERE / "rrp.yaml"

RTOL, ATOL = 1e-10, 1e-12
# theta1, theta2, d3 and their rates: link 2 starts 0.5 rad from upright and is swung back, the
# prismatic link is thrown outward at 2 m/s.
FREE_X0 = np.array([0.0, 0.5, 0.3, 0.0, -2.0, 2.0])
D3_RANGE = (0.0, 1.0)  # where the 0.5 m prismatic link is still plausibly in its guide, m

WN, ZETA = 10.0, 1.0  # closed-loop natural frequency (rad/s) and damping of the tracking error
KP, KD = WN**2, 2 * ZETA * WN
INITIAL_ERROR = np.array([0.05, -0.05, 0.02])  # rad, rad, m
SETTLE = 1.0  # s after which the tracking error counts as settled (10 / WN)


def reference(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth joint-space reference: q_r, qd_r, qdd_r at time t (sines of different periods)."""
    amplitude = np.array([0.8, 0.4, 0.1])
    omega = 2 * np.pi * np.array([0.25, 0.4, 0.5])
    offset = np.array([0.0, 0.9, 0.35])
    s, c = np.sin(omega * t), np.cos(omega * t)
    return offset + amplitude * s, amplitude * omega * c, -amplitude * omega**2 * s


def free_motion(robot, duration: float):
    """Integrate tau = 0 from FREE_X0; return the solution, the energies at its steps and the drift."""
    n = robot.n
    zero = np.zeros(n)

    def rhs(_t, x):
        return np.concatenate([x[n:], robot.forward_dynamics(x[:n], x[n:], zero)])

    solution = solve_ivp(rhs, (0.0, duration), FREE_X0, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    if not solution.success:
        raise RuntimeError(f"free motion: {solution.message}")
    q, qd = np.ascontiguousarray(solution.y[:n].T), np.ascontiguousarray(solution.y[n:].T)
    energy = robot.kinetic_energy(q, qd) + robot.potential_energy(q)
    drift = float(np.max(np.abs(energy - energy[0])) / abs(energy[0]))
    return solution, energy, drift


def tracking(robot, duration: float):
    """Computed-torque control of the reference from an initial error; return times, q, q_r, tau."""
    n = robot.n

    def torque(t, x):
        q, qd = x[:n], x[n:]
        q_r, qd_r, qdd_r = reference(t)
        return robot.inverse_dynamics(q, qd, qdd_r + KD * (qd_r - qd) + KP * (q_r - q))

    def rhs(t, x):
        return np.concatenate([x[n:], robot.forward_dynamics(x[:n], x[n:], torque(t, x))])

    q_r0, qd_r0, _ = reference(0.0)
    x0 = np.concatenate([q_r0 + INITIAL_ERROR, qd_r0])
    solution = solve_ivp(rhs, (0.0, duration), x0, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    if not solution.success:
        raise RuntimeError(f"tracking: {solution.message}")
    t = np.linspace(0.0, duration, 2001)
    x = solution.sol(t).T
    q_ref = np.array([reference(s)[0] for s in t])
    tau = np.array([torque(s, xs) for s, xs in zip(t, x)])
    return t, x[:, :n], q_ref, tau


def plot(out: Path, robot, free, energy, track) -> list[Path]:
    try:
        import matplotlib
    except ImportError:
        sys.exit("the plots need matplotlib: pip install '.[examples]' (or run with --no-plots)")

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    units = ["rad" if name.startswith("theta") else "m" for name in robot.joint_names]
    written = []

    t = np.linspace(free.t[0], free.t[-1], 600)
    x = free.sol(t)
    fig, axes = plt.subplots(robot.n, 1, sharex=True, figsize=(7, 6))
    for k, ax in enumerate(axes):
        ax.plot(t, x[k])
        ax.set_ylabel(f"{robot.joint_names[k]} [{units[k]}]")
        ax.grid(True, alpha=0.3)
    axes[0].set_title("RRP arm, free motion under gravity (tau = 0)")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    written.append(out / "free_motion_joints.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(free.t, (energy - energy[0]) / abs(energy[0]), ".-", markersize=3)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("(E - E0) / |E0|")
    ax.set_title(f"Total energy drift, DOP853 rtol={RTOL:g} atol={ATOL:g}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    written.append(out / "energy_drift.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    tt, q, q_ref, _ = track
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for k in range(robot.n):
        line, = top.plot(tt, q[:, k], label=f"{robot.joint_names[k]} [{units[k]}]")
        top.plot(tt, q_ref[:, k], "--", color=line.get_color(), linewidth=1)
        bottom.semilogy(tt, np.maximum(np.abs(q_ref[:, k] - q[:, k]), 1e-16), color=line.get_color())
    top.set_title(f"Computed-torque tracking (Kp = {KP:g}, Kd = {KD:g}); dashed: reference")
    top.legend(loc="upper right", fontsize=8)
    bottom.set_ylabel("|q_r - q|")
    bottom.set_xlabel("t [s]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    written.append(out / "tracking_error.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE / "output",
                        help="folder for the PNG plots (default: examples/output/)")
    parser.add_argument("--no-plots", action="store_true", help="print the summary only")
    parser.add_argument("--duration", type=float, default=1.2, help="free-motion horizon in s (default 1.2)")
    parser.add_argument("--track-duration", type=float, default=4.0, help="tracking horizon in s (default 4)")
    args = parser.parse_args(argv)

    robot = rrpgen.build(SPEC)
    print(f"robot {SPEC.stem}: {robot.n} joints ({', '.join(robot.joint_names)}), module {robot.__name__}")

    free, energy, drift = free_motion(robot, args.duration)
    d3 = free.sol(np.linspace(0.0, args.duration, 1001))[2]
    print(f"free motion, tau = 0, {args.duration:g} s: DOP853 rtol={RTOL:g} atol={ATOL:g}, "
          f"{len(free.t) - 1} steps, {free.nfev} evaluations of forward_dynamics")
    print(f"  x0 = {np.array2string(FREE_X0, precision=3)}")
    print(f"  d3 stays in [{d3.min():.3f}, {d3.max():.3f}] m")
    if d3.min() < D3_RANGE[0] or d3.max() > D3_RANGE[1]:
        print(f"  note: d3 left [{D3_RANGE[0]:g}, {D3_RANGE[1]:g}] m; the prismatic joint has no limits and "
              "slides freely under gravity, so shorten --duration for a physical motion")
    print(f"  E0 = {energy[0]:.10f} J")
    print(f"  relative energy drift max|E - E0|/|E0|: {drift:.3e}")

    track = tracking(robot, args.track_duration)
    t, q, q_ref, tau = track
    error = np.abs(q_ref - q)
    settled = t >= SETTLE
    max_error = float(error.max())
    settled_error = float(error[settled].max()) if settled.any() else float("nan")
    print(f"computed-torque tracking, {args.track_duration:g} s: Kp = {KP:g}, Kd = {KD:g}, "
          f"initial error {np.array2string(INITIAL_ERROR, precision=3)}")
    print(f"  max tracking error: {max_error:.3e} (the initial offset)")
    theory = float(np.max(np.abs(INITIAL_ERROR)) * (1 + WN * SETTLE) * np.exp(-WN * SETTLE))
    print(f"  max tracking error after {SETTLE:g} s: {settled_error:.3e} "
          f"(exact model, critically damped: e0 (1 + wn t) exp(-wn t) = {theory:.3e})")
    print(f"  max |tau| per joint: {np.array2string(np.abs(tau).max(axis=0), precision=3)} (N m, N m, N)")

    if not args.no_plots:
        for path in plot(args.out, robot, free, energy, track):
            print(f"wrote {path}")

    ok = drift < 1e-6 and settled_error < 1e-3
    if not ok:
        print("FAILED: energy drift above 1e-6 or settled tracking error above 1e-3")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
