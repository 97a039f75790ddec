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
    """Forward mode through the whole rollout, one gain at a time: a jitted ``jax.jvp`` (what
    ``jax.jacfwd`` maps over the 14 gains) compiled once, against central differences of the loss
    (the loss values are the same function's primal outputs)."""
    kp, kd = EXAMPLE["nominal_gains"](panda)
    q0, qd0 = EXAMPLE["start_states"](4, seed=5)

    def loss(gains):
        return EXAMPLE["loss"](panda, gains, q0, qd0, STEPS, DT)

    value_and_derivative = jax.jit(lambda gains, tangent: jax.jvp(loss, (gains,), (tangent,)))
    for part in (0, 1):
        for joint in (0, 3, 6):
            unit = [np.zeros(7), np.zeros(7)]
            unit[part][joint] = 1.0
            step = 1e-4 * (kp, kd)[part][joint]
            up, down = ([g + sign * step * u for g, u in zip((kp, kd), unit)] for sign in (1, -1))
            central = (float(value_and_derivative(tuple(up), tuple(unit))[0])
                       - float(value_and_derivative(tuple(down), tuple(unit))[0])) / (2 * step)
            derivative = float(value_and_derivative((kp, kd), tuple(unit))[1])
            assert derivative == pytest.approx(central, rel=1e-4, abs=1e-12)
            assert abs(derivative) > 1e-8  # each of these gains moves the tool
