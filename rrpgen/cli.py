"""The ``rrpgen`` command line: ``build`` (and the other subcommands) over the compiler."""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time
from pathlib import Path

from ._version import __version__
from .backends.c.build import OPTIMIZATION_LEVELS
from .compiler import Options, Result
from .compiler import build as compile_build
from .compiler import build_python
from .derive.dynamics import METHODS
from .errors import RrpgenError, UsageError
from .frontends.checks import XACRO_ARGUMENT
from .packages import install_package, load_package
from .tools.equations import TIME_BUDGET

DESCRIPTION = """\
rrpgen compiles a robot description (a YAML file of Denavit-Hartenberg rows and inertial
parameters, a URDF, a xacro or an MJCF file) into a Python package of compiled C that evaluates M(q),
C(q, qd), g(q), inverse and forward dynamics and the energies, for one state or a batch (or, with
--target casadi, jax or torch, into a pure-Python package of casadi.Function objects for optimal
control, or of functions over jax.numpy or torch tensors for learning and accelerators)."""

SPEC_HELP = "robot description: a YAML spec, a URDF, a xacro file (.xacro) or an MJCF file"

TARGETS = ("c", "casadi", "jax", "torch")
"""The back ends of ``rrpgen build --target``."""

BUILD_EPILOG = """\
examples:
  rrpgen build examples/rrp.yaml            # writes generated/rrp/
  python -c "import sys; sys.path.insert(0, 'generated'); import rrp; print(rrp.M([0.1, 0.2, 0.3]))"
  rrpgen build examples/panda.urdf --tip panda_hand -o build   # fingers locked at 0
  rrpgen build arm.urdf.xacro --xacro-arg length:=0.4 --package-path ~/ws/src   # needs rrpgen[xacro]
  rrpgen build examples/rrp.yaml --target casadi   # writes generated/rrp_casadi/ (needs only casadi)
  rrpgen build examples/panda.yaml --target jax     # writes generated/panda_jax/ (needs only jax)

C builds are cached by content in $RRPGEN_CACHE_DIR (default ~/.cache/rrpgen)."""


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status (0 ok, 1 bad input or failed build, 2 usage)."""
    parser = _parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    try:
        return args.run(args)
    except (RrpgenError, OSError) as error:
        if args.debug:
            raise
        print(f"rrpgen: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("rrpgen: interrupted", file=sys.stderr)
        return 130


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rrpgen", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"rrpgen {__version__}")
    commands = parser.add_subparsers(title="commands", metavar="COMMAND", dest="command")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", help="show tracebacks")

    build = commands.add_parser(
        "build", parents=[common], help="compile a spec into an importable package",
        description="Derive the dynamics of SPEC, generate C and compile it into OUT/<name>/ "
                    "(or, with --target casadi, jax or torch, write the pure-Python package "
                    "OUT/<name>_<target>/).",
        epilog=BUILD_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    build.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    _frontend_options(build)
    build.add_argument("-o", "--out", default="generated", metavar="OUT",
                       help="folder that receives the package OUT/<name>/ (default: generated)")
    build.add_argument("--target", choices=TARGETS, default="c",
                       help="back end: c (default; compiled C with a numpy API), casadi (casadi.Function "
                            "objects in OUT/<name>_casadi/), jax or torch (functions over jax.numpy or "
                            "torch tensors in OUT/<name>_jax/, OUT/<name>_torch/); these three need no C compiler")
    build.add_argument("--method", choices=METHODS, default="newton_euler",
                       help="derivation: newton_euler (default, fast) or lagrange (the seed paper's)")
    build.add_argument("--force", action="store_true", help="rebuild even if the cache holds this build (C target)")
    build.add_argument("--timings", action="store_true",
                       help="print the time of each stage, and how many C units were compiled")
    build.add_argument("--quiet", action="store_true",
                       help="print nothing but warnings and errors (no progress, no summary)")
    build.add_argument("--runtime", metavar="NAMES", type=_names, default=(),
                       help="make these spec parameters (comma-separated, or all) inputs of the generated code "
                            "instead of constants: every function then takes params=")
    build.add_argument("--derivatives", action="store_true",
                       help="also emit inverse_dynamics_derivatives, forward_dynamics_derivatives and "
                            "mass_matrix_inverse (trajectory optimisation, MPC)")
    build.add_argument("--terms", action="store_true",
                       help="also emit terms(q, qd): M, C and g in one call (a computed-torque loop)")
    build.add_argument("--regressor", action="store_true",
                       help="also emit regressor(q, qd, qdd): Y with tau = Y pi (identification, adaptive control)")
    build.add_argument("--fast-math", action="store_true",
                       help="let the C compiler contract multiplies and adds into FMAs: faster, results within 1e-13 "
                            "relative of the default build's instead of the portable C's bit for bit (C target only)")
    build.add_argument("-O", "--optimize", type=int, choices=OPTIMIZATION_LEVELS, metavar="LEVEL",
                       help="the C compiler's optimisation level, 0 to 3 (default $RRPGEN_OPTIMIZE, else 2): -O0 "
                            "compiles about three times faster and runs several times slower, with no SIMD batch and "
                            "single calls the same bit for bit (C target only)")
    build.set_defaults(run=_build)

    show = commands.add_parser(
        "show", parents=[common], help="print a spec's model: DH table, link transforms, M, C, g",
        description="Print the DH table, the link transforms i-1_T_i and M(q), C(q, qd), g(q) of SPEC "
                    "(Lagrange-Euler), in the spec's own parameter names; or, with --plot, draw the robot at q.",
        epilog="examples:\n  rrpgen show examples/rrp.yaml --format latex > rrp.tex\n"
               "  rrpgen show examples/rrp.yaml --plot rrp.png --q 0.5,0.6,0.35   # a picture at q",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    show.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    _frontend_options(show)
    show.add_argument("--format", choices=("text", "latex", "markdown"), default="text",
                      help="text (default), latex (a complete document) or markdown (with $...$ math)")
    show.add_argument("--fragment", action="store_true", help="latex: the equations only, no document around them")
    show.add_argument("--numeric", action="store_true", help="substitute the parameters' values")
    show.add_argument("--tau", action="store_true", help="also print the inverse dynamics tau")
    show.add_argument("--simplify", metavar="SECONDS", type=float, default=TIME_BUDGET,
                      help=f"time spent writing out and tidying M, C, g before the rest is given with numbered "
                           f"common subexpressions (default {TIME_BUDGET:g}; 0: none tidied)")
    show.add_argument("--method", choices=METHODS, default="lagrange",
                      help="derivation: lagrange (default, the seed paper's) or newton_euler")
    show.add_argument("--base-parameters", action="store_true",
                      help="print the base inertial parameters instead, as combinations of the regressor's (text)")
    show.add_argument("--plot", metavar="FILE",
                      help="draw the robot into the PNG FILE instead (frames, links, joint axes, centres of mass, "
                           "tool; needs matplotlib)")
    show.add_argument("--q", metavar="Q",
                      help="with --plot: the configuration, n comma-separated numbers in rad or m (default: all 0); "
                           "write --q=-0.5,0,1 when the first is negative")
    show.set_defaults(run=_show)

    new = commands.add_parser(
        "new", parents=[common], help="write a starter spec for a joint string such as RRP",
        description="Write a starter spec for JOINTS (R revolute, P prismatic): named parameters with "
                    "placeholder values, a comment on every field; it builds as written.",
        epilog="example:\n  rrpgen new --joints RRP -o arm.yaml && rrpgen build arm.yaml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    new.add_argument("--joints", required=True, metavar="JOINTS", help="joint types, base to tip: R or P, 1 to 30")
    new.add_argument("--convention", choices=("standard", "modified"), default="modified",
                     help="DH convention (default: modified)")
    new.add_argument("--name", help="robot name (default: the file's stem, or arm)")
    new.add_argument("-o", "--out", metavar="PATH", help="file to write (default: standard output)")
    new.add_argument("--force", action="store_true", help="overwrite PATH if it exists")
    new.set_defaults(run=_new)

    check = commands.add_parser(
        "check", parents=[common], help="derive both ways and check the dynamics' properties",
        description="Derive SPEC with Lagrange-Euler and with Newton-Euler and check that they agree, "
        "that M is symmetric positive definite, dM/dt - 2C skew-symmetric, C qd the Newton-Euler bias "
        "and g = dP/dq. Exit status 1 if any property fails.",
    )
    check.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    _frontend_options(check)
    check.add_argument("--states", type=int, default=50, metavar="N", help="random states to test (default 50)")
    check.set_defaults(run=_check)
    return parser


def _names(text: str) -> tuple[str, ...]:
    """Comma-separated names (``--runtime``, ``--tips``, ``--frames``)."""
    names = tuple(name.strip() for name in text.split(","))
    if not all(names):
        raise argparse.ArgumentTypeError(f"expected comma-separated names, got {text!r}")
    return names


def _frontend_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("URDF, xacro and MJCF choices (a YAML spec may record them too)")
    group.add_argument("--base", metavar="LINK", help="first link of the chain (default: the root link)")
    tips = group.add_mutually_exclusive_group()
    tips.add_argument("--tip", metavar="LINK", help="last link of the chain (default: the end of the only chain, or, "
                                                   "where several chains branch, the whole tree)")
    tips.add_argument("--tips", type=_names, metavar="LINK,LINK", dest="tip",
                      help="keep the branches of the tree that lead to these links, with a frame at each")
    group.add_argument("--frames", type=_names, metavar="LINK,LINK",
                       help="URDF: the links whose frames forward_kinematics and jacobian give (default: the tip, or "
                            "each leaf of a tree)")
    group.add_argument("--floating-base", action="store_true",
                       help="URDF: the root link flies free (q: base position and quaternion x y z w, then the joints; "
                            "v: base velocity, linear then angular, in its own frame, then the joint rates)")
    group.add_argument("--lock", action="append", default=[], metavar="JOINT=VALUE",
                       help="hold a joint at VALUE (rad or m); joints off the chain are held at 0 "
                            "(MJCF: at qpos0) unless given")
    group.add_argument("--name", metavar="NAME", help="module and C prefix (default: the robot's name)")
    group.add_argument("--strict", action="store_true",
                       help="refuse inertia tensors that break the triangle inequality (default: warn)")
    group.add_argument("--xacro-arg", action="append", default=[], metavar="NAME:=VALUE",
                       help="xacro: the value of $(arg NAME) (repeatable; needs pip install 'rrpgen[xacro]')")
    group.add_argument("--package-path", action="append", default=[], metavar="DIR",
                       help="xacro: a folder of ROS packages, or a package folder, for $(find pkg) and package:// "
                            "(repeatable; searched before $ROS_PACKAGE_PATH)")


def _choices(args: argparse.Namespace) -> dict:
    """The front-end keyword arguments of ``load_robot`` from the command line."""
    lock = {}
    for item in args.lock:
        joint, _, text = item.partition("=")
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not joint.strip() or not math.isfinite(value):
            raise UsageError(f"--lock {item!r}: expected JOINT=VALUE with a finite number VALUE")
        lock[joint.strip()] = value
    xacro_args = {}
    for item in args.xacro_arg:
        argument, separator, value = item.partition(":=")
        if not separator or not XACRO_ARGUMENT.match(argument):
            raise UsageError(f"--xacro-arg {item!r}: expected NAME:=VALUE, NAME of letters, digits or _, "
                             "not a digit first")
        xacro_args[argument] = value
    return {"base": args.base, "tip": args.tip, "lock": lock, "name": args.name, "strict": args.strict,
            "xacro_args": xacro_args, "package_paths": tuple(args.package_path), "frames": args.frames,
            "floating_base": args.floating_base}


def _load(args: argparse.Namespace):
    from .frontends.robot import load_robot

    return load_robot(args.spec, **_choices(args))


def _build(args: argparse.Namespace) -> int:
    progress = ProgressBar(sys.stderr) if sys.stderr.isatty() and not args.quiet else None
    options = Options(method=args.method, regressor=args.regressor, derivatives=args.derivatives, terms=args.terms,
                      runtime=args.runtime, fast_math=args.fast_math, optimize=args.optimize)
    python = args.target != "c"
    for flag, given in (("--fast-math", args.fast_math), ("--optimize", args.optimize is not None)):
        if python and given:
            raise UsageError(f"{flag} sets how the C target is compiled; --target {args.target} compiles nothing")
    try:
        if python:  # generated straight into OUT: no compiler, no cache
            result = build_python(args.target, _load(args), Path(args.out), options, progress=progress)
            warnings = result.warnings()
        else:
            result = compile_build(_load(args), options, progress=progress, force=args.force)
            warnings = result.warnings(load_package(result.package, result.key))
    finally:
        if progress:
            progress.clear()
    for line in warnings:
        print(f"rrpgen: warning: {line}", file=sys.stderr)
    target = result.package if python else install_package(result.package, Path(args.out))
    if not args.quiet:
        print(_summary(result, target, args.timings))
    return 0


class ProgressBar:
    """A one-line progress display on a terminal: the stage, and a bar of the kernels optimized or
    the C units compiled.  It appears once the build has run for ``delay`` seconds (a timer shows
    the stage then, even in the middle of it), so that a quick or cached build prints nothing."""

    WIDTH = 24
    ITEMS = {"optimize": "kernels", "build": "C units"}

    def __init__(self, stream, delay: float = 2.0):
        self.stream, self.delay = stream, delay
        self.start = time.monotonic()
        self.state = ("start", 0, 0)
        self.shown = False
        self.lock = threading.Lock()
        self.timer = threading.Timer(delay, self._render)
        self.timer.daemon = True
        self.timer.start()

    def __call__(self, stage: str, done: int, total: int) -> None:
        self.state = (stage, done, total)
        if time.monotonic() - self.start >= self.delay:
            self._render()

    def _render(self) -> None:
        stage, done, total = self.state
        line = f"rrpgen: {stage}"
        if total:
            filled = self.WIDTH * done // total
            line += f" [{'#' * filled}{'.' * (self.WIDTH - filled)}] {done}/{total} {self.ITEMS.get(stage, '')}".rstrip()
        else:
            line += "..."
        with self.lock:
            print(f"\r\033[K{line}", end="", file=self.stream, flush=True)
            self.shown = True

    def clear(self) -> None:
        """Stop the timer and erase the line, if it was shown."""
        self.timer.cancel()
        with self.lock:
            if self.shown:
                print("\r\033[K", end="", file=self.stream, flush=True)
            self.shown = False
            self.state = ("done", 0, 0)


def _summary(result: Result, target: Path, timings: bool = False) -> str:
    spec = result.robot
    mimic = spec.chain.n - spec.n
    coupled = f" and {mimic} mimic joint{'s' * (mimic > 1)}" if mimic else ""
    coupled += f" on a floating base ({spec.chain.floating.name!r})" if spec.chain.floating else ""
    lines = [f"{spec.name}: {spec.n} joint{'s' * (spec.n != 1)} ({', '.join(spec.joint_names)}){coupled}, {spec.chain.source}"]
    lines += [f"  {note}" for note in spec.notes]
    if result.cached:
        lines.append(f"  served from the cache ({result.package.parent})")
    else:
        if timings:
            total = sum(seconds for _, seconds in result.timings)
            stages = ", ".join(f"{label} {seconds:.2f} s" for label, seconds in result.timings)
            lines.append(f"  stages: {stages}; total {total:.2f} s")
            if result.units:
                compiled, units = result.units
                lines.append(f"  C units: {compiled} of {units} compiled, {units - compiled} from the object cache")
        width = max(len(kernel.name) for kernel in result.kernels.kernels)
        lines.append(f"  {'kernel':<{width}} {'operations':>10}")
        for kernel in result.kernels.kernels:
            lines.append(f"  {kernel.name:<{width}} {kernel.ops:>10,}")
    lines.append(f"  package: {target}/  (import {target.name} with {target.parent} on sys.path)")
    return "\n".join(lines)


def _show(args: argparse.Namespace) -> int:
    from .tools.equations import base_parameters
    from .tools.show import show

    if args.plot is not None:
        return _plot(args)
    if args.q is not None:
        raise UsageError("--q is the configuration of --plot; give --plot FILE too")
    if args.base_parameters:
        if args.format != "text":
            raise UsageError("--base-parameters prints text only; leave out --format")
        print(base_parameters(_load(args)), end="")
        return 0
    _, text = show(_load(args), args.format, numeric=args.numeric, tau=args.tau, fragment=args.fragment,
                   method=args.method, simplify=args.simplify)
    print(text, end="")
    return 0


def _plot(args: argparse.Namespace) -> int:
    from .tools.plot import configuration, plot

    text = [flag for flag, given in (("--format", args.format != "text"), ("--fragment", args.fragment),
                                     ("--numeric", args.numeric), ("--tau", args.tau),
                                     ("--base-parameters", args.base_parameters)) if given]
    if text:
        raise UsageError(f"--plot draws the robot instead of printing it; leave out {', '.join(text)}")
    robot = _load(args)
    path = plot(robot, args.plot, configuration(robot, args.q, "--q"))
    print(f"wrote {path}", file=sys.stderr)
    return 0


def _new(args: argparse.Namespace) -> int:
    from .tools.new import default_name, starter_spec, write_spec

    text = starter_spec(args.joints, args.convention, args.name or default_name(args.out))
    if args.out is None:
        print(text, end="")
    else:
        path = write_spec(text, args.out, force=args.force)
        print(f"wrote {path}; replace its placeholder values, then: rrpgen build {path}", file=sys.stderr)
    return 0


def _check(args: argparse.Namespace) -> int:
    from .tools.check import check, report

    robot = _load(args)
    findings = check(robot, states=max(2, args.states))
    print(report(robot, findings))
    return 0 if all(f.ok for f in findings) else 1
