"""The MJCF front end, against MuJoCo itself: an arm written here (classes, hinges off the body
origin, two joints in one body, inertias from geoms, armature, damping, five orientation forms, a
slide, reference positions, tilted gravity, fingers held off the chain) agrees with MuJoCo's
M, RNE and forward dynamics; MuJoCo's own export of the example URDFs builds to the kernels of the
URDFs; what has no counterpart is refused in one line; mutated MJCF gives a model or one line."""

from __future__ import annotations

import ctypes
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import ROOT, assert_refused

import rrpgen
from rrpgen.testing import random_tree_urdf
from rrpgen.compiler import generate
from rrpgen.frontends.mjcf import parse_mjcf, root_tag
from rrpgen.frontends.robot import load_robot
from rrpgen.frontends.spec import SpecError

mujoco = pytest.importorskip("mujoco")

EXAMPLES = ROOT / "examples"
TOLERANCE = 1e-10
FINGERS = {"finger_left": ("0.02 0 0.03", "0 1 0"), "finger_right": ("-0.02 0 0.03", "0 -1 0")}
FINGER_REF = 0.01
LOCK = {"finger_left": 0.025}  # finger_right is held at its ref, qpos0


def arm(held: dict[str, float] | None = None) -> str:
    """The test arm; with ``held``, MuJoCo's own model of it with the fingers welded where those
    values (qpos) put them, their joints removed."""
    fingers = []
    for name, (pos, axis) in FINGERS.items():
        if held is None:
            fingers.append(f'<body name="{name}" pos="{pos}"><joint name="{name}" type="slide" axis="{axis}" '
                           f'ref="{FINGER_REF}"/><geom type="box" size="0.01 0.01 0.02"/></body>')
        else:
            moved = np.array(pos.split(), float) + np.array(axis.split(), float) * (held[name] - FINGER_REF)
            fingers.append(f'<body name="{name}" pos="{" ".join(repr(float(v)) for v in moved)}">'
                           '<geom type="box" size="0.01 0.01 0.02"/></body>')
    return f"""<?xml version="1.0"?>
<!-- an arm for the MJCF reader's tests -->
<mujoco model="test arm">
  <compiler angle="degree" eulerseq="zyx"/>
  <option gravity="1.2 -0.7 -9.6"/>
  <default>
    <joint damping="0.4" armature="0.05"/>
    <geom density="900"/>
    <default class="heavy">
      <joint damping="1.5" armature="0.3" axis="0 1 0"/>
      <geom type="capsule" size="0.045" density="2700"/>
    </default>
    <default class="light">
      <joint damping="0.1"/>
      <geom type="box" size="0.03 0.02 0.05"/>
    </default>
  </default>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="pedestal" pos="0.1 -0.2 0.05" euler="30 0 0">
      <geom type="cylinder" size="0.1 0.05"/>
      <body name="turret" pos="0 0 0.1" quat="0.96 0.1 0.2 0.15">
        <joint name="yaw" axis="0 0 1" pos="0.02 -0.01 0"/>
        <geom type="cylinder" size="0.06 0.08" pos="0 0 0.05"/>
        <body name="upper" pos="0 0 0.15" axisangle="1 0 0 90" childclass="heavy">
          <joint name="shoulder" pos="0 0 -0.03"/>
          <joint name="shoulder_roll" axis="1 0 0" pos="0.01 0.02 0"/>
          <geom fromto="0 0 0 0 0.35 0"/>
          <body name="fore" pos="0 0.35 0" xyaxes="0 1 0 -1 0 0">
            <geom fromto="0 0 0 0.3 0 0" size="0.035"/>
            <body name="slider" pos="0.3 0 0" zaxis="1 1 0" childclass="light">
              <joint name="extend" type="slide" axis="0.2 0.1 1" ref="0.05"/>
              <geom/>
              <body name="wrist" pos="0 0 0.08">
                <joint name="wrist" axis="0 0 1" ref="20" pos="0.01 0 0"/>
                <inertial pos="0.01 0.02 0.03" quat="0.8 0.2 0.3 0.1" mass="0.7" diaginertia="0.002 0.003 0.004"/>
                <body name="tool" pos="0 0 0.06" euler="10 20 30">
                  <geom type="sphere" size="0.03"/>
                </body>
                {"".join(fingers)}
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


CHAIN = ("yaw", "shoulder", "shoulder_roll", "extend", "wrist")


def assert_close(value, reference, what: str = "") -> None:
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    scale = max(1.0, float(np.max(np.abs(reference))))
    error = float(np.max(np.abs(value - reference))) / scale
    assert error <= TOLERANCE, f"{what}: {error:.2e} relative"


class MuJoCo:
    """MuJoCo's dynamics of a model with its constraints (contacts, limits) disabled."""

    def __init__(self, text: str):
        self.model = mujoco.MjModel.from_xml_string(text)
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
        self.data = mujoco.MjData(self.model)

    def set(self, q, qd=None, qdd=None, tau=None) -> None:
        n = self.model.nv
        for target, value in ((self.data.qpos, q), (self.data.qvel, qd), (self.data.qacc, qdd),
                              (self.data.qfrc_applied, tau)):
            target[:] = np.zeros(n) if value is None else value
        mujoco.mj_forward(self.model, self.data)

    def M(self, q):
        self.set(q)
        mass = np.zeros((self.model.nv, self.model.nv))
        try:
            mujoco.mj_fullM(self.model, self.data, mass)  # MuJoCo 4
        except TypeError:
            mujoco.mj_fullM(self.model, mass, self.data.qM)  # MuJoCo 3
        return mass

    def rne(self, q, qd, qdd=None):
        """mj_rne: M q̈ + bias (flg_acc=1), or the bias C q̇ + g without q̈."""
        self.set(q, qd)
        if qdd is not None:
            self.data.qacc[:] = qdd
        result = np.zeros(self.model.nv)
        mujoco.mj_rne(self.model, self.data, int(qdd is not None), result)
        return result

    def tau(self, q, qd, qdd):
        """τ of rrpgen's model: mj_rne, which leaves out the armature and the passive damping force."""
        return self.rne(q, qd, qdd) + self.model.dof_armature * qdd + self.model.dof_damping * qd

    def qdd(self, q, qd, tau):
        self.set(q, qd, tau=tau)
        return self.data.qacc.copy()


def states(mujoco_model, count: int = 6, seed: int = 3):
    rng = np.random.default_rng(seed)
    n = mujoco_model.nv
    return [(mujoco_model.qpos0 + rng.uniform(-1.5, 1.5, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n),
             rng.uniform(-5, 5, n)) for _ in range(count)]


def agrees_with_mujoco(module, reference: MuJoCo) -> None:
    """M, g, C q̇, τ and q̈ of ``module`` against MuJoCo's at random states."""
    for q, qd, qdd, tau in states(reference.model):
        assert_close(module.M(q), reference.M(q), "M")
        assert_close(module.g(q), reference.rne(q, 0 * qd), "g")
        assert_close(module.C(q, qd) @ qd, reference.rne(q, qd) - reference.rne(q, 0 * qd), "C qd")
        assert_close(module.inverse_dynamics(q, qd, qdd), reference.tau(q, qd, qdd), "inverse dynamics")
        assert_close(module.forward_dynamics(q, qd, tau), reference.qdd(q, qd, tau), "forward dynamics")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    path = tmp_path_factory.mktemp("mjcf") / "arm.xml"
    path.write_text(arm())
    return rrpgen.build(path, tip="tool", lock=LOCK), MuJoCo(arm({"finger_right": FINGER_REF, **LOCK}))


def test_the_arm_agrees_with_mujoco(built):
    module, reference = built
    assert module.joint_names == CHAIN and reference.model.nv == len(CHAIN)
    agrees_with_mujoco(module, reference)


def test_held_joints_default_to_their_reference_position(tmp_path):
    """A joint off the chain is held at qpos0 (its ref) unless locked: the same chain either way."""
    path = tmp_path / "arm.xml"
    path.write_text(arm())
    default = load_robot(path, tip="tool")
    assert default.chain.joints == load_robot(path, tip="tool", lock={"finger_left": FINGER_REF}).chain.joints
    assert default.chain.joints != load_robot(path, tip="tool", lock=LOCK).chain.joints
    assert default.notes[0] == f"locked joints (2): finger_left = {FINGER_REF:g}, finger_right = {FINGER_REF:g}"
    assert [j.offset for j in default.chain.joints] == [0, 0, 0, -0.05, -math.radians(20)]  # q is MuJoCo's qpos


def test_the_tool_frame_is_the_tip_bodys_frame(tmp_path):
    path = tmp_path / "arm.xml"
    path.write_text(arm())
    chain = load_robot(path, tip="tool", lock=LOCK).numeric()
    reference = MuJoCo(arm({"finger_right": FINGER_REF, **LOCK}))
    q = reference.model.qpos0 + 0.3
    pose = np.eye(4)
    for i in range(chain.n):
        rotation, translation = (np.array(part.subs(dict(zip(chain.q, q))).tolist(), float) for part in chain.motion(i))
        pose = pose @ np.block([[rotation, translation], [0, 0, 0, 1]])
    rotation, translation = (np.array(part.tolist(), float) for part in chain.tool)
    pose = pose @ np.block([[rotation, translation], [0, 0, 0, 1]])
    reference.set(q)
    tool = mujoco.mj_name2id(reference.model, mujoco.mjtObj.mjOBJ_BODY, "tool")
    assert_close(pose[:3, :3], reference.data.xmat[tool].reshape(3, 3), "tool rotation")
    assert_close(pose[:3, 3], reference.data.xpos[tool], "tool position")


# -- MuJoCo's export of a URDF ---------------------------------------------------------------------

def exported(urdf: Path, folder: Path) -> Path:
    """MuJoCo's MJCF of the URDF at ``urdf``, written with every digit of its doubles."""
    library = next(Path(mujoco.__file__).parent.glob("libmujoco.so*"), None)
    precision = getattr(ctypes.CDLL(str(library)), "_mjPRIVATE__set_xml_precision", None) if library else None
    if precision is None:
        pytest.skip("this MuJoCo cannot write full-precision XML (it rounds to 6 digits)")
    target = folder / f"{urdf.stem}_mjcf.xml"
    precision(17)
    try:
        mujoco.mj_saveLastXML(str(target), mujoco.MjModel.from_xml_path(str(urdf)))
    finally:
        precision(6)
    return target


def test_mujocos_export_of_the_seed_arm_builds_to_the_same_kernels(tmp_path):
    mjcf, urdf = generate(load_robot(exported(EXAMPLES / "rrp.urdf", tmp_path)))[0], generate(load_robot(EXAMPLES / "rrp.urdf"))[0]
    assert [(k.name, k.temps, k.results) for k in mjcf.kernels] == [(k.name, k.temps, k.results) for k in urdf.kernels]


@pytest.mark.slow
@pytest.mark.parametrize("robot, urdf_choices, mjcf_choices, left_out", [
    ("ur5", {}, {}, []),
    # MuJoCo fuses the hand into link 7 (the tip bodies and tool frames differ) and writes the mimic
    # as a joint equality, a mimic joint again: the whole tree with its coupled fingers, or the arm
    ("panda", {}, {}, []),
    ("panda", {"tip": "panda_hand", "lock": {"panda_finger_joint1": 0.03}},
     {"lock": {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.03}}, []),
])
def test_mujocos_export_of_a_urdf_agrees_with_the_urdf(robot, urdf_choices, mjcf_choices, left_out, tmp_path):
    path = exported(EXAMPLES / f"{robot}.urdf", tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mjcf = rrpgen.build(path, **mjcf_choices)
    assert [str(warning.message) for warning in caught] == [f"{path}: {line}" for line in left_out]
    urdf = rrpgen.build(EXAMPLES / f"{robot}.urdf", **urdf_choices)
    assert mjcf.joint_names == urdf.joint_names
    rng = np.random.default_rng(5)
    for _ in range(6):
        q, qd, qdd = rng.uniform(-2, 2, (3, urdf.n))
        zero = np.zeros(urdf.n)
        assert_close(mjcf.M(q), urdf.M(q), "M")
        assert_close(mjcf.g(q), urdf.g(q), "g")
        assert_close(mjcf.inverse_dynamics(q, qd, zero) - mjcf.g(q), urdf.inverse_dynamics(q, qd, zero) - urdf.g(q), "C qd")
        assert_close(mjcf.inverse_dynamics(q, qd, qdd), urdf.inverse_dynamics(q, qd, qdd), "tau")


def test_an_mjcf_tree_agrees_with_mujoco(tmp_path):
    """MuJoCo's export of a random URDF tree (fixed links fused, continuous joints as hinges) builds
    as its whole tree, in MuJoCo's joint order, a frame at each leaf body, and equals MuJoCo."""
    urdf = tmp_path / "tree.urdf"
    urdf.write_text(random_tree_urdf(5, 6))
    path = exported(urdf, tmp_path)
    module, reference = rrpgen.build(path), MuJoCo(path.read_text())
    assert module.n == reference.model.nv == 6 and len(module.frame_names) > 1
    agrees_with_mujoco(module, reference)
    q = reference.model.qpos0 + 0.4
    reference.set(q)
    poses = module.forward_kinematics(q)
    for k, body in enumerate(module.frame_names):
        index = mujoco.mj_name2id(reference.model, mujoco.mjtObj.mjOBJ_BODY, body)
        assert_close(poses[k][:3, :3], reference.data.xmat[index].reshape(3, 3), f"{body} rotation")
        assert_close(poses[k][:3, 3], reference.data.xpos[index], f"{body} position")


@pytest.mark.slow
def test_a_joint_equality_is_a_mimic_joint(tmp_path):
    """The test arm as its tree (the two fingers branch) with finger_right - qpos0 = 0.004 - (finger_left
    - qpos0): six coordinates, against MuJoCo's uncoupled dynamics carried into them by G."""
    path = tmp_path / "arm.xml"
    coupling = '<equality><joint joint1="finger_right" joint2="finger_left" polycoef="0.004 -1 0 0 0"/></equality>'
    path.write_text(arm().replace("</mujoco>", coupling + "</mujoco>"))
    module, reference = rrpgen.build(path), MuJoCo(arm())
    assert module.joint_names == (*CHAIN, "finger_left") and reference.model.nv == 7
    G = np.vstack([np.eye(6), -np.eye(6)[5]])
    rng = np.random.default_rng(8)
    for _ in range(4):
        q, qd, qdd = reference.model.qpos0[:6] + rng.uniform(-1.5, 1.5, 6), rng.uniform(-2, 2, 6), rng.uniform(-3, 3, 6)
        joints = np.append(q, FINGER_REF + 0.004 - (q[5] - FINGER_REF))
        assert_close(module.M(q), G.T @ reference.M(joints) @ G, "M")
        assert_close(module.inverse_dynamics(q, qd, qdd), G.T @ reference.tau(joints, G @ qd, G @ qdd), "inverse dynamics")


@pytest.mark.slow
def test_the_example_arm_agrees_with_mujoco():
    module, reference = rrpgen.build(EXAMPLES / "arm.xml"), MuJoCo((EXAMPLES / "arm.xml").read_text())
    assert module.n == reference.model.nv == 6
    for q, qd, qdd, tau in states(reference.model):
        assert_close(module.M(q), reference.M(q), "M")
        assert_close(module.inverse_dynamics(q, qd, qdd), reference.tau(q, qd, qdd), "inverse dynamics")
        assert_close(module.forward_dynamics(q, qd, tau), reference.qdd(q, qd, tau), "forward dynamics")


# -- reading ---------------------------------------------------------------------------------------

def test_the_root_element_decides_the_reader(tmp_path):
    assert root_tag(b'\xef\xbb\xbf<?xml version="1.0"?>\n<!-- <robot> -->\n<mujoco model="m">') == "mujoco"
    assert root_tag(b"<robot name='r'/>") == "robot" and root_tag(b"no xml") is None
    urdf = tmp_path / "rrp.xml"
    urdf.write_bytes((EXAMPLES / "rrp.urdf").read_bytes())
    assert load_robot(urdf).chain.source == "URDF"
    mjcf = tmp_path / "arm.urdf"
    mjcf.write_text(arm())
    assert load_robot(mjcf, tip="tool").chain.source == "MJCF"


def test_includes_are_read_from_the_files_folder_and_hashed(tmp_path):
    (tmp_path / "parts").mkdir()
    part = tmp_path / "parts" / "link.xml"
    part.write_text('<mujoco><body name="link" pos="0 0 0.2"><joint name="j" axis="0 1 0"/>'
                    '<geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/></body></mujoco>')
    path = tmp_path / "robot.xml"
    path.write_text('<mujoco><worldbody><include file="parts/link.xml"/></worldbody></mujoco>')
    first = load_robot(path)
    assert first.joint_names == ("j",) and first.name == "robot"  # no model= name: the file's
    part.write_text(part.read_text().replace("0.03", "0.04"))
    assert load_robot(path).key != first.key


def test_a_yaml_spec_may_point_at_an_mjcf_file(tmp_path):
    (tmp_path / "arm.xml").write_text(arm())
    spec = tmp_path / "arm.yaml"
    spec.write_text("urdf: arm.xml\nname: held\ntip: tool\nlock: {finger_left: 0.025}\ngravity: [0, 0, -9.81]\n")
    robot = load_robot(spec)
    assert robot.name == "held" and robot.chain.source == "MJCF" and list(robot.chain.gravity) == [0, 0, -9.81]
    assert robot.chain.joints == load_robot(tmp_path / "arm.xml", tip="tool", lock=LOCK).chain.joints


def test_mujocos_warnings_are_warning_lines_not_printed(capfd):
    read = parse_mjcf('<mujoco><option timestep="nan"/><worldbody><body><joint/><geom size="0.1" pos="0.2 0 0"/>'
                      "</body></worldbody></mujoco>", "m.xml")
    assert read.warnings == ("m.xml: MuJoCo: XML contains a 'NaN'. Please check it carefully.",)
    assert capfd.readouterr() == ("", "")


def test_unnamed_joints_and_bodies_get_names():
    text = ('<mujoco><worldbody><body><joint/><geom size="0.1" pos="0.2 0 0"/><body pos="0.4 0 0">'
            '<joint axis="0 1 0"/><geom size="0.1"/></body></body></worldbody></mujoco>')
    assert parse_mjcf(text).chain.joint_names == ("joint0", "joint1")
    assert parse_mjcf(text, tip="body #1").chain.joint_names == ("joint0",)


def test_what_the_model_leaves_out_is_one_warning_each(tmp_path):
    text = arm().replace('<joint damping="0.4" armature="0.05"/>', '<joint damping="0.4" armature="0.05" frictionloss="0.2"/>')
    text = text.replace("</worldbody>", '</worldbody><actuator><motor joint="yaw" gear="50"/></actuator>'
                        '<tendon><fixed name="t"><joint joint="yaw" coef="1"/></fixed></tendon>')
    path = tmp_path / "arm.xml"
    path.write_text(text)
    warnings = load_robot(path, tip="tool").warnings
    assert warnings == (f"{path}: frictionloss of joints yaw, shoulder, shoulder_roll, extend, wrist left out (dry friction is a constraint in "
                        "MuJoCo, not a force law)", f"{path}: 1 tendon not part of the model",
                        f"{path}: 1 actuator not part of the model (τ is the joint force, not the controls)")


def test_without_mujoco_one_line_names_the_extra(tmp_path, capsys, monkeypatch):
    path = tmp_path / "arm.xml"
    path.write_text(arm())
    monkeypatch.setitem(__import__("sys").modules, "mujoco", None)
    assert_refused(capsys, path, "pip install 'rrpgen[mjcf]'")


REFUSED = [
    (lambda t: t.replace('<joint name="wrist" axis="0 0 1" ref="20" pos="0.01 0 0"/>', '<joint name="wrist" type="ball"/>'),
     "joint 'wrist' of body 'wrist' is a ball joint, which is not supported"),
    (lambda t: t.replace('euler="30 0 0">', 'euler="30 0 0"><freejoint name="float"/>').replace(
        "<worldbody>", '<worldbody><body name="stand"/>', 1),
     "joint 'float' of body 'pedestal' is a free joint, read only as the one joint of the one body on the world"),
    (lambda t: t.replace('ref="20"', 'ref="twenty"'),
     "MuJoCo cannot compile it: XML Error: bad format in attribute 'ref'; Element 'joint', line 35"),
    (lambda t: t.replace("<geom/>", '<geom type="nonsense"/>'), "invalid keyword: 'nonsense'; Element 'geom', line 33"),
    (lambda t: t.replace("0.002 0.003 0.004", "0.002 0.003 0.009"), "inertia must satisfy A + B >= C"),
    (lambda t: t.replace('<mujoco model="test arm">', '<mujoco model="test arm"'), "XML parse error"),
]


@pytest.mark.parametrize("edit, expected", REFUSED, ids=[f"refused{k}" for k in range(len(REFUSED))])
def test_refused_in_one_line(edit, expected, tmp_path, capsys):
    path = tmp_path / "arm.xml"
    path.write_text(edit(arm()))
    assert_refused(capsys, path, expected)


def test_bad_chain_choices_are_one_line(tmp_path):
    path = tmp_path / "arm.xml"
    path.write_text(arm())
    for choices, expected in (({"tip": "hand"}, "tip link 'hand' is not in the MJCF"),
                              ({"base": "plate"}, "base link 'plate' is not in the MJCF"),
                              ({"tip": "tool", "lock": {"elbow": 0}}, "cannot lock joint 'elbow': no such joint"),
                              ({"base": "wrist", "tip": "upper"}, "the tip link 'upper' is not below the base link 'wrist'")):
        with pytest.raises(SpecError, match=re.escape(expected)):
            load_robot(path, **choices)


# -- mutated MJCF: a model or one line -------------------------------------------------------------

TOKENS = ["0", "-1", "1e400", "nan", "inf", "", "abc", "ball", "free", "hinge", "slide", "1 0", "0 0 0", "0 0 0 0",
          "degree", "radian", "heavy", "nope", "world", "<body>", "</body>", "<joint/>", "<freejoint/>",
          '<include file="/nonexistent.xml"/>', "<!--", "&amp;", "\x00", "é"]


@st.composite
def mutated(draw) -> tuple[str, dict]:
    """The test arm with a few attribute values, lines or characters changed, and chain choices."""
    text = arm()
    for _ in range(draw(st.integers(1, 3))):
        operation = draw(st.sampled_from(["value", "value", "line", "character"]))
        if operation == "value":
            values = list(re.finditer(r'="([^"]*)"', text))
            found = values[draw(st.integers(0, len(values) - 1))]
            text = text[:found.start(1)] + draw(st.sampled_from(TOKENS)) + text[found.end(1):]
        elif operation == "line":
            lines = text.splitlines()
            k = draw(st.integers(0, len(lines) - 1))
            lines[k:k + 1] = draw(st.sampled_from([[], [lines[k], lines[k]], [draw(st.sampled_from(TOKENS))]]))
            text = "\n".join(lines)
        else:
            k = draw(st.integers(0, len(text) - 1))
            text = text[:k] + draw(st.sampled_from(["", "<", ">", '"', "/", "0", "-"])) + text[k + 1:]
    choices = draw(st.sampled_from([{}, {"tip": "tool"}, {"tip": "tool", "lock": LOCK}, {"base": "upper", "tip": "wrist"}]))
    return text, choices


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated())
def test_mutated_mjcf_gives_a_model_or_one_line(case):
    text, choices = case
    try:
        chain = parse_mjcf(text, "fuzz.xml", **choices).chain
    except SpecError as error:
        message = str(error)
        assert message.startswith("fuzz.xml") and "\n" not in message and "\r" not in message, message
        return
    assert chain.n >= 1 and len(set(chain.joint_names)) == chain.n
    for joint in chain.joints:
        assert abs(math.sqrt(sum(float(v) ** 2 for v in joint.axis)) - 1) < 1e-9, joint
        values = [float(v) for field in (joint.rotation, joint.translation, joint.com, joint.inertia) for v in field]
        assert all(math.isfinite(v) for v in values) and float(joint.mass) >= 0, joint
        assert np.linalg.eigvalsh(np.array(joint.inertia.tolist(), float))[0] >= -1e-12, joint
