"""``rrpgen show``: the RRP arm's model in its own names equals the paper's closed forms."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest
import sympy
from support import ROOT

from rrpgen import cli
from rrpgen.errors import UsageError
from rrpgen.frontends.spec import load_spec
from rrpgen.tools.show import model, render, show

RRP = ROOT / "examples" / "rrp.yaml"
R = dict(real=True)
theta1, theta2, d3 = sympy.symbols("theta1 theta2 d3", **R)
theta1_dot, theta2_dot, d3_dot = sympy.symbols("theta1_dot theta2_dot d3_dot", **R)
d2, l3, m2, m3, g = sympy.symbols("d2 l3 m2 m3 g", **R)
Ixx2, Ixx3, Iyy2, Iyy3, Izz1, Izz2, Izz3 = sympy.symbols("Ixx2 Ixx3 Iyy2 Iyy3 Izz1 Izz2 Izz3", **R)
s2, c2 = sympy.sin(theta2), sympy.cos(theta2)

# The paper's Eq. 9 and the gravity terms of Eqs. 3-4 (shared/reference/rrp-paper.md).
D11 = Izz1 + m2 * d2**2 / 4 + s2**2 * (Ixx2 + Ixx3 + m3 * (l3**2 / 4 - l3 * d3 + d3**2)) + c2**2 * (Iyy2 + Izz3) + m3 * d2**2
D12 = sympy.Rational(1, 2) * d2 * m3 * c2 * (l3 - 2 * d3)
D13 = -d2 * m3 * s2
D22 = m3 * (l3**2 / 4 - l3 * d3 + d3**2) + Izz2 + Iyy3
PAPER_D = sympy.Matrix([[D11, D12, D13], [D12, D22, 0], [D13, 0, m3]])
PAPER_G = sympy.Matrix([0, sympy.Rational(1, 2) * g * m3 * (l3 - 2 * d3) * s2, g * m3 * c2])


@pytest.fixture(scope="module")
def rrp():
    return show(RRP, tau=True)


def test_mass_matrix_and_gravity_are_the_papers(rrp):
    shown, _ = rrp
    assert sympy.simplify(shown["M"] - PAPER_D) == sympy.zeros(3, 3)
    assert sympy.simplify(shown["g"] - PAPER_G) == sympy.zeros(3, 1)
    assert all(q.simplified for q in shown.quantities)


def test_coriolis_is_the_christoffel_matrix_of_the_papers_D(rrp):
    shown, _ = rrp
    q, qd = (theta1, theta2, d3), (theta1_dot, theta2_dot, d3_dot)
    christoffel = sympy.Matrix(3, 3, lambda i, j: sum(
        (sympy.diff(PAPER_D[i, j], q[k]) + sympy.diff(PAPER_D[i, k], q[j]) - sympy.diff(PAPER_D[j, k], q[i])) * qd[k] / 2
        for k in range(3)))
    assert sympy.simplify(shown["C"] - christoffel) == sympy.zeros(3, 3)
    qdd = sympy.Matrix(shown.qdd)
    tau = PAPER_D * qdd + christoffel * sympy.Matrix(qd) + PAPER_G
    assert sympy.simplify(shown["tau"] - tau) == sympy.zeros(3, 1)


def test_text_is_in_the_specs_own_names(rrp):
    _, text = rrp
    assert "M33 = m3" in text and "g1 = 0" in text and "M23 = 0" in text
    assert "theta1_dot" in text and "Izz1" in text and "d2" in text
    assert re.search(r"0T1 =\n +\[cos\(theta1\) +-sin\(theta1\) +0 +0\]", text)
    assert "_t" not in text and "Common subexpressions" not in text


def test_numeric_leaves_no_parameter_names():
    shown, text = show(RRP, numeric=True)
    names = [symbol.name for symbol, _ in load_spec(RRP).parameters]
    left = [name for name in names if len(name) > 1 and re.search(rf"\b{name}\b", text)]
    assert not left, left
    symbols = set().union(*(shown[key].free_symbols for key in ("M", "C", "g")))
    assert symbols <= {theta1, theta2, d3, theta1_dot, theta2_dot, d3_dot}


def test_markdown_has_math(rrp):
    text = render(rrp[0], "markdown")
    assert re.search(r"\$[^$\n]+\$", text) and "$$\n\\begin{aligned}" in text
    assert r"\dot{\theta}_{1}" in text and "| 3 | $d_{3}$ | prismatic |" in text


def test_latex_fragment_is_only_equations(rrp):
    text = render(rrp[0], "latex", fragment=True)
    assert r"\documentclass" not in text and r"\begin{align*}" in text
    assert r"M_{33} &= m_{3}" in text


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex is not installed")
def test_latex_document_compiles(rrp, tmp_path):
    (tmp_path / "rrp.tex").write_text(render(rrp[0], "latex"))
    run = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "rrp.tex"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout[-2000:]
    assert (tmp_path / "rrp.pdf").exists()


def test_over_budget_falls_back_to_temporaries_with_the_same_values(rrp):
    fallback = model(load_spec(RRP), size_budget=0)
    assert fallback.temps and not any(q.simplified for q in fallback.quantities)
    assert "Common subexpressions" in render(fallback)
    rng = np.random.default_rng(5)
    point = {s: rng.uniform(0.1, 1.0) for s in (*fallback.q, *fallback.qd)}
    point |= {symbol: value for symbol, value in load_spec(RRP).parameters}
    for temp, expr in fallback.temps:
        point[temp] = expr.xreplace(point)
    for key in ("M", "C", "g"):
        value = np.array(fallback[key].xreplace(point), dtype=float)
        reference = np.array(rrp[0][key].xreplace(point), dtype=float)
        assert np.allclose(value, reference, rtol=1e-12, atol=1e-12), key


def test_cli_prints_each_format(capsys):
    assert cli.main(["show", str(RRP), "--format", "markdown", "--numeric"]) == 0
    assert "$$" in capsys.readouterr().out
    assert cli.main(["show", str(RRP)]) == 0
    assert "M11 = Izz1 + d2**2*m2/4" in capsys.readouterr().out  # tidied, the paper's Eq. 9


def test_simplify_sets_the_time_spent_tidying(capsys):
    """``--simplify 0`` tidies nothing: every quantity comes in terms of the common subexpressions;
    a time that is not a number of seconds is refused naming the option."""
    assert cli.main(["show", str(RRP), "--simplify", "0"]) == 0
    out = capsys.readouterr().out
    assert out.count("past the time to simplify") == 3 and "Common subexpressions" in out
    for bad in ("-1", "nan"):
        assert cli.main(["show", str(RRP), "--simplify", bad]) == 1
        err = capsys.readouterr().err
        assert err.startswith("rrpgen: error: simplify is ") and "a number of seconds, 0 or more" in err
        assert err.count("\n") == 1
    with pytest.raises(SystemExit) as stop:
        cli.main(["show", str(RRP), "--simplify", "soon"])
    assert stop.value.code == 2 and "argument --simplify: invalid float value: 'soon'" in capsys.readouterr().err
    for bad in (-1, float("nan"), True, "4"):
        with pytest.raises(UsageError, match="simplify is .*; expected a number of seconds, 0 or more"):
            show(RRP, simplify=bad)


def test_cli_bad_spec_is_one_line(tmp_path, capsys):
    assert cli.main(["show", str(tmp_path / "missing.yaml")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("rrpgen: error:") and err.count("\n") == 1


@pytest.mark.slow
def test_a_tree_prints_its_parents_and_tree_placements(capsys):
    from rrpgen.cli import main

    assert main(["show", str(ROOT / "examples" / "twin_rrp.yaml"), "--simplify", "0"]) == 0
    text = capsys.readouterr().out
    assert "frame i from its parent frame: Rz(γ_i) Tz(b_i) Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)" in text
    assert re.search(r"right1 +revolute +torso +-pi/2 +0 +0 +w +h1 +right1", text), text
