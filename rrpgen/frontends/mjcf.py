"""Front end, MJCF: MuJoCo's XML → the ``Chain`` model, read through MuJoCo's own compiler.

MuJoCo (the ``mujoco`` package: ``pip install 'rrpgen[mjcf]'``) compiles the file, so that
defaults and classes, ``<include>``, angle units, every orientation form and the inertias it
computes from geoms mean what they mean in MuJoCo.  Like xacro, MuJoCo's compiler opens the files
the description names: its ``<include>`` files (relative to the file's folder) and its assets
(meshes, from which it computes the inertia of a mesh geom).  The reader then walks the compiled
``MjModel``; no other file is opened.

Bodies are the links.  A body with hinge or slide joints is a run of model joints, one per MuJoCo
joint, in MuJoCo's order: each model frame sits at its hinge's anchor (``jnt_pos``) with the body's
orientation, so every placement between them is a pure translation and frames stay exact.  A body
without a joint is welded to its parent.  The chain or tree is chosen, and what is off it merged, by
the URDF reader's rules (``base``, ``tip``, ``lock``; see ``urdf``): a joint off the model, or locked,
is held at its ``lock`` value, default its reference position ``qpos0`` (the joint's ``ref``, 0
unless the file sets it: the pose the file draws).  The coordinates are MuJoCo's ``qpos``: a joint
moves by q - qpos0.

``damping`` is the viscous friction, ``armature`` the armature; gravity is ``<option gravity>``
(in the base body's frame, as it is at the held values, when the base is not the world).  A free
joint of the one body on the world makes that body a floating base (in Pinocchio's conventions, not
MuJoCo's qpos and qvel); other free joints and ball joints are refused; an active joint equality
that is linear (``polycoef`` a0, a1) makes its
first joint a mimic joint of its second, as a URDF ``<mimic>``; ``frictionloss`` (a constraint in
MuJoCo), ``stiffness``, ``gravcomp``, fluid forces, tendons, other equality constraints and
actuators are not part of the model: one warning line each.

Exactness: a rotation entry within ``ROTATION_ROUND_OFF`` of 0 or ±1 (a quarter turn, a
diagonalized inertia's frame) is that integer, an axis component within ``AXIS_ROUND_OFF`` of the
axis's length is 0, an integer-valued number is an integer; every other number is the double
MuJoCo compiled.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import sympy
from sympy import ImmutableMatrix as Matrix

from ..errors import SpecError
from ..model import Chain, compose, inertia_matrix
from .bodies import Body, exact, unit
from .checks import capped, printable
from .urdf import (
    AXIS_ROUND_OFF,
    INERTIA_FLOOR,
    MAX_BYTES,
    MAX_MAGNITUDE,
    UrdfChain,
    _Inertial,
    _Joint,
    _Reader,
)
from .xml import Element

ROTATION_ROUND_OFF = 1e-14
"""A rotation-matrix entry this close to 0, 1 or -1 is read as exactly that (6e-17 for cos 90°)."""
_ROOT_TAG = re.compile(rb"\s*(?:<\?.*?\?>\s*|<!--.*?-->\s*)*<([A-Za-z_][\w.:-]*)", re.S)
_FREE, _BALL, _SLIDE, _HINGE = range(4)
_JOINT_EQUALITY = 2  # mjEQ_JOINT
_COMPILED = ("body_parentid", "body_jntadr", "body_jntnum", "body_pos", "body_quat", "body_mass", "body_ipos", "body_iquat",
             "body_inertia", "jnt_type", "jnt_pos", "jnt_axis", "jnt_qposadr", "jnt_dofadr", "qpos0", "dof_armature",
             "dof_damping", "gravity", "eq_type", "eq_obj1id", "eq_obj2id", "eq_data", "eq_active0")
"""The arrays of an ``MjModel`` that the model is made of."""
_IDENTITY = (Matrix.eye(3), Matrix.zeros(3, 1))


def root_tag(data: bytes) -> str | None:
    """The name of the first element of the XML text ``data`` (after the declaration and comments)."""
    found = _ROOT_TAG.match(data.removeprefix(b"\xef\xbb\xbf"))
    return found.group(1).decode("ascii") if found else None


def parse_mjcf(data: bytes | str, source: str = "<mjcf>", *, path: str | Path | None = None, base: str | None = None,
               tip: str | Sequence[str] | None = None, lock: dict[str, float] | None = None, name: str | None = None,
               gravity: tuple[float, float, float] | None = None, strict: bool = False) -> UrdfChain:
    """The model of the MJCF text ``data``, chosen by the URDF reader's rules (``parse_urdf``): the
    serial chain from ``base`` to ``tip`` (bodies), or without a tip, the only chain or, where
    several branch, the whole tree; several tips keep the branches that lead to them.  MuJoCo
    compiles the file at ``path`` when given (so that its includes resolve), else ``data``.
    ``lock`` holds joints at qpos values; ``gravity`` (base frame) replaces the file's.
    ``SpecError`` if the file or the choices cannot give one."""
    tips = () if tip is None or isinstance(tip, str) else tuple(tip)
    tip = tips[0] if len(tips) == 1 else None if tips else tip
    tips = tips if len(tips) > 1 else ()
    try:
        raw = data.encode("utf-8") if isinstance(data, str) else data
    except UnicodeEncodeError as error:
        raise SpecError(f"{source}: not UTF-8 text (a lone surrogate at offset {error.start})") from None
    if len(raw) > MAX_BYTES:
        raise SpecError(f"{source}: MJCF is {len(raw):,} bytes; at most {MAX_BYTES:,} are read")
    if root_tag(raw) != "mujoco":
        raise SpecError(f"{source}: expected a <mujoco> root element")
    model, compiler_warnings = _compile(raw, source, path)
    reader = _MjcfReader(source, strict, model)
    reader.warnings += compiler_warnings
    lock = {joint: float(value) for joint, value in (lock or {}).items()}
    choices = (base, tip, sorted(lock.items()), name, gravity) + ((tips,) if tips else ())
    digest = hashlib.sha256(b"\0".join([raw, repr(choices).encode(), *reader.compiled()])).hexdigest()
    base = base or reader.root
    if base in reader.bodies and all(end in reader.bodies for end in tips):  # else the chain names what is unknown
        if not tip and len(reader.chain_ends(base, lock, tips)) <= 1:
            tip = tips[0] if tips else reader.default_tip(base, lock)
        gravity = gravity if gravity is not None else reader.base_gravity(base, lock)
    gravity = tuple(float(g) for g in (gravity if gravity is not None else model.opt.gravity))
    model_name = model.names.split(b"\0", 1)[0].decode("utf-8", "replace")
    if model_name == "MuJoCo Model" and path is not None:  # the compiler's default: name it after the file
        model_name = Path(path).stem
    read = reader.chain(Element("mujoco", {"name": model_name}, 1), base, tip, lock, name, gravity, digest, tips)
    if reader.floating:
        read = reader.floated(read, None, lock)
    return replace(read, chain=reader.finish(read.chain, base, tip),
                   warnings=(*read.warnings, *reader.left_out(read.chain)))


def _compile(raw: bytes, source: str, path: str | Path | None) -> tuple[object, list[str]]:
    """The ``MjModel`` of ``raw`` (or of the file at ``path``) and MuJoCo's warnings, its errors as
    one line."""
    try:
        import mujoco
    except ImportError:
        raise SpecError(f"{source}: an MJCF file is read by MuJoCo's compiler, which is not installed: "
                        "pip install 'rrpgen[mjcf]'") from None
    warnings: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(warnings.append)  # not printed: reported as rrpgen's warnings
    try:
        text = raw.decode("utf-8")
        model = mujoco.MjModel.from_xml_path(str(path)) if path is not None else mujoco.MjModel.from_xml_string(text)
    except UnicodeDecodeError as error:
        raise SpecError(f"{source}: not UTF-8 text (offset {error.start})") from None
    except (ValueError, mujoco.FatalError) as error:
        raise SpecError(f"{source}: MuJoCo cannot compile it: {_one_line(str(error)) or type(error).__name__}") from None
    finally:
        mujoco.set_mju_user_warning(previous)
    return model, [f"{source}: MuJoCo: {_one_line(message)}" for message in dict.fromkeys(warnings)]


def _one_line(message: str) -> str:
    """MuJoCo's message on one line: its lines joined by "; " (by a space after a colon)."""
    message = re.sub(r"(?<!:)\s*\n\s*", "; ", message.strip())
    return printable(re.sub(r"\s+", " ", message))


class _MjcfReader(_Reader):
    """The URDF reader's chain rules over the tree of a compiled ``MjModel``: each link is a body
    (or, in a body with several joints, the frame after one of them) in the frame of its last
    hinge's anchor (``anchor``: that point in the body frame)."""

    FORMAT = "MJCF"

    def __init__(self, source: str, strict: bool, model):
        super().__init__(source, strict)
        self.model = model
        self.root = self.read_tree()

    def where(self, line: int) -> str:
        return self.source  # a compiled model keeps no lines

    def tree(self, robot: Element) -> str:
        return self.root

    def read_tree(self) -> str:
        """Fill the links and joints of the URDF reader from the model; give the root link."""
        import mujoco

        m = self.model
        for key in _COMPILED:
            values = _field(m, key)
            if not np.all(np.abs(values) <= MAX_MAGNITUDE):
                raise SpecError(f"{self.source}: MuJoCo compiled {key} to values that are not finite numbers of "
                                f"magnitude at most {MAX_MAGNITUDE:g}")
        self.bodies, self.inertials, self.joints = {}, {}, {}
        self.anchor: dict[str, Matrix] = {}
        self.reference: dict[str, float] = {}
        self.joint_ids: dict[str, int] = {}
        body_names = _names(m, mujoco.mjtObj.mjOBJ_BODY, m.nbody, "body #{}")
        joint_names = _names(m, mujoco.mjtObj.mjOBJ_JOINT, m.njnt, "joint{}")
        links, joint_keys = set(body_names), set(joint_names)
        last_link, last_anchor = {0: body_names[0]}, {0: np.zeros(3)}
        self.bodies[body_names[0]], self.anchor[body_names[0]] = None, Matrix.zeros(3, 1)
        self.floating = False
        for b in range(1, m.nbody):
            joints = range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b])
            if any(m.jnt_type[j] == _FREE for j in joints):
                self.free_root(b, list(joints), body_names, joint_names)
                joints = range(0)
            for j in joints:
                self.check_type(m.jnt_type[j], joint_names[j], body_names[b])
            anchors = [m.jnt_pos[j].copy() if m.jnt_type[j] == _HINGE else np.zeros(3) for j in joints] or [np.zeros(3)]
            rotation = _rotation(m.body_quat[b])
            parent, link = m.body_parentid[b], last_link[m.body_parentid[b]]
            origin = (_matrix(rotation), _matrix(m.body_pos[b] + rotation @ anchors[0] - last_anchor[parent]))
            if self.floating and parent == 0:
                pass  # the floating base: its pose is q, it hangs from nothing
            elif not joints:
                self.add(_unique(f"{body_names[b]} (welded)", joint_keys), "fixed", link, body_names[b], origin,
                         Matrix([1, 0, 0]), 0.0)
            for k, j in enumerate(joints):
                child = body_names[b] if k == len(joints) - 1 else _unique(f"{body_names[b]}/{joint_names[j]}", links)
                if k:
                    origin = (Matrix.eye(3), _matrix(anchors[k] - anchors[k - 1]))
                self.add(joint_names[j], "revolute" if m.jnt_type[j] == _HINGE else "prismatic", link, child, origin,
                         _axis(m.jnt_axis[j]), float(m.dof_damping[m.jnt_dofadr[j]]))
                self.reference[joint_names[j]], self.joint_ids[joint_names[j]] = float(m.qpos0[m.jnt_qposadr[j]]), j
                if child != body_names[b]:
                    self.bodies[child], self.anchor[child] = None, _matrix(anchors[k])
                link = child
            last_link[b], last_anchor[b] = body_names[b], anchors[-1]
            self.anchor[body_names[b]] = _matrix(anchors[-1])
            self.bodies[body_names[b]] = body = _inertial(m, b, anchors[-1])
            if body is not None:
                what = f"{self.source}: body {body_names[b]!r}"
                entries = tuple(float(body.inertia[i, j]) for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)))
                self.inertials[body_names[b]] = _Inertial(float(body.mass), entries, f"{what} mass", f"{what} inertia")
        self.couplings = self.read_couplings(joint_names)
        self.children = {link: [] for link in self.bodies}
        self.parents = {}
        for joint in self.joints.values():
            self.children[joint.parent].append(joint)
            self.parents[joint.child] = joint
        return self.floating or body_names[0]

    def free_root(self, body: int, joints: list[int], body_names: list[str], joint_names: list[str]) -> None:
        """Make ``body``, whose joints include a free joint, the floating base (``self.floating``,
        its name): it must be the one body on the world, the free joint its only joint."""
        m = self.model
        on_world = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
        if m.body_parentid[body] != 0 or len(joints) > 1 or on_world != [body]:
            free = next(j for j in joints if m.jnt_type[j] == _FREE)
            raise SpecError(f"{self.source}: joint {printable(joint_names[free])!r} of body "
                            f"{printable(body_names[body])!r} is a free joint, read only as the one joint of the "
                            "one body on the world (a floating base)")
        self.floating = body_names[body]

    def read_couplings(self, joint_names: list[str]) -> int:
        """Make each active joint equality that is linear, joint1 - qpos0₁ = a0 + a1 (joint2 - qpos0₂),
        a mimic joint of joint2 (in qpos: multiplier a1, offset qpos0₁ + a0 - a1 qpos0₂); give their count."""
        m, count = self.model, 0
        for i in range(m.neq):
            a = m.eq_data[i][:5]
            if m.eq_type[i] != _JOINT_EQUALITY or not m.eq_active0[i] or m.eq_obj2id[i] < 0 or np.any(a[2:] != 0):
                continue
            follower, leader = joint_names[m.eq_obj1id[i]], joint_names[m.eq_obj2id[i]]
            offset = self.reference[follower] + a[0] - a[1] * self.reference[leader]
            self.joints[follower] = replace(self.joints[follower], mimic=(leader, float(a[1]), float(offset)))
            count += 1
        return count

    def check_type(self, kind: int, joint: str, body: str) -> None:
        """Refuse a ball or free joint."""
        if kind in (_FREE, _BALL):
            what = ("a free joint, read only as the one joint of the one body on the world (a floating base)"
                    if kind == _FREE else "a ball joint, which is not supported (rrpgen builds hinge and slide joints)")
            raise SpecError(f"{self.source}: joint {printable(joint)!r} of body {printable(body)!r} is {what}")

    def add(self, name: str, kind: str, parent: str, child: str, origin: tuple[Matrix, Matrix], axis: Matrix,
            damping: float) -> None:
        self.joints[name] = _Joint(name, kind, parent, child, origin, axis, exact(damping), sympy.S.Zero, None, 0)

    def rest(self, joint: str) -> float:
        """A held joint that ``lock`` does not name is at its reference position qpos0."""
        return self.reference[joint]

    def held(self, joint: _Joint, values: dict[str, float]) -> tuple[Matrix, Matrix]:
        """The motion of a welded or held joint: by its held qpos less qpos0."""
        if joint.kind == "fixed":
            return _IDENTITY
        reference = self.reference[joint.name]
        return super().held(joint, {joint.name: values.get(joint.name, reference) - reference})

    def base_gravity(self, base: str, lock: dict[str, float]) -> tuple[float, float, float]:
        """``<option gravity>`` in the frame of the link ``base`` as it is at the held values."""
        rotation = Matrix.eye(3)
        for joint in self.path(self.root, base):
            rotation = rotation * joint.origin[0] * self.held(joint, lock)[0]
        return tuple(np.array(rotation.tolist(), float).T @ np.array(self.model.opt.gravity, float))

    def finish(self, chain: Chain, base: str, tip: str | None) -> Chain:
        """The chain or tree with what the URDF rules leave out: the offsets (-qpos0), the armature,
        the MuJoCo body frames as link frames, and the base frame and the tool frame (a chain's, at
        ``tip``) or the frames (a tree's) at the bodies' origins."""
        m = self.model
        joints = []
        for i, joint in enumerate(chain.joints):
            dof = m.jnt_dofadr[self.joint_ids[joint.name]]
            on_base = self.anchor[base] if chain.parent[i] < 0 else Matrix.zeros(3, 1)
            joints.append(replace(joint, offset=joint.offset - exact(self.reference[joint.name]), armature=exact(m.dof_armature[dof]),
                                  link_frame=(Matrix.eye(3), -self.anchor[self.joints[joint.name].child]),
                                  translation=Matrix(joint.translation + on_base)))
        frames = tuple((link, body, compose(frame, (Matrix.eye(3), -self.anchor[link]))) for link, body, frame in chain.frames)
        tool = compose(chain.tool, (Matrix.eye(3), -self.anchor[tip])) if tip else chain.tool
        return replace(chain, joints=tuple(joints), tool=tool, frames=frames)

    def left_out(self, chain: Chain) -> list[str]:
        """One warning line per kind of MuJoCo force that the model leaves out."""
        m = self.model
        dofs = {name: m.jnt_dofadr[self.joint_ids[name]] for name in chain.joint_names}
        warnings = []
        for label, values, why in (
                ("frictionloss", m.dof_frictionloss, "dry friction is a constraint in MuJoCo, not a force law"),
                ("stiffness", m.jnt_stiffness, "joint springs are not modelled")):
            named = [name for name, dof in dofs.items()
                     if (values[dof] if label == "frictionloss" else values[self.joint_ids[name]]) != 0]
            if named:
                warnings.append(f"{self.source}: {label} of joint{'s' * (len(named) > 1)} {capped(named)} left out "
                                f"({why})")
        if np.any(m.body_gravcomp != 0):
            warnings.append(f"{self.source}: gravcomp left out: g(q) is the full gravity load")
        if m.opt.density != 0 or m.opt.viscosity != 0:
            warnings.append(f"{self.source}: fluid forces (option density, viscosity) left out")
        for count, what in ((m.ntendon, "tendon"), (m.neq - self.couplings, "equality constraint"), (m.nu, "actuator")):
            if count:
                warnings.append(f"{self.source}: {count} {what}{'s' * (count > 1)} not part of the model"
                                + (" (τ is the joint force, not the controls)" if what == "actuator" else ""))
        return warnings

    def compiled(self) -> list[bytes]:
        """The compiled values the model is made of, for the content hash."""
        return [np.ascontiguousarray(_field(self.model, key)).tobytes() for key in _COMPILED] + [bytes(self.model.names)]


def _field(model, key: str) -> np.ndarray:
    """The array ``key`` of ``model`` (``opt.gravity`` for ``gravity``)."""
    return np.asarray(model.opt.gravity if key == "gravity" else getattr(model, key))


def _names(model, kind, count: int, unnamed: str) -> list[str]:
    """The names of the ``count`` objects of ``kind``; an unnamed one is ``unnamed`` with its id
    (primed until no named object has it)."""
    import mujoco

    names = [mujoco.mj_id2name(model, kind, i) or "" for i in range(count)]
    taken = set(names)
    return [name or _unique(unnamed.format(i), taken) for i, name in enumerate(names)]


def _unique(name: str, taken: set[str]) -> str:
    """``name``, primed until it is not in ``taken``, which then holds it."""
    while name in taken:
        name += "'"
    taken.add(name)
    return name


def _rotation(quaternion: np.ndarray) -> np.ndarray:
    """The rotation matrix of a quaternion (w, x, y, z), entries within ``ROTATION_ROUND_OFF`` of 0 or
    ±1 made exact."""
    w, x, y, z = np.asarray(quaternion, float) / np.linalg.norm(quaternion)
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    nearest = np.round(rotation)
    return np.where(np.abs(rotation - nearest) <= ROTATION_ROUND_OFF, nearest, rotation)


def _matrix(values: np.ndarray) -> Matrix:
    """A numeric vector or matrix as exact sympy values (integer-valued entries as integers)."""
    values = np.asarray(values, float)
    if values.ndim == 1:
        return Matrix([exact(v) for v in values])
    return Matrix([[exact(v) for v in row] for row in values])


def _axis(axis: np.ndarray) -> Matrix:
    """A joint axis as a unit vector, round-off components read as 0 (the URDF reader's rule)."""
    length = float(np.linalg.norm(axis))
    kept = [0.0 if abs(v) <= AXIS_ROUND_OFF * length else float(v) for v in axis]
    return unit(kept, float(np.linalg.norm(kept)))


def _inertial(model, body: int, anchor: np.ndarray) -> Body | None:
    """The mass, centre of mass and inertia tensor of ``body`` in its link frame (at ``anchor``)."""
    mass = float(model.body_mass[body])
    if mass == 0 and not np.any(model.body_inertia[body]):
        return None
    rotation = _rotation(model.body_iquat[body])
    tensor = rotation @ np.diag(model.body_inertia[body]) @ rotation.T
    entries = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]
    inertia = inertia_matrix(tuple(exact(0.0 if abs(v) < INERTIA_FLOOR else v) for v in entries))
    return Body(exact(mass), _matrix(model.body_ipos[body] - anchor), inertia)
