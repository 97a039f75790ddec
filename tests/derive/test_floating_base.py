"""Floating bases: random trees whose root link flies free, read from URDF and compared with
Pinocchio's own reading of the same file on a ``JointModelFreeFlyer`` (CRBA, RNEA, ABA, its
``computeCoriolisMatrix``, energies, frame placements, LOCAL_WORLD_ALIGNED Jacobians and
classical accelerations, ``integrate`` and ``difference``); the properties that hold by
construction (M symmetric positive definite and independent of the base's pose, Ṁ − 2C skew along
the motion, C v the bias); the quaternion normalised; one-line refusals of what is not supported."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import relative_error

import rrpgen
from rrpgen.errors import SpecError
from rrpgen.frontends.robot import load_robot
from rrpgen.testing import random_tree_urdf
from rrpgen.testing.pinocchio import PinocchioUrdf

SEEDS = (0, 1)


@pytest.fixture(scope="module", params=SEEDS, ids=[f"floating{s}" for s in SEEDS])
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


def test_frames_agree_with_pinocchio(floating):
    module, oracle, _ = floating
    model, data = oracle.model, oracle.model.createData()
    for q, v, _ in states(module, 3):
        x = oracle.configuration(q)
        pin.forwardKinematics(model, data, x, v, np.zeros(module.nv))
        pin.updateFramePlacements(model, data)
        T, J, a = module.forward_kinematics(q), module.jacobian(q), module.jacobian_dot_qd(q, v)
        for k, name in enumerate(module.frame_names):
            frame = model.getFrameId(name, pin.FrameType.BODY)
            np.testing.assert_allclose(T[k], data.oMf[frame].homogeneous, rtol=0, atol=1e-12)
            np.testing.assert_allclose(J[k], pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL_WORLD_ALIGNED),
                                       rtol=0, atol=1e-12)
            pin.forwardKinematics(model, data, x, v, np.zeros(module.nv))
            classical = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).vector
            np.testing.assert_allclose(a[k], classical, rtol=0, atol=1e-11)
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
    ({"regressor": True}, "a floating base does not support the regressor yet"),
    ({"derivatives": True}, "a floating base does not support derivatives yet"),
    ({"method": "lagrange"}, "a floating base does not support method lagrange yet"),
    ({"base": "l0"}, "a floating base is the root link 'base', not 'l0'"),
])
def test_what_is_not_supported_is_refused_in_one_line(choice, message, tmp_path):
    path = tmp_path / "tree.urdf"
    path.write_text(random_tree_urdf(0, 3, heavy_base=True))
    with pytest.raises(SpecError, match=message) as error:
        rrpgen.build(path, floating_base=True, **choice)
    assert "\n" not in str(error.value)


def test_the_choice_is_part_of_the_model(tmp_path):
    path = tmp_path / "tree.urdf"
    path.write_text(random_tree_urdf(0, 3, heavy_base=True))
    fixed, free = load_robot(path), load_robot(path, floating_base=True)
    assert fixed.key != free.key and free.chain.floating.name == "base" and fixed.chain.floating is None
    assert free.n == fixed.n + 6 and free.joint_names == fixed.joint_names
    spec = tmp_path / "robot.yaml"
    spec.write_text("urdf: tree.urdf\nfloating_base: true\n")
    assert load_robot(spec).key == free.key
