"""Properties that hold by construction, checked numerically on generated modules."""

from __future__ import annotations

import numpy as np
import pytest
from support import ROOT, random_arm, relative_error

import rrpgen


@pytest.fixture(scope="module", params=["rrp", "standard-5", pytest.param("modified-6", marks=pytest.mark.slow)])
def module(request, tmp_path_factory):
    if request.param == "rrp":
        return rrpgen.build(ROOT / "examples" / "rrp.yaml")
    convention, n = request.param.split("-")
    path = tmp_path_factory.mktemp("props") / "arm.yaml"
    path.write_text(random_arm(int(n) * 7, int(n), convention))
    return rrpgen.build(path)


def states(module, count=6, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (count, 3, module.n))


def test_mass_matrix_symmetric_positive_definite(module):
    for q, _, _ in states(module):
        M = module.M(q)
        assert np.array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0


def test_mdot_minus_2c_is_skew(module):
    h = 1e-6
    for q, qd, _ in states(module):
        Mdot = (module.M(q + h * qd) - module.M(q - h * qd)) / (2 * h)
        N = Mdot - 2 * module.C(q, qd)
        assert relative_error(N + N.T, np.zeros_like(N)) < 1e-7
        assert np.abs(N).max() > 1e-6  # the test means something: N itself is not zero


def test_c_qd_is_the_newton_euler_bias(module):
    for q, qd, _ in states(module):
        bias = module.inverse_dynamics(q, qd, np.zeros(module.n)) - module.g(q)
        assert relative_error(module.C(q, qd) @ qd, bias) < 1e-12


def test_gravity_is_the_gradient_of_the_potential(module):
    h = 1e-6
    for q, _, _ in states(module):
        gradient = [(module.potential_energy(q + h * e) - module.potential_energy(q - h * e)) / (2 * h) for e in np.eye(module.n)]
        assert relative_error(module.g(q), gradient) < 1e-7


def test_kinetic_energy_is_the_quadratic_form_of_M(module):
    for q, qd, _ in states(module):
        assert relative_error(module.kinetic_energy(q, qd), 0.5 * qd @ module.M(q) @ qd) < 1e-12


def test_forward_dynamics_inverts_inverse_dynamics(module):
    for q, qd, qdd in states(module):
        tau = module.inverse_dynamics(q, qd, qdd)
        assert relative_error(module.forward_dynamics(q, qd, tau), qdd) < 1e-10
        assert relative_error(module.M(q) @ qdd + module.C(q, qd) @ qd + module.g(q), tau) < 1e-12
