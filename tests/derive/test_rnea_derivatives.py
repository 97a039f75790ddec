"""Carpentier and Mansard's analytical derivatives of inverse dynamics (``rnea_derivatives``),
evaluated on the tape whichever algorithm the kernels keep: against Pinocchio's
computeRNEADerivatives on random arms of both conventions (revolute and prismatic joints, tilted
and vertical gravity, viscous friction) and random trees read from URDF, on a fixed and a floating
base; the symmetry that drops
a base joint's coordinate; and the choice between the two algorithms, which never costs an
operation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import random_arm, relative_error, with_joint_terms

from rrpgen.derive import derivatives, rnea_derivatives
from rrpgen.derive.dynamics import derive
from rrpgen.derive.frames import bodies, floating_base, frames
from rrpgen.derive.tape import Tape
from rrpgen.frontends.robot import as_robot
from rrpgen.frontends.spec import parse_spec
from rrpgen.frontends.urdf import parse_urdf
from rrpgen.kernels.optimize import optimize
from rrpgen.testing import random_tree_urdf
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf


def analytic(chain):
    """The tape and (∂τ/∂q, ∂τ/∂q̇) of ``chain`` by the analytical algorithm alone."""
    tape = Tape()
    base = floating_base(chain, tape)
    return tape, rnea_derivatives.inverse_dynamics_derivatives(chain, tape, frames(chain, tape), bodies(chain, tape), base)


def evaluate(chain, tape, matrices, q, qd, qdd):
    coordinates = chain.coordinates
    values = dict(zip((*coordinates.q, *coordinates.qd, *coordinates.qdd), np.concatenate([q, qd, qdd])))
    n = coordinates.n
    entries = tape.evaluate([e for m in matrices for row in m for e in row], values)
    return np.array(entries, float).reshape(len(matrices), n, n)


def agree(chain, oracle, seed: int, viscous=None, states: int = 3) -> None:
    tape, matrices = analytic(chain)
    rng = np.random.default_rng(seed)
    viscous = np.zeros(chain.n) if viscous is None else viscous
    for _ in range(states):
        q, qd, qdd = rng.uniform(-2.5, 2.5, (3, chain.n))
        dq, dv, _ = pin.computeRNEADerivatives(oracle.model, oracle.data, oracle.configuration(q), qd, qdd)
        tau_q, tau_qd = evaluate(chain, tape, matrices, q, qd, qdd)
        assert relative_error(tau_q, dq) < 1e-12
        assert relative_error(tau_qd, dv + np.diag(viscous)) < 1e-12


@pytest.mark.parametrize("seed, convention, joints, tilt", [
    (51, "standard", None, True), (52, "modified", None, True), (53, "standard", "PRRPRR", False),
    (54, "modified", "RRPRRR", False), (55, "modified", "PPR", True)])
def test_random_arms_agree_with_pinocchio(seed, convention, joints, tilt):
    text = random_arm(seed, 6, convention, joints, tilt)
    agree(as_robot(parse_spec(text)).numeric(()), PinocchioArm(parse_spec(text)), seed)


def test_viscous_friction_on_the_diagonal():
    text, viscous, _, armature = with_joint_terms(random_arm(56, 4, "standard"), 56)
    oracle = PinocchioArm(parse_spec(text))
    oracle.model.armature = armature
    oracle.data = oracle.model.createData()
    agree(as_robot(parse_spec(text)).numeric(()), oracle, 56, viscous)


@pytest.mark.parametrize("seed, floating", [(4, False), (5, False), (6, True), (7, True)])
def test_random_trees_agree_with_pinocchio(seed, floating):
    """Trees with fixed joints inside, on a fixed base and on a floating one (Pinocchio's free
    flyer: its columns along the base's unit twists in its own frame, a quaternion not of unit length)."""
    text = random_tree_urdf(seed, 7, heavy_base=floating)
    oracle = PinocchioUrdf(text, floating_base=floating)
    chain = parse_urdf(text, "tree.urdf", floating_base=floating).chain.numeric()
    tape, matrices = analytic(chain)
    rng = np.random.default_rng(seed)
    nq, nv = chain.coordinates.nq, chain.coordinates.n
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2.5, 2.5, nq), rng.uniform(-2.5, 2.5, nv), rng.uniform(-2.5, 2.5, nv)
        dq, dv, _ = pin.computeRNEADerivatives(oracle.model, oracle.data, oracle.configuration(q), qd, qdd)
        tau_q, tau_qd = evaluate(chain, tape, matrices, q, qd, qdd)
        damping = np.concatenate([np.zeros(nv - chain.n), oracle.model.damping[nv - chain.n:]])
        assert relative_error(tau_q, dq) < 1e-12
        assert relative_error(tau_qd, dv + np.diag(damping)) < 1e-12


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


def test_mimic_joints_keep_forward_mode():
    assert not rnea_derivatives.applies(parse_urdf(random_tree_urdf(6, 5, mimic=1), "tree.urdf").chain)
    assert rnea_derivatives.applies(parse_urdf(random_tree_urdf(6, 5, heavy_base=True), "tree.urdf", floating_base=True).chain)


@pytest.mark.parametrize("text", [
    random_arm(59, 7, "modified", "RRRRRRR", tilt=False),  # the analytical algorithm wins
    random_arm(60, 3, "standard"),  # forward mode wins
    random_arm(61, 6, "standard", "RRRRRR", tilt=False),
], ids=["seven", "three", "six"])
def test_the_kernels_keep_the_cheaper_algorithm(text, monkeypatch):
    """Every derivative kernel takes at most the operations of forward mode alone and of the
    analytical algorithm alone."""
    chain = as_robot(parse_spec(text)).numeric(())
    ops = {}
    for label, pick in (("either", None), ("forward", 0), ("analytic", -1)):
        with monkeypatch.context() as patch:
            if pick is not None:
                patch.setattr(derivatives, "likely_cheapest", lambda _, candidates, pick=pick: [candidates[pick]])
            kernels = optimize(derive(chain, with_derivatives=True))
        ops[label] = {k.name: k.ops for k in kernels.kernels if k.name.endswith("derivatives")}
    assert ops["forward"] != ops["analytic"]
    for name, count in ops["either"].items():
        assert count == min(ops["forward"][name], ops["analytic"][name])
