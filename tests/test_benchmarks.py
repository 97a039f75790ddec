"""The C++ benchmark (benchmarks/vs_codegen/run.py) says what it lacks and exits 0: it never fails
for want of a compiler or of the wheels that carry Pinocchio's, CppAD's and Eigen's headers."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

from support import ROOT

SCRIPT = ROOT / "benchmarks" / "vs_codegen" / "run.py"


def load_script():
    spec = importlib.util.spec_from_file_location("vs_codegen_run", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_each_missing_wheel_is_named(tmp_path):
    script = load_script()
    lacking = script.missing(tmp_path)
    for what in script.NEEDED:
        assert what in lacking
    (tmp_path / "include" / "eigen3" / "Eigen").mkdir(parents=True)
    (tmp_path / "include" / "eigen3" / "Eigen" / "Core").write_text("")
    assert "Eigen (cmeel-eigen)" not in script.missing(tmp_path)


def test_without_compilers_it_says_so_and_exits_0(tmp_path):
    done = subprocess.run([sys.executable, str(SCRIPT), "--work", str(tmp_path / "work")], capture_output=True,
                          text=True, env={"PATH": str(tmp_path)}, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "cannot build without gcc, g++" in done.stdout and "nothing timed" in done.stdout
    assert not (tmp_path / "work").exists()
