"""Mimic joints as coupled coordinates: a joint with ``<mimic joint= multiplier= offset=>`` moves as
multiplier·q_driver + offset and has no coordinate of its own.  Against Pinocchio's reading of the
same URDF with the coupling G applied to its uncoupled model (M = GᵀMG, τ = Gᵀτ(G q̈), J G ...),
which itself agrees with Pinocchio's own mimic joints where its algorithms take them; and the
structural properties (Ṁ − 2C skew, g = ∂P/∂q) on the coupled dynamics."""

from __future__ import annotations

import dataclasses
import importlib
import sys
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
import pytest
import sympy
from support import ROOT, assert_close, frames_agree

import rrpgen
from rrpgen.compiler import build_casadi
from rrpgen.derive import newton_euler
from rrpgen.derive.dynamics import derive
from rrpgen.derive.tape import Tape
from rrpgen.errors import SpecError
from rrpgen.frontends.robot import load_robot
from rrpgen.frontends.urdf import parse_urdf
from rrpgen.testing import random_tree_urdf
from rrpgen.testing.pinocchio import PinocchioUrdf
from rrpgen.tools.check import check

EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    """A random tree of 7 joints, the last 3 mimic joints (one of them of a mimic joint), with the
    regressor and the derivatives; and its oracle."""
    path = tmp_path_factory.mktemp("mimic") / "tree.urdf"
    path.write_text(random_tree_urdf(3, 7, mimic=3))
    return rrpgen.build(path, regressor=True, derivatives=True), PinocchioUrdf(path.read_text()), path


def test_the_tree_reads_with_the_coordinates_pinocchio_has():
    robot = load_robot(EXAMPLES / "panda.urdf")
    assert robot.n == 8 and robot.chain.n == 9
    assert robot.joint_names == PinocchioUrdf((EXAMPLES / "panda.urdf").read_text()).joint_names
    assert robot.joint_names == tuple(pin.buildModelFromUrdf(str(EXAMPLES / "panda.urdf"), mimic=True).names[1:9])
    follower = robot.chain.joints[8]
    assert follower.name == "panda_finger_joint2" and follower.follows == (7, 1)


def test_the_oracle_is_pinocchios_own_mimic_model():
    """Where Pinocchio's algorithms take its mimic joints (CRBA, RNEA), they give the oracle's numbers."""
    text = (EXAMPLES / "panda.urdf").read_text()
    oracle = PinocchioUrdf(text)
    model = pin.buildModelFromUrdf(str(EXAMPLES / "panda.urdf"), mimic=True)
    data = model.createData()
    rng = np.random.default_rng(5)
    for q, qd, qdd in rng.uniform(-1, 1, (3, 3, 8)):
        M = pin.crba(model, data, q)
        assert_close(np.triu(M) + np.triu(M, 1).T, oracle.M(q), 1e-14)
        assert_close(pin.rnea(model, data, q, qd, qdd), oracle.tau(q, qd, qdd) - oracle.friction(qd), 1e-14)


@pytest.mark.slow
def test_a_random_tree_with_mimic_joints_agrees_with_pinocchio(tree):
    module, oracle, _ = tree
    assert module.n == 4 and module.joint_names == oracle.joint_names
    rng = np.random.default_rng(7)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (4, 3, module.n)):
        assert_close(module.M(q), oracle.M(q))
        assert_close(module.g(q), oracle.g(q))
        assert_close(module.C(q, qd) @ qd, oracle.Cqd(q, qd))
        assert_close(module.C(q, qd), oracle.christoffel(q, qd), 1e-7)
        tau = oracle.tau(q, qd, qdd)
        assert_close(module.inverse_dynamics(q, qd, qdd), tau)
        assert_close(module.forward_dynamics(q, qd, tau), qdd, 1e-9)
        assert_close(module.kinetic_energy(q, qd), oracle.kinetic(q, qd))
        assert_close(module.potential_energy(q), oracle.potential(q))
        assert_close(module.regressor(q, qd, qdd) @ module.inertial_parameters, tau)


@pytest.mark.slow
def test_its_frames_agree_with_pinocchio(tree):
    """The frames of kinematics, and the link poses: one per body, the mimic joints' too."""
    module, oracle, _ = tree
    frames_agree(module, oracle, module.frame_names, 8)
    q = np.random.default_rng(2).uniform(-1.5, 1.5, module.n)
    poses = module.link_poses(q)
    assert poses.shape == (oracle.model.njoints, 4, 4)
    pin.forwardKinematics(oracle.model, oracle.data, oracle.configuration(q))
    for k, placement in enumerate(oracle.data.oMi[1:], start=1):  # a URDF joint frame is its child link's frame
        assert_close(poses[k], placement.homogeneous, 1e-14)


@pytest.mark.slow
def test_the_python_back_ends_give_the_same_numbers(tree, tmp_path):
    pytest.importorskip("casadi")
    module, _, path = tree
    package = build_casadi(path, tmp_path).package
    sys.path.insert(0, str(tmp_path))
    try:
        sys.modules.pop(package.name, None)  # another test's robot of the same name
        casadi_module = importlib.import_module(package.name)
    finally:
        sys.path.remove(str(tmp_path))
    q, qd, qdd = np.random.default_rng(3).uniform(-1, 1, (3, module.n))
    assert_close(np.array(casadi_module.M(q)), module.M(q), 1e-14)
    assert_close(np.array(casadi_module.inverse_dynamics(q, qd, qdd)).ravel(), module.inverse_dynamics(q, qd, qdd), 1e-14)
    assert_close(np.array(casadi_module.link_poses(q)).reshape(-1, 4, 4), module.link_poses(q), 1e-14)


@pytest.mark.slow
def test_its_derivatives_agree_with_pinocchio(tree):
    """∂τ/∂q = Gᵀ (∂τ/∂q_joints) G, from Pinocchio's RNEA derivatives of the uncoupled model."""
    module, oracle, _ = tree
    G, model, data = oracle.coupling, oracle.model, oracle.data
    damping = G.T @ np.diag(model.damping) @ G
    rng = np.random.default_rng(9)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, module.n)):
        dq, dv, _ = pin.computeRNEADerivatives(model, data, oracle.configuration(q), G @ qd, G @ qdd)
        dtau_dq, dtau_dqd = module.inverse_dynamics_derivatives(q, qd, qdd)
        assert_close(dtau_dq, G.T @ dq @ G)
        assert_close(dtau_dqd, G.T @ dv @ G + damping)
        Minv = np.linalg.inv(oracle.M(q))
        tau = oracle.tau(q, qd, qdd)
        dqdd_dq, dqdd_dqd, dqdd_dtau = module.forward_dynamics_derivatives(q, qd, tau)
        assert_close(dqdd_dtau, Minv, 1e-9)
        assert_close(dqdd_dq, -Minv @ dtau_dq, 1e-9)
        assert_close(dqdd_dqd, -Minv @ dtau_dqd, 1e-9)


@pytest.mark.slow
def test_its_properties_hold(tree):
    """M symmetric positive definite, Ṁ − 2C skew, C q̇ the bias, g = ∂P/∂q, τ − (M q̈ + C q̇ + g)
    the joints' friction: ``rrpgen check`` on the coupled dynamics."""
    robot = load_robot(tree[2])
    findings = check(robot, states=20)
    assert all(finding.ok for finding in findings), [f for f in findings if not f.ok]
    assert any("skew" in finding.name for finding in findings)


@pytest.mark.parametrize("seed, floating", [(21, False), (22, True)])
def test_the_coupled_mass_matrix_is_the_coupling_of_the_joints(seed, floating):
    """Newton-Euler forms M in the coordinates directly (a coordinate's wrenches summed where its
    joints' paths meet): equal to Gᵀ M G of the joint-space M at any joint values, and with the
    joints' armature to the same plus Gᵀ diag(Ia) G (multipliers other than ±1 among them)."""
    chain = parse_urdf(random_tree_urdf(seed, 6, mimic=3), "tree.urdf", floating_base=floating).chain.numeric()
    assert chain.coupled
    tape = Tape()
    derived = newton_euler.derive(chain, tape)
    offset = 6 if floating else 0
    G = np.zeros((offset + chain.n, offset + chain.coordinates.n - offset))
    G[:offset, :offset] = np.eye(offset)
    G[offset:, offset:] = np.array(chain.coupling, float)
    assert len({abs(share) for share in G[G != 0]}) > 1
    rng = np.random.default_rng(seed)
    symbols = (*chain.base_symbols[0], *chain.q)

    def joint_space(A, values):
        return np.array(tape.evaluate([e for row in A for e in row], values), float).reshape(len(A), -1)

    values = dict(zip(symbols, rng.uniform(-1.5, 1.5, len(symbols))))  # any joint values
    assert_close(joint_space(derived.coupled_M, values), G.T @ joint_space(derived.M, values) @ G, 1e-13)

    armature = rng.uniform(0.01, 0.5, chain.n)
    rotors = derive(dataclasses.replace(chain, joints=tuple(dataclasses.replace(j, armature=sympy.Float(a))
                                                            for j, a in zip(chain.joints, armature))))
    q = rng.uniform(-1.5, 1.5, chain.coordinates.nq)
    values = dict(zip(chain.coordinates.q, q))
    values |= {s: float(v.xreplace(values)) for s, v in chain.mimic_values().items() if s in chain.q}
    M = np.array(rotors.tape.evaluate([e for row in rotors.M for e in row], values), float).reshape(len(G[0]), -1)
    assert_close(M, G.T @ (joint_space(derived.M, values) + np.diag(np.r_[np.zeros(offset), armature])) @ G, 1e-13)


def _chain(mimic: str) -> str:
    """A URDF chain of three joints, the second with ``mimic`` (a <mimic> element or nothing)."""
    link = ('<link name="{0}"><inertial><origin xyz="0.1 0.02 -0.05" rpy="0.3 0.1 0"/><mass value="{1}"/>'
            '<inertia ixx="0.03" iyy="0.02" izz="0.025" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>')
    joint = ('<joint name="{0}" type="{1}"><parent link="{2}"/><child link="{3}"/><origin xyz="0.1 0 0.3" rpy="0.4 0 0.2"/>'
             '<axis xyz="{4}"/><limit lower="-2" upper="2" effort="1" velocity="1"/>{5}</joint>')
    return ('<robot name="coupled"><link name="base"/>' + link.format("a", 2.0) + link.format("b", 1.5) + link.format("c", 0.8)
            + joint.format("j1", "revolute", "base", "a", "0 0 1", "") + joint.format("j2", "revolute", "a", "b", "0 1 0", mimic)
            + joint.format("j3", "prismatic", "b", "c", "1 0 0", "") + "</robot>")


def test_a_chain_with_a_mimic_joint_agrees_with_pinocchio(tmp_path):
    """A mimic joint inside a serial chain (built as a chain): its driver's column gains its share."""
    text = _chain('<mimic joint="j1" multiplier="-0.5" offset="0.3"/>')
    path = tmp_path / "coupled.urdf"
    path.write_text(text)
    robot = load_robot(path)
    assert robot.joint_names == ("j1", "j3") and robot.chain.serial and robot.chain.joints[1].follows == (0, -0.5)
    module, oracle = rrpgen.build(path), PinocchioUrdf(text)
    rng = np.random.default_rng(11)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, 2)):
        assert_close(module.M(q), oracle.M(q))
        assert_close(module.C(q, qd), oracle.christoffel(q, qd), 1e-7)
        assert_close(module.g(q), oracle.g(q))
        assert_close(module.inverse_dynamics(q, qd, qdd), oracle.tau(q, qd, qdd))
        assert_close(module.forward_dynamics(q, qd, oracle.tau(q, qd, qdd)), qdd)
        assert_close(module.forward_kinematics(q), oracle_pose(oracle, q, "c"))


def oracle_pose(oracle, q, link: str) -> np.ndarray:
    """The pose of ``link`` in Pinocchio's model of ``oracle`` at the coordinates ``q``."""
    pin.framesForwardKinematics(oracle.model, oracle.data, oracle.configuration(q))
    return oracle.data.oMf[oracle.model.getFrameId(link)].homogeneous


def test_a_held_driver_holds_its_mimic_joints(tmp_path):
    """A driver in ``lock`` holds its mimic joints (and theirs) at multiplier·value + offset, as
    Pinocchio with all of them locked."""
    text = random_tree_urdf(3, 7, mimic=3)
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    mimic = {joint.get("name"): joint.find("mimic") for joint in ElementTree.fromstring(text).findall("joint")}
    assert mimic["j4"].get("joint") == "j1" and mimic["j5"].get("joint") == "j4"
    held = {"j1": 0.4}
    for name in ("j4", "j5"):
        element = mimic[name]
        held[name] = float(element.get("multiplier")) * held[element.get("joint")] + float(element.get("offset"))
    robot = load_robot(path, lock={"j1": 0.4})
    assert [j.name for j in robot.chain.joints] == ["j0", "j3", "j6", "j2"] and robot.n == 3
    module, oracle = rrpgen.build(path, lock={"j1": 0.4}), PinocchioUrdf(text, held)
    rng = np.random.default_rng(4)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (2, 3, module.n)):
        assert_close(module.M(q), oracle.M(q))
        assert_close(module.inverse_dynamics(q, qd, qdd), oracle.tau(q, qd, qdd))


@pytest.mark.slow
def test_the_panda_with_its_coupled_fingers_agrees_with_pinocchio():
    module, oracle = rrpgen.build(EXAMPLES / "panda.urdf"), PinocchioUrdf((EXAMPLES / "panda.urdf").read_text())
    assert module.frame_names == ("panda_hand_tcp", "panda_leftfinger", "panda_rightfinger")
    rng = np.random.default_rng(6)
    for q, qd, qdd in rng.uniform(-1, 1, (3, 3, 8)):
        assert_close(module.M(q), oracle.M(q))
        assert_close(module.C(q, qd) @ qd, oracle.Cqd(q, qd))
        assert_close(module.g(q), oracle.g(q))
        tau = oracle.tau(q, qd, qdd)
        assert_close(module.inverse_dynamics(q, qd, qdd), tau)
        np.testing.assert_allclose(oracle.M(q) @ (module.forward_dynamics(q, qd, tau) - qdd), 0, atol=1e-12)
    frames_agree(module, oracle, module.frame_names, 6)


def _mimic(text: str, joint: str, leader: str) -> str:
    """``text`` with joint ``joint`` (of ``random_tree_urdf``) mimicking ``leader``."""
    return text.replace(f'<child link="l{joint[1:]}"/>', f'<child link="l{joint[1:]}"/><mimic joint="{leader}"/>', 1)


def test_a_cycle_of_mimic_joints_is_one_line():
    text = _mimic(_mimic(random_tree_urdf(2, 4), "j2", "j3"), "j3", "j2")
    with pytest.raises(SpecError, match=r"tree.urdf, line \d+: the mimic joints j2, j3 mimic one another in a cycle"):
        parse_urdf(text, "tree.urdf")
