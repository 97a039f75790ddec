"""Derivatives of the dynamics, M⁻¹ and terms: against Pinocchio's computeRNEADerivatives,
computeABADerivatives and computeMinverse (with model.armature and the friction formula), and
against central differences of the compiled inverse and forward dynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import ROOT, assert_matches_single, random_arm, with_joint_terms

import rrpgen
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing.pinocchio import PinocchioArm

EXAMPLES = ROOT / "examples"


def symmetric(upper: np.ndarray) -> np.ndarray:
    """Pinocchio fills only the upper triangle of M and M⁻¹."""
    return np.triu(upper) + np.triu(upper, 1).T


def close(value, reference, rtol: float = 1e-9) -> None:
    np.testing.assert_allclose(value, reference, rtol=0, atol=rtol * max(1.0, np.abs(reference).max()))


def check_against_pinocchio(module, oracle, rng, viscous=None, coulomb=None, states: int = 4) -> None:
    n = module.n
    viscous = np.zeros(n) if viscous is None else viscous
    coulomb = np.zeros(n) if coulomb is None else coulomb
    for _ in range(states):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.normal(size=n), rng.normal(size=n)
        dq, dv, da = pin.computeRNEADerivatives(oracle.model, oracle.data, q, qd, qdd)
        dtau_dq, dtau_dqd = module.inverse_dynamics_derivatives(q, qd, qdd)
        close(dtau_dq, dq)
        close(dtau_dqd, dv + np.diag(viscous))
        close(module.M(q), symmetric(da))
        tau = module.inverse_dynamics(q, qd, qdd)
        friction = viscous * qd + coulomb * np.sign(qd)
        pin.computeABADerivatives(oracle.model, oracle.data, q, qd, tau - friction)
        Minv = symmetric(oracle.data.Minv)
        dqdd_dq, dqdd_dqd, dqdd_dtau = module.forward_dynamics_derivatives(q, qd, tau)
        close(dqdd_dq, oracle.data.ddq_dq)
        close(dqdd_dqd, oracle.data.ddq_dv - Minv @ np.diag(viscous))
        close(dqdd_dtau, Minv)
        close(module.mass_matrix_inverse(q), symmetric(pin.computeMinverse(oracle.model, oracle.data, q)))


@pytest.mark.slow
@pytest.mark.parametrize("seed, convention", [(41, "modified"), (42, "standard")])
def test_random_arms_against_pinocchio(seed, convention, tmp_path):
    text = random_arm(seed, 5, convention)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    module = rrpgen.build(path, derivatives=True)
    check_against_pinocchio(module, PinocchioArm(parse_spec(text)), np.random.default_rng(seed))


@pytest.mark.slow
def test_friction_and_armature(tmp_path):
    text, viscous, coulomb, armature = with_joint_terms(random_arm(43, 4, "modified"), 43)
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    module = rrpgen.build(path, derivatives=True)
    oracle = PinocchioArm(parse_spec(text))
    oracle.model.armature = armature
    oracle.data = oracle.model.createData()
    check_against_pinocchio(module, oracle, np.random.default_rng(43), viscous, coulomb)


@pytest.mark.slow
def test_panda_against_pinocchio_and_differences():
    module = rrpgen.build(EXAMPLES / "panda.yaml", derivatives=True)
    rng = np.random.default_rng(44)
    check_against_pinocchio(module, PinocchioArm(parse_spec((EXAMPLES / "panda.yaml").read_text())), rng, states=3)
    q, qd, x = rng.uniform(-1, 1, (3, 7))
    step = 1e-6
    for function, derivatives in ((module.inverse_dynamics, module.inverse_dynamics_derivatives),
                                  (module.forward_dynamics, module.forward_dynamics_derivatives)):
        analytic = derivatives(q, qd, x)
        for k, vary in enumerate((0, 1, 2) if function is module.forward_dynamics else (0, 1)):
            columns = []
            for j in range(7):
                e = np.zeros(7)
                e[j] = step
                args_plus, args_minus = [q, qd, x], [q, qd, x]
                args_plus[vary], args_minus[vary] = args_plus[vary] + e, args_minus[vary] - e
                columns.append((function(*args_plus) - function(*args_minus)) / (2 * step))
            np.testing.assert_allclose(analytic[k], np.array(columns).T, rtol=1e-6, atol=1e-6)


@pytest.mark.slow
def test_batches_and_out(tmp_path):
    module = rrpgen.build(EXAMPLES / "rrp.yaml", derivatives=True, terms=True)
    rng = np.random.default_rng(45)
    Q, QD, X = rng.uniform(-1, 1, (3, 6000, 3))
    batch = module.forward_dynamics_derivatives(Q, QD, X, threads=2)
    assert [part.shape for part in batch] == [(6000, 3, 3)] * 3
    for k in (0, 4321):
        for part, single in zip(batch, module.forward_dynamics_derivatives(Q[k], QD[k], X[k])):
            assert_matches_single(part[k], single, module.M(Q[k]), f"forward_dynamics_derivatives, state {k}")
    out = np.empty((6000, 2 * 9))
    dq, dqd = module.inverse_dynamics_derivatives(Q, QD, X, out=out)
    assert np.shares_memory(dq, out) and np.shares_memory(dqd, out)
    assert_matches_single(dqd[17], module.inverse_dynamics_derivatives(Q[17], QD[17], X[17])[1], what="dtau/dqd")
    M, C, g = module.terms(Q, QD)
    np.testing.assert_allclose(M, module.M(Q), rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(C, module.C(Q, QD), rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(g, module.g(Q), rtol=1e-13, atol=1e-14)
    single = module.terms(Q[3], QD[3])
    assert [part.shape for part in single] == [(3, 3), (3, 3), (3,)]
    for part, whole in zip(single, (M, C, g)):
        assert_matches_single(part, whole[3], what="terms")


@pytest.mark.slow
def test_coulomb_friction_has_no_dirac_delta(tmp_path):
    """sign(qd) counts as constant: its derivative is 0, not sympy's DiracDelta, in the C."""
    text = ("name: coulomb\nconvention: modified\nlinks:\n"
            "  - {joint: revolute, mass: 1, com: [0.3, 0, 0], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}, "
            "friction: {viscous: 0.4, coulomb: 0.7}}\n")
    path = tmp_path / "coulomb.yaml"
    path.write_text(text)
    module = rrpgen.build(path, derivatives=True)
    dq, dqd = module.inverse_dynamics_derivatives(np.array([0.2]), np.array([0.0]), np.array([1.0]))
    assert np.isfinite(dq).all() and dqd[0, 0] == pytest.approx(0.4)


def test_only_on_request():
    plain = rrpgen.build(EXAMPLES / "rrp.yaml")
    assert not any(hasattr(plain, name) for name in ("terms", "inverse_dynamics_derivatives", "mass_matrix_inverse"))


@pytest.mark.slow
def test_the_derivatives_take_a_bodys_frame_where_c_keeps_the_bases(monkeypatch):
    """The UR5's C is cheapest in the base's frame, its derivatives in its second body's: 2,779
    operations for ∂τ and 4,872 for ∂q̈ against 3,044 and 5,098 with both in the base's frame; the
    module agrees with Pinocchio."""
    from collections import OrderedDict

    from rrpgen import compiler
    from rrpgen.derive import rnea_derivatives
    from rrpgen.frontends.robot import load_robot
    from rrpgen.testing.pinocchio import PinocchioUrdf

    path = EXAMPLES / "ur5.urdf"

    def counts() -> dict[str, int]:
        kernels = compiler.derive_kernels(load_robot(path), compiler.Options(derivatives=True)).kernels
        return {k.name: k.ops for k in kernels if k.name.endswith("_derivatives")}

    module = rrpgen.build(path, derivatives=True)
    assert counts() == {"inverse_dynamics_derivatives": 2779, "forward_dynamics_derivatives": 4872}
    check_against_pinocchio(module, PinocchioUrdf(path.read_text()), np.random.default_rng(46), states=2)
    monkeypatch.setattr(compiler, "_derived", OrderedDict())  # derived again, every frame the base's
    monkeypatch.setattr(rnea_derivatives, "reference_candidates", lambda chain, count=2: [(-1,) * len(chain.roots)] * 2)
    assert counts() == {"inverse_dynamics_derivatives": 3044, "forward_dynamics_derivatives": 5098}
