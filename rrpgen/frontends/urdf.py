"""Front end, URDF: robot XML → the ``Chain`` model, from a base link to a tip link.

The XML is read by the standard library's expat with every DTD refused (so no entity expansion
and no external entity can be declared), a size limit, and nothing else opened: meshes,
``package://`` names and ``<transmission>``/``<gazebo>`` blocks are ignored.  Only ``<link>``,
``<joint>`` and what they hold are read; each error names the element and its line.

The chain runs from ``base`` (default: the root link) to ``tip`` (default: the end link of the only
chain of movable joints, with the fixed links below its last joint while they do not branch).
Fixed joints, and movable joints off the chain or named in ``lock`` (held at the given value,
default 0; a mimic joint follows the joint it mimics), are merged into the body they hang from:
masses, centres of mass and inertia tensors combined exactly.  Bodies rigidly attached to the base
do not move and are dropped, unless the root link flies free (``floating_base``, or a floating
joint from the root link).  A mimic joint moves with its driver (the joint it mimics, through mimics
of mimics) as m·q_driver + offset, with no coordinate of its own (``Joint.follows``), or is held with it.

As published files have them: the axis of a fixed joint is ignored (as URDF says); an inertia
entry below ``INERTIA_FLOOR`` is round-off, read as 0; an axis component within ``AXIS_ROUND_OFF``
of the axis's length is read as 0; only links that end up in a moving body are validated (a link
fixed to the base with data no rigid body has is left out with one warning); a mimic joint must
name a joint of the file.

Exactness: an angle that is the double nearest to a multiple of π/2 (``1.5707963267948966``) is
that multiple of ``pi``, an axis along a coordinate axis is exactly ±e_k, and a number with an
integer value is an integer; every other number stays the double it is written as.
"""

from __future__ import annotations

import difflib
import hashlib
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

import sympy
from sympy import ImmutableMatrix as Matrix

from ..errors import SpecError
from ..model import Chain, FloatingBase, Joint, axis_rotation, compose, inertia_matrix, rpy_rotation
from .bodies import Body, angle, exact, merge, unit
from .checks import capped, check_inertia, check_mass, robot_identifier
from .mimic import HeldJoints
from .xml import Element, read_xml

MAX_BYTES = 16 * 2**20
MAX_MAGNITUDE = 1e100
"""No number in a URDF is larger in magnitude: products of such numbers stay finite doubles."""
MOVABLE = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
REFUSED = ("planar",)
_JOINT_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.:/\-]*\Z")
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z")
_IDENTITY = (Matrix.eye(3), Matrix.zeros(3, 1))
INERTIA_FLOOR = 1e-15
"""An inertia entry of smaller magnitude (kg m², about 1e-4 of a 1 g bead's of 1 mm) is round-off
and read as 0 (published files carry entries of 1e-18 to 1e-35)."""
AXIS_ROUND_OFF = 1e-9
"""An axis component within this fraction of the axis's length is round-off and read as 0, so
that an axis ``0 -1 6.12e-17`` is exactly -e_y."""


@dataclass(frozen=True)
class _Inertial:
    """A link's inertial values as written, and where, for the checks of the bodies that move."""

    mass: float
    entries: tuple[float, ...]
    mass_path: str
    inertia_path: str


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: tuple[Matrix, Matrix]
    axis: Matrix
    viscous: sympy.Expr
    coulomb: sympy.Expr
    mimic: tuple[str, float, float] | None
    line: int


@dataclass(frozen=True)
class UrdfChain:
    """What the reader made of a URDF: the chain and what it did to get it (one line each)."""

    chain: Chain
    notes: tuple[str, ...]
    warnings: tuple[str, ...]


def parse_urdf(data: bytes | str, source: str = "<urdf>", *, base: str | None = None,
               tip: str | Sequence[str] | None = None, lock: dict[str, float] | None = None, name: str | None = None,
               gravity: tuple[float, float, float] | None = None, strict: bool = False,
               frames: Sequence[str] | None = None, floating_base: bool = False) -> UrdfChain:
    """The model of the URDF text ``data``: the serial chain from ``base`` to ``tip``; without a
    ``tip``, the only chain below ``base`` or, where several chains branch, the whole tree of
    movable joints; with several tips (a sequence), the branches that lead to them, a frame at
    each; ``frames`` (links) replace those frames (the tip's, the leaves' or the tips');
    ``floating_base``: the root link flies free (``Chain.floating``), as the child of a floating
    joint from the root link does; ``SpecError`` if the file or the choices cannot give one."""
    tips = () if tip is None or isinstance(tip, str) else tuple(tip)
    tip = tips[0] if len(tips) == 1 else None if tips else tip
    tips = tips if len(tips) > 1 else ()
    try:
        raw = data.encode("utf-8") if isinstance(data, str) else data
    except UnicodeEncodeError as error:
        raise SpecError(f"{source}: not UTF-8 text (a lone surrogate at offset {error.start})") from None
    if len(raw) > MAX_BYTES:
        raise SpecError(f"{source}: URDF is {len(raw):,} bytes; at most {MAX_BYTES:,} are read")
    reader = _Reader(source, strict)
    robot = reader.document(raw)
    gravity = tuple(float(g) for g in (gravity if gravity is not None else (0, 0, -9.81)))
    lock = {joint: float(value) for joint, value in (lock or {}).items()}
    frames = tuple(frames or ())
    choices = repr((base, tip, sorted(lock.items()), name, gravity) + ((tuple(tips),) if tips else ())
                   + (("frames", frames) if frames else ()) + (("floating",) if floating_base else ()))
    digest = hashlib.sha256(raw + b"\0" + choices.encode()).hexdigest()
    read = reader.chain(robot, base, tip, lock, name, gravity, digest, tuple(tips))
    if floating_base or reader.floating:
        read = reader.floated(read, base, lock)
    if not frames:
        return read
    return replace(read, chain=reader.named_frames(read.chain, base, frames, lock),
                   notes=(*read.notes, f"frames ({len(frames)}): {capped(list(frames))}"))


class _Reader(HeldJoints):
    FORMAT = "URDF"
    """The format's name in messages and in ``Chain.source``."""

    def __init__(self, source: str, strict: bool):
        self.source, self.strict = source, strict
        self.warnings: list[str] = []
        self.root = ""  # the root link, once ``chain`` has found it

    def error(self, element: Element | None, message: str) -> SpecError:
        return SpecError(f"{self.source}{f', line {element.line}' if element is not None else ''}: {message}")

    def where(self, line: int) -> str:
        """The file and ``line``, to start a message."""
        return f"{self.source}, line {line}"

    # -- XML ------------------------------------------------------------------------------------

    def document(self, raw: bytes) -> Element:
        """The checked ``<robot>`` root element of ``raw`` (``read_xml``: any DTD refused)."""
        return read_xml(raw, self.source, "robot", "a URDF")

    def attribute(self, element: Element, key: str, what: str) -> str:
        value = element.attributes.get(key)
        if value is None or not value.strip():
            raise self.error(element, f"{what}: missing attribute {key}=")
        return value.strip()

    def numbers(self, element: Element | None, key: str, count: int, what: str, default: str) -> list[float]:
        text = default if element is None else element.attributes.get(key, default)
        parts = text.split()
        if len(parts) != count or not all(_NUMBER.match(p) for p in parts):
            raise self.error(element, f"{what} <{element.tag}> {key}=: expected {count} finite number"
                             f"{'s' * (count > 1)}, got {text!r}")
        values = [float(p) for p in parts]
        if not all(abs(v) <= MAX_MAGNITUDE for v in values):
            raise self.error(element, f"{what} <{element.tag}> {key}=: expected numbers of magnitude at most "
                             f"{MAX_MAGNITUDE:g}, got {text!r}")
        return values

    def origin(self, element: Element, what: str) -> tuple[Matrix, Matrix]:
        origin = element.find("origin")
        xyz = self.numbers(origin, "xyz", 3, what, "0 0 0")
        roll, pitch, yaw = (angle(v) for v in self.numbers(origin, "rpy", 3, what, "0 0 0"))
        return rpy_rotation(roll, pitch, yaw), Matrix([exact(v) for v in xyz])

    # -- elements -------------------------------------------------------------------------------

    def link(self, element: Element) -> tuple[str, Body | None, _Inertial | None]:
        name = self.attribute(element, "name", "<link>")
        inertial = element.find("inertial")
        if inertial is None:
            return name, None, None
        what = f"link {name!r} <inertial>"
        mass_element, inertia_element = inertial.find("mass"), inertial.find("inertia")
        if mass_element is None or inertia_element is None:
            missing = "<mass>" if mass_element is None else "<inertia>"
            raise self.error(inertial, f"{what}: missing {missing}")
        (mass,) = self.numbers(mass_element, "value", 1, what, "")
        keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        entries = []
        for key in keys:
            entries += self.numbers(inertia_element, key, 1, what, "")
        entries = [0.0 if abs(v) < INERTIA_FLOOR else v for v in entries]
        record = _Inertial(mass, tuple(entries), f"{self.source}, line {mass_element.line}: {what} <mass> value=",
                           f"{self.source}, line {inertia_element.line}: {what} <inertia>")
        rotation, com = self.origin(inertial, what)
        inertia = rotation * inertia_matrix(tuple(exact(v) for v in entries)) * rotation.T
        return name, Body(exact(mass), com, Matrix(inertia)), record

    def check_body(self, links: list[str], moves: bool) -> None:
        """Check the inertial data of the links of one body: for a body that moves, a negative mass or
        an indefinite tensor is an error and a tensor that breaks the triangle inequality one warning
        (an error under strict); a body fixed to the base is left out, with one warning if its data
        are no rigid body's."""
        problems = []
        for link in links:
            record = self.inertials.get(link)
            if record is None:
                continue
            try:
                check_mass(record.mass, record.mass_path)
                problem = check_inertia(record.entries, record.inertia_path, self.strict and moves)
            except SpecError as error:
                if moves:
                    raise
                self.warnings.append(f"{error}; left out: the link is fixed to the base and does not move")
                return
            if problem and moves:
                problems.append(problem)
        if problems:
            more = len(problems) - 1
            self.warnings.append(problems[0] + (f" (and {more} more link{'s' * (more > 1)} of the same body)" if more else ""))

    def joint(self, element: Element) -> _Joint:
        name = self.attribute(element, "name", "<joint>")
        what = f"joint {name!r}"
        kind = self.attribute(element, "type", what)
        if kind in REFUSED:
            raise self.error(element, f"{what}: a {kind} joint is not supported (rrpgen reads revolute, continuous, "
                             "prismatic and fixed joints, and a floating joint from the root link)")
        if kind not in (*MOVABLE, "fixed", "floating"):
            raise self.error(element, f"{what}: unknown type {kind!r}; expected revolute, continuous, prismatic, fixed "
                             "or floating")
        ends = []
        for end in ("parent", "child"):
            tag = element.find(end)
            if tag is None:
                raise self.error(element, f"{what}: missing <{end} link=...>")
            ends.append(self.attribute(tag, "link", f"{what} <{end}>"))
        axis_element = element.find("axis") if kind in MOVABLE else None  # URDF ignores the axis of a fixed joint
        axis = self.numbers(axis_element, "xyz", 3, what, "1 0 0")
        length = math.hypot(*axis)
        if length < 1e-9:
            raise self.error(axis_element or element, f"{what} <axis> xyz=: expected a nonzero vector")
        axis = [0.0 if abs(v) <= AXIS_ROUND_OFF * length else v for v in axis]
        length = math.hypot(*axis)
        dynamics = element.find("dynamics")
        damping, friction = (self.numbers(dynamics, key, 1, what, "0")[0] for key in ("damping", "friction"))
        for key, value in (("damping", damping), ("friction", friction)):
            if value < 0:
                raise self.error(dynamics, f"{what} <dynamics> {key}=: expected a coefficient >= 0, got {value:g}")
        mimic_element = element.find("mimic")
        mimic = None
        if mimic_element is not None:
            mimic = (self.attribute(mimic_element, "joint", f"{what} <mimic>"),
                     self.numbers(mimic_element, "multiplier", 1, what, "1")[0],
                     self.numbers(mimic_element, "offset", 1, what, "0")[0])
        return _Joint(name, MOVABLE.get(kind, kind), ends[0], ends[1], self.origin(element, what),
                      unit(axis, length), exact(damping), exact(friction), mimic, element.line)

    # -- the chain ------------------------------------------------------------------------------

    def chain(self, robot: Element, base: str | None, tip: str | None, lock: dict[str, float],
              name: str | None, gravity: tuple[float, float, float], digest: str, tips: tuple[str, ...] = ()) -> UrdfChain:
        """The chain from ``base`` to ``tip`` (or the tree: see ``parse_urdf``), ``lock`` held, and what was done."""
        self.root = root = self.tree(robot)
        base = base or root
        if base not in self.bodies:
            raise SpecError(f"{self.source}: base link {base!r} is not in the {self.FORMAT}")
        for link in (tip, *tips):
            if link is not None and link not in self.bodies:
                raise SpecError(f"{self.source}: tip link {link!r} is not in the {self.FORMAT}")
        for joint_name in lock:
            if joint_name not in self.joints:
                raise SpecError(f"{self.source}: cannot lock joint {joint_name!r}: no such joint")
            if self.joints[joint_name].kind == "fixed":
                raise SpecError(f"{self.source}: cannot lock joint {joint_name!r}: it is fixed already")
        robot_name = name or robot_identifier(robot.attributes.get("name", "robot"))
        if not tip:
            ends = self.chain_ends(base, lock, tips)
            if len(ends) > 1:
                return self.tree_model(robot_name, base, lock, Matrix([exact(v) for v in gravity]), digest, tips or None)
            tip = tips[0] if tips else self.default_tip(base, lock)
        path = self.path(base, tip)
        movable = self.driven([j for j in path if j.kind != "fixed" and j.name not in lock], lock)
        if not movable:
            raise SpecError(f"{self.source}: no movable joint between base {base!r} and tip {tip!r}")
        self.check_coordinates(movable)
        values = self.locked_values(path, movable, lock)
        notes = self.locked_note(values, lock)
        fixed = [j.name for j in path if j.kind == "fixed"]
        if fixed:
            notes.append(f"fixed joint{'s' * (len(fixed) > 1)} merged on the chain ({len(fixed)}): " + capped(fixed))
        self.check_body([link for link, _ in self.rigid(base, {j.name for j in movable}, values)], moves=False)
        model_joints, tool = self.model_joints(path, movable, values, lock)
        chain = Chain(robot_name, tuple(model_joints), Matrix([exact(v) for v in gravity]), self.FORMAT, digest, tool=tool)
        return UrdfChain(chain, tuple(notes), tuple(self.warnings))

    def floated(self, read: UrdfChain, base: str | None, lock: dict[str, float]) -> UrdfChain:
        """``read`` on a floating base: the root link, with the links rigid with it, free in the world."""
        if base not in (None, self.root):
            raise SpecError(f"{self.source}: a floating base is the root link {self.root!r}, not {base!r}; "
                            "leave out the base link")
        moving = set(read.chain.joint_names)
        links = self.rigid(self.root, moving, self.held_values(self.root, moving, lock))
        self.check_body([link for link, _ in links], moves=True)
        body = merge([self.transform_body(link, frame) for link, frame in links])
        floating = FloatingBase(self.root, body.mass, body.com, body.inertia)
        return replace(read, chain=replace(read.chain, floating=floating),
                       notes=(*read.notes, f"floating base {self.root!r} ({float(body.mass):g} kg): q starts with its "
                              "position and quaternion x y z w, v with its linear and angular velocity in its frame"))

    def chain_ends(self, base: str, lock: dict[str, float], tips: tuple[str, ...]) -> dict[tuple[str, ...], list[str]]:
        """The chains of movable joints (not in ``lock``) below ``base`` that end at a leaf (or at
        one of ``tips``), none a part of another, each with the links it ends at."""
        leaves = list(tips) or sorted(link for link in self.descendants(base) if not self.children[link])
        chains = {leaf: tuple(j.name for j in self.path(base, leaf) if j.kind != "fixed" and j.name not in lock)
                  for leaf in leaves}
        groups: dict[tuple[str, ...], list[str]] = {}
        for leaf, chain in chains.items():
            if chain and not any(other != chain and other[:len(chain)] == chain for other in chains.values()):
                groups.setdefault(chain, []).append(leaf)
        return groups

    def locked_note(self, values: dict[str, float], lock: dict[str, float]) -> list[str]:
        """The build note on the held joints ``values`` (none if there are none)."""
        held = [f"{j} = {v:g}" + (" (mimic)" if self.joints[j].mimic and j not in lock else "") for j, v in values.items()]
        return [f"locked joint{'s' * (len(held) > 1)} ({len(held)}): {capped(held)}"] if held else []

    def several_chains(self, base: str, groups: dict[tuple[str, ...], list[str]], hint: str) -> SpecError:
        """The error for the chains ``groups`` (``chain_ends``) below ``base`` where one is needed."""
        shown = [group[0] if len(group) == 1 else f"{self.joints[chain[-1]].child} ({len(group)} leaf links)"
                 for chain, group in sorted(groups.items(), key=lambda item: item[1][0])]
        return SpecError(f"{self.source}: {len(groups)} chains of movable joints end below {base!r}, at "
                         f"{capped(shown)}; {hint}")

    def tree_model(self, robot_name: str, base: str, lock: dict[str, float], gravity: Matrix, digest: str,
                   tips: tuple[str, ...] | None) -> UrdfChain:
        """The tree of every movable joint below ``base`` not in ``lock`` (or of those on the way to
        ``tips``), in Pinocchio's joint order (depth first, the joints below each link by name), with
        a frame at each leaf link (or at each of ``tips``)."""
        ends = tips or tuple(sorted(link for link in self.descendants(base) if not self.children[link]))
        wanted = {j.name for j in self.driven([j for end in ends for j in self.path(base, end)
                                                if j.kind != "fixed" and j.name not in lock], lock)}
        order: list[_Joint] = []
        stack = [base]
        while stack:
            link = stack.pop()
            for joint in sorted(self.children[link], key=lambda j: j.name, reverse=True):
                stack.append(joint.child)
            if link != base and self.parents[link].name in wanted:
                order.append(self.parents[link])
        moving = {j.name for j in order}
        self.check_coordinates(order)
        values = self.held_values(base, moving, lock)
        index = {joint.child: k for k, joint in enumerate(order)}
        self.check_body([link for link, _ in self.rigid(base, moving, values)], moves=False)
        joints, parents = [], []
        for joint in order:
            owner, placement = self.placement(joint.parent, joint.origin, base, index, values)
            parents.append(index.get(owner, -1))
            links = self.rigid(joint.child, moving, values)
            self.check_body([link for link, _ in links], moves=True)
            body = merge([self.transform_body(link, frame) for link, frame in links])
            joints.append(self.model_joint(joint, placement, body, [j.name for j in order], lock))
        frames = []
        for end in ends:
            owner, placement = self.placement(end, _IDENTITY, base, index, values)
            if owner in index:
                frames.append((end, index[owner], placement))
        notes = [f"a tree of {len(order)} joints, {len(frames)} frames ({capped([f[0] for f in frames])})",
                 *self.locked_note(values, lock)]
        chain = Chain(robot_name, tuple(joints), gravity, self.FORMAT, digest, parents=tuple(parents), frames=tuple(frames))
        return UrdfChain(chain, tuple(notes), tuple(self.warnings))

    def named_frames(self, chain: Chain, base: str | None, frames: tuple[str, ...], lock: dict[str, float]) -> Chain:
        """``chain`` with its frames of kinematics at the links ``frames``, each rigid with a body of
        the chain (links of joints the model holds move with the body they hang from) or with its
        floating base."""
        base = base or self.root
        index = {self.joints[joint.name].child: k for k, joint in enumerate(chain.joints)}
        values = self.held_values(base, set(chain.joint_names), lock)
        placed = []
        for position, link in enumerate(frames):
            if link not in self.bodies:
                close = difflib.get_close_matches(link, sorted(self.bodies), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise SpecError(f"{self.source}: frames[{position}]: link {link!r} is not in the {self.FORMAT}{hint}")
            if link in frames[:position]:
                raise SpecError(f"{self.source}: frames[{position}]: link {link!r} is named twice")
            if link != base and link not in self.descendants(base):
                raise SpecError(f"{self.source}: frames[{position}]: link {link!r} is not below the base link {base!r}")
            owner, placement = self.placement(link, _IDENTITY, base, index, values)
            if owner not in index and not chain.floating:
                raise SpecError(f"{self.source}: frames[{position}]: link {link!r} is fixed to the base {base!r}; "
                                "a frame of kinematics must move with a joint of the model")
            placed.append((link, index.get(owner, -1), placement))  # -1: on a floating base
        return replace(chain, frames=tuple(placed))

    def placement(self, link: str, frame: tuple[Matrix, Matrix], base: str, index: dict[str, int],
                  values: dict[str, float]) -> tuple[str, tuple[Matrix, Matrix]]:
        """The body ``link`` is rigid with (the child link of a model joint in ``index``, or ``base``)
        and ``frame`` (given in ``link``'s frame) in that body's frame."""
        while link != base and link not in index:
            joint = self.parents[link]
            frame = compose(compose(joint.origin, self.held(joint, values)), frame)
            link = joint.parent
        return link, frame

    def model_joint(self, joint: _Joint, placement: tuple[Matrix, Matrix], body: Body, order: list[str],
                    lock: dict[str, float]) -> Joint:
        """The model joint of ``joint`` (one of ``order``, the model's joints) moving ``body``."""
        driver, multiplier, offset = self.driver(joint, lock)
        follows = None if driver == joint.name else (order.index(driver), exact(multiplier))
        return Joint(joint.name, joint.kind, placement[0], placement[1], joint.axis, exact(offset) if follows else sympy.S.Zero,
                     body.mass, body.com, body.inertia, joint.viscous, joint.coulomb, follows=follows)

    def tree(self, robot: Element) -> str:
        """Read every link and joint, check that they form a tree, and give its root link."""
        self.bodies: dict[str, Body | None] = {}
        self.inertials: dict[str, _Inertial] = {}
        self.joints: dict[str, _Joint] = {}
        lines: dict[str, int] = {}
        parent_joint: dict[str, _Joint] = {}
        for element in robot.children:
            if element.tag == "link":
                link, body, record = self.link(element)
                if link in self.bodies:
                    raise self.error(element, f"link {link!r} is defined twice (first at line {lines[link]})")
                self.bodies[link], lines[link] = body, element.line
                if record:
                    self.inertials[link] = record
        for element in robot.children:
            if element.tag != "joint":
                continue
            joint = self.joint(element)
            if joint.name in self.joints:
                raise self.error(element, f"joint {joint.name!r} is defined twice (first at line "
                                 f"{self.joints[joint.name].line})")
            for end in (joint.parent, joint.child):
                if end not in self.bodies:
                    raise self.error(element, f"joint {joint.name!r}: link {end!r} is not defined")
            if joint.child in parent_joint:
                raise self.error(element, f"joint {joint.name!r}: link {joint.child!r} already has a parent joint "
                                 f"({parent_joint[joint.child].name!r}); a URDF is a tree")
            self.joints[joint.name], parent_joint[joint.child] = joint, joint
        if not self.bodies:
            raise self.error(robot, "<robot> has no <link>")
        for joint in self.joints.values():
            if joint.mimic and joint.mimic[0] not in self.joints:
                raise SpecError(f"{self.where(joint.line)}: joint {joint.name!r} mimics {joint.mimic[0]!r}, "
                                "which is not a joint of this URDF")
        roots = [link for link in self.bodies if link not in parent_joint]
        if not roots:
            raise self.cycle(next(iter(self.bodies)), parent_joint)
        if len(roots) != 1:
            raise self.error(robot, f"expected one root link, found {len(roots)}: {capped(roots)}")
        self.children: dict[str, list[_Joint]] = {link: [] for link in self.bodies}
        self.parents = parent_joint
        for joint in self.joints.values():
            self.children[joint.parent].append(joint)
        unreached = sorted(set(self.bodies) - self.descendants(roots[0]))
        if unreached:
            raise self.cycle(unreached[0], parent_joint)
        return self.free_root(roots[0])

    def free_root(self, root: str) -> str:
        """The root of the tree: ``root``, or the child of a floating joint from it (the file's own
        floating base, ``self.floating``), which the model then flies free."""
        floating = [joint for joint in self.joints.values() if joint.kind == "floating"]
        self.floating = bool(floating)
        if not floating:
            return root
        joint = next((j for j in floating if j.parent != root), floating[0])
        if joint.parent != root or len(self.children[root]) > 1:
            raise SpecError(f"{self.where(joint.line)}: joint {joint.name!r}: a floating joint is read only as the "
                            f"one joint from the root link {root!r} (a floating base)")
        if joint.origin != _IDENTITY:
            raise SpecError(f"{self.where(joint.line)}: joint {joint.name!r}: a floating joint's <origin> must be the "
                            "identity (its pose is the configuration q)")
        del self.joints[joint.name], self.parents[joint.child]
        self.children[root] = []
        return joint.child

    def cycle(self, link: str, parent_joint: dict[str, _Joint]) -> SpecError:
        """The error for the cycle of joints above ``link`` (a link no path from the root reaches)."""
        seen: list[str] = []
        while link not in seen:
            seen.append(link)
            link = parent_joint[link].parent
        loop = seen[seen.index(link):]
        joints = sorted((parent_joint[member] for member in loop), key=lambda j: (j.line, j.name))
        return SpecError(f"{self.source}, line {joints[0].line}: the joints {capped([j.name for j in joints])} form a "
                         f"cycle through the links {capped(sorted(loop))}; a URDF is a tree")

    def check_coordinates(self, movable: list[_Joint]) -> None:
        """The chain joints name the coordinates: plain names, no rate of one another."""
        names = {joint.name for joint in movable}
        for joint in movable:
            if not _JOINT_NAME.match(joint.name):
                raise SpecError(f"{self.where(joint.line)}: joint name {joint.name!r} on the chain: expected "
                                "a letter or digit, then letters, digits and _ . : / - (it names a coordinate)")
            for rate in (joint.name + "_dot", joint.name + "_ddot"):
                if rate in names:
                    raise SpecError(f"{self.where(joint.line)}: joint names {joint.name!r} and {rate!r} "
                                    "clash (the second is the rate of the first)")

    def descendants(self, link: str) -> set[str]:
        found, stack = set(), [link]
        while stack:
            current = stack.pop()
            if current not in found:
                found.add(current)
                stack.extend(j.child for j in self.children[current])
        return found

    def default_tip(self, base: str, lock: dict[str, float]) -> str:
        """The end link of the only chain of movable joints (not in ``lock``) below ``base``: the
        child of its last movable joint and the fixed links below it while they do not branch (a
        flange, an end effector)."""
        chains = [tuple(j.name for j in self.path(base, leaf) if j.kind != "fixed" and j.name not in lock)
                  for leaf in self.descendants(base) if not self.children[leaf]]
        longest = max(chains, key=len)
        if not longest:
            raise SpecError(f"{self.source}: no movable joint below the base link {base!r}")
        end = self.joints[longest[-1]].child
        while len(self.children[end]) == 1 and self.children[end][0].kind == "fixed":
            end = self.children[end][0].child
        return end

    def path(self, base: str, tip: str) -> list[_Joint]:
        """The joints from ``base`` down to ``tip``."""
        joints, link = [], tip
        while link != base:
            joint = self.parents.get(link)
            if joint is None:
                raise SpecError(f"{self.source}: the tip link {tip!r} is not below the base link {base!r}")
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def locked_values(self, path: list[_Joint], movable: list[_Joint], lock: dict[str, float]) -> dict[str, float]:
        """Every movable joint that is not a chain joint, with its ``held_value``."""
        chain_names = {j.name for j in movable}
        below = set().union(*(self.descendants(j.child) for j in movable))
        held = sorted(j.name for link in below for j in self.children[link] if j.kind != "fixed" and j.name not in chain_names)
        held += [j.name for j in path if j.kind != "fixed" and j.name not in chain_names]
        values: dict[str, float] = {}
        for joint_name in held:
            values[joint_name] = self.held_value(self.joints[joint_name], chain_names, lock,
                                                 "its branch (build the tree: no --tip, or --tips with its link)")
        return values

    def model_joints(self, path: list[_Joint], movable: list[_Joint], values: dict[str, float],
                     lock: dict[str, float]) -> tuple[list[Joint], tuple[Matrix, Matrix]]:
        """One model joint per chain joint, with its placement and the merged body it moves; and the
        tip link's frame in the last body frame (the tool frame)."""
        placement = _IDENTITY
        result = []
        for joint in path:
            placement = compose(placement, joint.origin)
            if joint in movable:
                body_links = self.rigid(joint.child, {j.name for j in movable}, values)
                self.check_body([link for link, _ in body_links], moves=True)
                body = merge([(self.transform_body(link, frame)) for link, frame in body_links])
                result.append(self.model_joint(joint, placement, body, [j.name for j in movable], lock))
                placement = _IDENTITY
            else:
                placement = compose(placement, self.held(joint, values))
        return result, placement

    def rigid(self, link: str, moving: set[str], values: dict[str, float]) -> list[tuple[str, tuple[Matrix, Matrix]]]:
        """The links rigid with ``link`` (through fixed and held joints) and their frames in its frame."""
        found, stack = [], [(link, _IDENTITY)]
        while stack:
            current, frame = stack.pop()
            found.append((current, frame))
            for joint in sorted(self.children[current], key=lambda j: j.name, reverse=True):
                if joint.name not in moving:
                    stack.append((joint.child, compose(compose(frame, joint.origin), self.held(joint, values))))
        return found

    def held(self, joint: _Joint, values: dict[str, float]) -> tuple[Matrix, Matrix]:
        """The motion of a fixed or held joint at its value."""
        if joint.kind == "fixed" or values.get(joint.name, 0.0) == 0:
            return _IDENTITY
        value = exact(values[joint.name])
        if joint.kind == "revolute":
            return axis_rotation(joint.axis, value), Matrix.zeros(3, 1)
        return Matrix.eye(3), joint.axis * value

    def transform_body(self, link: str, frame: tuple[Matrix, Matrix]) -> Body | None:
        body = self.bodies[link]
        if body is None:
            return None
        rotation, translation = frame
        return Body(body.mass, Matrix(rotation * body.com + translation), Matrix(rotation * body.inertia * rotation.T))
