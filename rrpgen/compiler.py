"""The pipeline, stage by stage: robot file → model → dynamics → kernels → sources → package.

The back ends read the same kernels: C (``backends.c``: emit, then the compile into the cache:
``build``) and the pure-Python packages of CasADi, JAX and PyTorch (``backends.casadi``,
``backends.jax``, ``backends.torch``: ``build_casadi``, ``build_jax``, ``build_torch``)."""

from __future__ import annotations

import functools
import hashlib
import tempfile
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import sympy

from . import cache
from ._sympy_floats import zero_from_value
from ._version import __version__
from .backends.c import build as c_build
from .backends.c.emit import Sources, emit
from .backends.casadi import emit as casadi_emit
from .backends.jax import emit as jax_emit
from .backends.torch import emit as torch_emit
from .backends.common import template_root
from .derive.dynamics import CORIOLIS_FORMS, DERIVATIVE_ALGORITHMS, METHODS, derive, rates_may_pay
from .errors import SpecError, UsageError
from .frontends.robot import Robot, as_robot
from .frontends.spec import RobotSpec
from .kernels.optimize import Kernels, optimize
from .kernels.singular import massless_joints, massless_joints_of
from .model import Chain
from .packages import install_package


@dataclass(frozen=True)
class Options:
    """How to compile: the derivation method, whether to run the final CSE pass, whether to add
    the inertial-parameter regressor, the derivatives of the dynamics and ``terms``, the
    parameters to take at run time besides the spec's ``runtime`` list (``("all",)`` for every one),
    and, for the C back end, whether to let the compiler contract multiplies and adds into FMAs
    (``fast_math``: faster, no longer the portable C's results bit for bit) and the optimisation
    level (``optimize``, 0 to 3: ``-O0`` compiles about three times faster than the default ``-O2``
    and runs several times slower, with no SIMD batch and single calls the same bit for bit; ``None``:
    ``$RRPGEN_OPTIMIZE``, else 2); ``coriolis``, the form of C (one of ``CORIOLIS_FORMS``; ``None``:
    the back end's, ``"columns"`` for JAX and PyTorch, ``"fewest"`` for the others)."""

    method: str = "newton_euler"
    cse: bool = True
    regressor: bool = False
    derivatives: bool = False
    terms: bool = False
    runtime: tuple[str, ...] = ()
    fast_math: bool = False
    optimize: int | None = None
    coriolis: str | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise UsageError(f"unknown method {self.method!r}; expected one of {', '.join(METHODS)}")
        if self.coriolis is not None and self.coriolis not in CORIOLIS_FORMS:
            raise UsageError(f"unknown form of C {self.coriolis!r}; expected one of {', '.join(CORIOLIS_FORMS)}")
        if self.optimize is not None:
            c_build.optimization_level(self.optimize, "optimize")


@dataclass
class Result:
    """What a build produced: the package folder, stage timings, the kernels (unless cached) and
    what went wrong with the cache (a damaged entry rebuilt, a cache that cannot be written)."""

    robot: Robot
    package: Path
    key: str
    cached: bool
    timings: list[tuple[str, float]] = field(default_factory=list)
    kernels: Kernels | None = None
    cache_notes: tuple[str, ...] = ()
    units: tuple[int, int] | None = None  # C translation units (compiled, in all); the rest came from the object cache

    def warnings(self, module=None) -> list[str]:
        """The cache's and the front end's warnings, and one if M(q) is singular: of the built C
        ``module``, or else of the kernels (a back end without a compiled module)."""
        lines = [*self.cache_notes, *self.robot.warnings]
        joints = massless_joints(module) if module is not None else massless_joints_of(self.kernels) if self.kernels else []
        if joints:
            lines.append(f"{self.robot.name}: M(q) is singular at every sampled state: joint"
                         f"{'s' * (len(joints) > 1)} {', '.join(joints)} move{'s' * (len(joints) == 1)} no mass; "
                         "forward_dynamics returns non-finite values (inf or nan) for such a robot")
        return lines


Progress = Callable[[str, int, int], None]
"""Told where a build is: the stage, and how many of its items (kernels, C units) are done of how
many (0 of 0 when the stage does not count them)."""


def derive_kernels(robot: Robot | RobotSpec | str | Path, options: Options = Options(), progress: Progress | None = None,
                   timings: list[tuple[str, float]] | None = None) -> Kernels:
    """Run the symbolic stages that every back end shares (model, dynamics, optimize); return the kernels."""
    timings = [] if timings is None else timings
    robot = _read(robot, {}, timings)
    return _kernels(robot, robot.runtime_parameters(options.runtime), options, progress, timings)


def generate(robot: Robot | RobotSpec | str | Path, options: Options = Options(), progress: Progress | None = None,
             timings: list[tuple[str, float]] | None = None) -> tuple[Kernels, Sources]:
    """Run the symbolic stages and the C back end; return the kernels and the generated sources."""
    timings = [] if timings is None else timings
    robot = _read(robot, {}, timings)
    kernels = _kernels(robot, robot.runtime_parameters(options.runtime), options, progress, timings)
    return kernels, _stage(progress, timings, "emit", emit, kernels, robot.key)


KEPT_KERNELS = 16
"""Kernels derived in this process that are kept for the next back end or build of the same robot."""

_derived: OrderedDict[tuple, Kernels] = OrderedDict()


def _kernels(robot: Robot, runtime: tuple[str, ...], options: Options, progress: Progress | None,
             timings: list[tuple[str, float]]) -> Kernels:
    """The kernels of ``robot`` with the ``runtime`` parameters (as ``Robot.runtime_parameters`` gave
    them); derived once per process for the same robot and options (the C module, then the CasADi,
    JAX or PyTorch package of it, share one derivation, but for the form of C where a robot has two),
    the last ``KEPT_KERNELS`` kept."""
    has_two = rates_may_pay(robot.chain)  # else both forms are the columns: one derivation for every back end
    options = replace(options, coriolis=options.coriolis if has_two and options.coriolis else "fewest")
    key = (robot.key, robot.name, runtime, replace(options, fast_math=False, optimize=None))  # not how C compiles
    if key in _derived:
        _derived.move_to_end(key)
        timings.append(("derived earlier in this process", 0.0))
        return _derived[key]
    chain = _stage(progress, timings, "model", robot.numeric, runtime)
    if options.regressor:
        _check_regressor_inputs(chain)
    dynamics = _stage(progress, timings, "dynamics", derive, chain, options.method, options.regressor, options.derivatives,
                      DERIVATIVE_ALGORITHMS, options.coriolis)
    tick = functools.partial(progress, "optimize") if progress else None
    kernels = _stage(progress, timings, "optimize", optimize, dynamics, options.cse, options.terms, tick)
    _derived[key] = kernels
    while len(_derived) > KEPT_KERNELS:
        _derived.popitem(last=False)
    return kernels


def _stage(progress: Progress | None, timings: list[tuple[str, float]], label: str, function, *args):
    """``function(*args)``, announced to ``progress`` and timed into ``timings`` under ``label``."""
    if progress:
        progress(label, 0, 0)
    start = time.perf_counter()
    with zero_from_value():
        value = function(*args)
    timings.append((label, time.perf_counter() - start))
    return value


def _check_regressor_inputs(chain: Chain) -> None:
    """Refuse runtime parameters in the geometry or gravity of a build with the regressor: its base
    parameters are combinations whose coefficients depend on them."""
    runtime = {symbol for symbol, _ in chain.parameters}
    fixed = [chain.gravity, *chain.base, *(part for joint in chain.joints
                              for part in (joint.rotation, joint.translation, joint.axis, joint.offset, *joint.link_frame))]
    found = set().union(*(sympy.sympify(part).free_symbols for part in fixed)) & runtime
    if found:
        raise SpecError(f"--regressor: runtime parameter {sorted(s.name for s in found)[0]!r} sets the geometry or gravity, "
                        "on which the base parameters depend; only masses, centres of mass, inertias, friction and "
                        "armature may be runtime in a build with the regressor")


@functools.cache
def _fingerprint() -> str:
    """``source_fingerprint`` of this rrpgen, so that a changed generator never hits old builds."""
    return source_fingerprint(Path(__file__).parent, template_root())


def source_fingerprint(package: Path, templates: Path) -> str:
    """A hash of every ``*.py`` under ``package`` (subpackages included) and every template under
    ``templates``, each with its path relative to its folder."""
    digest = hashlib.sha256()
    files = [(path.relative_to(package).as_posix(), path) for path in package.rglob("*.py")]
    files += [("templates/" + path.relative_to(templates).as_posix(), path) for path in templates.rglob("*.jinja")]
    for name, path in sorted(files):
        digest.update(name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def build(robot: Robot | RobotSpec | str | Path, options: Options = Options(), progress: Progress | None = None,
          force: bool = False, **choices) -> Result:
    """Compile ``robot`` (a ``Robot``, a ``RobotSpec`` or a description file, read with the
    front-end ``choices`` of ``load_robot``: base, tip, lock, name, strict) into a cached package."""
    timings: list[tuple[str, float]] = []
    robot = _read(robot, choices, timings)
    runtime = robot.runtime_parameters(options.runtime)
    optimize = c_build.default_optimization() if options.optimize is None else options.optimize
    flags = c_build.compile_flags(optimize, options.fast_math)
    key = cache.cache_key(robot.key, options.method, str(options.cse), str(options.regressor), str(options.derivatives),
                          str(options.terms), ",".join(runtime), __version__, sympy.__version__, _fingerprint(),
                          *c_build.toolchain(), *flags)
    required = c_build.required_files(robot.name)
    lookup = cache.Lookup(None) if force else cache.cached_package(robot.name, key, required)
    if lookup.package:
        return Result(robot, lookup.package, key, True, timings)
    kernels = _kernels(robot, runtime, options, progress, timings)
    sources = _stage(progress, timings, "emit", emit, kernels, robot.key)
    if progress:
        progress("build", 0, 0)
    start = time.perf_counter()
    counts: list[tuple[int, int]] = []
    package, fallback = cache.store(robot.name, key,
                                    functools.partial(c_build.compile_package, sources, counts, progress, flags),
                                    replace=force or lookup.damage is not None, required=required)
    timings.append(("build", time.perf_counter() - start))
    cache_notes = tuple(note for note in (lookup.damage, fallback) if note)
    return Result(robot, package, key, False, timings, kernels, cache_notes, counts[-1] if counts else None)


PYTHON_BACK_ENDS = {"casadi": casadi_emit, "jax": jax_emit, "torch": torch_emit}
"""The back ends that write a pure-Python package, by target name: each module has ``emit`` and ``package_name``."""


def build_casadi(robot: Robot | RobotSpec | str | Path, out: Path, options: Options = Options(),
                 progress: Progress | None = None, **choices) -> Result:
    """Generate the CasADi package of ``robot`` (read as by ``build``) and install it as
    ``out/<name>_casadi/`` (staged, then moved into place); no C compiler and no cache.  The
    result's ``key`` hashes the generated files."""
    return build_python("casadi", robot, out, options, progress, **choices)


def build_jax(robot: Robot | RobotSpec | str | Path, out: Path, options: Options = Options(),
              progress: Progress | None = None, **choices) -> Result:
    """Generate the JAX package of ``robot`` into ``out/<name>_jax/``, as ``build_casadi`` does."""
    return build_python("jax", robot, out, options, progress, **choices)


def build_torch(robot: Robot | RobotSpec | str | Path, out: Path, options: Options = Options(),
                progress: Progress | None = None, **choices) -> Result:
    """Generate the PyTorch package of ``robot`` into ``out/<name>_torch/``, as ``build_casadi`` does."""
    return build_python("torch", robot, out, options, progress, **choices)


def build_python(target: str, robot: Robot | RobotSpec | str | Path, out: Path, options: Options = Options(),
                 progress: Progress | None = None, **choices) -> Result:
    """Generate the pure-Python package of back end ``target`` (a key of ``PYTHON_BACK_ENDS``) for
    ``robot`` and install it as ``out/<name>_<target>/`` (staged, then moved into place)."""
    back_end = PYTHON_BACK_ENDS[target]
    timings: list[tuple[str, float]] = []
    robot = _read(robot, choices, timings)
    if options.coriolis is None:
        options = replace(options, coriolis=getattr(back_end, "CORIOLIS", None))
    kernels = derive_kernels(robot, options, progress, timings)
    files = _stage(progress, timings, "emit", back_end.emit, kernels, robot.key)
    digest = hashlib.sha256()
    for filename, text in sorted(files.items()):
        digest.update(filename.encode() + b"\0" + text.encode("utf-8") + b"\0")
    with tempfile.TemporaryDirectory(prefix=f"rrpgen-{target}-") as staging:
        package = Path(staging) / back_end.package_name(kernels)
        package.mkdir()
        for filename, text in files.items():
            (package / filename).write_text(text, encoding="utf-8")
        target_folder = install_package(package, Path(out))
    return Result(robot, target_folder, digest.hexdigest(), False, timings, kernels)


def _read(robot: Robot | RobotSpec | str | Path, choices: dict, timings: list[tuple[str, float]]) -> Robot:
    """``robot`` as a ``Robot`` (``as_robot``); reading a file is timed as "read"."""
    start = time.perf_counter()
    robot_read = as_robot(robot, **choices)
    if robot_read is not robot:
        timings.append(("read", time.perf_counter() - start))
    return robot_read
