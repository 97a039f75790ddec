"""A robot mounted with a placed base (``base: {xyz, rpy}`` of a DH spec): against Pinocchio with the
placement in its first joint's, to 1e-12: M, g, τ, C q̇, the energies, the tool pose, the link poses,
the Jacobian (world axes) and J̇ q̇, and Y π = τ; gravity stays in the world (a ceiling mount is the
robot under reversed gravity); the CasADi back end agrees; a spec without one is unchanged, a URDF's
base is its root link; ``show`` prints it; bad placements are one line."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, assert_refused, random_arm, relative_error

import rrpgen
from rrpgen.compiler import Options, build_casadi, derive_kernels
from rrpgen.errors import SpecError
from rrpgen.frontends.robot import load_robot
from rrpgen.frontends.spec import parse_spec
from rrpgen.packages import import_package
from rrpgen.testing.pinocchio import PinocchioArm, _rx, _se3

BASE = "base: {xyz: [0.4, -0.3, 1.2], rpy: [0.3, -0.5, 2.1]}\n"
TOOL = "tool: {xyz: [0.05, -0.02, 0.12], rpy: [0.3, 0.2, 0.7]}\n"


def placed(seed: int, convention: str, base: str = BASE, n: int = 5) -> str:
    return random_arm(seed, n, convention).replace("links:\n", base + TOOL + "links:\n", 1)


def write(tmp_path, text: str, name: str = "arm.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def oracle_with_tool(spec) -> tuple[PinocchioArm, int, list]:
    """Pinocchio's model of ``spec`` with the tool frame added, and the link frames in the joint frames."""
    oracle = PinocchioArm(spec)
    if spec.convention == "modified":
        offsets = [pin.SE3.Identity()] * spec.n
    else:
        offsets = [_se3(np.eye(3), [float(link.a), 0, 0]) * _se3(_rx(float(link.alpha)), [0, 0, 0]) for link in spec.links]
    xyz, rpy = ([float(v) for v in part] for part in spec.tool)
    tool = offsets[-1] * _se3(pin.rpy.rpyToMatrix(*rpy), xyz)
    frame = oracle.model.addFrame(pin.Frame("tool", spec.n, 0, tool, pin.FrameType.OP_FRAME))
    oracle.data = oracle.model.createData()
    return oracle, frame, offsets


@pytest.mark.slow
@pytest.mark.parametrize("seed, convention, regressor", [(41, "modified", True), (42, "standard", False)])
def test_a_placed_base_agrees_with_pinocchio(seed, convention, regressor, tmp_path):
    text = placed(seed, convention)
    module, spec = rrpgen.build(write(tmp_path, text), regressor=regressor), parse_spec(text).numeric()
    oracle, frame, offsets = oracle_with_tool(spec)
    model, data = oracle.model, oracle.data
    rng = np.random.default_rng(seed)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 5), rng.normal(size=5), rng.normal(size=5)
        np.testing.assert_allclose(module.M(q), oracle.M(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(module.g(q), oracle.g(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(module.inverse_dynamics(q, qd, qdd), oracle.tau(q, qd, qdd), rtol=0, atol=1e-12)
        np.testing.assert_allclose(module.C(q, qd) @ qd, oracle.Cqd(q, qd), rtol=0, atol=1e-12)
        assert module.potential_energy(q) == pytest.approx(oracle.potential(q), rel=0, abs=1e-12)
        assert module.kinetic_energy(q, qd) == pytest.approx(oracle.kinetic(q, qd), rel=0, abs=1e-12)
        pin.forwardKinematics(model, data, q, qd, np.zeros(5))
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(module.forward_kinematics(q), data.oMf[frame].homogeneous, rtol=0, atol=1e-12)
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(module.jacobian(q), J, rtol=0, atol=1e-12)
        pin.forwardKinematics(model, data, q, qd, np.zeros(5))
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(module.jacobian_dot_qd(q, qd), acceleration.vector, rtol=0, atol=1e-11)
        poses = module.link_poses(q)
        np.testing.assert_allclose(poses[0], oracle.base.homogeneous, rtol=0, atol=1e-15)
        for k, offset in enumerate(offsets):
            np.testing.assert_allclose(poses[k + 1], (data.oMi[k + 1] * offset).homogeneous, rtol=0, atol=1e-12)
        if regressor:
            np.testing.assert_allclose(module.regressor(q, qd, qdd) @ module.inertial_parameters,
                                       oracle.tau(q, qd, qdd), rtol=0, atol=1e-11)


def kernels_of(text: str) -> dict:
    return {k.name: (k.doc, k.temps, k.results) for k in derive_kernels(parse_spec(text)).kernels}


@pytest.mark.slow
def test_no_base_and_a_zero_base_are_the_world_frame():
    """An all-zero placement is no placement: the same kernels, docs and all (the base frame)."""
    plain = random_arm(43, 3, "standard")
    kernels = kernels_of(plain)
    assert kernels_of(plain.replace("links:\n", "base: {xyz: [0, 0, 0.0], rpy: [0, 0 deg, 0]}\nlinks:\n", 1)) == kernels
    assert "in the base frame" in kernels["forward_kinematics"][0]
    moved = kernels_of(plain.replace("links:\n", "base: {xyz: [0, 0, 0.5]}\nlinks:\n", 1))
    assert "in the world frame" in moved["forward_kinematics"][0] and "world-frame axes" in moved["jacobian"][0]
    assert moved["M"] == kernels["M"] and moved["inverse_dynamics"] == kernels["inverse_dynamics"]  # a lift: only P moves


@pytest.mark.slow
def test_gravity_stays_in_the_world(tmp_path):
    """Mounted upside down (roll 180°, exact), the arm feels gravity reversed in its own frame."""
    arm = random_arm(44, 4, "modified", tilt=False)
    ceiling = rrpgen.build(write(tmp_path, arm.replace("links:\n", "base: {rpy: [180 deg, 0, 0]}\nlinks:\n", 1), "a.yaml"))
    reversed_gravity = arm.replace("gravity: [0.000000, 0.000000, -9.810000]", "gravity: [0, 0, 9.81]")
    assert reversed_gravity != arm
    reference = rrpgen.build(write(tmp_path, reversed_gravity.replace("name: arm44", "name: up"), "b.yaml"))
    q = np.random.default_rng(4).uniform(-np.pi, np.pi, (20, 4))
    np.testing.assert_allclose(ceiling.g(q), reference.g(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ceiling.forward_kinematics(q)[:, 2, 3], -reference.forward_kinematics(q)[:, 2, 3],
                               rtol=0, atol=1e-12)


@pytest.mark.slow
def test_a_runtime_placement(tmp_path):
    """A base tilt that is a runtime parameter: g at any tilt is Pinocchio's at it; not with the
    regressor, whose base parameters depend on the gravity in the base frame."""
    text = placed(45, "modified", "  tilt: 0.2\nruntime: [tilt]\nbase: {rpy: [tilt, 0.1, 0]}\n", n=3)
    path = write(tmp_path, text)
    module = rrpgen.build(path)
    q = np.array([0.3, -1.2, 0.8])
    for tilt in (0.2, -0.7, 2.5):
        oracle = PinocchioArm(parse_spec(text.replace("  tilt: 0.2", f"  tilt: {tilt}")))
        np.testing.assert_allclose(module.g(q, params=[tilt]), oracle.g(q), rtol=0, atol=1e-12)
    with pytest.raises(SpecError, match="--regressor: runtime parameter 'tilt' sets the geometry or gravity"):
        derive_kernels(path, Options(regressor=True))


@pytest.mark.slow
def test_casadi_agrees_with_the_compiled_module(tmp_path):
    text = placed(46, "standard", n=3)
    path = write(tmp_path, text)
    compiled = rrpgen.build(path)
    result = build_casadi(path, tmp_path / "casadi")
    functions = import_package(result.package, f"{result.package.name}_{result.key[:12]}")
    rng = np.random.default_rng(46)
    for name, inputs in [("forward_kinematics", 1), ("link_poses", 1), ("jacobian", 1), ("jacobian_dot_qd", 2),
                         ("g", 1), ("inverse_dynamics", 3), ("potential_energy", 1)]:
        arguments = [rng.uniform(-1.5, 1.5, 3) for _ in range(inputs)]
        expected = getattr(compiled, name)(*arguments)
        got = np.array(getattr(functions, name)(*arguments).full()).reshape(np.shape(expected))
        assert relative_error(got, expected) <= 1e-12, name


def test_a_urdf_robot_is_placed_by_its_root_link():
    for path in ("rrp.urdf", "panda_urdf.yaml"):
        robot = load_robot(ROOT / "examples" / path)
        assert not robot.chain.placed and robot.chain.base_gravity == robot.chain.gravity


@pytest.mark.slow
def test_show_prints_the_placement(tmp_path, capsys):
    from rrpgen.cli import main

    path = write(tmp_path, placed(47, "modified", n=2))
    assert main(["show", str(path)]) == 0
    assert "  base frame in the world: xyz = [0.4, -0.3, 1.2], rpy = [0.3, -0.5, 2.1]" in capsys.readouterr().out
    for format in ("latex", "markdown"):
        assert main(["show", str(path), "--format", format]) == 0
        assert "; base frame in the world: xyz $" in capsys.readouterr().out
    assert main(["show", str(write(tmp_path, random_arm(47, 2, "modified"), "plain.yaml"))]) == 0
    assert "base frame in the world" not in capsys.readouterr().out


BAD = {
    "a link name": ("base: base_link\n", "base: expected a mapping with keys xyz, rpy, got a string"),
    "two coordinates": ("base: {xyz: [0, 1]}\n", "base.xyz: expected a list of 3 values, got a list"),
    "an unknown key": ("base: {position: [0, 0, 1]}\n", "base.position: unknown key"),
    "a word": ("base: {rpy: [tilted, 0, 0]}\n", "base.rpy[0]: invalid expression 'tilted'"),
    "infinite": ("base: {xyz: [0, 0, .inf]}\n", "base.xyz[2]: expected a finite real value"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_base_is_one_line(case, tmp_path, capsys):
    line, expected = BAD[case]
    path = write(tmp_path, random_arm(1, 2, "modified").replace("links:\n", line + "links:\n", 1), "bad.yaml")
    assert_refused(capsys, path, expected)
