"""Built robots that travel: a module that ``rrpgen.build`` made, and each of its functions,
pickle as what the build read (the description file's bytes, and those of a URDF that a YAML spec
points at) and the build's options, and unpickle by building the same robot: from the cache of the
process that unpickles (a Dask worker, a ``multiprocessing`` child), or compiled there once.

A xacro file travels as the URDF it expanded to (``arm.urdf.xacro`` as ``arm.urdf``; a YAML spec
that points at it as the same spec pointing at that URDF), without its arguments and package
paths: the process that unpickles needs neither xacro nor the packages, and the URDF gives the same
robot, with the same cache key, as the expansion did.

The public functions of a generated module are C functions bound to a ``Build`` handle; pickle
writes such a function as ``getattr(handle, name)``, and the handle as ``load(files, options,
builder)``, which gives the built module; ``builder`` is the function that built it
(``rrpgen.build``), pickled by its name.  Nothing is pickled by reference to the module's own name, which
exists only in the process that imported it.
"""

from __future__ import annotations

import shutil
import tempfile
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from types import ModuleType

import yaml

from .errors import SpecError
from .frontends.checks import xacro_arguments
from .frontends.spec import UrdfReference, parse_spec
from .frontends.xacro import expand, is_xacro, urdf_name

Builder = Callable[..., ModuleType]
"""``rrpgen.build``: a description file and keyword options → the built module."""


@dataclass(frozen=True)
class Build:
    """What a build read, as (path relative to a common folder, bytes) with the description first,
    the keyword arguments it was made with and the ``builder`` that made it."""

    files: tuple[tuple[str, bytes], ...]
    options: tuple[tuple[str, object], ...]
    builder: Builder

    def __reduce__(self):
        return load, (self.files, self.options, self.builder)


def describe(path: Path, options: dict, builder: Builder) -> Build:
    """The ``Build`` of the description at ``path`` (already read once by ``builder``: it exists),
    a xacro file replaced by the URDF it expands to with the ``xacro_args`` and ``package_paths``
    of ``options``."""
    options = dict(options)
    arguments = dict(xacro_arguments(options.pop("xacro_args", None), "xacro_args"))
    package_paths = options.pop("package_paths", None) or ()
    data = path.read_bytes()
    files = [(path.name, data)]
    if is_xacro(path):
        files = [(urdf_name(path.name), expand(path, data, arguments, package_paths).urdf)]
    elif path.suffix.lower() not in (".urdf", ".xml") and data.lstrip()[:1] != b"<":
        spec = parse_spec(data, source=str(path))
        if isinstance(spec, UrdfReference):
            reference, target = PurePosixPath(spec.urdf), path.parent / spec.urdf
            urdf = target.read_bytes()
            if is_xacro(target):
                urdf = expand(target, urdf, dict(spec.xacro_args) | arguments, package_paths).urdf
                reference = reference.with_name(urdf_name(reference.name))
                data = _pointing_at(data, str(reference))
            ups = sum(1 for part in reference.parts if part == "..")
            base = PurePosixPath(*(["d"] * ups)) if ups else PurePosixPath()
            files = [(str(base / path.name), data), (_normal(base / reference), urdf)]
    choices = tuple(sorted((key, _frozen(value)) for key, value in options.items()))
    return Build(tuple(files), choices, builder)


def _pointing_at(spec: bytes, urdf: str) -> bytes:
    """The YAML ``spec`` with ``urdf:`` set to ``urdf`` and no ``xacro_args`` (its other keys as
    they were: they give the same choices)."""
    document = yaml.safe_load(spec)
    document["urdf"] = urdf
    document.pop("xacro_args", None)
    return yaml.safe_dump(document, sort_keys=False).encode("utf-8")


_built: dict[tuple, ModuleType] = {}
_lock = threading.Lock()


def load(files: tuple[tuple[str, bytes], ...], options: tuple[tuple[str, object], ...], builder: Builder) -> ModuleType:
    """The module of the robot that ``files`` describe, built by ``builder`` with ``options`` (once per process)."""
    key = (files, options, builder)
    with _lock:
        if key in _built:
            return _built[key]
        folder = Path(tempfile.mkdtemp(prefix="rrpgen-remote-"))
        try:
            for name, data in files:
                target = folder / _normal(PurePosixPath(name))
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
            keywords = {key: dict(value) if key == "lock" and value is not None else value for key, value in options}
            module = builder(folder / files[0][0], **keywords)
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        _built[key] = module
        return module


def _normal(path: PurePosixPath) -> str:
    """``path`` with ``..`` resolved, refused if it leaves the folder it is relative to."""
    parts: list[str] = []
    for part in path.parts:
        if part == "..":
            if not parts:
                raise SpecError(f"{path}: a file of a pickled build lies outside its folder")
            parts.pop()
        elif part not in (".", "") and not part.startswith("/"):
            parts.append(part)
    if not parts:
        raise SpecError(f"{path}: not a file name")
    return str(PurePosixPath(*parts))


def _frozen(value):
    """Options as hashable values: a ``lock`` mapping as sorted pairs, lists as tuples."""
    if isinstance(value, dict):
        return tuple(sorted(value.items()))
    if isinstance(value, list):
        return tuple(value)
    return value
