"""The frames and bodies every derivation starts from, recorded on the tape: each joint's
rotation and origin in its parent's frame (``frames``), each body's inertial data about its frame
origin (``bodies``), a floating base's pose, velocity and body (``floating_base``), and the vector
helpers they are built with."""

from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy import ImmutableMatrix as Matrix

from ..model import Chain
from .tape import Tape

ZERO3 = Matrix([0, 0, 0])


@dataclass(frozen=True)
class Body:
    """Inertial data of one body about its frame origin, scaled as the caller asked."""

    mass: sympy.Expr
    moment: Matrix  # h = m c
    inertia: Matrix  # about the frame origin


@dataclass(frozen=True)
class Frames:
    """Per joint: rotation R_i and origin p_i of body frame i in body frame i-1, on the tape."""

    rotations: tuple[Matrix, ...]
    origins: tuple[Matrix, ...]


def frames(chain: Chain, tape: Tape) -> Frames:
    """The joint transforms with cos/sin and every entry recorded once."""
    rotations, origins = [], []
    for i in range(chain.n):
        rotation, origin = chain.motion(i)
        trig = {f: tape.let(f) for f in sorted(rotation.atoms(sympy.sin, sympy.cos), key=sympy.default_sort_key)}
        rotations.append(column(tape, rotation.xreplace(trig)))
        origins.append(column(tape, origin))
    return Frames(tuple(rotations), tuple(origins))


def bodies(chain: Chain, tape: Tape, scale: sympy.Expr = sympy.S.One) -> list[Body]:
    """Inertial data about the body-frame origins, multiplied by ``scale``."""
    return [body(tape, joint.mass, joint.com, joint.inertia, scale) for joint in chain.joints]


def body(tape: Tape, mass: sympy.Expr, com: Matrix, inertia: Matrix, scale: sympy.Expr = sympy.S.One) -> Body:
    """The inertial data about the frame origin of a body of ``mass``, centre of mass ``com`` and
    ``inertia`` about it, multiplied by ``scale``."""
    m = mass * scale
    shift = (com.T * com)[0] * Matrix.eye(3) - com * com.T
    return Body(tape.let(m), column(tape, m * com), column(tape, inertia * scale + m * shift))


@dataclass(frozen=True)
class Base:
    """A floating base on the tape: its ``rotation`` and ``position`` in the world (from q, the
    quaternion normalised), ``gravity`` in its frame, its velocity (``linear``, ``angular``) and
    acceleration (``linear_rate``, ``angular_rate``, the symbols of v̇) in its frame, and its body
    (``body``; ``half`` with the inertial data halved, for the Coriolis matrix)."""

    rotation: Matrix
    position: Matrix
    gravity: Matrix
    linear: Matrix
    angular: Matrix
    linear_rate: Matrix
    angular_rate: Matrix
    body: Body
    half: Body


def floating_base(chain: Chain, tape: Tape) -> Base | None:
    """The floating base of ``chain`` on the tape, None for a fixed base."""
    if not chain.floating:
        return None
    position, velocity, acceleration = chain.base_symbols
    rotation = column(tape, quaternion_rotation(tape, *position[3:]))
    root = chain.floating
    return Base(rotation, Matrix(position[:3]), column(tape, rotation.T * chain.gravity), Matrix(velocity[:3]),
                Matrix(velocity[3:]), Matrix(acceleration[:3]), Matrix(acceleration[3:]),
                body(tape, root.mass, root.com, root.inertia), body(tape, root.mass, root.com, root.inertia, sympy.S.Half))


def quaternion_rotation(tape: Tape, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr, w: sympy.Expr) -> Matrix:
    """The rotation of the quaternion (x, y, z, w) normalised: that of q/|q| for any q ≠ 0, with
    s = 2/|q|² (the unit quaternion's formula when |q| = 1)."""
    s = tape.let(2 / (x**2 + y**2 + z**2 + w**2))
    sx, sy, sz = tape.let(s * x), tape.let(s * y), tape.let(s * z)
    xx, yy, zz = tape.let(sx * x), tape.let(sy * y), tape.let(sz * z)
    xy, xz, yz = tape.let(sx * y), tape.let(sx * z), tape.let(sy * z)
    wx, wy, wz = tape.let(sx * w), tape.let(sy * w), tape.let(sz * w)
    return Matrix([[1 - yy - zz, xy - wz, xz + wy], [xy + wz, 1 - xx - zz, yz - wx], [xz - wy, yz + wx, 1 - xx - yy]])


def column(tape: Tape, matrix: Matrix) -> Matrix:
    """``matrix`` with each entry recorded on the tape."""
    return Matrix(matrix.rows, matrix.cols, [tape.let(e) for e in matrix])


def product(a: Matrix, b: Matrix) -> Matrix:
    """a b, entry by entry: sympy's matrix product without its conversion to a matrix domain."""
    rows, inner, columns = a.rows, a.cols, b.cols
    left, right = a.tolist(), b.tolist()
    return Matrix(rows, columns, [sympy.Add(*[left[i][k] * right[k][j] for k in range(inner)])
                                  for i in range(rows) for j in range(columns)])


def cross(tape: Tape, u: Matrix, v: Matrix) -> Matrix:
    """u × v, each entry recorded on the tape (sympy's ``Matrix.cross`` entry for entry, without
    building the matrices in between)."""
    return Matrix(3, 1, [tape.let(u[1] * v[2] - u[2] * v[1]), tape.let(u[2] * v[0] - u[0] * v[2]),
                         tape.let(u[0] * v[1] - u[1] * v[0])])
