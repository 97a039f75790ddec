"""The JAX rollout example on a small batch: its scan equals the same semi-implicit Euler steps
through the compiled module's forward dynamics, and its forward-mode gradient with respect to the
gains equals central finite differences of the loss."""

from __future__ import annotations

import runpy

import numpy as np
import pytest
from support import ROOT

jax = pytest.importorskip("jax")

import rrpgen  # noqa: E402

pytestmark = pytest.mark.slow
EXAMPLE = runpy.run_path(str(ROOT / "examples" / "jax_batch_rollout.py"), run_name="example")
STEPS, DT = 40, 2e-3


@pytest.fixture(scope="module")
def panda(tmp_path_factory):
    return EXAMPLE["build"](tmp_path_factory.mktemp("rollout"))


@pytest.fixture(autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


def test_the_scan_is_the_compiled_module_stepped_in_numpy(panda):
    module = rrpgen.build(EXAMPLE["SPEC"])
    kp, kd = EXAMPLE["nominal_gains"](panda)
    q0, qd0 = EXAMPLE["start_states"](6, seed=3)
    q_jax, qd_jax = EXAMPLE["rollout"](panda, kp, kd, q0, qd0, STEPS, DT)
    q, qd = q0.copy(), qd0.copy()
    for _ in range(STEPS):
        tau = kp * (EXAMPLE["Q_GOAL"] - q) - kd * qd + module.g(q)
        qd = qd + DT * module.forward_dynamics(q, qd, tau)
        q = q + DT * qd
    assert np.abs(q - q0).max() > 1e-3  # the arm moved
    np.testing.assert_allclose(np.asarray(q_jax), q, rtol=0, atol=1e-11)
    np.testing.assert_allclose(np.asarray(qd_jax), qd, rtol=0, atol=1e-9)


def test_the_gradient_of_the_loss_matches_finite_differences(panda):
    kp, kd = EXAMPLE["nominal_gains"](panda)
    q0, qd0 = EXAMPLE["start_states"](4, seed=5)

    def loss(gains):
        return EXAMPLE["loss"](panda, gains, q0, qd0, STEPS, DT)

    d_kp, d_kd = (np.asarray(part) for part in jax.jit(jax.jacfwd(loss))((kp, kd)))
    value = jax.jit(loss)
    for gains, derivative, other in ((kp, d_kp, kd), (kd, d_kd, kp)):
        for joint in (0, 3, 6):
            step = 1e-4 * gains[joint]
            up, down = gains.copy(), gains.copy()
            up[joint] += step
            down[joint] -= step
            pair = ((up, other), (down, other)) if gains is kp else ((other, up), (other, down))
            central = (float(value(pair[0])) - float(value(pair[1]))) / (2 * step)
            assert derivative[joint] == pytest.approx(central, rel=1e-4, abs=1e-12)
