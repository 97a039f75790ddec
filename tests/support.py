"""Helpers of the tests: the repository's root, the comparisons of a batch with single calls,
the refusal of a bad description, the SIMD lanes of a build; and, re-exported from
``rrpgen.testing`` (what the benchmarks share), random arms and the relative error."""

from __future__ import annotations

import functools
import re
import shlex
import subprocess
import sysconfig
from pathlib import Path

import numpy as np

from rrpgen.testing import random_arm, relative_error

__all__ = ["BATCH", "ROOT", "SIMD_TOLERANCE", "assert_matches_single", "assert_refused", "frames_agree", "lanes", "random_arm",
           "relative_error", "with_joint_terms"]

ROOT = Path(__file__).resolve().parent.parent


SIMD_TOLERANCE = 1e-13
"""How far a state of a batch may be from the single call: the extension's batches run the SIMD
path, whose sin and cos are within 1 ulp of libm's (tests/test_simd.py)."""


def assert_matches_single(row, single, mass=None, what: str = "") -> None:
    """A state ``row`` of a batch against the ``single`` call of the same kernel: within
    SIMD_TOLERANCE of max(1, |single|); for a kernel that applies M^-1 (pass M as ``mass``), the
    residual mass (row - single) within SIMD_TOLERANCE of max(1, |mass single|), since M's
    conditioning magnifies a one-ulp difference of sin/cos in the result itself."""
    row, single = np.asarray(row, float), np.asarray(single, float)
    assert row.shape == single.shape, what
    difference, scale = row - single, single
    if mass is not None:
        mass = np.asarray(mass, float)
        difference, scale = mass @ difference.reshape(len(mass), -1), mass @ single.reshape(len(mass), -1)
    error = float(np.max(np.abs(difference), initial=0.0)) / max(1.0, float(np.max(np.abs(scale), initial=0.0)))
    assert error <= SIMD_TOLERANCE, f"{what}: {error:.2e} from the single call"


def frames_at_state_agree(module, oracle, q, qd):
    """The pose, LOCAL_WORLD_ALIGNED Jacobian and classical acceleration (J̇ q̇) of each of
    ``module``'s frames against the body frames of those names in ``oracle``'s Pinocchio model, at
    one state; returns Pinocchio's data at that state."""
    import pinocchio as pin

    model, data = oracle.model, oracle.model.createData()
    x = oracle.configuration(q)
    pin.forwardKinematics(model, data, x, qd, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    T, J, a = module.forward_kinematics(q), module.jacobian(q), module.jacobian_dot_qd(q, qd)
    for k, name in enumerate(module.frame_names):
        frame = model.getFrameId(name, pin.FrameType.BODY)
        np.testing.assert_allclose(T[k], data.oMf[frame].homogeneous, rtol=0, atol=1e-12)
        np.testing.assert_allclose(J[k], pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL_WORLD_ALIGNED),
                                   rtol=0, atol=1e-12)
        pin.forwardKinematics(model, data, x, qd, np.zeros(model.nv))
        np.testing.assert_allclose(a[k], pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).vector,
                                   rtol=0, atol=1e-11)
    return data


def frames_agree(module, oracle, names: tuple[str, ...], seed: int) -> None:
    """``module``'s pose, Jacobian and J̇ q̇ of each frame of ``names`` against the frames of those
    names in the Pinocchio model of ``oracle`` (a ``rrpgen.testing.pinocchio`` model: with mimic
    joints, J of the joints times G), at a few random states."""
    import pinocchio as pin

    assert module.frame_names == names
    model, data = oracle.model, oracle.data
    rng = np.random.default_rng(seed)
    coupling = np.eye(module.n) if oracle.coupling is None else oracle.coupling
    for q, qd in zip(rng.uniform(-2.5, 2.5, (3, module.n)), rng.uniform(-2, 2, (3, module.n))):
        x = oracle.configuration(q)
        T, J, a = module.forward_kinematics(q), module.jacobian(q), module.jacobian_dot_qd(q, qd)
        pin.forwardKinematics(model, data, x, oracle.joints(qd), np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        for k, name in enumerate(names):
            frame = model.getFrameId(name)
            np.testing.assert_allclose(T[k], data.oMf[frame].homogeneous, rtol=0, atol=1e-12)
            np.testing.assert_allclose(J[k], pin.computeFrameJacobian(model, data, x, frame, pin.LOCAL_WORLD_ALIGNED) @ coupling,
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(a[k], pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED).vector,
                                       rtol=0, atol=1e-11)


def assert_close(value, reference, tolerance=1e-10) -> None:
    """|value - reference| <= tolerance * max(1, |reference|), elementwise at the largest."""
    value, reference = np.asarray(value), np.asarray(reference)
    scale = max(1.0, float(np.max(np.abs(reference))))
    assert np.max(np.abs(value - reference)) <= tolerance * scale, (value, reference)


def assert_whole_objects(cache: Path) -> None:
    """Every object file in the object cache under ``cache`` matches the digest in its name."""
    import hashlib

    objects = [p for p in (cache / "objects").rglob("*.o")]
    assert objects
    for path in objects:
        assert hashlib.sha256(path.read_bytes()).hexdigest()[:32] == path.stem.rsplit("-", 1)[1], path


def assert_refused(capsys, path: Path, expected: str, source: Path | None = None) -> None:
    """``rrpgen build path`` exits 1 with one error line naming ``source`` (default ``path``) and
    containing ``expected``, prints nothing else and writes nothing."""
    from rrpgen.cli import main

    out = path.parent / "out"
    assert main(["build", str(path), "-o", str(out)]) == 1
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"rrpgen: error: {source or path}"), captured.err
    assert expected in lines[0], lines[0]
    assert "Traceback" not in captured.err and captured.out == "" and not out.exists()


@functools.cache
def lanes(package: Path) -> int:
    """The states in one SIMD block of the built package at ``package``: ``RRPGEN_W`` as its
    ``<name>_simd.c`` defines it under the flags the build compiled it with."""
    from rrpgen.backends.c.build import machine_flags

    source = next(Path(package).glob("*_simd.c"))
    compiler = shlex.split(sysconfig.get_config_var("CC") or "cc")
    macros = subprocess.run([*compiler, *machine_flags()[0], "-dM", "-E", "-I", str(package), str(source)],
                            capture_output=True, text=True, check=True).stdout
    return int(re.search(r"^#define RRPGEN_W (\d+)", macros, re.M).group(1))


def with_joint_terms(text: str, seed: int) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """The arm's YAML with random friction on every joint and armature (or a motor) on most."""
    rng = np.random.default_rng(seed)
    rows = text.split("  - name: ")
    n = len(rows) - 1
    viscous, coulomb, armature = rng.uniform(0, 2, n), rng.uniform(0, 1, n), np.zeros(n)
    for k in range(n):
        extra = f"    friction: {{viscous: {float(viscous[k])!r}, coulomb: {float(coulomb[k])!r}}}\n"
        if k % 3 == 1:
            inertia, ratio = rng.uniform(1e-5, 1e-4), rng.uniform(20, 120)
            armature[k] = ratio**2 * inertia
            extra += f"    motor: {{inertia: {float(inertia)!r}, gear_ratio: {float(ratio)!r}}}\n"
        elif k % 3 == 2:
            armature[k] = rng.uniform(0.01, 0.5)
            extra += f"    armature: {float(armature[k])!r}\n"
        rows[k + 1] = rows[k + 1] + extra
    return "  - name: ".join(rows), viscous, coulomb, armature


BATCH = r"""
static void batch(int k, size_t count, const double *q, const double *qd, const double *qdd, const double *tau,
                  double *out)
{
    switch (k) {
    case 0: @NAME@_M_batch(count, q, out); break;
    case 1: @NAME@_C_batch(count, q, qd, out); break;
    case 2: @NAME@_g_batch(count, q, out); break;
    case 3: @NAME@_inverse_dynamics_batch(count, q, qd, qdd, out); break;
    case 4: @NAME@_forward_dynamics_batch(count, q, qd, tau, out); break;
    case 5: @NAME@_kinetic_energy_batch(count, q, qd, out); break;
    case 6: @NAME@_potential_energy_batch(count, q, out); break;
    case 7: @NAME@_forward_kinematics_batch(count, q, out); break;
    case 8: @NAME@_link_poses_batch(count, q, out); break;
    case 9: @NAME@_jacobian_batch(count, q, out); break;
    default: @NAME@_jacobian_dot_qd_batch(count, q, qd, out); break;
    }
}
"""
"""The C function that runs kernel k of @NAME@ on a batch (the drivers of test_sanitizers.py and test_simd.py)."""
