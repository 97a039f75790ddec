"""Building, caching, installing, and the generated module's Python API."""

from __future__ import annotations

import inspect
import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from support import ROOT, assert_matches_single, assert_whole_objects, random_arm

import rrpgen
from rrpgen.cli import ProgressBar, main
from rrpgen.backends.c import emit as emit_c
from rrpgen.compiler import build, generate
from rrpgen.frontends.spec import load_spec, parse_spec

RRP = ROOT / "examples" / "rrp.yaml"


@pytest.fixture(scope="module")
def rrp():
    return rrpgen.build(RRP, optimize=2)  # batches on the SIMD path (an -O0 build has none)


def test_golden_files(request):
    """generated/rrp/ is what the current code generates for examples/rrp.yaml."""
    _, sources = generate(load_spec(RRP))
    golden = ROOT / "generated" / "rrp"
    if request.config.getoption("--update-golden"):
        for name, text in sources.files.items():
            (golden / name).write_text(text)
    for name, text in sources.files.items():
        assert (golden / name).read_text() == text, f"{name} differs; rerun with pytest --update-golden"


def test_generation_is_deterministic(tmp_path):
    spec = load_spec(RRP)
    first = generate(spec)[1].files
    env = dict(os.environ, PYTHONHASHSEED="123")
    code = ("import sys, json; from rrpgen.compiler import generate; from rrpgen.frontends.spec import load_spec; "
            "print(json.dumps(generate(load_spec(sys.argv[1]))[1].files))")
    other = subprocess.run([sys.executable, "-c", code, str(RRP)], env=env, capture_output=True, text=True, check=True)
    import json
    assert json.loads(other.stdout) == first


@pytest.mark.slow
def test_second_build_is_served_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(tmp_path / "cache"))
    first = build(RRP)
    second = build(RRP)
    assert not first.cached and second.cached and first.package == second.package
    assert str(first.package).startswith(str(tmp_path / "cache"))
    assert build(RRP, force=True).cached is False


@pytest.mark.slow
def test_concurrent_builds_of_one_robot(tmp_path):
    spec = tmp_path / "arm.yaml"
    spec.write_text(random_arm(42, 3, "modified"))
    env = dict(os.environ, RRPGEN_CACHE_DIR=str(tmp_path / "cache"))
    code = "import sys, rrpgen; m = rrpgen.build(sys.argv[1]); print(m.M([0.1, 0.2, 0.3])[0, 0])"
    runs = [subprocess.Popen([sys.executable, "-c", code, str(spec)], env=env, stdout=subprocess.PIPE, text=True) for _ in range(3)]
    outputs = [run.communicate(timeout=300)[0] for run in runs]
    assert all(run.returncode == 0 for run in runs)
    assert len(set(outputs)) == 1
    cache = tmp_path / "cache"
    builds = [p for p in cache.iterdir() if not p.name.startswith(".") and p.name != "objects"]
    assert len(builds) == 1 and not any(p.name.startswith(".arm42-") and p.is_dir() for p in cache.iterdir())
    objects = sorted((cache / "objects").rglob("*"))
    assert not [p for p in objects if p.name.startswith(".")]  # no half-written object left
    assert_whole_objects(cache)


@pytest.mark.slow
def test_concurrent_builds_that_share_objects(tmp_path):
    """One robot with and without --regressor (the same units of M, C, g ...) and another robot,
    built at once in one cache: each build succeeds with its own results, every object is whole, and
    a second round is served by the cache."""
    specs = [tmp_path / "one.yaml", tmp_path / "two.yaml"]
    specs[0].write_text(random_arm(7, 3, "modified"))
    specs[1].write_text(random_arm(8, 3, "standard"))
    env = dict(os.environ, RRPGEN_CACHE_DIR=str(tmp_path / "cache"))
    code = ("import sys, rrpgen; m = rrpgen.build(sys.argv[1], regressor=sys.argv[2] == 'Y'); "
            "print(repr(m.M([0.1, 0.2, 0.3])[0, 0]))")
    jobs = [(specs[0], "Y"), (specs[0], "N"), (specs[1], "N"), (specs[0], "Y")]
    runs = [subprocess.Popen([sys.executable, "-c", code, str(spec), flag], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True) for spec, flag in jobs]
    outputs = [run.communicate(timeout=300) for run in runs]
    assert all(run.returncode == 0 for run in runs), [err for _, err in outputs]
    values = [out.strip() for out, _ in outputs]
    assert values[0] == values[1] == values[3] != values[2]
    assert not [p for p in (tmp_path / "cache" / "objects").rglob("*") if p.name.startswith(".")]
    assert_whole_objects(tmp_path / "cache")
    again = subprocess.run([sys.executable, "-c", "import sys, rrpgen.compiler as c; "
                            "print(c.build(sys.argv[1], c.Options(regressor=True)).cached)", str(specs[0])],
                           env=env, capture_output=True, text=True, timeout=300)
    assert again.stdout.split() == ["True"], again.stderr


def test_cli_build_writes_the_package(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["build", str(RRP), "-o", str(out)]) == 0
    files = sorted(p.name for p in (out / "rrp").iterdir())
    assert files[:1] == ["__init__.py"] and "rrp.c" in files and "rrp.h" in files
    assert any(name.startswith("_rrp.") and name.endswith((".so", ".pyd")) for name in files)
    text = capsys.readouterr().out
    assert "rrp: 3 joints" in text and str(out / "rrp") in text
    assert main(["build", str(RRP), "-o", str(out)]) == 0  # replacing an existing copy
    code = f"import sys; sys.path.insert(0, {str(out)!r}); import rrp; print(rrp.n, rrp.joint_names)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "3 ('theta1', 'theta2', 'd3')"


def test_cli_fast_math_builds_the_c_target_only(tmp_path, capsys):
    """--fast-math builds (its own cache entry) for the C target, and is refused in one line for a
    target that compiles nothing."""
    out = tmp_path / "out"
    assert main(["build", str(RRP), "-o", str(out), "--fast-math", "--quiet"]) == 0
    assert (out / "rrp" / "__init__.py").is_file()
    assert main(["build", str(RRP), "-o", str(tmp_path / "jax"), "--target", "jax", "--fast-math"]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "--fast-math" in lines[0] and "--target jax" in lines[0], lines
    assert not (tmp_path / "jax").exists()


def every_result(module, seed: int) -> dict[tuple[str, str, int], np.ndarray]:
    """Each function of ``module`` (each part of a function's tuple) on a batch of 301 random states,
    keyed (function, how, part): one state at a time ("singles"), as a batch on one thread ("batch")
    and on three ("threads")."""
    rng = np.random.default_rng(seed)
    results: dict[tuple[str, str, int], np.ndarray] = {}
    params = rng.uniform(0.5, 2, (301, len(module.parameter_names)))
    given = (lambda k: {"params": params[k]}) if module.parameter_names else (lambda k: {})
    for name in module.__all__:
        function = getattr(module, name)
        inputs = [p for p in inspect.signature(function).parameters.values() if p.kind == p.POSITIONAL_OR_KEYWORD] \
            if callable(function) else []
        if not inputs or inputs[0].name != "q":  # a constant, or base_parameters(pi) (numpy, no C)
            continue
        batch = [rng.uniform(-2, 2, (301, module.n)) for _ in inputs]
        singles = [function(*[b[k] for b in batch], **given(k)) for k in range(301)]
        singles = tuple(map(np.stack, zip(*singles))) if isinstance(singles[0], tuple) else np.stack(singles)
        for how, value in (("singles", singles),
                           ("batch", function(*batch, **given(slice(None)), threads=1)),
                           ("threads", function(*batch, **given(slice(None)), threads=3))):
            parts = value if isinstance(value, tuple) else (value,)
            results.update({(name, how, k): np.asarray(part) for k, part in enumerate(parts)})
    return results


@pytest.mark.slow
@pytest.mark.parametrize("spec, options, levels", [
    (RRP, {"regressor": True, "derivatives": True, "terms": True, "runtime": ("m2", "m3")}, (0, 1)),
    (ROOT / "examples" / "panda.yaml", {}, (0,)),
    (parse_spec(random_arm(3, 5, "modified")), {"derivatives": True}, (0,)),
], ids=["rrp", "panda", "arm5"])
def test_every_optimization_level_gives_the_same_bits(spec, options, levels):
    """-O1 and -O2 (the default) give the same results bit for bit, NaNs included, for every function:
    single calls, SIMD batches and threads (on rrp with every kind of kernel).  -O0 (what the suite
    builds at) has no SIMD batch: its single calls, batches and threads are -O2's single calls bit
    for bit (rrp, the Panda, a 5-joint arm with the derivatives)."""
    reference = every_result(rrpgen.build(spec, optimize=2, **options), seed=4)
    for level in levels:
        results = every_result(rrpgen.build(spec, optimize=level, **options), seed=4)
        assert results.keys() == reference.keys()
        for (name, how, part), value in results.items():
            expected = reference[name, how if level else "singles", part]
            assert np.array_equal(value, expected, equal_nan=True), (level, name, how, part)


@pytest.mark.parametrize("text, options, size", [
    pytest.param(None, {"regressor": True, "derivatives": True, "terms": True, "runtime": ("m2", "m3"),
                        "optimize": 1}, 9, marks=pytest.mark.slow),
    pytest.param(random_arm(3, 5, "standard", joints="RRRRR"), {"optimize": 2}, 60, marks=pytest.mark.slow),
])
def test_kernels_in_sections_give_the_same_bits(monkeypatch, tmp_path, text, options, size):
    """A kernel split into sections (values passed on through the work array, its slots reused; sines
    of temps checked in the last section) gives the results of the whole kernel bit for bit, NaNs
    included, single calls, SIMD batches and threads."""
    spec = RRP
    if text:
        spec = tmp_path / "arm.yaml"
        spec.write_text(text)
    reference = every_result(rrpgen.build(spec, **options), seed=5)
    monkeypatch.setattr(emit_c, "SECTION_TEMPS", size)
    kernels, sources = generate(spec, rrpgen.compiler.Options(**{k: v for k, v in options.items() if k != "optimize"}))
    functions = {f.name: f for f in (emit_c._function(kernels, kernel) for kernel in kernels.kernels)}
    C = next(kernel for kernel in kernels.kernels if kernel.name == "C")
    assert len(functions["C"].sections) == -(-len(C.temps) // size) > 5 and not functions["C"].temps
    small = min(kernels.kernels, key=lambda kernel: len(kernel.temps))
    assert 0 < len(small.temps) <= size and functions[small.name].temps and not functions[small.name].sections
    saves = [save for s in functions["C"].sections for _, _, save in s.temps if save]
    assert 0 < functions["C"].work == len(set(saves)) < len(saves)
    # Another name: the cache key and the module's name know rrpgen's files, not SECTION_TEMPS.
    monkeypatch.setenv("RRPGEN_CACHE_DIR", str(tmp_path / "cache"))
    module = rrpgen.build(spec, name="sectioned", **options)
    simd = (Path(module.__file__).parent / "sectioned_simd.c").read_text()
    assert "sectioned_C_section0_lanes(" in simd
    # Five angles: the sectioned SIMD blocks compute their table of sines and cosines first.
    assert ("rrpgen_sincos(soa_q[" in simd) == bool(text)
    results = every_result(module, seed=5)
    assert results.keys() == reference.keys()
    for key, value in reference.items():
        assert np.array_equal(results[key], value, equal_nan=True), key


def test_cli_optimization_level(tmp_path, capsys, monkeypatch):
    """-O LEVEL builds at that level (its own cache entry, other machine code); $RRPGEN_OPTIMIZE is
    the level of a build that names none; a level out of range, a bad $RRPGEN_OPTIMIZE and -O for a
    target that compiles nothing are refused in one line."""
    monkeypatch.delenv("RRPGEN_OPTIMIZE")
    for level in ("1", "3"):
        assert main(["build", str(RRP), "-o", str(tmp_path / level), f"-O{level}", "--quiet"]) == 0
    monkeypatch.setenv("RRPGEN_OPTIMIZE", "1")
    assert main(["build", str(RRP), "-o", str(tmp_path / "env1"), "--quiet"]) == 0

    def extension(out: str) -> bytes:
        (library,) = (tmp_path / out / "rrp").glob("_rrp.*")
        return library.read_bytes()

    assert extension("1") != extension("3") and extension("env1") == extension("1")
    with pytest.raises(SystemExit):
        main(["build", str(RRP), "-o", str(tmp_path / "bad"), "-O4"])
    monkeypatch.setenv("RRPGEN_OPTIMIZE", "fast")
    assert main(["build", str(RRP), "-o", str(tmp_path / "env")]) == 1
    assert main(["build", str(RRP), "-o", str(tmp_path / "jax"), "--target", "jax", "-O1"]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert "$RRPGEN_OPTIMIZE is 'fast'" in lines[-2] and "--optimize" in lines[-1] and "--target jax" in lines[-1], lines
    assert not (tmp_path / "env").exists() and not (tmp_path / "jax").exists()
    for bad in (7, 2.0, True, "2"):
        with pytest.raises(rrpgen.UsageError, match=f"optimize is {bad!r}"):
            rrpgen.build(RRP, optimize=bad)


def test_cli_help():
    result = subprocess.run([sys.executable, "-m", "rrpgen", "build", "--help"], capture_output=True, text=True)
    assert result.returncode == 0 and "--method" in result.stdout and "generated" in result.stdout


def test_batches_match_single_calls(rrp):
    """Within 1e-13 (the SIMD batch: tests/test_simd.py), and the last states, past the last whole
    multiple of 8 states (whole SIMD blocks of 8, 4 or 2), bit for bit."""
    rng = np.random.default_rng(0)
    q, qd, x = rng.uniform(-1, 1, (3, 50, 3))
    for name, args in [("M", (q,)), ("C", (q, qd)), ("g", (q,)), ("inverse_dynamics", (q, qd, x)),
                       ("forward_dynamics", (q, qd, x)), ("kinetic_energy", (q, qd)), ("potential_energy", (q,))]:
        function = getattr(rrp, name)
        batch = function(*args)
        assert batch.shape[0] == 50 and batch.dtype == np.float64
        singles = np.array([function(*(a[k] for a in args)) for k in range(50)])
        for k in range(50):
            assert_matches_single(batch[k], singles[k], rrp.M(q[k]) if name == "forward_dynamics" else None, name)
        assert np.array_equal(batch[48:], singles[48:]), name


def test_threads_and_out(rrp):
    q = np.random.default_rng(1).uniform(-1, 1, (10000, 3))
    out = np.empty((10000, 3, 3))
    assert rrp.M(q, out=out, threads=2) is out
    assert np.array_equal(out, rrp.M(q))
    single = np.empty((3, 3))
    assert rrp.M(q[0], out=single) is single


def test_default_threads_follow_the_estimated_work(rrp, monkeypatch):
    """threads=None: one thread per 2.5 ms of estimated work, up to every core; threads=k: k, but
    at least 2048 states a thread.  The estimate (ns per state) grows with the kernel's ops."""
    monkeypatch.setattr(rrp, "_CORES", 4)
    cost = 20.0  # ns per state
    assert [rrp._thread_count(None, count, cost) for count in (1, 100_000, 250_000, 500_000, 10**7)] == [1, 1, 2, 4, 4]
    assert [rrp._thread_count(3, count, cost) for count in (1, 4095, 4096, 10**7)] == [1, 1, 2, 3]
    costs = {name: float(re.search(rf"_call\(_lib\.rrp_{name}, _lib\.rrp_{name}_batch, \([0-9, ]*\), ([0-9.]+),",
                                   (ROOT / "generated" / "rrp" / "__init__.py").read_text()).group(1))
             for name in ("M", "C", "g", "forward_dynamics")}
    assert costs["g"] < costs["M"] < costs["C"] and costs["g"] < costs["forward_dynamics"], costs


def test_shapes(rrp):
    assert rrp.M([0, 0, 0]).shape == (3, 3)
    assert rrp.g(np.zeros((4, 3))).shape == (4, 3)
    assert isinstance(rrp.kinetic_energy([0, 0, 0], [1, 2, 3]), float)
    assert rrp.potential_energy(np.zeros((5, 3))).shape == (5,)


def test_inputs_are_converted(rrp):
    q = np.array([0.1, 0.2, 0.3])
    expected = rrp.M(q)
    assert np.array_equal(rrp.M(q.astype(np.float32).astype(np.float64)), rrp.M(np.float32(q).astype(float)))
    assert np.array_equal(rrp.M([0.1, 0.2, 0.3]), expected)
    assert np.array_equal(rrp.M(np.array([[0.1, 9, 0.2, 9, 0.3, 9]])[0, ::2]), expected)  # non-contiguous
    assert np.allclose(rrp.M(q.astype(np.float32)), expected, rtol=1e-6)
    assert np.array_equal(rrp.M(np.array([1, 2, 3])), rrp.M([1.0, 2.0, 3.0]))


@pytest.mark.parametrize("call, error, message", [
    (lambda m: m.M([0, 0]), ValueError, r"q must have shape \(3,\) or \(N, 3\), got \(2,\)"),
    (lambda m: m.M(np.zeros((2, 2, 3))), ValueError, "q must have shape"),
    (lambda m: m.M(0.5), ValueError, "q must have shape"),
    (lambda m: m.M(["a", "b", "c"]), TypeError, "q must be numeric"),
    (lambda m: m.C(np.zeros((4, 3)), np.zeros((5, 3))), ValueError, r"qd has shape \(5, 3\) but q has shape \(4, 3\)"),
    (lambda m: m.C(np.zeros(3), np.zeros((1, 3))), ValueError, "qd has shape"),
    (lambda m: m.M(np.zeros(3), out=np.zeros((3, 2))), ValueError, r"out must have shape \(3, 3\)"),
    (lambda m: m.M(np.zeros(3), out=np.zeros((3, 3), np.float32)), TypeError, "out must be a writeable"),
    (lambda m: m.M(np.zeros(3), out=[0] * 9), TypeError, "out must be a writeable"),
])
def test_bad_arguments(rrp, call, error, message):
    with pytest.raises(error, match=message):
        call(rrp)


def test_generated_package_needs_only_numpy_and_cffi(tmp_path):
    out = tmp_path / "out"
    assert main(["build", str(RRP), "-o", str(out)]) == 0
    code = ("import sys; sys.modules['sympy'] = None; sys.modules['rrpgen'] = None; sys.modules['jinja2'] = None; "
            f"sys.path.insert(0, {str(out)!r}); import rrp; print(rrp.g([0, 0.5, 0.1]))")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, cwd=Path(tmp_path))


def test_fast_path_matches_the_general_path(rrp):
    """The public functions are the C fast path; the general path (``_GENERAL``) gives the same bits."""
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-1, 1, (3, 3))
    general = dict(zip((f.__name__ for f in rrp._GENERAL), rrp._GENERAL))
    for name, args in [("M", (q,)), ("C", (q, qd)), ("inverse_dynamics", (q, qd, qdd)), ("forward_dynamics", (q, qd, qdd)),
                       ("jacobian", (q,)), ("link_poses", (q,))]:
        assert np.array_equal(getattr(rrp, name)(*args), general[name](*args)), name
    assert rrp.kinetic_energy(q, qd) == general["kinetic_energy"](q, qd) == rrp.kinetic_energy(q[None], qd[None])[0]
    assert type(rrp.M).__name__ == "builtin_function_or_method" and rrp.M.__module__ == rrp.__name__
    assert str(inspect.signature(rrp.M)) == "(q, *, out=None, threads=None)" and rrp.M.__doc__.startswith("Joint-space")


def test_every_option_group_has_its_fast_path():
    """Each option group's kernels are served by a fast path module of their own (so that adding a
    group leaves the others' objects cached): every public function of a build with every option and
    runtime parameters is a C function, and gives its general path's bits, params= given or not."""
    module = rrpgen.build(RRP, regressor=True, derivatives=True, terms=True, runtime=["m3"])
    general = dict(zip((f.__name__ for f in module._GENERAL), module._GENERAL))
    assert len(module._fast) == 4 and set(general) <= set(module.__all__)
    rng = np.random.default_rng(11)
    state = rng.uniform(-1, 1, (3, 3))

    def parts(result) -> tuple:
        return result if isinstance(result, tuple) else (result,)

    for name, path in general.items():
        function = getattr(module, name)
        count = sum(p.kind == p.POSITIONAL_OR_KEYWORD for p in inspect.signature(path).parameters.values())
        assert type(function).__name__ == "builtin_function_or_method" and function.__module__ == module.__name__, name
        for keywords in ({}, {"params": np.array([1.25])}):
            fast, slow = (parts(f(*state[:count], **keywords)) for f in (function, path))
            assert len(fast) == len(slow) and all(map(np.array_equal, fast, slow)), name


@pytest.mark.parametrize("arguments", [
    ([0.0, 0.0, 0.0],), (np.zeros(3, np.float32),), (np.zeros(6)[::2],), (np.zeros((1, 3)),),
])
def test_fast_path_hands_on_what_it_cannot_take(rrp, arguments):
    general = rrp._GENERAL[0]
    assert general.__name__ == "M"
    np.testing.assert_array_equal(rrp.M(*arguments), general(*arguments))


@pytest.mark.parametrize("arguments, keywords, error", [
    ((np.zeros(4),), {}, ValueError), ((), {}, TypeError), ((np.zeros(3), np.zeros(3)), {}, TypeError),
    ((np.zeros(3),), {"bogus": 1}, TypeError),
])
def test_fast_path_hands_on_errors(rrp, arguments, keywords, error):
    with pytest.raises(error) as raised:
        rrp.M(*arguments, **keywords)
    assert "_general" not in str(raised.value)


def test_out_is_written_in_place_and_returned(rrp):
    """A single call with out= writes the result into it and returns it (the fast path allocates
    nothing); an out= that overlaps an input, is read-only or has another shape goes the general
    path's way (the same bits, or its error)."""
    rng = np.random.default_rng(11)
    q, qd, qdd = rng.uniform(-1, 1, (3, 3))
    for name, args, shape in (("M", (q,), (3, 3)), ("g", (q,), (3,)), ("inverse_dynamics", (q, qd, qdd), (3,)),
                              ("jacobian", (q,), (6, 3))):
        out = np.full(shape, np.nan)
        assert getattr(rrp, name)(*args, out=out) is out
        np.testing.assert_array_equal(out, getattr(rrp, name)(*args))
        assert getattr(rrp, name)(*args, out=None) is not out
    buffer = np.concatenate([q, np.zeros(3)])
    expected = rrp.g(q)
    assert rrp.g(buffer[:3], out=buffer[:3]) is not None  # overlaps its input: computed from a copy
    np.testing.assert_array_equal(buffer[:3], expected)
    frozen = np.empty(3)
    frozen.setflags(write=False)
    for bad, error in ((frozen, TypeError), (np.empty(4), ValueError), (np.empty(3, np.float32), TypeError)):
        with pytest.raises(error):
            rrp.g(q, out=bad)


def test_results_are_never_shared_with_what_a_caller_holds(rrp):
    """A result the caller still holds (itself, a view, a buffer, a weak reference) is never written
    again by a later call; one it has let go of may be handed out again (the pool), but only as
    a fresh-looking array: its shape, dtype and flags whatever a caller did to it before."""
    import weakref

    rng = np.random.default_rng(12)
    states = rng.uniform(-1, 1, (6, 3))
    held = [rrp.M(q) for q in states]
    view = rrp.M(states[0])[0]
    memory = memoryview(rrp.M(states[1]))
    weak = weakref.ref(rrp.M(states[2]))
    for q in rng.uniform(-1, 1, (10, 3)):
        rrp.M(q)
    for q, result in zip(states, held):
        np.testing.assert_array_equal(result, rrp.M(q))
    np.testing.assert_array_equal(view, rrp.M(states[0])[0])
    np.testing.assert_array_equal(np.asarray(memory), rrp.M(states[1]))
    if weak() is not None:
        np.testing.assert_array_equal(weak(), rrp.M(states[2]))
    for change in (lambda a: a.setflags(write=False), lambda a: setattr(a, "shape", (9,)),
                   lambda a: setattr(a, "dtype", np.int64)):
        result = rrp.M(states[3])
        change(result)
        del result
        again = rrp.M(states[3])
        assert again.shape == (3, 3) and again.dtype == np.float64 and again.flags.writeable and again.flags.owndata
        np.testing.assert_array_equal(again, held[3])


def test_a_batch_takes_again_the_result_its_caller_let_go_of(rrp):
    """A batch's new result is the array the function's last batch of that shape returned, once
    nothing refers to it (no name, view, buffer or weak reference), with its shape, dtype and
    flags as made; never one a caller holds, nor one of another shape; the module keeps at most
    _SPARE_BYTES of them, dropping the oldest first."""
    import weakref

    rng = np.random.default_rng(13)
    states, others = rng.uniform(-1, 1, (2, 100, 3))
    first = rrp.M(states)
    made = id(first)
    del first
    again = rrp.M(others)
    assert id(again) == made
    np.testing.assert_array_equal(again, rrp.M(others).copy())
    kept = [rrp.M(states[k:]) for k in (0, 1)]  # held: each a new array
    assert len({id(a) for a in (again, *kept)}) == 3
    np.testing.assert_array_equal(kept[1], kept[0][1:])
    for keep in (lambda a: a[3], memoryview, weakref.ref):
        result = rrp.M(states)
        before, holder = result.copy(), keep(result)
        del result
        rrp.M(others)
        seen = holder() if isinstance(holder, weakref.ref) else holder
        if seen is not None:  # a weakly referred result may be gone
            np.testing.assert_array_equal(np.asarray(seen), before[3] if isinstance(holder, np.ndarray) else before)
        del holder, seen
    for change in (lambda a: a.setflags(write=False), lambda a: setattr(a, "shape", (300, 3)),
                   lambda a: setattr(a, "dtype", np.int64)):
        result = rrp.M(states)
        change(result)
        del result
        again = rrp.M(states)
        assert again.shape == (100, 3, 3) and again.dtype == np.float64 and again.flags.writeable
        np.testing.assert_array_equal(again, rrp.M(states).copy())
    del again
    kept = rrp.M(states)
    weak = weakref.ref(kept)
    del kept
    assert weak() is not None  # kept for the next batch
    limit = rrp._SPARE_BYTES
    try:
        rrp._SPARE_BYTES = weak().nbytes + 100 * 3 * 8 - 1  # M's result and g's do not fit together
        rrp.g(states)
        assert weak() is None  # the oldest dropped
    finally:
        rrp._SPARE_BYTES = limit


def _on_a_terminal(command: list[str], env: dict) -> tuple[int, str, str]:
    """Run ``command`` with its stderr on a pseudo-terminal: (exit status, stdout, what the terminal got)."""
    import pty
    import threading

    master, slave = pty.openpty()
    received = []

    def read() -> None:
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # the child side closed
                return
            if not chunk:
                return
            received.append(chunk)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    run = subprocess.run(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave, env=env,
                         text=True, timeout=600)
    os.close(slave)
    reader.join(timeout=10)
    os.close(master)
    return run.returncode, run.stdout, b"".join(received).decode()


@pytest.mark.slow
def test_the_progress_bar_shows_after_its_delay():
    """Nothing within the delay; then the stage (a timer shows it mid-stage), its bar, and the line
    erased at the end."""
    stream = io.StringIO()
    bar = ProgressBar(stream, delay=1.0)
    bar("dynamics", 0, 0)
    assert stream.getvalue() == ""
    deadline = time.monotonic() + 30
    while not stream.getvalue() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert stream.getvalue() == "\r\x1b[Krrpgen: dynamics..."
    bar("optimize", 1, 4)
    assert stream.getvalue().endswith("\r\x1b[Krrpgen: optimize [######..................] 1/4 kernels")
    bar.clear()
    assert stream.getvalue().endswith("\r\x1b[K")


def test_a_long_build_on_a_terminal_shows_its_progress(tmp_path):
    """On a terminal, once the delay is over (here set to none, so that no machine is too fast for
    it), the stage and a bar of kernels and C units on stderr, erased at the end; --quiet, or stderr
    not a terminal, prints no progress."""
    spec = tmp_path / "arm.yaml"
    spec.write_text(random_arm(17, 3, "standard").replace("name: arm17", "name: slow"))
    env = dict(os.environ, RRPGEN_CACHE_DIR=str(tmp_path / "cache"))
    arguments = ["build", str(spec), "-o", str(tmp_path / "out")]
    command = [sys.executable, "-m", "rrpgen", *arguments]
    undelayed = [sys.executable, "-c", "import sys, rrpgen.cli as cli; cli.ProgressBar.__init__.__defaults__ = (0.0,); "
                 "sys.exit(cli.main(sys.argv[1:]))", *arguments]
    status, out, terminal = _on_a_terminal([*undelayed, "--timings"], env)
    assert status == 0 and "slow: 3 joints" in out and "stages: " in out and "C units: " in out, (out, terminal)
    assert "rrpgen: optimize [" in terminal and " kernels" in terminal, terminal
    assert re.search(r"rrpgen: build \[#+\] (\d+)/\1 C units", terminal), terminal
    assert terminal.endswith("\r\x1b[K")  # the line erased
    status, out, terminal = _on_a_terminal([*command, "--force", "--quiet"], env)
    assert status == 0 and out == "" and terminal == ""
    piped = subprocess.run([*command, "--force"], capture_output=True, text=True, env=env, timeout=600)
    assert piped.returncode == 0 and piped.stderr == "" and "stages: " not in piped.stdout
