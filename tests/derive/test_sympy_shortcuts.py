"""rrpgen's shortcuts around sympy give sympy's own expressions, node for node and with the arguments
in the order sympy stores them: the tape's derivative (``tape.partial`` against ``sympy.diff``), the
renaming of a kernel's temps (``optimize.renamed`` against ``xreplace``) and the printers' term
order (``common.ordered_terms`` against ``as_ordered_terms``), on every expression a derivation of
two robots makes and on forms the robots may lack (coefficients, powers, functions sympy
differentiates itself, renamings that reverse the names' order)."""

from __future__ import annotations

import pytest
import sympy
from support import ROOT

from rrpgen.backends.common import ordered_terms
from rrpgen.derive.dynamics import derive
from rrpgen.derive.tape import partial
from rrpgen.frontends.robot import load_robot
from rrpgen.kernels.catalogue import KERNEL_SPECS
from rrpgen.kernels.optimize import program, renamed

x, y, z = sympy.symbols("x y z", real=True)
FORMS = [x, 2.5 * x, x * y, -3 * x * y * z, 0.1 * x**2 * y, x**-1, y / (x + z), sympy.sqrt(x * y + 1),
         2 * sympy.sin(x) * sympy.cos(x * y), sympy.sin(y), sympy.sign(x) * y, x**2 + 0.5 * x * y - 1.25 + z,
         sympy.Rational(1, 3) * x * y + sympy.pi * z, 4 - 2 * x, x * y - y * z + 0.3 * sympy.cos(z) * x]


@pytest.fixture(scope="module", params=["rrp.yaml", pytest.param("twin_rrp.yaml", marks=pytest.mark.slow)])
def dynamics(request):
    chain = load_robot(ROOT / "examples" / request.param).numeric(())
    return derive(chain, "newton_euler", with_regressor=True, with_derivatives=True)


def tree(expr: sympy.Expr) -> tuple | str:
    """The expression as stored: each node's type and its arguments in their order (srepr sorts them)."""
    return (type(expr).__name__, *map(tree, expr.args)) if expr.args else sympy.srepr(expr)


def same(a: sympy.Expr, b: sympy.Expr) -> bool:
    return tree(a) == tree(b)


@pytest.mark.parametrize("expr", FORMS, ids=str)
def test_partial_is_sympys_derivative_on_each_form(expr):
    for symbol in (x, y, z):
        assert same(partial(expr, symbol), sympy.diff(expr, symbol)), symbol


def test_partial_is_sympys_derivative_on_every_statement(dynamics):
    definitions = dynamics.tape.definitions
    checked = 0
    for expr in definitions.values():
        for symbol in expr.free_symbols:
            assert same(partial(expr, symbol), sympy.diff(expr, symbol)), (expr, symbol)
            checked += 1
    assert checked > 1000


def test_renaming_is_xreplace_on_every_kernel(dynamics):
    for spec in KERNEL_SPECS:
        if spec.group not in ("", "regressor", "derivatives"):
            continue
        ordered, outputs = program(dynamics.tape, [sympy.sympify(e) for e in spec.select(dynamics)])
        names = {old: sympy.Symbol(f"x{k}", real=True) for k, (old, _) in enumerate(ordered)}
        memo = dict(names)
        for expr in [e for _, e in ordered] + list(outputs):
            assert same(renamed(sympy.sympify(expr), memo), sympy.sympify(expr).xreplace(names)), spec.name


@pytest.mark.parametrize("expr", FORMS, ids=str)
def test_renaming_is_xreplace_where_it_reverses_the_order_of_the_names(expr):
    names = {x: sympy.Symbol("w3", real=True), y: sympy.Symbol("w2", real=True), z: sympy.Symbol("w1", real=True)}
    assert same(renamed(expr, dict(names)), expr.xreplace(names))


@pytest.mark.parametrize("expr", [f for f in FORMS if f.is_Add], ids=str)
def test_term_order_is_sympys_on_each_form(expr):
    assert list(ordered_terms.__wrapped__(expr)) == expr.as_ordered_terms()


def test_term_order_is_sympys_on_every_sum(dynamics):
    sums = {node for expr in dynamics.tape.definitions.values() for node in sympy.preorder_traversal(expr) if node.is_Add}
    assert len(sums) > 200
    for expr in sums:
        assert list(ordered_terms.__wrapped__(expr)) == expr.as_ordered_terms(), expr
