"""Runtime parameters: a build that takes spec parameters as inputs gives the same numbers as a
rebuild with those values compiled in (and as Pinocchio), for one state, batches with one set or a
set per state, and threads; bad names and bad params are refused with one clear line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import ROOT, assert_matches_single

import rrpgen
from rrpgen.cli import main
from rrpgen.frontends.spec import SpecError, parse_spec
from rrpgen.testing.pinocchio import PinocchioArm

EXAMPLES = ROOT / "examples"
RRP = (EXAMPLES / "rrp.yaml").read_text()
KERNELS = {"M": 1, "C": 2, "g": 1, "inverse_dynamics": 3, "forward_dynamics": 3, "kinetic_energy": 2,
           "potential_energy": 1, "forward_kinematics": 1, "link_poses": 1, "jacobian": 1, "jacobian_dot_qd": 2}


def with_values(text: str, values: dict[str, float]) -> str:
    """The spec ``text`` with the parameters in ``values`` given those values."""
    for name, value in values.items():
        text, count = re.subn(rf"^(\s+{name}:)\s*[^\s#]+", rf"\g<1> {value!r}", text, count=1, flags=re.M)
        assert count == 1, name
    return text


def build(text: str, tmp_path, name: str, **options):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text.replace("name: rrp", f"name: {name}", 1))
    return rrpgen.build(path, **options)


def states(n: int, count: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1, 1, (count, n)) for _ in range(3)]


@pytest.mark.slow
def test_every_kernel_equals_a_rebuild(tmp_path):
    """rrp with link 3's mass and link 2's offset d2 (in the geometry) at run time."""
    runtime = build(RRP, tmp_path, "rrp_runtime", runtime=["m3", "d2"])
    assert runtime.parameter_names == ("m3", "d2")
    np.testing.assert_array_equal(runtime.parameter_values, [1.5, 0.15])
    default, changed = build(RRP, tmp_path, "rrp_default"), build(with_values(RRP, {"m3": 2.75, "d2": 0.3}), tmp_path, "rrp_changed")
    q, qd, third = states(3, 20)
    for kernel, arity in KERNELS.items():
        args = [q, qd, third][:arity]
        for params, reference in (([1.5, 0.15], default), ([2.75, 0.3], changed)):
            expected = getattr(reference, kernel)(*args)
            np.testing.assert_allclose(getattr(runtime, kernel)(*args, params=params), expected, rtol=1e-12, atol=1e-12)
            single = getattr(runtime, kernel)(*[a[4] for a in args], params=np.array(params))
            np.testing.assert_allclose(single, expected[4], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(getattr(runtime, kernel)(*args), getattr(runtime, kernel)(*args, params=[1.5, 0.15]))


@pytest.mark.slow
def test_a_set_per_state_and_threads(tmp_path):
    module = build(RRP, tmp_path, "rrp_all", runtime="all")
    assert len(module.parameter_names) == len(parse_spec(RRP).parameters)
    rng = np.random.default_rng(3)
    count = 5000
    q, qd, qdd = states(3, count, 1)
    params = module.parameter_values * rng.uniform(0.5, 1.5, (count, len(module.parameter_names)))
    tau = module.inverse_dynamics(q, qd, qdd, params=params)
    for k in (0, 1234, count - 1):
        assert_matches_single(tau[k], module.inverse_dynamics(q[k], qd[k], qdd[k], params=params[k]), what=f"state {k}")
    np.testing.assert_array_equal(module.inverse_dynamics(q, qd, qdd, params=params, threads=2), tau)
    np.testing.assert_array_equal(module.inverse_dynamics(q, qd, qdd, params=params, threads=1), tau)
    out = np.empty((count, 3))
    assert module.inverse_dynamics(q, qd, qdd, params=params, out=out) is out
    np.testing.assert_array_equal(out, tau)
    shared = module.M(q, params=params[7], threads=2)
    assert_matches_single(shared[9], module.M(q[9], params=params[7]), what="M, shared params")
    for name, inputs in (("M", (q[0],)), ("g", (q[0],)), ("inverse_dynamics", (q[0], qd[0], qdd[0]))):
        function = getattr(module, name)
        single = function(*inputs, params=params[0])
        for start in range(len(module.parameter_names) - single.size + 1):  # out= over params: computed from a copy
            buffer = params[0].copy()
            out = buffer[start:start + single.size].reshape(single.shape)
            assert function(*inputs, params=buffer, out=out) is out
            np.testing.assert_array_equal(out, single, err_msg=f"{name}, out= at params[{start}:]")
        clear = np.empty_like(single)
        assert function(*inputs, params=params[0], out=clear) is clear  # the fast path
        np.testing.assert_array_equal(clear, single)


@pytest.mark.slow
def test_panda_payload_against_pinocchio(tmp_path):
    """A payload at link 7's centre of mass as a runtime parameter of the Panda."""
    text = (EXAMPLES / "panda.yaml").read_text().replace("parameters:\n", "parameters:\n  payload: 0.0\n", 1)
    text = re.sub(r"(- name: q7\n(?:.*\n)*?\s+mass:\s*)([0-9.eE+-]+)", r"\g<1>\g<2> + payload", text, count=1)
    assert "+ payload" in text
    path = tmp_path / "panda_payload.yaml"
    path.write_text(text.replace("name: panda", "name: panda_payload", 1))
    module = rrpgen.build(path, runtime=["payload"])
    q, qd, qdd = states(7, 10, 2)
    for payload in (0.0, 0.5, 3.0):
        oracle = PinocchioArm(parse_spec(with_values(text, {"payload": payload})))
        for k in range(10):
            expected = oracle.tau(q[k], qd[k], qdd[k])
            np.testing.assert_allclose(module.inverse_dynamics(q[k], qd[k], qdd[k], params=[payload]), expected,
                                       rtol=1e-10, atol=1e-10)
            np.testing.assert_allclose(module.forward_dynamics(q[k], qd[k], expected, params=[payload]), qdd[k],
                                       rtol=1e-9, atol=1e-9)
    header = (Path(module.__file__).parent / "panda_payload.h").read_text()
    assert "#define PANDA_PAYLOAD_NPARAMS 1 /* params: [0] payload (spec value 0.0) */" in header


@pytest.mark.slow
def test_regressor_with_runtime_masses(tmp_path):
    module = build(RRP, tmp_path, "rrp_masses", runtime=["m2", "m3"], regressor=True)
    q, qd, qdd = states(3, 10, 4)
    np.testing.assert_allclose(module.base_regressor(q, qd, qdd, params=[1.0, 2.0]) @ module.base_parameters(),
                               module.inverse_dynamics(q, qd, qdd), rtol=1e-12, atol=1e-12)


def test_bad_runtime_names(tmp_path, capsys):
    with pytest.raises(SpecError, match=r"runtime\[1\]: 'm33' is not a parameter; did you mean 'm3'\?"):
        parse_spec(RRP.replace("parameters:", "runtime: [m1, m33]\nparameters:", 1))
    with pytest.raises(SpecError, match=r"runtime\[1\]: parameter 'm1' is listed twice"):
        parse_spec(RRP.replace("parameters:", "runtime: [m1, m1]\nparameters:", 1))
    with pytest.raises(SpecError, match="runtime: expected a list of parameter names or all, got 3"):
        parse_spec(RRP.replace("parameters:", "runtime: 3\nparameters:", 1))
    defined = RRP.replace("  m3: 1.5", "  m3: 1.5\n  m3b: 2*m3", 1)
    with pytest.raises(SpecError, match="parameter 'm3b' is defined from runtime parameter 'm3'; make 'm3b' runtime too"):
        parse_spec(defined.replace("parameters:", "runtime: [m3]\nparameters:", 1))
    spec = tmp_path / "rrp.yaml"
    spec.write_text(RRP)
    for argv, expected in (
        (["build", str(spec), "--runtime", "mass3"], "--runtime: 'mass3' is not a parameter; expected one of h1,"),
        (["build", str(EXAMPLES / "ur5.urdf"), "--runtime", "m1"], "--runtime: ur5 is read from a URDF, which has no named parameters"),
        (["build", str(spec), "--runtime", "d2", "--regressor"], "--regressor: runtime parameter 'd2' sets the geometry"),
    ):
        assert main([*argv, "-o", str(tmp_path / "out")]) != 0
        err = capsys.readouterr().err
        assert expected in err and "Traceback" not in err and len(err.strip().splitlines()) <= 3, err
    with pytest.raises(SystemExit) as exit:  # argparse's own usage error
        main(["build", str(spec), "--runtime", "m3,,l3"])
    assert exit.value.code == 2
    assert "expected comma-separated names, got 'm3,,l3'" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_bad_params_are_refused(tmp_path):
    module = build(RRP, tmp_path, "rrp_bad", runtime=["m3"])
    q = np.zeros(3)
    with pytest.raises(ValueError, match=r"params must have shape \(1,\) or \(N, 1\), got \(2,\)"):
        module.g(q, params=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"params has shape \(4, 1\) but q has shape \(3, 3\)"):
        module.g(np.zeros((3, 3)), params=np.ones((4, 1)))
    with pytest.raises(ValueError, match=r"params has shape \(1, 1\) but q has shape \(3,\)"):
        module.g(q, params=np.ones((1, 1)))
    with pytest.raises(TypeError, match="params must be real numbers"):
        module.g(q, params=[1j])
    with pytest.raises(TypeError, match="params must be real numbers"):
        module.g(q, params=["heavy"])


@pytest.mark.slow
def test_the_spec_names_them_and_the_command_line_adds(tmp_path, capsys):
    text = RRP.replace("parameters:", "runtime: [m3]\nparameters:", 1)
    assert parse_spec(text).runtime == ("m3",)
    path = tmp_path / "rrp.yaml"
    path.write_text(text)
    assert rrpgen.build(path).parameter_names == ("m3",)
    assert main(["build", str(path), "--runtime", "d2,m3", "-o", str(tmp_path / "out")]) == 0
    header = (tmp_path / "out" / "rrp" / "rrp.h").read_text()
    assert "#define RRP_NPARAMS 2 /* params: [0] m3 (spec value 1.5), [1] d2 (spec value 0.15) */" in header
    assert "void rrp_M_batch(size_t count, const double *q, const double *params, size_t params_step, double *M);" in header


_VALUES = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
                       lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=3),
                       max_leaves=8)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True)
@given(runtime=_VALUES | st.lists(st.sampled_from(["m1", "m3", "d2", "all", "mass3", "m3b", ""]), max_size=4))
def test_any_runtime_value_is_taken_or_refused_in_one_line(runtime):
    """Whatever a spec's runtime: holds, the reader accepts it (names of parameters, or all) or
    raises one SpecError line that names the key; never another exception."""
    text = RRP.replace("  m3: 1.5", "  m3: 1.5\n  m3b: 2*m3", 1).replace("parameters:", "runtime: X\nparameters:", 1)
    text = text.replace("runtime: X", "runtime: " + json.dumps(runtime))
    try:
        spec = parse_spec(text)
    except SpecError as error:
        message = str(error)
        assert "\n" not in message and "runtime" in message, message
    else:
        names = {symbol.name for symbol, _ in spec.parameters}
        assert set(spec.runtime) <= names and len(set(spec.runtime)) == len(spec.runtime)
        assert runtime in ("all", ["all"]) or list(spec.runtime) == runtime
