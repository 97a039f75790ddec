"""Forward dynamics where M is badly conditioned: tiny link masses and inertias."""

from __future__ import annotations

import re

import numpy as np
import pytest
from support import random_arm

import rrpgen
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing.pinocchio import PinocchioArm


def scaled_arm(seed: int, scale: float) -> str:
    """A random 6-joint arm whose last two links' masses and inertias are multiplied by ``scale``."""
    text = random_arm(seed, 6, "modified", joints="RRRRRR", tilt=False)
    rows = text.split("  - name: ")
    for k in (5, 6):
        rows[k] = re.sub(r"(mass|xx|yy|zz|xy|xz|yz): (-?[0-9.]+)", lambda m: f"{m.group(1)}: {float(m.group(2)) * scale!r}", rows[k])
    return "  - name: ".join(rows).replace(f"name: arm{seed}", f"name: tiny{seed}_{abs(int(np.log10(scale)))}")


@pytest.mark.slow
@pytest.mark.parametrize("scale", [1e-4, 1e-8])
def test_as_accurate_as_a_dense_solve(scale, tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text(scaled_arm(3, scale))
    module, oracle = rrpgen.build(path), PinocchioArm(parse_spec(path.read_text()))
    rng = np.random.default_rng(0)
    worst_ours = worst_dense = 0.0
    for _ in range(20):
        q, qd, tau = rng.uniform(-np.pi, np.pi, 6), rng.normal(size=6), rng.normal(size=6)
        M, rhs = module.M(q), tau - module.C(q, qd) @ qd - module.g(q)
        assert np.linalg.cond(M) > 1e3 / scale ** 0.5  # badly conditioned indeed
        ours, dense = module.forward_dynamics(q, qd, tau), np.linalg.solve(M, rhs)
        scale_rhs = np.linalg.norm(rhs) + np.linalg.norm(M, 2) * np.linalg.norm(ours)
        worst_ours = max(worst_ours, np.linalg.norm(M @ ours - rhs) / scale_rhs)
        worst_dense = max(worst_dense, np.linalg.norm(M @ dense - rhs) / scale_rhs)
        aba = oracle.qdd(q, qd, tau)
        assert np.linalg.norm(M @ (ours - aba)) <= 1e-9 * scale_rhs
    assert worst_ours <= max(100 * worst_dense, 1e-14), (worst_ours, worst_dense)
