"""Front end, YAML: spec text → a validated, typed ``RobotSpec`` (DH rows) or ``UrdfReference``.

All validation of YAML input lives here (the URDF reader, ``urdf``, shares the checks of values).
Every problem raises ``SpecError`` with a message that names the key path (``links[2].inertia.xy``)
and says what was expected; later stages rely on what this module guarantees (identifiers, finite
values, masses >= 0, symmetric positive semi-definite inertia tensors).  A tensor that breaks the
triangle inequality is physically impossible but appears in published tables: it is accepted with
a warning (``RobotSpec.warnings``), and refused under ``strict``.
"""

from __future__ import annotations

import difflib
import hashlib
import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import sympy
import yaml

from ..errors import SpecError
from .checks import (
    check_inertia,
    check_mass,
    check_name,
    kind_of,
    printable,
    shown,
    xacro_arguments,
)
from .expressions import ExpressionError, parse_expression

JOINT_TYPES = ("revolute", "prismatic")
CONVENTIONS = ("standard", "modified")
INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
_TOP_KEYS = ("name", "convention", "gravity", "parameters", "runtime", "links", "strict", "tool", "frames", "base")
_PLACEMENT_KEYS = ("xyz", "rpy")
_FLOATING_KEYS = ("floating", "mass", "com", "inertia")
_FRAME_KEYS = ("name", "link", "xyz", "rpy")
_URDF_KEYS = ("urdf", "name", "base", "tip", "lock", "gravity", "strict", "xacro_args", "frames", "floating_base")
_LINK_KEYS = ("name", "parent", "joint", "gamma", "b", "placement", "a", "alpha", "d", "theta", "mass", "com", "inertia",
              "friction", "armature", "motor")
_FRICTION_KEYS = ("viscous", "coulomb")
_MOTOR_KEYS = ("inertia", "gear_ratio")
_MAX_LINKS = 64


@dataclass(frozen=True)
class Link:
    """One DH row with its joint and the inertial parameters of the link it moves.

    Values are sympy expressions over the spec's parameter symbols.  ``com`` is the centre of mass
    in link frame i; ``inertia`` is (xx, yy, zz, xy, xz, yz) about the centre of mass, frame-i axes.
    ``viscous`` Fv, ``coulomb`` Fc and ``coulomb_offset`` Fco are the joint's friction coefficients
    (force Fv q̇ + Fc sign(q̇) + Fco sign(q̇)²: ``coulomb: [Fc+, Fc-]`` gives Fc = (Fc+ - Fc-)/2 and
    Fco = (Fc+ + Fc-)/2, the scalar ``coulomb: Fc`` and a symmetric pair Fco = 0), ``armature`` its
    reflected rotor inertia (given, or G² Jm of a ``motor``).
    """

    name: str
    joint: str
    a: sympy.Expr
    alpha: sympy.Expr
    d: sympy.Expr
    theta: sympy.Expr
    mass: sympy.Expr
    com: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    inertia: tuple[sympy.Expr, ...]
    viscous: sympy.Expr = sympy.S.Zero
    coulomb: sympy.Expr = sympy.S.Zero
    armature: sympy.Expr = sympy.S.Zero
    parent: int | None = None  # the row this link hangs from (-1: the base; None: the row above)
    gamma: sympy.Expr = sympy.S.Zero  # modified DH of a tree (Khalil-Kleinfinger): Rz(γ) Tz(b) before Rx(α) Tx(a)
    b: sympy.Expr = sympy.S.Zero
    placement: tuple[tuple[sympy.Expr, ...], tuple[sympy.Expr, ...]] | None = None  # standard DH of a tree: (xyz, rpy)
    coulomb_offset: sympy.Expr = sympy.S.Zero


@dataclass(frozen=True)
class RobotSpec:
    """A validated robot description.

    ``parameters`` maps each parameter symbol to its exact value; ``uses`` names, per parameter
    defined from others, the ones its definition reads; ``runtime`` names the parameters that the
    generated code takes as inputs; ``text_hash`` is the SHA-256 of the spec's text, named in
    generated preambles and used in cache keys.  ``tool`` (in DH frame n) and ``base`` (the base
    frame in the world) are placements as (xyz, roll-pitch-yaw); ``frames`` the named frames of
    kinematics, each (name, link index, placement in that link's DH frame), empty for the default
    (the tool of a chain, the leaves of a tree); ``gravity`` is in the world frame; ``floating``:
    a floating base's body (mass, com, inertia entries as a link's), None for a fixed base.
    """

    name: str
    convention: str
    gravity: tuple[sympy.Expr, sympy.Expr, sympy.Expr]
    parameters: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    links: tuple[Link, ...]
    text_hash: str
    warnings: tuple[str, ...] = ()
    tool: tuple[tuple[sympy.Expr, ...], tuple[sympy.Expr, ...]] = ((0, 0, 0), (0, 0, 0))
    runtime: tuple[str, ...] = ()
    uses: tuple[tuple[str, tuple[str, ...]], ...] = ()
    base: tuple[tuple[sympy.Expr, ...], tuple[sympy.Expr, ...]] = ((0, 0, 0), (0, 0, 0))
    frames: tuple[tuple[str, int, tuple[tuple[sympy.Expr, ...], tuple[sympy.Expr, ...]]], ...] = ()
    floating: tuple[sympy.Expr, tuple[sympy.Expr, ...], tuple[sympy.Expr, ...]] | None = None

    @property
    def n(self) -> int:
        return len(self.links)

    def check_runtime(self, names: Iterable[str], path: str) -> tuple[str, ...]:
        """``names`` (``all``: every parameter) checked to be parameters that no other parameter's
        definition reads (it would keep the value it was defined with); ``path`` names the source."""
        declared = [symbol.name for symbol, _ in self.parameters]
        names = declared if list(names) == ["all"] else list(names)
        for index, name in enumerate(names):
            where = f"{path}[{index}]" if path == "runtime" else path
            if name not in declared:
                close = difflib.get_close_matches(str(name), declared, n=1)
                hint = f"did you mean {close[0]!r}?" if close else (
                    f"expected one of {', '.join(declared)}" if declared else "the spec has no parameters")
                raise SpecError(f"{where}: {printable(str(name))!r} is not a parameter; {hint}")
            if name in names[:index]:
                raise SpecError(f"{where}: parameter {name!r} is listed twice")
        for dependent, used in self.uses:
            late = [name for name in used if name in names]
            if late and dependent not in names:
                raise SpecError(f"{path}: parameter {dependent!r} is defined from runtime parameter {late[0]!r}; "
                                f"make {dependent!r} runtime too, or give it a value of its own")
        return tuple(names)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(link.name for link in self.links)

    def numeric(self, keep: tuple[str, ...] = ()) -> RobotSpec:
        """The same robot with every parameter but those named in ``keep`` replaced by its value."""
        values = {symbol: value for symbol, value in self.parameters if symbol.name not in keep}
        kept = tuple((symbol, value) for name in keep for symbol, value in self.parameters if symbol.name == name)

        def sub(expr: sympy.Expr) -> sympy.Expr:
            return sympy.sympify(expr).xreplace(values) if values else expr

        links = tuple(
            Link(
                name=link.name,
                joint=link.joint,
                a=sub(link.a),
                alpha=sub(link.alpha),
                d=sub(link.d),
                theta=sub(link.theta),
                mass=sub(link.mass),
                com=tuple(sub(c) for c in link.com),
                inertia=tuple(sub(c) for c in link.inertia),
                viscous=sub(link.viscous),
                coulomb=sub(link.coulomb),
                armature=sub(link.armature),
                parent=link.parent,
                gamma=sub(link.gamma),
                b=sub(link.b),
                placement=None if link.placement is None else tuple(tuple(sub(v) for v in part) for part in link.placement),
                coulomb_offset=sub(link.coulomb_offset),
            )
            for link in self.links
        )
        return RobotSpec(
            self.name, self.convention, tuple(sub(g) for g in self.gravity), kept, links, self.text_hash, self.warnings,
            tuple(tuple(sub(v) for v in part) for part in self.tool), keep,
            base=tuple(tuple(sub(v) for v in part) for part in self.base),
            frames=tuple((name, link, tuple(tuple(sub(v) for v in part) for part in placement))
                         for name, link, placement in self.frames),
            floating=None if self.floating is None else (sub(self.floating[0]), *(tuple(sub(v) for v in part)
                                                                                  for part in self.floating[1:])),
        )


@dataclass(frozen=True)
class UrdfReference:
    """A YAML spec that points at a URDF (or xacro) file: the path as written (relative to the
    spec), the choices that make a serial chain of it (``lock`` maps joint names to the values they
    are held at; ``frames`` the links of the frames of kinematics, empty for the default) and, for
    a xacro file, the ``xacro_args`` it is expanded with, as (name, text); ``floating_base``: the
    root link flies free."""

    urdf: str
    name: str | None
    base: str | None
    tip: str | tuple[str, ...] | None
    lock: tuple[tuple[str, float], ...]
    gravity: tuple[float, float, float] | None
    strict: bool
    text_hash: str
    xacro_args: tuple[tuple[str, str], ...] = ()
    frames: tuple[str, ...] = ()
    floating_base: bool = False


def load_spec(path: str | Path) -> RobotSpec | UrdfReference:
    """Read and validate the spec file at ``path``."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise SpecError(f"{path}: cannot read spec ({error.strerror or error})") from None
    return parse_spec(data, source=str(path))


def parse_spec(data: bytes | str, source: str = "<spec>") -> RobotSpec | UrdfReference:
    """Validate spec text (bytes must be UTF-8) and return the ``RobotSpec`` (DH rows) or the
    ``UrdfReference`` it describes."""
    if isinstance(data, bytes):
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as error:
            raise SpecError(f"{source}: not UTF-8 text (invalid byte at offset {error.start})") from None
    else:
        text = data
    try:
        document = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise SpecError(f"{source}: YAML syntax error{where}: {error.problem}") from None
    except yaml.YAMLError as error:
        raise SpecError(f"{source}: YAML error: {str(error).splitlines()[0]}") from None
    except RecursionError:
        raise SpecError(f"{source}: YAML nested too deeply") from None
    except (ValueError, TypeError, KeyError, IndexError, AttributeError) as error:
        # PyYAML's constructors of tagged or date-like values raise these on values they cannot take
        raise SpecError(f"{source}: YAML value that cannot be read ({type(error).__name__}: "
                        f"{printable(str(error).splitlines()[0] if str(error) else '')})") from None
    try:
        spec = _Validator(text).robot(document)
    except SpecError as error:
        raise SpecError(f"{source}: {error}") from None
    if isinstance(spec, RobotSpec) and spec.warnings:
        spec = replace(spec, warnings=tuple(f"{source}: {w}" for w in spec.warnings))
    return spec


class _UniqueKeyLoader(yaml.SafeLoader):
    """A SafeLoader that rejects duplicate mapping keys."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        if not isinstance(node, yaml.MappingNode):
            raise yaml.constructor.ConstructorError(None, None, "expected a mapping", node.start_mark)
        seen: set = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                key = []
            if isinstance(key, (list, dict, set)):
                raise yaml.constructor.ConstructorError(
                    None, None, "mapping keys must be plain strings", key_node.start_mark
                )
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)


class _Validator:
    """Walks the YAML document, building typed values and raising ``SpecError`` on the first fault."""

    def __init__(self, text: str):
        self.text_hash = hashlib.sha256(text.encode("utf-8")).hexdigest()
        self.symbols: dict[str, sympy.Symbol] = {}
        self.values: dict[sympy.Symbol, sympy.Expr] = {}
        self.uses: dict[str, tuple[str, ...]] = {}
        self.strict = False
        self.warnings: list[str] = []

    # -- structure -------------------------------------------------------------------------------

    def mapping(self, value: Any, path: str, allowed: tuple[str, ...], required: tuple[str, ...]) -> dict:
        if not isinstance(value, dict):
            raise SpecError(f"{path or 'spec'}: expected a mapping with keys {', '.join(allowed)}, got {kind_of(value)}")
        for key in value:
            if not isinstance(key, str):
                raise SpecError(f"{_join(path, str(key))}: keys must be strings")
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(allowed)}"
                raise SpecError(f"{_join(path, key)}: unknown key{hint}")
        for key in required:
            if key not in value:
                raise SpecError(f"{_join(path, key)}: required key is missing")
        return value

    def identifier(self, value: Any, path: str) -> str:
        return check_name(value, path)

    def choice(self, value: Any, path: str, options: tuple[str, ...]) -> str:
        if value not in options:
            close = difflib.get_close_matches(str(value), options, n=1) if isinstance(value, str) else []
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise SpecError(f"{path}: expected one of {', '.join(options)}, got {shown(value)}{hint}")
        return value

    def vector(self, value: Any, path: str) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
        if not isinstance(value, list) or len(value) != 3:
            raise SpecError(f"{path}: expected a list of 3 values, got {shown(value)}")
        return tuple(self.scalar(item, f"{path}[{index}]") for index, item in enumerate(value))

    # -- values ----------------------------------------------------------------------------------

    def scalar(self, value: Any, path: str) -> sympy.Expr:
        """A number or an expression over the parameters, checked to evaluate to a finite real."""
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise SpecError(f"{path}: expected a number or an expression, got {shown(value)}")
        if isinstance(value, str):
            try:
                expr = parse_expression(value, self.symbols)
            except ExpressionError as error:
                raise SpecError(f"{path}: invalid expression {value!r}: {error}") from None
        elif isinstance(value, int):
            expr = sympy.Integer(value)
        else:
            expr = sympy.Float(value)
        self.evaluate(expr, path)
        return expr

    def evaluate(self, expr: sympy.Expr, path: str) -> float:
        try:
            result = complex(sympy.sympify(expr).xreplace(self.values).evalf(30))
        except (TypeError, ValueError, OverflowError):
            raise SpecError(f"{path}: expected a finite real value") from None
        if abs(result.imag) > 1e-12 * max(1.0, abs(result.real)) or not math.isfinite(result.real):
            raise SpecError(f"{path}: expected a finite real value, got {result:g}")
        return result.real

    # -- sections --------------------------------------------------------------------------------

    def flag(self, value: Any, path: str) -> bool:
        if not isinstance(value, bool):
            raise SpecError(f"{path}: expected true or false, got {shown(value)}")
        return value

    def robot(self, document: Any) -> RobotSpec | UrdfReference:
        if document is None:
            raise SpecError("spec is empty; expected a mapping with name, convention and links")
        if isinstance(document, dict) and "urdf" in document:
            return self.urdf_reference(document)
        top = self.mapping(document, "", _TOP_KEYS, ("name", "convention", "links"))
        self.strict = self.flag(top.get("strict", False), "strict")
        name = self.identifier(top["name"], "name")
        convention = self.choice(top["convention"], "convention", CONVENTIONS)
        self.parameters(top.get("parameters", {}))
        gravity = self.vector(top.get("gravity", [0, 0, -9.81]), "gravity")
        links = top["links"]
        if not isinstance(links, list) or not links:
            raise SpecError(f"links: expected a non-empty list of DH rows, got {shown(links)}")
        if len(links) > _MAX_LINKS:
            raise SpecError(f"links: at most {_MAX_LINKS} links are supported, got {len(links)}")
        parsed = tuple(self.link(row, index) for index, row in enumerate(links))
        names = [link.name for link in parsed]
        parsed = tuple(self.tree_parent(link, row, index, names, convention) for index, (link, row) in enumerate(zip(parsed, links)))
        for index, link_name in enumerate(names):
            if link_name in names[:index]:
                raise SpecError(f"links[{index}].name: joint name {link_name!r} is used twice")
            for derived in (f"{link_name}_dot", f"{link_name}_ddot"):
                if derived in names:
                    raise SpecError(f"links[{names.index(derived)}].name: {derived!r} is the rate of joint {link_name!r}")
            for derived in (link_name, f"{link_name}_dot", f"{link_name}_ddot"):
                if derived in self.symbols:
                    raise SpecError(f"links[{index}].name: {derived!r} (this joint's variable or rate) is also a parameter name")
        if "tool" in top and "frames" in top:
            raise SpecError("tool: give the tool as one of frames; a spec has tool or frames, not both")
        if "tool" in top and any(link.parent is not None for link in parsed):
            raise SpecError("tool: a tree has a frame at each leaf link (its DH frame), or those of frames; "
                            "tool is for a serial chain")
        floating = self.floating_base(top["base"]) if "base" in top else None
        tool, base = (self.placement(top.get(key, {}) if not (key == "base" and floating) else {}, key)
                      for key in ("tool", "base"))
        frames = self.frames(top["frames"], names) if "frames" in top else ()
        spec = RobotSpec(name, convention, gravity, tuple(self.values.items()), parsed, self.text_hash,
                         tuple(self.warnings), tool, (), tuple(self.uses.items()), base, frames, floating)
        runtime = top.get("runtime", [])
        if runtime != "all" and not (isinstance(runtime, list) and all(isinstance(item, str) for item in runtime)):
            raise SpecError(f"runtime: expected a list of parameter names or all, got {shown(runtime)}")
        return replace(spec, runtime=spec.check_runtime(["all"] if runtime == "all" else runtime, "runtime"))

    def urdf_reference(self, document: dict) -> UrdfReference:
        top = self.mapping(document, "", _URDF_KEYS, ("urdf",))
        path = top["urdf"]
        if not isinstance(path, str) or not path.strip():
            raise SpecError(f"urdf: expected the path of a URDF file, relative to this spec, got {shown(path)}")
        if "://" in path or Path(path).is_absolute():
            raise SpecError(f"urdf: expected a relative path (no URL, no absolute path), got {path!r}")
        links = {key: self.link_name(top[key], key) for key in ("base", "tip") if top.get(key) is not None
                 and not (key == "tip" and isinstance(top[key], list))}
        if isinstance(top.get("tip"), list):  # several tips: the branches of the tree that lead to them
            links["tip"] = tuple(self.link_name(item, f"tip[{k}]") for k, item in enumerate(top["tip"]))
        lock = top.get("lock") or {}
        if not isinstance(lock, dict):
            raise SpecError(f"lock: expected a mapping of joint names to values, got {kind_of(lock)}")
        locked = tuple((self.link_name(joint, _join("lock", str(joint))),
                        self.evaluate(self.scalar(value, _join("lock", str(joint))), _join("lock", str(joint))))
                       for joint, value in lock.items())
        gravity = top.get("gravity")
        if gravity is not None:
            gravity = tuple(self.evaluate(g, f"gravity[{k}]") for k, g in enumerate(self.vector(gravity, "gravity")))
        name = self.identifier(top["name"], "name") if top.get("name") is not None else None
        arguments = xacro_arguments(top.get("xacro_args"), "xacro_args")
        if arguments and not path.lower().endswith(".xacro"):
            raise SpecError(f"xacro_args: apply to a .xacro file; urdf: names {path!r}")
        frames = top.get("frames", [])
        if not isinstance(frames, list) or ("frames" in top and not frames):
            raise SpecError(f"frames: expected a non-empty list of URDF link names, got {shown(frames)}")
        frames = tuple(self.link_name(item, f"frames[{k}]") for k, item in enumerate(frames))
        return UrdfReference(path, name, links.get("base"), links.get("tip"), locked, gravity,
                             self.flag(top.get("strict", False), "strict"), self.text_hash, arguments, frames,
                             self.flag(top.get("floating_base", False), "floating_base"))

    def placement(self, value: Any, path: str) -> tuple[tuple[sympy.Expr, ...], tuple[sympy.Expr, ...]]:
        """A frame given as ``{xyz: [x, y, z], rpy: [roll, pitch, yaw]}`` (each defaults to zeros)."""
        table = self.mapping(value, path, _PLACEMENT_KEYS, ())
        return tuple(self.vector(table.get(key, [0, 0, 0]), f"{path}.{key}") for key in _PLACEMENT_KEYS)

    def floating_base(self, value: Any) -> tuple | None:
        """``base: floating`` (a massless base body) or ``base: {floating: true, mass, com, inertia}``:
        the floating base's body; None for a placement (``{xyz, rpy}``) of a fixed base."""
        if value == "floating":
            return sympy.S.Zero, (sympy.S.Zero,) * 3, (sympy.S.Zero,) * 6
        if not isinstance(value, dict) or not set(value) & set(_FLOATING_KEYS):
            return None
        table = self.mapping(value, "base", _FLOATING_KEYS, ("floating",))
        if table["floating"] is not True:
            raise SpecError(f"base.floating: expected true (a fixed base is placed with xyz and rpy), "
                            f"got {shown(table['floating'])}")
        mass = self.scalar(table.get("mass", 0), "base.mass")
        check_mass(self.evaluate(mass, "base.mass"), "base.mass")
        com = self.vector(table.get("com", [0, 0, 0]), "base.com")
        inertia = self.inertia(table["inertia"], "base.inertia") if "inertia" in table else (sympy.S.Zero,) * 6
        return mass, com, inertia

    def frames(self, value: Any, names: list[str]) -> tuple:
        """``frames``: a non-empty list of ``{name, link, xyz, rpy}``, each a frame named ``name`` (an
        identifier, used once) placed in the DH frame of the row ``link``."""
        if not isinstance(value, list) or not value:
            raise SpecError(f"frames: expected a non-empty list of {{name, link, xyz, rpy}}, got {shown(value)}")
        frames: list[tuple] = []
        for index, item in enumerate(value):
            path = f"frames[{index}]"
            table = self.mapping(item, path, _FRAME_KEYS, ("name", "link"))
            name = self.identifier(table["name"], f"{path}.name")
            if name in [frame[0] for frame in frames]:
                raise SpecError(f"{path}.name: frame name {name!r} is used twice")
            link = table["link"]
            if not isinstance(link, str) or link not in names:
                close = difflib.get_close_matches(str(link), names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise SpecError(f"{path}.link: expected the name of a link (a row of links), got {shown(link)}{hint}")
            placement = tuple(self.vector(table.get(key, [0, 0, 0]), f"{path}.{key}") for key in _PLACEMENT_KEYS)
            frames.append((name, names.index(link), placement))
        return tuple(frames)

    def link_name(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value:
            raise SpecError(f"{path}: expected a URDF link or joint name, got {shown(value)}")
        return value

    def parameters(self, value: Any) -> None:
        if value is None:
            return
        if not isinstance(value, dict):
            raise SpecError(f"parameters: expected a mapping of names to values, got {kind_of(value)}")
        for key, item in value.items():
            path = _join("parameters", str(key))
            name = self.identifier(key, path)
            expr = self.scalar(item, path)
            symbol = sympy.Symbol(name, real=True)
            used = tuple(sorted(s.name for s in sympy.sympify(expr).free_symbols))
            if used:
                self.uses[name] = used
            self.values[symbol] = sympy.sympify(expr).xreplace(self.values)
            self.symbols[name] = symbol

    def link(self, row: Any, index: int) -> Link:
        path = f"links[{index}]"
        row = self.mapping(row, path, _LINK_KEYS, ("joint", "mass", "inertia"))
        name = self.identifier(row.get("name", f"q{index + 1}"), f"{path}.name")
        joint = self.choice(row["joint"], f"{path}.joint", JOINT_TYPES)
        geometry = {key: self.scalar(row.get(key, 0), f"{path}.{key}") for key in ("a", "alpha", "d", "theta")}
        mass = self.scalar(row["mass"], f"{path}.mass")
        check_mass(self.evaluate(mass, f"{path}.mass"), f"{path}.mass")
        com = self.vector(row.get("com", [0, 0, 0]), f"{path}.com")
        inertia = self.inertia(row["inertia"], f"{path}.inertia")
        friction = self.mapping(row.get("friction", {}), f"{path}.friction", _FRICTION_KEYS, ())
        viscous = self.coefficient(friction.get("viscous", 0), f"{path}.friction.viscous")
        coulomb, offset = self.coulomb(friction.get("coulomb", 0), f"{path}.friction.coulomb")
        return Link(name, joint, mass=mass, com=com, inertia=inertia, viscous=viscous, coulomb=coulomb,
                    armature=self.armature(row, path), coulomb_offset=offset, **geometry)

    def tree_parent(self, link: Link, row: dict, index: int, names: list[str], convention: str) -> Link:
        """``link`` with the row it hangs from (``parent``: a link named above, or ``base``; default
        the row above) and its tree placement: ``gamma``, ``b`` under modified DH (Khalil and
        Kleinfinger), ``placement: {xyz, rpy}`` under standard DH."""
        path = f"links[{index}]"
        parent = None
        if "parent" in row:
            value = row["parent"]
            if value == "base":
                parent = -1
            elif isinstance(value, str) and value in names[:index]:
                parent = names.index(value)
            else:
                close = difflib.get_close_matches(str(value), names[:index], n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise SpecError(f"{path}.parent: expected base or the name of a link above this one, got {shown(value)}{hint}")
        wrong = ("placement",) if convention == "modified" else ("gamma", "b")
        for key in wrong:
            if key in row:
                other = "gamma and b" if convention == "modified" else "placement"
                raise SpecError(f"{path}.{key}: not a {convention} DH key; a {convention} DH tree places a row with {other}")
        gamma, b = (self.scalar(row.get(key, 0), f"{path}.{key}") for key in ("gamma", "b"))
        placement = None
        if "placement" in row:
            placement = self.placement(row["placement"], f"{path}.placement")
        if parent == index - 1 and gamma == 0 and b == 0 and placement is None:
            parent = None  # the row above, as a chain has it
        return replace(link, parent=parent, gamma=gamma, b=b, placement=placement)

    def coefficient(self, value: Any, path: str, sign: int = 1) -> sympy.Expr:
        """A value that must be >= 0 (friction, armature, rotor inertia), or <= 0 for ``sign`` -1."""

        expr = self.scalar(value, path)
        number = self.evaluate(expr, path)
        if sign * number < 0:
            raise SpecError(f"{path}: expected a value {'>=' if sign > 0 else '<='} 0, got {number:g}")
        return expr

    def coulomb(self, value: Any, path: str) -> tuple[sympy.Expr, sympy.Expr]:
        """(Fc, Fco) of Coulomb friction given as Fc >= 0 or as [Fc+, Fc-], the forces for q̇ > 0
        (>= 0) and for q̇ < 0 (<= 0): Fc = (Fc+ - Fc-)/2, Fco = (Fc+ + Fc-)/2, and Fco = 0 exactly
        when Fc- = -Fc+."""
        if not isinstance(value, list):
            return self.coefficient(value, path), sympy.S.Zero
        if len(value) != 2:
            raise SpecError(f"{path}: expected Fc or a list [Fc+, Fc-] of the forces for qd > 0 and qd < 0, "
                            f"got a list of {len(value)}")
        plus, minus = (self.coefficient(item, f"{path}[{k}]", sign) for k, (item, sign) in enumerate(zip(value, (1, -1))))
        if sympy.expand(plus + minus).is_zero:
            return plus, sympy.S.Zero
        return (plus - minus) / 2, (plus + minus) / 2

    def armature(self, row: dict, path: str) -> sympy.Expr:
        """The reflected rotor inertia: ``armature``, or G² Jm of ``motor: {inertia: Jm, gear_ratio: G}``."""
        if "armature" in row and "motor" in row:
            raise SpecError(f"{path}.motor: give either armature or motor, not both (armature = gear_ratio**2 * inertia)")
        if "motor" in row:
            motor = self.mapping(row["motor"], f"{path}.motor", _MOTOR_KEYS, _MOTOR_KEYS)
            rotor = self.coefficient(motor["inertia"], f"{path}.motor.inertia")
            ratio = self.scalar(motor["gear_ratio"], f"{path}.motor.gear_ratio")  # its sign is the drive's direction
            return ratio**2 * rotor
        return self.coefficient(row.get("armature", 0), f"{path}.armature")

    def inertia(self, value: Any, path: str) -> tuple[sympy.Expr, ...]:
        table = self.mapping(value, path, INERTIA_KEYS, ("xx", "yy", "zz"))
        entries = tuple(self.scalar(table.get(key, 0), f"{path}.{key}") for key in INERTIA_KEYS)
        warning = check_inertia(tuple(self.evaluate(e, path) for e in entries), path, self.strict)
        if warning:
            self.warnings.append(warning)
        return entries


def _join(path: str, key: str) -> str:
    key = printable(key)
    return f"{path}.{key}" if path else key
