"""Joint friction and rotor inertia (armature): against Pinocchio's RNEA, CRBA and ABA with
``model.armature`` plus the friction formula, on both DH conventions and from URDF <dynamics>."""

from __future__ import annotations

import numpy as np
import pytest
from support import assert_refused, random_arm, with_joint_terms

import rrpgen
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf


@pytest.mark.slow
@pytest.mark.parametrize("seed, convention", [(11, "modified"), (12, "standard")])
def test_friction_and_armature_agree_with_pinocchio(seed, convention, tmp_path):
    text, viscous, coulomb, armature = with_joint_terms(random_arm(seed, 5, convention), seed)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    module = rrpgen.build(path)
    oracle = PinocchioArm(parse_spec(text))
    oracle.model.armature = armature
    oracle.data = oracle.model.createData()
    rng = np.random.default_rng(seed)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 5), rng.normal(size=5), rng.normal(size=5)
        friction = viscous * qd + coulomb * np.sign(qd)
        tau = oracle.tau(q, qd, qdd) + friction  # Pinocchio's RNEA includes armature * qdd
        np.testing.assert_allclose(module.M(q), oracle.M(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(module.inverse_dynamics(q, qd, qdd), tau, rtol=0, atol=1e-11)
        np.testing.assert_allclose(module.forward_dynamics(q, qd, tau), oracle.qdd(q, qd, tau - friction), rtol=0, atol=1e-9)
        np.testing.assert_allclose(module.C(q, qd) @ qd, oracle.Cqd(q, qd), rtol=0, atol=1e-12)  # C stays rigid
        kinetic = oracle.kinetic(q, qd)  # with model.armature set, Pinocchio counts the rotors too
        assert abs(module.kinetic_energy(q, qd) - kinetic) <= 1e-12 * max(1, kinetic)
        assert abs(kinetic - 0.5 * qd @ module.M(q) @ qd) <= 1e-12 * max(1, kinetic)


@pytest.mark.slow
def test_urdf_dynamics_are_the_joint_friction(tmp_path):
    text = ('<robot name="r"><link name="a"/>'
            '<link name="b"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<link name="c"><inertial><origin xyz="0 0.1 0"/><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><dynamics damping="0.4" friction="0.2"/></joint>'
            '<joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/><dynamics damping="1.5"/></joint></robot>')
    path = tmp_path / "r.urdf"
    path.write_text(text)
    module, oracle = rrpgen.build(path), PinocchioUrdf(text)
    assert list(oracle.model.damping) == [0.4, 1.5] and list(oracle.model.friction) == [0.2, 0.0]
    q, qd, qdd = np.array([0.3, 0.1]), np.array([-0.7, 0.4]), np.array([1.0, -2.0])
    np.testing.assert_allclose(module.inverse_dynamics(q, qd, qdd), oracle.tau(q, qd, qdd), rtol=0, atol=1e-12)
    np.testing.assert_allclose(module.inverse_dynamics(q, qd, qdd) - module.inverse_dynamics(q, qd * 0, qdd)
                               - module.C(q, qd) @ qd, [0.4 * -0.7 - 0.2, 1.5 * 0.4], rtol=0, atol=1e-12)


HEAD = "name: arm\nconvention: standard\nlinks:\n  - {joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1}, "
BAD = {
    "negative viscous": (HEAD + "friction: {viscous: -1}}\n", "links[0].friction.viscous: expected a value >= 0, got -1"),
    "unknown friction key": (HEAD + "friction: {static: 1}}\n", "links[0].friction.static: unknown key"),
    "both armature and motor": (HEAD + "armature: 1, motor: {inertia: 1, gear_ratio: 2}}\n",
                                "links[0].motor: give either armature or motor, not both"),
    "motor without ratio": (HEAD + "motor: {inertia: 1}}\n", "links[0].motor.gear_ratio: required key is missing"),
    "negative armature": (HEAD + "armature: -0.1}\n", "links[0].armature: expected a value >= 0"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_joint_terms(case, tmp_path, capsys):
    text, expected = BAD[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert_refused(capsys, path, expected)


def test_negative_urdf_damping_is_refused(tmp_path, capsys):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="r"><link name="a"/><link name="b"/>\n<joint name="j" type="revolute">'
                    '<parent link="a"/><child link="b"/>\n<dynamics damping="-1"/></joint></robot>')
    assert_refused(capsys, path, "line 3: joint 'j' <dynamics> damping=: expected a coefficient >= 0, got -1")


def test_check_and_show_report_them(tmp_path, capsys):
    from rrpgen.cli import main

    text, *_ = with_joint_terms(random_arm(5, 3, "modified"), 5)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    assert main(["check", str(path), "--states", "5"]) == 0
    assert "tau - (M qdd + C qd + g) = Ia qdd + Fv qd + Fc sign(qd)" in capsys.readouterr().out
    assert main(["show", str(path), "--tau"]) == 0
    out = capsys.readouterr().out
    assert "Joint friction and armature" in out and "sign(j1_dot)" in out
