"""The one robot model that every derivation reads: a serial chain of general joints.

Front ends (DH rows in ``dh``, URDF in ``urdf``) fill it; derivations read nothing else.  Body
frame i is attached to the body that joint i moves.  It is reached from body frame i-1 by a
constant placement (rotation R, translation p) followed by the joint motion about a unit ``axis``
given in the placed frame: a rotation by q_i + offset (revolute) or a translation by q_i + offset
along it (prismatic).

Values are exact sympy wherever the front end could make them so (``pi/2`` gives cos = 0, an axis
``0 0 1`` is exactly e_z), so structural zeros vanish before any algebra; a chain whose axes are
all e_z is the DH case and costs no more than it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import sympy
from sympy import ImmutableMatrix as Matrix

JOINT_KINDS = ("revolute", "prismatic")
BASE_POSITION = ("x", "y", "z", "qx", "qy", "qz", "qw")
"""The floating base's coordinates in q: its origin in the world, then its orientation as a
quaternion x, y, z, w (Pinocchio's ``JointModelFreeFlyer``)."""
BASE_VELOCITY = ("vx", "vy", "vz", "wx", "wy", "wz")
"""The floating base's coordinates in v: the velocity of its origin, then its angular velocity, both
in its own frame."""


@dataclass(frozen=True)
class Joint:
    """A joint and the body it moves, in body-frame terms.

    ``rotation``/``translation``: the placement of the joint frame in the previous body frame;
    ``axis``: unit 3-vector in the joint frame; ``offset``: constant added to the joint variable;
    ``com`` and ``inertia`` (3x3, about the centre of mass) are in this body frame.  ``viscous``
    Fv, ``coulomb`` Fc and ``coulomb_offset`` Fco are the joint friction coefficients (``friction``:
    Fv q̇ + Fc sign(q̇) + Fco sign(q̇)², a Coulomb force of Fc + Fco when q̇ > 0 and Fco - Fc when
    q̇ < 0), ``armature`` the reflected rotor inertia added to M's diagonal.  ``link_frame`` is the
    link's own frame (where the description gives its inertial data: DH frame i, the URDF link
    frame) as (R, p) in the body frame; the identity unless the front end's frames differ from the
    body frames.  ``follows`` makes it a mimic joint, (k, m): its variable is m times that of joint
    k (a joint with a coordinate of its own), and it has no coordinate itself.
    """

    name: str
    kind: str
    rotation: Matrix
    translation: Matrix
    axis: Matrix
    offset: sympy.Expr
    mass: sympy.Expr
    com: Matrix
    inertia: Matrix
    viscous: sympy.Expr = sympy.S.Zero
    coulomb: sympy.Expr = sympy.S.Zero
    armature: sympy.Expr = sympy.S.Zero
    link_frame: tuple[Matrix, Matrix] = (Matrix.eye(3), Matrix.zeros(3, 1))
    coulomb_offset: sympy.Expr = sympy.S.Zero
    follows: tuple[int, sympy.Expr] | None = None

    @property
    def revolute(self) -> bool:
        return self.kind == "revolute"

    def friction(self, rate: sympy.Expr) -> sympy.Expr:
        """The friction force at joint rate ``rate``: Fv q̇ + Fc sign(q̇), and for an asymmetric
        Coulomb force + Fco sign(q̇)², written (Fc + Fco sign(q̇)) sign(q̇)."""
        sign = sympy.sign(rate)
        if sympy.sympify(self.coulomb_offset).is_zero:
            return self.viscous * rate + self.coulomb * sign
        return self.viscous * rate + (self.coulomb + self.coulomb_offset * sign) * sign


@dataclass(frozen=True)
class FloatingBase:
    """A free-flying root body: ``name`` (its link's), ``mass``, ``com`` and ``inertia`` (about the
    centre of mass), in its own frame, the base frame.  Its pose in the world is the first seven
    entries of q (``BASE_POSITION``), its velocity the first six of v (``BASE_VELOCITY``)."""

    name: str
    mass: sympy.Expr
    com: Matrix
    inertia: Matrix


@dataclass(frozen=True)
class Coordinates:
    """The generalized coordinates in which the dynamics are given: one per joint but the mimic
    joints, after the floating base's seven (q) and six (v) where the robot has one.  ``names``
    the joints' (the base is not a joint), the symbols of q, of v = q̇ and of v̇ = q̈; ``revolute``:
    whether each joint's is an angle; ``parents``: the tree whose branch sparsity M has in the
    velocity coordinates, as ``Chain.parents`` (empty: serial, M taken as dense)."""

    names: tuple[str, ...]
    q: tuple[sympy.Symbol, ...]
    qd: tuple[sympy.Symbol, ...]
    qdd: tuple[sympy.Symbol, ...]
    revolute: tuple[bool, ...]
    parents: tuple[int, ...] = ()
    floating: bool = False

    @property
    def n(self) -> int:
        """The number of velocity coordinates, nv: the size of M."""
        return len(self.qd)

    @property
    def nq(self) -> int:
        """The number of position coordinates (nv + 1 with a floating base, for its quaternion)."""
        return len(self.q)


@dataclass(frozen=True)
class Chain:
    """A kinematic tree of joints on a fixed base; a serial chain is the tree with one branch.

    Each joint moves one body; ``parents`` gives the body each joint's body hangs from (its
    placement is in that body's frame; -1 is the base), every parent before its children, as
    Pinocchio's ``parents``; empty for a serial chain (joint i hangs from body i-1).  ``base`` is
    the placement of the base frame in the world as (R, p), the identity unless the robot is
    mounted otherwise; ``gravity`` is the world-frame gravitational acceleration (the dynamics read
    it in the base frame, ``base_gravity``); ``parameters`` maps the symbols the values may use to
    their exact values; ``source`` says which front end and format it came from
    (``"modified DH"``, ``"URDF"``); ``source_hash`` is the SHA-256 of what was read; ``tool`` is
    the tool frame as (R, p) in the last body frame; ``frames`` the named frames of kinematics (name,
    body, (R, p) in that body's frame; body -1 is a floating base): a tree's leaves or those a spec
    names, empty for the one tool frame of a chain.  ``floating``: the free-flying root body, None
    for a fixed base (then the joints hang from the base frame, which ``base`` places).
    """

    name: str
    joints: tuple[Joint, ...]
    gravity: Matrix
    source: str
    source_hash: str
    parameters: tuple[tuple[sympy.Symbol, sympy.Expr], ...] = ()
    tool: tuple[Matrix, Matrix] = (Matrix.eye(3), Matrix.zeros(3, 1))
    parents: tuple[int, ...] = ()
    frames: tuple[tuple[str, int, tuple[Matrix, Matrix]], ...] = ()
    base: tuple[Matrix, Matrix] = (Matrix.eye(3), Matrix.zeros(3, 1))
    floating: FloatingBase | None = None

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def serial(self) -> bool:
        """Whether every joint hangs from the body before it."""
        return self.parent == tuple(range(-1, self.n - 1))

    @cached_property
    def parent(self) -> tuple[int, ...]:
        """The parent body of each joint's body (-1: the base)."""
        return self.parents or tuple(range(-1, self.n - 1))

    @cached_property
    def children(self) -> tuple[tuple[int, ...], ...]:
        """The bodies that hang from each body, in order."""
        return tuple(tuple(k for k in range(self.n) if self.parent[k] == i) for i in range(self.n))

    @cached_property
    def roots(self) -> tuple[int, ...]:
        """The bodies that hang from the base."""
        return tuple(k for k in range(self.n) if self.parent[k] == -1)

    def ancestors(self, i: int) -> tuple[int, ...]:
        """Body ``i`` and the bodies it hangs from, down to the base: i, λ(i), λ(λ(i)), ..."""
        found = []
        while i >= 0:
            found.append(i)
            i = self.parent[i]
        return tuple(found)

    def subtree(self, i: int) -> tuple[int, ...]:
        """Body ``i`` and every body below it, in order."""
        return tuple(k for k in range(i, self.n) if i in self.ancestors(k))

    @property
    def coupled(self) -> bool:
        """Whether some joint mimics another (``Joint.follows``)."""
        return any(joint.follows is not None for joint in self.joints)

    @cached_property
    def coordinates(self) -> Coordinates:
        """The coordinates of the dynamics: every joint's own, but a mimic joint's."""
        own = [i for i, joint in enumerate(self.joints) if joint.follows is None]
        parents = () if self.coupled else self.parents
        if self.floating and parents:  # the base's six velocities first, a chain the joints hang from
            parents = (-1, 0, 1, 2, 3, 4, *(p + 6 if p >= 0 else 5 for p in parents))
        symbols = (base + tuple(joints[i] for i in own) for base, joints in zip(self.base_symbols, self._symbols))
        return Coordinates(tuple(self.joints[i].name for i in own), *symbols, tuple(self.joints[i].revolute for i in own),
                           parents, bool(self.floating))

    @cached_property
    def base_symbols(self) -> tuple[tuple[sympy.Symbol, ...], ...]:
        """The floating base's symbols in q (7), v (6) and v̇ (6); empty tuples for a fixed base."""
        if not self.floating:
            return (), (), ()
        return (tuple(sympy.Symbol(f"base({name})", real=True) for name in BASE_POSITION),
                tuple(sympy.Symbol(f"base({name})", real=True) for name in BASE_VELOCITY),
                tuple(sympy.Symbol(f"base({name})_dot", real=True) for name in BASE_VELOCITY))

    @cached_property
    def coupling(self) -> tuple[tuple[sympy.Expr, ...], ...]:
        """G, n × (number of joint coordinates): the joint variables are G q + the joints' offsets
        (row i: joint i's share of each coordinate; the identity without mimic joints)."""
        column = {i: k for k, i in enumerate(i for i, joint in enumerate(self.joints) if joint.follows is None)}
        rows = []
        for i, joint in enumerate(self.joints):
            leader, multiplier = joint.follows or (i, sympy.S.One)
            rows.append(tuple(multiplier if k == column[leader] else sympy.S.Zero for k in range(len(column))))
        return tuple(rows)

    def mimic_values(self) -> dict[sympy.Symbol, sympy.Expr]:
        """Each mimic joint's q, q̇ and q̈ symbols as multiples of its driver's (empty without)."""
        values = {}
        for joint, *own in zip(self.joints, *self._symbols):
            if joint.follows is not None:
                leader, multiplier = joint.follows
                values.update({symbol: multiplier * symbols[leader] for symbol, symbols in zip(own, self._symbols)})
        return values

    @property
    def tool_frames(self) -> tuple[tuple[str, int, tuple[Matrix, Matrix]], ...]:
        """The named frames of kinematics: ``frames``, or the tool frame on the last body."""
        return self.frames or (("tool", self.n - 1, self.tool),)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(joint.name for joint in self.joints)

    @property
    def placed(self) -> bool:
        """Whether the base frame is placed in the world other than at the identity (or moves)."""
        rotation, translation = self.base
        return bool(self.floating) or rotation != Matrix.eye(3) or translation != Matrix.zeros(3, 1)

    @property
    def base_gravity(self) -> Matrix:
        """The gravitational acceleration in the base frame, Rᵀ g: what the dynamics read."""
        rotation = self.base[0]
        return self.gravity if rotation == Matrix.eye(3) else Matrix(rotation.T * self.gravity)

    @cached_property
    def _symbols(self) -> tuple[tuple[sympy.Symbol, ...], ...]:
        return joint_symbols(self.joint_names)

    @property
    def q(self) -> tuple[sympy.Symbol, ...]:
        return self._symbols[0]

    @property
    def qd(self) -> tuple[sympy.Symbol, ...]:
        return self._symbols[1]

    @property
    def qdd(self) -> tuple[sympy.Symbol, ...]:
        return self._symbols[2]

    def numeric(self) -> Chain:
        """The same chain with every parameter replaced by its value."""
        values = dict(self.parameters)
        if not values:
            return self

        def sub(value):
            return sympy.sympify(value).xreplace(values)

        joints = tuple(
            replace(joint, **{field: sub(getattr(joint, field)) for field in (
                "rotation", "translation", "axis", "offset", "mass", "com", "inertia", "viscous", "coulomb", "armature",
                "coulomb_offset")},
                    link_frame=tuple(sub(part) for part in joint.link_frame))
            for joint in self.joints
        )
        floating = self.floating and replace(self.floating, **{field: sub(getattr(self.floating, field))
                                                                 for field in ("mass", "com", "inertia")})
        return replace(self, joints=joints, gravity=sub(self.gravity), parameters=(), floating=floating or None,
                       tool=tuple(sub(part) for part in self.tool), base=tuple(sub(part) for part in self.base),
                       frames=tuple((name, body, tuple(sub(part) for part in frame)) for name, body, frame in self.frames))

    def motion(self, i: int) -> tuple[Matrix, Matrix]:
        """(R, p): body frame i in its parent's body frame, as functions of q_i (0-based i)."""
        joint = self.joints[i]
        variable = self.q[i] + joint.offset
        if joint.revolute:
            return joint.rotation * axis_rotation(joint.axis, variable), joint.translation
        return joint.rotation, joint.translation + joint.rotation * joint.axis * variable


def joint_symbols(names: tuple[str, ...]) -> tuple[tuple[sympy.Symbol, ...], ...]:
    """Symbols of q, q̇ and q̈ for the given joint names."""
    return tuple(
        tuple(sympy.Symbol(name + suffix, real=True) for name in names) for suffix in ("", "_dot", "_ddot")
    )


def axis_rotation(axis: Matrix, angle: sympy.Expr) -> Matrix:
    """Rotation by ``angle`` about the unit ``axis``: the elementary rotation for ±e_x, ±e_y, ±e_z,
    Rodrigues' formula otherwise."""
    nonzero = [k for k in range(3) if axis[k] != 0]
    if len(nonzero) == 1 and abs(axis[nonzero[0]]) == 1:
        k = nonzero[0]
        return (rot_x, rot_y, rot_z)[k](angle * axis[k])
    c, s = sympy.cos(angle), sympy.sin(angle)
    return Matrix(c * sympy.eye(3) + s * skew(axis) + (1 - c) * axis * axis.T)


def rpy_rotation(roll: sympy.Expr, pitch: sympy.Expr, yaw: sympy.Expr) -> Matrix:
    """URDF's fixed-axis roll, pitch, yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    return Matrix(rot_z(yaw) * rot_y(pitch) * rot_x(roll))


def compose(first: tuple[Matrix, Matrix], second: tuple[Matrix, Matrix]) -> tuple[Matrix, Matrix]:
    """The frame ``second``, given in frame ``first``, in ``first``'s parent frame."""
    (r1, p1), (r2, p2) = first, second
    return Matrix(r1 * r2), Matrix(r1 * p2 + p1)


def rot_x(angle: sympy.Expr) -> Matrix:
    c, s = sympy.cos(angle), sympy.sin(angle)
    return Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(angle: sympy.Expr) -> Matrix:
    c, s = sympy.cos(angle), sympy.sin(angle)
    return Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(angle: sympy.Expr) -> Matrix:
    c, s = sympy.cos(angle), sympy.sin(angle)
    return Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def skew(x: Matrix) -> Matrix:
    """[x]×, with [x]× u = x × u."""
    return Matrix([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])


def inertia_matrix(entries: tuple[sympy.Expr, ...]) -> Matrix:
    """The symmetric 3x3 tensor of (xx, yy, zz, xy, xz, yz)."""
    xx, yy, zz, xy, xz, yz = entries
    return Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def homogeneous(rotation: Matrix, translation: Matrix | None = None) -> Matrix:
    """The 4x4 transform of ``rotation`` and ``translation`` (default zero)."""
    result = sympy.Matrix(sympy.diag(rotation, 1))
    if translation is not None:
        result[:3, 3] = translation
    return Matrix(result)
