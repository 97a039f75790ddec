"""Robot descriptions as published: every URDF of example-robot-data (the robots Pinocchio and
Crocoddyl are tested on) is read, or refused with one line naming the file and what is wrong, never
a traceback; and the arms and a quadruped built from them (on a fixed base, and Solo 12 on a
floating one) agree with Pinocchio's own reading of the same files.  ``RRPGEN_SWEEP=all`` builds every readable robot of at most 12 joints instead of
the sample, ``RRPGEN_SWEEP=large`` every one of more (minutes per robot: hands, humanoids, mobile
manipulators on a fixed base)."""

from __future__ import annotations

import os
from importlib import metadata
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from support import assert_close

import rrpgen
from rrpgen.errors import RrpgenError
from rrpgen.frontends.robot import load_robot
from rrpgen.testing.pinocchio import PinocchioUrdf


def _urdfs() -> dict[str, Path]:
    """The URDFs of the installed example-robot-data, by their path below ``robots/``."""
    try:
        files = metadata.distribution("example-robot-data").files or []
    except metadata.PackageNotFoundError:
        return {}
    found = {}
    for file in files:
        text = str(file)
        if text.endswith(".urdf") and "/robots/" in text:
            found[text.split("/robots/", 1)[1]] = Path(file.locate())
    return dict(sorted(found.items()))


URDFS = _urdfs()
pytestmark = pytest.mark.skipif(not URDFS, reason="example-robot-data is not installed (pip install '.[test]')")
SAMPLE = ("ur_description/urdf/ur5_robot.urdf", "z1_description/urdf/z1.urdf", "xarm_description/urdf/xarm7.urdf",
          "so_arm_description/urdf/so101.urdf", "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
          "solo_description/robots/solo.urdf")
"""Built and compared with Pinocchio: arms of four makers, a pendulum of continuous joints, a quadruped tree."""


def test_the_package_holds_the_published_robots():
    assert len(URDFS) >= 60
    assert set(SAMPLE) <= set(URDFS)


@pytest.mark.parametrize("name", list(URDFS))
def test_every_published_urdf_is_read_or_refused_in_one_line(name):
    try:
        robot = load_robot(URDFS[name])
    except RrpgenError as error:
        message = str(error)
        assert "\n" not in message and str(URDFS[name]) in message
        return
    oracle = PinocchioUrdf(URDFS[name].read_text())  # the whole tree on a fixed base, as rrpgen reads it
    assert robot.joint_names == oracle.joint_names
    assert robot.n == oracle.n


AMPLIFICATION = 1e5
"""How much τ's round-off may grow in the q̈ it determines: cond(M) |τ| / |M q̈|.  Beyond it (iCub:
cond(M) = 3e7; the Allegro hand: friction of 10 N m on fingers of grams) no solver of
M q̈ = τ - b recovers q̈ to 1e-10, and forward dynamics is compared by its residual M q̈ against
M q̈_ref = τ - b (the backward error), relative to |τ|."""


def _agree(module, oracle, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-1.2, 1.2, (3, module.n))
        M = oracle.M(q)
        assert_close(module.M(q), M)
        assert_close(module.g(q), oracle.g(q))
        assert_close(module.C(q, qd) @ qd, oracle.Cqd(q, qd))
        tau = oracle.tau(q, qd, qdd)
        assert_close(module.inverse_dynamics(q, qd, qdd), tau)
        if np.any(np.diag(M) == 0):  # joints that move no mass (Romeo's hands): no forward dynamics, as rrpgen warns
            assert not np.all(np.isfinite(module.forward_dynamics(q, qd, tau)))
        elif np.linalg.cond(M) * np.abs(tau).max() > AMPLIFICATION * np.abs(M @ qdd).max():
            residual = M @ (module.forward_dynamics(q, qd, tau) - qdd)
            assert np.abs(residual).max() <= 1e-10 * max(1.0, np.abs(tau).max())
        else:
            assert_close(module.forward_dynamics(q, qd, tau), qdd)


def _built() -> list[str]:
    """The robots to build: the sample, or by ``RRPGEN_SWEEP`` every readable one of at most 12
    joints (``all``) or of more (``large``)."""
    sweep = os.environ.get("RRPGEN_SWEEP")
    if sweep not in ("all", "large"):
        return list(SAMPLE)
    names = []
    for name, path in URDFS.items():
        try:
            if (load_robot(path).n <= 12) == (sweep == "all"):
                names.append(name)
        except RrpgenError:
            pass
    return names


@pytest.mark.slow
@pytest.mark.parametrize("name", _built())
def test_published_robots_agree_with_pinocchios_reading(name):
    module = rrpgen.build(URDFS[name])
    oracle = PinocchioUrdf(URDFS[name].read_text())
    assert module.joint_names == oracle.joint_names
    _agree(module, oracle)


@pytest.mark.slow
def test_a_quadruped_on_a_floating_base_agrees_with_pinocchios_free_flyer():
    """Solo 12 as published, its base link free: M, g, C, τ and forward dynamics against Pinocchio's
    reading of the file on a ``JointModelFreeFlyer``."""
    path = URDFS["solo_description/robots/solo12.urdf"]
    module, oracle = rrpgen.build(path, floating_base=True), PinocchioUrdf(path.read_text(), floating_base=True)
    assert module.joint_names == oracle.joint_names and (module.nq, module.nv) == (19, 18)
    rng = np.random.default_rng(4)
    for _ in range(3):
        q = np.concatenate([rng.uniform(-1, 1, 3), rng.normal(size=4), rng.uniform(-1.2, 1.2, 12)])
        v, a = rng.uniform(-1.2, 1.2, (2, 18))
        x = oracle.configuration(q)
        assert_close(module.M(q), oracle.M(q))
        assert_close(module.g(q), oracle.g(q))
        assert_close(module.C(q, v), pin.computeCoriolisMatrix(oracle.model, oracle.model.createData(), x, v))
        tau = oracle.tau(q, v, a)
        assert_close(module.inverse_dynamics(q, v, a), tau)
        assert_close(module.forward_dynamics(q, v, tau), a)
