"""Front end, xacro: a ``.xacro`` description expanded by the ``xacro`` package from PyPI (the
optional extra: ``pip install 'rrpgen[xacro]'``) into URDF text, which ``urdf.parse_urdf`` reads.

**A .xacro file is trusted input.**  xacro evaluates the Python expressions of ``${...}`` and
``$(eval ...)``, reads ``$(env ...)`` and reads every file the description includes
(``<xacro:include>``, ``xacro.load_yaml``), as it does in ROS: expand only descriptions you would
run as code.  The URDF reader's guarantees (no DTD, no file that the input names is opened) hold
for URDF, not for xacro.  Meshes are still never read: the URDF reader ignores ``<mesh>``.

**Packages without ROS.**  ``$(find pkg)`` and a ``package://pkg/...`` include give the folder of
package ``pkg`` found on the package path: the ``package_paths`` given (``--package-path``), then
the entries of ``ROS_PACKAGE_PATH``, then the ``share`` folder of each ``AMENT_PREFIX_PATH`` entry
(where a sourced ROS 2 keeps its packages), each searched in turn as ROS searches
``ROS_PACKAGE_PATH``.  A folder DIR that holds a ``package.xml`` is one package, named by that
file's ``<name>``.  Any other DIR holds packages: ``pkg`` is the folder DIR/pkg if there is one,
else the first package below DIR whose ``package.xml`` names ``pkg`` (a walk in name order that
enters no package, no hidden folder and no folder with a CATKIN_IGNORE, COLCON_IGNORE or
AMENT_IGNORE file).  The PyPI xacro's own ``$(find)`` needs ROS 2's ``ament_index_python``, and
xacro has no hook for another resolver: for the length of an expansion, rrpgen puts its own in the
place of xacro's ``substitution_args._eval_find`` (what ``$(find)`` calls) and wraps
``xacro.abs_filename_spec`` (what resolves an include's file name), then restores both.  xacro
keeps its state in module globals, so expansions run one at a time, under a lock.

Whatever xacro refuses (bad XML, an unknown macro, an undefined argument, a missing include, an
unknown package, an expression that raises) is one ``SpecError`` line ``<file>: xacro: <message>``;
what xacro prints is captured, and its warnings become notes of the build.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import threading
import xml.etree.ElementTree as ElementTree
import xml.parsers.expat
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import SpecError, UsageError

PACKAGE_FILE = "package.xml"
IGNORE_FILES = frozenset({"CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE"})
INSTALL = "pip install 'rrpgen[xacro]'"
_PACKAGE_URL = "package://"
_lock = threading.Lock()


@dataclass(frozen=True)
class Expansion:
    """A xacro file expanded: the URDF text, and xacro's warnings as notes (one line each)."""

    urdf: bytes
    notes: tuple[str, ...]


def is_xacro(path: str | Path) -> bool:
    """Whether ``path`` names a xacro file (``.xacro``, ``.urdf.xacro`` included)."""
    return Path(path).suffix.lower() == ".xacro"


def urdf_name(name: str) -> str:
    """The file name of the URDF that xacro file ``name`` expands to: ``arm.urdf.xacro`` and
    ``arm.xacro`` give ``arm.urdf``."""
    stem = name[: -len(".xacro")]
    return stem if stem.lower().endswith(".urdf") else f"{stem}.urdf"


class PackageNotFound(Exception):
    """``$(find pkg)`` or ``package://pkg/`` of a package that no package folder holds."""


class PackageFinder:
    """The package folders of the package path ``folders`` (searched in order), by name."""

    def __init__(self, folders: Sequence[Path]):
        self.folders = tuple(folders)
        self.indexes: dict[Path, dict[str, Path]] = {}

    def find(self, package: str) -> str:
        """The folder of ``package``; ``PackageNotFound`` naming the folders searched."""
        if not package or package in (".", "..") or "/" in package or os.sep in package:
            raise PackageNotFound(f"{package!r} is not a package name")
        for folder in self.folders:
            found = self._lookup(folder, package)
            if found is not None:
                return str(found)
        searched = ", ".join(str(folder) for folder in self.folders)
        where = f"searched {searched}" if searched else "no package path: give --package-path DIR or set ROS_PACKAGE_PATH"
        raise PackageNotFound(f"package {package!r} not found ({where})")

    def url(self, spec: str) -> str:
        """A ``package://pkg/rest`` file name as the path it names; any other name as it is."""
        if not spec.startswith(_PACKAGE_URL):
            return spec
        package, _, rest = spec[len(_PACKAGE_URL):].partition("/")
        return os.path.join(self.find(package), rest)

    def _lookup(self, folder: Path, package: str) -> Path | None:
        if (folder / PACKAGE_FILE).is_file():
            return folder if _package_name(folder) == package else None
        if (folder / package).is_dir():
            return folder / package
        if folder not in self.indexes:
            self.indexes[folder] = {}
            for found in _packages_below(folder):
                self.indexes[folder].setdefault(_package_name(found), found)
        return self.indexes[folder].get(package)


def package_path(package_paths: Sequence[str | Path] | str | Path, source: Path) -> tuple[Path, ...]:
    """The folders searched for packages: ``package_paths`` (one folder, or several; each must be
    a folder, ``UsageError`` naming ``source`` otherwise), then ``ROS_PACKAGE_PATH``'s and
    ``AMENT_PREFIX_PATH``'s."""
    given = (Path(package_paths),) if isinstance(package_paths, (str, Path)) else tuple(map(Path, package_paths))
    for folder in given:
        if not folder.is_dir():
            raise UsageError(f"{source}: --package-path {str(folder)!r}: no such folder")
    ros = [Path(entry) for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if entry]
    ament = [Path(entry) / "share" for entry in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if entry]
    return given + tuple(folder for folder in (*ros, *ament) if folder.is_dir())


def expand(path: Path, data: bytes, arguments: Mapping[str, str],
           package_paths: Sequence[str | Path] | str | Path = ()) -> Expansion:
    """The URDF that the xacro text ``data`` of the file ``path`` expands to, with the xacro
    ``arguments`` (``$(arg name)``) and packages found on ``package_path(package_paths)``."""
    try:
        import xacro
        import xacro.substitution_args  # imported by xacro at its first $(...)
    except ImportError:
        raise UsageError(f"{path}: reading a .xacro file needs the xacro package: {INSTALL}") from None
    finder = PackageFinder(package_path(package_paths, path))
    printed = io.StringIO()
    with _lock, contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed), _resolving(xacro, finder):
        try:
            xacro.init_stacks(str(path))
            document = xacro.parse(io.BytesIO(data))
            xacro.process_doc(document, mappings=dict(arguments), verbosity=1)
            text = document.toprettyxml(indent="  ")
        except Exception as error:  # noqa: BLE001 - xacro runs the file's Python: any exception can come out
            raise SpecError(f"{path}: xacro: {_message(error, xacro)}{_context(path, xacro)}") from None
    notes = tuple(f"xacro: {line.removeprefix('warning: ').strip()}"
                  for line in printed.getvalue().splitlines() if line.startswith("warning: "))
    return Expansion(text.encode("utf-8"), notes)


@contextlib.contextmanager
def _resolving(xacro, finder: PackageFinder) -> Iterator[None]:
    """xacro with ``finder`` in the place of its ``$(find)`` and ``package://`` includes resolved,
    restored on leaving."""
    substitution = xacro.substitution_args
    saved = substitution._eval_find, xacro.abs_filename_spec
    substitution._eval_find = finder.find
    xacro.abs_filename_spec = lambda spec: saved[1](finder.url(spec))
    try:
        yield
    finally:
        substitution._eval_find, xacro.abs_filename_spec = saved


def _message(error: Exception, xacro) -> str:
    """xacro's message for ``error``, on one line, with its cause's text once (xacro may repeat it)
    and ours for an unknown package."""
    cause: BaseException | None = error
    while cause is not None and not isinstance(cause, PackageNotFound):
        cause = getattr(cause, "exc", None)
    if cause is not None:
        text = str(cause)
    elif isinstance(error, xml.parsers.expat.ExpatError):
        text = f"XML parsing error: {error}"
    elif isinstance(error, xacro.XacroException):
        own = str(error.args[0] or "")
        repeated = error.exc is not None and (isinstance(error.exc, OSError) or own.endswith(str(error.exc)))
        text = f"{own} {error.suffix or ''}" if own and repeated else str(error)
        text = re.sub(r"<class '(?:\w+\.)*(\w+)'>", r"\1", text)  # "<class 'SyntaxError'>: ..." as "SyntaxError: ..."
    elif isinstance(error, RuntimeError) and str(error).strip():
        text = str(error)  # xacro's own (a missing attribute), or Python's (recursion too deep)
    else:
        text = f"{type(error).__name__}: {error}" if str(error) else type(error).__name__
    return "; ".join(line.strip() for line in text.splitlines() if line.strip())


def _context(path: Path, xacro) -> str:
    """Where xacro was when it stopped, if not at the top of ``path``: the macro, the included file."""
    where = [f"in macro {xacro.macrostack[-1].body.getAttribute('name')!r}"] if xacro.macrostack else []
    if xacro.filestack[-1] != str(path):
        where.append(f"in {xacro.filestack[-1]}")
    return f" ({', '.join(where)})" if where else ""


def _packages_below(folder: Path) -> Iterator[Path]:
    """The package folders below ``folder``, in name order, as ROS crawls a package path entry."""
    seen: set[str] = set()
    for root, folders, files in os.walk(folder, followlinks=True):
        real = os.path.realpath(root)
        if real in seen or IGNORE_FILES.intersection(files):
            folders.clear()
            continue
        seen.add(real)
        if PACKAGE_FILE in files:
            folders.clear()
            yield Path(root)
            continue
        folders[:] = sorted(name for name in folders if not name.startswith("."))


def _package_name(folder: Path) -> str:
    """The ``<name>`` of ``folder``'s package.xml (a trusted file of the package path), else the
    folder's own name."""
    try:
        name = ElementTree.parse(folder / PACKAGE_FILE).getroot().findtext("name")
    except (OSError, ElementTree.ParseError):
        name = None
    return name.strip() if name and name.strip() else folder.name
