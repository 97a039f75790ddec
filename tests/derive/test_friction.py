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


ASYMMETRIC = {0: ("[0.4, -0.25]", 0.4, -0.25), 1: ("[0.3, -0.3]", 0.3, -0.3), 2: ("[0, -0.2]", 0, -0.2),
              3: ("0.15", 0.15, -0.15)}  # per joint: the spec's coulomb, Fc+ and Fc-
RATIOS = {1: -62.6, 3: 107.8}  # a motor with a negative gear ratio, and one with a positive


def asymmetric_arm(seed: int) -> tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A random 4-joint arm with the Coulomb forces of ``ASYMMETRIC`` and the motors of ``RATIOS``; its
    YAML, Fv, Fc+, Fc- and armature per joint."""
    rows = random_arm(seed, 4, "modified").split("  - name: ")
    viscous, plus, minus, armature = np.full(4, 0.5), np.zeros(4), np.zeros(4), np.zeros(4)
    for k, (coulomb, plus[k], minus[k]) in ASYMMETRIC.items():
        rows[k + 1] += f"    friction: {{viscous: 0.5, coulomb: {coulomb}}}\n"
        if k in RATIOS:
            rows[k + 1] += f"    motor: {{inertia: 2.0e-4, gear_ratio: {RATIOS[k]}}}\n"
            armature[k] = RATIOS[k] ** 2 * 2.0e-4
    return "  - name: ".join(rows), viscous, plus, minus, armature


@pytest.mark.slow
def test_asymmetric_coulomb_friction_and_negative_gear_ratios(tmp_path):
    """Fc+ when qd > 0, Fc- when qd < 0, nothing at rest; the armature is G² Jm whatever the sign of G;
    against Pinocchio (RNEA with model.armature) plus that friction; Y π = τ with the regressor's Fc and
    Fco columns; the derivatives take sign(qd) as constant (central differences away from qd = 0)."""
    text, viscous, plus, minus, armature = asymmetric_arm(14)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    module = rrpgen.build(path, regressor=True, derivatives=True)
    oracle = PinocchioArm(parse_spec(text))
    oracle.model.armature = armature
    oracle.data = oracle.model.createData()
    names = module.inertial_parameter_names[40:]
    assert names == ("Fv_j1", "Fc_j1", "Fco_j1", "Fv_j2", "Fc_j2", "Ia_j2", "Fv_j3", "Fc_j3", "Fco_j3",
                     "Fv_j4", "Fc_j4", "Ia_j4")  # the symmetric pair of j2 and the scalar of j4 have no offset
    values = dict(zip(names, module.inertial_parameters[40:]))
    assert (values["Fc_j1"], values["Fco_j1"], values["Fc_j2"], values["Fc_j3"], values["Fco_j3"]) == \
        pytest.approx((0.325, 0.075, 0.3, 0.1, -0.1), abs=1e-15)
    assert values["Ia_j2"] == pytest.approx(62.6**2 * 2e-4, rel=1e-15)
    rng = np.random.default_rng(14)
    for _ in range(6):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, 4), rng.uniform(0.2, 2, 4) * rng.choice([-1, 1], 4), rng.normal(size=4)
        friction = viscous * qd + np.where(qd > 0, plus, minus)
        tau = oracle.tau(q, qd, qdd) + friction
        np.testing.assert_allclose(module.M(q), oracle.M(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(module.inverse_dynamics(q, qd, qdd), tau, rtol=0, atol=1e-11)
        np.testing.assert_allclose(module.forward_dynamics(q, qd, tau), qdd, rtol=0, atol=1e-9)
        np.testing.assert_allclose(module.regressor(q, qd, qdd) @ module.inertial_parameters, tau, rtol=0, atol=1e-11)
        at_rest = module.inverse_dynamics(q, 0 * qd, qdd)
        np.testing.assert_allclose(at_rest, oracle.tau(q, 0 * qd, qdd), rtol=0, atol=1e-11)
        _, dtau_dqd = module.inverse_dynamics_derivatives(q, qd, qdd)
        step = 1e-6
        columns = [(module.inverse_dynamics(q, qd + step * e, qdd) - module.inverse_dynamics(q, qd - step * e, qdd)) / (2 * step)
                   for e in np.eye(4)]
        np.testing.assert_allclose(dtau_dqd, np.array(columns).T, rtol=0, atol=1e-6)


def kernels_of(text: str) -> dict:
    from rrpgen.compiler import derive_kernels

    return {k.name: (k.temps, k.results, k.ops) for k in derive_kernels(parse_spec(text)).kernels}


def test_a_symmetric_pair_is_the_scalar_form():
    """[Fc, -Fc] (numbers, or parameters) gives exactly the kernels of Fc: Fc sign(qd), no offset; an
    asymmetric pair costs two operations more per joint in τ: (Fc + Fco sign(qd)) sign(qd)."""
    head = "name: fc\nconvention: modified\nparameters: {F: 0.3, G: -0.3}\nlinks:\n"
    row = ("  - {{joint: revolute, a: 0.2, mass: 1, com: [0.1, 0, 0], inertia: {{xx: 0.1, yy: 0.1, zz: 0.1}}, "
           "friction: {{coulomb: {}}}}}\n")

    def arm(first: str, second: str) -> str:
        return head + row.format(first) + row.format(second)

    scalar = kernels_of(arm("0.3", "F"))
    assert kernels_of(arm("[0.3, -0.3]", "[F, -F]")) == scalar
    assert kernels_of(arm("[0.3, -0.3]", "[F, G]")) == scalar  # G = -F once the parameters are in
    asymmetric = kernels_of(arm("[0.5, -0.1]", "[F, -0.2]"))
    assert asymmetric["inverse_dynamics"][2] == scalar["inverse_dynamics"][2] + 4
    assert asymmetric["M"] == scalar["M"] and asymmetric["g"] == scalar["g"]


def test_the_sign_of_a_gear_ratio_does_not_matter():
    row = ("name: g\nconvention: modified\nlinks:\n  - {{joint: revolute, mass: 1, inertia: {{xx: 1, yy: 1, zz: 1}}, "
           "motor: {{inertia: 3.3e-5, gear_ratio: {}}}}}\n")
    forward, backward = (parse_spec(row.format(ratio)).links[0].armature for ratio in ("76.686", "-76.686"))
    assert forward == backward and float(forward) == pytest.approx(76.686**2 * 3.3e-5, rel=1e-15)


BAD_COULOMB = {
    "three forces": ("friction: {coulomb: [0.1, -0.1, 0]}}\n",
                     "links[0].friction.coulomb: expected Fc or a list [Fc+, Fc-] of the forces for qd > 0 and qd < 0, "
                     "got a list of 3"),
    "a word": ("friction: {coulomb: [0.1, zero]}}\n", "links[0].friction.coulomb[1]: invalid expression 'zero'"),
    "a mapping": ("friction: {coulomb: [{up: 1}, -1]}}\n",
                  "links[0].friction.coulomb[0]: expected a number or an expression, got a mapping"),
    "negative Fc+": ("friction: {coulomb: [-0.1, -0.2]}}\n", "links[0].friction.coulomb[0]: expected a value >= 0, got -0.1"),
    "positive Fc-": ("friction: {coulomb: [0.1, 0.2]}}\n", "links[0].friction.coulomb[1]: expected a value <= 0, got 0.2"),
    "negative Fc": ("friction: {coulomb: -0.1}}\n", "links[0].friction.coulomb: expected a value >= 0, got -0.1"),
    "negative rotor inertia": ("motor: {inertia: -1, gear_ratio: -2}}\n",
                               "links[0].motor.inertia: expected a value >= 0, got -1"),
    "a word for a ratio": ("motor: {inertia: 1, gear_ratio: high}}\n", "links[0].motor.gear_ratio: invalid expression 'high'"),
}


@pytest.mark.parametrize("case", sorted(BAD_COULOMB))
def test_bad_coulomb_forces_and_motors(case, tmp_path, capsys):
    tail, expected = BAD_COULOMB[case]
    path = tmp_path / "bad.yaml"
    path.write_text(HEAD + tail)
    assert_refused(capsys, path, expected)


@pytest.mark.slow
def test_check_and_show_report_asymmetric_friction(tmp_path, capsys):
    from rrpgen.cli import main

    text, *_ = asymmetric_arm(6)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    assert main(["check", str(path), "--states", "5"]) == 0
    assert "tau - (M qdd + C qd + g) = Ia qdd + Fv qd + Fc sign(qd) + Fco sign(qd)^2" in capsys.readouterr().out
    assert main(["show", str(path), "--simplify", "0"]) == 0
    out = capsys.readouterr().out
    assert "Fv qd + Fc+ if qd > 0, Fc- if qd < 0)" in out and "Coulomb [F_c+, F_c-]" in out
    assert "[0.4, -0.25]" in out and "[0.3, -0.3]" in out and "[0.15, -0.15]" in out
    assert main(["show", str(path), "--format", "markdown", "--simplify", "0"]) == 0
    assert "$[F_c^+, F_c^-]$" in capsys.readouterr().out
