"""Shared fixtures: a private build cache, random arms of our own, the golden-file switch."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

TESTS = Path(__file__).parent
ROOT = TESTS.parent
sys.path.insert(0, str(TESTS))


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true", help="rewrite generated/ from examples/")


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Every test builds into one cache of its own, never the user's."""
    path = tmp_path_factory.mktemp("rrpgen-cache")
    patch = pytest.MonkeyPatch()
    patch.setenv("RRPGEN_CACHE_DIR", str(path))
    yield path
    patch.undo()


def random_arm(seed: int, n: int, convention: str, joints: str | None = None, tilt: bool = True) -> str:
    """YAML of a random arm: special and general angles, offsets, full inertia tensors, tilted gravity."""
    rng = np.random.default_rng(seed)
    joints = joints or "".join(rng.choice(["R", "R", "P"], n))
    gravity = rng.normal(size=3) if tilt else np.array([0, 0, -1.0])
    gravity = 9.81 * gravity / np.linalg.norm(gravity)
    lines = [f"name: arm{seed}", f"convention: {convention}", f"gravity: [{', '.join(f'{g:.6f}' for g in gravity)}]",
             "parameters:", "  L: 0.35", "links:"]
    angles = ["0", "90 deg", "-pi/2", "pi", "0.3", "-1.1"]
    for i, kind in enumerate(joints):
        mass = rng.uniform(0.5, 5)
        dims = rng.uniform(0.05, 0.5, 3)
        principal = mass / 12 * np.array([dims[1] ** 2 + dims[2] ** 2, dims[0] ** 2 + dims[2] ** 2, dims[0] ** 2 + dims[1] ** 2])
        rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        tensor = rotation @ np.diag(principal) @ rotation.T
        com = rng.uniform(-0.2, 0.2, 3)
        lines += [
            f"  - name: j{i + 1}",
            f"    joint: {'revolute' if kind == 'R' else 'prismatic'}",
            f"    a: {rng.choice(['0', 'L', f'{rng.uniform(-0.5, 0.5):.4f}'])}",
            f"    alpha: {rng.choice(angles)!s}",
            f"    d: {rng.choice(['0', 'L/2', f'{rng.uniform(-0.5, 0.5):.4f}'])}",
            f"    theta: {rng.choice(['0', '90 deg', f'{rng.uniform(-1, 1):.4f}'])}",
            f"    mass: {mass:.5f}",
            f"    com: [{', '.join(f'{c:.5f}' for c in com)}]",
            "    inertia: {" + ", ".join(
                f"{k}: {tensor[i_, j_]:.8f}" for k, (i_, j_) in
                zip(("xx", "yy", "zz", "xy", "xz", "yz"), ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))) + "}",
        ]
    return "\n".join(lines) + "\n"


def relative_error(value, reference) -> float:
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    return float(np.max(np.abs(value - reference)) / max(1.0, float(np.max(np.abs(reference)))))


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
