"""examples/identify.py recovers the Panda's base parameters exactly without noise and predicts torques with it."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys

import pytest
from support import ROOT

SCRIPT = ROOT / "examples" / "identify.py"
HAVE_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None
PLOTS = ("identify_validation_torques.png", "identify_parameter_errors.png")


def run(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    # The subprocess inherits $RRPGEN_CACHE_DIR, which conftest points at the session's private cache.
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=300, env=env)


def number(pattern: str, text: str) -> float:
    match = re.search(pattern + r"\s*([-+0-9.eE]+|nan)", text)
    assert match, f"no {pattern!r} in:\n{text}"
    return float(match.group(1))


@pytest.fixture(scope="module")
def noisy(tmp_path_factory):
    """One default run (1 % torque noise), with its plots in a folder of its own when matplotlib is there."""
    out = tmp_path_factory.mktemp("identify-plots")
    result = run("--out", str(out)) if HAVE_MATPLOTLIB else run("--no-plots")
    return result, out


@pytest.mark.slow
def test_noise_free_identification_recovers_beta():
    result = run("--noise", "0", "--no-plots")
    assert result.returncode == 0, result.stdout + result.stderr
    assert number(r"max relative error of beta:", result.stdout) < 1e-8
    assert number(r"validation torque RMS error:", result.stdout) < 1e-8
    assert len(re.findall(r"^(?:Izz|Ixx|Ixy|Ixz|Iyz|mcx|mcy)_q\d", result.stdout, re.M)) == 43  # the whole table


@pytest.mark.slow
def test_noisy_identification_predicts_validation_torques(noisy):
    result, out = noisy
    assert result.returncode == 0, result.stdout + result.stderr
    # sigma_i is 1 % of each joint's RMS torque; 7000 rows for 43 parameters average it down, so the
    # identified model must predict the noise-free validation torque to well under 1 % (it gets ~0.2 %).
    assert number(r"validation torque RMS error:", result.stdout) < 0.01
    # The measured validation torque carries the 1 % noise itself, and that shows.
    measured = re.search(r"against the measured torque \(noise included\): \[([^\]]*)\]", result.stdout)
    assert measured and all(0.005 < float(v) < 0.03 for v in measured.group(1).split())
    # The estimation errors are of the size the estimated standard deviations say.
    assert number(r"max \|beta_hat - beta\| / est\. std:", result.stdout) < 5
    assert number(r"condition number of the stacked base regressor:", result.stdout) < 100
    if HAVE_MATPLOTLIB:
        for name in PLOTS:
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_a_missing_extra_is_named_in_one_line(tmp_path):
    """Without matplotlib the plots are refused in one line, not a traceback (the numbers still print)."""
    blocker = tmp_path / "matplotlib"
    blocker.mkdir()
    (blocker / "__init__.py").write_text("raise ImportError('blocked for the test')\n")
    path = os.pathsep.join(filter(None, [str(tmp_path), os.environ.get("PYTHONPATH")]))
    result = run("--out", str(tmp_path / "out"), env=dict(os.environ, PYTHONPATH=path))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.strip() == "the plots need matplotlib: pip install '.[examples]' (or run with --no-plots)"
    assert "validation torque RMS error:" in result.stdout
