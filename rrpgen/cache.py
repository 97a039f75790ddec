"""The content-hash cache of built packages.

Each build lives in ``<cache>/<name>-<key>/<name>/`` where the key hashes everything the result
depends on, with a manifest of its files' sizes and digests beside it; it is written in a staging
folder and renamed into place, under a file lock, so two processes building the same robot at once
both end with one complete package.  An entry is served only if its files match the manifest; a
cache folder that cannot be written falls back to a build in a temporary folder.

Below them, ``<cache>/objects/`` keeps compiled translation units by the hash of what they are
compiled from (``cached_object``, ``store_object``): a build that adds kernels compiles only
theirs.  Each object's name carries its own digest, checked on every use, and it is renamed
into place whole, so a damaged or half-written object is never linked.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from .errors import BuildError

MANIFEST = "manifest.json"
"""Beside the package in a cache entry: the size and SHA-256 of each of its files, written last."""


def cache_root() -> Path:
    """``$RRPGEN_CACHE_DIR``, else ``$XDG_CACHE_HOME/rrpgen``, else ``~/.cache/rrpgen``."""
    if os.environ.get("RRPGEN_CACHE_DIR"):
        return Path(os.environ["RRPGEN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "rrpgen"


def cache_key(*parts: str) -> str:
    """SHA-256 over ``parts``, each ended by a NUL byte."""
    digest = hashlib.sha256()
    for part in parts:
        digest.update(part.encode("utf-8") + b"\0")
    return digest.hexdigest()


@dataclass(frozen=True)
class Lookup:
    """What the cache holds for a key: the package if it is complete and intact, else why not
    (``damage`` is None when there is simply no entry)."""

    package: Path | None
    damage: str | None = None


def cached_package(name: str, key: str, required: tuple[str, ...] = ("__init__.py",)) -> Lookup:
    """The package built for ``key`` if the cache holds it whole: every file the manifest lists,
    with its size and digest, and for each of ``required`` a file whose name starts with it."""
    entry = cache_root() / f"{name}-{key[:20]}"
    if not entry.exists():
        return Lookup(None)
    problem = damage(entry, name, required)
    return Lookup(None, f"cache entry {entry} is damaged ({problem}); rebuilt") if problem else Lookup(entry / name)


def damage(entry: Path, name: str, required: tuple[str, ...] = ("__init__.py",)) -> str | None:
    """What is wrong with the cache entry at ``entry``, or None if it is whole."""
    try:
        manifest = json.loads((entry / MANIFEST).read_text(encoding="utf-8"))
        files = manifest["files"]
        for filename, (size, digest) in sorted(files.items()):
            path = entry / name / filename
            if not path.is_file():
                return f"{filename} is missing"
            if path.stat().st_size != size:
                return f"{filename} has {path.stat().st_size} bytes, {size} expected"
            if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
                return f"{filename} does not match its digest"
        missing = [prefix for prefix in required if not any(f.startswith(prefix) for f in files)]
        if missing:
            return f"the manifest lacks {missing[0]}"
    except FileNotFoundError:
        return "no manifest: the build did not finish"
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        return f"unreadable manifest: {type(error).__name__}"
    return None


Writer = Callable[[Path], None]
"""Writes a package into the folder it is given (which does not exist yet)."""


def store(name: str, key: str, write: Writer, replace: bool = False,
          required: tuple[str, ...] = ("__init__.py",)) -> tuple[Path, str | None]:
    """The package ``name`` for ``key``, written by ``write`` into the cache; give its folder and a
    warning line if the cache could not be used (then it is written in a temporary folder instead).

    A complete, intact package already there is reused unless ``replace`` is set.  The entry is
    written in a staging folder, its manifest last, and renamed into place under a lock: a build
    killed at any moment leaves a whole entry or none (a killed build's staging folder is removed
    by the next build of the same key).
    """
    root = cache_root()
    final = root / f"{name}-{key[:20]}"
    try:
        root.mkdir(parents=True, exist_ok=True)
        with locked(root / f".{name}-{key[:20]}.lock"):
            found = None if replace else cached_package(name, key, required).package
            if found:
                return found, None
            _remove_abandoned(root, f".{name}-{key[:20]}-")
            staging = Path(tempfile.mkdtemp(prefix=f".{name}-{key[:20]}-{os.getpid()}-", dir=root))
            try:
                _write_entry(name, write, staging)
                if final.exists():
                    shutil.rmtree(final)
                os.replace(staging, final)
            finally:
                shutil.rmtree(staging, ignore_errors=True)
        return final / name, None
    except OSError as error:
        reason = error.strerror or type(error).__name__
    staging = Path(tempfile.mkdtemp(prefix=f"rrpgen-{name}-"))
    try:
        _write_entry(name, write, staging)
    except OSError as error:
        shutil.rmtree(staging, ignore_errors=True)
        raise BuildError(f"cannot build {name}: the cache {root} cannot be written ({reason}) and "
                         f"neither can {staging.parent} ({error.strerror or type(error).__name__})") from None
    return staging / name, f"the cache {root} cannot be written ({reason}); built without caching in {staging}"


def _write_entry(name: str, write: Writer, entry: Path) -> None:
    """The package ``entry/<name>/`` written, then the manifest of its files."""
    package = entry / name
    write(package)
    files = {path.name: [path.stat().st_size, hashlib.sha256(path.read_bytes()).hexdigest()]
             for path in sorted(package.iterdir()) if path.is_file()}
    temporary = entry / f".{MANIFEST}"
    with open(temporary, "w", encoding="utf-8") as handle:
        json.dump({"files": files}, handle, indent=1, sort_keys=True)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, entry / MANIFEST)


def _remove_abandoned(root: Path, prefix: str) -> None:
    """Remove staging folders and files ``prefix<pid>-*`` whose process is gone (a build that was killed)."""
    for path in root.glob(prefix + "*"):
        pid = path.name[len(prefix):].split("-")[0]
        if pid.isdigit() and not _alive(int(pid)):
            if path.is_dir():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextmanager
def locked(path: Path) -> Iterator[None]:
    """An exclusive ``flock`` on the file at ``path`` (created if missing) for the ``with`` block."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def objects_root() -> Path:
    """Where compiled translation units are kept: ``<cache_root()>/objects``."""
    return cache_root() / "objects"


def cached_object(key: str) -> Path | None:
    """The object file compiled for ``key``, if the cache holds one whose content matches the
    digest in its name (a damaged one is removed)."""
    folder = objects_root() / key[:2]
    for path in folder.glob(f"{key}-*.o") if folder.is_dir() else ():
        try:
            if hashlib.sha256(path.read_bytes()).hexdigest()[:32] == path.stem.rsplit("-", 1)[1]:
                return path
            path.unlink()
        except OSError:
            pass
    return None


def store_object(key: str, compiled: Path) -> Path | None:
    """Keep the object file ``compiled`` for ``key``; give its path in the cache, or None if the
    cache cannot be written (the build then links ``compiled`` itself)."""
    folder = objects_root() / key[:2]
    try:
        content = compiled.read_bytes()
        final = folder / f"{key}-{hashlib.sha256(content).hexdigest()[:32]}.o"
        folder.mkdir(parents=True, exist_ok=True)
        _remove_abandoned(folder, f".{key[:16]}-")
        handle, temporary = tempfile.mkstemp(prefix=f".{key[:16]}-{os.getpid()}-", dir=folder)
        try:
            with os.fdopen(handle, "wb") as out:
                out.write(content)
                out.flush()
                os.fsync(out.fileno())
            os.replace(temporary, final)
        finally:
            if os.path.exists(temporary):
                os.unlink(temporary)
        return final
    except OSError:
        return None
