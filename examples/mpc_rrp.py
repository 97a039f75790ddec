"""Optimal reach of the paper's RRP arm with the CasADi back end, checked against the compiled module.

One horizon of a model-predictive controller, solved as a direct multiple-shooting problem with
casadi.Opti and the Ipopt that casadi bundles:

- dynamics: ``forward_dynamics`` of the package that ``rrpgen.build_casadi`` writes from
  examples/rrp.yaml (casadi Functions, the same kernels as the C module), integrated by RK4 inside
  the NLP (STEPS steps per shooting interval), the torques piecewise constant; Ipopt gets exact
  first and second derivatives from casadi's algorithmic differentiation of those Functions;
- from rest at Q0, reach the tool position of Q_GOAL (``forward_kinematics``) and stop there, in a
  fixed horizon, minimising the effort, the integral of |tau / TAU_MAX|^2;
- torque limits |tau| <= TAU_MAX and joint ranges, the prismatic joint d3 within its guide
  (D3_RANGE, as in simulate_rrp.py).

Then the check: the optimal torques are applied, piecewise constant, to the compiled C module
(``rrpgen.build``) and integrated by scipy's DOP853 at tight tolerances; the simulated states are
compared with the NLP's at every node, and the simulated final tool position with the target.

    python examples/mpc_rrp.py                 # plots into examples/output/
    python examples/mpc_rrp.py --out /tmp/rrp  # elsewhere
    python examples/mpc_rrp.py --no-plots      # numbers only

Prints a summary; exits with status 1 if Ipopt fails, or if the simulation deviates from the NLP's
states by more than 1e-4, misses the target by more than 1e-4 m or leaves a joint range by more
than 1e-3 between the nodes (where the NLP does not constrain it).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import rrpgen

try:
    import casadi as ca
    from scipy.integrate import solve_ivp
except ImportError:
    sys.exit("mpc_rrp.py needs casadi and scipy (and matplotlib for its plots): pip install '.[casadi,examples]'")

HERE = Path(__file__).resolve().parent
SPEC = HERE / "rrp.yaml"

Q0 = np.array([0.0, 0.2, 0.2])  # start at rest, nearly upright, d3 drawn in (rad, rad, m)
Q_GOAL = np.array([1.5, 1.3, 0.8])  # the target is the tool position of this configuration
TAU_MAX = np.array([0.8, 5.0, 17.0])  # N m, N m, N: the last two bind (d3 holds up 14.7 N of link 3)
Q_MIN = np.array([-np.pi, -2.0, 0.0])
Q_MAX = np.array([np.pi, 2.0, 1.0])
D3_RANGE = (Q_MIN[2], Q_MAX[2])  # where the 0.5 m prismatic link is still in its guide, m
HORIZON, INTERVALS, STEPS = 1.0, 40, 4  # s; shooting intervals; RK4 steps per interval
RTOL, ATOL = 1e-10, 1e-12  # of the check's DOP853
MAX_DEVIATION, MAX_MISS = 1e-4, 1e-4  # the check's bounds: states (rad, m, rad/s, m/s) and tool position (m)
MAX_OVERSHOOT = 1e-3  # how far the simulated path may cross a joint range between the nodes, where the NLP holds it


def rk4_step(robot, h: float, steps: int) -> ca.Function:
    """x(t + h) from x(t) = (q, qd) under the constant torque tau: ``steps`` RK4 steps of the casadi
    package's ``forward_dynamics``, one casadi Function on SX (its derivatives are built once, and
    the NLP calls it once per shooting interval)."""
    n = robot.n
    x0, tau = ca.SX.sym("x", 2 * n), ca.SX.sym("tau", n)

    def f(x):
        return ca.vertcat(x[n:], robot.forward_dynamics(x[:n], x[n:], tau))

    x, dt = x0, h / steps
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("rk4_step", [x0, tau], [x], ["x", "tau"], ["x_next"])


def initial_guess(robot, t: np.ndarray):
    """A smooth joint-space move from Q0 to Q_GOAL (a cubic in time) and the torques that it needs, clipped."""
    s = t / HORIZON
    blend, rate, acceleration = 3 * s**2 - 2 * s**3, (6 * s - 6 * s**2) / HORIZON, (6 - 12 * s) / HORIZON**2
    step = Q_GOAL - Q0
    q, qd, qdd = Q0 + np.outer(blend, step), np.outer(rate, step), np.outer(acceleration, step)
    tau = np.array([robot.inverse_dynamics(*state).full().ravel() for state in zip(q, qd, qdd)])
    return np.hstack([q, qd]).T, np.clip(tau[:-1], -TAU_MAX, TAU_MAX).T


def solve(robot):
    """The optimal-control problem; return node times, states (2n, N + 1), torques (n, N), target, stats."""
    n, h = robot.n, HORIZON / INTERVALS
    target = robot.forward_kinematics(Q_GOAL).full()[:3, 3]
    step = rk4_step(robot, h, STEPS)
    opti = ca.Opti()
    X = opti.variable(2 * n, INTERVALS + 1)
    U = opti.variable(n, INTERVALS)
    limit = np.tile(TAU_MAX[:, None], (1, INTERVALS))
    opti.minimize(h * ca.sumsqr(U / limit))
    opti.subject_to(X[:, 0] == np.concatenate([Q0, np.zeros(n)]))
    for k in range(INTERVALS):
        opti.subject_to(X[:, k + 1] == step(X[:, k], U[:, k]))
    opti.subject_to(opti.bounded(-limit, U, limit))
    opti.subject_to(opti.bounded(np.tile(Q_MIN[:, None], (1, INTERVALS + 1)), X[:n, :],
                                 np.tile(Q_MAX[:, None], (1, INTERVALS + 1))))
    opti.subject_to(robot.forward_kinematics(X[:n, -1])[:3, 3] == target)
    opti.subject_to(X[n:, -1] == 0)
    t = np.linspace(0.0, HORIZON, INTERVALS + 1)
    x_guess, u_guess = initial_guess(robot, t)
    opti.set_initial(X, x_guess)
    opti.set_initial(U, u_guess)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "sb": "yes", "max_iter": 300, "tol": 1e-10})
    start = time.perf_counter()
    try:
        solution = opti.solve()
    except RuntimeError:  # Ipopt failed: report it with the last iterate
        solution = opti.debug
    seconds = time.perf_counter() - start
    stats = opti.stats()
    return (t, np.array(solution.value(X)), np.array(solution.value(U)).reshape(n, INTERVALS), target,
            {"status": stats["return_status"], "success": bool(stats["success"]), "iterations": stats["iter_count"],
             "seconds": seconds, "cost": float(solution.value(opti.f))})


def simulate(compiled, t: np.ndarray, x0: np.ndarray, tau: np.ndarray):
    """Integrate the compiled module's forward dynamics under the piecewise-constant torques; return the
    states at the nodes (2n, N + 1) and a fine sampling (times, states)."""
    n = compiled.n
    nodes, fine_t, fine_x = [x0], [], []
    x = x0
    for k in range(len(t) - 1):
        def rhs(_t, x, u=tau[:, k]):
            return np.concatenate([x[n:], compiled.forward_dynamics(x[:n], x[n:], u)])

        piece = solve_ivp(rhs, (t[k], t[k + 1]), x, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
        if not piece.success:
            raise RuntimeError(f"simulation, interval {k}: {piece.message}")
        samples = np.linspace(t[k], t[k + 1], 11)[:-1]
        fine_t.append(samples)
        fine_x.append(piece.sol(samples))
        x = piece.y[:, -1]
        nodes.append(x)
    fine_t.append(t[-1:])
    fine_x.append(x[:, None])
    return np.array(nodes).T, np.concatenate(fine_t), np.hstack(fine_x)


def plot(out: Path, robot, t, X, U, fine_t, fine_x, distance) -> list[Path]:
    try:
        import matplotlib
    except ImportError:
        sys.exit("the plots need matplotlib: pip install '.[examples]' (or run with --no-plots)")

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    n = robot.n
    units = ["rad" if name.startswith("theta") else "m" for name in robot.joint_names]
    force_units = ["N m" if name.startswith("theta") else "N" for name in robot.joint_names]
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 8))
    for k in range(n):
        line, = axes[0].plot(fine_t, fine_x[k], label=f"{robot.joint_names[k]} [{units[k]}]")
        axes[0].plot(t, X[k], "o", color=line.get_color(), markersize=3)
        axes[1].step(t, np.append(U[k], U[k, -1]) / TAU_MAX[k], where="post",
                     label=f"{robot.joint_names[k]} (limit {TAU_MAX[k]:g} {force_units[k]})")
    axes[0].axhspan(*D3_RANGE, color="0.92", zorder=0, label=f"d3 guide [{D3_RANGE[0]:g}, {D3_RANGE[1]:g}] m")
    axes[0].set_title("RRP arm, optimal reach: compiled module (lines), NLP nodes (dots)")
    axes[0].legend(loc="best", fontsize=8)
    for bound in (-1, 1):
        axes[1].axhline(bound, linestyle=":", color="0.4", linewidth=0.8)
    axes[1].set_ylabel("tau / tau_max")
    axes[1].legend(loc="best", fontsize=8)
    axes[2].semilogy(fine_t, np.maximum(distance, 1e-16))
    axes[2].set_ylabel("tool to target [m]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path = out / "mpc_rrp.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE / "output",
                        help="folder for the PNG plot (default: examples/output/)")
    parser.add_argument("--no-plots", action="store_true", help="print the summary only")
    args = parser.parse_args(argv)
    begin = time.perf_counter()

    with tempfile.TemporaryDirectory(prefix="mpc_rrp-") as folder:  # the package is imported whole
        robot = rrpgen.build_casadi(SPEC, out=folder)
    compiled = rrpgen.build(SPEC)
    n = robot.n
    print(f"robot {SPEC.stem}: {n} joints ({', '.join(robot.joint_names)}); CasADi package {robot.__name__}, "
          f"compiled module {compiled.__name__}")

    t, X, U, target, stats = solve(robot)
    print(f"optimal control: from rest at q = {np.array2string(Q0, precision=3)} to the tool position "
          f"{np.array2string(target, precision=4)} m, at rest, in {HORIZON:g} s")
    print(f"  {INTERVALS} shooting intervals, RK4 with {STEPS} steps each; |tau| <= {np.array2string(TAU_MAX, precision=3)} "
          f"(N m, N m, N); joint ranges "
          + ", ".join(f"{name} [{low:.3g}, {high:.3g}]" for name, low, high in zip(robot.joint_names, Q_MIN, Q_MAX)))
    print(f"  Ipopt: {stats['status']} in {stats['iterations']} iterations, {stats['seconds']:.2f} s; "
          f"effort {stats['cost']:.6f}")
    at_limit = np.isclose(np.abs(U), TAU_MAX[:, None], rtol=1e-6)
    print(f"  torque at its limit in {int(at_limit.sum())} of {U.size} (joint, interval) pairs: "
          + ", ".join(f"{name} {int(count)}" for name, count in zip(robot.joint_names, at_limit.sum(axis=1))))
    at_range = (np.abs(X[:n] - Q_MIN[:, None]) < 1e-6) | (np.abs(X[:n] - Q_MAX[:, None]) < 1e-6)
    print(f"  joint at a range limit at {int(at_range.sum())} of {at_range.size} (joint, node) pairs: "
          + ", ".join(f"{name} {int(count)}" for name, count in zip(robot.joint_names, at_range.sum(axis=1))))

    nodes, fine_t, fine_x = simulate(compiled, t, X[:, 0], U)
    deviation = float(np.max(np.abs(nodes - X)))
    poses = compiled.forward_kinematics(np.ascontiguousarray(fine_x[:n].T))
    distance = np.linalg.norm(poses[:, :3, 3] - target, axis=1)
    miss = float(distance[-1])
    speed = float(np.linalg.norm(nodes[n:, -1]))
    nlp_miss = float(np.linalg.norm(robot.forward_kinematics(X[:n, -1]).full()[:3, 3] - target))
    low, high = fine_x[:n].min(axis=1), fine_x[:n].max(axis=1)
    overshoot = float(max(np.max(Q_MIN - low), np.max(high - Q_MAX), 0.0))
    print(f"simulated with the compiled module's forward_dynamics (DOP853 rtol={RTOL:g} atol={ATOL:g}):")
    print(f"  max deviation from the NLP states: {deviation:.3e}")
    print(f"  final tool position error: {miss:.3e} m (NLP's own: {nlp_miss:.1e} m)")
    print(f"  final speed |qd(T)|: {speed:.3e}")
    print(f"  d3 stays in [{low[2]:.4f}, {high[2]:.4f}] m; largest excursion beyond a joint range: {overshoot:.1e}")

    if not args.no_plots:
        for path in plot(args.out, robot, t, X, U, fine_t, fine_x, distance):
            print(f"wrote {path}")
    print(f"total {time.perf_counter() - begin:.1f} s")

    ok = stats["success"] and deviation < MAX_DEVIATION and miss < MAX_MISS and overshoot < MAX_OVERSHOOT
    if not ok:
        print(f"FAILED: Ipopt did not succeed, or the simulation deviates by more than {MAX_DEVIATION:g}, misses the "
              f"target by more than {MAX_MISS:g} m or leaves a joint range by more than {MAX_OVERSHOOT:g}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
