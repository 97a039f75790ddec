"""The xacro front end: a description with macros, arguments, properties, math, a condition and
includes from a package (``$(find mypkg)`` and ``package://mypkg``) expands without ROS, through
``--package-path`` or ``ROS_PACKAGE_PATH``, into exactly the robot of the URDF it stands for (the
same chain, the same C); ``--xacro-arg`` changes it as it should; a pickled xacro build carries
the URDF it expanded to; whatever xacro refuses is one error line; fuzzed xacro text gives a robot
or one error line, nothing else.

Skipped as a whole where the xacro package is not installed (``pip install 'rrpgen[xacro]'``;
the test extra installs it); its absence is simulated in ``test_without_xacro_installed``.
"""

from __future__ import annotations

import math
import pickle
import re
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import assert_refused

import rrpgen
from rrpgen import remote
from rrpgen.cli import main
from rrpgen.compiler import generate
from rrpgen.errors import SpecError, UsageError
from rrpgen.frontends.robot import load_robot

xacro = pytest.importorskip("xacro")
import xacro.substitution_args  # noqa: E402 - after the skip

NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
JOINT = '<limit effort="1" velocity="1" lower="-1" upper="1"/>'

ARM = f"""<?xml version="1.0"?>
<robot {NS}>
  <xacro:macro name="body" params="name mass length">
    <link name="${{name}}">
      <inertial><origin xyz="0 0 ${{length / 2}}"/><mass value="${{mass}}"/>
        <inertia ixx="${{mass * length**2 / 12}}" iyy="${{mass * length**2 / 12}}" izz="${{hub}}" ixy="0" ixz="0" iyz="0"/>
      </inertial>
    </link>
  </xacro:macro>
</robot>
"""
"""``mypkg/urdf/arm.xacro``: the macro of a link, a rod along z."""

PROPERTIES = f'<robot {NS}><xacro:property name="hub" value="0.001"/></robot>\n'
"""``mypkg/urdf/properties.xacro``, included as ``package://mypkg/urdf/properties.xacro``."""

ROBOT = f"""<?xml version="1.0"?>
<robot name="arm" {NS}>
  <xacro:arg name="length" default="0.5"/>
  <xacro:arg name="tool" default="false"/>
  <xacro:property name="L" value="$(arg length)"/>
  <xacro:include filename="package://mypkg/urdf/properties.xacro"/>
  <xacro:include filename="$(find mypkg)/urdf/arm.xacro"/>
  <link name="base"/>
  <xacro:body name="l1" mass="2" length="${{L}}"/>
  <xacro:body name="l2" mass="1.5" length="${{L * 0.8}}"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>{JOINT}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 ${{L}}" rpy="${{pi / 2}} 0 0"/><axis xyz="0 0 1"/>{JOINT}</joint>
  <xacro:if value="$(arg tool)">
    <link name="tool"><inertial><mass value="0.25"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="flange" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0 0 ${{L * 0.8}}"/></joint>
  </xacro:if>
</robot>
"""
"""The description: arguments, properties, math, a condition, the macro and both includes."""


def expanded_by_hand(length: float = 0.5, tool: bool = False) -> str:
    """The URDF that ``ROBOT`` stands for, written out (the numbers as Python computes them)."""
    def body(name: str, mass: float, rod: float) -> str:
        moment = mass * rod**2 / 12
        return (f'<link name="{name}"><inertial><origin xyz="0 0 {rod / 2!r}"/><mass value="{mass!r}"/>'
                f'<inertia ixx="{moment!r}" iyy="{moment!r}" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>')
    tool_part = ('<link name="tool"><inertial><mass value="0.25"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" '
                 f'ixz="0" iyz="0"/></inertial></link><joint name="flange" type="fixed"><parent link="l2"/>'
                 f'<child link="tool"/><origin xyz="0 0 {length * 0.8!r}"/></joint>') if tool else ""
    return (f'<robot name="arm"><link name="base"/>{body("l1", 2, length)}{body("l2", 1.5, length * 0.8)}'
            f'<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>{JOINT}</joint>'
            f'<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
            f'<origin xyz="0 0 {length!r}" rpy="{math.pi / 2!r} 0 0"/><axis xyz="0 0 1"/>{JOINT}</joint>{tool_part}</robot>')


def write_package(folder: Path, name: str = "mypkg", hub: str = "0.001") -> Path:
    """A ROS package ``name`` in ``folder`` (package.xml, urdf/arm.xacro, urdf/properties.xacro)."""
    (folder / "urdf").mkdir(parents=True)
    (folder / "package.xml").write_text(f'<?xml version="1.0"?>\n<package format="3"><name>{name}</name></package>\n')
    (folder / "urdf" / "arm.xacro").write_text(ARM)
    (folder / "urdf" / "properties.xacro").write_text(PROPERTIES.replace("0.001", hub))
    return folder


@pytest.fixture(autouse=True)
def no_package_path_from_the_environment(monkeypatch):
    """Each test sets the package path it means (a ROS on the machine running the tests sets its own)."""
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    """A workspace ``ws`` with the package at ws/src/mypkg, and the description beside it."""
    write_package(tmp_path / "ws" / "src" / "mypkg")
    (tmp_path / "robot.urdf.xacro").write_text(ROBOT)
    return tmp_path / "ws"


def same_chain(robot, expected) -> None:
    """``robot`` and ``expected`` are the same model (their sources and hashes aside)."""
    assert replace(robot.chain, source="", source_hash="") == replace(expected.chain, source="", source_hash="")


def urdf_robot(tmp_path: Path, **arguments):
    path = tmp_path / "by_hand.urdf"
    path.write_text(expanded_by_hand(**arguments))
    return load_robot(path)


def test_expands_to_exactly_the_urdf_it_stands_for(workspace, tmp_path):
    robot = load_robot(tmp_path / "robot.urdf.xacro", package_paths=[workspace])
    expected = urdf_robot(tmp_path)
    same_chain(robot, expected)
    assert robot.chain.source == "URDF from xacro" and robot.key != expected.key
    _, sources = generate(robot)
    _, expected_sources = generate(expected)
    assert {name: text.replace(robot.key, "") for name, text in sources.files.items()} == \
        {name: text.replace(expected.key, "") for name, text in expected_sources.files.items()}


@pytest.mark.parametrize("layout", ["a folder of packages", "a workspace", "the package itself", "a renamed folder"])
def test_package_folders_are_found_as_ros_finds_them(tmp_path, layout):
    (tmp_path / "robot.urdf.xacro").write_text(ROBOT)
    folder = {"a folder of packages": "share/mypkg", "a workspace": "ws/src/group/mypkg",
              "the package itself": "mypkg", "a renamed folder": "ws/mypkg-main"}[layout]
    write_package(tmp_path / folder)
    write_package(tmp_path / "ws" / ".hidden" / "mypkg", hub="0.009")  # decoys: never entered
    write_package(tmp_path / "ws" / "aaa" / "mypkg", hub="0.009")
    (tmp_path / "ws" / "aaa" / "CATKIN_IGNORE").touch()
    given = tmp_path / {"a folder of packages": "share", "the package itself": "mypkg"}.get(layout, "ws")
    package_paths = str(given) if layout == "the package itself" else [given]  # one folder, or a list
    same_chain(load_robot(tmp_path / "robot.urdf.xacro", package_paths=package_paths), urdf_robot(tmp_path))


def test_ros_package_path_is_read_after_the_package_paths(workspace, tmp_path, monkeypatch):
    monkeypatch.setenv("ROS_PACKAGE_PATH", f"{tmp_path / 'nowhere'}:{workspace}")
    same_chain(load_robot(tmp_path / "robot.urdf.xacro"), urdf_robot(tmp_path))
    write_package(tmp_path / "first" / "mypkg", hub="0.002")  # a --package-path comes first
    robot = load_robot(tmp_path / "robot.urdf.xacro", package_paths=[tmp_path / "first"])
    assert float(robot.chain.joints[0].inertia[2, 2]) == 0.002


@pytest.mark.parametrize("arguments", [{"length": 0.3}, {"tool": True}, {"length": "0.25", "tool": "true"}])
def test_xacro_args_change_the_robot(workspace, tmp_path, arguments):
    robot = load_robot(tmp_path / "robot.urdf.xacro", package_paths=[workspace], xacro_args=arguments)
    by_hand = {"length": float(arguments.get("length", 0.5)), "tool": arguments.get("tool") in (True, "true")}
    same_chain(robot, urdf_robot(tmp_path, **by_hand))
    assert float(robot.chain.joints[1].translation[2]) == by_hand["length"]


@pytest.mark.slow
def test_the_command_line_builds_and_the_build_travels_as_its_urdf(workspace, tmp_path, capsys, monkeypatch):
    description = tmp_path / "robot.urdf.xacro"
    assert main(["build", str(description), "--xacro-arg", "length:=0.3", "--package-path", str(workspace),
                 "-o", str(tmp_path / "out")]) == 0
    assert "arm: 2 joints (j1, j2), URDF from xacro" in capsys.readouterr().out
    module = rrpgen.build(description, xacro_args={"length": 0.3}, package_paths=[workspace])  # from the cache
    assert pickle.loads(pickle.dumps(module.M)) is module.M
    load, (files, options, builder) = module.__reduce__()
    assert [name for name, _ in files] == ["robot.urdf"] and b"xacro" not in files[0][1]
    assert not {"xacro_args", "package_paths"} & set(dict(options))
    monkeypatch.setattr(remote, "_built", {})  # as in another process, which has no xacro:
    monkeypatch.setitem(sys.modules, "xacro", None)
    assert load(files, options, builder) is module  # the URDF's build is the xacro's: one cache entry


def test_a_yaml_spec_records_the_xacro_and_its_arguments(workspace, tmp_path):
    spec = tmp_path / "arm.yaml"
    spec.write_text("urdf: robot.urdf.xacro\nxacro_args: {length: 0.3, tool: true}\nlock: {j1: 0.5}\n")
    robot = load_robot(spec, package_paths=[workspace])
    assert robot.joint_names == ("j2",) and any("j1" in note for note in robot.notes)
    assert load_robot(spec, package_paths=[workspace], xacro_args={"tool": False}).key == \
        load_robot(spec, package_paths=[workspace], xacro_args={"tool": "false"}).key != robot.key
    build = remote.describe(spec, {"package_paths": [workspace], "xacro_args": None, "lock": None}, rrpgen.build)
    (yaml_name, yaml_text), (urdf_name, urdf) = build.files
    assert (yaml_name, urdf_name) == ("arm.yaml", "robot.urdf") and b"xacro" not in yaml_text + urdf
    unpickled = tmp_path / "unpickled"  # what the process that unpickles reads
    unpickled.mkdir()
    for name, data in build.files:
        (unpickled / name).write_bytes(data)
    assert load_robot(unpickled / yaml_name).key == robot.key


def test_the_resolver_is_xacros_own_again_after_an_expansion(workspace, tmp_path):
    originals = xacro.substitution_args._eval_find, xacro.abs_filename_spec
    load_robot(tmp_path / "robot.urdf.xacro", package_paths=[workspace])
    (tmp_path / "bad.xacro").write_text(f'<robot {NS}><xacro:include filename="$(find nopkg)/a.xacro"/></robot>')
    with pytest.raises(SpecError):
        load_robot(tmp_path / "bad.xacro")
    assert (xacro.substitution_args._eval_find, xacro.abs_filename_spec) == originals


def test_expansions_in_threads_keep_to_their_own_packages(tmp_path):
    (tmp_path / "robot.urdf.xacro").write_text(ROBOT)
    hubs = ["0.001", "0.002", "0.003", "0.004"]
    for hub in hubs:
        write_package(tmp_path / hub / "mypkg", hub=hub)
    barrier = threading.Barrier(len(hubs))

    def expand(hub: str) -> float:
        barrier.wait()
        robot = load_robot(tmp_path / "robot.urdf.xacro", package_paths=[tmp_path / hub])
        return float(robot.chain.joints[0].inertia[2, 2])

    with ThreadPoolExecutor(len(hubs)) as pool:
        assert list(pool.map(expand, hubs)) == [float(hub) for hub in hubs]


def _xacro(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="arm" {NS}>\n{body}\n</robot>\n'


REFUSED = {
    "bad syntax": (_xacro("<link name='a'>"), "xacro: XML parsing error: mismatched tag: line 4"),
    "unknown macro": (_xacro("<xacro:nope/>"), "xacro: unknown macro name: xacro:nope"),
    "undefined argument": (_xacro('<link name="$(arg nope)"/>'), "xacro: Undefined substitution argument nope"),
    "undefined property": (_xacro('<link name="${nope * 2}"/>'),
                           "xacro: name 'nope' is not defined; when evaluating expression 'nope * 2'"),
    "missing macro parameter": (_xacro('<xacro:macro name="m" params="a"/><xacro:m/>'),
                                "xacro: Undefined parameters [a] (in macro 'm')"),
    "missing include": (_xacro('<xacro:include filename="missing.xacro"/>'), "xacro: No such file or directory: "),
    "unknown package": (_xacro('<xacro:include filename="$(find nopkg)/urdf/a.xacro"/>'),
                        "xacro: package 'nopkg' not found (searched "),
    "unknown package url": (_xacro('<xacro:include filename="package://nopkg/a.xacro"/>'),
                            "xacro: package 'nopkg' not found (searched "),
    "a macro of an included file": (_xacro('<xacro:include filename="$(find mypkg)/urdf/arm.xacro"/><xacro:body/>'),
                                    "xacro: Undefined parameters [name,mass,length] (in macro 'body')"),
    "an error in an included file": (_xacro('<xacro:include filename="package://mypkg/urdf/broken.xacro"/>'),
                                     "xacro: name 'nope' is not defined; when evaluating expression 'nope' (in {package}"
                                     "/urdf/broken.xacro)"),
    "a recursive macro": (_xacro('<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>'),
                          "xacro: maximum recursion depth exceeded"),
    "xacro.fatal": (_xacro("${xacro.fatal('no arm today')}"), "xacro: no arm today; when evaluating expression"),
    "a bad $(eval)": (_xacro('<link name="$(eval 1 +)"/>'), "xacro: SyntaxError: invalid syntax (<string>, line 1)"),
    "a bad URDF underneath": (_xacro('<link name="base"/><link name="l1"/><joint name="j1" type="revolute">'
                                     '<parent link="base"/><child link="l1"/><origin xyz="0 ${1/2}"/></joint>'),
                              "robot.urdf.xacro (expanded), line 8: joint 'j1' <origin> xyz=: expected 3 finite numbers"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_what_xacro_refuses_is_one_line(case, workspace, tmp_path, capsys, monkeypatch):
    text, expected = REFUSED[case]
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(workspace))
    package = workspace / "src" / "mypkg"
    (package / "urdf" / "broken.xacro").write_text(f'<robot {NS}><link name="${{nope}}"/></robot>')
    description = tmp_path / "robot.urdf.xacro"
    description.write_text(text)
    assert_refused(capsys, description, expected.replace("(searched ", f"(searched {workspace})").format(package=package))


def test_without_xacro_installed(workspace, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)
    assert_refused(capsys, tmp_path / "robot.urdf.xacro", "needs the xacro package: pip install 'rrpgen[xacro]'")


SPEC_REFUSED = {
    "arguments not a mapping": ("urdf: robot.urdf.xacro\nxacro_args: [a]\n",
                                "xacro_args: expected a mapping of xacro argument names to strings or numbers, got a list"),
    "an argument name": ("urdf: robot.urdf.xacro\nxacro_args: {2x: 1}\n", "xacro_args.2x: expected a xacro argument name"),
    "an argument value": ("urdf: robot.urdf.xacro\nxacro_args: {length: [1]}\n",
                          "xacro_args.length: expected a string or a finite number, got a list"),
    "an infinite value": ("urdf: robot.urdf.xacro\nxacro_args: {length: .inf}\n",
                          "xacro_args.length: expected a string or a finite number, got inf"),
    "arguments for a URDF": ("urdf: by_hand.urdf\nxacro_args: {length: 1}\n",
                             "xacro_args: apply to a .xacro file; urdf: names 'by_hand.urdf'"),
}


@pytest.mark.parametrize("case", sorted(SPEC_REFUSED))
def test_a_bad_xacro_spec_is_one_line(case, workspace, tmp_path, capsys):
    text, expected = SPEC_REFUSED[case]
    (tmp_path / "by_hand.urdf").write_text(expanded_by_hand())
    spec = tmp_path / "arm.yaml"
    spec.write_text(text)
    assert_refused(capsys, spec, expected)


@pytest.mark.parametrize("arguments, expected", [
    (["--xacro-arg", "length=1"], "rrpgen: error: --xacro-arg 'length=1': expected NAME:=VALUE"),
    (["--xacro-arg", "a-b:=1"], "rrpgen: error: --xacro-arg 'a-b:=1': expected NAME:=VALUE"),
    (["--package-path", "nowhere"], "robot.urdf.xacro: --package-path 'nowhere': no such folder"),
])
def test_bad_xacro_options_are_one_line(arguments, expected, workspace, tmp_path, capsys):
    assert main(["show", str(tmp_path / "robot.urdf.xacro"), *arguments]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.splitlines()) == 1 and expected in captured.err


@pytest.mark.parametrize("path, choices, expected", [
    ("by_hand.urdf", {"xacro_args": {"length": 1}}, "by_hand.urdf: xacro_args apply to .xacro files; this is a URDF"),
    ("by_hand.urdf", {"package_paths": ["ws"]}, "by_hand.urdf: package_paths apply to .xacro files; this is a URDF"),
    ("dh.yaml", {"xacro_args": {"a": "b"}}, "dh.yaml: xacro_args apply to .xacro files; this spec has DH rows"),
    ("robot.urdf.xacro", {"xacro_args": {"a": None}}, "xacro_args.a: expected a string or a finite number, got nothing"),
])
def test_xacro_choices_apply_to_xacro_files_only(path, choices, expected, workspace, tmp_path):
    (tmp_path / "by_hand.urdf").write_text(expanded_by_hand())
    (tmp_path / "dh.yaml").write_text("name: arm\nconvention: standard\nlinks:\n  - {joint: revolute, mass: 1, "
                                      "inertia: {xx: 1, yy: 1, zz: 1}}\n")
    with pytest.raises(SpecError) as refused:
        load_robot(tmp_path / path, **choices)
    assert expected in str(refused.value)


# -- fuzzing: a robot or one error line ---------------------------------------------------------------

VALUES = ["${L}", "${L * 2}", "${-L}", "${nope}", "$(arg length)", "$(arg nope)", "$(arg tool)", "$(find mypkg)",
          "$(find nopkg)", "package://nopkg/a.xacro", "${1/0}", "${xacro.fatal('x')}", "${[1, 2]}", "$(eval 2 * 3)",
          "${python.len('ab')}", "${", "}", "$(", "0", "-1", "nan", "1e400", "", "abc", "true", "2", "0 0 1", "1 0",
          "l1", "l2", "base", "body", "m", "fixed", "prismatic", "continuous", "&lt;", "&amp;"]
"""Attribute values: expressions, substitutions, numbers and names, good and bad."""
TOKENS = ["<", ">", "/>", "</", "${", "}", "$(", ")", "<xacro:body name='x' mass='1' length='0.2'/>",
          "<xacro:property name='p' value='2'/>", "<xacro:if value='${1}'>", "</xacro:if>", '"', "'", "=", " ", "\n",
          "link", "joint", "xacro:", "&bad;"]
"""Bits of xacro for text from scratch (mostly XML that expat refuses)."""
LINES = ROBOT.split("\n")
ELEMENTS = [index for index, line in enumerate(LINES)
            if re.fullmatch(r"  <(xacro:\w+ .*/>|link .*/>|joint .*</joint>)", line)]
"""The lines of the description that are whole elements (arguments, includes, macro calls, joints)."""
VALUE = re.compile(r'(?<!version)(?<!xmlns:xacro)="[^"]*"')
"""An attribute's value, but the XML version's and the xacro namespace's."""


@st.composite
def mutated(draw) -> str:
    """The description with whole elements deleted or repeated and attribute values replaced."""
    lines = list(LINES)
    for index in sorted(draw(st.lists(st.sampled_from(ELEMENTS), max_size=2, unique=True)), reverse=True):
        if draw(st.booleans()):
            del lines[index]
        else:
            lines.insert(index, lines[index])
    text = "\n".join(lines)
    spans = [match.span() for match in VALUE.finditer(text)]
    for start, end in sorted(draw(st.lists(st.sampled_from(spans), max_size=3, unique=True)), reverse=True):
        text = f'{text[:start]}="{draw(st.sampled_from(VALUES))}"{text[end:]}'
    return text


@pytest.fixture(scope="module")
def fuzz_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of the fuzzed file and its package (one for all of hypothesis's examples)."""
    folder = tmp_path_factory.mktemp("fuzz")
    write_package(folder / "ws" / "mypkg")
    return folder


@settings(max_examples=50, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.one_of(mutated(), mutated(), mutated(), st.lists(st.sampled_from(TOKENS), max_size=30).map("".join)),
       st.dictionaries(st.sampled_from(["length", "tool", "x"]), st.sampled_from(["0.2", "true", "", "${", "a b"]),
                       max_size=2))
def test_fuzzed_xacro_gives_a_robot_or_one_line(fuzz_folder, text, arguments):
    description = fuzz_folder / "fuzz.urdf.xacro"
    description.write_text(text, encoding="utf-8")
    try:
        robot = load_robot(description, xacro_args=arguments, package_paths=[fuzz_folder / "ws"])
    except (SpecError, UsageError) as error:
        message = str(error)
        assert message.startswith(str(description)) and "\n" not in message, message
    else:
        assert robot.n >= 1 and all("\n" not in line for line in (*robot.notes, *robot.warnings))
