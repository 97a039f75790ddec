"""Front ends → the model: a robot description file (a YAML DH spec, a YAML spec that points at a
URDF, xacro or MJCF file, a URDF, xacro or MJCF file) read into a ``Robot``, the ``Chain`` model
with what the reading found."""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import SpecError
from ..model import Chain
from .checks import check_name, xacro_arguments
from .dh import chain_from_dh
from .mjcf import parse_mjcf, root_tag
from .spec import RobotSpec, UrdfReference, parse_spec
from .urdf import parse_urdf
from .xacro import expand, is_xacro


@dataclass(frozen=True)
class Robot:
    """A robot as read: the ``chain`` (exact, over the spec's parameters for a DH spec), the DH
    ``spec`` where it came from one, ``notes`` on what the front end did (locked joints, merged
    bodies) and ``warnings`` about physically odd data, one line each."""

    chain: Chain
    spec: RobotSpec | None = None
    notes: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.chain.name

    @property
    def n(self) -> int:
        """The number of joint coordinates: of joints, but the mimic joints (a floating base's six
        more are ``chain.coordinates.n``)."""
        return len(self.chain.coordinates.names)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The names of the coordinates: the joints', but the mimic joints'."""
        return self.chain.coordinates.names

    @property
    def key(self) -> str:
        """The content hash of what was read and every choice that shapes the model."""
        return self.chain.source_hash

    def numeric(self, runtime: tuple[str, ...] = ()) -> Chain:
        """The chain with every parameter replaced by its value, but the ``runtime`` ones (checked
        by ``runtime_parameters``), which stay symbols (``Chain.parameters`` holds them, in order)."""
        if self.spec is not None:
            return replace(chain_from_dh(self.spec.numeric(runtime)), name=self.chain.name,
                           source_hash=self.chain.source_hash)
        return self.chain.numeric()

    def runtime_parameters(self, extra: tuple[str, ...] = ()) -> tuple[str, ...]:
        """The spec's runtime parameters followed by those of ``extra`` (``--runtime``; ``all``
        for every parameter) that it does not list already, checked."""
        if not extra:
            return self.spec.runtime if self.spec else ()
        if self.spec is None:
            raise SpecError(f"--runtime: {self.name} is read from a URDF, which has no named parameters; "
                            "write a YAML spec with parameters to make values runtime")
        if list(extra) == ["all"]:
            return self.spec.check_runtime(["all"], "--runtime")
        return self.spec.check_runtime([*self.spec.runtime, *(e for e in extra if e not in self.spec.runtime)],
                                       "--runtime")


def from_spec(spec: RobotSpec, name: str | None = None, strict: bool = False) -> Robot:
    """The robot of a DH ``spec``; ``name`` renames it; ``strict`` refuses what only warned."""
    if strict and spec.warnings:
        raise SpecError(spec.warnings[0].replace("; built as given", "; refused under --strict"))
    chain = chain_from_dh(spec)
    if name and name != spec.name:
        chain = replace(chain, name=name, source_hash=_hash(spec.text_hash, name))
    return Robot(chain, spec, (), spec.warnings)


def as_robot(robot: Robot | RobotSpec | str | Path, **choices) -> Robot:
    """``robot`` as a ``Robot``: a ``RobotSpec`` is turned into one, a description file is read
    with the front-end ``choices`` of ``load_robot`` (base, tip, lock, name, strict, xacro_args,
    package_paths, frames, floating_base)."""
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, RobotSpec):
        return from_spec(robot)
    return load_robot(robot, **choices)


def load_robot(path: str | Path, *, base: str | None = None, tip: str | Sequence[str] | None = None,
               lock: dict[str, float] | None = None, name: str | None = None, strict: bool = False,
               xacro_args: Mapping[str, str | float] | None = None,
               package_paths: Sequence[str | Path] | str | Path = (), frames: Sequence[str] | None = None,
               floating_base: bool = False) -> Robot:
    """Read the description at ``path``: a xacro file (``.xacro``), XML (``.urdf``/``.xml``, or text
    that starts with ``<``: MJCF if its root element is ``<mujoco>``, else URDF) or a YAML spec.
    ``base``, ``tip`` (a link, or several: the branches of a tree that lead to them) and ``lock``
    choose the chain of an XML robot and override a YAML spec's choices; ``name`` names the module;
    ``strict`` refuses physically impossible inertias; ``xacro_args`` (``$(arg name)`` values, over a
    spec's) and ``package_paths`` (folders, or one folder, searched for ``$(find pkg)``) expand a
    xacro file; ``frames`` names the URDF links that are the frames of kinematics (default: the tip,
    or a tree's leaves); ``floating_base`` sets a URDF's root link free (``Chain.floating``)."""
    path = Path(path)
    if name is not None:
        check_name(name, "--name")
    xacro = (xacro_arguments(xacro_args, "xacro_args"), package_paths or ())
    data = _read(path)
    frames = tuple(frames) if frames else None
    if is_xacro(path):
        return _from_xacro(path, data, dict(xacro[0]), xacro[1], base, tip, lock or {}, name, None, strict, frames,
                           floating_base)
    if path.suffix.lower() in (".urdf", ".xml") or data.lstrip()[:1] == b"<":
        _no_xacro(path, xacro, "this is a URDF or MJCF file")
        return _from_xml(data, path, base, tip, lock or {}, name, None, strict, frames, floating_base)
    spec = parse_spec(data, source=str(path))
    if isinstance(spec, RobotSpec):
        if frames:
            raise SpecError(f"{path}: frames (links) apply to URDF and xacro files; a spec of DH rows names its "
                            "frames with frames:")
        chosen = [option for option, value in (("base", base), ("tip", tip), ("lock", lock),
                                               ("floating_base", floating_base)) if value]
        if chosen:
            raise SpecError(f"{path}: {', '.join(chosen)} apply to URDF and MJCF robots; this spec has DH rows")
        _no_xacro(path, xacro, "this spec has DH rows")
        return from_spec(spec, name, strict)
    return _from_reference(spec, path, base, tip, lock, name, strict, xacro, frames, floating_base)


def _from_reference(reference: UrdfReference, path: Path, base, tip, lock, name, strict, xacro, frames,
                    floating_base) -> Robot:
    target = path.parent / reference.urdf
    if target.suffix.lower() not in (".urdf", ".xml", ".xacro"):
        raise SpecError(f"{path}: urdf: expected a .urdf, .xml or .xacro file, got {reference.urdf!r}")
    data = _read(target)
    locked = dict(reference.lock) | dict(lock or {})
    choices = (base or reference.base, tip or reference.tip, locked, name or reference.name, reference.gravity,
               strict or reference.strict, frames or reference.frames or None, floating_base or reference.floating_base)
    if is_xacro(target):
        return _from_xacro(target, data, dict(reference.xacro_args) | dict(xacro[0]), xacro[1], *choices)
    _no_xacro(path, xacro, f"urdf: names an XML file, {reference.urdf!r}")
    return _from_xml(data, target, *choices)


def _from_xacro(path: Path, data: bytes, arguments: dict[str, str], package_paths, *choices) -> Robot:
    """The robot of the xacro file ``path`` (text ``data``) expanded; errors of the URDF it expands
    to name ``path`` and the line of the expansion."""
    expansion = expand(path, data, arguments, package_paths)
    robot = _from_urdf(expansion.urdf, f"{path} (expanded)", *choices)
    return replace(robot, chain=replace(robot.chain, source="URDF from xacro"), notes=expansion.notes + robot.notes)


def _no_xacro(path: Path, xacro: tuple, what: str) -> None:
    """Refuse xacro arguments or package paths for a description that is not a xacro file."""
    given = [option for option, value in zip(("xacro_args", "package_paths"), xacro) if value]
    if given:
        raise SpecError(f"{path}: {', '.join(given)} apply to .xacro files; {what}")


def _from_urdf(data: bytes, source: str, base, tip, lock, name, gravity, strict, frames, floating_base) -> Robot:
    read = parse_urdf(data, source, base=base, tip=tip, lock=lock, name=name, gravity=gravity, strict=strict,
                      frames=frames, floating_base=floating_base)
    return Robot(read.chain, None, read.notes, read.warnings)


def _from_xml(data: bytes, path: Path, base, tip, lock, name, gravity, strict, frames, floating_base) -> Robot:
    """The robot of the URDF or MJCF (root ``<mujoco>``) text ``data`` read from ``path``."""
    if root_tag(data) != "mujoco":
        return _from_urdf(data, str(path), base, tip, lock, name, gravity, strict, frames, floating_base)
    if frames:
        raise SpecError(f"{path}: frames apply to URDF and xacro files; an MJCF robot's frames are its tip bodies")
    if floating_base:
        raise SpecError(f"{path}: a floating base applies to URDF and xacro files; MJCF free joints are not read yet")
    read = parse_mjcf(data, str(path), path=path, base=base, tip=tip, lock=lock, name=name, gravity=gravity, strict=strict)
    return Robot(read.chain, None, read.notes, read.warnings)


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as error:
        raise SpecError(f"{path}: cannot read ({error.strerror or error})") from None


def _hash(*parts: str) -> str:
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()
