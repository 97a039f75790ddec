"""``rrpgen new``: starter specs load, validate and build as written; bad input is one line."""

from __future__ import annotations

import numpy as np
import pytest

import rrpgen
from rrpgen import cli
from rrpgen.frontends.spec import load_spec, parse_spec
from rrpgen.tools.new import starter_spec


@pytest.mark.slow
@pytest.mark.parametrize("convention", ["modified", "standard"])
@pytest.mark.parametrize("joints", ["R", "P", "RRP", "PRRP"])
def test_written_spec_loads_and_builds(tmp_path, capsys, joints, convention):
    path = tmp_path / f"arm_{joints.lower()}_{convention}.yaml"
    assert cli.main(["new", "--joints", joints, "--convention", convention, "-o", str(path)]) == 0
    spec = load_spec(path)
    assert spec.name == path.stem and spec.convention == convention
    assert [link.joint[0].upper() for link in spec.links] == list(joints)
    assert all(symbol.name in path.read_text() for symbol, _ in spec.parameters)
    module = rrpgen.build(path)
    q = np.linspace(0.2, 0.9, len(joints))
    M = module.M(q)
    assert module.n == len(joints) and np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)


def test_stdout_name_and_longest_string(capsys):
    assert cli.main(["new", "--joints", "rrp", "--name", "scara"]) == 0
    spec = parse_spec(capsys.readouterr().out)
    assert spec.name == "scara" and spec.n == 3
    assert parse_spec(starter_spec("RP" * 15, "standard")).n == 30
    assert "# centre of mass in link frame i" in starter_spec("R")


def test_refuses_to_overwrite_unless_forced(tmp_path, capsys):
    path = tmp_path / "arm.yaml"
    path.write_text("mine\n")
    assert cli.main(["new", "--joints", "RRP", "-o", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("rrpgen: error:") and "--force" in err and err.count("\n") == 1
    assert path.read_text() == "mine\n"
    assert cli.main(["new", "--joints", "RRP", "-o", str(path), "--force"]) == 0
    assert load_spec(path).n == 3


@pytest.mark.parametrize("joints", ["", "RXP", "R" * 31, "123", "R P", "revolute"])
def test_bad_joint_string_is_one_line(tmp_path, capsys, joints):
    path = tmp_path / "arm.yaml"
    assert cli.main(["new", "--joints", joints, "-o", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("rrpgen: error: joints:") and err.count("\n") == 1
    assert not path.exists()


def test_bad_name_is_one_line(capsys):
    assert cli.main(["new", "--joints", "RR", "--name", "9lives"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("rrpgen: error:") and "name" in err and err.count("\n") == 1
