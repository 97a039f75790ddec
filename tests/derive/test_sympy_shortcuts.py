"""rrpgen's shortcuts around sympy give sympy's own expressions, node for node and with the arguments
in the order sympy stores them: the tape's derivative (``tape.partial`` against ``sympy.diff``), the
renaming of a kernel's temps (``optimize.renamed`` against ``xreplace``), the common-subexpression
pass (``kernels.cse.cse`` against ``sympy.cse``, ``kernels.cse.replace`` against ``xreplace``), a
Float's ``is_zero`` during the stages (``_sympy_floats``) and the printers' term order
(``common.ordered_terms`` against ``as_ordered_terms``), on every expression a derivation of two
robots makes and on forms the robots may lack (coefficients, powers, functions sympy differentiates
itself, renamings that reverse the names' order, random sums and products of them)."""

from __future__ import annotations

import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import ROOT

from rrpgen.backends.common import ordered_terms
from rrpgen.derive.dynamics import derive
from rrpgen.derive.tape import partial
from rrpgen.frontends.robot import load_robot
from rrpgen.kernels.catalogue import KERNEL_SPECS
from rrpgen._sympy_floats import zero_from_value
from rrpgen.kernels.cse import cse, replace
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


def same_cse(exprs: list[sympy.Expr]) -> None:
    """``cse`` gives ``sympy.cse``'s replacements and reduced expressions, node for node."""
    theirs = sympy.cse(exprs, symbols=sympy.numbered_symbols("c", real=True), order="none")
    ours = cse(exprs, sympy.numbered_symbols("c", real=True))
    assert [s for s, _ in ours[0]] == [s for s, _ in theirs[0]]
    for a, b in zip([e for _, e in ours[0]] + list(ours[1]), [e for _, e in theirs[0]] + list(theirs[1]), strict=True):
        assert same(a, b), (a, b)


def test_cse_is_sympys_on_every_kernel(dynamics):
    tape = dynamics.tape
    for spec in KERNEL_SPECS:
        if spec.group not in ("", "regressor", "derivatives"):
            continue
        outputs = [sympy.sympify(e) for e in spec.select(dynamics)]
        same_cse([tape.definitions[s] for s in tape.dependencies(outputs)] + outputs)


NUMBERS = st.sampled_from([sympy.S.One, sympy.S.NegativeOne, sympy.Integer(2), sympy.Integer(-3), sympy.Rational(1, 3),
                           sympy.Float(0.25), sympy.Float(-1.5), sympy.sqrt(2), -sympy.sqrt(3) / 2, sympy.pi])
ATOMS = st.one_of(st.sampled_from([x, y, z]), NUMBERS)
EXPRESSIONS = st.recursive(
    ATOMS,
    lambda inner: st.one_of(
        st.lists(inner, min_size=2, max_size=4).map(lambda terms: sympy.Add(*terms)),
        st.lists(inner, min_size=2, max_size=3).map(lambda factors: sympy.Mul(*factors)),
        st.tuples(inner, st.sampled_from([-1, 2, 3])).map(lambda pair: sympy.Pow(*pair) if pair[0] != 0 else pair[0]),
        inner.map(sympy.sin), inner.map(sympy.cos), inner.map(lambda e: -e)),
    max_leaves=12)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(EXPRESSIONS, min_size=1, max_size=6))
def test_cse_is_sympys_on_random_expressions(exprs):
    exprs = [e for e in exprs if e.is_finite is not False]  # zoo, nan: not what kernels hold
    shared = [e for e in exprs if not e.is_Atom]
    same_cse(exprs + [2 * e for e in shared] + [-e for e in shared])


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(EXPRESSIONS, st.sampled_from([x, y, z]), EXPRESSIONS)
def test_replace_is_xreplace_on_random_expressions(expr, symbol, value):
    assert same(replace(expr, {symbol: value}), expr.xreplace({symbol: value}))


def test_a_floats_zero_is_sympys_answer_within_the_stages_and_sympy_is_restored():
    values = [0.0, -0.0, 5e-324, -2.5, 1e300, sympy.Float("1e-400"), sympy.Float(0, 30), sympy.Float(3, 30)]
    theirs = [sympy.Float(v).is_zero for v in values]
    with zero_from_value():
        with zero_from_value():  # nested, as one stage inside another
            assert "is_zero" in sympy.Float.__dict__
            assert [sympy.Float(v).is_zero for v in values] == theirs
        assert "is_zero" in sympy.Float.__dict__
        assert (sympy.Float(0.5) * x).args[0] == sympy.Float(0.5) and sympy.Float(0.0) * x == 0
    assert "is_zero" not in sympy.Float.__dict__ and [sympy.Float(v).is_zero for v in values] == theirs
    assert theirs == [True, True, False, False, False, False, True, False]
