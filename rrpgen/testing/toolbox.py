"""A Robotics Toolbox for Python DH model (``roboticstoolbox.DHRobot``) written as an rrpgen spec,
with its dynamics and drive data, so that the Toolbox's published models can be built and compared.

The Toolbox gives friction and rotor inertia on the motor side of a gearbox of ratio G: the joint
sees the viscous friction G² B q̇, the Coulomb force |G| Tc+ when q̇ > 0 and |G| Tc- when q̇ < 0
(``Link.friction``, which ``rne_python`` subtracts) and the armature G² Jm.  The robot's ``base``
and ``tool`` become the spec's; gravity is its ``gravity`` (world frame), unless given.  Only the
attributes of the robot are read (duck typing): the Toolbox itself is not imported here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def spec_from_toolbox(robot, name: str | None = None, gravity: Sequence[float] | None = None) -> str:
    """The YAML spec of the Toolbox DH model ``robot`` (named ``name``, default its own name made an
    identifier), gravity ``gravity`` (default the robot's)."""
    identifier = name or "".join(c if c.isascii() and c.isalnum() else "_" for c in robot.name).strip("_")
    identifier = identifier if identifier[:1].isalpha() else f"robot_{identifier}".rstrip("_")
    gravity = robot.gravity if gravity is None else gravity
    lines = [f"name: {identifier}", f"convention: {'modified' if robot.mdh else 'standard'}",
             f"gravity: {_list(gravity)}", f"base: {_placement(robot.base.A)}", f"tool: {_placement(robot.tool.A)}",
             "links:"]
    for index, link in enumerate(robot.links):
        if getattr(link, "isflip", False):
            raise ValueError(f"link {index}: a flipped joint (q -> -q) has no rrpgen equivalent")
        revolute = link.isrevolute
        inertia = np.asarray(link.I, float)
        ratio = float(link.G)
        viscous, coulomb = ratio**2 * float(link.B), [abs(ratio) * float(link.Tc[0]), abs(ratio) * float(link.Tc[1])]
        lines += [
            f"  - name: q{index + 1}",
            f"    joint: {'revolute' if revolute else 'prismatic'}",
            f"    a: {_number(link.a)}",
            f"    alpha: {_angle(link.alpha)}",
            f"    d: {_number(link.d if revolute else link.offset)}",
            f"    theta: {_angle(link.offset if revolute else link.theta)}",
            f"    mass: {_number(link.m)}",
            f"    com: {_list(link.r)}",
            "    inertia: {" + ", ".join(f"{key}: {_number(inertia[i, j])}" for key, (i, j) in zip(
                ("xx", "yy", "zz", "xy", "xz", "yz"), ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))) + "}",
        ]
        if viscous or any(coulomb):
            lines.append(f"    friction: {{viscous: {_number(viscous)}, coulomb: {_list(coulomb)}}}")
        if float(link.Jm):
            lines.append(f"    motor: {{inertia: {_number(link.Jm)}, gear_ratio: {_number(ratio)}}}")
    return "\n".join(lines) + "\n"


def rpy_of(rotation: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with ``rotation`` = Rz(yaw) Ry(pitch) Rx(roll); yaw = 0 at pitch ±90°."""
    r = np.asarray(rotation, float)
    across = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], across)
    if across < 1e-12:
        return math.atan2(-r[1, 2], r[1, 1]), pitch, 0.0
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def _placement(transform: np.ndarray) -> str:
    transform = np.asarray(transform, float)
    return f"{{xyz: {_list(transform[:3, 3])}, rpy: [{', '.join(_angle(v) for v in rpy_of(transform[:3, :3]))}]}}"


def _list(values) -> str:
    return "[" + ", ".join(_number(v) for v in np.asarray(values, float).ravel()) + "]"


def _number(value) -> str:
    """A float as it reads back exactly; an exact 0 as ``0``, so that it vanishes in the model."""
    value = float(value)
    return "0" if value == 0 else repr(value)


def _angle(value) -> str:
    """An angle; the double nearest a multiple of 90° as that multiple, exact in the model."""
    value = float(value)
    quarter = round(value / (math.pi / 2))
    return f"{90 * quarter} deg" if quarter * (math.pi / 2) == value else _number(value)
