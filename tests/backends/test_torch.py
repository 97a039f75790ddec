"""The PyTorch back end: its functions equal the compiled module's kernels over batches (a DH arm
with every option, random arms of both conventions, a tree); any batch shape broadcasts; autograd
equals the derivative kernels; float32 stays close; runtime parameters; torch.compile; the CLI
target and the golden file.  The device is ``$RRPGEN_TEST_DEVICE`` (default cpu)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from support import ROOT, random_arm, relative_error

torch = pytest.importorskip("torch")

import rrpgen  # noqa: E402
from rrpgen.backends.torch import emit as emit_torch  # noqa: E402
from rrpgen.cli import main  # noqa: E402
from rrpgen.compiler import Options, build_torch, derive_kernels  # noqa: E402
from rrpgen.frontends.robot import load_robot  # noqa: E402
from rrpgen.packages import import_package  # noqa: E402

RRP = ROOT / "examples" / "rrp.yaml"
TWIN = ROOT / "examples" / "twin_rrp.yaml"
EVERYTHING = {"derivatives": True, "terms": True, "regressor": True}
DEVICE = os.environ.get("RRPGEN_TEST_DEVICE", "cpu")
FLOAT32 = 1e-4
"""How far float32 results (M, tau, kinematics; forward dynamics by its residual) may be from float64,
relative to max(1, |result|): on the Panda at most 7e-7 (forward dynamics as q̈ itself 5e-5; docs/functions.md)."""


def pair(spec, out, **options):
    """The compiled module, the torch module and the kernels of ``spec``, built with the same options."""
    result = build_torch(spec, out, Options(**options))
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


def tensor(array, dtype=torch.float64) -> torch.Tensor:
    return torch.as_tensor(np.asarray(array), dtype=dtype, device=DEVICE)


def outputs(result) -> tuple[np.ndarray, ...]:
    return tuple(r.detach().cpu().numpy() for r in (result if isinstance(result, tuple) else (result,)))


def compare(compiled, module, kernels, count: int = 4, params=None) -> None:
    """Every torch function, over a batch of ``count`` states, equals the compiled kernel to 1e-12."""
    for kernel in kernels.kernels:
        arguments = states(len(kernel.inputs), kernels.n, count)
        expected = getattr(compiled, kernel.name)(*arguments, **({} if params is None else {"params": params}))
        expected = expected if isinstance(expected, tuple) else (expected,)
        got = outputs(getattr(module, kernel.name)(*map(tensor, arguments), *(() if params is None else (tensor(params),))))
        assert len(got) == len(expected), kernel.name
        for value, reference in zip(got, expected):
            assert value.shape == reference.shape and value.dtype == np.float64, kernel.name
            for k in range(count):
                error = relative_error(value[k], reference[k])
                assert error <= 1e-12, f"{kernel.name}: relative error {error:.2e}"


def test_rrp_functions_equal_the_compiled_module(rrp):
    compiled, module, kernels = rrp
    assert [k.name for k in kernels.kernels] == [name for name in module.__all__ if callable(getattr(module, name))]
    compare(compiled, module, kernels)


@pytest.mark.slow
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_arm_functions_equal_the_compiled_module(request, convention):
    compare(*request.getfixturevalue(f"arm_{convention}"))


@pytest.mark.slow
def test_a_tree_with_several_frames_equals_the_compiled_module(tmp_path):
    compiled, module, kernels = pair(TWIN, tmp_path)
    assert module.frame_names == compiled.frame_names and len(module.frame_names) > 1
    assert module.forward_kinematics(torch.zeros(2, module.n)).shape == (2, len(module.frame_names), 4, 4)
    compare(compiled, module, kernels, count=2)


def test_batch_shapes_broadcast_and_equal_single_calls(rrp):
    """Inputs of shapes (2, 3, n), (n,) and (2, 1, n) broadcast to a (2, 3) batch whose entries are the single calls."""
    _, module, kernels = rrp
    rng = np.random.default_rng(2)
    q, qd, qdd = tensor(rng.uniform(-1, 1, (2, 3, 3))), tensor(rng.uniform(-1, 1, 3)), tensor(rng.uniform(-1, 1, (2, 1, 3)))
    for kernel in kernels.kernels:
        arguments = {"q": q, "qd": qd, "qdd": qdd, "tau": qdd}
        batch = outputs(getattr(module, kernel.name)(*(arguments[label] for label in kernel.inputs)))
        for i in range(2):
            for j in range(3):
                single = {"q": q[i, j], "qd": qd, "qdd": qdd[i, 0], "tau": qdd[i, 0]}
                one = outputs(getattr(module, kernel.name)(*(single[label] for label in kernel.inputs)))
                for value, row in zip(one, batch):
                    assert row.shape[:2] == (2, 3) and relative_error(value, row[i, j]) <= 1e-14, kernel.name


@ROBOTS
def test_autograd_equals_the_derivative_kernels(request, robot):
    _, module, kernels = request.getfixturevalue(robot)
    jacobian = torch.autograd.functional.jacobian
    for q, qd, qdd in zip(*(tensor(a) for a in states(3, kernels.n, 3, seed=5))):
        d_q, d_qd, d_qdd = jacobian(module.inverse_dynamics, (q, qd, qdd))
        dtau_dq, dtau_dqd = outputs(module.inverse_dynamics_derivatives(q, qd, qdd))
        assert relative_error(d_q.cpu(), dtau_dq) < 1e-10 and relative_error(d_qd.cpu(), dtau_dqd) < 1e-10
        assert relative_error(d_qdd.cpu(), module.M(q).cpu()) < 1e-12
        tau = module.inverse_dynamics(q, qd, qdd)
        for value, reference in zip(jacobian(module.forward_dynamics, (q, qd, tau)),
                                    outputs(module.forward_dynamics_derivatives(q, qd, tau))):
            assert relative_error(value.cpu(), reference) < 1e-10


@ROBOTS
def test_float32_stays_close_to_float64(request, robot):
    """Float32 inputs give float32 results within FLOAT32 (forward dynamics: its residual M qdd - tau)."""
    _, module, kernels = request.getfixturevalue(robot)
    high = [tensor(a) for a in states(3, kernels.n, 3, seed=7)]
    low = [a.float() for a in high]
    for name, count in (("M", 1), ("inverse_dynamics", 3), ("forward_kinematics", 1), ("jacobian", 1)):
        value, reference = getattr(module, name)(*low[:count]), getattr(module, name)(*high[:count])
        assert value.dtype == torch.float32 and reference.dtype == torch.float64
        for k in range(3):
            assert relative_error(value[k].cpu(), reference[k].cpu()) < FLOAT32, name
    tau = module.inverse_dynamics(*high)
    qdd = module.forward_dynamics(low[0], low[1], tau.float()).double()
    residual = (module.M(high[0]) @ (qdd - high[2]).unsqueeze(-1)).squeeze(-1)
    for k in range(3):
        assert float(residual[k].abs().max()) / max(1.0, float(tau[k].abs().max())) < FLOAT32


@pytest.mark.slow
def test_runtime_parameters(tmp_path):
    compiled, module, kernels = pair(RRP, tmp_path, runtime=("m3",))
    assert module.parameter_names == ("m3",) and module.parameter_values == (1.5,)
    compare(compiled, module, kernels, count=2, params=np.array([2.5]))
    q = tensor([0.1, 0.2, 0.3])
    assert relative_error(module.M(q).cpu(), compiled.M(q.cpu().numpy())) < 1e-12  # params defaults to the spec's values
    masses = tensor([[2.5], [3.0]])  # a batch of parameters
    assert relative_error(module.M(q, masses)[1].cpu(), compiled.M(q.cpu().numpy(), params=[3.0])) < 1e-12


def test_bad_shapes_are_refused(rrp):
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 3\), got \(2, 2\)"):
        rrp[1].M(torch.zeros(2, 2))


@pytest.mark.slow
def test_torch_compile(rrp):
    compiled, module, _ = rrp
    function = torch.compile(module.inverse_dynamics)
    arguments = states(3, 3, 16, seed=9)
    assert relative_error(outputs(function(*map(tensor, arguments)))[0], compiled.inverse_dynamics(*arguments)) < 1e-12


def test_on_cuda(rrp):
    if DEVICE != "cuda" or not torch.cuda.is_available():
        pytest.skip("no GPU: set RRPGEN_TEST_DEVICE=cuda on a machine with CUDA")
    value = rrp[1].inverse_dynamics(*(torch.ones(8, 3, device="cuda", dtype=torch.float64),) * 3)
    assert value.device.type == "cuda"
    assert relative_error(value.cpu(), rrp[0].inverse_dynamics(*(np.ones((8, 3)),) * 3)) < 1e-12


def test_cli_writes_a_package_that_needs_only_torch(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["build", str(RRP), "--target", "torch", "--terms", "-o", str(out)]) == 0
    assert f"package: {out / 'rrp_torch'}/  (import rrp_torch with {out} on sys.path)" in capsys.readouterr().out
    code = (f"import sys; sys.path.insert(0, {str(out)!r}); import rrp_torch as r, torch; "
            "print(r.n, [tuple(a.shape) for a in r.terms(torch.zeros(5, 3), torch.zeros(5, 3))], "
            "float(r.M([0.1, 0.2, 0.3])[2, 2])); "
            "print(sorted(m for m in ('rrpgen', 'cffi', 'jinja2', 'jax') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                            env=dict(os.environ, PYTHONPATH=""))
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == ["3 [(5, 3, 3), (5, 3, 3), (5, 3)] 1.5", "[]"]


def test_emit_is_deterministic_and_the_golden_file(request):
    """generated/rrp_torch/ is what the current code generates for examples/rrp.yaml, every time."""
    robot = load_robot(RRP)
    options = Options(coriolis=emit_torch.CORIOLIS)  # what build_torch derives: C as Newton-Euler's columns
    files = emit_torch.emit(derive_kernels(robot, options), robot.key)
    assert emit_torch.emit(derive_kernels(robot, options), robot.key) == files
    golden = ROOT / "generated" / "rrp_torch"
    if request.config.getoption("--update-golden"):
        golden.mkdir(exist_ok=True)
        for name, text in files.items():
            (golden / name).write_text(text)
    for name, text in files.items():
        assert (golden / name).read_text() == text, f"{name} differs; rerun with pytest --update-golden"
