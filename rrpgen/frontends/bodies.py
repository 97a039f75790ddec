"""What the XML readers share: rigid bodies merged exactly, and numbers as published files write
them, taken exactly where they mean an exact value (an integer, a multiple of π/2, a coordinate
axis)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy
from sympy import ImmutableMatrix as Matrix


@dataclass(frozen=True)
class Body:
    """Inertial data in some frame: mass, centre of mass and inertia about it."""

    mass: sympy.Expr
    com: Matrix
    inertia: Matrix


def merge(bodies: list[Body | None]) -> Body:
    """One body of several in the same frame: total mass, combined centre of mass, and the inertia
    tensors moved to it by the parallel-axis theorem (exact arithmetic; one body passes unchanged)."""
    present = [b for b in bodies if b is not None and (b.mass != 0 or b.inertia != Matrix.zeros(3, 3))]
    if not present:
        return Body(sympy.S.Zero, Matrix.zeros(3, 1), Matrix.zeros(3, 3))
    if len(present) == 1:
        return present[0]
    mass = sympy.Add(*(b.mass for b in present))
    com = Matrix(sum((b.mass * b.com for b in present), Matrix.zeros(3, 1)) / mass) if mass != 0 else Matrix.zeros(3, 1)
    inertia = Matrix.zeros(3, 3)
    for b in present:
        d = b.com - com
        inertia += b.inertia + b.mass * ((d.T * d)[0] * Matrix.eye(3) - d * d.T)
    return Body(mass, com, Matrix(inertia))


def exact(value: float) -> sympy.Expr:
    """An integer-valued double as an Integer, any other as the Float it is."""
    value = float(value)
    if value.is_integer() and abs(value) < 2**53:
        return sympy.Integer(int(value))
    return sympy.Float(value)


def angle(value: float) -> sympy.Expr:
    """k π/2 when ``value`` is the double nearest to it, else ``value`` as written."""
    k = round(value / (math.pi / 2))
    if k and abs(k) <= 64 and value in (k * (math.pi / 2), float(k * sympy.pi / 2)):
        return k * sympy.pi / 2
    return exact(value)


def unit(axis: list[float], length: float) -> Matrix:
    """``axis`` scaled to unit length; exactly ±e_k when it lies along a coordinate axis."""
    nonzero = [k for k in range(3) if axis[k] != 0]
    if len(nonzero) == 1:
        return Matrix([int(math.copysign(1, axis[k])) if k in nonzero else 0 for k in range(3)])
    return Matrix([exact(v) if length == 1 else sympy.Float(v / length) for v in axis])
