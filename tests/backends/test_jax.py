"""The JAX back end: its functions equal the compiled module's kernels (a DH arm with every option,
random arms of both conventions, a tree), under jax.vmap and jax.jit; jax's derivatives equal the
derivative kernels, and forward dynamics' custom derivative its program's; what keeps temporaries;
float32 stays close; runtime parameters; the CLI target and the golden file.
The device is jax's default (``JAX_PLATFORMS`` chooses)."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy
from support import ROOT, random_arm, relative_error

jax = pytest.importorskip("jax")
jnp = pytest.importorskip("jax.numpy")

import rrpgen  # noqa: E402
from rrpgen.arithmetic import count_ops  # noqa: E402
from rrpgen.backends.jax import emit as emit_jax  # noqa: E402
from rrpgen.cli import main  # noqa: E402
from rrpgen.compiler import Options, build_jax, derive_kernels  # noqa: E402
from rrpgen.frontends.robot import load_robot  # noqa: E402
from rrpgen.kernels.optimize import Kernel  # noqa: E402
from rrpgen.packages import import_package  # noqa: E402

RRP = ROOT / "examples" / "rrp.yaml"
TWIN = ROOT / "examples" / "twin_rrp.yaml"
BIPED = ROOT / "examples" / "biped.urdf"
EVERYTHING = {"derivatives": True, "terms": True, "regressor": True}
FLOAT32 = 1e-4
"""How far float32 results (M, tau, kinematics; forward dynamics by its residual) may be from float64,
relative to max(1, |result|): on the Panda at most 7e-7 (forward dynamics as q̈ itself 5e-5; docs/functions.md)."""


@pytest.fixture(autouse=True)
def x64():
    with jax.enable_x64(True):
        yield


def pair(spec, out, **options):
    """The compiled module, the JAX module and the kernels of ``spec``, built with the same options."""
    result = build_jax(spec, out, Options(**options))
    return rrpgen.build(spec, **options), import_package(result.package, f"{result.package.name}_{result.key[:12]}"), result.kernels


@pytest.fixture(scope="module")
def rrp(tmp_path_factory):
    return pair(RRP, tmp_path_factory.mktemp("rrp"), **EVERYTHING)


def arm(convention: str, folder):
    """The pair of a random 5-joint arm in ``convention``, with the derivatives and terms."""
    spec = folder / "arm.yaml"
    spec.write_text(random_arm({"standard": 5, "modified": 7}[convention], 5, convention))
    return pair(spec, folder, derivatives=True, terms=True)


@pytest.fixture(scope="module")
def arm_standard(tmp_path_factory):
    return arm("standard", tmp_path_factory.mktemp("arm-standard"))


@pytest.fixture(scope="module")
def arm_modified(tmp_path_factory):
    return arm("modified", tmp_path_factory.mktemp("arm-modified"))


ROBOTS = pytest.mark.parametrize("robot", ["rrp", pytest.param("arm_standard", marks=pytest.mark.slow),
                                           pytest.param("arm_modified", marks=pytest.mark.slow)])
"""The robots of a test: examples/rrp.yaml with every option, and random arms of both conventions (slow)."""


def states(inputs: int, n: int, count: int, seed: int = 0) -> list[np.ndarray]:
    """``count`` random values of each of ``inputs`` inputs, one (count, n) array per input."""
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1.5, 1.5, (count, n)) for _ in range(inputs)]


def batched(function, arguments, params=None):
    """``function`` over a batch of states by jax.vmap (params shared), as a tuple of numpy arrays."""
    if params is None:
        result = jax.vmap(function)(*arguments)
    else:
        result = jax.vmap(function, in_axes=(*(0,) * len(arguments), None))(*arguments, jnp.asarray(params))
    return tuple(np.asarray(r) for r in (result if isinstance(result, tuple) else (result,)))


def compare(compiled, module, kernels, count: int = 4, params=None) -> None:
    """Every JAX function, vmapped over ``count`` states, equals the compiled kernel to 1e-12."""
    for kernel in kernels.kernels:
        arguments = states(len(kernel.inputs), kernels.n, count)
        expected = getattr(compiled, kernel.name)(*arguments, **({} if params is None else {"params": params}))
        expected = expected if isinstance(expected, tuple) else (expected,)
        got = batched(getattr(module, kernel.name), arguments, params)
        assert len(got) == len(expected), kernel.name
        for value, reference in zip(got, expected):
            assert value.shape == reference.shape and value.dtype == np.float64, kernel.name
            for k in range(count):
                error = relative_error(value[k], reference[k])
                assert error <= 1e-12, f"{kernel.name}: relative error {error:.2e}"


@pytest.mark.slow
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_arm_functions_equal_the_compiled_module(request, convention):
    compare(*request.getfixturevalue(f"arm_{convention}"))


def test_rrp_functions_equal_the_compiled_module(rrp):
    compiled, module, kernels = rrp
    assert [k.name for k in kernels.kernels] == [name for name in module.__all__ if callable(getattr(module, name))]
    assert module.inertial_parameter_names == compiled.inertial_parameter_names
    np.testing.assert_array_equal(np.array(module.base_parameter_map), compiled.base_parameter_map)
    compare(compiled, module, kernels)


@pytest.mark.slow
def test_a_tree_with_several_frames_equals_the_compiled_module(tmp_path):
    compiled, module, kernels = pair(TWIN, tmp_path)
    assert module.frame_names == compiled.frame_names and len(module.frame_names) > 1
    assert module.forward_kinematics(np.zeros(module.n)).shape == (len(module.frame_names), 4, 4)
    compare(compiled, module, kernels, count=2)


@pytest.mark.slow
def test_single_calls_and_jit_equal_the_batch(rrp):
    """One state at a time, eager or under jax.jit, gives the rows of the vmapped batch."""
    _, module, kernels = rrp
    for kernel in kernels.kernels:
        arguments = states(len(kernel.inputs), kernels.n, 2, seed=3)
        function = getattr(module, kernel.name)
        rows = batched(function, arguments)
        calls = (function, jax.jit(function)) if kernel.name in ("inverse_dynamics", "forward_dynamics", "terms") else (function,)
        for k in range(2):
            for call in calls:
                single = call(*(a[k] for a in arguments))
                single = single if isinstance(single, tuple) else (single,)
                for value, row in zip(single, rows):
                    assert relative_error(np.asarray(value), row[k]) <= 1e-13, kernel.name


@ROBOTS
def test_jax_derivatives_equal_the_derivative_kernels(request, robot):
    _, module, kernels = request.getfixturevalue(robot)
    for q, qd, qdd in zip(*states(3, kernels.n, 3, seed=5)):
        d_q, d_qd, d_qdd = jax.jacfwd(module.inverse_dynamics, argnums=(0, 1, 2))(q, qd, qdd)
        dtau_dq, dtau_dqd = module.inverse_dynamics_derivatives(q, qd, qdd)
        assert relative_error(d_q, dtau_dq) < 1e-10 and relative_error(d_qd, dtau_dqd) < 1e-10
        assert relative_error(d_qdd, module.M(q)) < 1e-12
        tau = module.inverse_dynamics(q, qd, qdd)
        f_q, f_qd, f_tau = jax.jacrev(module.forward_dynamics, argnums=(0, 1, 2))(q, qd, tau)
        for value, reference in zip((f_q, f_qd, f_tau), module.forward_dynamics_derivatives(q, qd, tau)):
            assert relative_error(value, reference) < 1e-10
        gradient = jax.grad(module.kinetic_energy, argnums=1)(q, qd)
        assert relative_error(gradient, module.M(q) @ qd) < 1e-12


def along(function, primals, tangents, moving):
    """The tangent of ``function`` at ``primals`` along ``tangents`` of the inputs ``moving`` alone."""
    def of(*values):
        return function(*[values[moving.index(k)] if k in moving else x for k, x in enumerate(primals)])
    return jax.jvp(of, [primals[k] for k in moving], [tangents[k] for k in moving])[1]


def test_forward_dynamics_differentiates_as_the_solution_of_inverse_dynamics(rrp):
    """The tangent of forward_dynamics (M dqdd = dtau - dID at qdd, a custom JVP) equals the tangent
    of its own program (``_forward_dynamics``) along all its inputs and along any of them alone (the
    others symbolic zeros), and in reverse mode."""
    module = rrp[1]
    rng = np.random.default_rng(3)
    primals, tangents = rng.uniform(-1.5, 1.5, (3, 3)), rng.normal(size=(3, 3))
    for moving in ((0, 1, 2), (0,), (1,), (2,), (0, 2)):
        value = along(module.forward_dynamics, primals, tangents, moving)
        assert relative_error(value, along(module._forward_dynamics, primals, tangents, moving)) < 1e-12, moving
    value = jax.jacrev(module.forward_dynamics, argnums=(0, 1, 2))(*primals)
    for got, expected in zip(value, jax.jacrev(module._forward_dynamics, argnums=(0, 1, 2))(*primals)):
        assert relative_error(got, expected) < 1e-10


@pytest.mark.slow
def test_forward_dynamics_differentiates_as_its_program_to_second_order(rrp):
    module = rrp[1]
    primals = np.random.default_rng(3).uniform(-1.5, 1.5, (3, 3))
    value = jax.hessian(module.forward_dynamics, argnums=(0, 1, 2))(*primals)
    reference = jax.hessian(module._forward_dynamics, argnums=(0, 1, 2))(*primals)
    for got, expected in zip(jax.tree.leaves(value), jax.tree.leaves(reference)):
        assert relative_error(got, expected) < 1e-10


@pytest.mark.slow
def test_forward_dynamics_on_a_floating_base_differentiates_as_its_program(tmp_path):
    """On a floating base (the biped) the custom JVP of forward_dynamics equals its program's along
    any tangent of q's entries, and along the base's twist (through integrate) the derivative kernel."""
    compiled = rrpgen.build(BIPED, floating_base=True, derivatives=True)
    module = rrpgen.build_jax(BIPED, tmp_path, floating_base=True, derivatives=True)
    rng = np.random.default_rng(4)
    quaternion = rng.normal(size=4)
    q = np.concatenate([rng.normal(size=3), quaternion / np.linalg.norm(quaternion), rng.uniform(-1, 1, module.n - 6)])
    qd, tau, twist = rng.uniform(-1, 1, (3, module.n))
    primals, tangents = (q, qd, tau), (rng.normal(size=q.size), qd, tau)
    value = along(module.forward_dynamics, primals, tangents, (0, 1, 2))
    assert relative_error(value, along(module._forward_dynamics, primals, tangents, (0, 1, 2))) < 1e-12
    moved = jax.jvp(lambda e: module.forward_dynamics(module.integrate(q, e * twist), qd, tau), (0.0,), (1.0,))[1]
    assert relative_error(moved, compiled.forward_dynamics_derivatives(q, qd, tau)[0] @ twist) < 1e-10


@pytest.mark.slow
@ROBOTS
def test_float32_stays_close_to_float64(request, robot):
    """Float32 inputs give float32 results within FLOAT32 (forward dynamics: its residual M qdd - rhs)."""
    _, module, kernels = request.getfixturevalue(robot)
    q, qd, qdd = states(3, kernels.n, 3, seed=7)
    single = [jnp.asarray(a, jnp.float32) for a in (q, qd, qdd)]
    for name, arguments in (("M", (0,)), ("inverse_dynamics", (0, 1, 2)), ("forward_kinematics", (0,)), ("jacobian", (0,))):
        function = jax.vmap(getattr(module, name))
        low, high = function(*(single[k] for k in arguments)), function(*((q, qd, qdd)[k] for k in arguments))
        assert low.dtype == jnp.float32 and high.dtype == jnp.float64
        for k in range(3):
            assert relative_error(low[k], high[k]) < FLOAT32, name
    tau = jax.vmap(module.inverse_dynamics)(q, qd, qdd)
    low = np.asarray(jax.vmap(module.forward_dynamics)(single[0], single[1], jnp.asarray(tau, jnp.float32)), float)
    for k in range(3):
        m = np.asarray(module.M(q[k]))
        assert float(np.max(np.abs(m @ (low[k] - qdd[k])))) / max(1.0, float(np.max(np.abs(tau[k])))) < FLOAT32
    with jax.enable_x64(False):
        assert module.M(np.zeros(kernels.n)).dtype == jnp.float32


def test_sine_and_cosine_are_within_one_ulp_of_libm_and_differentiate_exactly(rrp):
    """The package's float64 sin and cos (one reduction, two polynomials) against numpy's libm over
    every quadrant up to 2^20 pi/2, at the quadrant boundaries, NaN and infinity; their derivatives
    are each other's; float32 is jax.lax's."""
    module = rrp[1]
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.uniform(-4, 4, 200_000), rng.uniform(-1.6e6, 1.6e6, 200_000),
                        np.arange(-64, 65) * np.pi / 4, np.nextafter(np.arange(-64, 65) * np.pi / 4, np.inf), [0.0, 1e-300]])
    sine, cosine = (np.asarray(value) for value in jax.jit(module._sincos)(jnp.asarray(x)))
    for value, reference in ((sine, np.sin(x)), (cosine, np.cos(x))):
        assert np.max(np.abs(value - reference) / np.spacing(np.abs(reference))) <= 1.0
    assert np.isnan(np.asarray(module._sincos(jnp.array([np.nan, np.inf, -np.inf])))).all()
    point = jnp.asarray(x[:5])
    for function, derivative, second in ((module._sine, module._cosine(point), -module._sine(point)),
                                         (module._cosine, -module._sine(point), -module._cosine(point))):
        assert np.array_equal(jax.jvp(function, (point,), (jnp.ones(5),))[1], derivative)
        assert np.array_equal(jax.vmap(jax.grad(jax.grad(function)))(point), second)
    low = jnp.asarray(x[:1000], jnp.float32)
    assert np.array_equal(module._sine(low), jax.lax.sin(low)) and module._cosine(low).dtype == jnp.float32


def test_a_kernel_of_several_results_computes_its_sines_and_cosines_once(rrp):
    """Inverse dynamics (three results) reads its sines and cosines from one table that XLA computes
    once a state (one reduction in the compiled program, where each result's loop would have its
    own); the kinetic energy (one result) calls _sine and _cosine; the table holds _sincos's values,
    a NaN angle's pair NaN and only that pair; ``_keep`` changes no value (signed zeros, the
    smallest normal, infinities and NaN included; XLA on a CPU flushes subnormals in any operation)
    and passes its tangent and its cotangent through unchanged."""
    module = rrp[1]
    assert "_trigonometry(q_1)" in inspect.getsource(module.inverse_dynamics)
    assert "_trigonometry" not in inspect.getsource(module.kinetic_energy) and "_sine(" in inspect.getsource(module.kinetic_energy)
    if jax.devices()[0].platform == "cpu":
        hlo = jax.jit(jax.vmap(module.inverse_dynamics)).lower(*(jnp.zeros((64, 3)),) * 3).compile().as_text()
        assert hlo.count("round-nearest-even(") == 2  # _sincos's two roundings, once
    sine_0, sine_1, cosine_0, cosine_1 = module._trigonometry(jnp.array(0.5), jnp.array(np.nan))
    assert (sine_0, cosine_0) == tuple(module._sincos(jnp.array(0.5))) and np.isnan([sine_1, cosine_1]).all()
    values = jnp.array([0.0, -0.0, -2.5, 1e300, 2.2250738585072014e-308, np.inf, -np.inf, np.nan])
    assert np.array_equal(module._keep(values), values, equal_nan=True)
    assert np.signbit(module._keep(values)[1])
    assert np.array_equal(jax.jvp(module._keep, (values,), (jnp.arange(8.0),))[1], jnp.arange(8.0))
    assert np.array_equal(jax.grad(lambda x: (module._keep(x) * jnp.arange(8.0)).sum())(values), jnp.arange(8.0))


def test_a_vector_keeps_the_temporaries_its_entries_share():
    """``kept`` chooses the temporary that saves the most operations: x1 (two operations, itself and
    x0) read by both entries, not x0 (one operation, read only through x1) nor x2 (one entry);
    none where no temporary is read by two entries, and no more than asked; a quotient, which XLA
    keeps itself, is not chosen and ends what the others count."""
    q0, q1, x0, x1, x2 = sympy.symbols("q0 q1 x0 x1 x2")
    temps = ((x0, q0 * q1), (x1, x0 + q1), (x2, x1 * q0))
    kernel = Kernel("f", ("q",), "y", "vector", "", temps, (x1 + 1, x2 - 1), 6, 8)
    assert emit_jax.kept(kernel, 5) == {"x1"}
    assert emit_jax.kept(kernel, 0) == set()
    alone = Kernel("f", ("q",), "y", "vector", "", temps, (x2 + 1, q0 - 1), 5, 5)
    assert emit_jax.kept(alone, 5) == set()
    quotient = Kernel("f", ("q",), "y", "vector", "", ((x0, q0 / q1), (x1, x0 * q0), (x2, x0 * q1)), (x1 + 1, x2 - 1), 5, 5)
    assert emit_jax.kept(quotient, 5) == set()
    divided = Kernel("f", ("q",), "y", "vector", "", ((x0, q0 * q1), (x1, (x0 + q1) / q0), (x2, x1 * q0)), (x1 + 1, x2 - 1), 6, 8)
    assert emit_jax.kept(divided, 5) == set()


def test_vectors_and_derivative_kernels_keep_temporaries_and_matrices_do_not(rrp):
    module = rrp[1]
    for name in ("inverse_dynamics", "inverse_dynamics_derivatives", "forward_dynamics_derivatives"):
        assert "_keep(" in inspect.getsource(getattr(module, name)), name
    for name in ("M", "C", "terms", "regressor", "mass_matrix_inverse"):
        assert "_keep(" not in inspect.getsource(getattr(module, name)), name


def greedy(kernel: Kernel, count: int) -> set[str]:
    """``kept`` by its definition, with sets: at each step the first temporary of the largest (its
    entries less one) x (the operations of its cone, back to the inputs or a chosen one)."""
    names = [symbol for symbol, _ in kernel.temps]
    reads = [[names.index(s) for s in expr.free_symbols if s in names] for _, expr in kernel.temps]
    chosen = {k for k, (_, expr) in enumerate(kernel.temps) if emit_jax.expensive(expr)}
    xla = set(chosen)
    for _ in range(count):
        cones: list[set[int]] = []
        for k, read in enumerate(reads):
            cones.append({k}.union(*(cones[r] for r in read if r not in chosen)))
        needs = [set().union(*(cones[r] for r in (names.index(s) for s in expr.free_symbols if s in names)
                               if r not in chosen)) for expr in set(kernel.results)]
        gains = [(sum(k in need for need in needs) - 1) * sum(count_ops(kernel.temps[j][1]) for j in cones[k])
                 for k in range(len(names))]
        best = max(range(len(names)), key=lambda k: (gains[k], -k))
        if gains[best] <= 0:
            break
        chosen.add(best)
    return {names[k].name for k in chosen - xla}


def test_kept_is_its_greedy_definition_on_random_programs():
    """``kept`` (bit sets, a binary counter of readers, gains bounded lazily) chooses what the
    greedy definition chooses, on random programs of sums, products and quotients."""
    rng = np.random.default_rng(7)
    for case in range(40):
        inputs = list(sympy.symbols("q0:3"))
        symbols, temps = list(inputs), []
        for k in range(int(rng.integers(5, 40))):
            a, b = (symbols[int(i)] for i in rng.integers(0, len(symbols), 2))
            expr = (a + b, a * b, a - 2 * b, a / (b + 3))[int(rng.integers(0, 4 if case % 2 else 3))]
            temps.append((sympy.Symbol(f"x{k}"), expr))
            symbols.append(temps[-1][0])
        results = tuple(sum(symbols[int(i)] for i in rng.integers(len(inputs), len(symbols), 3)) for _ in range(6))
        kernel = Kernel("f", ("q",), "y", "vector", "", tuple(temps), results, 0, 0)
        for count in (1, 3, 10):
            assert emit_jax.kept(kernel, count) == greedy(kernel, count), (case, count)
    assert emit_jax.readers([0b101, 0b110, 0b100]) == [0b111, 0b100]  # counts 1, 1, 3


@pytest.mark.slow
def test_runtime_parameters(tmp_path):
    compiled, module, kernels = pair(RRP, tmp_path, runtime=("m3",))
    assert module.parameter_names == ("m3",) and module.parameter_values == (1.5,)
    compare(compiled, module, kernels, count=2, params=np.array([2.5]))
    q = np.array([0.1, 0.2, 0.3])
    assert relative_error(module.M(q), compiled.M(q)) < 1e-12  # params defaults to the spec's values
    dM = jax.jacfwd(module.M, argnums=1)(q, jnp.array([2.5]))  # M is affine in a mass
    assert relative_error(dM[..., 0], (compiled.M(q, params=[2.5]) - compiled.M(q)) / 1.0) < 1e-12
    state = (q, np.array([0.4, -0.5, 0.6]), np.array([1.0, -2.0, 3.0]), np.array([2.5]))
    for moving in ((3,), (0, 3)):
        value = along(module.forward_dynamics, state, (*np.eye(3)[:3], np.ones(1)), moving)
        assert relative_error(value, along(module._forward_dynamics, state, (*np.eye(3)[:3], np.ones(1)), moving)) < 1e-12


def test_bad_shapes_are_refused(rrp):
    with pytest.raises(ValueError, match=r"q must have shape \(3,\), got \(2, 3\); use jax.vmap"):
        rrp[1].M(np.zeros((2, 3)))


def test_on_the_default_device(rrp):
    device = jax.devices()[0]
    if device.platform == "cpu":
        pytest.skip("no accelerator: jax's default device is the CPU")
    value = jax.jit(jax.vmap(rrp[1].inverse_dynamics))(*(jnp.ones((8, 3)),) * 3)
    assert value.devices() == {device}
    assert relative_error(np.asarray(value), rrp[0].inverse_dynamics(*(np.ones((8, 3)),) * 3)) < 1e-12


def test_cli_writes_a_package_that_needs_only_jax(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["build", str(RRP), "--target", "jax", "--terms", "-o", str(out)]) == 0
    assert f"package: {out / 'rrp_jax'}/  (import rrp_jax with {out} on sys.path)" in capsys.readouterr().out
    code = (f"import sys; sys.path.insert(0, {str(out)!r}); import rrp_jax as r; "
            "print(r.n, [a.shape for a in r.terms([0.1, 0.2, 0.3], [0, 0, 0])], float(r.M([0.1, 0.2, 0.3])[2, 2])); "
            "print(sorted(m for m in ('rrpgen', 'sympy', 'cffi', 'jinja2', 'torch') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                            env=dict(os.environ, PYTHONPATH=""))
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["3 [(3, 3), (3, 3), (3,)] 1.5", "[]"]


def test_emit_is_deterministic_and_the_golden_file(request):
    """generated/rrp_jax/ is what the current code generates for examples/rrp.yaml, every time."""
    robot = load_robot(RRP)
    options = Options(coriolis=emit_jax.CORIOLIS)  # what build_jax derives: C as Newton-Euler's columns
    files = emit_jax.emit(derive_kernels(robot, options), robot.key)
    assert emit_jax.emit(derive_kernels(robot, options), robot.key) == files
    golden = ROOT / "generated" / "rrp_jax"
    if request.config.getoption("--update-golden"):
        golden.mkdir(exist_ok=True)
        for name, text in files.items():
            (golden / name).write_text(text)
    for name, text in files.items():
        assert (golden / name).read_text() == text, f"{name} differs; rerun with pytest --update-golden"
