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


def random_tree_urdf(seed: int, n: int, mimic: int = 0, heavy_base: bool = False) -> str:
    """URDF of a random tree of ``n`` movable joints (revolute, continuous, prismatic) on a fixed
    base: each joint hangs from a random earlier body or the base, through a fixed link now and
    then (massless or not), with random axes, placements and full inertia tensors, and damping on
    some joints; every leaf link is a frame.  The last ``mimic`` joints mimic a random earlier one
    (a mimic joint too, now and then) with a random multiplier and offset.  ``heavy_base`` gives
    the base link inertial data too (a body for a floating base)."""
    rng = np.random.default_rng(seed)
    coupling = np.random.default_rng([seed, n, mimic])
    lines = ['<robot name="tree">', '<link name="base"/>']
    ends = ["base"]
    body = np.random.default_rng([seed, n, 7])

    def base_inertial() -> str:
        mass, (a, b, c), com = body.uniform(2, 8), body.uniform(0.1, 0.5, 3), body.uniform(-0.1, 0.1, 3)
        return (f'<inertial><origin xyz="{" ".join(f"{v:.4f}" for v in com)}"/><mass value="{mass:.4f}"/>'
                f'<inertia ixx="{mass * (b * b + c * c) / 12:.6f}" iyy="{mass * (a * a + c * c) / 12:.6f}" '
                f'izz="{mass * (a * a + b * b) / 12:.6f}" ixy="0" ixz="0" iyz="0"/></inertial>')

    if heavy_base:
        lines[1] = f'<link name="base">{base_inertial()}</link>'

    def origin() -> str:
        xyz = " ".join(f"{v:.4f}" for v in rng.uniform(-0.4, 0.4, 3))
        rpy = " ".join(f"{v:.4f}" for v in rng.uniform(-1.5, 1.5, 3))
        return f'<origin xyz="{xyz}" rpy="{rpy}"/>'

    def inertial() -> str:
        mass = rng.uniform(0.3, 3.0)
        dims = rng.uniform(0.05, 0.4, 3)
        principal = mass / 12 * np.array([dims[1]**2 + dims[2]**2, dims[0]**2 + dims[2]**2, dims[0]**2 + dims[1]**2])
        rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        t = rotation @ np.diag(principal) @ rotation.T
        return (f'<inertial>{origin()}<mass value="{mass:.5f}"/><inertia ixx="{t[0, 0]:.8f}" iyy="{t[1, 1]:.8f}" '
                f'izz="{t[2, 2]:.8f}" ixy="{t[0, 1]:.8f}" ixz="{t[0, 2]:.8f}" iyz="{t[1, 2]:.8f}"/></inertial>')

    for i in range(n):
        parent = ends[int(rng.integers(len(ends)))] if i else "base"
        if rng.random() < 0.3:
            lines.append(f'<link name="f{i}">{inertial() if rng.random() < 0.5 else ""}</link>')
            lines.append(f'<joint name="fixed{i}" type="fixed"><parent link="{parent}"/><child link="f{i}"/>{origin()}</joint>')
            parent = f"f{i}"
        kind = rng.choice(["revolute", "continuous", "prismatic"], p=[0.5, 0.2, 0.3])
        axis = rng.normal(size=3) if rng.random() < 0.5 else np.eye(3)[int(rng.integers(3))]
        axis = axis / np.linalg.norm(axis)
        limit = '<limit lower="-3" upper="3" effort="1" velocity="1"/>' if kind != "continuous" else ""
        damping = f'<dynamics damping="{rng.uniform(0, 0.5):.3f}"/>' if rng.random() < 0.3 else ""
        if i >= max(n - mimic, 1):
            multiplier, offset = coupling.uniform(-2, 2), coupling.uniform(-0.5, 0.5)
            damping += (f'<mimic joint="j{int(coupling.integers(i))}" multiplier="{multiplier:.4f}" '
                        f'offset="{offset:.4f}"/>')
        lines.append(f'<link name="l{i}">{inertial()}</link>')
        lines.append(f'<joint name="j{i}" type="{kind}"><parent link="{parent}"/><child link="l{i}"/>{origin()}'
                     f'<axis xyz="{" ".join(f"{v:.6f}" for v in axis)}"/>{limit}{damping}</joint>')
        ends.append(f"l{i}")
    lines.append("</robot>")
    return "\n".join(lines)


def random_tree_arm(seed: int, n: int, convention: str) -> str:
    """YAML of a random tree of ``n`` DH rows: each row hangs from the base or a random row on the
    way to the row above it (``parent``; so the rows are in depth-first order, as Pinocchio numbers
    joints), placed by ``gamma`` and ``b`` (modified DH) or a ``placement`` (standard DH), with the
    DH values and inertial data of ``random_arm``."""
    rng = np.random.default_rng(seed)
    text = random_arm(seed, n, convention)
    rows = text.split("  - name: ")
    path = [-1, 0]  # the base and the rows down to the row above
    for i in range(2, len(rows)):
        parent = int(rng.choice(path))
        path = path[:path.index(parent) + 1] + [i - 1]
        lines = [f"    parent: {'base' if parent < 0 else f'j{parent + 1}'}"]
        if convention == "modified":
            lines += [f"    gamma: {rng.uniform(-2, 2):.4f}", f"    b: {rng.uniform(-0.3, 0.3):.4f}"]
        else:
            xyz = ", ".join(f"{v:.4f}" for v in rng.uniform(-0.3, 0.3, 3))
            rpy = ", ".join(f"{v:.4f}" for v in rng.uniform(-1.5, 1.5, 3))
            lines += [f"    placement: {{xyz: [{xyz}], rpy: [{rpy}]}}"]
        head, _, rest = rows[i].partition("\n")
        rows[i] = head + "\n" + "\n".join(lines) + "\n" + rest
    return "  - name: ".join(rows).replace(f"name: arm{seed}", f"name: tree{seed}", 1)
