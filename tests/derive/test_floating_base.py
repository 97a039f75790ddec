"""Floating bases: random trees whose root link flies free, read from URDF and compared with
Pinocchio's own reading of the same file on a ``JointModelFreeFlyer`` (CRBA, RNEA, ABA, its
``computeCoriolisMatrix``, energies, frame placements, LOCAL_WORLD_ALIGNED Jacobians and
classical accelerations, ``integrate`` and ``difference``); the properties that hold by
construction (M symmetric positive definite and independent of the base's pose, Ṁ − 2C skew along
the motion, C v the bias); the quaternion normalised; one-line refusals of what is not supported."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, assert_refused, frames_at_state_agree, relative_error

import rrpgen
from rrpgen.cli import main
from rrpgen.errors import SpecError
from rrpgen.frontends.robot import load_robot
from rrpgen.frontends.spec import load_spec
from rrpgen.testing import random_tree_arm, random_tree_urdf
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf
from rrpgen.tools.show import render, show

@pytest.fixture(scope="module", params=[0, pytest.param(1, marks=pytest.mark.slow)], ids=["floating0", "floating1"])
def floating(request, tmp_path_factory):
    text = random_tree_urdf(request.param, 5, heavy_base=True)
    path = tmp_path_factory.mktemp("floating") / "tree.urdf"
    path.write_text(text)
    return rrpgen.build(path, floating_base=True), PinocchioUrdf(text, floating_base=True), path


def states(module, count: int = 4, seed: int = 5):
    """(q, v, v̇): base positions, quaternions of any length (not unit), joint values, rates."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        quaternion = rng.normal(size=4) * rng.uniform(0.3, 3)
        q = np.concatenate([rng.uniform(-2, 2, 3), quaternion, rng.uniform(-2.5, 2.5, module.nq - 7)])
        yield q, rng.uniform(-2, 2, module.nv), rng.uniform(-2, 2, module.nv)


def test_coordinates_are_pinocchios(floating):
    module, oracle, _ = floating
    assert (module.nq, module.nv, module.n) == (6 + oracle.n + 1, 6 + oracle.n, 6 + oracle.n)
    assert module.joint_names == oracle.joint_names  # the base is not a joint
    q = np.r_[0.1, 0.2, 0.3, 0, 0, 0, 1, np.zeros(oracle.n)]
    assert module.M(q).shape == (module.nv, module.nv) and module.g(q).shape == (module.nv,)
    with pytest.raises(ValueError, match=rf"q must have shape \({module.nq},\)"):
        module.M(np.zeros(module.nv))


def test_dynamics_agree_with_pinocchio(floating):
    module, oracle, _ = floating
    model, data = oracle.model, oracle.model.createData()
    for q, v, a in states(module):
        x = oracle.configuration(q)
        tau = oracle.tau(q, v, a)
        assert relative_error(module.M(q), oracle.M(q)) < 1e-12
        assert relative_error(module.g(q), oracle.g(q)) < 1e-12
        assert relative_error(module.C(q, v), pin.computeCoriolisMatrix(model, data, x, v)) < 1e-12
        assert relative_error(module.C(q, v) @ v, oracle.Cqd(q, v)) < 1e-12
        assert relative_error(module.inverse_dynamics(q, v, a), tau) < 1e-12
        assert relative_error(module.forward_dynamics(q, v, tau), a) < 1e-10
        assert relative_error(module.kinetic_energy(q, v), oracle.kinetic(q, v)) < 1e-12
        assert relative_error(module.potential_energy(q), oracle.potential(q)) < 1e-12


@pytest.mark.slow
def test_batches_equal_single_calls(floating):
    module, _, _ = floating
    q, v, a = (np.stack(x) for x in zip(*states(module, 9)))
    for name, args in (("M", (q,)), ("C", (q, v)), ("inverse_dynamics", (q, v, a)), ("jacobian", (q,))):
        batch = getattr(module, name)(*args)
        for k in range(len(q)):
            np.testing.assert_allclose(batch[k], getattr(module, name)(*(x[k] for x in args)), rtol=1e-13, atol=1e-13)


def test_properties_hold_by_construction(floating):
    module, _, _ = floating
    step = 1e-6
    for q, v, _ in states(module, 3):
        M, C = module.M(q), module.C(q, v)
        assert np.array_equal(M, M.T) and np.linalg.eigvalsh(M).min() > 0
        moved = np.r_[q[:7] * [-3, 1, 2, 1, -1, 2, 1], q[7:]]  # another pose of the base, the joints as they are
        np.testing.assert_allclose(module.M(moved), M, rtol=0, atol=1e-12 * np.abs(M).max())
        Mdot = (module.M(module.integrate(q, v, step)) - module.M(module.integrate(q, v, -step))) / (2 * step)
        S = Mdot - 2 * C
        assert np.abs(S + S.T).max() < 1e-6 * max(1.0, np.abs(Mdot).max())
        scaled = np.r_[q[:3], 2.5 * q[3:7], q[7:]]  # the quaternion is normalised: any length means the same rotation
        np.testing.assert_allclose(module.inverse_dynamics(scaled, v, v), module.inverse_dynamics(q, v, v), rtol=1e-13,
                                   atol=1e-12)


@pytest.mark.slow
def test_frames_agree_with_pinocchio(floating):
    module, oracle, _ = floating
    for q, v, _ in states(module, 3):
        data = frames_at_state_agree(module, oracle, q, v)
        base = module.link_poses(q)[0]
        np.testing.assert_allclose(base, data.oMi[1].homogeneous, rtol=0, atol=1e-13)


def test_integrate_and_difference_are_pinocchios(floating):
    module, oracle, _ = floating
    model = oracle.model
    for q, v, _ in states(module, 3):
        for scale in (0.3, 1e-7, 0.0):  # small angles take the series
            moved = module.integrate(q, v, scale)
            reference = pin.integrate(model, oracle.configuration(q), v * scale)
            np.testing.assert_allclose(oracle.configuration(moved), reference, rtol=0, atol=1e-13)
            np.testing.assert_allclose(np.linalg.norm(moved[3:7]), 1.0, rtol=0, atol=1e-15)
            np.testing.assert_allclose(module.difference(q, moved), v * scale, rtol=0, atol=1e-12)
        other = next(states(module, 1, seed=9))[0]
        np.testing.assert_allclose(module.difference(q, other),
                                   pin.difference(model, oracle.configuration(q), oracle.configuration(other)),
                                   rtol=0, atol=1e-12)
    q, v, _ = (np.stack(x) for x in zip(*states(module, 4)))
    assert module.integrate(q, v, 0.1).shape == q.shape and module.difference(q, q).shape == v.shape


@pytest.mark.slow
def test_a_chain_flies_too(tmp_path):
    """A serial chain (the RRP arm's URDF) on a floating base: the same agreement, and its fixed-base
    build keeps its kernels."""
    text = open("examples/rrp.urdf").read().replace('<link name="base"/>', '<link name="base"><inertial>'
                                                    '<mass value="3"/><inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0" '
                                                    'ixz="0" iyz="0"/></inertial></link>')
    path = tmp_path / "rrp.urdf"
    path.write_text(text)
    module, oracle = rrpgen.build(path, floating_base=True), PinocchioUrdf(text, floating_base=True)
    for q, v, a in states(module, 3):
        assert relative_error(module.M(q), oracle.M(q)) < 1e-12
        assert relative_error(module.inverse_dynamics(q, v, a), oracle.tau(q, v, a)) < 1e-12


@pytest.mark.parametrize("choice, message", [
    ({"method": "lagrange"}, "a floating base does not support method lagrange yet"),
    ({"base": "l0"}, "a floating base is the root link 'base', not 'l0'"),
])
def test_what_is_not_supported_is_refused_in_one_line(choice, message, tmp_path):
    path = tmp_path / "tree.urdf"
    path.write_text(random_tree_urdf(0, 3, heavy_base=True))
    with pytest.raises(SpecError, match=message) as error:
        rrpgen.build(path, floating_base=True, **choice)
    assert "\n" not in str(error.value)


@pytest.mark.slow
def test_derivatives_and_the_regressor_agree_with_pinocchio(tmp_path):
    """∂τ/∂q in Pinocchio's tangent (the base moved by a twist in its frame), ∂τ/∂v, ∂q̈, M⁻¹, and
    the regressor (the base's ten parameters first) with its base parameters."""
    text = random_tree_urdf(0, 4, heavy_base=True)
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    module = rrpgen.build(path, floating_base=True, derivatives=True, regressor=True)
    oracle = PinocchioUrdf(text, floating_base=True)
    model, data = oracle.model, oracle.model.createData()
    damping = np.diag(model.damping)
    for q, v, a in states(module, 3):
        x = oracle.configuration(q)
        dq, dv, _ = pin.computeRNEADerivatives(model, data, x, v, a)
        tau_q, tau_v = module.inverse_dynamics_derivatives(q, v, a)
        assert relative_error(tau_q, dq) < 1e-10 and relative_error(tau_v, dv + damping) < 1e-10
        tau = pin.rnea(model, data, x, v, a)
        ddq, ddv, Minv = pin.computeABADerivatives(model, data, x, v, tau)
        qdd_q, qdd_v, qdd_tau = module.forward_dynamics_derivatives(q, v, tau + model.damping * v)
        assert relative_error(qdd_q, ddq) < 1e-10 and relative_error(qdd_v, ddv - Minv @ damping) < 1e-10
        assert relative_error(qdd_tau, np.triu(Minv) + np.triu(Minv, 1).T) < 1e-10
        Y = module.regressor(q, v, a)
        assert relative_error(Y[:, :10 * (model.njoints - 1)], pin.computeJointTorqueRegressor(model, data, x, v, a)) < 1e-12
        assert relative_error(Y @ module.inertial_parameters, module.inverse_dynamics(q, v, a)) < 1e-12
        assert relative_error(module.base_regressor(q, v, a) @ module.base_parameters(), Y @ module.inertial_parameters) < 1e-10
    assert module.inertial_parameter_names[:2] == ("m_base", "mcx_base")


def test_the_choice_is_part_of_the_model(tmp_path):
    path = tmp_path / "tree.urdf"
    path.write_text(random_tree_urdf(0, 3, heavy_base=True))
    fixed, free = load_robot(path), load_robot(path, floating_base=True)
    assert fixed.key != free.key and free.chain.floating.name == "base" and fixed.chain.floating is None
    assert free.chain.coordinates.n == free.n + 6 and free.n == fixed.n and free.joint_names == fixed.joint_names
    spec = tmp_path / "robot.yaml"
    spec.write_text("urdf: tree.urdf\nfloating_base: true\n")
    assert load_robot(spec).key == free.key


FLOATING_BASE = "base:\n  floating: true\n  mass: 3.5\n  com: [0.02, -0.01, 0.05]\n  inertia: {xx: 0.05, yy: 0.07, zz: 0.04, xy: 0.003}\n"


@pytest.mark.parametrize("convention", ["modified", pytest.param("standard", marks=pytest.mark.slow)])
def test_dh_trees_on_a_floating_base_agree_with_pinocchio(convention, tmp_path):
    """``base: {floating: true, mass, com, inertia}`` in a YAML spec of DH rows (a tree here)."""
    path = tmp_path / "tree.yaml"
    path.write_text(random_tree_arm(3, 4, convention) + FLOATING_BASE)
    module, oracle = rrpgen.build(path), PinocchioArm(load_spec(path))
    model, data = oracle.model, oracle.model.createData()
    assert module.nq == module.nv + 1 == 6 + 4 + 1
    for q, v, a in states(module, 3):
        x = oracle.configuration(q)
        assert relative_error(module.M(q), oracle.M(q)) < 1e-12
        assert relative_error(module.C(q, v), pin.computeCoriolisMatrix(model, data, x, v)) < 1e-12
        assert relative_error(module.inverse_dynamics(q, v, a), oracle.tau(q, v, a)) < 1e-12
        assert relative_error(module.potential_energy(q), oracle.potential(q)) < 1e-12


@pytest.mark.slow
def test_mimic_joints_on_a_floating_base(tmp_path):
    text = random_tree_urdf(2, 6, mimic=2, heavy_base=True)
    path = tmp_path / "mimic.urdf"
    path.write_text(text)
    module, oracle = rrpgen.build(path, floating_base=True), PinocchioUrdf(text, floating_base=True)
    G = oracle.coupling
    for q, v, a in states(module, 3):
        C = G.T @ pin.computeCoriolisMatrix(oracle.model, oracle.model.createData(), oracle.configuration(q), G @ v) @ G
        assert relative_error(module.M(q), oracle.M(q)) < 1e-12
        assert relative_error(module.C(q, v), C) < 1e-12
        assert relative_error(module.inverse_dynamics(q, v, a), oracle.tau(q, v, a)) < 1e-12


def test_a_massless_floating_base_and_bad_ones_in_yaml(tmp_path, capsys):
    spec = tmp_path / "robot.yaml"
    spec.write_text(random_tree_arm(3, 4, "modified") + "base: floating\n")
    assert load_robot(spec).chain.floating.mass == 0
    for base, message in [("{floating: false}", "base.floating: expected true"),
                          ("{floating: true, mass: -1}", "base.mass"),
                          ("{floating: true, xyz: [0, 0, 1]}", "base.xyz: unknown key")]:
        spec.write_text(random_tree_arm(3, 4, "modified") + f"base: {base}\n")
        assert_refused(capsys, spec, message)


@pytest.mark.slow
@pytest.mark.parametrize("target", ["casadi", "jax", "torch"])
def test_the_python_back_ends_on_a_floating_base(target, floating, tmp_path):
    module, _, path = floating
    framework = pytest.importorskip({"casadi": "casadi", "jax": "jax", "torch": "torch"}[target])
    if target == "jax":
        framework.config.update("jax_enable_x64", True)
    package = getattr(rrpgen, f"build_{target}")(path, tmp_path, floating_base=True)
    assert (package.nq, package.nv) == (module.nq, module.nv)
    for q, v, a in states(module, 2):
        args = [framework.tensor(x) for x in (q, v, a)] if target == "torch" else (q, v, a)
        result = np.asarray(package.inverse_dynamics(*args)).ravel()
        assert relative_error(result, module.inverse_dynamics(q, v, a)) < 1e-12
        for scale in (0.3, 1e-7):  # integrate and difference, as the C module's package has them (the series too)
            moved = np.asarray(package.integrate(args[0], args[1], scale)).ravel()
            np.testing.assert_allclose(moved, module.integrate(q, v, scale), rtol=0, atol=1e-14)
            np.testing.assert_allclose(np.asarray(package.difference(args[0], framework.tensor(moved) if target == "torch"
                                                                     else moved)).ravel(), scale * v, rtol=0, atol=1e-12)
    if target == "jax":  # from rest the derivatives stay finite (|ω| at 0 is read as exactly 0)
        gradient = framework.jacfwd(lambda x: package.integrate(q, x, 0.1))(np.zeros(module.nv))
        assert np.all(np.isfinite(np.asarray(gradient)))
    if target == "casadi":
        v = framework.SX.sym("v", module.nv)
        gradient = framework.Function("j", [v], [framework.jacobian(package.integrate(q, v, 0.1), v)])(np.zeros(module.nv))
        assert np.all(np.isfinite(np.asarray(gradient)))


def test_a_floating_module_pickles_and_builds_from_the_command_line(floating, tmp_path, capsys):
    module, _, path = floating
    copy = pickle.loads(pickle.dumps(module))
    q, v, a = next(states(module, 1))
    assert np.array_equal(copy.inverse_dynamics(q, v, a), module.inverse_dynamics(q, v, a))
    assert main(["build", str(path), "--floating-base", "-o", str(tmp_path)]) == 0
    assert "on a floating base ('base')" in capsys.readouterr().out
    assert main(["check", str(path), "--floating-base", "--states", "5"]) == 0


def test_a_urdf_with_its_own_floating_joint(tmp_path, capsys):
    """A floating joint from the root link (``world``) frees its child, as Pinocchio reads it; a
    floating joint anywhere else is a one-line error."""
    text = random_tree_urdf(0, 3, heavy_base=True).replace(
        '<link name="base">', '<link name="world"/><joint name="root" type="floating"><parent link="world"/>'
        '<child link="base"/></joint><link name="base">', 1)
    path = tmp_path / "own.urdf"
    path.write_text(text)
    module, oracle = rrpgen.build(path), PinocchioUrdf(text)
    assert module.joint_names == oracle.joint_names and module.nq == oracle.model.nq - sum(
        j.nq == 2 for j in oracle.model.joints[1:])
    for q, v, a in states(module, 2):
        assert relative_error(module.inverse_dynamics(q, v, a), oracle.tau(q, v, a)) < 1e-12
    path.write_text(text.replace('<joint name="j1" type="continuous">', '<joint name="j1" type="floating">', 1))
    capsys.readouterr()  # what the build above printed (cffi names the C it generates)
    assert_refused(capsys, path, "joint 'j1': a floating joint is read only as the one joint from the root link")


@pytest.mark.slow
def test_show_prints_the_floating_base_and_the_joints_by_name(tmp_path):
    spec = tmp_path / "hopper.yaml"
    spec.write_text(random_tree_arm(3, 3, "modified") + FLOATING_BASE)
    text = show(load_robot(spec), simplify=0)[1]  # names, not tidied equations: none tidied
    assert "floating base 'base': mass 3.5" in text and "base frame in the world" not in text
    assert "joint variables q = (base(x), base(y), base(z), base(qx), base(qy), base(qz), base(qw), j1, j2, j3)" in text
    assert "\n  1  j1 " in text  # the DH table's rows are the joints, by their own variables
    biped, latex = show(load_robot(ROOT / "examples" / "biped.urdf", floating_base=True), "latex", simplify=0)
    for rendered in (latex, render(biped, "markdown")):  # one model, both renderings
        assert "left_{hip}" in rendered and "base(x)$ & revolute" not in rendered


@pytest.mark.slow
def test_a_frame_on_the_floating_base(tmp_path):
    """``frames=`` may name a link fixed to a floating base (an IMU): its frame moves with the base."""
    text = random_tree_urdf(0, 3, heavy_base=True).replace(
        '<link name="base">', '<link name="imu"/><joint name="imu_mount" type="fixed"><parent link="base"/>'
        '<child link="imu"/><origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/></joint><link name="base">', 1)
    path = tmp_path / "imu.urdf"
    path.write_text(text)
    module = rrpgen.build(path, floating_base=True, frames=["imu", "l2"])
    oracle = PinocchioUrdf(text, floating_base=True)
    assert module.frame_names == ("imu", "l2")
    for q, v, _ in states(module, 2):
        frames_at_state_agree(module, oracle, q, v)
    with pytest.raises(SpecError, match="link 'imu' is fixed to the base"):
        rrpgen.build(path, frames=["imu"])


HOPPER = """<mujoco model="hopper"><worldbody><body name="torso" pos="0 0 1"><freejoint name="root"/>
<inertial pos="0 0 0.05" mass="4" diaginertia="0.05 0.06 0.04"/>
<body name="thigh" pos="0 0.1 -0.1"><joint name="hip" type="hinge" axis="0 1 0"/>
<inertial pos="0 0 -0.2" mass="1.5" diaginertia="0.02 0.02 0.003"/>
<body name="shin" pos="0 0 -0.4"><joint name="knee" type="hinge" axis="0 1 0"/>
<inertial pos="0 0 -0.2" mass="1" diaginertia="0.01 0.01 0.002"/></body></body></body></worldbody></mujoco>"""


@pytest.mark.slow
def test_an_mjcf_free_joint_agrees_with_mujoco(tmp_path):
    """A free joint on the one body on the world makes a floating base, in Pinocchio's conventions:
    MuJoCo's qpos has the quaternion w first and its qvel the base's linear velocity in the world,
    so with u = T v (T = diag(R, 1, ...)): M = Tᵀ M_mj T and the bias = Tᵀ (b_mj + M_mj Ṫ v)."""
    mujoco = pytest.importorskip("mujoco")
    path = tmp_path / "hopper.xml"
    path.write_text(HOPPER)
    module = rrpgen.build(path)
    assert (module.nq, module.nv, module.joint_names) == (9, 8, ("hip", "knee"))
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    for q, v, _ in states(module, 3):
        x, y, z, w = q[3:7] / np.linalg.norm(q[3:7])
        data.qpos[:] = [*q[:3], w, x, y, z, *q[7:]]
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, data.qpos[3:7])
        T = np.eye(module.nv)
        T[:3, :3] = rotation.reshape(3, 3)
        data.qvel[:] = T @ v
        mujoco.mj_forward(model, data)
        full = np.zeros((model.nv, model.nv))
        try:
            mujoco.mj_fullM(model, data, full)  # MuJoCo 4
        except TypeError:
            mujoco.mj_fullM(model, full, data.qM)  # MuJoCo 3
        turning = np.r_[T[:3, :3] @ np.cross(v[3:6], v[:3]), np.zeros(module.nv - 3)]  # Ṫ v
        assert relative_error(module.M(q), T.T @ full @ T) < 1e-12
        assert relative_error(module.C(q, v) @ v + module.g(q), T.T @ (data.qfrc_bias + full @ turning)) < 1e-12
    path.write_text(HOPPER.replace('<body name="torso" pos="0 0 1">', '<body name="stand"/><body name="torso" pos="0 0 1">'))
    with pytest.raises(SpecError, match="is a free joint, read only as the one joint of the one body on the world"):
        rrpgen.build(path)
