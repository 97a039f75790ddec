"""A batch of Panda rollouts under a PD controller in JAX, and the gradient of a final-position loss
with respect to the controller's gains, through the whole simulation.

The JAX package that rrpgen generates from examples/panda.yaml gives the plant (M, C and g, with
M qdd = tau - C qd - g solved for qdd by a batched Cholesky), the gravity compensation (g) and the
tool position (forward_kinematics).  The controller is

    tau = Kp (q_goal - q) - Kd qd + g(q),

with one gain of each kind per joint, and each rollout starts from its own random pose near the
goal, at rest.  ``jax.lax.scan`` integrates every rollout at once (``jax.vmap`` over the batch) with
semi-implicit Euler steps; the loss is the mean squared distance of the tool from its goal at the
end.  Its gradient with respect to the 14 gains comes from forward-mode differentiation
(``jax.jacfwd``, 14 tangents) through all the steps.

Why M, C and g rather than the package's forward_dynamics: with the defaults below (2026-12-25
13:27-13:30, 2-core AMD EPYC with AVX-512, jax 0.10.2, two runs of each in turn), the step through
jax.vmap(panda.forward_dynamics) gives the same loss and gradient, its loss in 12-22 ms against
44-50 ms and the gradient's first call (jit) in 19-23 s against 58-61 s, but each later gradient in
1.35-1.59 s against 1.02-1.15 s; for many gradients of one jitted function the form below is the
faster.

    python examples/jax_batch_rollout.py                     # 256 rollouts of 0.2 s
    python examples/jax_batch_rollout.py --batch 4096 --steps 200

Prints the loss, its gradient and how long each part took; one gradient step along it must lower
the loss (exit status 1 if not).  Needs jax (``pip install '.[jax]'``) and writes the package
into a temporary folder.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SPEC = Path(__file__).resolve().parent / "panda.yaml"
Q_GOAL = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])  # a pose away from the joint limits
WIDTH, ZETA = 8.0, 1.0  # the nominal gains: every joint a critically damped 8 rad/s mode at the goal


def nominal_gains(panda) -> tuple[np.ndarray, np.ndarray]:
    """Kp and Kd per joint from the mass matrix's diagonal at the goal: Kp = w^2 M_ii, Kd = 2 zeta w M_ii."""
    inertia = np.diag(np.asarray(panda.M(Q_GOAL)))
    return WIDTH**2 * inertia, 2 * ZETA * WIDTH * inertia


def rollout(panda, kp, kd, q0, qd0, steps: int, dt: float):
    """q and qd of each rollout after ``steps`` steps of ``dt`` (inputs (B, 7); gains (7,))."""
    import jax
    import jax.scipy.linalg
    import jax.numpy as jnp

    def step(state, _):
        q, qd = state
        tau = kp * (Q_GOAL - q) - kd * qd + jax.vmap(panda.g)(q)
        bias = jnp.einsum("bij,bj->bi", jax.vmap(panda.C)(q, qd), qd) + jax.vmap(panda.g)(q)
        qdd = jax.scipy.linalg.cho_solve(jax.scipy.linalg.cho_factor(jax.vmap(panda.M)(q)), (tau - bias)[..., None])[..., 0]
        qd = qd + dt * qdd
        return (q + dt * qd, qd), None  # semi-implicit Euler: the new velocity moves the position

    (q, qd), _ = jax.lax.scan(step, (jnp.asarray(q0), jnp.asarray(qd0)), None, length=steps)
    return q, qd


def loss(panda, gains, q0, qd0, steps: int, dt: float):
    """Mean squared distance (m^2) of the tool from its goal position at the end; ``gains`` is (Kp, Kd)."""
    import jax
    import jax.numpy as jnp

    q, _ = rollout(panda, gains[0], gains[1], q0, qd0, steps, dt)
    tool = jax.vmap(panda.forward_kinematics)(q)[:, :3, 3]
    goal = panda.forward_kinematics(jnp.asarray(Q_GOAL))[:3, 3]
    return jnp.mean(jnp.sum((tool - goal) ** 2, axis=1))


def start_states(batch: int, spread: float = 0.3, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``batch`` poses within ``spread`` rad of the goal on every joint, at rest."""
    rng = np.random.default_rng(seed)
    return Q_GOAL + rng.uniform(-spread, spread, (batch, 7)), np.zeros((batch, 7))


def build(out: Path):
    """The generated JAX package of the Panda, in ``out``."""
    import rrpgen

    return rrpgen.build_jax(SPEC, out=out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--batch", type=int, default=256, help="rollouts (default 256)")
    parser.add_argument("--steps", type=int, default=100, help="steps of 2 ms (default 100)")
    args = parser.parse_args(argv)

    import jax

    jax.config.update("jax_enable_x64", True)
    with tempfile.TemporaryDirectory(prefix="rrpgen-rollout-") as folder:
        start = time.perf_counter()
        panda = build(Path(folder))
        built = time.perf_counter() - start
        kp, kd = nominal_gains(panda)
        q0, qd0 = start_states(args.batch)
        dt = 2e-3
        value = jax.jit(lambda gains: loss(panda, gains, q0, qd0, args.steps, dt))
        gradient = jax.jit(jax.jacfwd(lambda gains: loss(panda, gains, q0, qd0, args.steps, dt)))
        timings = {}
        for label, function in (("loss", value), ("gradient", gradient)):
            start = time.perf_counter()
            result = jax.block_until_ready(function((kp, kd)))
            timings[label] = (time.perf_counter() - start, result)
            start = time.perf_counter()
            jax.block_until_ready(function((kp, kd)))
            timings[label] += (time.perf_counter() - start,)
        before = float(timings["loss"][1])
        d_kp, d_kd = (np.asarray(part) for part in timings["gradient"][1])
        # one step along the gradient, scaled per gain so that the largest change is 10 % of that gain
        scale = 0.1 / max(np.max(np.abs(d_kp) / kp), np.max(np.abs(d_kd) / kd))
        after = float(value((kp - scale * kp**2 * d_kp, kd - scale * kd**2 * d_kd)))

    print(f"panda: {args.batch} rollouts of {args.steps} steps of {dt * 1e3:g} ms, on {jax.devices()[0].platform}; "
          f"JAX package generated in {built:.1f} s")
    for label, (first, _, again) in timings.items():
        print(f"  {label:8s}: first call (jit compile + run) {first:6.2f} s, then {again * 1e3:8.1f} ms "
              f"({args.batch * args.steps / again:,.0f} steps/s)")
    print(f"  final-position loss: {before:.4e} m^2 (mean squared tool distance from its goal)")
    print(f"  d loss / d Kp: {np.array2string(d_kp, precision=2)}")
    print(f"  d loss / d Kd: {np.array2string(d_kd, precision=2)}")
    print(f"  after one step along the gradient: {after:.4e} m^2")
    return 0 if after < before else 1


if __name__ == "__main__":
    sys.exit(main())
