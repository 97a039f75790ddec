"""The frames and bodies every derivation starts from, recorded on the tape: each joint's
rotation and origin in its parent's frame (``frames``), each body's inertial data about its frame
origin (``bodies``), and the vector helpers they are built with."""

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
    result = []
    for joint in chain.joints:
        m, c = joint.mass * scale, joint.com
        shift = (c.T * c)[0] * Matrix.eye(3) - c * c.T
        result.append(Body(tape.let(m), column(tape, m * c), column(tape, joint.inertia * scale + m * shift)))
    return result


def column(tape: Tape, matrix: Matrix) -> Matrix:
    """``matrix`` with each entry recorded on the tape."""
    return Matrix(matrix.rows, matrix.cols, [tape.let(e) for e in matrix])


def cross(tape: Tape, u: Matrix, v: Matrix) -> Matrix:
    """u × v, each entry recorded on the tape."""
    return column(tape, Matrix(u).cross(Matrix(v)))
