"""The SIMD batch (issue 11, part 1): every ``*_batch`` function of the extension evaluates its states
several at a time in vector lanes, with its own vector sin and cos; single calls stay the scalar
kernels of the portable library.

A batch must match single calls to 1e-13 relative for every kernel (the error of a state: the
largest difference over its entries, divided by max(1, largest entry of the single call); for the
kernels that apply M^-1, forward dynamics and its derivatives and M^-1 itself, the residual M
(batch - single) instead, relative to tau for forward dynamics and to M single for the others,
since M's conditioning magnifies a one-ulp difference of sin/cos in the result itself).  States
the vector path does not take (an input that is not finite, a sin/cos argument beyond its bound)
and the count % lanes states of the tail are the scalar kernel's, bit for bit; so are batches
split over threads against one thread.  Also: the accuracy of the vector sin/cos in ulps, the
generated C with the SIMD path on for each instruction set this machine runs (strict C99, no
warnings, every lane loop vectorized), and under AddressSanitizer and UBSan.
"""

from __future__ import annotations

import ctypes
import inspect
import os
import platform
import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from support import BATCH, ROOT, lanes, random_arm

import rrpgen
from rrpgen.compiler import Options, generate
from rrpgen.frontends.robot import load_robot
from rrpgen.testing import random_tree_urdf

pytestmark = pytest.mark.slow  # compilers, sanitizers and every instruction set

GCC = shutil.which("gcc")
TOLERANCE = 1e-13
BOUND = 65536.0  # RRPGEN_TRIG_BOUND
M_INVERSE = {"forward_dynamics", "forward_dynamics_derivatives", "mass_matrix_inverse"}
COUNTS = (1, 7, 8, 9, 47, 100)  # below, at and around a block of 8 lanes (4 and 2 divide 8)


# Three joints, the second twisted by a runtime angle and the first offset by one: runtime
# parameters inside sin/cos arguments.
ANGLES = """\
name: simd_angles
convention: standard
gravity: [0.3, -0.2, -9.8]
parameters:
  tilt: 0.7
  offset: 0.2
  m2: 1.7
links:
  - name: q1
    joint: revolute
    a: 0.1
    alpha: 90 deg
    d: 0.3
    theta: offset
    mass: 2.0
    com: [0.01, -0.05, 0.02]
    inertia: {xx: 0.02, yy: 0.018, zz: 0.011, xy: 0.001}
  - name: q2
    joint: revolute
    a: 0.4
    alpha: tilt
    d: 0.05
    theta: 0
    mass: m2
    com: [-0.2, 0.01, 0.0]
    inertia: {xx: 0.004, yy: 0.03, zz: 0.03, yz: 0.001}
  - name: q3
    joint: prismatic
    a: 0.02
    alpha: 0
    d: 0.1
    theta: 0.3
    mass: 0.8
    com: [0.0, 0.0, -0.1]
    inertia: {xx: 0.006, yy: 0.006, zz: 0.0005}
"""


def write(tmp_path_factory, name: str, text: str, suffix: str = ".yaml") -> Path:
    path = tmp_path_factory.mktemp(name) / f"{name}{suffix}"
    path.write_text(text)
    return path


ARMS = ["rrp", "panda", "random6", "angles", "derivatives"]


@pytest.fixture(scope="module")
def modules(tmp_path_factory) -> dict:
    """The builds under test, by id, at -O2 (an -O0 build has no SIMD batch): example arms, a random
    standard-DH arm with prismatic joints, runtime parameters inside sin/cos arguments, the
    derivative kernels and terms, and a random tree of 14 joints (one frame: a shorter build)."""
    random6 = write(tmp_path_factory, "arm61", random_arm(61, 6, "standard", "RPRRPR"))
    angles = write(tmp_path_factory, "simd_angles", ANGLES)
    return {
        "rrp": rrpgen.build(ROOT / "examples" / "rrp.yaml", optimize=2),
        "panda": rrpgen.build(ROOT / "examples" / "panda.yaml", optimize=2),
        "random6": rrpgen.build(random6, optimize=2),
        "angles": rrpgen.build(angles, runtime=["tilt", "offset", "m2"], optimize=2),
        "derivatives": rrpgen.build(write(tmp_path_factory, "arm62", random_arm(62, 3, "modified", "RPR")),
                                    derivatives=True, terms=True, optimize=2),
        "tree": rrpgen.build(write(tmp_path_factory, "tree14", random_tree_urdf(1, 14), ".urdf"), frames=["l10"],
                             optimize=2),
    }


def kernels(module) -> dict[str, tuple[str, ...]]:
    """Every kernel of ``module`` and the state arrays it takes."""
    found = {}
    for name in module.__all__:
        function = getattr(module, name)
        if not callable(function) or name in ("base_parameters",):
            continue
        inputs = tuple(p for p in inspect.signature(function).parameters if p not in ("out", "threads", "params"))
        found[name] = inputs
    return found


def states(module, count: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    n = module.n
    data = {"q": rng.uniform(-np.pi, np.pi, (count, n)), "qd": rng.uniform(-2, 2, (count, n)),
            "qdd": rng.uniform(-5, 5, (count, n)), "tau": rng.uniform(-20, 20, (count, n))}
    return data


def flat(result, count: int | None) -> np.ndarray:
    """A kernel's result as one float64 array per state: (count, size), or (size,) for one state."""
    parts = result if isinstance(result, tuple) else (result,)
    if count is None:
        return np.concatenate([np.ravel(np.asarray(p, dtype=float)) for p in parts])
    return np.concatenate([np.asarray(p, dtype=float).reshape(count, -1) for p in parts], axis=1)


def call(module, name, inputs, data, rows=slice(None), params=None, **options):
    args = [data[label][rows] for label in inputs]
    extra = {} if params is None else {"params": params if params.ndim == 1 else params[rows]}
    return getattr(module, name)(*args, **extra, **options)


def singles(module, name, inputs, data, params=None) -> np.ndarray:
    count = len(data["q"])
    return np.array([flat(call(module, name, inputs, data, k, params), None) for k in range(count)])


def errors(module, name, data, batch, single, params=None) -> np.ndarray:
    """Per state, the error of ``batch`` against ``single`` by the issue's criterion."""
    count = len(batch)
    difference = batch - single
    if name not in M_INVERSE:
        scale = np.maximum(1.0, np.max(np.abs(single), axis=1))
        return np.max(np.abs(difference), axis=1) / scale
    n = module.n
    mass = np.array([call(module, "M", ("q",), data, k, params) for k in range(count)])
    residual = np.einsum("kij,kjm->kim", mass, difference.reshape(count, n, -1))
    if name == "forward_dynamics":
        scale = np.maximum(1.0, np.max(np.abs(data["tau"]), axis=1))
    else:
        scale = np.maximum(1.0, np.max(np.abs(np.einsum("kij,kjm->kim", mass, single.reshape(count, n, -1))), axis=(1, 2)))
    return np.max(np.abs(residual), axis=(1, 2)) / scale


def parameter_sets(module, count: int, seed: int) -> list:
    """None for a build without runtime parameters; else one set shared and one set per state."""
    if not module.parameter_names:
        return [None]
    rng = np.random.default_rng(seed)
    return [np.array(module.parameter_values),
            module.parameter_values * rng.uniform(0.5, 1.5, (count, len(module.parameter_names)))]


@pytest.mark.parametrize("arm", ARMS)
def test_batches_match_single_calls_to_1e13(modules, arm):
    module = modules[arm]
    for count in COUNTS:
        data = states(module, count, seed=count)
        for params in parameter_sets(module, count, seed=count):
            for name, inputs in kernels(module).items():
                batch = flat(call(module, name, inputs, data, params=params, threads=1), count)
                single = singles(module, name, inputs, data, params)
                error = errors(module, name, data, batch, single, params)
                assert error.max() < TOLERANCE, f"{arm}.{name}, {count} states: error {error.max():.2e}"
                tail = count % lanes(Path(module.__file__).parent)
                if tail:
                    np.testing.assert_array_equal(batch[count - tail:], single[count - tail:],
                                                  err_msg=f"{arm}.{name}: the tail is not the scalar kernel's")


def reads(module, name, inputs, data, params, row, column) -> bool:
    """Whether kernel ``name`` at state ``row`` depends on q[column] (joint 1 is revolute: through sin/cos)."""
    moved = {k: v[row:row + 1].copy() for k, v in data.items()}
    moved["q"][0, column] = 0.5
    rows = params if params is None or params.ndim == 1 else params[row:row + 1]
    return not np.array_equal(singles(module, name, inputs, moved, rows),
                              singles(module, name, inputs, {k: v[row:row + 1] for k, v in data.items()}, rows))


@pytest.mark.parametrize("arm", ARMS)
def test_huge_angles_and_non_finite_states_are_the_scalar_kernels(modules, arm):
    """States with q = 1e6, q = -1e5, NaN, inf or -inf in any input, mixed among ordinary ones in
    the same blocks: exactly the scalar kernel's results where the kernel reads that input (joint 1 is
    revolute in every arm here, so a kernel that depends on its angle takes sin/cos of it, beyond the
    vector sin/cos's bound); the other states within 1e-13."""
    module = modules[arm]
    count = 64
    data = states(module, count, seed=7)
    special = {3: ("q", 0, 1e6), 5: ("q", 0, -1e5), 17: ("q", 1, np.nan), 18: ("qd", 0, np.inf),
               33: ("tau", -1, -np.inf), 34: ("qdd", 1, np.nan), 50: ("q", 0, BOUND * 1.5), 63: ("qd", -1, np.nan)}
    for row, (label, column, value) in special.items():
        data[label][row, column] = value
    for params in parameter_sets(module, count, seed=8):
        if params is not None and params.ndim == 2:
            params[40, 0] = np.nan
        for name, inputs in kernels(module).items():
            batch = flat(call(module, name, inputs, data, params=params, threads=1), count)
            single = singles(module, name, inputs, data, params)
            touched = [row for row, (label, column, value) in special.items()
                       if label in inputs and (not np.isfinite(value) or reads(module, name, inputs, data, params, row, column))]
            touched += [40] if params is not None and params.ndim == 2 else []
            for row in touched:
                np.testing.assert_array_equal(batch[row], single[row], err_msg=f"{arm}.{name}, state {row}")
            ordinary = np.setdiff1d(np.arange(count), touched)
            error = errors(module, name, {k: v[ordinary] for k, v in data.items()}, batch[ordinary], single[ordinary],
                           params if params is None or params.ndim == 1 else params[ordinary])
            assert error.max() < TOLERANCE, f"{arm}.{name}: error {error.max():.2e}"


@pytest.mark.parametrize("arm", ["panda", "angles", "derivatives"])
def test_threads_give_the_one_thread_batch_bit_for_bit(modules, arm):
    """A batch split over threads starts each part on a block boundary: the same blocks, the same bits."""
    module = modules[arm]
    count = 3 * 2048 + 7
    data = states(module, count, seed=11)
    data["q"][2500, 0] = np.nan
    for params in parameter_sets(module, count, seed=12):
        for name, inputs in kernels(module).items():
            one = flat(call(module, name, inputs, data, params=params, threads=1), count)
            for threads in (2, 3):
                several = flat(call(module, name, inputs, data, params=params, threads=threads), count)
                np.testing.assert_array_equal(several, one, err_msg=f"{arm}.{name}, threads={threads}")
            rows = [0, 2047, 2048, 2499, 2501, 4100, count - 1]
            single = singles(module, name, inputs, {k: v[rows] for k, v in data.items()},
                             params if params is None or params.ndim == 1 else params[rows])
            assert errors(module, name, {k: v[rows] for k, v in data.items()}, one[rows], single,
                          params if params is None or params.ndim == 1 else params[rows]).max() < TOLERANCE


STREAM_BYTES = 1 << 20  # RRPGEN_STREAM_BYTES


@pytest.mark.parametrize("arm", ["panda", "derivatives", "tree"])
def test_a_batch_written_past_the_caches_is_the_cached_batch_bit_for_bit(modules, arm):
    """A batch whose output exceeds RRPGEN_STREAM_BYTES leaves its blocks by non-temporal stores,
    straight from the transposed tiles where a state has a multiple of 4 entries (aligned to lines
    for a multiple of 8: forward kinematics, link poses), else through a stage of 64 entries a
    state: into a new array and into out= at each of the eight 8-byte offsets from a cache line, it
    equals the same states in batches of 64, whose output stays in the caches, bit for bit
    (kernels of 1 to 196 entries a state: part lines at both ends of a state's results, lines split
    between two chunks of the stage, and the tree's M of 196 entries, whose runs of structural
    zeros fill whole tiles)."""
    module = modules[arm]
    if arm == "tree":
        M = module.M(states(module, 1, seed=13)["q"][0]).ravel()
        zeros = max(len(run) for run in "".join("0" if x == 0 else "1" for x in M).split("1"))
        assert M.size % 8 == 4 and zeros >= 11  # a whole tile of zeros wherever a state's 32-byte boundary falls
    for name, inputs in kernels(module).items():
        size = flat(call(module, name, inputs, states(module, 1, seed=13)), 1).shape[1]
        count = (STREAM_BYTES // (8 * size) // 64 + 2) * 64
        data = states(module, count, seed=14)
        data["q"][70, 0] = np.nan  # a state of the scalar kernel inside a streamed block
        cached = np.concatenate([flat(call(module, name, inputs, data, slice(k, k + 64), threads=1), 64)
                                 for k in range(0, count, 64)])
        streamed = call(module, name, inputs, data, threads=1)
        np.testing.assert_array_equal(flat(streamed, count), cached, err_msg=f"{arm}.{name}")
        if isinstance(streamed, tuple):
            continue
        memory = np.empty(count * size + 16)
        start = -(memory.ctypes.data // 8) % 8  # the first double on a 64-byte boundary
        for offset in range(8):
            out = memory[start + offset:start + offset + count * size].reshape(streamed.shape)
            out.fill(np.pi)
            call(module, name, inputs, data, threads=1, out=out)
            np.testing.assert_array_equal(out.reshape(count, -1), cached, err_msg=f"{arm}.{name}, offset {offset}")


# ---------------------------------------------------------------------------------------------
# The generated C on its own, SIMD path on.

X86 = platform.machine() in ("x86_64", "AMD64")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-DRRPGEN_SIMD", "-fopenmp-simd"]


def instruction_sets() -> list[tuple[str, list[str]]]:
    """(label, flags) for each instruction set the compiler targets and this machine runs."""
    sets = [("native", ["-march=native"])]
    if X86:
        flags = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
        if " avx2" in flags:
            sets.append(("avx2", ["-march=haswell"]))
        sets.append(("sse2", ["-march=x86-64"]))
    return sets


def compiler_takes(flags: list[str]) -> bool:
    probe = subprocess.run([GCC, *flags, "-x", "c", "-c", "-o", "/dev/null", "-"], input="int x;\n",
                           capture_output=True, text=True)
    return probe.returncode == 0


def lane_loops(simd: Path, report: str) -> tuple[list[int], list[int]]:
    """The lines of ``simd``'s lane loops (``#pragma omp simd``), and those of them that gcc's
    ``-fopt-info-vec`` ``report`` does not say it vectorized."""
    pragmas = [k + 1 for k, line in enumerate(simd.read_text().splitlines()) if line.strip() == "#pragma omp simd"]
    vectorized = [int(m.group(1)) for m in re.finditer(rf"{re.escape(simd.name)}:(\d+):\d+: optimized: loop vectorized",
                                                       report)]
    return pragmas, [line for line in pragmas if not any(line < found <= line + 3 for found in vectorized)]


@pytest.fixture(scope="module")
def panda_sources(modules, tmp_path_factory) -> Path:
    """The C of the Panda's module (its package keeps the sources it compiled), in a folder of its own."""
    folder = tmp_path_factory.mktemp("panda_c")
    for filename in ("panda.h", "panda.c", "panda_simd.c"):
        shutil.copy(Path(modules["panda"].__file__).parent / filename, folder / filename)
    return folder


@pytest.mark.skipif(GCC is None, reason="gcc is not installed")
@pytest.mark.parametrize("label, flags", instruction_sets())
def test_the_c_library_with_simd_for_each_instruction_set(label, flags, modules, panda_sources, tmp_path):
    """Strict C99 without a warning, every lane loop vectorized (gcc's report), and the batch equal
    to the module's single calls within 1e-13; with RRPGEN_STREAM_BYTES=0 every batch streams its
    output past the caches, into out at each 8-byte offset from a cache line, the same bits as the
    default build's.  On the machine's own instruction set (on the others these macros pick the same
    code) also: with RRPGEN_W=16 and RRPGEN_SIMD_STACK=20000 the larger kernels take half as many
    lanes (link_poses, 207 doubles a lane), the same again; with RRPGEN_SIMD_STACK=0 every block keeps
    its buffers in thread-local storage, the same again, on three threads at once as on one; with
    RRPGEN_SIMD_THREAD=0 too every kernel keeps the scalar loop and a batch is the single calls bit
    for bit."""
    if not compiler_takes(["-fopenmp-simd", *flags]):
        pytest.skip(f"gcc does not take {flags}")
    source, simd = panda_sources / "panda.c", panda_sources / "panda_simd.c"
    library, scalar = tmp_path / "libpanda.so", tmp_path / "panda.o"  # panda.c reads no lane macro: compiled once

    def with_batches(path: Path, options: list[str], report: bool = False) -> subprocess.CompletedProcess:
        """Compile panda_simd.c with ``options`` and link it with panda.o into ``path``."""
        batches = path.with_suffix(".o")
        built = subprocess.run([GCC, *STRICT, *flags, *options, *["-fopt-info-vec-optimized"] * report, "-fPIC", "-c",
                                "-o", str(batches), str(simd)], capture_output=True, text=True)
        if built.returncode == 0:
            subprocess.run([GCC, "-shared", "-o", str(path), str(scalar), str(batches), "-lm"], check=True)
        return built

    compiled = subprocess.run([GCC, *STRICT, *flags, "-fPIC", "-c", "-o", str(scalar), str(source)],
                              capture_output=True, text=True)
    assert compiled.returncode == 0 and not compiled.stderr, compiled.stderr[-3000:]
    built = with_batches(library, [], report=True)
    report = [line for line in built.stderr.splitlines() if "optimized:" not in line]
    assert built.returncode == 0 and not report, built.stderr[-3000:]
    pragmas, missed = lane_loops(simd, built.stderr)
    assert len(pragmas) == len(kernels(modules["panda"])) and not missed, f"lane loops not vectorized at lines {missed}"
    halved, threaded, plain, streamed = (tmp_path / f"libpanda_{label}.so" for label in ("halved", "threaded", "scalar",
                                                                                        "streamed"))
    variants = ((halved, ["-DRRPGEN_W=16", "-DRRPGEN_SIMD_STACK=20000"]), (threaded, ["-DRRPGEN_SIMD_STACK=0"]),
                (plain, ["-DRRPGEN_SIMD_STACK=0", "-DRRPGEN_SIMD_THREAD=0"]))
    variants = variants if label == "native" else ()
    for path, options in (*variants, (streamed, ["-DRRPGEN_STREAM_BYTES=0"])):
        built = with_batches(path, options)
        assert built.returncode == 0, built.stderr[-3000:]
    text = simd.read_text()
    assert "#define PANDA_LINK_POSES_LANES (RRPGEN_W / 2)" in text and "#define PANDA_M_LANES RRPGEN_W" in text
    assert "#define PANDA_M_BUFFERS static RRPGEN_THREAD_LOCAL" in text

    module = modules["panda"]
    count = 103
    data = states(module, count, seed=3)
    data["q"][20, 3] = 1e6
    data["qd"][21, 1] = np.nan
    pointer = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    batches = {}
    for path, exact in ((library, False), *((path, path == plain) for path, _ in variants)):
        lib = ctypes.CDLL(str(path))
        for name, inputs in kernels(module).items():
            single = singles(module, name, inputs, data)
            batch = np.empty_like(single)
            getattr(lib, f"panda_{name}_batch")(ctypes.c_size_t(count), *(pointer(np.ascontiguousarray(data[i]))
                                                                          for i in inputs), pointer(batch))
            batches.setdefault(name, batch)
            if path == threaded:  # three threads at once, each on its own third (ctypes lets go of the GIL)
                parts = np.empty_like(single)
                bounds = [0, 32, 72, count]
                with ThreadPoolExecutor(3) as pool:
                    list(pool.map(lambda k: getattr(lib, f"panda_{name}_batch")(
                        ctypes.c_size_t(bounds[k + 1] - bounds[k]),
                        *(pointer(np.ascontiguousarray(data[i][bounds[k]:bounds[k + 1]])) for i in inputs),
                        pointer(parts[bounds[k]:bounds[k + 1]])), range(3)))
                np.testing.assert_array_equal(parts, batch, err_msg=f"{label} {name} on three threads")
            if exact:
                np.testing.assert_array_equal(batch, single, err_msg=f"{label} {name} without SIMD blocks")
                continue
            for row in (20, 21):
                if (row == 20 and "q" in inputs) or (row == 21 and "qd" in inputs):
                    np.testing.assert_array_equal(batch[row], single[row], err_msg=f"{label} {name} state {row}")
            error = errors(module, name, data, batch, single)
            assert error[np.isfinite(error)].max() < TOLERANCE, f"{label} {name}: {error.max():.2e}"
    lib = ctypes.CDLL(str(streamed))  # every batch past the caches, out at each 8-byte offset from a line
    for name, inputs in kernels(module).items():
        memory = np.empty(batches[name].size + 16)
        start = -(memory.ctypes.data // 8) % 8
        for offset in range(8):
            out = memory[start + offset:start + offset + batches[name].size].reshape(batches[name].shape)
            getattr(lib, f"panda_{name}_batch")(ctypes.c_size_t(count), *(pointer(np.ascontiguousarray(data[i]))
                                                                          for i in inputs), pointer(out))
            np.testing.assert_array_equal(out, batches[name], err_msg=f"{label} {name} streamed, offset {offset}")


@pytest.mark.skipif(GCC is None, reason="gcc is not installed")
def test_the_build_vectorizes_lane_loops_of_more_than_a_thousand_references(tmp_path):
    """A section of a long kernel's SIMD block (here a 12-joint arm's C by Newton-Euler's columns, in
    sections) reads and writes more slots than gcc's default bound on a loop it vectorizes (1,000
    references); with the flags a build compiles with, every lane loop is vectorized all the same."""
    from rrpgen.backends.c.build import VECTORIZER_FLAGS, compile_flags

    if not compiler_takes(list(VECTORIZER_FLAGS)):
        pytest.skip(f"gcc does not take {VECTORIZER_FLAGS}")
    path = tmp_path / "arm12.yaml"
    path.write_text(random_arm(3, 12, "standard"))
    _, sources = generate(load_robot(path), Options(coriolis="columns"))
    for filename, text in sources.files.items():
        (tmp_path / filename).write_text(text)
    simd = next(tmp_path / filename for filename in sources.files if filename.endswith("_simd.c"))
    loops = re.findall(r"#pragma omp simd\n(.*?)\n    \}\n", simd.read_text(), re.S)
    assert max(body.count("[l]") for body in loops) > 1000
    flags = compile_flags(2, False)
    assert set(VECTORIZER_FLAGS) <= set(flags)
    built = subprocess.run([GCC, *flags, "-fopt-info-vec-optimized", "-c", "-o", os.devnull, simd.name],
                           capture_output=True, text=True, cwd=tmp_path)
    assert built.returncode == 0, built.stderr[-3000:]
    pragmas, missed = lane_loops(simd, built.stderr)
    assert pragmas and not missed, f"lane loops not vectorized at lines {missed}"


# ---------------------------------------------------------------------------------------------
# sin and cos of the SIMD path.

ULP_HARNESS = r"""
#include "rrp_simd.c"

void vector_sincos(size_t count, const double *x, double *s, double *c)
{
    size_t k;
#pragma omp simd
    for (k = 0; k < count; ++k) {
        s[k] = rrpgen_sin(x[k]);
        c[k] = rrpgen_cos(x[k]);
    }
}

void libm_sincos(size_t count, const double *x, double *s, double *c)
{
    size_t k;
    for (k = 0; k < count; ++k) {
        s[k] = sin(x[k]);
        c[k] = cos(x[k]);
    }
}
"""


def ulps(value: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.abs(value - reference) / np.spacing(np.abs(reference))


@pytest.mark.skipif(GCC is None, reason="gcc is not installed")
def test_vector_sin_and_cos_are_within_one_ulp(tmp_path):
    """rrpgen_sin and rrpgen_cos, vectorized, against libm over random arguments up to the bound
    (uniform and log-uniform, and the doubles next to multiples of pi/2), and against 200-bit
    mpmath at the worst of them and at random ones: at most 1 ulp from libm and from the truth."""
    mpmath = pytest.importorskip("mpmath")
    _, sources = generate(load_robot(ROOT / "examples" / "rrp.yaml"))
    for filename in ("rrp.h", "rrp.c", "rrp_simd.c"):
        (tmp_path / filename).write_text(sources.files[filename])
    (tmp_path / "ulp.c").write_text(ULP_HARNESS)
    library = tmp_path / "libulp.so"
    subprocess.run([GCC, "-O2", "-std=c99", "-march=native", "-fopenmp-simd", "-DRRPGEN_SIMD", "-shared", "-fPIC",
                    "-I", str(tmp_path), "-o", str(library), str(tmp_path / "ulp.c"), str(tmp_path / "rrp.c"), "-lm"],
                   check=True)
    lib = ctypes.CDLL(str(library))
    rng = np.random.default_rng(2024)
    multiples = np.arange(-41000, 41001) * (np.pi / 2)
    x = np.concatenate([rng.uniform(-np.pi, np.pi, 400_000), rng.uniform(-BOUND, BOUND, 400_000),
                        np.exp(rng.uniform(np.log(1e-300), np.log(BOUND), 200_000)) * rng.choice([-1, 1], 200_000),
                        multiples, np.nextafter(multiples, np.inf), np.nextafter(multiples, -np.inf),
                        [0.0, -0.0, 5e-324, BOUND, -BOUND]])
    pointer = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    out = {}
    for which in ("vector", "libm"):
        s, c = np.empty_like(x), np.empty_like(x)
        getattr(lib, f"{which}_sincos")(ctypes.c_size_t(len(x)), pointer(x), pointer(s), pointer(c))
        out[which] = (s, c)
    for k, label in enumerate(("sin", "cos")):
        mine, libm = out["vector"][k], out["libm"][k]
        assert ulps(mine, libm).max() <= 1.0, f"{label}: {ulps(mine, libm).max()} ulp from libm"
        assert np.array_equal(np.signbit(mine[mine == 0]), np.signbit(libm[mine == 0]))
        worst = np.argsort(-ulps(mine, libm))[:100]
        sample = np.concatenate([worst, rng.choice(len(x), 200, replace=False)])
        mpmath.mp.prec = 200
        function = mpmath.sin if label == "sin" else mpmath.cos
        truth = np.array([float(function(mpmath.mpf(float(x[i])))) for i in sample])
        exact = [function(mpmath.mpf(float(x[i]))) for i in sample]
        error = max(float(abs(mpmath.mpf(float(mine[i])) - t)) / np.spacing(abs(r)) for i, t, r in zip(sample, exact, truth))
        assert error <= 1.0, f"{label}: {error:.2f} ulp from the truth"


# ---------------------------------------------------------------------------------------------
# Under AddressSanitizer and UBSan, SIMD path on.

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "@NAME@.h"

#define N @UPPER@_N
#define KERNELS 11

static const size_t SIZE[KERNELS] = {N * N, N * N, N, N, N, 1, 1, 16, (N + 1) * 16, 6 * N, 6};

static double *grab(size_t count)
{
    double *p = malloc((count ? count : 1) * sizeof *p);
    if (p == NULL) {
        exit(3);
    }
    return p;
}

""" + BATCH + r"""
/* Usage: driver STATES OUT.  Batches of every length 0..S of the first states, each input and
 * output an exact heap block; OUT gets, kernel by kernel, the batch of all S states. */
int main(int argc, char **argv)
{
    FILE *file;
    long bytes;
    size_t S, s, i, count;
    int k;
    double *all, *in[4], *out;

    if (argc != 3 || (file = fopen(argv[1], "rb")) == NULL) {
        return 2;
    }
    fseek(file, 0, SEEK_END);
    bytes = ftell(file);
    rewind(file);
    S = (size_t)bytes / (4 * N * sizeof(double));
    all = grab(S * 4 * N);
    if (fread(all, sizeof(double), S * 4 * N, file) != S * 4 * N) {
        return 2;
    }
    fclose(file);
    file = fopen(argv[2], "wb");
    for (k = 0; k < KERNELS; ++k) {
        for (count = 0; count <= S; ++count) {
            for (i = 0; i < 4; ++i) {
                in[i] = grab(count * N);
                for (s = 0; s < count; ++s) {
                    memcpy(in[i] + N * s, all + 4 * N * s + N * i, N * sizeof(double));
                }
            }
            out = grab(count * SIZE[k]);
            batch(k, count, in[0], in[1], in[2], in[3], out);
            if (count == S && fwrite(out, sizeof(double), S * SIZE[k], file) != S * SIZE[k]) {
                return 2;
            }
            free(out);
            for (i = 0; i < 4; ++i) {
                free(in[i]);
            }
        }
    }
    fclose(file);
    free(all);
    return 0;
}
"""


@pytest.mark.skipif(GCC is None, reason="gcc is not installed")
@pytest.mark.parametrize("arm", ["rrp", "random6"])
def test_simd_batches_under_address_and_undefined_sanitizers(arm, modules, tmp_path):
    from robustness.test_sanitizers import (
        REPORTS,
        SANITIZE,
        edge_states,
        sanitized_run,
        sanitizers_missing,
    )

    missing = sanitizers_missing()
    if missing:
        pytest.skip(missing)
    module = modules[arm]
    name, n = ("rrp" if arm == "rrp" else "arm61"), module.n
    path = ROOT / "examples" / "rrp.yaml"
    if arm != "rrp":
        path = tmp_path / "arm61.yaml"
        path.write_text(random_arm(61, 6, "standard", "RPRRPR"))
    _, sources = generate(load_robot(path))
    for filename in (f"{name}.h", f"{name}.c", f"{name}_simd.c"):
        (tmp_path / filename).write_text(sources.files[filename])
    (tmp_path / "driver.c").write_text(DRIVER.replace("@NAME@", name).replace("@UPPER@", name.upper()))
    program = tmp_path / "driver"
    built = subprocess.run([GCC, "-std=c99", "-O1", "-ftree-loop-vectorize", "-g1", *SANITIZE, "-Wall", "-Wextra",
                            "-march=native", "-DRRPGEN_SIMD", "-fopenmp-simd", "-I", str(tmp_path),
                            *["-DRRPGEN_STREAM_BYTES=0"] * (arm != "rrp"),  # its batches streamed past the caches
                            str(tmp_path / f"{name}.c"), str(tmp_path / f"{name}_simd.c"), str(tmp_path / "driver.c"),
                            "-o", str(program), "-lm"],
                           capture_output=True, text=True, timeout=600)
    assert built.returncode == 0, built.stderr[-3000:]

    labels, edge, _ = edge_states(n, seed=5)
    rng = np.random.default_rng(6)
    ordinary = np.hstack([rng.uniform(-np.pi, np.pi, (24, n)), rng.uniform(-2, 2, (24, n)),
                          rng.uniform(-5, 5, (24, n)), rng.uniform(-20, 20, (24, n))])
    data = np.vstack([ordinary[:10], edge, ordinary[10:]])  # 37 states: blocks of 8 (or 4, 2) lanes and a tail
    (tmp_path / "states.bin").write_bytes(data.astype("<f8").tobytes())
    ran = sanitized_run([str(program), str(tmp_path / "states.bin"), str(tmp_path / "out.bin")], timeout=300)
    assert not any(report in ran.stderr for report in REPORTS), ran.stderr[-3000:]
    assert ran.returncode == 0 and ran.stderr == "", ran.stderr[-3000:]

    flat_out = np.fromfile(tmp_path / "out.bin", dtype="<f8")
    names = ["M", "C", "g", "inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy",
             "forward_kinematics", "link_poses", "jacobian", "jacobian_dot_qd"]
    sizes = [n * n, n * n, n, n, n, 1, 1, 16, (n + 1) * 16, 6 * n, 6]
    S = len(data)
    columns = {"q": data[:, :n], "qd": data[:, n:2 * n], "qdd": data[:, 2 * n:3 * n], "tau": data[:, 3 * n:]}
    start = 0
    for kernel, size in zip(names, sizes):
        batch = flat_out[start:start + S * size].reshape(S, size)
        start += S * size
        inputs = kernels(module)[kernel]
        single = singles(module, kernel, inputs, columns)
        special = ~np.all(np.isfinite(np.hstack([columns[i] for i in inputs])), axis=1)
        np.testing.assert_array_equal(batch[special], single[special], err_msg=kernel)
        rows = ~special  # including q = 1e4: within the bound or not, depending on the arm
        error = errors(module, kernel, {k: v[rows] for k, v in columns.items()}, batch[rows], single[rows])
        assert error.max() < TOLERANCE, f"{arm} {kernel}: {error.max():.2e}"
