"""The optimizer's last pass (``optimize.merged``): temps that are copies, constants or negated
atoms written into their readers, what cancels then folded in turn, a temp that one expression
alone reads written into it where that saves operations; nothing costs more, and every kernel of
the example arms computes what the tape computes, with no free temp left."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from support import ROOT

from rrpgen.arithmetic import count_ops, evaluate_expression
from rrpgen.derive.dynamics import derive
from rrpgen.derive.tape import is_free
from rrpgen.frontends.robot import load_robot
from rrpgen.kernels.catalogue import KERNEL_SPECS
from rrpgen.kernels.optimize import merged, program

a, b, c, d, e = sympy.symbols("a b c d e", real=True)
t = sympy.symbols("t1:8", real=True)


def test_copies_negations_and_what_cancels_are_folded():
    ordered = [(t[0], a * b), (t[1], -t[0]), (t[2], t[0] + t[1]), (t[3], c * t[2] + d), (t[4], t[3]),
               (t[5], e * t[4] + t[1] * c)]
    statements, outputs = merged(ordered, [t[5], t[1], t[4] + a])
    values = dict(statements)
    assert values[t[1]] == -t[0] and values[t[2]] == 0 and values[t[3]] == d and values[t[4]] == d
    assert values[t[5]] == d * e - c * t[0]  # t1 + (-t1) cancelled, c t3 + d became d, copies written in
    assert outputs == [t[5], -t[0], a + d]


def test_a_constant_that_would_distribute_keeps_its_temp():
    """0.5 (a + b) is 0.5 a + 0.5 b to sympy, one operation more than t (a + b): t stays."""
    ordered = [(t[0], sympy.Float(0.5)), (t[1], t[0] * (a + b)), (t[2], t[0] * c + t[1])]
    statements, outputs = merged(ordered, [t[2]])
    values = dict(statements)
    assert values[t[1]] == t[0] * (a + b) and values[t[2]] == 0.5 * c + t[1]
    assert sum(map(count_ops, values.values())) <= sum(count_ops(expr) for _, expr in ordered)


def test_a_temp_one_expression_reads_is_merged_where_that_saves():
    ordered = [(t[0], a + b), (t[1], t[0] - b), (t[2], -2.0 * c), (t[3], 0.75 * t[2] + d), (t[4], a * c),
               (t[5], 2 * t[4]), (t[6], t[4] * d)]
    statements, outputs = merged(ordered, [t[1] * t[3], t[5] + t[6]])
    values = dict(statements)
    assert values[t[1]] == a  # (a + b) - b, then free: folded into the output
    assert values[t[3]] == -1.5 * c + d  # 0.75 (-2 c)
    assert values[t[5]] == 2 * t[4] and values[t[6]] == t[4] * d  # t4 has two readers: it stays
    assert outputs == [a * t[3], t[5] + t[6]]  # a (-1.5 c + d) and 2 t5 + t5 d would cost more


def test_a_merge_that_costs_more_keeps_the_temp():
    """2 (a + b) is 2 a + 2 b to sympy: three operations for two."""
    statements, outputs = merged([(t[0], a + b), (t[1], 2 * t[0])], [t[1]])
    assert dict(statements)[t[1]] == 2 * t[0] and outputs == [t[1]]


@pytest.fixture(scope="module", params=["rrp.yaml", pytest.param("twin_rrp.yaml", marks=pytest.mark.slow)])
def dynamics(request):
    chain = load_robot(ROOT / "examples" / request.param).numeric(())
    return derive(chain, "newton_euler", with_regressor=True, with_derivatives=True)


def test_every_kernel_computes_what_the_tape_computes(dynamics):
    """Each kernel's program (cse, then merging) against the tape's own values of its outputs, at
    random inputs; no statement of it is free (a copy, constant or negated atom left in place)."""
    tape = dynamics.tape
    coordinates = dynamics.coordinates
    rng = np.random.default_rng(3)
    inputs = {s: rng.uniform(-1, 1, 5) for s in (*coordinates.q, *coordinates.qd, *coordinates.qdd, *dynamics.tau_in)}
    for spec in KERNEL_SPECS:  # the dynamics has every optional group
        outputs = [sympy.sympify(expr) for expr in spec.select(dynamics)]
        statements, results = program(tape, outputs)
        assert not [symbol for symbol, expr in statements if is_free(expr)], spec.name
        values = dict(inputs)
        for symbol, expr in statements:
            values[symbol] = evaluate_expression(expr, values)
        expected = tape.evaluate(outputs, inputs)
        for result, reference in zip(results, expected):
            got = np.broadcast_to(evaluate_expression(result, values), reference.shape)
            np.testing.assert_allclose(got, reference, rtol=1e-12, atol=1e-12, err_msg=spec.name)
