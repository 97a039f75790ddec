"""Stage 6, build (the extension): ``Sources`` → a compiled, importable package, through a content-hash cache.

cffi in API mode, out of line: the declarations come from the same data as the header.  Each
build lives in ``<cache>/<name>-<key>/<name>/`` where the key hashes everything the result depends
on, with a manifest of its files' sizes and digests beside it; it is written in a temporary folder
and renamed into place, under a file lock, so two processes building the same robot at once both
end with one complete package.  An entry is served only if its files match the manifest; a cache
folder that cannot be written falls back to a build in a temporary folder.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import importlib.util
import json
import os
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from .emit_c import Sources

COMPILE_FLAGS = ("-O2", "-g0", "-std=c99", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter")
"""Flags for the extension: strict on our source; cffi's own wrapper has unused parameters."""


SIMD_FLAGS = ("-DRRPGEN_SIMD", "-fopenmp-simd")
"""Flags that turn on the SIMD batch of the generated C (see ``templates/c/simd.c.jinja``): each
``*_batch`` function evaluates its states several at a time in vector lanes."""


@functools.cache
def machine_flags() -> tuple[tuple[str, ...], str]:
    """The flags for the machine that builds, and what they resolve to (the compiler's expansion of
    them), which goes into the cache key: a cache shared by different machines never serves one's
    build to another.  The flags are ``-march=native`` where the C compiler takes it, and
    ``SIMD_FLAGS`` where it takes ``-fopenmp-simd``.

    ISO C mode keeps floating-point contraction off, so the single-state kernels give the same
    results as a portable build's, bit for bit; the SIMD batch differs from them only through its
    vector sin and cos (within 1 ulp of libm's), a few ulps in the results."""
    compiler = shlex.split(sysconfig.get_config_var("CC") or "cc")
    flags, expansions = [], []
    for candidate in (("-march=native",), SIMD_FLAGS):
        try:
            probe = subprocess.run([*compiler, *candidate, "-###", "-x", "c", "-c", os.devnull, "-o", os.devnull],
                                   capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            continue
        if probe.returncode == 0:
            flags += candidate
            expansions.append(" ".join(token for token in probe.stderr.split() if "/" not in token))  # temp names vary
    if not flags:
        return (), ""
    return tuple(flags), hashlib.sha256("\n".join(expansions).encode()).hexdigest()


class BuildError(RuntimeError):
    """The C compiler or the cffi build failed; the message carries the compiler's first error."""


def cache_root() -> Path:
    """``$RRPGEN_CACHE_DIR``, else ``$XDG_CACHE_HOME/rrpgen``, else ``~/.cache/rrpgen``."""
    if os.environ.get("RRPGEN_CACHE_DIR"):
        return Path(os.environ["RRPGEN_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "rrpgen"


def cache_key(*parts: str) -> str:
    """SHA-256 over ``parts`` plus the compiler flags, the machine's instruction set, the Python ABI,
    cffi and numpy versions."""
    import cffi
    import numpy

    digest = hashlib.sha256()
    flags, machine = machine_flags()
    for part in (*parts, *COMPILE_FLAGS, *flags, machine, sysconfig.get_config_var("EXT_SUFFIX") or "", sys.version,
                 cffi.__version__, numpy.__version__):
        digest.update(part.encode("utf-8") + b"\0")
    return digest.hexdigest()


MANIFEST = "manifest.json"
"""Beside the package in a cache entry: the size and SHA-256 of each of its files, written last."""


@dataclass(frozen=True)
class Lookup:
    """What the cache holds for a key: the package if it is complete and intact, else why not
    (``damage`` is None when there is simply no entry)."""

    package: Path | None
    damage: str | None = None


def cached_package(name: str, key: str) -> Lookup:
    """The package built for ``key`` if the cache holds it whole: every file the manifest lists,
    with its size and digest."""
    entry = cache_root() / f"{name}-{key[:20]}"
    if not entry.exists():
        return Lookup(None)
    problem = _damage(entry, name)
    return Lookup(None, f"cache entry {entry} is damaged ({problem}); rebuilt") if problem else Lookup(entry / name)


def _damage(entry: Path, name: str) -> str | None:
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
        if "__init__.py" not in files or not any(f.startswith(f"_{name}.") for f in files):
            return "the manifest lacks the extension"
    except FileNotFoundError:
        return "no manifest: the build did not finish"
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        return f"unreadable manifest: {type(error).__name__}"
    return None


def build_package(sources: Sources, key: str, replace: bool = False) -> tuple[Path, str | None]:
    """Compile ``sources`` into the cache under ``key``; give the package folder and a warning line
    if the cache could not be used (then the package is built in a temporary folder instead).

    A complete, intact package already there is reused unless ``replace`` is set.  The entry is
    written in a staging folder, its manifest last, and renamed into place under a lock: a build
    killed at any moment leaves a whole entry or none (a killed build's staging folder is removed
    by the next build of the same key).
    """
    root = cache_root()
    final = root / f"{sources.name}-{key[:20]}"
    try:
        root.mkdir(parents=True, exist_ok=True)
        with _locked(root / f".{sources.name}-{key[:20]}.lock"):
            found = None if replace else cached_package(sources.name, key).package
            if found:
                return found, None
            _remove_abandoned(root, f".{sources.name}-{key[:20]}-")
            staging = Path(tempfile.mkdtemp(prefix=f".{sources.name}-{key[:20]}-{os.getpid()}-", dir=root))
            try:
                _compile_entry(sources, staging)
                if final.exists():
                    shutil.rmtree(final)
                os.replace(staging, final)
            finally:
                shutil.rmtree(staging, ignore_errors=True)
        return final / sources.name, None
    except OSError as error:
        reason = error.strerror or type(error).__name__
    staging = Path(tempfile.mkdtemp(prefix=f"rrpgen-{sources.name}-"))
    try:
        _compile_entry(sources, staging)
    except OSError as error:
        shutil.rmtree(staging, ignore_errors=True)
        raise BuildError(f"cannot build {sources.name}: the cache {root} cannot be written ({reason}) and "
                         f"neither can {staging.parent} ({error.strerror or type(error).__name__})") from None
    return staging / sources.name, f"the cache {root} cannot be written ({reason}); built without caching in {staging}"


def _compile_entry(sources: Sources, entry: Path) -> None:
    """The package ``entry/<name>/`` compiled, then the manifest of its files."""
    package = entry / sources.name
    _compile(sources, package, entry / "build")
    shutil.rmtree(entry / "build")
    files = {path.name: [path.stat().st_size, hashlib.sha256(path.read_bytes()).hexdigest()]
             for path in sorted(package.iterdir()) if path.is_file()}
    temporary = entry / f".{MANIFEST}"
    with open(temporary, "w", encoding="utf-8") as handle:
        json.dump({"files": files}, handle, indent=1, sort_keys=True)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, entry / MANIFEST)


def _remove_abandoned(root: Path, prefix: str) -> None:
    """Remove staging folders ``prefix<pid>-*`` whose process is gone (a build that was killed)."""
    for folder in root.glob(prefix + "*"):
        pid = folder.name[len(prefix):].split("-")[0]
        if pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(folder, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _compile(sources: Sources, package: Path, work: Path) -> None:
    """One extension: the cffi module, which also holds the fast path's ``PyInit`` (see ``__init__.py``).

    The generated C files (and each part of ``<name>_simd.c``, where the compiler takes
    ``SIMD_FLAGS``) are compiled in parallel, one process a core; then cffi compiles its module and
    links them in."""
    import cffi

    package.mkdir(parents=True)
    for filename, text in sources.files.items():
        (package / filename).write_text(text, encoding="utf-8")
    flags = [*COMPILE_FLAGS, *machine_flags()[0]]
    units = [(f"{sources.name}.c", ()),  # the longest compile first, the shortest last
             *((f"{sources.name}_simd.c", (f"-DRRPGEN_SIMD_PART={part}",)) for part in range(sources.simd_parts)
               if SIMD_FLAGS[0] in flags),
             (f"{sources.name}_python.c", ())]
    work.mkdir()
    try:
        with _quiet():
            objects = _compile_units(package, units, flags, work)
            ffi = cffi.FFI()
            ffi.cdef(sources.cdef)
            ffi.set_source(sources.extension, f'#include "{sources.name}.h"', include_dirs=[str(package)],
                           extra_compile_args=flags, extra_objects=objects, libraries=["m"])
            library = ffi.compile(tmpdir=str(work), verbose=False)
    except Exception as error:  # distutils raises several unrelated types
        raise BuildError(f"C build of {sources.name} failed: {_first_line(error)}") from error
    shutil.copy2(library, package / Path(library).name)


def _compile_units(package: Path, units: list[tuple[str, tuple[str, ...]]], flags: list[str], work: Path) -> list[str]:
    """The object files of ``units`` (file in ``package``, its own flags), compiled as the
    extension's own sources would be (distutils' compiler with the interpreter's configuration),
    as many at once as this process may use cores."""
    import setuptools  # noqa: F401  (before distutils: its distutils, on every Python)
    from distutils.ccompiler import new_compiler
    from distutils.sysconfig import customize_compiler, get_python_inc

    import numpy

    compiler = new_compiler()
    customize_compiler(compiler)
    include_dirs = [str(package), numpy.get_include(), get_python_inc(), get_python_inc(plat_specific=True)]

    def compile_unit(index: int) -> list[str]:
        filename, defines = units[index]
        return compiler.compile([str(package / filename)], output_dir=str(work / f"unit{index}"),
                                include_dirs=include_dirs, extra_postargs=[*flags, *defines])

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    with ThreadPoolExecutor(min(len(units), cores)) as pool:
        return [obj for objects in pool.map(compile_unit, range(len(units))) for obj in objects]


def install_package(package: Path, out_dir: Path) -> Path:
    """Copy a built package to ``out_dir/<name>`` atomically, replacing an older copy; return it."""
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / package.name
    digest = hashlib.sha256(str(target.resolve()).encode()).hexdigest()[:20]
    with _locked(Path(tempfile.gettempdir()) / f"rrpgen-out-{digest}.lock"):
        staging = Path(tempfile.mkdtemp(prefix=f".{package.name}-", dir=out_dir))
        try:
            for item in sorted(package.iterdir()):
                if item.is_file():
                    shutil.copy2(item, staging / item.name)
            if target.exists():
                retired = Path(tempfile.mkdtemp(prefix=f".{package.name}-old-", dir=out_dir))
                os.replace(target, retired / package.name)
                os.replace(staging, target)
                shutil.rmtree(retired, ignore_errors=True)
            else:
                os.replace(staging, target)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return target


_loaded: dict[Path, ModuleType] = {}


def load_package(package: Path, key: str) -> ModuleType:
    """Import the package at ``package`` under a name unique to its build key."""
    package = package.resolve()
    if package in _loaded:
        return _loaded[package]
    module = import_package(package, f"{package.name}_{key[:12]}")
    _loaded[package] = module
    return module


def import_package(package: Path, module_name: str) -> ModuleType:
    """Import the package folder ``package`` as ``module_name`` (afresh, replacing any module of that name)."""
    spec = importlib.util.spec_from_file_location(
        module_name, Path(package) / "__init__.py", submodule_search_locations=[str(package)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    return module


@contextmanager
def _locked(path: Path) -> Iterator[None]:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


@contextmanager
def _quiet() -> Iterator[None]:
    """Silence the compiler driver's stdout (distutils prints the command lines)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as devnull:
        os.dup2(devnull.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__
