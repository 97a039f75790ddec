"""``rrpgen check``: passes on correct derivations and fails on a corrupted one."""

from __future__ import annotations

import dataclasses

import sympy
from support import ROOT

import rrpgen.tools.check as check_module
from rrpgen.frontends.robot import load_robot
from rrpgen.tools.check import check, report

RRP = ROOT / "examples" / "rrp.yaml"


def test_rrp_passes_every_property():
    findings = check(load_robot(RRP), states=20)
    assert all(f.ok for f in findings), report(load_robot(RRP), findings)
    names = " ".join(f.name for f in findings)
    for expected in ("symmetric", "positive definite", "skew", "C qd", "dP/dq", "Lagrange-Euler = Newton-Euler"):
        assert expected in names
    assert any(f.how.startswith("symbolic") for f in findings)


def test_a_corrupted_coriolis_matrix_is_caught(monkeypatch):
    real = check_module.derive

    def corrupted(chain, method="newton_euler"):
        dynamics = real(chain, method)
        if method != "newton_euler":
            return dynamics
        C = [list(row) for row in dynamics.C]
        C[0][1] = dynamics.tape.let(C[0][1] + sympy.Rational(1, 100) * chain.qd[1])
        return dataclasses.replace(dynamics, C=tuple(tuple(row) for row in C))

    monkeypatch.setattr(check_module, "derive", corrupted)
    findings = {f.name: f for f in check(load_robot(RRP), states=10)}
    assert not findings["C: Lagrange-Euler = Newton-Euler"].ok
    assert not findings["dM/dt - 2C skew-symmetric"].ok
    assert not findings["C qd = Newton-Euler bias"].ok
    assert findings["g = dP/dq"].ok


def test_cli_check_exit_status(capsys):
    from rrpgen.cli import main

    assert main(["check", str(RRP), "--states", "5"]) == 0
    out = capsys.readouterr().out
    assert "dM/dt - 2C skew-symmetric" in out and "FAILED" not in out
