"""The URDF front end: against Pinocchio's own URDF parser, the seed arm as URDF, exactness, bad XML."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from support import ROOT, assert_close, assert_refused

import rrpgen
from rrpgen.cli import main
from rrpgen.compiler import generate
from rrpgen.frontends.robot import load_robot
from rrpgen.frontends.spec import SpecError
from rrpgen.frontends.urdf import parse_urdf
from rrpgen.testing.pinocchio import PinocchioUrdf

EXAMPLES = ROOT / "examples"
QUARTER = [f"{k * math.pi / 2!r}" for k in (-2, -1, 1, 2)]  # the doubles nearest to k pi/2


def _f(x: float) -> str:
    return repr(float(x))


def _inertial(rng: np.random.Generator, mass: float | None = None) -> str:
    """An <inertial> with random principal moments (obeying the triangle inequality), rotated."""
    a, b = rng.uniform(0.01, 0.3, 2)
    c = rng.uniform(abs(a - b), a + b)
    xyz = " ".join(_f(v) for v in rng.uniform(-0.2, 0.2, 3))
    rpy = " ".join(_f(v) for v in rng.uniform(-np.pi, np.pi, 3))
    mass = rng.uniform(0.2, 3) if mass is None else mass
    return (f'<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{_f(mass)}"/>'
            f'<inertia ixx="{_f(a)}" iyy="{_f(b)}" izz="{_f(c)}" ixy="0" ixz="0" iyz="0"/></inertial>')


def _origin(rng: np.random.Generator) -> str:
    xyz = " ".join(_f(v) for v in rng.uniform(-0.4, 0.4, 3))
    rpy = " ".join(rng.choice(["0", *QUARTER]) if rng.random() < 0.5 else _f(rng.uniform(-np.pi, np.pi))
                   for _ in range(3))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _axis(rng: np.random.Generator) -> str:
    if rng.random() < 0.5:
        axis = np.zeros(3)
        axis[rng.integers(3)] = rng.choice([-1, 1])
    else:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
    return f'<axis xyz="{" ".join(_f(v) if v not in (0, 1, -1) else str(int(v)) for v in axis)}"/>'


def random_urdf(seed: int) -> tuple[str, dict[str, float], list[str]]:
    """A random serial chain with fixed joints in the middle and at the tip, massless links and a
    side branch holding a movable joint (to be locked): (URDF text, lock values, chain joints)."""
    rng = np.random.default_rng(seed)
    parts, chain, lock = ['<robot name="random arm">', '<link name="base"/>'], [], {}
    parent, count = "base", int(rng.integers(3, 6))
    for i in range(count):
        kind = rng.choice(["revolute", "continuous", "prismatic"], p=[0.45, 0.25, 0.3])
        name = f"j{i + 1}"
        limit = '<limit lower="-3" upper="3" effort="10" velocity="1"/>' if kind != "continuous" else ""
        parts.append(f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="l{i + 1}"/>'
                     f'{_origin(rng)}{_axis(rng)}{limit}</joint>')
        massless = i == 0 and rng.random() < 0.3
        parts.append(f'<link name="l{i + 1}">{"" if massless else _inertial(rng)}</link>')
        chain.append(name)
        parent = f"l{i + 1}"
        if rng.random() < 0.4:  # a fixed joint in the middle, to a link with or without mass
            body = _inertial(rng) if rng.random() < 0.6 else ""
            parts.append(f'<joint name="f{i + 1}" type="fixed"><parent link="{parent}"/><child link="m{i + 1}"/>'
                         f'{_origin(rng)}</joint><link name="m{i + 1}">{body}</link>')
            parent = f"m{i + 1}"
        if rng.random() < 0.3:  # a side branch: a movable joint off the chain, locked
            side = f"s{i + 1}"
            kind = rng.choice(["revolute", "prismatic"])
            parts.append(f'<joint name="{side}" type="{kind}"><parent link="{parent}"/><child link="b{i + 1}"/>'
                         f'{_origin(rng)}{_axis(rng)}<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
                         f'<link name="b{i + 1}">{_inertial(rng)}</link>')
            lock[side] = float(rng.uniform(-0.8, 0.8))
    parts.append(f'<joint name="tool" type="fixed"><parent link="{parent}"/><child link="tool"/>{_origin(rng)}</joint>'
                 f'<link name="tool">{_inertial(rng, mass=0.3)}</link>')
    parts.append("</robot>")
    return "\n".join(parts), lock, chain


def states(n: int, count: int = 6, seed: int = 1):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (count, n)), rng.uniform(-2, 2, (count, n)), rng.uniform(-3, 3, (count, n)))


def agree_with_pinocchio(module, oracle):
    assert tuple(module.joint_names) == oracle.joint_names
    q, qd, qdd = states(module.n)
    for k in range(len(q)):
        assert_close(module.M(q[k]), oracle.M(q[k]))
        assert_close(module.C(q[k], qd[k]) @ qd[k], oracle.Cqd(q[k], qd[k]))
        assert_close(module.g(q[k]), oracle.g(q[k]))
        tau = oracle.tau(q[k], qd[k], qdd[k])
        assert_close(module.inverse_dynamics(q[k], qd[k], qdd[k]), tau)
        assert_close(module.forward_dynamics(q[k], qd[k], tau), qdd[k])
        assert_close(module.kinetic_energy(q[k], qd[k]), oracle.kinetic(q[k], qd[k]))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(6))
def test_random_urdf_chains_agree_with_pinocchios_parser(seed, tmp_path):
    text, lock, chain = random_urdf(seed)
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    module = rrpgen.build(path, lock=lock)
    assert module.joint_names == tuple(chain)
    agree_with_pinocchio(module, PinocchioUrdf(text, lock))


@pytest.mark.slow
def test_the_seed_arm_as_urdf_is_the_yaml_arm_and_as_lean():
    urdf, yaml = rrpgen.build(EXAMPLES / "rrp.urdf"), rrpgen.build(EXAMPLES / "rrp.yaml")
    q, qd, qdd = states(3, 20)
    for name, args in (("M", (q,)), ("C", (q, qd)), ("g", (q,)), ("inverse_dynamics", (q, qd, qdd))):
        assert_close(getattr(urdf, name)(*args), getattr(yaml, name)(*args), 1e-14)
    lean = {k.name: k.ops for k in generate(load_robot(EXAMPLES / "rrp.yaml"))[0].kernels}
    for kernel in generate(load_robot(EXAMPLES / "rrp.urdf"))[0].kernels:
        assert kernel.ops <= lean[kernel.name], kernel.name
    agree_with_pinocchio(urdf, PinocchioUrdf((EXAMPLES / "rrp.urdf").read_text()))


@pytest.mark.slow
def test_ur5_agrees_with_pinocchio():
    agree_with_pinocchio(rrpgen.build(EXAMPLES / "ur5.urdf"), PinocchioUrdf((EXAMPLES / "ur5.urdf").read_text()))


@pytest.mark.slow
def test_panda_with_its_fingers_locked_agrees_with_pinocchio():
    module = rrpgen.build(EXAMPLES / "panda.urdf", tip="panda_hand", lock={"panda_finger_joint1": 0.03})
    oracle = PinocchioUrdf((EXAMPLES / "panda.urdf").read_text(),
                           {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.03})  # the mimic follows
    agree_with_pinocchio(module, oracle)


def test_quarter_turns_and_coordinate_axes_are_exact():
    text = ('<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/>'
            '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            f'<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
            f'<origin xyz="0 0 0.5" rpy="{math.pi / 2!r} {-math.pi!r} 0"/><axis xyz="0 -1 0"/></joint></robot>')
    joint = parse_urdf(text).chain.joints[0]
    assert joint.rotation == sympy.ImmutableMatrix([[-1, 0, 0], [0, 0, -1], [0, -1, 0]])
    assert joint.axis == sympy.ImmutableMatrix([0, -1, 0]) and joint.translation[2] == sympy.Float(0.5)
    rounded = parse_urdf(text.replace(f"{math.pi / 2!r}", "1.5708")).chain.joints[0]
    assert rounded.rotation[1, 1] != 0 and abs(float(rounded.rotation[1, 1]) - math.cos(1.5708)) < 1e-16


def test_fixed_bodies_merge_exactly():
    """Two point-like bodies joined by a fixed joint are one body with the combined inertia."""
    body = '<inertial><mass value="2"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
    text = (f'<robot name="r"><link name="a"/><link name="b">{body}</link><link name="c">{body}</link>'
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>'
            '<joint name="f" type="fixed"><parent link="b"/><child link="c"/><origin xyz="2 0 0"/></joint></robot>')
    joint = parse_urdf(text).chain.joints[0]
    assert joint.mass == 4 and list(joint.com) == [1, 0, 0]
    assert joint.inertia == sympy.ImmutableMatrix([[0, 0, 0], [0, 4, 0], [0, 0, 4]])


@pytest.mark.slow
def test_cli_builds_a_urdf_and_says_what_it_locked(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["build", str(EXAMPLES / "panda.urdf"), "--tip", "panda_hand", "--name", "hand_arm",
                 "--lock", "panda_finger_joint1=0.02", "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "locked joints (2): panda_finger_joint1 = 0.02, panda_finger_joint2 = 0.02 (mimic)" in printed
    assert (out / "hand_arm" / "hand_arm.c").is_file()


def test_a_yaml_spec_records_the_urdf_choices(tmp_path):
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "panda.urdf").write_text((EXAMPLES / "panda.urdf").read_text())
    spec = tmp_path / "hand.yaml"
    spec.write_text("urdf: robots/panda.urdf\nname: hand_arm\ntip: panda_hand\nlock: {panda_finger_joint1: 0.03}\n"
                    "gravity: [0, 0, -9.81]\n")
    robot = load_robot(spec)
    assert robot.name == "hand_arm" and robot.n == 7
    assert robot.key == load_robot(tmp_path / "robots" / "panda.urdf", tip="panda_hand", name="hand_arm",
                                   lock={"panda_finger_joint1": 0.03}).key


def _urdf(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="r">\n{body}\n</robot>\n'


LINKS = '<link name="a"/>\n<link name="b"/>\n'
JOINT = '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>\n'
BAD = {
    "malformed": (_urdf("<link name='a'>"), "line 4: malformed XML: mismatched tag"),
    "not a robot": ("<model/>", "expected a <robot> root element, got <model>"),
    "entity expansion": ('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;">]>\n<robot name="&b;"/>',
                         "line 2: a DOCTYPE (DTD, entities) is not accepted"),
    "external entity": ('<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="&x;"/>', "a DOCTYPE"),
    "inertial without mass": (_urdf('<link name="a"/>\n<link name="b"><inertial>\n<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>\n' + JOINT),
                              "line 4: link 'b' <inertial>: missing <mass>"),
    "inertial without inertia": (_urdf('<link name="a"/>\n<link name="b"><inertial><mass value="1"/></inertial></link>\n' + JOINT),
                                 "line 4: link 'b' <inertial>: missing <inertia>"),
    "bad number": (_urdf(LINKS + JOINT.replace("</joint>", '<origin xyz="0 0 abc"/></joint>')),
                   "line 5: joint 'j' <origin> xyz=: expected 3 finite numbers, got '0 0 abc'"),
    "nan": (_urdf(LINKS + JOINT.replace("</joint>", '<axis xyz="0 0 nan"/></joint>')), "joint 'j' <axis> xyz=: expected 3 finite"),
    "negative mass": (_urdf('<link name="a"/>\n<link name="b"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>\n' + JOINT),
                      "link 'b' <inertial> <mass> value=: expected a mass >= 0, got -1"),
    "indefinite inertia": (_urdf('<link name="a"/>\n<link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="3" ixz="0" iyz="0"/></inertial></link>\n' + JOINT),
                           "expected a positive semi-definite inertia tensor"),
    "missing parent link": (_urdf('<link name="b"/>\n' + JOINT), "line 4: joint 'j': link 'a' is not defined"),
    "missing child element": (_urdf(LINKS + '<joint name="j" type="revolute"><parent link="a"/></joint>'),
                              "line 5: joint 'j': missing <child link=...>"),
    "cycle": (_urdf(LINKS + JOINT + '<joint name="k" type="revolute"><parent link="b"/><child link="a"/></joint>'),
              "line 5: the joints j, k form a cycle through the links a, b; a URDF is a tree"),
    "cycle off the root": (_urdf('<link name="r"/><link name="a"/><link name="b"/><link name="c"/>\n'
                                 '<joint name="j0" type="revolute"><parent link="r"/><child link="c"/></joint>\n' + JOINT +
                                 '<joint name="k" type="revolute"><parent link="b"/><child link="a"/></joint>'),
                           "line 5: the joints j, k form a cycle through the links a, b"),
    "mimic of no joint": (_urdf(LINKS + JOINT.replace("</joint>", '<mimic joint="ghost"/></joint>')),
                          "line 5: joint 'j' mimics 'ghost', which is not a joint of this URDF"),
    "two parents": (_urdf('<link name="a"/><link name="b"/><link name="c"/>\n' + JOINT +
                          '<joint name="k" type="fixed"><parent link="c"/><child link="b"/></joint>'),
                    "joint 'k': link 'b' already has a parent joint ('j')"),
    "floating": (_urdf(LINKS + '<link name="c"/>\n' + JOINT + JOINT.replace('"j" type="revolute"', '"k" type="floating"')
                       .replace('"a"', '"b"', 1).replace('link="b"/></joint>', 'link="c"/></joint>')),
                 "line 7: joint 'k': a floating joint is read only as the one joint from the root link 'a'"),
    "planar": (_urdf(LINKS + JOINT.replace("revolute", "planar")), "a planar joint is not supported"),
    "unknown type": (_urdf(LINKS + JOINT.replace("revolute", "hinge")), "joint 'j': unknown type 'hinge'"),
    "odd joint name": (_urdf(LINKS + JOINT.replace('name="j"', 'name="j*/ x"')), "line 5: joint name 'j*/ x' on the chain: expected a letter or digit"),
    "zero axis": (_urdf(LINKS + JOINT.replace("</joint>", '<axis xyz="0 0 0"/></joint>')), "<axis> xyz=: expected a nonzero vector"),
    "duplicate link": (_urdf('<link name="a"/>\n<link name="a"/>'), "line 4: link 'a' is defined twice (first at line 3)"),
    "no movable joint": (_urdf(LINKS + JOINT.replace("revolute", "fixed")), "no movable joint below the base link 'a'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_is_one_line_and_writes_nothing(case, tmp_path, capsys):
    text, expected = BAD[case]
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    assert_refused(capsys, path, expected)


CHOICES = {
    "unknown tip": ({"tip": "gripper"}, "tip link 'gripper' is not in the URDF"),
    "unknown base": ({"base": "table"}, "base link 'table' is not in the URDF"),
    "tip not below base": ({"base": "panda_link5", "tip": "panda_link3"}, "the tip link 'panda_link3' is not below the base link 'panda_link5'"),
    "lock unknown": ({"tip": "panda_hand", "lock": {"finger": 0.0}}, "cannot lock joint 'finger': no such joint"),
    "only locked joints": ({"tip": "panda_link1", "lock": {"panda_joint1": 0.0}}, "no movable joint between base 'world' and tip 'panda_link1'"),
    "lock fixed": ({"tip": "panda_hand", "lock": {"panda_joint8": 0.0}}, "cannot lock joint 'panda_joint8': it is fixed already"),
    "mimic off the chain": ({"tip": "panda_leftfinger"}, "line 229: joint 'panda_finger_joint2' mimics 'panda_finger_joint1', "
                            "which the model moves, but is not in the model itself: add its branch (build the tree"),
}


@pytest.mark.parametrize("case", sorted(CHOICES))
def test_bad_chain_choices(case):
    choices, expected = CHOICES[case]
    with pytest.raises(SpecError) as error:
        load_robot(EXAMPLES / "panda.urdf", **choices)
    assert expected in str(error.value) and "\n" not in str(error.value)


def test_a_chain_joint_may_be_locked_and_a_base_chosen():
    robot = load_robot(EXAMPLES / "panda.urdf", base="panda_link1", tip="panda_hand", lock={"panda_joint7": 0.5})
    assert robot.joint_names == tuple(f"panda_joint{k}" for k in range(2, 7))
    assert "panda_joint7 = 0.5" in robot.notes[0]


def test_a_urdf_that_is_too_large_is_refused():
    with pytest.raises(SpecError, match="at most"):
        parse_urdf(b" " * (17 * 2**20) + b"<robot/>")


@pytest.mark.slow
def test_show_and_check_work_on_a_urdf(capsys):
    assert main(["show", str(EXAMPLES / "rrp.urdf")]) == 0
    text = capsys.readouterr().out
    assert "Joint placements and axes" in text and "[0, -0.15, 0]" in text and "[[1, 0, 0], [0, 0, -1], [0, 1, 0]]" in text
    assert main(["show", str(EXAMPLES / "panda.urdf"), "--tip", "panda_link3", "--format", "markdown"]) == 0
    captured = capsys.readouterr()
    assert "locked" not in captured.err and "panda: 3 joints" in captured.out  # the joints beyond the tip left out
    assert main(["check", str(EXAMPLES / "rrp.urdf"), "--states", "5"]) == 0
    assert "11 passed, 0 failed" in capsys.readouterr().out  # with the symbolic comparison


@pytest.mark.slow
def test_joint_names_that_look_like_temporaries_are_safe():
    """Joints called x0, x1 (the C temporaries' names) build and agree with the same arm as j1, j2."""
    text, lock, chain = random_urdf(3)
    renamed = text
    for k, name in enumerate(chain):
        renamed = renamed.replace(f'joint name="{name}"', f'joint name="x{k}"')
    plain = parse_urdf(text, lock=lock).chain
    odd = parse_urdf(renamed, lock=lock).chain
    assert odd.joint_names == tuple(f"x{k}" for k in range(len(chain)))
    q, qd, _ = states(len(chain))
    a, b = rrpgen.build(load_robot_from_chain(plain)), rrpgen.build(load_robot_from_chain(odd))
    assert_close(a.M(q), b.M(q), 1e-15)
    assert_close(a.C(q, qd), b.C(q, qd), 1e-15)


def load_robot_from_chain(chain):
    from rrpgen.frontends.robot import Robot

    return Robot(chain)


def _arm(joints: str, links: str = "") -> str:
    """A URDF of a base, one revolute joint to link b with a unit mass, and ``joints``/``links`` added."""
    body = ('<link name="base"/>\n<link name="b"><inertial><mass value="1"/>'
            '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>\n' + links +
            '<joint name="q1" type="revolute"><parent link="base"/><child link="b"/><axis xyz="0 0 1"/></joint>\n' + joints)
    return _urdf(body)


def test_the_axis_of_a_fixed_joint_is_ignored(tmp_path):
    """xacro writes <axis xyz="0 0 0"/> on fixed joints; URDF ignores the axis of a fixed joint."""
    text = _arm('<joint name="f" type="fixed"><parent link="b"/><child link="tool"/><axis xyz="0 0 0"/>'
                '<origin xyz="0 0 0.2"/></joint>\n', '<link name="tool"/>\n')
    chain = parse_urdf(text, "arm.urdf").chain
    assert chain.n == 1 and [float(x) for x in chain.tool[1]] == [0, 0, 0.2]


def test_round_off_in_inertias_and_axes_reads_as_zero():
    """Entries of 1e-18 to 1e-35 (iCub) are round-off; an axis 0 -1 6.12e-17 is exactly -e_y."""
    text = _arm("").replace('ixy="0" ixz="0" iyz="0"', 'ixy="1e-18" ixz="-3e-35" iyz="2e-20"').replace(
        'xyz="0 0 1"', 'xyz="0 -1 6.123233995736766e-17"')
    joint = parse_urdf(text, "arm.urdf").chain.joints[0]
    assert list(joint.axis) == [0, -1, 0]
    assert joint.inertia[0, 1] == 0 and joint.inertia[0, 2] == 0 and joint.inertia[1, 2] == 0
    tiny = _arm("").replace('ixx="0.1" iyy="0.1" izz="0.1" ixy="0"', 'ixx="1e-18" iyy="0" izz="0" ixy="-5e-17"')
    assert parse_urdf(tiny, "arm.urdf").chain.joints[0].inertia == sympy.zeros(3, 3)


def test_only_moving_bodies_are_validated():
    """A link fixed to the base with data no rigid body has (a 1e-6 kg antenna with an indefinite
    tensor) is left out with one warning; the same link on the moving body is refused."""
    antenna = ('<link name="antenna"><inertial><mass value="1e-6"/><inertia ixx="1e-9" iyy="1e-9" izz="1e-9" '
               'ixy="5e-9" ixz="0" iyz="0"/></inertial></link>\n')
    fixed_to_base = _arm('<joint name="fa" type="fixed"><parent link="base"/><child link="antenna"/></joint>\n', antenna)
    read = parse_urdf(fixed_to_base, "arm.urdf")
    assert read.chain.n == 1 and len(read.warnings) == 1
    assert "link 'antenna'" in read.warnings[0] and "left out: the link is fixed to the base" in read.warnings[0]
    on_the_arm = _arm('<joint name="fa" type="fixed"><parent link="b"/><child link="antenna"/></joint>\n', antenna)
    with pytest.raises(SpecError, match="link 'antenna' <inertial> <inertia>: expected a positive semi-definite"):
        parse_urdf(on_the_arm, "arm.urdf")


def test_triangle_warnings_only_for_moving_bodies_and_once_a_body():
    odd = '<inertia ixx="1" iyy="1" izz="3" ixy="0" ixz="0" iyz="0"/>'
    links = "".join(f'<link name="{k}"><inertial><mass value="1"/>{odd}</inertial></link>\n' for k in ("s", "t", "u"))
    joints = ('<joint name="fs" type="fixed"><parent link="base"/><child link="s"/></joint>\n'
              '<joint name="ft" type="fixed"><parent link="b"/><child link="t"/></joint>\n'
              '<joint name="fu" type="fixed"><parent link="t"/><child link="u"/></joint>\n')
    warnings = parse_urdf(_arm(joints, links), "arm.urdf").warnings
    assert len(warnings) == 1 and "link 't'" in warnings[0] and "(and 1 more link of the same body)" in warnings[0]


def test_the_default_tip_is_the_end_link_of_the_chain():
    """Past the last movable joint, the fixed links down to the flange, while they do not branch."""
    flange = _arm('<joint name="f1" type="fixed"><parent link="b"/><child link="flange"/><origin xyz="0 0 0.1"/></joint>\n'
                  '<joint name="f2" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0 0 0.05"/></joint>\n',
                  '<link name="flange"/>\n<link name="tool0"/>\n')
    assert [float(x) for x in parse_urdf(flange, "arm.urdf").chain.tool[1]] == [0, 0, pytest.approx(0.15)]
    branching = flange.replace('<link name="tool0"/>', '<link name="tool0"/>\n<link name="camera"/>').replace(
        "</robot>", '<joint name="f3" type="fixed"><parent link="flange"/><child link="camera"/></joint>\n</robot>')
    assert [float(x) for x in parse_urdf(branching, "arm.urdf").chain.tool[1]] == [0, 0, pytest.approx(0.1)]
    assert load_robot(EXAMPLES / "ur5.urdf").chain.tool == load_robot(EXAMPLES / "ur5.urdf", tip="tool0").chain.tool


def test_a_build_report_a_person_can_read(tmp_path, capsys):
    from rrpgen.cli import main

    links = "".join(f'<link name="l{k}"/>\n' for k in range(12))
    joints = "".join(f'<joint name="h{k}" type="revolute"><parent link="b"/><child link="l{k}"/></joint>\n' for k in range(12))
    path = tmp_path / "many.urdf"
    path.write_text(_arm(joints, links))
    assert main(["build", str(path), "--tip", "b", "-o", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    assert "1 joint (q1)" in printed and "ops unshared" not in printed
    assert "locked joints (12): h0 = 0, h1 = 0, h10 = 0, h11 = 0, h2 = 0, h3 = 0 and 6 more" in printed
