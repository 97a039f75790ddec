"""The inertial-parameter regressor: against Pinocchio's computeJointTorqueRegressor column for
column (modified DH, whose link frames are Pinocchio's joint frames), Y pi = tau everywhere."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, assert_matches_single, random_arm

import rrpgen
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing.pinocchio import PinocchioArm

EXAMPLES = ROOT / "examples"


def build(text: str, tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    return rrpgen.build(path, regressor=True)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [21, 22])
def test_agrees_with_pinocchio_column_for_column(seed, tmp_path):
    text = random_arm(seed, 6, "modified")
    module, oracle = build(text, tmp_path), PinocchioArm(parse_spec(text))
    assert module.inertial_parameter_names[:10] == tuple(f"{k}_j1" for k in ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"))
    reference = np.concatenate([oracle.model.inertias[j].toDynamicParameters() for j in range(1, 7)])
    np.testing.assert_allclose(module.inertial_parameters, reference, rtol=1e-12, atol=1e-14)
    rng = np.random.default_rng(seed)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 6), rng.normal(size=6), rng.normal(size=6)
        Y = pin.computeJointTorqueRegressor(oracle.model, oracle.data, q, qd, qdd)
        np.testing.assert_allclose(module.regressor(q, qd, qdd), Y, rtol=0, atol=1e-10 * max(1, np.abs(Y).max()))


@pytest.mark.slow
@pytest.mark.parametrize("path", ["rrp.yaml", "puma560.yaml", "stanford.yaml", "panda.yaml", "ur5.urdf", "rrp.urdf"])
def test_times_the_parameters_is_inverse_dynamics(path):
    module = rrpgen.build(EXAMPLES / path, regressor=True)
    n, p = module.n, len(module.inertial_parameter_names)
    assert module.inertial_parameters.shape == (p,) and p >= 10 * n
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-1, 1, (50, n)) for _ in range(3))
    Y = module.regressor(q, qd, qdd)
    assert Y.shape == (50, n, p)
    tau = module.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(Y @ module.inertial_parameters, tau, rtol=0, atol=1e-10 * max(1, np.abs(tau).max()))
    assert_matches_single(Y[7], module.regressor(q[7], qd[7], qdd[7]), what="regressor")


@pytest.mark.slow
def test_standard_dh_parameters_are_in_the_dh_link_frame(tmp_path):
    """Standard DH: π is the spec's own link-frame data (com in link frame i, I moved to its origin)."""
    module = build(random_arm(23, 4, "standard"), tmp_path)
    spec = parse_spec(random_arm(23, 4, "standard")).numeric()
    link = spec.links[2]
    m, c = float(link.mass), np.array([float(v) for v in link.com])
    xx, yy, zz, xy, xz, yz = (float(v) for v in link.inertia)
    I = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]) + m * (c @ c * np.eye(3) - np.outer(c, c))
    expected = [m, *(m * c), I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]]
    np.testing.assert_allclose(module.inertial_parameters[20:30], expected, rtol=1e-12, atol=1e-15)
    q, qd, qdd = np.random.default_rng(2).normal(size=(3, 4))
    np.testing.assert_allclose(module.regressor(q, qd, qdd) @ module.inertial_parameters,
                               module.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-11)


@pytest.mark.slow
def test_friction_and_armature_columns(tmp_path):
    text = ("name: fa\nconvention: modified\nlinks:\n"
            "  - {joint: revolute, mass: 1, com: [0.1, 0, 0], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}, friction: {viscous: 0.5, coulomb: 0.2}}\n"
            "  - {joint: prismatic, alpha: 90 deg, mass: 2, inertia: {xx: 0.1, yy: 0.1, zz: 0.1}, armature: 0.3}\n")
    module = build(text, tmp_path)
    assert module.inertial_parameter_names[20:] == ("Fv_q1", "Fc_q1", "Ia_q2")
    np.testing.assert_array_equal(module.inertial_parameters[20:], [0.5, 0.2, 0.3])
    q, qd, qdd = np.array([0.3, 0.4]), np.array([-1.5, 2.0]), np.array([0.7, -0.2])
    Y = module.regressor(q, qd, qdd)
    np.testing.assert_array_equal(Y[:, 20:], [[-1.5, -1.0, 0.0], [0.0, 0.0, -0.2]])
    np.testing.assert_allclose(Y @ module.inertial_parameters, module.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-13)


def test_only_on_request(capsys, tmp_path):
    """A default build has no regressor (and no extra build time); --regressor adds it."""
    from rrpgen.cli import main

    plain = rrpgen.build(EXAMPLES / "rrp.yaml")
    assert not hasattr(plain, "regressor") and plain.inertial_parameters.shape == (30,)
    assert main(["build", str(EXAMPLES / "rrp.yaml"), "--regressor", "-o", str(tmp_path)]) == 0
    assert "void rrp_regressor(" in (tmp_path / "rrp" / "rrp.h").read_text()
