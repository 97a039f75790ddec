"""rrpgen: a compiler from robot descriptions (DH rows, URDF, xacro or MJCF, with inertial parameters) to
fast dynamics.

``rrpgen.build("robot.yaml")`` (or ``"robot.urdf"``, ``"robot.urdf.xacro"``) derives M(q), C(q, q̇), g(q), inverse and
forward dynamics symbolically, emits C, compiles it with cffi and returns the imported module
(cached by content).  ``rrpgen.build_casadi("robot.yaml")`` writes and imports the same kernels as
``casadi.Function`` objects instead (the CasADi back end), ``rrpgen.build_jax`` and
``rrpgen.build_torch`` as functions over ``jax.numpy`` and torch tensors.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from types import ModuleType

from . import _sympy_cache  # noqa: F401  (first: it sizes sympy's cache before sympy is imported)
from ._version import __version__
from .errors import BuildError, RrpgenError, SpecError, UsageError
from .frontends.robot import Robot, load_robot
from .frontends.spec import RobotSpec, load_spec, parse_spec

__all__ = ["build", "build_casadi", "build_jax", "build_torch", "load_robot", "load_spec", "parse_spec", "Robot", "RobotSpec", "RrpgenError",
           "SpecError", "UsageError", "BuildError", "__version__"]


def build(robot: Robot | RobotSpec | str | Path, method: str = "newton_euler", force: bool = False, *,
          base: str | None = None, tip: str | list[str] | None = None, lock: dict[str, float] | None = None,
          name: str | None = None, strict: bool = False, regressor: bool = False,
          derivatives: bool = False, terms: bool = False, runtime: tuple[str, ...] | list[str] | str = (),
          xacro_args: Mapping[str, str | float] | None = None,
          package_paths: Sequence[str | Path] | str | Path = (), frames: Sequence[str] | None = None,
          floating_base: bool = False, fast_math: bool = False, optimize: int | None = None) -> ModuleType:
    """Compile ``robot`` (a YAML spec, URDF, xacro or MJCF file, a ``Robot`` or a ``RobotSpec``) and
    return the generated module.

    For a URDF or MJCF, ``base`` and ``tip`` choose the chain (without a tip, a URDF whose chains branch
    is built as its whole tree; a list of tips keeps the branches that lead to them) and ``lock``
    holds other joints at values (default 0; MJCF: qpos0); ``name`` names the module; ``strict`` refuses inertias that no rigid body has;
    for a xacro file (``pip install 'rrpgen[xacro]'``), ``xacro_args`` gives ``$(arg name)`` values
    and ``package_paths`` the folders searched for ``$(find pkg)``, before ``$ROS_PACKAGE_PATH``;
    for a URDF, ``frames`` names the links whose frames the kinematics give (default: the tip, or a
    tree's leaves), and ``floating_base`` sets its root link free (q: position and quaternion x, y,
    z, w of the base, then the joints; v: the base's linear and angular velocity in its own frame, then
    the joint rates; as Pinocchio's free flyer);
    ``regressor`` adds ``regressor(q, qd, qdd)``, the Y of τ = Y π, and the base regressor;
    ``derivatives`` adds the derivatives of inverse and forward dynamics and ``mass_matrix_inverse``;
    ``terms`` adds ``terms(q, qd)``, M, C and g in one call;
    ``runtime`` names spec parameters (or ``"all"``) that the functions take in ``params=``;
    ``fast_math`` lets the C compiler contract multiplies and adds into FMAs (faster; results within
    1e-13 relative of the default build's, no longer bit for bit); ``optimize`` is the C compiler's
    optimisation level, 0 to 3 (default ``$RRPGEN_OPTIMIZE``, else 2; ``0`` compiles about three times
    faster, runs several times slower, gives the same results bit for bit).
    Front-end warnings (and a mass matrix found singular) are issued as ``RuntimeWarning``.
    A module built from a file, and its functions, pickle as the file's content and these options
    (``rrpgen.remote``; a xacro file as the URDF it expanded to): another process (a Dask worker)
    builds the same robot from its own cache.
    Built once, then served from the cache (``$RRPGEN_CACHE_DIR``, default ``~/.cache/rrpgen``);
    ``force`` rebuilds.  Raises ``SpecError`` for a bad description.
    """
    import warnings

    from .compiler import Options
    from .compiler import build as compile_build
    from .packages import load_package

    choices = {"base": base, "tip": tip, "lock": lock, "name": name, "strict": strict, "xacro_args": xacro_args,
               "package_paths": package_paths, "frames": frames, "floating_base": floating_base}
    options = Options(method=method, regressor=regressor, derivatives=derivatives, terms=terms,
                      runtime=(runtime,) if isinstance(runtime, str) else tuple(runtime), fast_math=fast_math,
                      optimize=optimize)
    result = compile_build(robot, options, force=force, **choices)
    try:
        module = load_package(result.package, result.key)
    except (ImportError, OSError) as error:
        if not result.cached:
            raise
        warnings.warn(f"the cached build {result.package} does not import ({error}); rebuilt", RuntimeWarning,
                      stacklevel=2)
        result = compile_build(result.robot, options, force=True)
        module = load_package(result.package, result.key)
    for line in result.warnings(module):
        warnings.warn(line, RuntimeWarning, stacklevel=2)
    if isinstance(robot, (str, Path)):
        from .remote import describe

        module._bind(describe(Path(robot), {"method": method, **choices, "regressor": regressor, "derivatives": derivatives,
                                            "terms": terms, "runtime": options.runtime, "fast_math": fast_math,
                                            "optimize": options.optimize}, build))
    return module


def build_casadi(robot: Robot | RobotSpec | str | Path, out: str | Path = "generated", method: str = "newton_euler", *,
                 base: str | None = None, tip: str | list[str] | None = None, lock: dict[str, float] | None = None,
                 name: str | None = None, strict: bool = False, regressor: bool = False,
                 derivatives: bool = False, terms: bool = False, runtime: tuple[str, ...] | list[str] | str = (),
                 xacro_args: Mapping[str, str | float] | None = None,
                 package_paths: Sequence[str | Path] | str | Path = (),
                 frames: Sequence[str] | None = None, floating_base: bool = False) -> ModuleType:
    """Generate the CasADi package of ``robot`` into ``out/<name>_casadi/`` and return it imported.

    The options are those of ``build``.  The package needs only casadi: every kernel is a
    ``casadi.Function`` (``M``, ``C``, ``g``, ``inverse_dynamics``, ``forward_dynamics``,
    ``forward_kinematics``, ``jacobian``, ...) built on SX from the same straight-line program as
    the C module's, with inputs q, qd, qdd, tau (and params, for runtime parameters) as column
    vectors.  It is imported under a name unique to its contents, so two robots or two builds of
    one robot in one process do not clash.  Warnings are issued as ``RuntimeWarning``.  No C
    compiler and no cache are involved; every call generates afresh.
    """
    return _build_python("casadi", robot, out, method, base=base, tip=tip, lock=lock, name=name, strict=strict,
                         regressor=regressor, derivatives=derivatives, terms=terms, runtime=runtime,
                         xacro_args=xacro_args, package_paths=package_paths, frames=frames,
                         floating_base=floating_base)


def build_jax(robot: Robot | RobotSpec | str | Path, out: str | Path = "generated", method: str = "newton_euler", *,
              base: str | None = None, tip: str | list[str] | None = None, lock: dict[str, float] | None = None,
              name: str | None = None, strict: bool = False, regressor: bool = False,
              derivatives: bool = False, terms: bool = False, runtime: tuple[str, ...] | list[str] | str = (),
              xacro_args: Mapping[str, str | float] | None = None,
              package_paths: Sequence[str | Path] | str | Path = (),
              frames: Sequence[str] | None = None, floating_base: bool = False) -> ModuleType:
    """Generate the JAX package of ``robot`` into ``out/<name>_jax/`` and return it imported.

    The options are those of ``build``.  The package needs only jax: every kernel is a Python
    function of the same name over ``jax.numpy`` running the C kernel's straight-line program, for
    one state (q, qd, qdd, tau of shape (n,), and params for runtime parameters), that works under
    ``jax.jit``, ``jax.vmap``, ``jax.grad`` and ``jax.jacfwd``; it returns arrays of the C module's
    shapes.  Imported as ``build_casadi`` imports its package; no C compiler and no cache.
    """
    return _build_python("jax", robot, out, method, base=base, tip=tip, lock=lock, name=name, strict=strict,
                         regressor=regressor, derivatives=derivatives, terms=terms, runtime=runtime,
                         xacro_args=xacro_args, package_paths=package_paths, frames=frames,
                         floating_base=floating_base)


def build_torch(robot: Robot | RobotSpec | str | Path, out: str | Path = "generated", method: str = "newton_euler", *,
                base: str | None = None, tip: str | list[str] | None = None, lock: dict[str, float] | None = None,
                name: str | None = None, strict: bool = False, regressor: bool = False,
                derivatives: bool = False, terms: bool = False, runtime: tuple[str, ...] | list[str] | str = (),
                xacro_args: Mapping[str, str | float] | None = None,
                package_paths: Sequence[str | Path] | str | Path = (),
                frames: Sequence[str] | None = None, floating_base: bool = False) -> ModuleType:
    """Generate the PyTorch package of ``robot`` into ``out/<name>_torch/`` and return it imported.

    The options are those of ``build``.  The package needs only torch: every kernel is a Python
    function of the same name over tensors whose last axis holds a state and whose leading axes
    are a batch, elementwise, so autograd and ``torch.compile`` apply, on CPU or CUDA, in the
    inputs' dtype; it returns the batch shape followed by the C module's shapes.  Imported as
    ``build_casadi`` imports its package; no C compiler and no cache.
    """
    return _build_python("torch", robot, out, method, base=base, tip=tip, lock=lock, name=name, strict=strict,
                         regressor=regressor, derivatives=derivatives, terms=terms, runtime=runtime,
                         xacro_args=xacro_args, package_paths=package_paths, frames=frames,
                         floating_base=floating_base)


def _build_python(target: str, robot: Robot | RobotSpec | str | Path, out: str | Path, method: str, *,
                  regressor: bool, derivatives: bool, terms: bool, runtime: tuple[str, ...] | list[str] | str,
                  **choices) -> ModuleType:
    """Generate the pure-Python package of back end ``target`` and import it under a name unique
    to its contents; warnings are issued as ``RuntimeWarning``."""
    import warnings

    from .compiler import Options, build_python
    from .packages import import_package

    options = Options(method=method, regressor=regressor, derivatives=derivatives, terms=terms,
                      runtime=(runtime,) if isinstance(runtime, str) else tuple(runtime))
    result = build_python(target, robot, Path(out), options, **choices)
    module = import_package(result.package, f"{result.package.name}_{result.key[:12]}")
    for line in result.warnings():
        warnings.warn(line, RuntimeWarning, stacklevel=3)
    return module
