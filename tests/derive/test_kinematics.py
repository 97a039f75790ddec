"""Tool pose, link poses, the geometric Jacobian and J̇ q̇ against Pinocchio: random DH arms of both
conventions with a tool frame, and URDFs (the tip link's frame) through Pinocchio's own parser."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, random_arm

import rrpgen
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf, _rx, _se3

EXAMPLES = ROOT / "examples"
TOOL = "tool: {xyz: [0.05, -0.02, 0.12], rpy: [0.3, -90 deg, 0.7]}\n"


def rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    return pin.rpy.rpyToMatrix(roll, pitch, yaw)


def add_frame(model: pin.Model, joint: int, placement: pin.SE3) -> int:
    return model.addFrame(pin.Frame("tool", joint, 0, placement, pin.FrameType.OP_FRAME))


def compare(module, oracle, frame: int, link_joints: list[int], link_offsets: list[pin.SE3], seed: int) -> None:
    model = oracle.model
    data = model.createData()
    rng = np.random.default_rng(seed)
    for _ in range(5):
        q, qd = rng.uniform(-np.pi, np.pi, module.n), rng.normal(size=module.n)
        x = oracle.configuration(q)
        pin.forwardKinematics(model, data, x, qd, np.zeros(module.n))
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(module.forward_kinematics(q), data.oMf[frame].homogeneous, rtol=0, atol=1e-12)
        J = pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(module.jacobian(q), J, rtol=0, atol=1e-12)
        pin.forwardKinematics(model, data, x, qd, np.zeros(module.n))
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(module.jacobian_dot_qd(q, qd), acceleration.vector, rtol=0, atol=1e-11)
        poses = module.link_poses(q)
        assert poses.shape == (module.n + 1, 4, 4)
        np.testing.assert_array_equal(poses[0], np.eye(4))
        for k, (joint, offset) in enumerate(zip(link_joints, link_offsets)):
            np.testing.assert_allclose(poses[k + 1], (data.oMi[joint] * offset).homogeneous, rtol=0, atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("seed, convention", [(31, "modified"), (32, "standard"), (33, "standard")])
def test_dh_arms_with_a_tool_agree_with_pinocchio(seed, convention, tmp_path):
    text = random_arm(seed, 5, convention).replace("links:\n", TOOL + "links:\n", 1)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    module, spec = rrpgen.build(path), parse_spec(text).numeric()
    oracle = PinocchioArm(spec)
    if convention == "modified":
        offsets = [pin.SE3.Identity()] * 5
    else:
        offsets = [_se3(np.eye(3), [float(link.a), 0, 0]) * _se3(_rx(float(link.alpha)), [0, 0, 0]) for link in spec.links]
    tool = _se3(rpy(0.3, -np.pi / 2, 0.7), [0.05, -0.02, 0.12])
    frame = add_frame(oracle.model, 5, offsets[-1] * tool)
    oracle.data = oracle.model.createData()
    compare(module, oracle, frame, [1, 2, 3, 4, 5], offsets, seed)


@pytest.mark.slow
@pytest.mark.parametrize("path, choices, tip", [("ur5.urdf", {}, "tool0"), ("panda.urdf", {"tip": "panda_hand"}, "panda_hand"),
                                               ("rrp.urdf", {}, "link3")])
def test_urdf_tip_frames_agree_with_pinocchio(path, choices, tip):
    """The tool frame is the tip link's frame; by default the end link of the only chain (UR5: tool0,
    past the fixed flange)."""
    module = rrpgen.build(EXAMPLES / path, **choices)
    lock = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0} if "panda" in path else {}
    oracle = PinocchioUrdf((EXAMPLES / path).read_text(), lock)
    frame = oracle.model.getFrameId(tip, pin.FrameType.BODY)
    joints = list(range(1, oracle.model.njoints))
    compare(module, oracle, frame, joints, [pin.SE3.Identity()] * len(joints), 3)


def test_a_bad_tool_is_one_line(tmp_path, capsys):
    from support import assert_refused

    path = tmp_path / "bad.yaml"
    path.write_text(random_arm(1, 2, "modified").replace("links:\n", "tool: {xyz: [0, 0]}\nlinks:\n", 1))
    assert_refused(capsys, path, "tool.xyz: expected a list of 3 values")
    path.write_text(random_arm(1, 2, "modified").replace("links:\n", "tool: {pos: [0, 0, 1]}\nlinks:\n", 1))
    assert_refused(capsys, path, "tool.pos: unknown key")
