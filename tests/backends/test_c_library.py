"""The generated C on its own: strict C99, the same numbers as the Python module, the C example.

The library rrpgen emits (<name>.h, <name>.c) is public and meant to be dropped into C projects that
know nothing of Python, so it must compile cleanly under -std=c99 -Wall -Wextra -Werror -pedantic
and link with libm alone, and a plain C program must get the numbers the Python module gets.
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support import ROOT, assert_matches_single, lanes, relative_error

import rrpgen
from rrpgen.cli import main as rrpgen_main

GCC = shutil.which("gcc")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
pytestmark = pytest.mark.skipif(GCC is None, reason="gcc is not installed")

# A 6R arm of our own, standard DH, PUMA-like kinematics with non-trivial offsets, a general angle
# (alpha = 0.2, theta = 0.3), full inertia tensors and tilted gravity.
ARM6 = """\
name: ctest_arm6
convention: standard
gravity: [0.4, -0.3, -9.8]
parameters:
  d1: 0.34
  a2: 0.43
  a3: 0.02
  d4: 0.43
  d6: 0.08
links:
  - name: q1
    joint: revolute
    a: 0
    alpha: -90 deg
    d: d1
    theta: 0
    mass: 4.2
    com: [0.01, -0.08, 0.02]
    inertia: {xx: 0.045, yy: 0.038, zz: 0.031, xy: 0.002, xz: -0.001, yz: 0.003}
  - name: q2
    joint: revolute
    a: a2
    alpha: 0
    d: 0.14
    theta: -pi/2
    mass: 3.1
    com: [-0.21, 0.01, -0.03]
    inertia: {xx: 0.012, yy: 0.071, zz: 0.069, xy: -0.004, xz: 0.002, yz: 0.001}
  - name: q3
    joint: revolute
    a: a3
    alpha: 90 deg
    d: -0.05
    theta: 0.3
    mass: 2.2
    com: [0.0, -0.02, 0.15]
    inertia: {xx: 0.031, yy: 0.029, zz: 0.006, xy: 0.001, xz: 0.0015, yz: -0.002}
  - name: q4
    joint: revolute
    a: 0
    alpha: -90 deg
    d: d4
    theta: 0
    mass: 1.3
    com: [0.003, 0.02, -0.01]
    inertia: {xx: 0.004, yy: 0.0035, zz: 0.003, xy: 0.0002, xz: -0.0003, yz: 0.0004}
  - name: q5
    joint: revolute
    a: 0
    alpha: 90 deg
    d: 0
    theta: 0
    mass: 0.9
    com: [0.0, -0.01, 0.02]
    inertia: {xx: 0.0021, yy: 0.0019, zz: 0.0012, xy: 0.0001, xz: 0.00005, yz: -0.0001}
  - name: q6
    joint: revolute
    a: 0.01
    alpha: 0.2
    d: d6
    theta: 0
    mass: 0.35
    com: [0.002, 0.001, -0.02]
    inertia: {xx: 0.0004, yy: 0.00042, zz: 0.0006, xy: 0.00001, xz: -0.00002, yz: 0.00003}
"""

# Reads states from stdin, "count" then per state q qd qdd tau (4n numbers), and prints per state
# one line each of M, C, g, inverse dynamics, forward dynamics, T and P, to 17 digits.
HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include "@NAME@.h"
#define N @UPPER@_N

static void put(const double *v, int count)
{
    int i;
    for (i = 0; i < count; ++i) {
        printf(i ? " %.17g" : "%.17g", v[i]);
    }
    printf("\n");
}

int main(void)
{
    double in[4 * N], M[N * N], C[N * N], g[N], tau[N], qdd[N], T, P;
    int count, k, i;
    if (scanf("%d", &count) != 1) {
        return 2;
    }
    for (k = 0; k < count; ++k) {
        for (i = 0; i < 4 * N; ++i) {
            if (scanf("%lf", &in[i]) != 1) {
                return 2;
            }
        }
        @NAME@_M(in, M);
        @NAME@_C(in, in + N, C);
        @NAME@_g(in, g);
        @NAME@_inverse_dynamics(in, in + N, in + 2 * N, tau);
        @NAME@_forward_dynamics(in, in + N, in + 3 * N, qdd);
        @NAME@_kinetic_energy(in, in + N, &T);
        @NAME@_potential_energy(in, &P);
        put(M, N * N); put(C, N * N); put(g, N); put(tau, N); put(qdd, N); put(&T, 1); put(&P, 1);
    }
    return 0;
}
"""


def compile_strict(*args: str, cwd: Path | None = None) -> None:
    """Run gcc with the strict flags; any warning is an error, and its text is the failure message."""
    result = subprocess.run([GCC, *STRICT, *args], cwd=cwd, capture_output=True, text=True)
    assert result.returncode == 0 and not result.stderr.strip(), result.stderr


@pytest.fixture(scope="module")
def arm6(tmp_path_factory) -> tuple[Path, object]:
    """The 6R arm built with the command line: its package folder and the imported module."""
    tmp = tmp_path_factory.mktemp("arm6")
    spec = tmp / "ctest_arm6.yaml"
    spec.write_text(ARM6)
    assert rrpgen_main(["build", str(spec), "-o", str(tmp / "out")]) == 0
    sys.path.insert(0, str(tmp / "out"))
    try:
        module = importlib.import_module("ctest_arm6")
    finally:
        sys.path.remove(str(tmp / "out"))
    return tmp / "out" / "ctest_arm6", module


@pytest.fixture(scope="module")
def rrp() -> tuple[Path, object]:
    """The committed C of the RRP arm, and the module rrpgen builds from the same spec now."""
    return ROOT / "generated" / "rrp", rrpgen.build(ROOT / "examples" / "rrp.yaml")


def test_committed_rrp_compiles_strict(tmp_path):
    compile_strict("-c", str(ROOT / "generated" / "rrp" / "rrp.c"), "-o", str(tmp_path / "rrp.o"))


def test_header_compiles_alone_and_as_cxx(tmp_path):
    """The header is self-contained (C99) and usable from C++ (extern "C")."""
    source = tmp_path / "only_header.c"
    source.write_text('#include "rrp.h"\nint n_joints(void);\nint n_joints(void) { return RRP_N; }\n')
    compile_strict("-I", str(ROOT / "generated" / "rrp"), "-c", str(source), "-o", str(tmp_path / "h.o"))
    gxx = shutil.which("g++")
    if gxx:
        result = subprocess.run([gxx, "-std=c++11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fsyntax-only",
                                 "-I", str(ROOT / "generated" / "rrp"), "-x", "c++", str(source)],
                                capture_output=True, text=True)
        assert result.returncode == 0, result.stderr


def states(n: int, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (count, n))
    qd = rng.uniform(-2, 2, (count, n))
    qdd = rng.uniform(-5, 5, (count, n))
    tau = rng.uniform(-20, 20, (count, n))
    zero = np.zeros((1, 4 * n))
    return np.vstack([zero, np.hstack([q, qd, qdd, tau])])


@pytest.mark.slow
@pytest.mark.parametrize("which", ["rrp", "arm6"])
def test_plain_c_program_matches_python_module(which, request, tmp_path):
    package, module = request.getfixturevalue(which)
    name, n = package.name, module.n
    harness = tmp_path / "harness.c"
    harness.write_text(HARNESS.replace("@NAME@", name).replace("@UPPER@", name.upper()))
    program = tmp_path / "harness"
    compile_strict("-I", str(package), str(harness), str(package / f"{name}.c"), "-o", str(program), "-lm")

    data = states(n, 24, seed=n)
    text = f"{len(data)}\n" + "\n".join(" ".join(f"{v:.17g}" for v in row) for row in data) + "\n"
    result = subprocess.run([str(program)], input=text, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    lines = [np.array(line.split(), dtype=float) for line in result.stdout.splitlines()]
    assert len(lines) == 7 * len(data)

    q, qd, qdd, tau = (data[:, k * n:(k + 1) * n] for k in range(4))
    expected = [module.M(q).reshape(len(data), -1), module.C(q, qd).reshape(len(data), -1), module.g(q),
                module.inverse_dynamics(q, qd, qdd), module.forward_dynamics(q, qd, tau),
                module.kinetic_energy(q, qd)[:, None], module.potential_energy(q)[:, None]]
    labels = ["M", "C", "g", "inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy"]
    for k in range(len(data)):
        for j, (label, reference) in enumerate(zip(labels, expected)):
            got = lines[7 * k + j]
            assert got.shape == reference[k].shape, label
            assert relative_error(got, reference[k]) < 1e-12, (label, k, got, reference[k])


def make(*args: str) -> subprocess.CompletedProcess:
    env = {key: value for key, value in os.environ.items() if key not in ("CFLAGS", "LDFLAGS", "MAKEFLAGS")}
    return subprocess.run(["make", "--no-print-directory", "-C", str(ROOT / "examples" / "c"), *args],
                          capture_output=True, text=True, timeout=300, env=env)


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_c_example_builds_and_runs(tmp_path):
    result = make("run", f"BUILD={tmp_path / 'rrp'}")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "warning" not in result.stderr
    assert "robot rrp, 3 joints" in result.stdout
    assert "all checks passed" in result.stdout


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_c_example_runs_on_another_robot(arm6, tmp_path):
    package, _ = arm6
    result = make("run", "ROBOT=ctest_arm6", f"GENERATED={package}", f"BUILD={tmp_path / 'arm6'}")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "robot ctest_arm6, 6 joints" in result.stdout
    assert "all checks passed" in result.stdout


@pytest.mark.slow
def test_the_machine_tuned_module_against_the_portable_library(tmp_path):
    """The extension is built for the building machine's instruction set (-march=native where the
    compiler takes it) with its SIMD batch on.  With contraction off in ISO C, the machine's
    instruction set changes speed, not one bit of a single call.  Every Panda kernel has at least
    ANGLE_TABLE angles, so its scalar form computes sin and cos by the same rrpgen_sincos as the
    vector lanes: a batch is then its single calls bit for bit, whatever the lanes (8, 4 or 2).
    A state beyond the table's bound, or not finite, takes libm's sin and cos."""
    import ctypes

    from rrpgen.backends.c.build import machine_flags

    module = rrpgen.build(ROOT / "examples" / "panda.yaml", optimize=2)  # an -O0 build has no SIMD batch
    library = tmp_path / "libpanda.so"
    source = Path(module.__file__).parent / "panda.c"
    subprocess.run([GCC, *STRICT, "-shared", "-fPIC", "-o", str(library), str(source), "-lm"], check=True)
    plain = ctypes.CDLL(str(library))
    rng = np.random.default_rng(7)
    count = 503
    Q, QD, X = (rng.uniform(-3, 3, (count, 7)) for _ in range(3))
    Q[5, 2], Q[6, 4], Q[7, 1] = 1e7, -3e300, np.inf  # beyond the table's bound, and not finite
    pointer = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    for name, args in (("M", (Q,)), ("C", (Q, QD)), ("inverse_dynamics", (Q, QD, X)), ("forward_dynamics", (Q, QD, X)),
                       ("jacobian_dot_qd", (Q, QD))):
        function = getattr(module, name)
        portable = np.empty_like(function(*args, threads=1))
        getattr(plain, f"panda_{name}_batch")(ctypes.c_size_t(count), *map(pointer, args), pointer(portable))
        singles = np.array([function(*(a[k] for a in args)) for k in range(count)])
        np.testing.assert_array_equal(singles, portable, err_msg=f"{name} single calls with {machine_flags()[0]}")
        np.testing.assert_array_equal(function(*args, threads=1), portable, err_msg=f"{name}: the batch")
        body = source.read_text().split(f"void panda_{name}(")[1].split("\n}\n")[0]
        assert "rrpgen_sincos(angle[k]" in body, name
    within = Q[6].copy()
    within[4] = np.arctan2(np.sin(Q[6, 4]), np.cos(Q[6, 4]))  # libm's sin and cos of -3e300, within the bound
    np.testing.assert_allclose(module.M(Q[6]), module.M(within), rtol=0, atol=1e-12)


def has_fma() -> bool:
    """Whether the extension's flags give the compiler FMA instructions."""
    from rrpgen.backends.c.build import machine_flags

    probe = subprocess.run([GCC, *machine_flags()[0], "-dM", "-E", "-x", "c", os.devnull], capture_output=True, text=True)
    return "__FMA__" in probe.stdout


@pytest.mark.parametrize("path", [pytest.param("panda.yaml", marks=pytest.mark.slow), "rrp.yaml"])
def test_fast_math_stays_within_its_bound(path):
    """fast_math=True contracts multiplies and adds into FMAs: every kernel within 1e-13 of the
    default build's, relative to the kernel's largest value over the batch (forward dynamics by
    its residual in the default build's M and bias); not bit for bit where the machine has FMA."""
    default = rrpgen.build(ROOT / "examples" / path, optimize=2)  # gcc contracts nothing at -O0
    fast = rrpgen.build(ROOT / "examples" / path, fast_math=True, optimize=2)
    assert Path(fast.__file__).parent != Path(default.__file__).parent
    rng = np.random.default_rng(8)
    Q, QD, X = (rng.uniform(-3, 3, (1000, default.n)) for _ in range(3))
    differ = False
    for name, args in (("M", (Q,)), ("C", (Q, QD)), ("g", (Q,)), ("inverse_dynamics", (Q, QD, X)),
                       ("jacobian", (Q,)), ("forward_kinematics", (Q,)), ("jacobian_dot_qd", (Q, QD)),
                       ("kinetic_energy", (Q, QD)), ("potential_energy", (Q,))):
        for mine, theirs in ((getattr(fast, name)(*args, threads=1), getattr(default, name)(*args, threads=1)),
                             (getattr(fast, name)(*(a[0] for a in args)), getattr(default, name)(*(a[0] for a in args)))):
            error = np.max(np.abs(np.subtract(mine, theirs))) / np.max(np.abs(theirs))
            assert error < 1e-13, f"{path} {name}: {error:.1e}"
            differ |= not np.array_equal(mine, theirs)
    qdd = fast.forward_dynamics(Q, QD, X, threads=1)
    bias = default.inverse_dynamics(Q, QD, np.zeros_like(Q), threads=1)
    residual = np.einsum("kij,kj->ki", default.M(Q, threads=1), qdd) + bias - X
    assert np.max(np.abs(residual) / (np.abs(X) + np.abs(bias)).max(axis=1, keepdims=True)) < 1e-12
    assert differ or not has_fma(), "fast_math changed no bit: is contraction on?"
