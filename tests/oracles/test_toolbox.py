"""The Robotics Toolbox for Python's DH models that have dynamics, built from their published tables
with their drive data (``rrpgen.testing.toolbox``: motor-side viscous friction G² B, asymmetric
Coulomb friction |G| Tc±, rotor inertia G² Jm, negative gear ratios as the Puma 560's) on a rotated
and lifted base, under tilted gravity, against the Toolbox's own Python Newton-Euler
(``rne_python``; its compiled ``rne`` gets gravity wrong with a rotated base and a prismatic first
joint, the P8), ``fkine`` and ``jacob0``, at random states."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from support import relative_error

rtb = pytest.importorskip("roboticstoolbox", minversion="1.5")
SE3 = pytest.importorskip("spatialmath").SE3

import rrpgen  # noqa: E402
from rrpgen.frontends.spec import parse_spec  # noqa: E402
from rrpgen.testing.toolbox import spec_from_toolbox  # noqa: E402

GRAVITY = [0.4, -0.3, -9.7]


def toolbox_model(name: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return getattr(rtb.models.DH, name)()


def with_dynamics() -> list[str]:
    """The Toolbox's DH models with a link of non-zero mass."""
    names = []
    for name in sorted(dir(rtb.models.DH)):
        model = getattr(rtb.models.DH, name)
        if isinstance(model, type) and issubclass(model, rtb.DHRobot) and any(link.m for link in toolbox_model(name).links):
            names.append(name)
    return names


MODELS = with_dynamics()


def test_the_published_models_with_drive_data_are_among_them():
    assert {"Puma560", "Stanford", "P8", "Panda"} <= set(MODELS)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:.*(break the triangle inequality|M\\(q\\) is singular at every):RuntimeWarning")
@pytest.mark.parametrize("name", MODELS)
def test_toolbox_model_agrees_with_rne_python(name, tmp_path):
    robot = toolbox_model(name)
    robot.base = SE3.Rx(0.3) * SE3.Ry(-0.2) * SE3.Trans(0.1, -0.2, 0.5) * robot.base
    text = spec_from_toolbox(robot, gravity=GRAVITY)
    spec = parse_spec(text)
    for link, row in zip(robot.links, spec.links):  # the drive data reach the spec, on the joint side
        ratio = abs(float(link.G))
        plus, minus = float(row.coulomb + row.coulomb_offset), float(row.coulomb_offset - row.coulomb)
        assert (plus, minus) == pytest.approx((ratio * link.Tc[0], ratio * link.Tc[1]), rel=1e-14, abs=1e-300)
        assert float(row.viscous) == pytest.approx(ratio**2 * link.B, rel=1e-14)
        assert float(row.armature) == pytest.approx(ratio**2 * link.Jm, rel=1e-14)
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    module = rrpgen.build(path)
    n = robot.n
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.normal(size=n), rng.normal(size=n)
        rest = np.zeros(n)
        tau = robot.rne_python(q, qd, qdd, gravity=GRAVITY)
        assert relative_error(module.inverse_dynamics(q, qd, qdd), tau) <= 1e-10, "tau"
        assert relative_error(module.g(q), robot.rne_python(q, rest, rest, gravity=GRAVITY)) <= 1e-10, "g"
        M = np.array([robot.rne_python(q, rest, e, gravity=[0, 0, 0]) for e in np.eye(n)]).T
        assert relative_error(module.M(q), M) <= 1e-10, "M"
        assert relative_error(module.forward_kinematics(q), robot.fkine(q).A) <= 1e-12, "fkine"
        assert relative_error(module.jacobian(q), robot.jacob0(q)) <= 1e-12, "jacob0"
