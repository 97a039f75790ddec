"""rrpgen's C kernels against Pinocchio native and Pinocchio + CppADCodeGen, in C++.

For one URDF arm (default ``examples/panda.urdf`` to ``panda_hand``, the fingers locked at 0) it
generates rrpgen's C (``derivatives=True``) and compiles ``bench.cpp`` into one generator program a
kernel, which traces Pinocchio's algorithm and has CppADCodeGen write and compile its library, the
way Pinocchio's ``CodeGenBase`` does, and into the timing program, which runs Pinocchio natively,
the code-generated libraries and rrpgen's C.  It prints, per kernel (M, C, g, inverse and forward
dynamics, M⁻¹, the derivatives of both dynamics, the frame Jacobian in LOCAL_WORLD_ALIGNED), the
time of one call of each and the ratios.  Both read a copy of the URDF without the joints'
damping and friction, which Pinocchio's algorithms leave out.  The three are compared at 20 states
before timing (the largest absolute difference from Pinocchio native is in the table).  Every C
and C++ file is compiled with ``--flags`` (default ``-O3 -march=native``); rrpgen's C adds its own
build's flags (ISO C99, no SLP vectorizer).  Times are medians of 15 rounds, each round a loop over
the states of each of the three in turn.

The headers and libraries come from PyPI wheels: ``pip install pin cmeel-eigen cmeel-cppad
cmeel-cppadcodegen`` (all in ``pip install '.[bench]'``).  Without them, or without a C++ compiler,
it says what is missing and exits 0.  The first run compiles the programs (Pinocchio's templates
over CppAD's types: about 18 minutes on a 2-core machine, 7 to 9 with ``--quick``); they are kept in
``--work`` and reused while their inputs are the same.

Run from the repository root::

    python benchmarks/vs_codegen/run.py                   # the Panda, every kernel
    python benchmarks/vs_codegen/run.py --quick           # M and g only, a few states
    python benchmarks/vs_codegen/run.py --urdf examples/ur5.urdf --tip tool0
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from xml.etree import ElementTree

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE.parent))

from arms import table  # noqa: E402

DEFINES = ("BOOST_MPL_LIMIT_LIST_SIZE=30", "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
           "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "BOOST_FUSION_INVOKE_MAX_ARITY=12")
"""What Pinocchio's CMake package asks of its users (``pinocchioTargets.cmake``), less its template
instantiation: the algorithms are compiled here, with ``--flags``, as the generated code is."""

NEEDED = {
    "Eigen (cmeel-eigen)": "include/eigen3/Eigen/Core",
    "CppAD (cmeel-cppad)": "include/cppad/cppad.hpp",
    "CppADCodeGen (cmeel-cppadcodegen)": "include/cppad/cg.hpp",
    "Pinocchio's codegen headers (pin)": "include/pinocchio/codegen/cppadcg.hpp",
    "Boost.Serialization (cmeel-boost)": "lib/libboost_serialization.so",
    "CppAD's library (cmeel-cppad)": "lib/libcppad_lib.so",
}


def cmeel_prefix() -> Path | None:
    """The folder the cmeel wheels install into (``site-packages/cmeel.prefix``), if any."""
    for entry in sys.path:
        candidate = Path(entry) / "cmeel.prefix"
        if candidate.is_dir():
            return candidate
    return None


def missing(prefix: Path | None) -> list[str]:
    """What this machine lacks to build the benchmark."""
    lacking = [tool for tool in ("gcc", "g++") if shutil.which(tool) is None]
    if prefix is None:
        return [*lacking, "the cmeel wheels (pip install pin cmeel-eigen cmeel-cppad cmeel-cppadcodegen)"]
    return [*lacking, *(what for what, path in NEEDED.items() if not (prefix / path).exists())]


def without_friction(urdf: Path, work: Path) -> Path:
    """A copy of ``urdf`` in ``work`` without its joints' ``<dynamics>`` (damping and friction, which
    rrpgen adds to τ and Pinocchio's algorithms leave out), so that both compute the same."""
    tree = ElementTree.parse(urdf)
    for joint in tree.getroot().iter("joint"):
        for element in joint.findall("dynamics"):
            joint.remove(element)
    copy = work / "robot.urdf"
    tree.write(copy)
    return copy


def rrpgen_sources(urdf: Path, tip: str, work: Path) -> tuple[int, list[str]]:
    """Write rrpgen's C for ``urdf`` up to ``tip`` (``robot.h``, ``robot.c``) into ``work``, and
    Pinocchio's model of the same URDF, the joints off that chain locked at 0, as ``model.txt``;
    return the chain's number of joints and the joints locked."""
    from rrpgen.compiler import Options, generate
    from rrpgen.frontends.robot import load_robot

    robot = load_robot(urdf, tip=tip, name="robot")
    kernels, sources = generate(robot, Options(derivatives=True))
    for filename in ("robot.h", "robot.c"):
        (work / filename).write_text(sources.files[filename], encoding="utf-8")
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf))
    locked = [name for name in model.names[1:] if name not in kernels.joint_names]
    reduced = pin.buildReducedModel(model, [model.getJointId(name) for name in locked], pin.neutral(model))
    reduced.saveToText(str(work / "model.txt"))
    return kernels.n, locked


KERNELS = 9
"""How many kernels ``bench.cpp`` defines (its ``add`` calls in ``main``); ``--quick`` runs M and g, the first and third."""


def compile_programs(prefix: Path, work: Path, flags: list[str], kernels: list[int]) -> tuple[list[Path], Path]:
    """Compile ``bench.cpp`` into ``work/generate<k>`` for each of ``kernels`` (``-DGENERATE``, at -O0: they
    run once) and ``work/bench`` (with ``flags``, linked with rrpgen's C compiled with ``flags`` and its
    build's own), as many at once as there are cores.  Each is reused while its inputs are the same."""
    from rrpgen.backends.c.build import COMPILE_FLAGS

    common = ["-std=c++17", "-w", *(f"-D{d}" for d in DEFINES), f"-I{prefix / 'include'}",
              f"-I{prefix / 'include' / 'eigen3'}", f"-I{work}", str(HERE / "bench.cpp")]
    libraries = [f"-L{prefix / 'lib'}", f"-Wl,-rpath,{prefix / 'lib'}", "-lboost_serialization", "-lcppad_lib", "-ldl",
                 "-lm"]
    commands = {work / f"generate{k}": [["g++", "-O0", "-DGENERATE", f"-DSELECTED={1 << k}u", *common, *libraries,
                                         "-o", str(work / f"generate{k}")]] for k in kernels}
    bench = work / "bench"
    commands[bench] = [["gcc", *flags, *COMPILE_FLAGS, "-c", str(work / "robot.c"), "-o", str(work / "robot.o")],
                       ["g++", *flags, "-DNDEBUG", *common, str(work / "robot.o"), *libraries, "-o", str(bench)]]
    stale = {}
    for program, steps in commands.items():
        digest = hashlib.sha256((HERE / "bench.cpp").read_bytes())
        parts = [token for step in steps for token in step] + [(work / "robot.c").read_text()] * (program == bench)
        for part in parts:
            digest.update(part.encode() + b"\0")
        stamp = program.with_suffix(".sha256")
        if not (program.exists() and stamp.exists() and stamp.read_text() == digest.hexdigest()):
            stale[program] = digest.hexdigest()
    if stale:
        print(f"compiling {len(stale)} programs (Pinocchio's templates: minutes)", file=sys.stderr)

        def compile_one(program: Path) -> Path:
            start = time.perf_counter()
            for step in commands[program]:
                run(step)
            print(f"  {program.name}: {time.perf_counter() - start:.0f} s", file=sys.stderr)
            return program

        with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
            for program in pool.map(compile_one, stale):
                program.with_suffix(".sha256").write_text(stale[program])
    return [work / f"generate{k}" for k in kernels], bench


def run(command: list[str]) -> None:
    """Run a compiler; on failure, print its last lines and exit 1."""
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{shlex.join(command[:2])} ... failed:\n{(done.stdout + done.stderr)[-3000:]}")


def execute(program: Path, arguments: list[str], folder: Path) -> subprocess.CompletedProcess:
    """Run one of the programs in ``folder`` (CppADCodeGen's temporary files go there); on failure,
    print its last lines and exit 1."""
    folder.mkdir(exist_ok=True)
    done = subprocess.run([str(program), *arguments], capture_output=True, text=True, cwd=folder)
    if done.returncode != 0:
        sys.exit(f"{program.name} failed:\n{(done.stdout + done.stderr)[-3000:]}")
    return done


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--urdf", type=Path, default=ROOT / "examples" / "panda.urdf")
    parser.add_argument("--tip", default="panda_hand", help="the chain's last link, also the Jacobian's frame")
    parser.add_argument("--flags", default="-O3 -march=native", help="compiler flags of every C and C++ file")
    parser.add_argument("--states", type=int, default=100, help="random states each timing loop runs over")
    parser.add_argument("--work", type=Path, default=ROOT / "benchmarks" / "results" / "vs_codegen",
                        help="build folder, reused by the next run")
    parser.add_argument("--quick", action="store_true", help="M and g only, over 10 states")
    args = parser.parse_args()

    prefix = cmeel_prefix()
    lacking = missing(prefix)
    if lacking:
        print(f"vs_codegen: cannot build without {', '.join(lacking)}; nothing timed")
        return
    work = args.work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    flags = shlex.split(args.flags)
    from rrpgen.errors import RrpgenError

    try:
        n, locked = rrpgen_sources(without_friction(args.urdf.resolve(), work), args.tip, work)
    except (OSError, ElementTree.ParseError, RrpgenError) as error:
        sys.exit(f"vs_codegen: {args.urdf}: {error}")
    kernels = [0, 2] if args.quick else list(range(KERNELS))
    generators, bench = compile_programs(prefix, work, flags, kernels)
    states = 10 if args.quick else args.states
    arguments = [str(work / "model.txt"), args.tip, str(work), shutil.which("gcc"), " ".join(flags), str(states),
                 ",".join(map(str, kernels))]
    print("CppADCodeGen: generating and compiling each kernel's library", file=sys.stderr)
    with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        list(pool.map(lambda program: execute(program, arguments, work / f"{program.name}.tmp"), generators))
    done = execute(bench, arguments, work)
    rows = []
    for line in done.stdout.splitlines():
        if line.startswith("kernel\t"):
            _, name, native, codegen, ours, codegen_error, our_error = line.split("\t")
            native, codegen, ours = (float(x) * 1e6 for x in (native, codegen, ours))
            rows.append([name, f"{native:.3f}", f"{codegen:.3f}", f"{ours:.3f}", f"{ours / codegen:.2f}",
                         f"{ours / native:.2f}", codegen_error, our_error])
    compiler = subprocess.run(["g++", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"{args.urdf.name} to {args.tip}: n = {n}, locked at 0: {', '.join(locked) or 'none'}; one call of one state, "
          f"µs, medians of 15 interleaved rounds over {states} states")
    print(f"{datetime.date.today()}, {platform.processor() or platform.machine()} ({cpu_name()}), {compiler}, "
          f"flags {args.flags}\n")
    print(table(["kernel", "Pinocchio native", "Pinocchio + CppADCodeGen", "rrpgen C", "rrpgen / codegen",
                 "rrpgen / native", "max |codegen − native|", "max |rrpgen − native|"], rows))


def cpu_name() -> str:
    """The processor's model name, from /proc/cpuinfo where there is one."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


if __name__ == "__main__":
    main()
