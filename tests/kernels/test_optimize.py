"""The optimizer's folding (``optimize.folded``): temps that are copies, constants or negated atoms
are written into their uses, what cancels then is folded in turn, nothing costs more, and every
kernel of the example arms computes what the tape computes, with no free temp left."""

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
from rrpgen.kernels.optimize import folded, program

a, b, c, d, e = sympy.symbols("a b c d e", real=True)
t = sympy.symbols("t1:8", real=True)


def test_copies_negations_and_what_cancels_are_folded():
    ordered = [(t[0], a * b), (t[1], -t[0]), (t[2], t[0] + t[1]), (t[3], c * t[2] + d), (t[4], t[3]),
               (t[5], e * t[4] + t[1] * c)]
    statements, outputs = folded(ordered, [t[5], t[1], t[4] + a])
    values = dict(statements)
    assert values[t[1]] == -t[0] and values[t[2]] == 0 and values[t[3]] == d and values[t[4]] == d
    assert values[t[5]] == d * e - c * t[0]  # t1 + (-t1) cancelled, c t3 + d became d, copies written in
    assert outputs == [t[5], -t[0], a + d]


def test_a_constant_that_would_distribute_keeps_its_temp():
    """0.5 (a + b) is 0.5 a + 0.5 b to sympy, one operation more than t (a + b): t stays."""
    ordered = [(t[0], sympy.Float(0.5)), (t[1], t[0] * (a + b)), (t[2], t[0] * c + t[1])]
    statements, outputs = folded(ordered, [t[2]])
    values = dict(statements)
    assert values[t[1]] == t[0] * (a + b) and values[t[2]] == 0.5 * c + t[1]
    assert sum(map(count_ops, values.values())) <= sum(count_ops(expr) for _, expr in ordered)


@pytest.fixture(scope="module", params=["rrp.yaml", pytest.param("twin_rrp.yaml", marks=pytest.mark.slow)])
def dynamics(request):
    chain = load_robot(ROOT / "examples" / request.param).numeric(())
    return derive(chain, "newton_euler", with_regressor=True, with_derivatives=True)


def test_every_kernel_computes_what_the_tape_computes(dynamics):
    """Each kernel's program (cse, then folding) against the tape's own values of its outputs, at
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
