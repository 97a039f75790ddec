"""Carpentier and Mansard's analytical derivatives of inverse dynamics (``rnea_derivatives``),
evaluated on the tape whichever algorithm the kernels keep: against Pinocchio's
computeRNEADerivatives on random arms of both conventions (revolute and prismatic joints, tilted
and vertical gravity, viscous friction) and random trees read from URDF, on a fixed and a floating
base, with mimic joints; the symmetry that drops
a base joint's coordinate; and the choice between the two algorithms, which never costs an
operation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, random_arm, relative_error, with_joint_terms

from rrpgen.backends.casadi import emit as casadi_emit
from rrpgen.backends.jax import emit as jax_emit
from rrpgen.backends.torch import emit as torch_emit
from rrpgen.compiler import Options, derive_kernels
from rrpgen.derive import dynamics as dynamics_module
from rrpgen.derive import rnea_derivatives
from rrpgen.derive.dynamics import CORIOLIS_FORMS, derive
from rrpgen.derive.frames import bodies, floating_base, frames
from rrpgen.derive.tape import Tape
from rrpgen.errors import UsageError
from rrpgen.frontends.robot import as_robot, load_robot
from rrpgen.frontends.spec import parse_spec
from rrpgen.frontends.urdf import parse_urdf
from rrpgen.kernels.optimize import optimize
from rrpgen.testing import random_tree_urdf
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf


def analytic(chain):
    """The tape and (∂τ/∂q, ∂τ/∂q̇) of the rigid bodies of ``chain`` by the analytical algorithm alone."""
    tape = Tape()
    base = floating_base(chain, tape)
    return tape, rnea_derivatives.inverse_dynamics_derivatives(chain, tape, frames(chain, tape), bodies(chain, tape), base)


def built(chain):
    """The tape and (∂τ/∂q, ∂τ/∂q̇) of a build of ``chain`` that takes the analytical algorithm
    alone (friction added)."""
    dynamics = derive(chain, with_derivatives=True, derivative_algorithms=("analytic",))
    return dynamics.tape, dynamics.derivatives[:2]


def evaluate(chain, tape, matrices, q, qd, qdd):
    coordinates = chain.coordinates
    values = dict(zip((*coordinates.q, *coordinates.qd, *coordinates.qdd), np.concatenate([q, qd, qdd])))
    n = coordinates.n
    entries = tape.evaluate([e for m in matrices for row in m for e in row], values)
    return np.array(entries, float).reshape(len(matrices), n, n)


def agree(chain, oracle, seed: int, viscous=None, states: int = 3) -> None:
    tape, matrices = built(chain)
    rng = np.random.default_rng(seed)
    viscous = np.zeros(chain.n) if viscous is None else viscous
    for _ in range(states):
        q, qd, qdd = rng.uniform(-2.5, 2.5, (3, chain.n))
        dq, dv, _ = pin.computeRNEADerivatives(oracle.model, oracle.data, oracle.configuration(q), qd, qdd)
        tau_q, tau_qd = evaluate(chain, tape, matrices, q, qd, qdd)
        assert relative_error(tau_q, dq) < 1e-12
        assert relative_error(tau_qd, dv + np.diag(viscous)) < 1e-12


@pytest.mark.parametrize("seed, convention, joints, tilt", [
    (51, "standard", None, True), pytest.param(52, "modified", None, True, marks=pytest.mark.slow),
    pytest.param(53, "standard", "PRRPRR", False, marks=pytest.mark.slow),
    pytest.param(54, "modified", "RRPRRR", False, marks=pytest.mark.slow), (55, "modified", "PPR", True)])
def test_random_arms_agree_with_pinocchio(seed, convention, joints, tilt):
    text = random_arm(seed, 6, convention, joints, tilt)
    agree(as_robot(parse_spec(text)).numeric(()), PinocchioArm(parse_spec(text)), seed)


@pytest.mark.parametrize("text, name", [(random_arm(60, 4, "modified", "RPRR"), "arm.yaml"),
                                        (random_tree_urdf(10, 5), "tree.urdf")], ids=["chain", "tree"])
def test_every_bodys_frame_gives_pinocchios_derivatives(text, name):
    """The algorithm with each subtree of the base in the frame of any of its bodies at this q (a
    branch's too), where a build may run it (``reference_candidates``: the base's first), agrees
    with Pinocchio: the inverse poses down to the base and gravity rotated into that frame."""
    oracle = PinocchioUrdf(text) if name.endswith(".urdf") else PinocchioArm(parse_spec(text))
    chain = parse_urdf(text, name).chain.numeric() if name.endswith(".urdf") else as_robot(parse_spec(text)).numeric(())
    assert rnea_derivatives.reference_candidates(chain)[0] == (-1,) * len(chain.roots)
    q, qd, qdd = np.random.default_rng(60).uniform(-2.5, 2.5, (3, chain.n))
    dq, dv, _ = pin.computeRNEADerivatives(oracle.model, oracle.data, oracle.configuration(q), qd, qdd)
    for body in range(-1, chain.n):
        tape = Tape()
        reference = tuple(body if root in chain.ancestors(body) else -1 for root in chain.roots)
        matrices = rnea_derivatives.inverse_dynamics_derivatives(chain, tape, frames(chain, tape), bodies(chain, tape),
                                                                 reference=reference)
        tau_q, tau_qd = evaluate(chain, tape, matrices, q, qd, qdd)
        assert relative_error(tau_q, dq) < 1e-12 and relative_error(tau_qd, dv) < 1e-12


def test_viscous_friction_on_the_diagonal():
    text, viscous, _, armature = with_joint_terms(random_arm(56, 4, "standard"), 56)
    oracle = PinocchioArm(parse_spec(text))
    oracle.model.armature = armature
    oracle.data = oracle.model.createData()
    agree(as_robot(parse_spec(text)).numeric(()), oracle, 56, viscous)


@pytest.mark.parametrize("seed, floating", [(4, False), pytest.param(5, False, marks=pytest.mark.slow), (6, True),
                                            pytest.param(7, True, marks=pytest.mark.slow)])
def test_random_trees_agree_with_pinocchio(seed, floating):
    """Trees with fixed joints inside, on a fixed base and on a floating one (Pinocchio's free
    flyer: its columns along the base's unit twists in its own frame, a quaternion not of unit length)."""
    text = random_tree_urdf(seed, 7, heavy_base=floating)
    oracle = PinocchioUrdf(text, floating_base=floating)
    chain = parse_urdf(text, "tree.urdf", floating_base=floating).chain.numeric()
    tape, matrices = built(chain)
    rng = np.random.default_rng(seed)
    nq, nv = chain.coordinates.nq, chain.coordinates.n
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2.5, 2.5, nq), rng.uniform(-2.5, 2.5, nv), rng.uniform(-2.5, 2.5, nv)
        dq, dv, _ = pin.computeRNEADerivatives(oracle.model, oracle.data, oracle.configuration(q), qd, qdd)
        tau_q, tau_qd = evaluate(chain, tape, matrices, q, qd, qdd)
        damping = np.concatenate([np.zeros(nv - chain.n), oracle.model.damping[nv - chain.n:]])
        assert relative_error(tau_q, dq) < 1e-12
        assert relative_error(tau_qd, dv + np.diag(damping)) < 1e-12


@pytest.mark.parametrize("text, name", [(with_joint_terms(random_arm(59, 6, "standard"), 59)[0], "arm.yaml"),
                                        (random_tree_urdf(9, 6, mimic=2), "tree.urdf")], ids=["friction", "mimic"])
def test_c_as_half_the_rate_derivatives_is_newton_eulers_christoffel_matrix(monkeypatch, text, name):
    """A build's C by either derivation, Newton-Euler's Christoffel columns or half the rigid
    bodies' ∂τ/∂q̇ (friction and armature left out), the same matrix: on an arm with friction and
    armature and a tree with mimic joints (in the coordinates)."""
    chain = parse_urdf(text, name).chain.numeric() if name.endswith(".urdf") else as_robot(parse_spec(text)).numeric(())
    states = np.random.default_rng(59).uniform(-2.5, 2.5, (3, 3, chain.coordinates.n))
    values = []
    for margin in (1.0, -np.inf):  # never taken, always taken
        monkeypatch.setattr(dynamics_module, "CORIOLIS_MARGIN", margin)
        dynamics = derive(chain)
        values.append([evaluate(chain, dynamics.tape, [dynamics.C], *state) for state in states])
    assert relative_error(values[0], values[1]) < 1e-12 and np.abs(values[0]).max() > 0.1


def test_the_c_module_takes_the_fewest_operations_and_the_array_back_ends_the_columns():
    """C as half the rate derivatives in the C module where it takes fewer operations, Newton-Euler's
    columns in the JAX and PyTorch packages (which XLA and Inductor run faster): the Panda's 2,518
    against 3,136, rrp's 100 against 148; CasADi's is the C module's; a floating base and arms of
    fewer than three joints are not compared; an unknown form is refused in one line."""
    def ops(path, form):
        return next(k.ops for k in derive_kernels(load_robot(path), Options(coriolis=form)).kernels if k.name == "C")

    assert {form: ops(ROOT / "examples" / "panda.yaml", form) for form in CORIOLIS_FORMS} == {"fewest": 2518, "columns": 3136}
    assert {form: ops(ROOT / "examples" / "rrp.yaml", form) for form in CORIOLIS_FORMS} == {"fewest": 100, "columns": 148}
    tree = parse_urdf(random_tree_urdf(9, 6), "tree.urdf")
    assert dynamics_module.rates_may_pay(tree.chain)
    assert not dynamics_module.rates_may_pay(parse_urdf(random_tree_urdf(9, 6), "tree.urdf", floating_base=True).chain)
    assert not dynamics_module.rates_may_pay(as_robot(parse_spec(random_arm(9, 2, "standard"))).chain)
    assert jax_emit.CORIOLIS == torch_emit.CORIOLIS == "columns" and not hasattr(casadi_emit, "CORIOLIS")
    with pytest.raises(UsageError, match="unknown form of C 'cheap'; expected one of fewest, columns"):
        Options(coriolis="cheap")


def test_a_base_joint_along_gravity_drops_its_coordinate():
    """A first revolute axis along gravity: τ does not depend on q_1, the column is zero by
    structure and the algorithm reads no sine or cosine of q_1; tilted gravity keeps them."""
    upright = as_robot(parse_spec(random_arm(57, 4, "standard", "RRRR", tilt=False))).numeric(())
    tilted = as_robot(parse_spec(random_arm(57, 4, "standard", "RRRR", tilt=True))).numeric(())
    assert rnea_derivatives.invariant(upright, 0) and not rnea_derivatives.invariant(tilted, 0)
    assert not rnea_derivatives.invariant(upright, 1)
    tape, matrices = analytic(upright)
    assert all(row[0] == 0 for row in matrices[0])
    entries = [e for m in matrices for row in m for e in row]
    assert not any(upright.q[0] in tape.free[s] for s in tape.dependencies(entries))


def test_prismatic_base_joints_drop_their_coordinate():
    chain = as_robot(parse_spec(random_arm(58, 3, "modified", "PRR"))).numeric(())
    assert rnea_derivatives.invariant(chain, 0)
    _, (dq, _) = analytic(chain)
    assert all(row[0] == 0 for row in dq)


def test_mimic_joints_agree_with_pinocchio():
    """Mimic joints: Gᵀ (∂τ/∂q_joints) G at q_joints = G q + offsets, from Pinocchio's RNEA
    derivatives of the uncoupled model (the build's dynamics, the analytical algorithm alone)."""
    text = random_tree_urdf(8, 6, mimic=2)
    oracle = PinocchioUrdf(text)
    chain = parse_urdf(text, "tree.urdf").chain.numeric()
    dynamics = derive(chain, with_derivatives=True, derivative_algorithms=("analytic",))
    G, model, data = oracle.coupling, oracle.model, oracle.data
    rng = np.random.default_rng(8)
    for q, qd, qdd in rng.uniform(-1.5, 1.5, (3, 3, chain.coordinates.n)):
        dq, dv, _ = pin.computeRNEADerivatives(model, data, oracle.configuration(q), G @ qd, G @ qdd)
        tau_q, tau_qd = evaluate(chain, dynamics.tape, dynamics.derivatives[:2], q, qd, qdd)
        assert relative_error(tau_q, G.T @ dq @ G) < 1e-12
        assert relative_error(tau_qd, G.T @ (dv + np.diag(model.damping)) @ G) < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("robot, fewer", [
    (parse_spec(random_arm(75, 5, "standard")), (True, True)),  # the analytical algorithm wins
    (parse_spec(random_arm(67, 3, "standard")), (False, False)),  # forward mode wins
    (parse_spec(random_arm(83, 4, "standard")), (True, False)),  # both kept: ∂τ analytical, ∂q̈ by forward mode
], ids=["wins", "loses", "mixed"])
def test_no_derivative_kernel_takes_more_than_forward_mode(robot, fewer):
    """A build records forward mode as it would alone and keeps the analytical algorithm, a kernel
    at a time, only where that takes fewer operations; the other kernels are as without it."""
    chain = as_robot(robot).numeric(())
    ops = {}
    for algorithms in (("forward", "analytic"), ("forward",)):
        kernels = optimize(derive(chain, with_derivatives=True, derivative_algorithms=algorithms))
        ops[algorithms] = {k.name: k.ops for k in kernels.kernels}
    both, forward = ops["forward", "analytic"], ops["forward",]
    assert all(both[name] == forward[name] for name in forward if not name.endswith("_derivatives"))
    names = ("inverse_dynamics_derivatives", "forward_dynamics_derivatives")
    assert all(both[name] <= forward[name] for name in names)
    assert tuple(both[name] < forward[name] for name in names) == fewer


@pytest.mark.slow
def test_the_lagrange_method_gets_the_same_derivatives():
    """The derivatives do not depend on the method that derived τ: Lagrange-Euler's build takes
    them from forward mode on its own τ or from the analytical algorithm, the same numbers."""
    chain = as_robot(parse_spec(random_arm(63, 4, "modified"))).numeric(())
    values = np.random.default_rng(63).uniform(-1.5, 1.5, (3, chain.n))
    results = []
    for method in ("newton_euler", "lagrange"):
        for algorithms in (("forward",), ("analytic",)):
            dynamics = derive(chain, method, with_derivatives=True, derivative_algorithms=algorithms)
            results.append(evaluate(chain, dynamics.tape, dynamics.derivatives[:2], *values))
    for result in results[1:]:
        assert relative_error(result, results[0]) < 1e-12
