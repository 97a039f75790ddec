"""The spec boundary: what it accepts, and a one-line error naming the key for everything else."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from support import ROOT, assert_refused

import rrpgen
from rrpgen.cli import main
from rrpgen.frontends.expressions import ExpressionError, parse_expression
from rrpgen.frontends.spec import SpecError, load_spec, parse_spec

GOOD = (ROOT / "examples" / "rrp.yaml").read_text()

LINK = "  - {joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1}}\n"
HEAD = "name: arm\nconvention: standard\nlinks:\n"


def spec_with(**changes: str) -> str:
    """A small valid spec with some of its text replaced."""
    text = HEAD + LINK + LINK
    for old, new in changes.items():
        text = text.replace(old.replace("_", " "), new)
    return text


BAD = {
    "syntax": ("name: [arm\n", "YAML syntax error at line"),
    "empty file": ("", "spec is empty"),
    "not a mapping": ("- 1\n- 2\n", "spec: expected a mapping"),
    "misspelt top key": (HEAD.replace("convention", "convnetion") + LINK, "convnetion: unknown key; did you mean 'convention'?"),
    "unknown link key": (HEAD + "  - {joint: revolute, mas: 1, inertia: {xx: 1, yy: 1, zz: 1}}\n", "links[0].mas: unknown key; did you mean 'mass'?"),
    "missing key": ("name: arm\nlinks:\n" + LINK, "convention: required key is missing"),
    "missing inertia": (HEAD + "  - {joint: revolute, mass: 1}\n", "links[0].inertia: required key is missing"),
    "duplicate key": ("name: a\nname: b\nconvention: standard\nlinks:\n" + LINK, "duplicate key 'name'"),
    "bad name": (HEAD.replace("name: arm", "name: 2arm") + LINK, "name: expected an identifier"),
    "keyword name": (HEAD.replace("name: arm", "name: class") + LINK, "name: 'class' is a reserved word"),
    "bad joint name": (HEAD + "  - {name: a-b, joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1}}\n", "links[0].name: expected an identifier"),
    "duplicate joint": (HEAD + LINK.replace("{joint", "{name: q, joint") * 2, "links[1].name: joint name 'q' is used twice"),
    "joint type": (HEAD + LINK.replace("revolute", "rotary"), "links[0].joint: expected one of revolute, prismatic, got 'rotary'"),
    "convention": (HEAD.replace("standard", "craig") + LINK, "convention: expected one of standard, modified"),
    "wrong type": (HEAD + LINK.replace("mass: 1", "mass: [1]"), "links[0].mass: expected a number or an expression, got a list"),
    "boolean": (HEAD + LINK.replace("mass: 1", "mass: yes"), "links[0].mass: expected a number or an expression, got True"),
    "vector length": (HEAD + LINK.replace("mass: 1", "mass: 1, com: [0, 0]"), "links[0].com: expected a list of 3 values"),
    "gravity length": ("gravity: [0, -9.81]\n" + HEAD + LINK, "gravity: expected a list of 3 values"),
    "undefined name": (HEAD + LINK.replace("mass: 1", "mass: m9"), "links[0].mass: invalid expression 'm9': unknown name 'm9'"),
    "bad expression": (HEAD + LINK.replace("mass: 1", "mass: '2 +* 3'"), "links[0].mass: invalid expression '2 +* 3'"),
    "code in expression": (HEAD + LINK.replace("mass: 1", "mass: \"__import__('os')\""), "links[0].mass: invalid expression"),
    "infinite": (HEAD + LINK.replace("mass: 1", "mass: .inf"), "links[0].mass: expected a finite real value"),
    "nan": (HEAD + LINK.replace("xx: 1", "xx: .nan"), "links[0].inertia.xx: expected a finite real value"),
    "overflow": (HEAD + LINK.replace("mass: 1", "mass: 1e999"), "links[0].mass: expected a finite real value"),
    "complex": (HEAD + LINK.replace("mass: 1", "mass: 'sqrt(-1)'"), "links[0].mass: expected a finite real value"),
    "division by zero": (HEAD + LINK.replace("mass: 1", "mass: '1/0'"), "division by zero"),
    "negative mass": (HEAD + LINK.replace("mass: 1", "mass: -2"), "links[0].mass: expected a mass >= 0, got -2"),
    "indefinite inertia": (HEAD + LINK.replace("xx: 1, yy: 1, zz: 1", "xx: 1, yy: 1, zz: 1, xy: 2"), "links[0].inertia: expected a positive semi-definite"),
    "negative moment": (HEAD + LINK.replace("xx: 1, yy: 1, zz: 1", "xx: -1, yy: 1, zz: 1"), "links[0].inertia: expected a positive semi-definite"),
    "triangle inequality under strict": ("strict: true\n" + HEAD + LINK.replace("xx: 1, yy: 1, zz: 1", "xx: 1, yy: 1, zz: 3"),
                                         "break the triangle inequality (each must be at most the sum of the other two): no rigid body has them; refused under strict"),
    "strict not a flag": ("strict: 1\n" + HEAD + LINK, "strict: expected true or false, got 1"),
    "urdf path not a string": ("urdf: [a]\n", "urdf: expected the path of a URDF file"),
    "urdf url": ("urdf: 'https://example.com/robot.urdf'\n", "urdf: expected a relative path (no URL, no absolute path)"),
    "urdf absolute": ("urdf: /etc/passwd\n", "urdf: expected a relative path"),
    "urdf unknown key": ("urdf: robot.urdf\nconvention: standard\n", "convention: unknown key"),
    "urdf lock not a mapping": ("urdf: robot.urdf\nlock: [a]\n", "lock: expected a mapping of joint names to values"),
    "urdf lock value": ("urdf: robot.urdf\nlock: {finger: 'x'}\n", "lock.finger: invalid expression 'x'"),
    "urdf missing file": ("urdf: none.urdf\n", "none.urdf: cannot read"),
    "urdf wrong suffix": ("urdf: robot.txt\n", "urdf: expected a .urdf, .xml or .xacro file"),
    "empty chain": ("name: arm\nconvention: standard\nlinks: []\n", "links: expected a non-empty list"),
    "parameter cycle": ("parameters: {a: b, b: 1}\n" + HEAD + LINK, "parameters.a: invalid expression 'b': unknown name 'b'"),
    "parameter clash": ("parameters: {q1: 1}\n" + HEAD + LINK, "links[0].name: 'q1' (this joint's variable or rate) is also a parameter name"),
    "rate clash": ("parameters: {q1_dot: 1}\n" + HEAD + LINK, "links[0].name: 'q1_dot' (this joint's variable or rate) is also a parameter name"),
    "reserved parameter": ("parameters: {pi: 3}\n" + HEAD + LINK, "parameters.pi: 'pi' is a reserved word"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_spec_is_one_line_and_writes_nothing(case, tmp_path, capsys):
    text, expected = BAD[case]
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    assert_refused(capsys, spec, expected, source=tmp_path if "missing file" in case else spec)


def test_non_utf8_bytes(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_bytes(b"name: caf\xe9\n")
    assert main(["build", str(spec)]) == 1
    assert "not UTF-8 text" in capsys.readouterr().err


def test_missing_file(tmp_path, capsys):
    assert main(["build", str(tmp_path / "none.yaml")]) == 1
    assert "none.yaml: cannot read (No such file" in capsys.readouterr().err


def test_debug_shows_the_traceback(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text(HEAD.replace("standard", "craig") + LINK)
    with pytest.raises(SpecError):
        main(["build", str(spec), "--debug"])


def test_the_example_is_accepted_with_exact_angles():
    spec = load_spec(ROOT / "examples" / "rrp.yaml")
    assert spec.joint_names == ("theta1", "theta2", "d3")
    assert spec.links[1].alpha == sympy.pi / 2 and spec.links[2].alpha == -sympy.pi / 2
    assert [link.joint for link in spec.links] == ["revolute", "revolute", "prismatic"]
    values = dict(spec.parameters)
    assert values[sympy.Symbol("h1", real=True)] == sympy.Float(0.4)


def test_defaults():
    spec = parse_spec(HEAD + LINK + LINK)
    assert spec.joint_names == ("q1", "q2")
    assert spec.gravity == (0, 0, sympy.Float(-9.81))
    assert spec.links[0].com == (0, 0, 0) and spec.links[0].inertia[3:] == (0, 0, 0)


def test_links_are_counted_up_to_64():
    assert len(parse_spec(HEAD + LINK * 64).links) == 64
    with pytest.raises(SpecError, match=r"^<spec>: links: at most 64 links are supported, got 65$"):
        parse_spec(HEAD + LINK * 65)


@pytest.mark.parametrize("text, value", [
    ("90 deg", sympy.pi / 2), ("-90deg", -sympy.pi / 2), ("pi/2", sympy.pi / 2), ("2**3", 8), ("-2**2", -4),
    ("sqrt(4)", 2), ("cos(pi)", -1), ("(1 + 2) * 3", 9), ("1e-3", sympy.Float(0.001)), (".5", sympy.Float(0.5)),
    ("a*b - a/b", sympy.Symbol("a") * sympy.Symbol("b") - sympy.Symbol("a") / sympy.Symbol("b")),
])
def test_expressions(text, value):
    names = {"a": sympy.Symbol("a"), "b": sympy.Symbol("b")}
    assert sympy.simplify(parse_expression(text, names) - value) == 0


@pytest.mark.parametrize("text", [
    "", "1 +", "(1", "1)", "a.b", "__import__('os').system('true')", "lambda: 1", "x[0]", "2 ** a", "1; 2",
    "exp(1)", "9" * 1001, "2**1000",
])
def test_expressions_rejected(text):
    with pytest.raises(ExpressionError):
        parse_expression(text, {"a": sympy.Symbol("a")})


PUBLISHED = {
    "massless link": (LINK.replace("mass: 1", "mass: 0"), None),
    "zero inertia": (LINK.replace("xx: 1, yy: 1, zz: 1", "xx: 0, yy: 0, zz: 0"), None),
    "thin rod": (LINK.replace("xx: 1, yy: 1, zz: 1", "xx: 1, yy: 1, zz: 0"), None),
    "triangle inequality": (LINK.replace("xx: 1, yy: 1, zz: 1", "xx: 1, yy: 1, zz: 3"),
                            "links[1].inertia: principal moments 1, 1, 3 break the triangle inequality"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(PUBLISHED))
def test_published_tables_build_as_given(case, tmp_path, capsys):
    """What physics allows builds; an impossible tensor warns in one line naming the link."""
    link, warning = PUBLISHED[case]
    spec = tmp_path / "arm.yaml"
    spec.write_text(HEAD + LINK + link)
    assert main(["build", str(spec), "-o", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if line.startswith("rrpgen: warning:") and "triangle" in line]
    if warning is None:
        assert not warnings, err
    else:
        assert len(warnings) == 1 and warning in warnings[0] and str(spec) in warnings[0], err
        assert main(["build", str(spec), "--strict", "-o", str(tmp_path / "strict")]) == 1
        assert "refused under --strict" in capsys.readouterr().err
        assert not (tmp_path / "strict").exists()


def test_a_joint_that_moves_no_mass_warns_that_M_is_singular(tmp_path, capsys):
    """A massless, inertia-free last link leaves M singular: one warning, forward dynamics non-finite."""
    spec = tmp_path / "arm.yaml"
    spec.write_text(HEAD + LINK + LINK.replace("mass: 1", "mass: 0").replace("xx: 1, yy: 1, zz: 1", "xx: 0, yy: 0, zz: 0"))
    assert main(["build", str(spec), "-o", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert err.count("rrpgen: warning:") == 1
    assert "M(q) is singular at every sampled state: joint q2 moves no mass" in err, err
    with pytest.warns(RuntimeWarning, match="joint q2 moves no mass"):
        module = rrpgen.build(spec)
    qdd = module.forward_dynamics([0.1, 0.2], [0.0, 0.0], [1.0, 1.0])
    assert not np.all(np.isfinite(qdd))
