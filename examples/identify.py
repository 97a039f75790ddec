"""Identify the Panda's base inertial parameters from simulated torques, with the module rrpgen generates.

The robot is examples/panda.yaml (the DH Panda, 7 revolute joints, Gaz et al. 2019 inertial
parameters), built with ``regressor=True``, so that tau = Y_b(q, qd, qdd) beta with the base regressor
Y_b (n x r, r = 43) and the base parameters beta = base_parameter_map pi.  The experiment:

1. Excitation.  Each joint follows a finite Fourier series (Swevers, Ganseman, Tukel, De Schutter,
   Van Brussel, "Optimal robot excitation and identification", IEEE T-RA 13(5), 1997):
       q_i(t) = q0_i + sum_{l=1..L} a_il/(w l) sin(w l t) - b_il/(w l) cos(w l t),  w = 2 pi f,
   with f = 0.1 Hz and L = 5 harmonics, and qd, qdd differentiated analytically.  q0 is the middle
   of each joint's range.  The coefficients are drawn from a seeded normal distribution and scaled,
   joint by joint, so that over the whole period the motion stays within 80 % of Franka's documented
   Panda limits (frankaemika.github.io/docs/control_parameters.html, "Limits for Panda"; the values
   as many Panda projects reproduce them, that page was not re-read here): 80 % of the half-range
   about q0 of the position limits
       q_min = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973] rad,
       q_max = [ 2.8973,  1.7628,  2.8973, -0.0698,  2.8973,  3.7525,  2.8973] rad,
   and 80 % of the velocity limits [2.175]*4 + [2.61]*3 rad/s and of the acceleration limits
   [15, 7.5, 10, 12.5, 15, 20, 20] rad/s^2.  Self-collisions and the torque limits are not checked
   (the largest torques are printed; with the default seed they stay well below the 87 / 12 N m
   of the Panda's motors).
   Several candidate coefficient sets are drawn (--candidates) and the one whose stacked base
   regressor has the lowest condition number is kept: a cheap stand-in for optimised excitation,
   which would minimise that condition number (or a related criterion) over the coefficients.
   One period, 10 s, is sampled at 100 Hz (--rate): the series is periodic, so this is one period
   of a motion repeated (the ramp-in from rest a real experiment needs is left out).
2. Measurement.  tau = inverse_dynamics(q, qd, qdd) plus Gaussian noise of standard deviation
   sigma_i = noise * RMS(tau_i) on joint i (--noise, default 0.01, i.e. 1 % of each joint's RMS
   torque; --noise 0 is the noise-free case).  q, qd and qdd are taken as exact.
3. Estimation on the stacked base regressor W = [Y_b(t_1); ...; Y_b(t_N)] (nN x r) and torques y:
   ordinary least squares beta_OLS = argmin |W beta - y|, then Gautier's two-step weighted least
   squares: sigma_i^2 = |y_i - W_i beta_OLS|^2 / (N - r) from the OLS residuals of joint i, and the
   rows of joint i are divided by sigma_i before solving again.  numpy.linalg.lstsq throughout.
   (OLS fits the joints with small torques poorly, so their sigma_i from the OLS residuals comes
   out above the true noise; the weights are still far better than none.)  The estimated standard
   deviations of beta_hat are the square roots of the diagonal of A^-1 W_w^T D W_w A^-1, with the
   weighted W_w, A = W_w^T W_w and D the per-joint variance of the weighted WLS residuals; a
   parameter whose error is many of these above is suspicious, one whose std is comparable to |beta|
   is poorly excited.  No physical consistency (positive masses, positive-definite inertia tensors,
   e.g. by semidefinite programming) is imposed: this is plain (weighted) least squares.
4. Validation.  A second trajectory (another seed, the same limits, no selection) with its own
   noisy torques; the identified model's torque Y_b beta_hat is compared with the noise-free torque
   (the model error) and with the measured one (which adds the noise floor).

Report: the condition numbers of the stacked and the weighted stacked base regressor; a table of
every base parameter with its true value, estimate, estimated standard deviation, relative error
|beta_hat - beta| / |beta| and absolute error |beta_hat - beta|.  The relative error is the natural
measure where beta is well away from zero, since the base parameters mix units (kg m and kg m^2) and
magnitudes (from about 1e-4 to 3).  For a base parameter that is exactly or nearly zero it is meaningless
(it divides by almost nothing), so base parameters with |beta| below FLOOR = 1e-4 (SI units: 1 kg cm^2
or 0.1 kg mm) are marked and judged by their absolute error; the reported maximum relative error is
over the others.  With noise, that maximum is large (of order 1): a few small products of inertia
(|beta| ~ 1e-3 kg m^2) are weakly excited and their estimated std is comparable to |beta|; the
median relative error and the errors in units of the estimated std say more, and the torque a
model predicts is what identification is for.  Hence the validation torque error, per joint
RMS(tau_hat - tau) / RMS(tau), and the check on it.

    python examples/identify.py                 # 1 % noise, plots into examples/output/
    python examples/identify.py --out /tmp/id   # elsewhere
    python examples/identify.py --noise 0       # noise-free: beta is recovered to rounding
    python examples/identify.py --no-plots      # numbers only

Plots (matplotlib): measured vs predicted torque per joint on the validation trajectory, and the
relative error (with the estimated relative standard deviation) per base parameter on a log scale.
Exits with status 1 if, without noise, the maximum relative error of beta exceeds 1e-8, or, with
noise, the validation torque RMS error (against the noise-free torque) of any joint exceeds the noise
fraction itself, i.e. if the identified model predicts the true torque worse than a single noisy
measurement does.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import rrpgen

HERE = Path(__file__).resolve().parent
SPEC = HERE / "panda.yaml"

# Franka's documented Panda limits (control_parameters.html, "Limits for Panda").
Q_MIN = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
Q_MAX = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
QD_MAX = np.array([2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100])
QDD_MAX = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
TAU_MAX = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
USE = 0.8  # fraction of each limit the excitation may reach

F0, HARMONICS = 0.1, 5  # base frequency (Hz) and number of harmonics of the Fourier series
FLOOR = 1e-4  # |beta| below this (SI) counts as nearly zero: judged by its absolute error
NOISE_FREE_BOUND = 1e-8  # max relative error of beta allowed without noise


def fourier(a: np.ndarray, b: np.ndarray, q0: np.ndarray, t: np.ndarray):
    """q, qd, qdd (each (len(t), n)) of the series with coefficients a, b of shape (n, L)."""
    w = 2 * np.pi * F0 * np.arange(1, a.shape[1] + 1)  # (L,)
    s, c = np.sin(np.outer(t, w)), np.cos(np.outer(t, w))  # (T, L)
    q = q0 + s @ (a / w).T - c @ (b / w).T
    qd = c @ a.T + s @ b.T
    qdd = -s @ (a * w).T + c @ (b * w).T
    return q, qd, qdd


def trajectory(rng: np.random.Generator, t: np.ndarray):
    """One random excitation trajectory scaled joint by joint into USE of the limits."""
    n = len(Q_MIN)
    q0 = (Q_MIN + Q_MAX) / 2
    a, b = rng.normal(size=(n, HARMONICS)), rng.normal(size=(n, HARMONICS))
    fine = np.linspace(0.0, 1 / F0, 4001)  # the whole period, finer than any sampling
    q, qd, qdd = fourier(a, b, q0, fine)
    scale = USE * np.minimum.reduce([
        (Q_MAX - Q_MIN) / 2 / np.abs(q - q0).max(axis=0),
        QD_MAX / np.abs(qd).max(axis=0),
        QDD_MAX / np.abs(qdd).max(axis=0),
    ])
    a, b = a * scale[:, None], b * scale[:, None]
    return fourier(a, b, q0, t)


def stacked(robot, q, qd, qdd) -> np.ndarray:
    """The stacked base regressor, rows ordered sample by sample: (N n, r)."""
    return robot.base_regressor(q, qd, qdd).reshape(-1, len(robot.base_parameter_names))


def cond(W: np.ndarray) -> float:
    """2-norm condition number of W, from the eigenvalues of W^T W: far cheaper than an SVD of the tall W
    and accurate for condition numbers well below 1e7."""
    eig = np.linalg.eigvalsh(W.T @ W)
    return float(np.sqrt(eig[-1] / eig[0])) if eig[0] > 0 else float("inf")


def excite(robot, seed: int, candidates: int, t: np.ndarray):
    """The best-conditioned of ``candidates`` random trajectories: (q, qd, qdd), its condition number, all of them."""
    rng = np.random.default_rng(seed)
    best, conds = None, []
    for _ in range(candidates):
        motion = trajectory(rng, t)
        conds.append(cond(stacked(robot, *motion)))
        if conds[-1] == min(conds):
            best = motion
    return best, min(conds), conds


def wls(W: np.ndarray, y: np.ndarray, n: int):
    """OLS, then Gautier's two-step WLS; return both estimates, sigma per joint, the weighted W and the std of beta."""
    r = W.shape[1]
    samples = W.shape[0] // n
    beta_ols = np.linalg.lstsq(W, y, rcond=None)[0]
    residual = (y - W @ beta_ols).reshape(samples, n)
    sigma = np.sqrt((residual**2).sum(axis=0) / (samples - r))
    scale = np.sqrt((y.reshape(samples, n) ** 2).mean(axis=0))
    sigma = np.maximum(sigma, 1e-300 + 1e-17 * scale)  # no division by an exact zero residual
    weight = np.tile(1 / sigma, samples)
    Ww, yw = W * weight[:, None], y * weight
    beta = np.linalg.lstsq(Ww, yw, rcond=None)[0]
    # Covariance of beta with the weights held fixed, A^-1 Ww^T D Ww A^-1 (A = Ww^T Ww), D the variance
    # per joint of the weighted WLS residuals: right even where the OLS residuals misjudged sigma_i.
    rw = (yw - Ww @ beta).reshape(samples, n)
    d = np.sqrt((rw**2).sum(axis=0) / (samples - r))
    a_inv = np.linalg.inv(Ww.T @ Ww)
    wd = Ww * np.tile(d, samples)[:, None]
    std = np.sqrt(np.diag(a_inv @ (wd.T @ wd) @ a_inv))
    return beta_ols, beta, sigma, Ww, std


def vector(x: np.ndarray) -> str:
    return "[" + " ".join(f"{v:.2e}" for v in x) + "]"


def rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt((x**2).mean(axis=0))


def plot(out: Path, robot, t, tau_measured, tau_predicted, error, names, beta, rel, std) -> list[Path]:
    try:
        import matplotlib
    except ImportError:
        sys.exit("the plots need matplotlib: pip install '.[examples]' (or run with --no-plots)")

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    written = []

    fig, axes = plt.subplots(robot.n, 1, sharex=True, figsize=(8, 10))
    for k, ax in enumerate(axes):
        ax.plot(t, tau_measured[:, k], color="0.65", linewidth=2.0, label="measured (with noise)")
        ax.plot(t, tau_predicted[:, k], "--", color="C0", linewidth=1.0, label="predicted, Y_b beta_hat")
        ax.text(0.01, 0.92, f"RMS error vs noise-free torque: {error[k]:.2%} of RMS", transform=ax.transAxes,
                fontsize=7, va="top")
        ax.set_ylabel(f"{robot.joint_names[k]} [N m]")
        ax.grid(True, alpha=0.3)
    axes[0].set_title("Validation trajectory: measured torque vs Y_b beta_hat")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    written.append(out / "identify_validation_torques.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    tiny = 1e-17
    small = np.abs(beta) < FLOOR
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(11, 4.5))
    ax.bar(x[~small], np.maximum(rel[~small], tiny), color="C0", label="|beta_hat - beta| / |beta|")
    ax.bar(x[small], np.maximum(rel[small], tiny), color="C1", label=f"same, |beta| < {FLOOR:g} (nearly zero)")
    ax.plot(x, np.maximum(std / np.maximum(np.abs(beta), 1e-300), tiny), "k.", label="estimated std / |beta|")
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=90, fontsize=7)
    ax.set_ylabel("relative error")
    ax.set_title("Base parameters: relative error of the WLS estimate")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    written.append(out / "identify_parameter_errors.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE / "output",
                        help="folder for the PNG plots (default: examples/output/)")
    parser.add_argument("--no-plots", action="store_true", help="print the summary only")
    parser.add_argument("--noise", type=float, default=0.01,
                        help="torque noise std as a fraction of each joint's RMS torque (default 0.01; 0: none)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the identification trajectory (default 1)")
    parser.add_argument("--candidates", type=int, default=20,
                        help="random trajectories to choose the best-conditioned from (default 20)")
    parser.add_argument("--rate", type=float, default=100.0, help="sampling rate in Hz (default 100)")
    args = parser.parse_args(argv)
    if args.noise < 0 or args.candidates < 1 or args.rate <= 0:
        parser.error("--noise must be >= 0, --candidates >= 1 and --rate > 0")

    start = time.perf_counter()
    robot = rrpgen.build(SPEC, regressor=True)
    names = list(robot.base_parameter_names)
    r, p, n = len(names), len(robot.inertial_parameter_names), robot.n
    print(f"robot {SPEC.stem}: {n} joints, {p} standard and {r} base inertial parameters, module {robot.__name__}")

    t = np.arange(0.0, 1 / F0, 1 / args.rate)
    if len(t) * n < 2 * r:
        parser.error("--rate too low for the number of base parameters")
    motion, best, conds = excite(robot, args.seed, args.candidates, t)
    print(f"excitation: Fourier series f = {F0:g} Hz, {HARMONICS} harmonics, {len(t)} samples over {1 / F0:g} s "
          f"at {args.rate:g} Hz, within {USE:.0%} of the Panda's position, velocity and acceleration limits")
    print(f"  best of {args.candidates} random candidates (seed {args.seed}): condition number {best:.1f} "
          f"(candidates from {min(conds):.1f} to {max(conds):.1f})")

    rng = np.random.default_rng(args.seed + 1000)
    tau = robot.inverse_dynamics(*motion)
    sigma_true = args.noise * rms(tau)
    tau_measured = tau + rng.normal(size=tau.shape) * sigma_true
    print(f"  max |tau| per joint: {np.array2string(np.abs(tau).max(axis=0), precision=2)} N m "
          f"(limits {np.array2string(TAU_MAX, precision=0)})")
    print(f"noise: {args.noise:g} x RMS torque, sigma = {vector(sigma_true)} N m")

    W = stacked(robot, *motion)
    beta_true = robot.base_parameters()
    beta_ols, beta, sigma, Ww, std = wls(W, tau_measured.ravel(), n)
    print(f"condition number of the stacked base regressor: {cond(W):.1f} ({W.shape[0]} x {r})")
    print(f"condition number of the weighted stacked base regressor: {cond(Ww):.1f}")
    print(f"  WLS sigma per joint from the OLS residuals: {vector(sigma)} N m")

    abs_err = np.abs(beta - beta_true)
    rel = abs_err / np.maximum(np.abs(beta_true), 1e-300)
    rel_ols = np.abs(beta_ols - beta_true) / np.maximum(np.abs(beta_true), 1e-300)
    small = np.abs(beta_true) < FLOOR
    print(f"{'base parameter':<16}{'true':>14}{'estimate':>14}{'est. std':>11}{'rel. error':>11}{'abs. error':>11}")
    for k, name in enumerate(names):
        mark = "  |beta| < floor" if small[k] else ""
        print(f"{name:<16}{beta_true[k]:>14.6e}{beta[k]:>14.6e}{std[k]:>11.2e}{rel[k]:>11.2e}{abs_err[k]:>11.2e}{mark}")
    max_rel = float(rel[~small].max())
    worst = names[int(np.flatnonzero(~small)[np.argmax(rel[~small])])]
    print(f"OLS max relative error: {float(rel_ols[~small].max()):.3e}")
    print(f"max relative error of beta: {max_rel:.3e} ({worst}; over the {int((~small).sum())} base parameters "
          f"with |beta| >= {FLOOR:g})")
    if small.any():
        print(f"max absolute error of the {int(small.sum())} nearly zero base parameters (|beta| < {FLOOR:g}): "
              f"{float(abs_err[small].max()):.3e}")
    print(f"median relative error of beta: {float(np.median(rel[~small])):.3e}")
    if args.noise > 0:
        print(f"max |beta_hat - beta| / est. std: {float((abs_err / std).max()):.2f} "
              f"(for {r} errors consistent with the noise, typically 2 to 3.5)")

    # Validation: another trajectory, not selected, with its own noise.
    val = trajectory(np.random.default_rng(args.seed + 1), t)
    tau_val = robot.inverse_dynamics(*val)
    tau_val_measured = tau_val + rng.normal(size=tau_val.shape) * sigma_true
    tau_hat = robot.base_regressor(*val) @ beta
    err_true = rms(tau_hat - tau_val) / rms(tau_val)
    err_measured = rms(tau_hat - tau_val_measured) / rms(tau_val)
    validation = float(err_true.max())
    print(f"validation trajectory (seed {args.seed + 1}): RMS(tau_hat - tau) / RMS(tau) per joint: "
          f"{vector(err_true)}")
    print(f"  against the measured torque (noise included): {vector(err_measured)}")
    bound = args.noise
    print(f"validation torque RMS error: {validation:.3e} (max over joints, against the noise-free torque"
          + (f"; bound {bound:g}, the noise level)" if args.noise > 0 else ")"))
    print(f"time: {time.perf_counter() - start:.1f} s (build included)")

    if not args.no_plots:
        for path in plot(args.out, robot, t, tau_val_measured, tau_hat, err_true, names, beta_true, rel, std):
            print(f"wrote {path}")

    if args.noise == 0:
        ok = max_rel <= NOISE_FREE_BOUND
        if not ok:
            print(f"FAILED: without noise the max relative error of beta is above {NOISE_FREE_BOUND:g}")
    else:
        ok = validation <= bound
        if not ok:
            print(f"FAILED: the validation torque RMS error is above the noise level {bound:g}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
