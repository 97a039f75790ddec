"""Generated modules against independent models: the paper's closed forms and Pinocchio."""

from __future__ import annotations

import numpy as np
import pytest
from support import ROOT, random_arm, relative_error

import rrpgen
from rrpgen.frontends.spec import load_spec
from rrpgen.testing.pinocchio import PinocchioArm

RRP = ROOT / "examples" / "rrp.yaml"


@pytest.fixture(scope="module")
def rrp():
    return rrpgen.build(RRP)


def paper_closed_forms(q, p):
    """M and g of the RRP arm as the paper's Eq. 9 and Eqs. 3-4 give them (rrp-paper.md)."""
    _, t2, d3 = q
    s2, c2 = np.sin(t2), np.cos(t2)
    k = p["l3"] ** 2 / 4 - p["l3"] * d3 + d3**2
    D11 = (p["Izz1"] + p["m2"] * p["d2"] ** 2 / 4 + s2**2 * (p["Ixx2"] + p["Ixx3"] + p["m3"] * k)
           + c2**2 * (p["Iyy2"] + p["Izz3"]) + p["m3"] * p["d2"] ** 2)
    D12 = 0.5 * p["d2"] * p["m3"] * c2 * (p["l3"] - 2 * d3)
    D13 = -p["d2"] * p["m3"] * s2
    D22 = p["m3"] * k + p["Izz2"] + p["Iyy3"]
    M = np.array([[D11, D12, D13], [D12, D22, 0], [D13, 0, p["m3"]]])
    g = np.array([0, 0.5 * p["g"] * p["m3"] * (p["l3"] - 2 * d3) * s2, p["g"] * p["m3"] * c2])
    return M, g


def test_rrp_matches_the_paper(rrp):
    values = {symbol.name: float(value) for symbol, value in load_spec(RRP).parameters}
    rng = np.random.default_rng(7)
    for q in rng.uniform([-np.pi, -np.pi, -0.3], [np.pi, np.pi, 0.6], (25, 3)):
        M, g = paper_closed_forms(q, values)
        assert relative_error(rrp.M(q), M) < 1e-12
        assert relative_error(rrp.g(q), g) < 1e-12


ARMS = [
    ("modified", 4, None), ("standard", 4, None), ("modified", 6, "RRPRRR"), ("standard", 6, "RPRRRR"),
    ("standard", 3, "PPP"), ("modified", 7, None), ("standard", 2, "RP"), ("modified", 1, "R"),
]


@pytest.fixture(scope="module", params=range(len(ARMS)), ids=[f"{c}-{n}{'-' + j if j else ''}" for c, n, j in ARMS])
def arm(request, tmp_path_factory):
    convention, n, joints = ARMS[request.param]
    path = tmp_path_factory.mktemp("arms") / "arm.yaml"
    path.write_text(random_arm(100 + request.param, n, convention, joints))
    return rrpgen.build(path), PinocchioArm(load_spec(path))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_agrees_with_pinocchio(arm, seed):
    module, oracle = arm
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (3, module.n))
    assert relative_error(module.M(q), oracle.M(q)) < 1e-9
    assert relative_error(module.g(q), oracle.g(q)) < 1e-9
    assert relative_error(module.C(q, qd) @ qd, oracle.Cqd(q, qd)) < 1e-9
    assert relative_error(module.inverse_dynamics(q, qd, qdd), oracle.tau(q, qd, qdd)) < 1e-9
    assert relative_error(module.forward_dynamics(q, qd, qdd), oracle.qdd(q, qd, qdd)) < 1e-9
    assert relative_error(module.kinetic_energy(q, qd), oracle.kinetic(q, qd)) < 1e-9
    assert relative_error(module.potential_energy(q), oracle.potential(q)) < 1e-9


@pytest.mark.slow
def test_C_is_the_christoffel_matrix(arm):
    module, oracle = arm
    rng = np.random.default_rng(11)
    for q, qd in rng.uniform(-1.5, 1.5, (3, 2, module.n)):
        assert relative_error(module.C(q, qd), oracle.christoffel(q, qd)) < 1e-6


@pytest.mark.slow
def test_the_two_derivations_agree(tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text(random_arm(5, 5, "standard", "RRPRR"))
    fast, paper = rrpgen.build(path), rrpgen.build(path, method="lagrange")
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-1, 1, (3, 20, 5))
    for name, args in [("M", (q,)), ("C", (q, qd)), ("g", (q,)), ("inverse_dynamics", (q, qd, qdd)),
                       ("forward_dynamics", (q, qd, qdd)), ("kinetic_energy", (q, qd)), ("potential_energy", (q,))]:
        assert relative_error(getattr(fast, name)(*args), getattr(paper, name)(*args)) < 1e-10, name
