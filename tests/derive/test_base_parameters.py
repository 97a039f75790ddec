"""Base parameters: Y_b β = τ, the regrouping holds for every π (it is structural, not the spec's
values), the rank equals the numerical rank of Pinocchio's stacked regressor, and the classical
regroupings appear with their exact coefficients."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, assert_matches_single, random_arm

import rrpgen
from rrpgen.cli import main
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf

EXAMPLES = ROOT / "examples"
PANDA_LOCK = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def pinocchio_rank(oracle, rng, states: int = 60) -> int:
    """The numerical rank of Pinocchio's regressor stacked over random states."""
    n = oracle.n
    W = np.vstack([pin.computeJointTorqueRegressor(oracle.model, oracle.data, oracle.configuration(q), qd, qdd)
                   for q, qd, qdd in zip(*(rng.uniform(-np.pi, np.pi, (3, states, n))))])
    s = np.linalg.svd(W, compute_uv=False)
    return int(np.sum(s > s[0] * max(W.shape) * np.finfo(float).eps * 10))


def check_base(module, rng, states: int = 40) -> None:
    """Y_b β = τ and Y π = Y_b (map π) for random π: the dropped columns are combinations of the kept ones."""
    n, p, r = module.n, len(module.inertial_parameter_names), len(module.base_parameter_names)
    assert module.base_parameter_map.shape == (r, p) and r < p
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, states, n))
    Y, Yb = module.regressor(q, qd, qdd), module.base_regressor(q, qd, qdd)
    assert Yb.shape == (states, n, r)
    tau = module.inverse_dynamics(q, qd, qdd)
    scale = max(1.0, np.abs(tau).max())
    np.testing.assert_allclose(Yb @ module.base_parameters(), tau, rtol=0, atol=1e-10 * scale)
    pi = rng.normal(size=(5, p))
    np.testing.assert_allclose(Yb @ module.base_parameters(pi).T, Y @ pi.T, rtol=0, atol=1e-10 * max(1, np.abs(Y).max()))
    kept = [int(np.flatnonzero(row == 1)[0]) for row in module.base_parameter_map]
    np.testing.assert_allclose(Yb, Y[:, :, kept], rtol=1e-12, atol=1e-13 * np.abs(Y).max())  # CSE may order sums apart
    assert_matches_single(Yb[3], module.base_regressor(q[3], qd[3], qdd[3]), what="base_regressor")


@pytest.mark.slow
@pytest.mark.parametrize("seed, convention", [(31, "modified"), (32, "standard"), (33, "modified")])
def test_random_arms_against_pinocchio_rank(seed, convention, tmp_path):
    text = random_arm(seed, 5, convention)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    module, rng = rrpgen.build(path, regressor=True), np.random.default_rng(seed)
    check_base(module, rng)
    assert len(module.base_parameter_names) == pinocchio_rank(PinocchioArm(parse_spec(text)), rng)


@pytest.mark.slow
def test_panda_dh_and_urdf():
    """The Panda's 43 base parameters (Gaz et al. 2019 find 43 too), from the DH table and from the URDF."""
    rng = np.random.default_rng(5)
    dh = rrpgen.build(EXAMPLES / "panda.yaml", regressor=True)
    check_base(dh, rng)
    assert len(dh.base_parameter_names) == 43 == pinocchio_rank(PinocchioArm(parse_spec((EXAMPLES / "panda.yaml").read_text())), rng)
    urdf = rrpgen.build(EXAMPLES / "panda.urdf", tip="panda_hand", regressor=True)
    check_base(urdf, rng)
    oracle = PinocchioUrdf((EXAMPLES / "panda.urdf").read_text(), PANDA_LOCK)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, 7))
    reference = pin.computeJointTorqueRegressor(oracle.model, oracle.data, q, qd, qdd)
    Y = urdf.regressor(q, qd, qdd)
    np.testing.assert_allclose(Y[:, :70], reference, rtol=0, atol=1e-10 * np.abs(reference).max())
    np.testing.assert_array_equal(Y[:, 70:], np.diag(qd))  # the URDF's damping: one Fv column per joint
    friction = sum(name.startswith("Fv_") for name in urdf.base_parameter_names)
    assert friction == 7 and len(urdf.base_parameter_names) - friction == pinocchio_rank(oracle, rng)


@pytest.mark.slow
def test_classical_regrouping_is_exact():
    """Modified DH: link j's mass regroups into link j-1's inertias with a_j^2 and d_j^2 (Khalil's rules)."""
    module = rrpgen.build(EXAMPLES / "panda.yaml", regressor=True)
    names, base = list(module.inertial_parameter_names), list(module.base_parameter_names)
    row = module.base_parameter_map[base.index("Ixx_q3R")]
    assert row[names.index("m_q4")] == -0.00680625 and row[names.index("Iyy_q4")] == 1  # a_3 = 0.0825
    assert module.base_parameter_map[base.index("Izz_q2R"), names.index("m_q4")] == 0.10666225  # 0.316² + 0.0825²
    assert module.base_parameter_map[base.index("Izz_q1R"), names.index("Iyy_q2")] == 1
    assert "m_q1" not in base and not module.base_parameter_map[:, names.index("m_q1")].any()


@pytest.mark.slow
def test_base_regressor_is_cheaper(tmp_path, capsys):
    assert main(["build", str(EXAMPLES / "rrp.yaml"), "--regressor", "--force", "-o", str(tmp_path)]) == 0
    table = {line.split()[0]: int(line.split()[-1].replace(",", "")) for line in capsys.readouterr().out.splitlines()
             if line.strip().split(" ")[0] in ("regressor", "base_regressor")}
    assert table["base_regressor"] < table["regressor"]
    header = (tmp_path / "rrp" / "rrp.h").read_text()
    assert "#define RRP_N_BASE 12" in header and "void rrp_base_regressor(" in header


def test_show_prints_the_combinations(capsys):
    assert main(["show", str(EXAMPLES / "rrp.yaml"), "--base-parameters"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("rrp: 12 base parameters of 30")
    assert "Izz_theta1R = Izz_theta1 + 0.0225 m_theta2 + 0.3 mcz_theta2 + Iyy_theta2 + Izz_d3 = 0.0480625" in text
    assert "not identifiable (no effect on τ): m_theta1," in text
    module = rrpgen.build(EXAMPLES / "rrp.yaml", regressor=True)
    for name, value in zip(module.base_parameter_names, module.base_parameters()):
        line = next(line for line in text.splitlines() if line.split()[:1] == [name])
        assert float(line.rsplit("=", 1)[1]) == pytest.approx(value, rel=1e-5, abs=1e-12)
    assert main(["show", str(EXAMPLES / "rrp.yaml"), "--base-parameters", "--format", "latex"]) == 1
    assert "prints text only" in capsys.readouterr().err


def test_base_parameters_refuses_bad_shapes():
    module = rrpgen.build(EXAMPLES / "rrp.yaml", regressor=True)
    with pytest.raises(ValueError, match=r"pi must have shape \(30,\)"):
        module.base_parameters(np.zeros(29))
