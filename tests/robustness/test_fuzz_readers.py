"""Fuzzing the two readers: whatever the input, a model or a one-line ``SpecError``, nothing else.

``parse_spec`` (YAML) and ``parse_urdf`` (URDF XML) are the project's boundary with untrusted text.
The property checked here: any input either gives a model, or raises ``SpecError`` whose message is
one non-empty line naming the source; any other exception (TypeError, RecursionError,
OverflowError, ...) propagates and fails the test.  A model that is returned is checked too: at
least one joint, unique names, finite numbers, masses >= 0, symmetric positive semi-definite
inertia tensors; for URDF also unit axes and one-line notes.

Strategies: arbitrary text and bytes; text made of YAML / XML tokens; YAML documents built from
dicts, lists and scalars of the right shape (the example spec with one or two fields mutated, and
documents built from scratch); URDF trees of random links and joints with random base, tip and
lock choices; character and line mutations of the files in ``examples/``.  Runs are derandomized
(no example database), so a failure reproduces on every run and in CI; each test keeps to a few
hundred examples (the file takes about half a minute).

Crashes found while writing this file are kept below as plain regression tests
(``test_regression_*``): each one fails until the reader is fixed.
"""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
from collections.abc import Callable
from typing import Any, TypeVar
from xml.sax.saxutils import quoteattr

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from support import ROOT

from rrpgen.frontends.spec import RobotSpec, SpecError, UrdfReference, parse_spec
from rrpgen.frontends.urdf import UrdfChain, parse_urdf

T = TypeVar("T")

EXAMPLES = ROOT / "examples"
RRP_YAML = (EXAMPLES / "rrp.yaml").read_text(encoding="utf-8")
YAML_FILES = {path.name: path.read_text(encoding="utf-8") for path in sorted(EXAMPLES.glob("*.yaml"))}
URDF_FILES = {path.name: path.read_text(encoding="utf-8") for path in sorted(EXAMPLES.glob("*.urdf"))}
BASE_SPEC = yaml.safe_load(RRP_YAML)

SPEC_SOURCE = "fuzz.yaml"
URDF_SOURCE = "fuzz.urdf"


def fuzz(max_examples: int) -> settings:
    """Reproducible settings: derandomized, no example database, no deadline."""
    return settings(
        max_examples=max_examples,
        deadline=None,
        derandomize=True,
        database=None,
        print_blob=True,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large,
                               HealthCheck.large_base_example],
    )


def assert_clean(call: Callable[[], T], source: str | None = None) -> T | None:
    """``call()``'s result, or None if it raised a clean ``SpecError``: a non-empty, one-line message
    (starting with ``source`` when given).  Any other exception propagates."""
    try:
        return call()
    except SpecError as error:
        message = str(error)
        assert message.strip(), f"SpecError with an empty message: {error!r}"
        assert "\n" not in message and "\r" not in message, f"multi-line SpecError message: {message!r}"
        if source is not None:
            assert message.startswith(source), f"SpecError does not name the source {source!r}: {message!r}"
        return None


def _finite(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):  # a symbol left in: not a number, but not a crash either
        return False


def check_body(what: str, mass: Any, tensor: list[list[Any]]) -> None:
    """A finite mass >= 0 and a finite, symmetric positive semi-definite inertia tensor."""
    mass = float(mass)
    assert math.isfinite(mass) and mass >= 0, f"{what}: mass {mass}"
    values = np.array([[float(v) for v in row] for row in tensor])
    assert np.all(np.isfinite(values)), f"{what}: inertia {values.tolist()} is not finite"
    scale = max(1.0, float(np.max(np.abs(values))))
    assert np.max(np.abs(values - values.T)) <= 1e-12 * scale, f"{what}: inertia {values.tolist()} is not symmetric"
    moments = np.linalg.eigvalsh(values)
    assert moments[0] >= -1e-9 * max(1.0, float(np.max(np.abs(moments)))), \
        f"{what}: inertia {values.tolist()} is not positive semi-definite (principal moments {moments.tolist()})"


def spec_clean(data: bytes | str) -> RobotSpec | UrdfReference | None:
    """``parse_spec`` under ``assert_clean``; a returned ``RobotSpec`` is checked as a model."""
    result = assert_clean(lambda: parse_spec(data, source=SPEC_SOURCE), SPEC_SOURCE)
    if result is None:
        return None
    assert isinstance(result, (RobotSpec, UrdfReference)), type(result)
    if isinstance(result, UrdfReference):
        assert all(_finite(v) for _, v in result.lock), result.lock
        assert result.gravity is None or all(_finite(g) for g in result.gravity), result.gravity
        assert all(isinstance(name, str) and isinstance(text, str) for name, text in result.xacro_args), result.xacro_args
        assert all(isinstance(link, str) and link for link in result.frames), result.frames
        return result
    assert 1 <= result.n <= 30
    assert len(set(result.joint_names)) == result.n, result.joint_names
    assert all(isinstance(w, str) and "\n" not in w for w in result.warnings), result.warnings
    numeric = result.numeric()
    assert all(_finite(g) for g in numeric.gravity), numeric.gravity
    for link in numeric.links:
        assert link.joint in ("revolute", "prismatic"), link
        assert all(_finite(v) for v in (link.a, link.alpha, link.d, link.theta, *link.com)), link
        xx, yy, zz, xy, xz, yz = link.inertia
        check_body(f"link {link.name!r}", link.mass, [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        fc, offset = float(link.coulomb), float(link.coulomb_offset)
        assert float(link.viscous) >= 0 and float(link.armature) >= 0, link
        assert fc >= 0 and abs(offset) <= fc * (1 + 1e-12), link  # Fc+ >= 0 >= Fc-
    assert all(_finite(v) for part in (*numeric.base, *numeric.tool) for v in part), (numeric.base, numeric.tool)
    assert len({name for name, _, _ in result.frames}) == len(result.frames), result.frames
    for name, link, placement in numeric.frames:
        assert 0 <= link < result.n and all(_finite(v) for part in placement for v in part), (name, link, placement)
    return result


def urdf_clean(data: bytes | str, **choices: Any) -> UrdfChain | None:
    """``parse_urdf`` under ``assert_clean``; a returned chain is checked as a model: at least one
    joint, unit axes, finite numbers, physical bodies, one-line notes."""
    result = assert_clean(lambda: parse_urdf(data, URDF_SOURCE, **choices), URDF_SOURCE)
    if result is None:
        return None
    assert isinstance(result, UrdfChain), type(result)
    chain = result.chain
    assert chain.n >= 1
    assert len(set(chain.joint_names)) == chain.n, chain.joint_names
    if chain.floating:
        base = chain.floating
        assert float(base.mass) >= 0 and all(_finite(v) for v in (*base.com, *base.inertia)), base
    for joint in chain.joints:
        assert joint.kind in ("revolute", "prismatic"), joint
        axis = [float(v) for v in joint.axis]
        assert abs(math.sqrt(sum(v * v for v in axis)) - 1) < 1e-9, f"joint {joint.name!r}: axis {axis} is not a unit vector"
        for field in ("rotation", "translation", "com"):
            values = list(getattr(joint, field))
            assert all(_finite(v) for v in values), f"joint {joint.name!r}: {field} {values} is not finite"
        check_body(f"joint {joint.name!r}", joint.mass, joint.inertia.tolist())
    assert all(_finite(g) for g in chain.gravity)
    for line in (*result.notes, *result.warnings):
        assert isinstance(line, str) and "\n" not in line, f"multi-line note or warning: {line!r}"
    return result


# -- 1. arbitrary text and bytes -----------------------------------------------------------------

# Surrogates are excluded from st.text() by default; a str with a lone surrogate is still a str.
ANY_CHAR = st.one_of(st.characters(), st.characters(categories=["Cs"]), st.sampled_from("\n\t\r\x00\x85\ufeff"))
ANY_TEXT = st.text(ANY_CHAR, max_size=300)


@fuzz(300)
@given(ANY_TEXT)
@example("")
@example("\ufeff")
@example("name: \ud800\n")
def test_spec_arbitrary_text(text):
    spec_clean(text)


@fuzz(300)
@given(st.binary(max_size=300))
@example(b"\xff\xfe")
@example(b"\xef\xbb\xbfname: a\n")
def test_spec_arbitrary_bytes(data):
    spec_clean(data)


@fuzz(300)
@given(ANY_TEXT)
@example("")
@example("<robot/>")
def test_urdf_arbitrary_text(text):
    urdf_clean(text)


@fuzz(300)
@given(st.binary(max_size=300))
@example(b"<robot/>")
@example(b"\xff\xfe<\x00r\x00o\x00b\x00o\x00t\x00/\x00>\x00")
def test_urdf_arbitrary_bytes(data):
    urdf_clean(data)


YAML_TOKENS = [
    "name: ", "convention: ", "gravity: ", "parameters: ", "links: ", "strict: ", "urdf: ", "base: ",
    "tip: ", "lock: ", "joint: ", "mass: ", "com: ", "inertia: ", "xx: ", "yy: ", "zz: ", "xy: ",
    "alpha: ", "a: ", "d: ", "theta: ", "revolute", "prismatic", "standard", "modified", "arm", "m1",
    "\n", "\n  ", "\n  - ", "- ", "{", "}", "[", "]", ", ", ": ", "'", '"', "#", "&a ", "*a", "? ",
    "!!set ", "!!binary ", "!!omap ", "!!pairs ", "!!str ", "!!int ", "!!float ", "!!timestamp ",
    "!!python/object:os.system ", "<<: ", "|\n", ">\n", "---\n", "...\n", "%YAML 1.1\n", "%TAG ! x\n",
    "!!bool ", "!!null ", "!!map ", "!!seq ",
    "0", "1", "-1", "1e999", ".nan", ".inf", "-.inf", "0x1f", "0o17", "1_000", "2001-12-14", "2001-02-30", "~", "null",
    "yes", "no", "true", "90 deg", "-pi/2", "sqrt(-1)", "1/0", "m1*2", "\t", "\\", "\x85", "\u2028",
]


@fuzz(300)
@given(st.lists(st.one_of(st.sampled_from(YAML_TOKENS), st.text(ANY_CHAR, max_size=3)), max_size=40).map("".join))
def test_spec_yaml_token_soup(text):
    spec_clean(text)


YAML_TAGS = [
    "!!int", "!!float", "!!bool", "!!null", "!!str", "!!timestamp", "!!binary", "!!set", "!!omap", "!!pairs",
    "!!seq", "!!map", "!!merge", "!!value", "!<tag:yaml.org,2002:int>", "!local", "!!python/name:os.system", "",
]
TAGGED_VALUES = st.one_of(
    st.sampled_from(["", "x", "0x", "0b", "0o", "_", "-", ".", "~", "1:2", "1.5", "2001-12-14", "2001-02-30",
                     "2001-1-1 25:00:00", "[1]", "[]", "{a: 1}", "{}", "[[a, 1]]", "[{a: 1}]", "aGVsbG8=", "yes"]),
    st.text("0123456789-:._xbeE+ Ttz", max_size=14),
)


@fuzz(300)
@given(st.sampled_from(YAML_TAGS), TAGGED_VALUES,
       st.sampled_from(["{}\n", "name: {}\n", "? {}\n", "links:\n  - {}\n", "parameters: {{m1: {}}}\n",
                        "name: arm\nconvention: standard\nlinks:\n  - {{joint: revolute, mass: {},"
                        " inertia: {{xx: 1, yy: 1, zz: 1}}}}\n", "urdf: r.urdf\nlock: {{j: {}}}\n"]))
def test_spec_yaml_tags(tag, value, template):
    """Explicit YAML tags on values that do not fit them: PyYAML's constructors raise ValueError,
    KeyError, IndexError and others here, which must still come out as SpecError."""
    spec_clean(template.format(f"{tag} {value}".strip()))


XML_TOKENS = [
    '<?xml version="1.0"?>', '<?xml version="1.0" encoding="utf-8"?>', '<?xml version="1.0" encoding="latin-1"?>',
    '<?xml version="1.0" encoding="utf-16"?>', '<?xml version="1.0" encoding="bogus"?>', '<?xml version="2.0"?>',
    "<!DOCTYPE robot>", '<!DOCTYPE r [<!ENTITY e "x">]>', '<!ENTITY e SYSTEM "file:///etc/passwd">', "&e;",
    "&amp;", "&#10;", "&#0;", "&#xD800;", "<![CDATA[x]]>", "<!-- c -->", "<?pi x?>", '<robot name="r">',
    "<robot>", "</robot>", '<link name="a">', '<link name="b">', '<link name="c">', "<link>", "</link>",
    '<link name="a"/>', '<link name="b"/>', '<joint name="j" type="revolute">', '<joint name="k" type="fixed">',
    '<joint name="p" type="prismatic">', '<joint name="f" type="floating">', '<joint name="x" type="weird">',
    "</joint>", '<parent link="a"/>', '<child link="b"/>', '<child link="c"/>', '<parent link="b"/>',
    '<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>', '<axis xyz="1e200 1e200 0"/>', '<origin xyz="0 0 1" rpy="0 0 0"/>',
    '<origin rpy="1.5707963267948966 0 nan"/>', "<inertial>", "</inertial>", '<mass value="1"/>',
    '<mass value="-1"/>', '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>',
    '<inertia ixx="1"/>', '<mimic joint="j" multiplier="2"/>', '<dynamics damping="0.1" friction="x"/>',
    '<xacro:property name="x" value="1"/>', 'xmlns:xacro="http://ros.org/wiki/xacro"', " ", "\n", "<", ">",
    "/>", '"', "=", "\x00", "\ufeff", "é",
]


@fuzz(300)
@given(st.lists(st.one_of(st.sampled_from(XML_TOKENS), st.text(ANY_CHAR, max_size=3)), max_size=40).map("".join),
       st.booleans())
def test_urdf_xml_token_soup(text, as_bytes):
    data = text.encode("utf-8", "surrogatepass") if as_bytes else text
    urdf_clean(data)


# -- 2. structured YAML --------------------------------------------------------------------------

def pick(values: list) -> st.SearchStrategy:
    """sampled_from, with a short repr (some of these values are long)."""
    return st.integers(0, len(values) - 1).map(values.__getitem__)


SPECIAL_NUMBERS = [
    0, -0.0, 1, -1, 2**53 + 1, 10**30, -(10**30), 10**400, 1e308, -1e308, 5e-324, 1e154, 2e154, -2e154,
    float("nan"), float("inf"), float("-inf"), 1.5707963267948966, 3.141592653589793,
]
NUMBER = st.one_of(
    st.integers(-10, 10), st.integers(), st.floats(-10, 10), st.floats(), pick(SPECIAL_NUMBERS)
)
PARAMETER_NAMES = sorted(BASE_SPEC["parameters"])
EXPRESSION_ATOMS = st.sampled_from(
    ["0", "1", "2", "0.5", "1e-3", "1e308", "1e309", "1.", ".5", "pi", "deg", "nope", "_x", "q1", *PARAMETER_NAMES]
)
EXPRESSION = st.recursive(
    EXPRESSION_ATOMS,
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", " ", "**"]), inner).map(" ".join),
        # small exponents only: nested powers of 64 are the separate regression test below
        st.tuples(inner, st.sampled_from(["2", "3", "0.5", "-1", "65", "1e3", "m1", "pi", "(1/2)"]))
        .map(lambda pair: f"({pair[0]})**{pair[1]}"),
        st.tuples(st.sampled_from(["sqrt", "sin", "cos", "exp", "log", "__import__"]), inner)
        .map(lambda pair: f"{pair[0]}({pair[1]})"),
        inner.map(lambda s: f"-{s}"),
        inner.map(lambda s: f"{s} deg"),
        inner.map(lambda s: f"({s})"),
        inner.map(lambda s: f"({s}"),
    ),
    max_leaves=6,
)
ODD_STRINGS = pick([
    "", " ", "revolute", "prismatic", "continuous", "fixed", "standard", "modified", "90 deg", "m1*2",
    "-h1/2", "1/0", "sqrt(-1)", "2 +* 3", "__import__('os')", "(" * 60 + "1" + ")" * 60, "1+" * 40 + "1",
    "1+" * 501 + "1",
    "class", "pi", "deg", "sqrt", "q1", "q1_dot", "2arm", "a-b", "arm", "robot.urdf", "../robot.urdf",
    "/etc/passwd", "https://x/robot.urdf", "robot.xml", "é", "\x85", "\u2028",
])
KEY_NAMES = sorted({
    "name", "convention", "gravity", "parameters", "links", "strict", "urdf", "base", "tip", "lock",
    "joint", "a", "alpha", "d", "theta", "mass", "com", "inertia", "xx", "yy", "zz", "xy", "xz", "yz",
    *PARAMETER_NAMES,
})
KEY = st.one_of(st.sampled_from(KEY_NAMES), st.sampled_from(KEY_NAMES).map(str.upper), st.text(max_size=8))
SCALAR = st.one_of(NUMBER, EXPRESSION, ODD_STRINGS, st.text(max_size=12), st.booleans(), st.none())
JUNK = st.recursive(
    SCALAR,
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(KEY, inner, max_size=4)),
    max_leaves=8,
)
# values of roughly the right shape: what the validator sees most of the time
VECTOR = st.lists(st.one_of(NUMBER, EXPRESSION, SCALAR), min_size=0, max_size=5)
INERTIA = st.dictionaries(st.sampled_from(["xx", "yy", "zz", "xy", "xz", "yz"]), st.one_of(NUMBER, EXPRESSION, SCALAR),
                          max_size=6)
SHAPED = st.one_of(SCALAR, VECTOR, INERTIA, JUNK)
PLACEMENT = st.fixed_dictionaries({}, optional={"xyz": VECTOR, "rpy": VECTOR, "bogus": SCALAR})
FLOATING = st.one_of(st.just("floating"), st.fixed_dictionaries(
    {"floating": st.one_of(st.just(True), SCALAR)},
    optional={"mass": st.one_of(NUMBER, EXPRESSION, SCALAR), "com": st.one_of(VECTOR, JUNK), "xyz": VECTOR,
              "inertia": st.one_of(st.fixed_dictionaries({"xx": NUMBER, "yy": NUMBER, "zz": NUMBER}), JUNK)}))
"""A floating base in a spec of DH rows: ``base: floating``, or its body, good and bad."""


def _slots(node: Any, trail: tuple = ()) -> list[tuple[Any, Any, tuple]]:
    """(container, key, trail) of every value in the document, depth first."""
    found = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, value in items:
        found.append((node, key, trail + (key,)))
        found += _slots(value, trail + (key,))
    return found


def _containers(node: Any) -> list[Any]:
    found = [node] if isinstance(node, (dict, list)) else []
    items = node.values() if isinstance(node, dict) else node if isinstance(node, list) else ()
    for value in items:
        found += _containers(value)
    return found


@st.composite
def mutated_spec(draw, base: dict = BASE_SPEC) -> dict:
    """The example spec with one or two fields replaced, deleted, added or resized."""
    document = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 2))):
        operation = draw(st.sampled_from(["replace", "replace", "replace", "delete", "add", "resize"]))
        if operation in ("replace", "delete"):
            slots = _slots(document)
            container, key, _ = draw(st.sampled_from(slots))
            if operation == "replace":
                container[key] = draw(SHAPED)
            else:
                del container[key]
        elif operation == "add":
            container = draw(st.sampled_from(_containers(document)))
            if isinstance(container, dict):
                container[draw(KEY)] = draw(SHAPED)
            else:
                container.insert(draw(st.integers(0, len(container))), draw(SHAPED))
        else:
            lists = [c for c in _containers(document) if isinstance(c, list)]
            if lists:
                target = draw(st.sampled_from(lists))
                size = draw(st.sampled_from([0, 1, 2, 4, 31]))
                target[:] = (target * 31)[:size] if target else []
    return document


def dump(document: Any, flow: bool) -> str:
    return yaml.safe_dump(document, default_flow_style=flow, sort_keys=False, allow_unicode=True)


@fuzz(300)
@given(mutated_spec(), st.booleans())
def test_spec_mutated_document(document, flow):
    spec_clean(dump(document, flow))


def _link_row() -> st.SearchStrategy[dict]:
    good = st.fixed_dictionaries(
        {"joint": st.sampled_from(["revolute", "prismatic"]), "mass": st.sampled_from([0, 1, 2.5, "m1"]),
         "inertia": st.just({"xx": 1, "yy": 1, "zz": 1})},
        optional={"name": st.sampled_from(["q1", "q2", "j", "theta1", "class", "m1", "2x"]),
                  "a": SCALAR, "alpha": SCALAR, "d": SCALAR, "theta": SCALAR, "com": VECTOR, "bogus": JUNK,
                  "friction": st.one_of(st.fixed_dictionaries({}, optional={"viscous": SCALAR, "coulomb": st.one_of(
                      SCALAR, VECTOR, st.lists(st.one_of(NUMBER, EXPRESSION), min_size=2, max_size=2))}), JUNK),
                  "motor": st.one_of(st.fixed_dictionaries({"inertia": SCALAR, "gear_ratio": SCALAR}), JUNK)},
    )
    # at most one of the required keys replaced, so that most rows get past them
    override = st.one_of(st.just({}), st.fixed_dictionaries({}, optional={
        "joint": SCALAR, "mass": SCALAR, "inertia": st.one_of(INERTIA, JUNK)}))
    row = st.tuples(good, override).map(lambda pair: {**pair[0], **pair[1]})
    return st.one_of(row, row, JUNK)


SPEC_FROM_SCRATCH = st.fixed_dictionaries(
    {},
    optional={
        "name": st.one_of(st.sampled_from(["arm", "rrp", "r2d2"]), SCALAR),
        "convention": st.one_of(st.sampled_from(["standard", "modified"]), SCALAR),
        "gravity": st.one_of(st.just([0, 0, -9.81]), VECTOR, JUNK),
        "parameters": st.one_of(st.dictionaries(st.sampled_from(PARAMETER_NAMES + ["pi", "q1", "x y"]), SCALAR,
                                                max_size=5), JUNK),
        "links": st.one_of(st.lists(_link_row(), max_size=4), st.lists(_link_row(), min_size=30, max_size=32), JUNK),
        "strict": st.one_of(st.booleans(), SCALAR),
        "base": st.one_of(PLACEMENT, FLOATING, JUNK),
        "tool": st.one_of(PLACEMENT, JUNK),
        "frames": st.one_of(st.lists(st.one_of(st.fixed_dictionaries(
            {"name": st.one_of(st.sampled_from(["tip", "camera", "q1", "2x"]), SCALAR),
             "link": st.one_of(st.sampled_from(["q1", "q2", "j", "theta1", "base"]), SCALAR)},
            optional={"xyz": st.one_of(VECTOR, JUNK), "rpy": st.one_of(VECTOR, JUNK), "bogus": JUNK}), JUNK),
            max_size=3), JUNK),
    },
).flatmap(lambda doc: st.one_of(st.just(doc), st.dictionaries(KEY, JUNK, max_size=2).map(lambda extra: {**doc, **extra})))


@fuzz(200)
@given(st.one_of(SPEC_FROM_SCRATCH, SPEC_FROM_SCRATCH, JUNK), st.booleans())
def test_spec_document_from_scratch(document, flow):
    spec_clean(dump(document, flow))


URDF_REFERENCE = st.fixed_dictionaries(
    {"urdf": st.one_of(st.sampled_from(["robot.urdf", "arms/panda.urdf", "robot.xml", "robot.urdf.xacro"]), SCALAR,
                       JUNK)},
    optional={
        "name": st.one_of(st.sampled_from(["panda", "class"]), SCALAR),
        "base": st.one_of(st.sampled_from(["world", "base_link"]), SCALAR, JUNK),
        "tip": st.one_of(st.sampled_from(["tool0", "hand"]), SCALAR, JUNK),
        "lock": st.one_of(st.dictionaries(st.one_of(st.sampled_from(["finger", "j1"]), KEY),
                                          st.one_of(NUMBER, EXPRESSION, SCALAR), max_size=3), JUNK),
        "gravity": st.one_of(VECTOR, JUNK),
        "strict": st.one_of(st.booleans(), SCALAR),
        "convention": SCALAR,
        "xacro_args": st.one_of(st.dictionaries(st.one_of(st.sampled_from(["length", "prefix"]), KEY),
                                                st.one_of(NUMBER, st.booleans(), SCALAR), max_size=3), JUNK),
        "frames": st.one_of(st.lists(st.one_of(st.sampled_from(["tool0", "hand"]), SCALAR), max_size=3), JUNK),
        "floating_base": st.one_of(st.booleans(), SCALAR),
    },
)


@fuzz(200)
@given(URDF_REFERENCE, st.booleans())
def test_spec_urdf_reference_document(document, flow):
    spec_clean(dump(document, flow))


# -- 3. structured URDF --------------------------------------------------------------------------

LINKS = ["base", "l1", "l2", "l3", "l4", "tool"]
ODD_NAMES = ["", " ", "base ", "a b", "x&y", "<l>", "é", "line\nbreak", "tab\there", "q1_dot"]
NUMBER_TEXT = st.one_of(
    st.integers(-3, 3).map(str),
    st.floats(-4, 4).map(repr),
    st.floats().map(repr),
    st.sampled_from([
        "0", "-0", "1", "0.5", "1.5707963267948966", "-1.5707963267948966", "3.141592653589793", "4.71238898038469",
        "1e308", "-1e308", "1e200", "2e154", "-2e154", "1e-170", "5e-324", "1e400", "nan", "inf", "-inf", "0x10",
        "1_0", "+.5", "5.", ".", "", "1,0", "\u0661\u0662", "abc", "1e", "--1",
    ]),
)
SMALL = st.floats(-2, 2).map(lambda v: repr(round(v, 3)))
ANGLES = st.sampled_from(["0", "1.5707963267948966", "-1.5707963267948966", "3.141592653589793", "0.3"])
AXES = st.sampled_from(["0 0 1", "1 0 0", "0 -1 0", "0.6 0.8 0", "1 1 1", "0 0 1e-5", "0.0 0.0 1.0",
                        "0 -1 6.123233995736766e-17", "1e-12 0 1", "0 0 0"])  # round-off; zero (fine on a fixed joint)


JUNK_RATES = [0, 0, 0, 3, 8, 15]


def _weighted(draw, good: st.SearchStrategy, bad: st.SearchStrategy, junk: int):
    """A draw from ``good``, or from ``bad`` with a probability of about ``junk`` percent."""
    if junk and draw(st.integers(0, 99)) < junk:
        return draw(bad)
    return draw(good)


@st.composite
def number_list(draw, count: int, junk: int, good: st.SearchStrategy[str] = SMALL) -> str:
    """``count`` numbers as URDF writes them; with ``junk``, sometimes a wrong count, number or separator."""
    size = _weighted(draw, st.just(count), st.integers(0, count + 1), junk)
    parts = [_weighted(draw, good, NUMBER_TEXT, junk) for _ in range(size)]
    separator = _weighted(draw, st.sampled_from([" ", "  ", "\t"]), st.sampled_from([",", "&#10;", " , "]), junk)
    return separator.join(parts)


def attr(key: str, value: str | None) -> str:
    """key="value" with the value escaped, except for character references we put in on purpose."""
    if value is None:
        return ""
    return f" {key}=" + quoteattr(value).replace("&amp;#10;", "&#10;")


@st.composite
def origin(draw, junk: int) -> str:
    if not draw(st.booleans()):
        return ""
    xyz = draw(st.one_of(st.none(), number_list(3, junk)))
    rpy = draw(st.one_of(st.none(), number_list(3, junk, ANGLES)))
    return f"<origin{attr('xyz', xyz)}{attr('rpy', rpy)}/>"


@st.composite
def inertial(draw, junk: int) -> str:
    if draw(st.integers(0, 9)) < 3:
        return ""
    parts = [draw(origin(junk))]
    if _weighted(draw, st.just(True), st.booleans(), junk):
        mass = _weighted(draw, st.floats(0, 5).map(repr), NUMBER_TEXT, junk)
        parts.append(f"<mass{attr('value', mass)}/>")
    if _weighted(draw, st.just(True), st.booleans(), junk):
        moment = draw(st.floats(0, 1).map(repr))  # a physical tensor, so that many chains come out valid
        off = draw(st.sampled_from(["0", "0", "1e-18", "-3e-35"]))  # round-off, read as 0
        good = {"ixx": moment, "iyy": moment, "izz": moment, "ixy": off, "ixz": "0", "iyz": off}
        entries = _weighted(draw, st.just(good), st.fixed_dictionaries({key: NUMBER_TEXT for key in good}), junk)
        keys = _weighted(draw, st.just(sorted(entries)), st.sets(st.sampled_from(sorted(entries))), junk // 2)
        parts.append("<inertia" + "".join(attr(key, entries[key]) for key in sorted(keys)) + "/>")
    return "<inertial>" + "".join(draw(st.permutations(parts))) + "</inertial>"


GOOD_JOINT_TYPES = st.sampled_from(["revolute", "prismatic", "continuous", "revolute", "prismatic", "fixed"])
BAD_JOINT_TYPES = st.sampled_from(["floating", "planar", "ball", "", "REVOLUTE", " revolute "])


@st.composite
def joint(draw, name: str | None, parent: str | None, child: str | None, joints: list[str], junk: int) -> str:
    kind = _weighted(draw, GOOD_JOINT_TYPES, BAD_JOINT_TYPES, junk)
    parts = []
    if parent is not None:
        parts.append(f"<parent{attr('link', parent)}/>")
    if child is not None:
        parts.append(f"<child{attr('link', child)}/>")
    parts.append(draw(origin(junk)))
    if draw(st.booleans()):
        parts.append(f"<axis{attr('xyz', _weighted(draw, AXES, number_list(3, 100), junk))}/>")
    if draw(st.integers(0, 4)) == 0:
        value = _weighted(draw, st.sampled_from(["0", "0.1"]), st.one_of(st.none(), NUMBER_TEXT), junk)
        parts.append(f"<dynamics{attr('damping', value)}{attr('friction', draw(st.sampled_from([None, '0.2'])))}/>")
    if draw(st.integers(0, 15)) == 3:  # not 0: hypothesis draws the bounds often
        leader = _weighted(draw, st.sampled_from(joints or ["j1"]), st.sampled_from(["ghost", ""]), junk)
        multiplier = _weighted(draw, st.sampled_from([None, "1", "-2", "0.5"]), NUMBER_TEXT, junk)
        offset = _weighted(draw, st.sampled_from([None, "0", "0.1"]), NUMBER_TEXT, junk)
        parts.append(f"<mimic{attr('joint', leader)}{attr('multiplier', multiplier)}{attr('offset', offset)}/>")
    if draw(st.integers(0, 4)) == 0:
        parts.append('<limit lower="-1" upper="1" effort="1" velocity="1"/>')
    return f"<joint{attr('name', name)}{attr('type', kind)}>" + "".join(draw(st.permutations(parts))) + "</joint>"


@st.composite
def urdf_robot(draw) -> tuple[str, dict]:
    """A random tree of links and joints with random base/tip/lock choices.  Each example has a junk
    rate: 0 (a well-formed tree, about half the examples) up to 15 percent of the choices broken."""
    junk = draw(st.sampled_from(JUNK_RATES))
    count = draw(st.integers(1 if junk else 2, 6))
    names = [_weighted(draw, st.just(LINKS[i]), st.one_of(st.sampled_from(LINKS + ODD_NAMES), st.none()), junk)
             for i in range(count)]
    elements = [f"<link{attr('name', name)}>{draw(inertial(junk))}</link>" for name in names]
    joint_names: list[str] = []
    for i in range(1, count):
        joint_name = _weighted(draw, st.just(f"j{i}"), st.one_of(st.sampled_from(["j1", "j2", *ODD_NAMES]), st.none()),
                               junk)
        parent = _weighted(draw, st.sampled_from([names[i - 1]] * 6 + names[:i]),  # mostly a chain, sometimes a tree
                           st.one_of(st.sampled_from(LINKS + ["ghost"]), st.none()), junk)
        child = _weighted(draw, st.just(names[i]), st.one_of(st.sampled_from(LINKS), st.none()), junk)
        elements.append(draw(joint(joint_name, parent, child, joint_names, junk)))
        joint_names.append(joint_name or "")
    if junk:  # stray joints: cycles, second parents, unknown links
        for _ in range(draw(st.sampled_from([0, 0, 1, 2]))):
            elements.append(draw(joint(draw(st.sampled_from(["jx", "j1", *ODD_NAMES])), draw(st.sampled_from(LINKS)),
                                       draw(st.sampled_from(LINKS)), joint_names, junk)))
    extras = ['<material name="m"/>', '<transmission name="t"><joint name="j1"/></transmission>',
              "<gazebo reference='l1'/>", "<!-- comment -->", "text", "<link>"[:6 if junk else 0] + '<link name="l9"/>']
    elements += draw(st.lists(st.sampled_from(extras[:-1] if not junk else extras), max_size=2))
    if draw(st.booleans()):
        elements = draw(st.permutations(elements))
    robot_name = draw(st.sampled_from([None, "arm", "2arm", "class", "", "a b"]))
    text = f"<robot{attr('name', robot_name)}>" + "\n".join(elements) + "</robot>"
    if draw(st.booleans()):
        text = '<?xml version="1.0"?>\n' + text
    known = [n for n in names if n]
    choices: dict[str, Any] = {}
    if draw(st.integers(0, 3)) == 0:
        choices["base"] = draw(st.sampled_from(known[:2] * 3 + known + ["ghost"]))
    if draw(st.integers(0, 2)) == 0:
        choices["tip"] = draw(st.sampled_from(known[-2:] * 3 + known + ["ghost"]))
    if draw(st.integers(0, 3)) == 0:
        choices["lock"] = draw(st.dictionaries(st.sampled_from([n for n in joint_names if n] + ["ghost"]),
                                               st.one_of(st.floats(-3, 3), st.sampled_from([0.0, 1.5707963267948966])),
                                               max_size=2))
    if draw(st.integers(0, 5)) == 0:
        choices["strict"] = True
    if draw(st.integers(0, 4)) == 0:
        choices["floating_base"] = True
    if draw(st.integers(0, 5)) == 0:
        choices["gravity"] = (0.0, 0.0, draw(st.floats(-20, 20)))
    return text, choices


@fuzz(300)
@given(urdf_robot(), st.booleans())
def test_urdf_random_tree(robot, as_bytes):
    text, choices = robot
    urdf_clean(text.encode("utf-8") if as_bytes else text, **choices)


@pytest.mark.slow
def test_urdf_random_tree_reaches_models():
    """The tree strategy is useful only if a good share of its examples make it to a chain."""
    outcomes = []

    @fuzz(300)
    @given(urdf_robot())
    def collect(robot):
        try:
            outcomes.append(parse_urdf(robot[0], URDF_SOURCE, **robot[1]) is not None)
        except Exception:  # noqa: BLE001 - crashes are test_urdf_random_tree's business
            outcomes.append(False)

    collect()
    assert sum(outcomes) >= len(outcomes) // 5, f"only {sum(outcomes)} of {len(outcomes)} trees gave a chain"


# -- 4. mutations of the example files -----------------------------------------------------------

MUTATION_CHARS = st.one_of(st.sampled_from(list(":-[]{},'\"#&*!|>%@` \n\t<>/=?.0123456789e")), ANY_CHAR)


@st.composite
def mutated_text(draw, names: tuple[str, ...]) -> str:
    """One of the example files ``names`` with one to three characters or lines deleted, duplicated,
    swapped or replaced."""
    text = {**YAML_FILES, **URDF_FILES}[draw(st.sampled_from(names))]
    for _ in range(draw(st.integers(1, 3))):
        lines = text.splitlines(keepends=True)
        operation = draw(st.sampled_from(["delete char", "duplicate char", "replace char", "insert char",
                                          "delete line", "duplicate line", "swap lines", "replace line", "truncate"]))
        if not text:
            break
        if operation.endswith("char"):
            i = draw(st.integers(0, len(text) - 1))
            if operation == "delete char":
                text = text[:i] + text[i + 1:]
            elif operation == "duplicate char":
                text = text[:i] + text[i] + text[i:]
            elif operation == "replace char":
                text = text[:i] + draw(MUTATION_CHARS) + text[i + 1:]
            else:
                text = text[:i] + draw(MUTATION_CHARS) + text[i:]
        elif operation == "truncate":
            text = text[:draw(st.integers(0, len(text)))]
        else:
            i = draw(st.integers(0, len(lines) - 1))
            if operation == "delete line":
                del lines[i]
            elif operation == "duplicate line":
                lines.insert(i, lines[i])
            elif operation == "swap lines":
                j = draw(st.integers(0, len(lines) - 1))
                lines[i], lines[j] = lines[j], lines[i]
            else:
                lines[i] = draw(st.text(MUTATION_CHARS, max_size=30)) + "\n"
            text = "".join(lines)
    return text


@fuzz(250)
@given(st.one_of(mutated_text(("rrp.yaml",)), mutated_text(tuple(YAML_FILES))))
def test_spec_example_file_mutations(text):
    spec_clean(text)


URDF_NAMES = {name: sorted(set(re.findall(r'name="([^"]+)"', text))) for name, text in URDF_FILES.items()}


@pytest.mark.skipif(not URDF_FILES, reason="no examples/*.urdf")
@fuzz(250)
@given(st.data())
def test_urdf_example_file_mutations(data):
    file = data.draw(st.sampled_from(sorted(URDF_FILES)))
    text = data.draw(mutated_text((file,)))
    names = URDF_NAMES[file] + ["ghost"]
    choices = data.draw(st.fixed_dictionaries({}, optional={
        "base": st.sampled_from(names), "tip": st.sampled_from(names),
        "lock": st.dictionaries(st.sampled_from(names), st.floats(-3, 3), max_size=2), "strict": st.booleans()}))
    urdf_clean(text.encode("utf-8", "surrogatepass") if data.draw(st.booleans()) else text, **choices)


@pytest.mark.parametrize("name", sorted(URDF_FILES))
def test_example_urdf_with_each_tip(name):
    """Every link of the real files as the tip (and the root as the base): a chain or a clean error."""
    for tip in URDF_NAMES[name]:
        urdf_clean(URDF_FILES[name], tip=tip)
        urdf_clean(URDF_FILES[name], base=tip)


# -- crashes found by the fuzzers, kept as regression tests -------------------------------------
#
# Each input below made a reader raise something other than a one-line SpecError (or return a
# broken model) when this file was written.  They fail until the reader is fixed.

LINK = "  - {joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1}}\n"
HEAD = "name: arm\nconvention: standard\nlinks:\n"
URDF_TWO_LINKS = ('<robot name="r"><link name="a"/><link name="b">{inertial}</link>'
                  '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>{axis}</joint></robot>')
BIG_INERTIAL = '<inertial><mass value="1"/><inertia ixx="2e154" iyy="-2e154" izz="0" ixy="1" ixz="0" iyz="0"/></inertial>'

MASSIVE = '<inertial><mass value="1e308"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'

SPEC_REGRESSIONS = {
    # int(...) in PyYAML's int constructor: ValueError "Exceeds the limit (4300 digits) for integer string conversion"
    "integer of 4301 digits": "name: " + "1" * 4301 + "\n",
    # _UniqueKeyLoader.construct_mapping: `key in seen` with a set key -> TypeError: unhashable type: 'set'
    "set as mapping key": "? !!set {a: null}\n: 1\n",
    # PyYAML's recursive composer -> RecursionError (from about 490 levels on)
    "deeply nested flow sequence": "[" * 1000 + "]" * 1000 + "\n",
    "deeply nested flow mapping": "{a: " * 1000 + "1" + "}" * 1000 + "\n",
    # spec.check_inertia -> _symmetric_eigenvalues: (a - q) ** 2 -> OverflowError (34, 'Numerical result out of range')
    "inertia entries near 1e154": HEAD + "  - {joint: revolute, mass: 1, inertia: {xx: 2.0e+154, yy: -2.0e+154, zz: 0, xy: 1}}\n",
    # expressions._Parser.unary recurses once per sign -> RecursionError (999 signs fit the 1000-character limit)
    "999 unary minus signs": HEAD + LINK.replace("mass: 1", "mass: '" + "-" * 999 + "1'"),
    # messages that are not one line: the raw key (or parameter or lock name) is put into the message
    "newline in an unknown top-level key": '"a\\nb": 1\n',
    "newline in an unknown link key": HEAD + '  - {joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1}, "m\\nass": 1}\n',
    "newline in a parameter name": 'parameters: {"a\\nb": 1}\n' + HEAD + LINK,
    "newline in a lock name": 'urdf: robot.urdf\nlock: {"a\\nb": x}\n',
    "carriage return in an unknown key": '"a\\rb": 1\n',
    # PyYAML constructors raise plain Python errors, which parse_spec does not catch:
    "implicit timestamp that is no date": "name: 2024-13-01\n",  # ValueError: month must be in 1..12
    "!!timestamp on a word": "name: !!timestamp x\n",  # AttributeError: 'NoneType' object has no attribute 'groupdict'
    "!!float on a word": "name: !!float base\n",  # ValueError: could not convert string to float: 'base'
    "!!int on an underscore": "name: !!int _\n",  # IndexError: string index out of range
    "!!int on 0x": "name: !!int 0x\n",  # ValueError: invalid literal for int() with base 16: ''
    "!!bool on a word": "name: !!bool x\n",  # KeyError: 'x'
    # _UniqueKeyLoader.construct_mapping iterates node.value without checking it is a MappingNode
    "!!map on a sequence": "!!map [1]\n",  # TypeError: cannot unpack non-iterable ScalarNode object
    "!!set on a scalar": "!!set a\n",  # ValueError: not enough values to unpack (expected 2, got 1)
    # check_inertia: an off-diagonal entry >= ~1e154 makes p2 = inf, the eigenvalues nan/inf, and an
    # indefinite tensor (principal moments -1e154, 1, 1e154) passes as positive semi-definite
    "indefinite inertia with a huge product of inertia": HEAD + "  - {joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1, xy: '1e154'}}\n",
}


@pytest.mark.parametrize("case", sorted(SPEC_REGRESSIONS))
def test_regression_spec(case):
    spec_clean(SPEC_REGRESSIONS[case])


URDF_REGRESSIONS = {
    # spec.check_inertia (shared) -> OverflowError, as in the YAML case
    "inertia entries near 1e154": (URDF_TWO_LINKS.format(inertial=BIG_INERTIAL, axis=""), {}),
    # Reader.document: expat looks the declared encoding up -> LookupError: unknown encoding: bogus
    "unknown XML encoding": (b'<?xml version="1.0" encoding="bogus"?><robot/>', {}),
    # parse_urdf: data.encode("utf-8") of a str with a lone surrogate -> UnicodeEncodeError
    "str with a lone surrogate": ('<robot name="\ud800"/>', {}),
    # link names with a character reference for a newline are joined raw into the message
    "newline in root link names": ('<robot><link name="a&#10;x"/><link name="b"/></robot>', {}),
    "newline in unreached link names": ('<robot><link name="a"/><link name="b&#10;1"/><link name="c"/>'
                                        '<joint name="k" type="fixed"><parent link="b&#10;1"/><child link="c"/></joint>'
                                        '<joint name="l" type="fixed"><parent link="c"/><child link="b&#10;1"/></joint>'
                                        "</robot>", {}),
    # check_inertia, as in the YAML case: an indefinite tensor is accepted
    "indefinite inertia with a huge product of inertia": (URDF_TWO_LINKS.format(
        inertial='<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="1e154" ixz="0" iyz="0"/></inertial>',
        axis=""), {}),
    # merging bodies (sympy Floats, unbounded exponent): each value finite, the merged mass 2e308 is not a double
    "merged mass beyond the double range": (
        '<robot><link name="a"/><link name="b">' + MASSIVE + '</link><link name="c">' + MASSIVE + "</link>"
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>'
        '<joint name="f" type="fixed"><parent link="b"/><child link="c"/></joint></robot>', {}),
    # joint: sum(v * v) overflows to inf, so _unit divides by inf: the model gets the axis (0, 0, 0)
    "axis too long to square": (URDF_TWO_LINKS.format(inertial="", axis='<axis xyz="1e200 1e200 0"/>'), {}),
}


@pytest.mark.parametrize("case", sorted(URDF_REGRESSIONS))
def test_regression_urdf(case):
    data, choices = URDF_REGRESSIONS[case]
    urdf_clean(data, **choices)


def test_regression_spec_nested_powers_finish_quickly():
    """``(((10**64)**64)**64)**64`` (29 characters) is an exact integer of 16.7 million digits: the
    reader takes about 30 s on it, and one more level does not finish.  A spec must be refused fast
    (run in a subprocess, so that the test can stop it)."""
    text = HEAD + LINK.replace("mass: 1", "mass: '(((10**64)**64)**64)**64'")
    program = ("import sys\nfrom rrpgen.frontends.spec import parse_spec, SpecError\n"
               "try:\n    parse_spec(sys.stdin.read())\nexcept SpecError:\n    pass\n")
    try:
        done = subprocess.run([sys.executable, "-c", program], input=text, text=True, timeout=10, cwd=ROOT,
                              capture_output=True)
    except subprocess.TimeoutExpired:
        pytest.fail("parse_spec took more than 10 s on a 29-character expression")
    assert done.returncode == 0, done.stderr[-2000:]
