"""Built robots travel: a module from rrpgen.build and its functions pickle as the description's
content and the build options, and another process builds the same robot from them; the Dask
example runs on a LocalCluster of two worker processes."""

from __future__ import annotations

import multiprocessing
import pickle
import re
import subprocess
import sys

import numpy as np
import pytest
from support import ROOT

import rrpgen
from rrpgen.cli import main
from rrpgen.frontends.spec import SpecError
from rrpgen.remote import Build, load

EXAMPLES = ROOT / "examples"
STATE = np.array([0.1, -0.4, 0.3, -1.2, 0.5, 1.1, -0.2])


def in_a_fresh_process(payload: bytes, code: str) -> str:
    """Run ``code`` with ``payload`` unpickled as ``x`` in a new interpreter; its standard output."""
    script = f"import pickle, sys, numpy as np; x = pickle.loads(sys.stdin.buffer.read()); {code}"
    result = subprocess.run([sys.executable, "-c", script], input=payload, capture_output=True, timeout=300)
    assert result.returncode == 0, result.stderr.decode()
    return result.stdout.decode()


@pytest.mark.slow
def test_functions_and_modules_pickle_as_their_build(tmp_path):
    module = rrpgen.build(EXAMPLES / "panda_urdf.yaml")  # a YAML spec pointing at a URDF: both files travel
    function = pickle.loads(pickle.dumps(module.inverse_dynamics))
    assert function is module.inverse_dynamics  # in the same process: the same build
    expected = module.inverse_dynamics(STATE, STATE, STATE)
    printed = in_a_fresh_process(pickle.dumps(module.inverse_dynamics),
                                 "print(repr(x(np.array(%r), np.array(%r), np.array(%r)).tolist()))" % ((STATE.tolist(),) * 3))
    np.testing.assert_array_equal(eval(printed), expected)
    printed = in_a_fresh_process(pickle.dumps(module), "print(x.n, x.joint_names[0], type(x.M).__name__)")
    assert printed.split() == ["7", "panda_joint1", "builtin_function_or_method"]


@pytest.mark.slow
def test_options_travel_too(tmp_path):
    module = rrpgen.build(EXAMPLES / "rrp.yaml", runtime=["m3"], terms=True)
    clone = pickle.loads(pickle.dumps(module, protocol=pickle.HIGHEST_PROTOCOL))
    assert clone is module and module.parameter_names == ("m3",)
    printed = in_a_fresh_process(pickle.dumps(module.terms), "print(x(np.zeros(3), np.ones(3), params=[2.0])[2].tolist())")
    np.testing.assert_allclose(eval(printed), module.terms(np.zeros(3), np.ones(3), params=[2.0])[2], rtol=0, atol=0)


def _apply(function, q):
    return function(q)


def test_a_spawned_process_pool():
    module = rrpgen.build(EXAMPLES / "rrp.yaml")
    rows = np.random.default_rng(1).uniform(-1, 1, (4, 3))
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        results = pool.starmap(_apply, [(module.g, row) for row in rows])
    np.testing.assert_array_equal(np.array(results), module.g(rows))


def test_a_module_imported_from_a_folder_says_how(tmp_path):
    assert main(["build", str(EXAMPLES / "rrp.yaml"), "-o", str(tmp_path)]) == 0
    code = (f"import sys, pickle; sys.path.insert(0, {str(tmp_path)!r}); import rrp\n"
            "try:\n    pickle.dumps(rrp)\nexcept TypeError as error:\n    print(error)")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert "was imported from a folder, not made by rrpgen.build" in result.stdout, result.stderr


def test_a_build_cannot_write_outside_its_folder():
    with pytest.raises(SpecError, match="outside its folder"):
        load((("../../etc/robot.yaml", b"name: x\n"),), (), rrpgen.build)


def test_builds_compare_by_content():
    files = (("arm.yaml", (EXAMPLES / "rrp.yaml").read_bytes()),)
    assert Build(files, (), rrpgen.build) == Build(files, (), rrpgen.build) and pickle.loads(pickle.dumps(Build(files, (), rrpgen.build))).n == 3


@pytest.mark.slow
def test_the_dask_example_on_two_worker_processes():
    pytest.importorskip("dask.distributed")
    result = subprocess.run([sys.executable, str(EXAMPLES / "dask_sweep.py"), "--states", "6000", "--chunk", "1500",
                             "--workers", "2", "--sample", "200"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "2 Dask workers (LocalCluster processes)" in result.stdout
    difference = float(re.search(r"max relative difference ([-+0-9.e]+)", result.stdout).group(1))
    assert difference <= 1e-12
