"""Front end, DH rows: a ``RobotSpec`` (standard or modified DH) → the ``Chain`` model.

Body frame i has the axis of joint i as its z axis and is reached from body frame i-1 by a fixed
placement followed by the joint motion Rz(θ_i) Tz(d_i), where θ_i = q_i + θ-offset for a revolute
joint and d_i = q_i + d-offset for a prismatic one.  The constant part of the motion (d for a
revolute joint, θ for a prismatic one) joins the placement, so every joint moves about e_z.

- modified (Craig): placement Rx(α_{i-1}) Tx(a_{i-1}); the body frame is DH frame i.
- standard: placement Tx(a_{i-1}) Rx(α_{i-1}) (identity for the first joint); DH frame i is
  body frame i moved by Tx(a_i) Rx(α_i), so the link's inertial data are carried over here.

The tool frame is the spec's ``tool`` (xyz, then roll-pitch-yaw as in URDF) in DH frame n; the
base frame (body frame 0) is placed in the world by the spec's ``base``, the identity without one.
Everything stays exact sympy over the spec's parameters (``Chain.numeric`` substitutes them).
"""

from __future__ import annotations

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import (
    Chain,
    FloatingBase,
    Joint,
    compose,
    homogeneous,
    inertia_matrix,
    rot_x,
    rot_z,
    rpy_rotation,
)
from .spec import Link, RobotSpec

E_Z = Matrix([0, 0, 1])


def chain_from_dh(spec: RobotSpec) -> Chain:
    """The chain (or tree) of body frames of the DH rows of ``spec`` (values symbolic, as the spec
    holds them).  A row of a tree hangs from its ``parent`` row: under modified DH after
    Rz(γ) Tz(b) of Khalil and Kleinfinger's notation, under standard DH after the parent's DH
    frame and the row's ``placement``."""
    joints = []
    parents = [index - 1 if link.parent is None else link.parent for index, link in enumerate(spec.links)]
    for link, up in zip(spec.links, parents):
        previous: Link | None = spec.links[up] if up >= 0 else None
        link_frame = (Matrix.eye(3), Matrix.zeros(3, 1))
        if spec.convention == "modified":
            rotation = rot_z(link.gamma) * rot_x(link.alpha)
            translation = Matrix([0, 0, link.b]) + rot_z(link.gamma) * Matrix([link.a, 0, 0])
            com, inertia = Matrix(link.com), inertia_matrix(link.inertia)
        else:
            if previous is None:
                rotation, translation = Matrix.eye(3), Matrix.zeros(3, 1)
            else:
                rotation, translation = rot_x(previous.alpha), Matrix([previous.a, 0, 0])
            if link.placement is not None:
                xyz, rpy = link.placement
                rotation, translation = rotation * rpy_rotation(*rpy), translation + rotation * Matrix(xyz)
            link_frame = (rot_x(link.alpha), Matrix([link.a, 0, 0]))
            to_body = link_frame[0]
            com = link_frame[1] + to_body * Matrix(link.com)
            inertia = to_body * inertia_matrix(link.inertia) * to_body.T
        if link.joint == "revolute":
            translation, offset = translation + rotation * Matrix([0, 0, link.d]), link.theta
        else:
            rotation, offset = rotation * rot_z(link.theta), link.d
        joints.append(Joint(link.name, link.joint, rotation, translation, E_Z, offset, link.mass, com, inertia,
                            link.viscous, link.coulomb, link.armature, link_frame, link.coulomb_offset))
    def placed(k: int, xyz, rpy) -> tuple[Matrix, Matrix]:  # (xyz, rpy) in row k's DH frame, in its body frame
        return compose(joints[k].link_frame, (rpy_rotation(*rpy), Matrix(xyz)))

    tool = placed(len(joints) - 1, *spec.tool)
    named = tuple((name, k, placed(k, *placement)) for name, k, placement in spec.frames)
    floating = None
    if spec.floating is not None:
        mass, com, entries = spec.floating
        floating = FloatingBase("base", mass, Matrix(com), inertia_matrix(entries))
    if parents == list(range(-1, len(parents) - 1)):
        return Chain(spec.name, tuple(joints), Matrix(spec.gravity), f"{spec.convention} DH", spec.text_hash,
                     spec.parameters, tool, frames=named, base=_placement(*spec.base), floating=floating)
    leaves = [k for k in range(len(joints)) if k not in parents]
    frames = named or tuple((spec.links[k].name, k, joints[k].link_frame) for k in leaves)
    return Chain(spec.name, tuple(joints), Matrix(spec.gravity), f"{spec.convention} DH tree", spec.text_hash,
                 spec.parameters, parents=tuple(parents), frames=frames, base=_placement(*spec.base), floating=floating)


def _placement(xyz: tuple[sympy.Expr, ...], rpy: tuple[sympy.Expr, ...]) -> tuple[Matrix, Matrix]:
    """(R, p) of an xyz and roll-pitch-yaw; an exact identity where every one of them is zero."""
    rotation = Matrix.eye(3) if all(sympy.sympify(v).is_zero for v in rpy) else rpy_rotation(*rpy)
    translation = Matrix.zeros(3, 1) if all(sympy.sympify(v).is_zero for v in xyz) else Matrix(xyz)
    return rotation, translation


def dh_transform(link: Link, convention: str, variable: sympy.Expr) -> Matrix:
    """The 4x4 DH transform of one row (its parent's DH frame → its own), with the joint variable
    ``variable``; a tree row's Rz(γ) Tz(b) (modified) or placement (standard) first."""
    theta = link.theta + (variable if link.joint == "revolute" else 0)
    d = link.d + (0 if link.joint == "revolute" else variable)
    parts = [homogeneous(rot_z(theta)), _translate(0, 0, d), _translate(link.a, 0, 0), homogeneous(rot_x(link.alpha))]
    if convention == "modified":
        parts = [homogeneous(rot_z(link.gamma)), _translate(0, 0, link.b), parts[3], parts[2], parts[0], parts[1]]
    elif link.placement is not None:
        xyz, rpy = link.placement
        parts = [homogeneous(rpy_rotation(*rpy), Matrix(xyz)), *parts]
    result = Matrix.eye(4)
    for part in parts:
        result = result * part
    return result


def _translate(x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> Matrix:
    return homogeneous(Matrix.eye(3), Matrix([x, y, z]))
