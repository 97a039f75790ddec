"""The CasADi back end: its casadi Functions equal the compiled module's kernels, work on SX and MX,
differentiate, take runtime parameters, count the same operations; the CLI target, determinism, the
golden file, and examples/mpc_rrp.py."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest
from support import ROOT, random_arm, relative_error

ca = pytest.importorskip("casadi")

import rrpgen  # noqa: E402
from rrpgen.backends.casadi import emit as emit_casadi  # noqa: E402
from rrpgen.cli import main  # noqa: E402
from rrpgen.compiler import Options, build_casadi, derive_kernels  # noqa: E402
from rrpgen.frontends.robot import load_robot  # noqa: E402
from rrpgen.packages import import_package  # noqa: E402

RRP = ROOT / "examples" / "rrp.yaml"
MPC = ROOT / "examples" / "mpc_rrp.py"
EVERYTHING = {"derivatives": True, "terms": True, "regressor": True}


def pair(spec, out, **options):
    """The compiled module, the CasADi module and the kernels of ``spec``, built with the same options."""
    result = build_casadi(spec, out, Options(**options))
    casadi_module = import_package(result.package, f"{result.package.name}_{result.key[:12]}")
    return rrpgen.build(spec, **options), casadi_module, result.kernels


@pytest.fixture(scope="module")
def rrp(tmp_path_factory):
    return pair(RRP, tmp_path_factory.mktemp("rrp"), **EVERYTHING)


@pytest.fixture(scope="module", params=["standard", "modified"])
def arm5(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(f"arm5-{request.param}")
    spec = folder / "arm.yaml"
    spec.write_text(random_arm({"standard": 5, "modified": 7}[request.param], 5, request.param))
    return pair(spec, folder, derivatives=True, terms=True)  # the regressor is left to rrp, to keep the test short


def numeric(function, arguments) -> tuple[np.ndarray, ...]:
    """The outputs of a casadi Function at numeric ``arguments``, as numpy arrays."""
    result = function(*arguments)
    return tuple(np.array(r.full()) for r in (result if isinstance(result, tuple) else (result,)))


def as_compiled(output: np.ndarray, reference) -> np.ndarray:
    """A casadi output (a matrix) in the shape of the compiled module's result (link poses: (n + 1, 4, 4))."""
    return output.reshape(np.shape(reference))


def compare(compiled, module, kernels, states: int = 4, seed: int = 0, params=None) -> float:
    """The worst relative difference between every casadi Function and the compiled kernel of its name."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    for kernel in kernels.kernels:
        function = getattr(module, kernel.name)
        for _ in range(states):
            arguments = [rng.uniform(-1.5, 1.5, kernels.n) for _ in kernel.inputs]
            extra = {} if params is None else {"params": params}
            expected = getattr(compiled, kernel.name)(*arguments, **extra)
            expected = expected if isinstance(expected, tuple) else (expected,)
            got = numeric(function, arguments + ([] if params is None else [params]))
            assert len(got) == len(expected), kernel.name
            for value, reference in zip(got, expected):
                error = relative_error(as_compiled(value, reference), reference)
                assert error <= 1e-12, f"{kernel.name}: relative error {error:.2e}"
                worst = max(worst, error)
    return worst


@pytest.mark.slow
def test_rrp_functions_equal_the_compiled_module(rrp):
    compiled, module, kernels = rrp
    assert [k.name for k in kernels.kernels] == [name for name in module.__all__ if isinstance(getattr(module, name), ca.Function)]
    compare(compiled, module, kernels)


@pytest.mark.slow
def test_random_arm_functions_equal_the_compiled_module(arm5):
    compare(*arm5)


def test_inputs_outputs_and_shapes(rrp):
    compiled, module, _ = rrp
    n = module.n
    assert (n, module.joint_names) == (compiled.n, compiled.joint_names) == (3, ("theta1", "theta2", "d3"))
    assert module.inertial_parameter_names == compiled.inertial_parameter_names
    np.testing.assert_array_equal(module.inertial_parameters, compiled.inertial_parameters)
    np.testing.assert_array_equal(np.array(module.base_parameter_map), compiled.base_parameter_map)
    assert module.parameter_names == () and module.parameter_values == ()
    expected = {
        "M": (["q"], {"M": (n, n)}),
        "C": (["q", "qd"], {"C": (n, n)}),
        "g": (["q"], {"g": (n, 1)}),
        "inverse_dynamics": (["q", "qd", "qdd"], {"tau": (n, 1)}),
        "forward_dynamics": (["q", "qd", "tau"], {"qdd": (n, 1)}),
        "kinetic_energy": (["q", "qd"], {"T": (1, 1)}),
        "forward_kinematics": (["q"], {"T": (4, 4)}),
        "link_poses": (["q"], {"T": (4 * (n + 1), 4)}),
        "jacobian": (["q"], {"J": (6, n)}),
        "jacobian_dot_qd": (["q", "qd"], {"a": (6, 1)}),
        "terms": (["q", "qd"], {"M": (n, n), "C": (n, n), "g": (n, 1)}),
        "regressor": (["q", "qd", "qdd"], {"Y": (n, len(module.inertial_parameter_names))}),
        "base_regressor": (["q", "qd", "qdd"], {"Y": (n, len(module.base_parameter_names))}),
        "inverse_dynamics_derivatives": (["q", "qd", "qdd"], {"dtau_dq": (n, n), "dtau_dqd": (n, n)}),
        "forward_dynamics_derivatives": (["q", "qd", "tau"], {"dqdd_dq": (n, n), "dqdd_dqd": (n, n), "dqdd_dtau": (n, n)}),
    }
    for name, (inputs, outputs) in expected.items():
        function = getattr(module, name)
        assert function.name() == name and function.name_in() == inputs and function.name_out() == list(outputs)
        assert all(function.size_in(i) == (n, 1) for i in range(len(inputs)))
        assert [function.size_out(i) for i in range(len(outputs))] == list(outputs.values())
        assert function.is_a("SXFunction")


@pytest.mark.parametrize("kind", ["SX", "MX"])
def test_symbolic_use_and_casadi_derivatives(rrp, kind):
    """Called on SX or MX symbols the Functions give expressions; casadi's own jacobians of them equal
    M (d tau / d qdd), M^-1 (d qdd / d tau) and rrpgen's derivative kernels."""
    _, module, _ = rrp
    symbol = getattr(ca, kind).sym
    q, qd, qdd, tau = (symbol(label, module.n) for label in ("q", "qd", "qdd", "tau"))
    inverse = module.inverse_dynamics(q, qd, qdd)
    forward = module.forward_dynamics(q, qd, tau)
    assert isinstance(inverse, getattr(ca, kind))
    check = ca.Function("check", [q, qd, qdd, tau], [
        ca.jacobian(inverse, qdd), ca.jacobian(inverse, q), ca.jacobian(inverse, qd),
        ca.jacobian(forward, tau), ca.jacobian(forward, q), ca.jacobian(forward, qd), inverse,
    ])
    rng = np.random.default_rng(1)
    for _ in range(3):
        state = [rng.uniform(-1.5, 1.5, module.n) for _ in range(4)]
        d_qdd, d_q, d_qd, f_tau, f_q, f_qd, value = (np.array(v.full()) for v in check(*state))
        m = numeric(module.M, state[:1])[0]
        assert relative_error(d_qdd, m) < 1e-12
        assert relative_error(value, numeric(module.inverse_dynamics, state[:3])[0]) < 1e-12
        dtau_dq, dtau_dqd = numeric(module.inverse_dynamics_derivatives, state[:3])
        assert relative_error(d_q, dtau_dq) < 1e-10 and relative_error(d_qd, dtau_dqd) < 1e-10
        dqdd_dq, dqdd_dqd, dqdd_dtau = numeric(module.forward_dynamics_derivatives, [state[0], state[1], state[3]])
        assert relative_error(f_tau, np.linalg.inv(m)) < 1e-10 and relative_error(f_tau, dqdd_dtau) < 1e-10
        assert relative_error(f_q, dqdd_dq) < 1e-10 and relative_error(f_qd, dqdd_dqd) < 1e-10


def test_functions_in_an_opti_problem(rrp):
    """Inverse kinematics through forward_kinematics in casadi.Opti: reach a reachable position."""
    _, module, _ = rrp
    target = np.array(module.forward_kinematics([0.7, 1.1, 0.6]).full())[:3, 3]
    opti = ca.Opti()
    q = opti.variable(module.n)
    opti.minimize(ca.sumsqr(module.forward_kinematics(q)[:3, 3] - target) + 1e-6 * ca.sumsqr(q))
    opti.set_initial(q, [0.5, 1.0, 0.5])
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
    solution = opti.solve()
    assert np.linalg.norm(np.array(module.forward_kinematics(solution.value(q)).full())[:3, 3] - target) < 1e-5


@pytest.mark.slow
def test_runtime_parameters_carry_over(tmp_path):
    compiled, module, kernels = pair(RRP, tmp_path, runtime=("m3", "l3", "g"))
    assert module.parameter_names == compiled.parameter_names == ("m3", "l3", "g")
    assert module.parameter_values == tuple(compiled.parameter_values) == (1.5, 0.5, 9.81)
    assert module.M.name_in() == ["q", "params"] and module.M.size_in(1) == (3, 1)
    compare(compiled, module, kernels, states=2, params=np.array([2.0, 0.6, 9.0]))
    compare(compiled, module, kernels, states=1, params=np.array(module.parameter_values))


@pytest.mark.slow
def test_sx_operation_counts_match_the_c_kernels(rrp, arm5):
    """Each Function's SX algorithm is the C kernel's program: its operations (casadi's instructions
    less inputs, outputs, constants and negations, which the C count takes as free) are never more
    than the kernel's ``ops``, and fewer only by what casadi's on-the-fly simplification drops
    (``(a + b) - b`` is ``a``, ``x + (-x)`` is 0): a few percent over all kernels."""
    free = {ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_NEG}
    for _, module, kernels in (rrp, arm5):
        total = total_c = 0
        for kernel in kernels.kernels:
            function = getattr(module, kernel.name)
            ops = sum(function.instruction_id(k) not in free for k in range(function.n_instructions()))
            assert ops <= kernel.ops, (kernel.name, ops, kernel.ops)
            total, total_c = total + ops, total_c + kernel.ops
        assert total >= 0.95 * total_c, (kernels.name, total, total_c)


@pytest.mark.slow
def test_build_casadi_returns_the_package_imported(rrp, tmp_path):
    out = tmp_path / "out"
    first = rrpgen.build_casadi(RRP, out=out)
    assert (out / "rrp_casadi" / "__init__.py").is_file() and sorted(p.name for p in (out / "rrp_casadi").iterdir()) == ["__init__.py"]
    assert not hasattr(first, "terms")
    second = rrpgen.build_casadi(RRP, out=out, terms=True)  # a rebuild into the same folder
    assert hasattr(second, "terms") and not hasattr(first, "terms") and first.__name__ != second.__name__
    spec = tmp_path / "arm.yaml"
    spec.write_text(random_arm(3, 2, "standard"))
    other = rrpgen.build_casadi(spec, out=out)
    assert other.n == 2 and first.n == 3 and (out / "arm3_casadi").is_dir()
    assert relative_error(np.array(first.M([0.1, 0.2, 0.3]).full()), rrp[0].M([0.1, 0.2, 0.3])) < 1e-12


def test_a_massless_joint_warns_and_gives_nan(tmp_path):
    """Forward dynamics of a robot whose last joint moves no mass has NaN (_NAN) in the package."""
    link = "  - {joint: revolute, mass: 1, inertia: {xx: 1, yy: 1, zz: 1}}\n"
    massless = "  - {joint: revolute, mass: 0, inertia: {xx: 0, yy: 0, zz: 0}}\n"
    spec = tmp_path / "arm.yaml"
    spec.write_text("name: arm\nconvention: standard\nlinks:\n" + link + massless)
    with pytest.warns(RuntimeWarning, match="joint q2 moves no mass"):
        module = rrpgen.build_casadi(spec, out=tmp_path / "out")
    assert "_NAN" in (tmp_path / "out" / "arm_casadi" / "__init__.py").read_text()
    assert not np.all(np.isfinite(np.array(module.forward_dynamics([0.1, 0.2], [0.0, 0.0], [1.0, 1.0]).full())))


def test_cli_writes_the_package_and_its_summary(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["build", str(RRP), "--target", "casadi", "--terms", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "rrp: 3 joints (theta1, theta2, d3)" in text and "operations" in text
    assert re.search(r"\n  terms +[0-9,]+\n", text)
    assert f"package: {out / 'rrp_casadi'}/  (import rrp_casadi with {out} on sys.path)" in text
    assert not (out / "rrp").exists()
    code = (f"import sys; sys.path.insert(0, {str(out)!r}); import rrp_casadi as r; "
            "print(r.n, list(r.joint_names), r.terms.name_out(), float(r.M([0.1, 0.2, 0.3])[2, 2])); "
            "print(sorted(m for m in ('rrpgen', 'sympy', 'cffi', 'jinja2') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                            env=dict(os.environ, PYTHONPATH=""))
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["3 ['theta1', 'theta2', 'd3'] ['M', 'C', 'g'] 1.5", "[]"]


def test_cli_refuses_an_unknown_target(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit:
        main(["build", str(RRP), "--target", "fortran", "-o", str(tmp_path / "out")])
    assert exit.value.code == 2
    assert "argument --target: invalid choice: 'fortran' (choose from 'c', 'casadi', 'jax', 'torch')" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_emit_is_deterministic():
    kernels = derive_kernels(load_robot(RRP), Options(terms=True))
    first = emit_casadi.emit(kernels, "hash")
    assert emit_casadi.emit(kernels, "hash") == first
    code = ("import sys, json; from rrpgen.compiler import derive_kernels, Options; from rrpgen.frontends.robot import load_robot; "
            "from rrpgen.backends.casadi.emit import emit; "
            "print(json.dumps(emit(derive_kernels(load_robot(sys.argv[1]), Options(terms=True)), 'hash')))")
    other = subprocess.run([sys.executable, "-c", code, str(RRP)], env=dict(os.environ, PYTHONHASHSEED="321"),
                           capture_output=True, text=True, check=True, timeout=120)
    assert json.loads(other.stdout) == first


def test_golden_file(request):
    """generated/rrp_casadi/ is what the current code generates for examples/rrp.yaml."""
    robot = load_robot(RRP)
    files = emit_casadi.emit(derive_kernels(robot), robot.key)
    golden = ROOT / "generated" / "rrp_casadi"
    if request.config.getoption("--update-golden"):
        golden.mkdir(exist_ok=True)
        for name, text in files.items():
            (golden / name).write_text(text)
    for name, text in files.items():
        assert (golden / name).read_text() == text, f"{name} differs; rerun with pytest --update-golden"


def run_mpc(*args: str, **kwargs) -> subprocess.CompletedProcess:
    # The subprocess inherits $RRPGEN_CACHE_DIR, which conftest points at the session's private cache.
    return subprocess.run([sys.executable, str(MPC), *args], capture_output=True, text=True, timeout=300, **kwargs)


def number(pattern: str, text: str) -> float:
    match = re.search(pattern + r"\s*([-+0-9.eE]+|nan)", text)
    assert match, f"no {pattern!r} in:\n{text}"
    return float(match.group(1))


@pytest.mark.slow
def test_mpc_example_reaches_the_target_in_simulation():
    pytest.importorskip("scipy")
    start = time.perf_counter()
    result = run_mpc("--no-plots")
    seconds = time.perf_counter() - start
    assert result.returncode == 0, result.stdout + result.stderr
    text = result.stdout
    assert "Ipopt: Solve_Succeeded" in text
    assert number(r"max deviation from the NLP states:", text) < 1e-4
    assert number(r"final tool position error:", text) < 1e-4
    assert number(r"final speed \|qd\(T\)\|:", text) < 1e-3
    assert number(r"largest excursion beyond a joint range:", text) < 1e-3
    assert number(r"torque at its limit in", text) > 0  # the limits bind
    assert seconds < 60, f"the example took {seconds:.1f} s"


@pytest.mark.slow
def test_mpc_example_writes_its_plot(tmp_path):
    pytest.importorskip("scipy")
    pytest.importorskip("matplotlib")
    result = run_mpc("--out", str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert (tmp_path / "mpc_rrp.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_mpc_example_names_a_missing_extra_in_one_line(tmp_path):
    blocker = tmp_path / "casadi"
    blocker.mkdir()
    (blocker / "__init__.py").write_text("raise ImportError('blocked for the test')\n")
    result = run_mpc("--no-plots", env=dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT)])))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.strip() == ("mpc_rrp.py needs casadi and scipy (and matplotlib for its plots): "
                                     "pip install '.[casadi,examples]'")
