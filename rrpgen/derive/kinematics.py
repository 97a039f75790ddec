"""Kinematics on the tape: link poses, the poses of the tool frames, their geometric Jacobians and J̇ q̇.

Poses are world-frame 4x4 transforms of the base frame (``Chain.base``, the identity unless the
robot is placed otherwise), the link frames (``Joint.link_frame``: DH frame i, the URDF link frame)
and the tool frames (``Chain.tool_frames``: the tool of a chain, the named frames of a tree).  A
frame's Jacobian maps q̇ to its origin's linear velocity and its angular velocity, rows linear then
angular, in world-frame axes (Pinocchio's ``LOCAL_WORLD_ALIGNED``); the columns of joints that do
not carry the frame are zero.  J̇ q̇ is the exact time derivative of J(q) q̇ at constant
q̇, taken on the tape: the classical acceleration of the tool origin and the angular acceleration
when q̈ = 0.
"""

from __future__ import annotations

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain, Coordinates, compose
from .frames import Frames, column
from .tape import Tape

Pose = tuple[Matrix, Matrix]


def body_poses(chain: Chain, tape: Tape, kin: Frames, base: Pose | None = None) -> list[Pose]:
    """(R, p) of every body frame in the world frame, then the base's (``base``: a floating base's
    pose; ``chain.base`` when None), so that index -1 is the base."""
    base = chain.base if base is None else base
    poses: list[Pose] = []
    for i in range(chain.n):
        rotation, origin = poses[chain.parent[i]] if chain.parent[i] >= 0 else base
        poses.append((column(tape, rotation * kin.rotations[i]), column(tape, origin + rotation * kin.origins[i])))
    return [*poses, base]


def flat(pose: Pose) -> tuple[sympy.Expr, ...]:
    """The 16 entries of the 4x4 transform of ``pose``, row-major."""
    rotation, origin = pose
    return tuple([*rotation[0, :], origin[0], *rotation[1, :], origin[1], *rotation[2, :], origin[2],
                  sympy.S.Zero, sympy.S.Zero, sympy.S.Zero, sympy.S.One])


def link_poses(chain: Chain, tape: Tape, poses: list[Pose]) -> tuple[sympy.Expr, ...]:
    """The base frame and every link frame, (n + 1) 4x4 transforms, row-major."""
    frames = [poses[-1]] + [_recorded(tape, compose(pose, joint.link_frame)) for pose, joint in zip(poses, chain.joints)]
    return tuple(entry for frame in frames for entry in flat(frame))


def tool_poses(chain: Chain, tape: Tape, poses: list[Pose]) -> list[Pose]:
    """The pose of each of ``chain.tool_frames`` in the base frame."""
    return [_recorded(tape, compose(poses[body], frame)) for _, body, frame in chain.tool_frames]  # body -1: the base


def jacobians(chain: Chain, tape: Tape, poses: list[Pose], tools: list[Pose]) -> tuple[tuple[sympy.Expr, ...], ...]:
    """J of each tool frame (6 rows each, one below another, n columns): column i is
    (z_i × (p_tool - p_i), z_i) for a revolute joint that carries the frame, (z_i, 0) for a
    prismatic one, zero for a joint that does not carry it, with z_i the joint axis in world-frame
    axes; a floating base's six columns first, (R_b e_k, 0) and ((R_b e_k) × (p_tool - p_b), R_b e_k)."""
    axes = {}
    rows = []
    for (_, body, _), tool in zip(chain.tool_frames, tools):
        carriers = set(chain.ancestors(body))
        columns = []
        if chain.floating:
            rotation, origin = poses[-1]
            arm = column(tape, tool[1] - origin)
            for k in range(3):
                columns.append([*rotation[:, k], sympy.S.Zero, sympy.S.Zero, sympy.S.Zero])
            for k in range(3):
                columns.append([*column(tape, rotation[:, k].cross(arm)), *rotation[:, k]])
        for i, joint in enumerate(chain.joints):
            if i not in carriers:
                columns.append([sympy.S.Zero] * 6)
                continue
            rotation, origin = poses[i]
            axis = axes[i] = axes[i] if i in axes else column(tape, rotation * joint.axis)
            if joint.revolute:
                columns.append([*column(tape, axis.cross(column(tape, tool[1] - origin))), *axis])
            else:
                columns.append([*axis, sympy.S.Zero, sympy.S.Zero, sympy.S.Zero])
        rows += [tuple(col[r] for col in columns) for r in range(6)]
    return tuple(rows)


def jacobian_dot_qd(coordinates: Coordinates, tape: Tape, J, base: Pose | None = None) -> tuple[sympy.Expr, ...]:
    """J̇ q̇ = Σ_k ∂(J q̇)/∂q_k q̇_k (6 entries a tool frame), exactly, on the tape (``base``: a
    floating base's world pose, see ``configuration_rates``)."""
    qd = coordinates.qd
    velocity = [tape.let(sum((row[i] * qd[i] for i in range(coordinates.n)), sympy.S.Zero)) for row in J]
    return tuple(tape.derivative(velocity, configuration_rates(coordinates, tape, qd, base)))


def configuration_rates(coordinates: Coordinates, tape: Tape, v, base: Pose | None = None) -> dict:
    """q̇ at velocity ``v`` (n entries), by q's symbols: v itself, but on a floating base (``base``:
    its world pose) ṗ = R_b v[:3] and, for its quaternion, ½ q ⊗ (v[3:6], 0)."""
    if not coordinates.floating:
        return dict(zip(coordinates.q, v))
    rotation = base[0]
    x, y, z, w = coordinates.q[3:7]
    vector, omega = Matrix([x, y, z]), Matrix(v[3:6])
    turning = (w * omega + vector.cross(omega)) / 2
    rates = [*column(tape, rotation * Matrix(v[:3])), *column(tape, turning), tape.let(-(vector.T * omega)[0] / 2)]
    return dict(zip(coordinates.q, [*rates, *v[6:]]))


def _recorded(tape: Tape, pose: Pose) -> Pose:
    return column(tape, pose[0]), column(tape, pose[1])
