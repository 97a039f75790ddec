"""Build (the C back end): ``Sources`` → a compiled, importable package in a folder.

cffi in API mode, out of line: the declarations come from the same data as the header.  The
compiler flags are chosen for the building machine (``machine_flags``) and, with ``toolchain``, go
into the cache key (``rrpgen.cache`` keeps the built packages).
"""

from __future__ import annotations

import functools
import hashlib
import os
import shlex
import shutil
import subprocess
import sys
import sysconfig
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from pathlib import Path

from ...cache import cache_key, cached_object, store_object
from ...errors import BuildError, UsageError
from .emit import Sources, Unit

COMPILE_FLAGS = ("-g0", "-std=c99", "-fno-tree-slp-vectorize", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter")
"""Flags for the extension besides the optimisation level: strict on our source (cffi's own wrapper
has unused parameters); no basic-block vectorizer, whose add-subtract pattern gcc 12 turns into fused
multiply-adds (``vfmaddsub``) even with contraction off, so that the single-state kernels keep the
portable C's results bit for bit (a kernel then takes 0.85 to 1.16 times as long: docs/performance.md)."""

FAST_MATH_FLAGS = ("-ffp-contract=fast",)
"""Flags of a ``fast_math`` build: multiplies and adds contracted into FMAs where the instruction set
has them.  Not reassociation (``-fassociative-math``), which would undo the exact steps of
``rrpgen_sincos``'s argument reduction."""

SIMD_FLAGS = ("-DRRPGEN_SIMD", "-fopenmp-simd")
"""Flags that turn on the SIMD batch of the generated C (see ``templates/c/simd.c.jinja``): each
``*_batch`` function evaluates its states several at a time in vector lanes."""

VECTORIZER_FLAGS = ("--param=loop-max-datarefs-for-datadeps=10000",)
"""gcc's bound on the memory references of a loop it vectorizes, raised from its default of 1,000: a
section of a long kernel's SIMD block reads and writes up to about 2,600 slots of the work array and
the results (Talos's Coriolis matrix), and above the bound gcc leaves the lane loop scalar (Talos's
forward dynamics batch took 2.7 times as long, docs/performance.md).  Compile time is unchanged."""

WRAPPER_CEILING = 1
"""The highest optimisation level of cffi's wrapper, which only converts arguments: batch calls take
the same time with it at -O1 as at -O2 (within the machine's noise; at -O0 some are slower,
docs/performance.md), and it compiles in two thirds of its -O2 time at -O1."""

OPTIMIZATION_LEVELS = (0, 1, 2, 3)
"""The levels a build may compile at (``-O0`` .. ``-O3``)."""

DEFAULT_OPTIMIZATION = 2
"""The level of a build that names none and finds no ``$RRPGEN_OPTIMIZE``: ``-O2``, by the measurements
in ``docs/performance.md``."""


def optimization_level(value: object, label: str) -> int:
    """``value`` if it is one of ``OPTIMIZATION_LEVELS`` (an int: not 2.0, not True); raises
    ``UsageError`` naming ``label`` for anything else."""
    if type(value) is not int or value not in OPTIMIZATION_LEVELS:
        raise UsageError(f"{label} is {value!r}; expected one of {', '.join(map(str, OPTIMIZATION_LEVELS))}")
    return value


def default_optimization() -> int:
    """The optimisation level of a build that names none: ``$RRPGEN_OPTIMIZE`` if set, else
    ``DEFAULT_OPTIMIZATION``.  Raises ``UsageError`` for a value that is not a level."""
    value = os.environ.get("RRPGEN_OPTIMIZE", "").strip()
    if not value:
        return DEFAULT_OPTIMIZATION
    return optimization_level(int(value) if value.isdecimal() else value, "$RRPGEN_OPTIMIZE")


def compile_flags(optimize: int, fast_math: bool) -> tuple[str, ...]:
    """Every flag a unit is compiled with at level ``optimize`` (``fast_math``: with ``FAST_MATH_FLAGS``).

    At ``-O0`` without ``SIMD_FLAGS``: gcc vectorizes nothing at ``-O0``, so the SIMD batches would
    double the C to compile for lane loops no faster than the scalar loop (docs/performance.md)."""
    machine = tuple(flag for flag in machine_flags()[0] if optimize > 0 or flag not in SIMD_FLAGS)
    return (f"-O{optimize}", *COMPILE_FLAGS, *machine, *FAST_MATH_FLAGS * fast_math)


@functools.cache
def machine_flags() -> tuple[tuple[str, ...], str]:
    """The flags for the machine that builds, and what they resolve to (the compiler's expansion of
    them), which goes into the cache key: a cache shared by different machines never serves one's
    build to another.  The flags are ``-march=native``, ``SIMD_FLAGS`` and ``VECTORIZER_FLAGS``, each
    where the C compiler compiles an empty file with it.

    ISO C mode keeps floating-point contraction off, so the single-state kernels give the same
    results as a portable build's, bit for bit; the SIMD batch differs from them only through its
    vector sin and cos (within 1 ulp of libm's), a few ulps in the results."""
    compiler = shlex.split(sysconfig.get_config_var("CC") or "cc")
    flags, expansions = [], []
    for candidate in (("-march=native",), SIMD_FLAGS, VECTORIZER_FLAGS):
        empty = ("-x", "c", "-c", os.devnull, "-o", os.devnull)
        try:
            compiled = subprocess.run([*compiler, *candidate, *empty], capture_output=True, timeout=60).returncode == 0
            probe = subprocess.run([*compiler, *candidate, "-###", *empty], capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            continue
        if compiled and probe.returncode == 0:
            flags += candidate
            expansions.append(" ".join(token for token in probe.stderr.split() if "/" not in token))  # temp names vary
    if not flags:
        return (), ""
    return tuple(flags), hashlib.sha256("\n".join(expansions).encode()).hexdigest()


def toolchain() -> tuple[str, ...]:
    """What a compiled package depends on besides its sources and its ``compile_flags``, for the
    cache key: the machine's instruction set, the Python ABI, cffi and numpy versions."""
    import cffi
    import numpy

    return (machine_flags()[1], sysconfig.get_config_var("EXT_SUFFIX") or "", sys.version,
            cffi.__version__, numpy.__version__)


def required_files(name: str) -> tuple[str, ...]:
    """The files a complete package of robot ``name`` has (name prefixes): the wrapper and the extension."""
    return ("__init__.py", f"_{name}.")


Progress = Callable[[str, int, int], None]
"""``progress("build", done, total)``: ``done`` of the ``total`` units to compile are compiled."""


def compile_package(sources: Sources, counts: list[tuple[int, int]], progress: Progress | None,
                    flags: tuple[str, ...], package: Path) -> None:
    """Write ``sources`` into the new folder ``package`` and compile its extension there with
    ``flags`` (``compile_flags``); append (units compiled, units in all) to ``counts``; tell
    ``progress`` of each unit compiled."""
    work = package.parent / "build"
    _compile(sources, package, work, counts, progress, list(flags))
    shutil.rmtree(work)


def _compile(sources: Sources, package: Path, work: Path, counts: list[tuple[int, int]],
             progress: Progress | None, flags: list[str]) -> None:
    """One extension: the cffi module, which also holds the fast path's ``PyInit`` (see ``__init__.py``).

    Its translation units (the kernels of each option group, with their SIMD batches where the
    compiler takes ``SIMD_FLAGS``; the fast path; cffi's wrapper of the header's functions) come
    from the object cache or are compiled, in parallel, one process a core; then they are linked."""
    import cffi

    package.mkdir(parents=True)
    for filename, text in sources.files.items():
        (package / filename).write_text(text, encoding="utf-8")
    work.mkdir()
    try:
        with _quiet():
            ffi = cffi.FFI()
            ffi.cdef(sources.cdef)
            ffi.set_source(sources.extension, f'#include "{sources.name}.h"')
            wrapper = work / f"{sources.extension}.c"
            ffi.emit_c_code(str(wrapper))
            units = [*sources.units, Unit(wrapper.name, wrapper.read_text(encoding="utf-8"),
                                          sources.files[f"{sources.name}.h"], ceiling=WRAPPER_CEILING)]
            objects = compile_units(sources.name, units, flags, work, counts, progress)
            library = package / f"{sources.extension}{sysconfig.get_config_var('EXT_SUFFIX') or '.so'}"
            _c_compiler().link_shared_object([str(path) for path in objects], str(library), libraries=["m"],
                                             target_lang="c")
    except Exception as error:  # distutils raises several unrelated types
        raise BuildError(f"C build of {sources.name} failed: {_first_line(error)}") from error


def _c_compiler():
    """distutils' C compiler with the interpreter's configuration: what builds extensions."""
    import setuptools  # noqa: F401  (before distutils: its distutils, on every Python)
    from distutils.ccompiler import new_compiler
    from distutils.sysconfig import customize_compiler

    compiler = new_compiler()
    customize_compiler(compiler)
    return compiler


def compile_units(name: str, units: list[Unit], flags: list[str], work: Path, counts: list[tuple[int, int]],
                  progress: Progress | None = None) -> list[Path]:
    """The object files of ``units`` (each with ``name``.h beside it): from the object cache where
    it holds them, else compiled as the extension's own sources would be (distutils' compiler with
    the interpreter's configuration), as many at once as this process may use cores, and kept.
    Appends (units compiled, units in all) to ``counts``; tells ``progress`` of each unit compiled."""
    from distutils.sysconfig import get_python_inc

    import numpy

    compiler = _c_compiler()
    simd = SIMD_FLAGS[0] in flags
    machine = toolchain()
    unit_flags = [_capped(flags, unit.ceiling) for unit in units]
    keys = [cache_key(*machine, *unit_flag, *compiler.compiler_so, unit.filename, unit.header, unit.source(simd))
            for unit, unit_flag in zip(units, unit_flags)]
    found = [cached_object(key) for key in keys]
    missing = [index for index, path in enumerate(found) if path is None]

    def compile_unit(index: int) -> Path:
        unit, folder = units[index], work / f"unit{index}"
        folder.mkdir()
        (folder / f"{name}.h").write_text(unit.header, encoding="utf-8")
        (folder / unit.filename).write_text(unit.source(simd), encoding="utf-8")
        (compiled,) = compiler.compile([str(folder / unit.filename)], output_dir=str(folder),
                                       include_dirs=[str(folder), numpy.get_include(), get_python_inc(),
                                                     get_python_inc(plat_specific=True)],
                                       extra_postargs=unit_flags[index])
        return store_object(keys[index], Path(compiled)) or Path(compiled)

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if missing:
        with ThreadPoolExecutor(min(len(missing), cores)) as pool:
            futures = {pool.submit(compile_unit, index): index for index in missing}
            for done, future in enumerate(as_completed(futures), 1):
                found[futures[future]] = future.result()
                if progress:
                    progress("build", done, len(missing))
    counts.append((len(missing), len(units)))
    return found


def _capped(flags: list[str], ceiling: int | None) -> list[str]:
    """``flags`` (``compile_flags``) with their level ``-O<n>`` lowered to ``-O<ceiling>`` where it is
    higher; all of them as they are for no ceiling."""
    if ceiling is None:
        return flags
    return [f"-O{ceiling}" if flag[:2] == "-O" and flag[2:].isdecimal() and int(flag[2:]) > ceiling else flag
            for flag in flags]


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
