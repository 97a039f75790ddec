"""What the tests and the benchmarks share: random arms of our own (``random_arm``), the relative
error they compare with, in ``rrpgen.testing.pinocchio`` the independent oracle (Pinocchio,
built from the same DH rows or read from the same URDF by its own parser; needs ``pin``), and in
``rrpgen.testing.toolbox`` the Robotics Toolbox's DH models written as specs.  Importable without
pytest."""

from __future__ import annotations

import numpy as np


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
    """max |value - reference| over max(1, max |reference|)."""
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    return float(np.max(np.abs(value - reference)) / max(1.0, float(np.max(np.abs(reference)))))
