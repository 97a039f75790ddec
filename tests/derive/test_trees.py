"""Kinematic trees (fixed base): random trees of revolute, continuous and prismatic joints read
from URDF and written as DH rows with parents, against Pinocchio's own parser and algorithms (its joint order, CRBA, RNEA,
ABA, energies, frame placements, LOCAL_WORLD_ALIGNED frame Jacobians and classical accelerations);
the properties that hold by construction (M symmetric positive definite with the structural zeros
of its branches, Ṁ − 2C skew, C the Christoffel matrix); the no-fill-in factorisation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from support import assert_refused, frames_at_state_agree, random_arm, relative_error

import rrpgen
from rrpgen.compiler import derive_kernels
from rrpgen.derive.dynamics import derive
from rrpgen.derive.linalg import solve_sparse
from rrpgen.frontends.dh import chain_from_dh
from rrpgen.frontends.spec import parse_spec
from rrpgen.frontends.urdf import parse_urdf
from rrpgen.testing import random_tree_arm, random_tree_urdf
from rrpgen.testing.pinocchio import PinocchioArm, PinocchioUrdf, christoffel

SEEDS = (0, 1, 2)


@pytest.fixture(scope="module", params=SEEDS, ids=[f"tree{s}" for s in SEEDS])
def tree(request, tmp_path_factory):
    text = random_tree_urdf(request.param, 6)
    path = tmp_path_factory.mktemp("tree") / "tree.urdf"
    path.write_text(text)
    return rrpgen.build(path, derivatives=True), PinocchioUrdf(text), text


def states(n: int, count: int = 5, seed: int = 3):
    rng = np.random.default_rng(seed)
    return zip(*(rng.uniform(-2.5, 2.5, (count, n)) for _ in range(3)))


@pytest.mark.slow
def test_joints_in_pinocchios_order(tree):
    module, oracle, _ = tree
    assert module.joint_names == oracle.joint_names and module.n == oracle.n


@pytest.mark.slow
def test_dynamics_agree_with_pinocchio(tree):
    module, oracle, _ = tree
    for q, qd, qdd in states(module.n):
        tau = oracle.tau(q, qd, qdd)
        assert relative_error(module.M(q), oracle.M(q)) < 1e-12
        assert relative_error(module.g(q), oracle.g(q)) < 1e-12
        assert relative_error(module.C(q, qd) @ qd, oracle.Cqd(q, qd)) < 1e-12
        assert relative_error(module.inverse_dynamics(q, qd, qdd), tau) < 1e-12
        assert relative_error(module.forward_dynamics(q, qd, tau), qdd) < 1e-10
        assert relative_error(module.kinetic_energy(q, qd), oracle.kinetic(q, qd)) < 1e-12
        assert relative_error(module.potential_energy(q) - module.potential_energy(np.zeros(module.n)),
                              oracle.potential(q) - oracle.potential(np.zeros(module.n))) < 1e-12


@pytest.mark.slow
def test_c_is_the_christoffel_matrix_and_mdot_minus_2c_is_skew(tree):
    module, oracle, _ = tree
    for q, qd, _ in states(module.n, 3):
        C = module.C(q, qd)
        assert relative_error(C, christoffel(oracle.M, q, qd)) < 1e-6
        step = 1e-6
        Mdot = (module.M(q + step * qd) - module.M(q - step * qd)) / (2 * step)
        S = Mdot - 2 * C
        assert np.abs(S + S.T).max() < 1e-6 * max(1.0, np.abs(Mdot).max())
        M = module.M(q)
        assert np.array_equal(M, M.T) and np.linalg.eigvalsh(M).min() > 0


@pytest.mark.slow
def test_frames_are_the_leaf_links(tree):
    module, oracle, _ = tree
    assert module.forward_kinematics(np.zeros(module.n)).shape == (len(module.frame_names), 4, 4)
    for q, qd, _ in states(module.n, 3):
        frames_at_state_agree(module, oracle, q, qd)


@pytest.mark.slow
def test_derivatives_agree_with_pinocchio(tree):
    module, oracle, _ = tree
    model, data = oracle.model, oracle.model.createData()
    for q, qd, qdd in states(module.n, 2):  # a continuous joint's tangent is its angle: Pinocchio's columns are ∂/∂q
        dq, dv, _ = pin.computeRNEADerivatives(model, data, oracle.configuration(q), qd, qdd)
        tau_q, tau_qd = module.inverse_dynamics_derivatives(q, qd, qdd)
        damping = np.diag(model.damping)
        assert relative_error(tau_q, dq) < 1e-10 and relative_error(tau_qd, dv + damping) < 1e-10
        assert relative_error(module.mass_matrix_inverse(q), np.linalg.inv(oracle.M(q))) < 1e-9


def test_branches_are_structural_zeros_never_computed():
    """M of joints on different branches is zero by structure: no operation in M's kernel, and the
    LᵀDL factorisation of forward dynamics fills none of them in."""
    text = random_tree_urdf(1, 6)
    chain = parse_urdf(text, "tree.urdf").chain
    kernels = {k.name: k for k in derive_kernels(rrpgen.Robot(chain)).kernels}
    M = kernels["M"]
    n = chain.n
    related = {(i, j) for i in range(n) for j in range(n) if i in chain.ancestors(j) or j in chain.ancestors(i)}
    for k, entry in enumerate(M.results):
        if (k // n, k % n) not in related:
            assert entry == 0
    assert len(related) < n * n
    assert kernels["forward_dynamics"].ops < kernels["M"].ops + kernels["inverse_dynamics"].ops + n * n * 4


def test_the_sparse_factorisation_is_the_trees_and_solves_coupled_ones():
    """``solve_sparse`` (LᵀDL over M's own nonzeros) is ``solve_tree`` statement for statement on a
    tree's M, and on a coupled tree's M (mimic joints: no parents array) solves M x = b."""
    chain = parse_urdf(random_tree_urdf(1, 6), "tree.urdf").chain
    dynamics = derive(chain)
    rhs = [dynamics.tape.let(t - b) for t, b in zip(dynamics.tau_in, dynamics.bias)]
    assert solve_sparse(dynamics.tape, dynamics.M, rhs) == list(dynamics.qdd)  # the same temps: nothing new recorded
    coupled = derive(parse_urdf(random_tree_urdf(2, 6, mimic=2), "mimic.urdf").chain)
    rng = np.random.default_rng(0)
    coordinates = coupled.coordinates
    inputs = {s: rng.uniform(-1, 1, 4) for s in (*coordinates.q, *coordinates.qd, *coupled.tau_in)}
    rhs = [coupled.tape.let(t - b) for t, b in zip(coupled.tau_in, coupled.bias)]
    M = np.array(coupled.tape.evaluate([e for row in coupled.M for e in row], inputs)).T.reshape(4, coordinates.n, coordinates.n)
    x = np.array(coupled.tape.evaluate(solve_sparse(coupled.tape, coupled.M, rhs), inputs)).T
    b = np.array(coupled.tape.evaluate(rhs, inputs)).T
    np.testing.assert_allclose(np.einsum("sij,sj->si", M, x), b, rtol=0, atol=1e-12 * np.abs(b).max())


@pytest.mark.slow
@pytest.mark.parametrize("seed, convention", [(41, "modified"), (42, "standard")])
def test_dh_trees_agree_with_pinocchio(seed, convention, tmp_path):
    """DH rows with parent: (Khalil and Kleinfinger's gamma, b under modified DH; a placement under
    standard DH) against a Pinocchio model built from the same rows with numpy."""
    text = random_tree_arm(seed, 6, convention)
    path = tmp_path / "tree.yaml"
    path.write_text(text)
    module, oracle = rrpgen.build(path), PinocchioArm(parse_spec(text))
    assert len(module.frame_names) >= 2
    for q, qd, qdd in states(module.n):
        tau = oracle.tau(q, qd, qdd)
        assert relative_error(module.M(q), oracle.M(q)) < 1e-12
        assert relative_error(module.C(q, qd) @ qd, oracle.Cqd(q, qd)) < 1e-12
        assert relative_error(module.inverse_dynamics(q, qd, qdd), tau) < 1e-12
        assert relative_error(module.forward_dynamics(q, qd, tau), qdd) < 1e-10


def test_a_serial_spec_is_the_chain_it_was():
    """Rows without parent (or naming the row above) are a chain: same model, same kernels."""
    text = random_arm(5, 4, "modified")
    named = text.replace("  - name: j2\n", "  - name: j2\n    parent: j1\n")
    assert replace(chain_from_dh(parse_spec(text)), source_hash="") == replace(chain_from_dh(parse_spec(named)), source_hash="")


TREE_ERRORS = {
    "unknown parent": ("    parent: j9\n", "links[1].parent: expected base or the name of a link above this one, got 'j9'"),
    "a parent below": ("    parent: j3\n", "links[1].parent: expected base or the name of a link above this one"),
    "placement under modified DH": ("    placement: {xyz: [0, 0, 1]}\n", "links[1].placement: not a modified DH key"),
}


@pytest.mark.parametrize("case", sorted(TREE_ERRORS))
def test_bad_tree_rows_are_one_line(case, tmp_path, capsys):
    extra, expected = TREE_ERRORS[case]
    path = tmp_path / "bad.yaml"
    path.write_text(random_arm(6, 3, "modified").replace("  - name: j2\n", "  - name: j2\n" + extra))
    assert_refused(capsys, path, expected)


def test_standard_trees_refuse_gamma_and_a_tool(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(random_arm(6, 3, "standard").replace("  - name: j2\n", "  - name: j2\n    gamma: 0.3\n"))
    assert_refused(capsys, path, "links[1].gamma: not a standard DH key; a standard DH tree places a row with placement")
    path.write_text(random_tree_arm(6, 3, "standard").replace("links:\n", "tool: {xyz: [0, 0, 1]}\nlinks:\n"))
    assert_refused(capsys, path, "tool: a tree has a frame at each leaf link")


@pytest.mark.slow
def test_tips_keep_the_branches_that_lead_to_them(tmp_path):
    """--tips A,B (tip= a list in Python, tip: a list in a YAML spec): the joints on the way to A and
    B move, the others are held and merged; one tip is a chain."""
    from rrpgen.cli import main

    text = random_tree_urdf(2, 6)
    full = parse_urdf(text, "tree.urdf").chain
    ends = [name for name, _, _ in full.frames]
    two = parse_urdf(text, "tree.urdf", tip=ends[:2]).chain
    assert [name for name, _, _ in two.frames] == ends[:2] and two.n < full.n
    kept = {j.name for end in ends[:2] for j in full.joints
            if full.joint_names.index(j.name) in full.ancestors(next(b for n, b, _ in full.frames if n == end))}
    assert set(two.joint_names) == kept
    one = parse_urdf(text, "tree.urdf", tip=ends[:1]).chain
    assert one.serial and not one.frames
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    spec = tmp_path / "tree.yaml"
    spec.write_text(f"urdf: tree.urdf\ntip: [{ends[0]}, {ends[1]}]\n")
    from rrpgen.frontends.robot import load_robot
    assert load_robot(spec).chain.joint_names == two.joint_names
    assert main(["show", str(path), "--tips", f"{ends[0]},{ends[1]}", "--simplify", "0"]) == 0
