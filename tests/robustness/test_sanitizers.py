"""The generated code under sanitizers and over a million calls (issue 12, part 2).

1. The C library (``<name>.h``, ``<name>.c``) of random arms (both DH conventions, prismatic
   joints, one-joint arms) and of the example arms is compiled together with a C driver under
   ``-fsanitize=address,undefined -fno-sanitize-recover=all``.  The driver calls every kernel, single
   and batch, on random states and on edge cases (all zeros, q = ±1e4, qd = 0, denormal inputs,
   the smallest denormal, NaN and inf), every input and output in a heap block of exactly its size
   so that AddressSanitizer sees any access past an array.  It checks in C that each output is
   written in full (two calls into buffers pre-filled with different byte patterns agree bitwise),
   that a batch equals the single calls bitwise, that a batch of 0 writes nothing and a batch of 1
   reads one state, and that inputs are left unchanged; then Python checks the numbers it wrote:
   finite for finite inputs (forward dynamics where M is regular), C = 0 and T = 0 at qd = 0, and
   the identities tau = M qdd + C qd + g, T = qd.M.qd / 2 and M symmetric at moderate states.
2. The CPython fast path (``<name>_python.c``) of the RRP arm: a million calls, successes, fallbacks
   and error paths (wrong shape, non-numeric data, mismatched batches, bad ``out``, unknown
   keywords: all that the C functions hand on to the Python general path), with bounded growth
   of RSS and of Python's allocated blocks, and unchanged reference counts of the inputs and of
   None, True and False (and of the interpreter's total in a debug build).
"""

from __future__ import annotations

import functools
import gc
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from support import BATCH, ROOT, random_arm

import rrpgen
from rrpgen.compiler import generate
from rrpgen.frontends.robot import load_robot

pytestmark = pytest.mark.slow  # compilers, sanitizers and every instruction set

GCC = shutil.which("gcc")
SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]
FLAGS = ["-std=c99", "-O1", "-g1", *SANITIZE, "-Wall", "-Wextra"]  # -g1: line tables, 2.4x quicker than -g
# Leak checking is off: the library allocates nothing, and LeakSanitizer needs ptrace, which some
# containers refuse; every other check halts the program with a report on the first error.
RUN_ENV = {
    "ASAN_OPTIONS": "detect_leaks=0:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1:"
                    "check_initialization_order=1:strict_init_order=1",
    "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1",
}
REPORTS = ("AddressSanitizer", "UndefinedBehaviorSanitizer", "runtime error:", "LeakSanitizer", "SUMMARY:")
KERNELS = ("M", "C", "g", "inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy",
           "forward_kinematics", "link_poses", "jacobian", "jacobian_dot_qd")

# (id, how to get the robot): the example arms, then random arms of our own, prismatic joints in each.
EXAMPLES = [("panda", "panda.yaml"), ("ur5", "ur5.urdf"), ("puma560", "puma560.yaml"),
            ("stanford", "stanford.yaml"), ("rrp", "rrp.yaml")]
RANDOM = [("arm41", 41, "standard", "RPPRR"), ("arm42", 42, "modified", "PRRPR"),
          ("arm43", 43, "modified", "RP"), ("arm44", 44, "standard", "P")]
ARM_IDS = [arm_id for arm_id, _ in EXAMPLES[:4]] + [r[0] for r in RANDOM[:2]] + ["rrp"] + [r[0] for r in RANDOM[2:]]

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "@NAME@.h"

#define N @UPPER@_N
#define KERNELS 11

static const size_t SIZE[KERNELS] = {N * N, N * N, N, N, N, 1, 1, 16, (N + 1) * 16, 6 * N, 6};
static const char *const NAME[KERNELS] = {
    "M", "C", "g", "inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy",
    "forward_kinematics", "link_poses", "jacobian", "jacobian_dot_qd"
};
static int failures = 0;

/* Exactly `count` doubles on the heap, so that AddressSanitizer guards both ends. */
static double *grab(size_t count)
{
    double *p = malloc(count * sizeof *p);
    if (p == NULL) {
        fprintf(stderr, "driver: out of memory\n");
        exit(3);
    }
    return p;
}

static double *copy(const double *from, size_t count)
{
    double *p = grab(count);
    memcpy(p, from, count * sizeof *p);
    return p;
}

static void fill(double *p, size_t count, int pattern)
{
    memset(p, pattern, count * sizeof *p);
}

static int filled(const double *p, size_t count, int pattern)
{
    const unsigned char *b = (const unsigned char *)p;
    size_t i;
    for (i = 0; i < count * sizeof *p; ++i) {
        if (b[i] != (unsigned char)pattern) {
            return 0;
        }
    }
    return 1;
}

static void fail(const char *what, int kernel, long state)
{
    fprintf(stderr, "driver: %s: %s (state %ld)\n", NAME[kernel], what, state);
    ++failures;
}

static void single(int k, const double *q, const double *qd, const double *qdd, const double *tau, double *out)
{
    switch (k) {
    case 0: @NAME@_M(q, out); break;
    case 1: @NAME@_C(q, qd, out); break;
    case 2: @NAME@_g(q, out); break;
    case 3: @NAME@_inverse_dynamics(q, qd, qdd, out); break;
    case 4: @NAME@_forward_dynamics(q, qd, tau, out); break;
    case 5: @NAME@_kinetic_energy(q, qd, out); break;
    case 6: @NAME@_potential_energy(q, out); break;
    case 7: @NAME@_forward_kinematics(q, out); break;
    case 8: @NAME@_link_poses(q, out); break;
    case 9: @NAME@_jacobian(q, out); break;
    default: @NAME@_jacobian_dot_qd(q, qd, out); break;
    }
}

""" + BATCH + r"""
/* Usage: driver STATES OUT.  STATES holds S states of 4N doubles each (q, qd, qdd, tau); OUT gets,
 * kernel by kernel, the S single-call results. */
int main(int argc, char **argv)
{
    FILE *file;
    long bytes;
    size_t S, s, i;
    int k;
    double *all, *Q, *QD, *QDD, *TAU, *result[KERNELS];

    if (argc != 3 || (file = fopen(argv[1], "rb")) == NULL) {
        fprintf(stderr, "driver: usage: driver STATES OUT\n");
        return 2;
    }
    fseek(file, 0, SEEK_END);
    bytes = ftell(file);
    rewind(file);
    S = (size_t)bytes / (4 * N * sizeof(double));
    if (bytes <= 0 || (size_t)bytes != S * 4 * N * sizeof(double)) {
        fprintf(stderr, "driver: %s: not a whole number of states\n", argv[1]);
        return 2;
    }
    all = grab(S * 4 * N);
    if (fread(all, sizeof(double), S * 4 * N, file) != S * 4 * N) {
        fprintf(stderr, "driver: short read\n");
        return 2;
    }
    fclose(file);

    /* Single calls, each input and output its own exact heap block. */
    for (k = 0; k < KERNELS; ++k) {
        result[k] = grab(S * SIZE[k]);
    }
    for (s = 0; s < S; ++s) {
        const double *state = all + 4 * N * s;
        double *q = copy(state, N), *qd = copy(state + N, N), *qdd = copy(state + 2 * N, N);
        double *tau = copy(state + 3 * N, N);
        for (k = 0; k < KERNELS; ++k) {
            double *a = grab(SIZE[k]), *b = grab(SIZE[k]);
            fill(a, SIZE[k], 0xA5);
            fill(b, SIZE[k], 0x5A);
            single(k, q, qd, qdd, tau, a);
            single(k, q, qd, qdd, tau, b);
            if (memcmp(a, b, SIZE[k] * sizeof *a) != 0) {
                fail("output not written in full, or not deterministic", k, (long)s);
            }
            memcpy(result[k] + SIZE[k] * s, a, SIZE[k] * sizeof *a);
            free(a);
            free(b);
        }
        if (memcmp(q, state, N * sizeof *q) || memcmp(qd, state + N, N * sizeof *q)
            || memcmp(qdd, state + 2 * N, N * sizeof *q) || memcmp(tau, state + 3 * N, N * sizeof *q)) {
            fail("an input was modified", 0, (long)s);
        }
        free(q);
        free(qd);
        free(qdd);
        free(tau);
    }

    /* Batches of all S states, of none, and of the last state alone. */
    Q = grab(S * N);
    QD = grab(S * N);
    QDD = grab(S * N);
    TAU = grab(S * N);
    for (s = 0; s < S; ++s) {
        for (i = 0; i < N; ++i) {
            Q[N * s + i] = all[4 * N * s + i];
            QD[N * s + i] = all[4 * N * s + N + i];
            QDD[N * s + i] = all[4 * N * s + 2 * N + i];
            TAU[N * s + i] = all[4 * N * s + 3 * N + i];
        }
    }
    for (k = 0; k < KERNELS; ++k) {
        double *out = grab(S * SIZE[k]);
        double *q1 = copy(Q + N * (S - 1), N), *qd1 = copy(QD + N * (S - 1), N);
        double *qdd1 = copy(QDD + N * (S - 1), N), *tau1 = copy(TAU + N * (S - 1), N);
        double *out1 = grab(SIZE[k]);
        int pattern;
        for (pattern = 0xA5; pattern >= 0x5A; pattern -= 0xA5 - 0x5A) {
            fill(out, S * SIZE[k], pattern);
            batch(k, S, Q, QD, QDD, TAU, out);
            for (s = 0; s < S; ++s) {
                if (memcmp(out + SIZE[k] * s, result[k] + SIZE[k] * s, SIZE[k] * sizeof *out) != 0) {
                    fail("batch differs from the single call", k, (long)s);
                }
            }
        }
        fill(out, S * SIZE[k], 0xA5);
        batch(k, 0, Q, QD, QDD, TAU, out);
        if (!filled(out, S * SIZE[k], 0xA5)) {
            fail("a batch of 0 states wrote its output", k, -1);
        }
        fill(out1, SIZE[k], 0x5A);
        batch(k, 1, q1, qd1, qdd1, tau1, out1);
        if (memcmp(out1, result[k] + SIZE[k] * (S - 1), SIZE[k] * sizeof *out1) != 0) {
            fail("a batch of 1 state differs from the single call", k, (long)(S - 1));
        }
        free(out);
        free(out1);
        free(q1);
        free(qd1);
        free(qdd1);
        free(tau1);
    }

    file = fopen(argv[2], "wb");
    if (file == NULL) {
        fprintf(stderr, "driver: cannot write %s\n", argv[2]);
        return 2;
    }
    for (k = 0; k < KERNELS; ++k) {
        if (fwrite(result[k], sizeof(double), S * SIZE[k], file) != S * SIZE[k]) {
            fprintf(stderr, "driver: short write\n");
            return 2;
        }
        free(result[k]);
    }
    fclose(file);
    free(Q);
    free(QD);
    free(QDD);
    free(TAU);
    free(all);
    return failures ? 1 : 0;
}
"""


def sanitized_run(command: list[str], **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(command, capture_output=True, text=True, env={**os.environ, **RUN_ENV}, **kwargs)


@functools.cache
def sanitizers_missing() -> str | None:
    """Why a sanitized program cannot be built and run here, or None when it can."""
    if GCC is None:
        return "gcc is not installed"
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / "probe.c"
        source.write_text("#include <stdlib.h>\nint main(void) { int *p = malloc(sizeof *p); *p = 0; free(p); "
                          "return 0; }\n")
        built = subprocess.run([GCC, *FLAGS, str(source), "-o", str(Path(tmp) / "probe")], capture_output=True,
                               text=True)
        if built.returncode != 0:
            return (f"gcc cannot build with {' '.join(SANITIZE)} (libasan/libubsan missing?): "
                    f"{built.stderr.strip()[-300:]}")
        ran = sanitized_run([str(Path(tmp) / "probe")], timeout=60)
        if ran.returncode != 0:
            return f"a sanitized program does not run here: {ran.stderr.strip()[-300:]}"
    return None


def load_arm(arm_id: str, folder: Path):
    for example_id, filename in EXAMPLES:
        if example_id == arm_id:
            return load_robot(ROOT / "examples" / filename)
    for random_id, seed, convention, joints in RANDOM:
        if random_id == arm_id:
            spec = folder / f"{random_id}.yaml"
            spec.write_text(random_arm(seed, len(joints), convention, joints))
            return load_robot(spec)
    raise KeyError(arm_id)


def compile_driver(folder: Path, name: str) -> tuple[Path, subprocess.CompletedProcess]:
    driver = folder / "driver.c"
    driver.write_text(DRIVER.replace("@NAME@", name).replace("@UPPER@", name.upper()))
    program = folder / "driver"
    built = subprocess.run([GCC, *FLAGS, "-I", str(folder), str(folder / f"{name}.c"), str(driver), "-o",
                            str(program), "-lm"], capture_output=True, text=True, timeout=300)
    return program, built


@pytest.fixture(scope="module")
def programs(tmp_path_factory):
    """Each arm's sanitized driver, keyed by arm id: (program, n) or the exception that stopped it.

    Sources are generated here in turn while gcc compiles the earlier arms on two threads."""
    missing = sanitizers_missing()
    if missing:
        pytest.skip(missing)
    root = tmp_path_factory.mktemp("sanitizers")
    found: dict[str, object] = {}
    with ThreadPoolExecutor(2) as pool:
        futures = {}
        for arm_id in ARM_IDS:
            folder = root / arm_id
            folder.mkdir()
            try:
                robot = load_arm(arm_id, folder)
                _, sources = generate(robot)
                for filename in (f"{robot.name}.h", f"{robot.name}.c"):
                    (folder / filename).write_text(sources.files[filename])
            except Exception as error:  # reported by that arm's test
                found[arm_id] = error
                continue
            futures[arm_id] = (pool.submit(compile_driver, folder, robot.name), robot.n)
        for arm_id, (future, n) in futures.items():
            program, built = future.result()
            if built.returncode != 0:
                found[arm_id] = AssertionError(f"{arm_id}: sanitized build failed:\n{built.stderr}")
            else:
                found[arm_id] = (program, n)
    return found


def edge_states(n: int, seed: int) -> tuple[list[str], np.ndarray, list[bool]]:
    """Labelled states (q, qd, qdd, tau; 4n numbers each) and whether each is finite."""
    rng = np.random.default_rng(seed)
    pi = np.pi

    def uniform(bound):
        return rng.uniform(-bound, bound, n)

    zero = np.zeros(n)
    alternating = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    tiny = 1e-310 * alternating
    assert tiny[0] != 0 and abs(tiny[0]) < np.finfo(float).tiny  # a denormal indeed
    nan_q, inf_qd = uniform(pi), uniform(2)
    nan_q[0], inf_qd[-1] = np.nan, np.inf
    cases = [
        ("random 1", (uniform(pi), uniform(2), uniform(5), uniform(20))),
        ("random 2", (uniform(pi), uniform(2), uniform(5), uniform(20))),
        ("zeros", (zero, zero, zero, zero)),
        ("q = 1e4", (np.full(n, 1e4), uniform(2), uniform(5), uniform(20))),
        ("q = -1e4 mixed", (-1e4 * np.abs(uniform(1)) - 1e4, uniform(2), uniform(5), uniform(20))),
        ("qd = 0", (uniform(pi), zero, uniform(5), uniform(20))),
        ("qd = 0, q = 1e4", (np.full(n, 1e4), zero, zero, zero)),
        ("denormal", (tiny, tiny, tiny, tiny)),
        ("smallest denormal", (np.full(n, 5e-324), np.full(n, -5e-324), np.full(n, 5e-324), np.full(n, 5e-324))),
        ("denormal rates", (uniform(pi), tiny, -tiny, tiny)),
        ("fast", (uniform(pi), uniform(1e3), uniform(1e3), uniform(1e3))),
        ("nan q", (nan_q, uniform(2), uniform(5), uniform(20))),
        ("inf qd", (uniform(pi), inf_qd, uniform(5), uniform(20))),
    ]
    labels = [label for label, _ in cases]
    data = np.array([np.concatenate(parts) for _, parts in cases])
    finite = [bool(np.all(np.isfinite(row))) for row in data]
    return labels, data, finite


MODERATE = {"random 1", "random 2", "zeros", "qd = 0", "denormal", "smallest denormal", "denormal rates"}


def relative(value, reference) -> float:
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    return float(np.max(np.abs(value - reference)) / max(1.0, float(np.max(np.abs(reference)))))


@pytest.mark.parametrize("arm_id", ARM_IDS)
def test_kernels_under_address_and_undefined_sanitizers(arm_id, programs, tmp_path):
    entry = programs[arm_id]
    if isinstance(entry, BaseException):
        raise entry
    program, n = entry
    labels, data, finite = edge_states(n, seed=len(arm_id) * 1000 + n)
    states, results = tmp_path / "states.bin", tmp_path / "results.bin"
    data.astype("<f8").tofile(states)
    ran = sanitized_run([str(program), str(states), str(results)], timeout=120)
    assert not any(report in ran.stderr for report in REPORTS), f"{arm_id}: sanitizer report:\n{ran.stderr}"
    assert ran.returncode == 0 and ran.stderr == "", f"{arm_id}: exit {ran.returncode}:\n{ran.stderr}"

    S = len(data)
    flat = np.fromfile(results, dtype="<f8")
    sizes = [n * n, n * n, n, n, n, 1, 1, 16, (n + 1) * 16, 6 * n, 6]
    assert flat.size == S * sum(sizes)
    out, start = {}, 0
    for kernel, size in zip(KERNELS, sizes):
        out[kernel] = flat[start:start + S * size].reshape(S, size)
        start += S * size
    M, C = out["M"].reshape(S, n, n), out["C"].reshape(S, n, n)
    for s, label in enumerate(labels):
        q, qd, qdd, tau = (data[s, k * n:(k + 1) * n] for k in range(4))
        where = f"{arm_id}, state {label!r}"
        if not finite[s]:
            continue
        for kernel in KERNELS[:4] + KERNELS[5:]:
            assert np.all(np.isfinite(out[kernel][s])), f"{where}: {kernel} is not finite: {out[kernel][s]}"
        condition = np.linalg.cond(M[s])
        if condition < 1e12:
            assert np.all(np.isfinite(out["forward_dynamics"][s])), \
                f"{where}: forward_dynamics not finite with cond(M) = {condition:.3g}: {out['forward_dynamics'][s]}"
        if not np.any(qd):
            assert np.all(C[s] == 0), f"{where}: C(q, 0) is not zero: {C[s]}"
            assert out["kinetic_energy"][s, 0] == 0, f"{where}: T(q, 0) = {out['kinetic_energy'][s, 0]}"
        if label in MODERATE:
            g = out["g"][s]
            assert relative(M[s], M[s].T) < 1e-12, f"{where}: M not symmetric"
            assert relative(out["inverse_dynamics"][s], M[s] @ qdd + C[s] @ qd + g) < 1e-9, f"{where}: tau"
            assert relative(out["kinetic_energy"][s, 0], qd @ M[s] @ qd / 2) < 1e-9, f"{where}: T"
            if condition < 1e8:
                qdd_fd = out["forward_dynamics"][s]
                assert relative(M[s] @ qdd_fd + C[s] @ qd + g, tau) < 1e-8, f"{where}: forward dynamics"


# ---------------------------------------------------------------------------------------------
# The CPython fast path: a million calls without a leak.

CALLS = 1_000_000
RSS_GROWTH = 8 * 2 ** 20
BLOCK_GROWTH = 2000
REFCOUNT_DRIFT = 100


def rss() -> int:
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def make_round(rrp):
    """One round of calls: fast-path successes, conversions that fall back, and every error path.
    Returns (the round as a function returning how many calls it made, the reused inputs)."""
    q, qd, qdd, tau = (np.array(v, dtype=np.float64) for v in ([0.1, 0.2, 0.3], [0.4, -0.5, 0.6],
                                                                  [1.0, -2.0, 0.5], [3.0, 1.0, -2.0]))
    wide, narrow, floats32 = np.zeros(4), np.zeros(2), np.ones(3, dtype=np.float32)
    words = np.array(["a", "b", "c"])
    batch, other_batch = np.zeros((2, 3)), np.zeros((3, 3))
    strided = np.arange(6.0)[::2]
    bad_out, bad_out_dtype = np.empty((2, 2)), np.empty((3, 3), dtype=np.float32)
    out_M, out_g, overlapping = np.empty((3, 3)), np.empty(3), np.zeros(3)
    M, C, g, ID, FD, T, P = (rrp.M, rrp.C, rrp.g, rrp.inverse_dynamics, rrp.forward_dynamics, rrp.kinetic_energy,
                             rrp.potential_energy)
    general = dict(zip((f.__name__ for f in rrp._GENERAL), rrp._GENERAL))
    general_M, general_C, general_T = general["M"], general["C"], general["kinetic_energy"]  # the Python general path

    def one_round() -> int:
        # 42 fast-path successes, 18 calls of the general path itself
        for _ in range(6):
            M(q); C(q, qd); g(q); ID(q, qd, qdd); FD(q, qd, tau); T(q, qd); P(q)
            general_M(q); general_C(q, qd); general_T(q, qd)
        # 3 calls with out=: two into it on the fast path, one handed on (out= overlaps the input)
        M(q, out=out_M); g(q, out=out_g); g(overlapping, out=overlapping)
        # 10 calls that the C path hands on to the general path, or the general path itself
        M(floats32); g(strided); C(q, floats32); T([0.1, 0.2, 0.3], qd); P(strided)
        M(wide[:3]); general_M(strided); general_C(q, qd); M(floats32[None]); T(q[None], qd[None])
        # 10 error paths
        for call in ((M, (wide,)), (g, (narrow,)), (C, (q, wide)), (FD, (q, qd, words)), (P, (words,)),
                     (ID, (batch, other_batch, batch)), (M, (batch.reshape(1, 2, 3),))):
            try:
                call[0](*call[1])
            except (TypeError, ValueError):
                pass
            else:
                raise AssertionError(f"{call[0].__name__}{tuple(np.shape(a) for a in call[1])} did not raise")
        try:
            M(q, out=bad_out)
        except ValueError:
            pass
        try:
            M(q, out=bad_out_dtype)
        except TypeError:
            pass
        try:
            M(q, key=1)
        except TypeError:
            pass
        return 83

    return one_round, (q, qd, qdd, tau)


def test_fast_path_has_no_leaks_over_a_million_calls():
    rrp = rrpgen.build(ROOT / "examples" / "rrp.yaml")
    one_round, inputs = make_round(rrp)
    q = inputs[0]
    assert isinstance(rrp.M(q), np.ndarray) and isinstance(rrp.kinetic_energy(q, inputs[1]), float)
    np.testing.assert_array_equal(rrp.M(q), rrp.M(q, out=np.empty((3, 3))))

    for _ in range(2000):  # warm-up: caches, free lists, arenas
        one_round()
    total_refs = getattr(sys, "gettotalrefcount", None)
    gc.collect()
    before = {
        "rss": rss(),
        "blocks": sys.getallocatedblocks(),
        "inputs": [sys.getrefcount(a) for a in inputs],
        "None": sys.getrefcount(None), "True": sys.getrefcount(True), "False": sys.getrefcount(False),
        "total": total_refs() if total_refs else 0,
    }
    calls, start = 0, time.perf_counter()
    while calls < CALLS:
        calls += one_round()
    elapsed = time.perf_counter() - start
    gc.collect()
    after = {
        "rss": rss(),
        "blocks": sys.getallocatedblocks(),
        "inputs": [sys.getrefcount(a) for a in inputs],
        "None": sys.getrefcount(None), "True": sys.getrefcount(True), "False": sys.getrefcount(False),
        "total": total_refs() if total_refs else 0,
    }
    summary = f"{calls} calls in {elapsed:.1f} s: before {before}, after {after}"
    assert calls >= CALLS
    assert after["inputs"] == before["inputs"], f"input reference counts changed: {summary}"
    for name in ("None", "True", "False", "total"):
        assert abs(after[name] - before[name]) < REFCOUNT_DRIFT, f"{name} reference count drifted: {summary}"
    assert after["blocks"] - before["blocks"] < BLOCK_GROWTH, f"allocated blocks grew: {summary}"
    assert after["rss"] - before["rss"] < RSS_GROWTH, f"RSS grew: {summary}"
