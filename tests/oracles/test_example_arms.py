"""The example arms (RRP, PUMA 560, Stanford, Panda) against Pinocchio built from the same spec.

Each spec in examples/ is compiled once (module-scoped fixture) and compared at random states:
M, C(q, qd) qd, g, inverse and forward dynamics and both energies to 1e-9 relative, and the
matrix C to the Christoffel symbols of Pinocchio's M by central differences.
"""

from __future__ import annotations

import numpy as np
import pytest
from support import ROOT

import rrpgen  # noqa: E402
from rrpgen.frontends.spec import load_spec  # noqa: E402
from rrpgen.testing.pinocchio import PinocchioArm

EXAMPLES = ROOT / "examples"
ARMS = ["rrp", "puma560", "stanford", "panda"]
STATES = 10
TOL = 1e-9
TOL_CHRISTOFFEL = 1e-6


def relative(actual, reference) -> float:
    """max |actual - reference|, relative to max(1, max |reference|)."""
    actual, reference = np.asarray(actual, float), np.asarray(reference, float)
    assert actual.shape == reference.shape
    return float(np.max(np.abs(actual - reference)) / max(1.0, float(np.max(np.abs(reference)))))


@pytest.fixture(scope="module", params=ARMS)
def arm(request):
    path = EXAMPLES / f"{request.param}.yaml"
    spec = load_spec(path)
    return spec, rrpgen.build(path), PinocchioArm(spec)


def random_states(spec, seed: int):
    """``STATES`` triples (q, qd, qdd): angles in [-pi, pi], prismatic strokes in [0.1, 0.9] m."""
    rng = np.random.default_rng(seed)
    n = spec.n
    prismatic = np.array([link.joint == "prismatic" for link in spec.links])
    q = np.where(prismatic, rng.uniform(0.1, 0.9, (STATES, n)), rng.uniform(-np.pi, np.pi, (STATES, n)))
    return q, rng.normal(size=(STATES, n)), rng.normal(size=(STATES, n))


@pytest.mark.slow
def test_spec_names_its_sources(arm):
    spec, module, _ = arm
    path = EXAMPLES / f"{spec.name}.yaml"
    assert path.read_text().startswith("#"), "an example spec starts with a comment naming its sources"
    assert module.n == spec.n and tuple(module.joint_names) == spec.joint_names


@pytest.mark.slow
def test_agrees_with_pinocchio(arm):
    spec, module, oracle = arm
    for q, qd, qdd in zip(*random_states(spec, 11)):
        M = oracle.M(q)
        assert relative(module.M(q), M) < TOL
        assert relative(module.g(q), oracle.g(q)) < TOL
        assert relative(module.C(q, qd) @ qd, oracle.Cqd(q, qd)) < TOL
        tau = oracle.tau(q, qd, qdd)
        assert relative(module.inverse_dynamics(q, qd, qdd), tau) < TOL
        assert relative(module.forward_dynamics(q, qd, tau), oracle.qdd(q, qd, tau)) < TOL
        assert relative(module.forward_dynamics(q, qd, tau), qdd) < TOL
        assert relative(module.kinetic_energy(q, qd), oracle.kinetic(q, qd)) < TOL
        assert relative(module.potential_energy(q), oracle.potential(q)) < TOL


@pytest.mark.slow
def test_C_is_the_christoffel_matrix(arm):
    spec, module, oracle = arm
    for q, qd, _ in zip(*random_states(spec, 12)):
        assert relative(module.C(q, qd), oracle.christoffel(q, qd)) < TOL_CHRISTOFFEL


@pytest.mark.slow
def test_batch_matches_single_states(arm):
    spec, module, oracle = arm
    q, qd, qdd = random_states(spec, 13)
    tau = module.inverse_dynamics(q, qd, qdd)
    assert tau.shape == (STATES, spec.n)
    assert module.M(q).shape == (STATES, spec.n, spec.n)
    for k in range(STATES):
        assert relative(tau[k], oracle.tau(q[k], qd[k], qdd[k])) < TOL
    assert relative(module.forward_dynamics(q, qd, tau), qdd) < TOL
