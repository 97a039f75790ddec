"""examples/simulate_rrp.py runs, conserves energy in free motion and tracks its reference."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from support import ROOT

pytest.importorskip("scipy")

SCRIPT = ROOT / "examples" / "simulate_rrp.py"


def run(*args: str) -> subprocess.CompletedProcess:
    # The subprocess inherits $RRPGEN_CACHE_DIR, which conftest points at the session's private cache.
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=300)


def number(pattern: str, text: str) -> float:
    match = re.search(pattern + r"\s*([-+0-9.eE]+|nan)", text)
    assert match, f"no {pattern!r} in:\n{text}"
    return float(match.group(1))


def test_simulation_conserves_energy_and_tracks():
    result = run("--no-plots", "--track-duration", "2")
    assert result.returncode == 0, result.stdout + result.stderr
    drift = number(r"relative energy drift max\|E - E0\|/\|E0\|:", result.stdout)
    assert drift < 1e-6
    assert number(r"max tracking error after 1 s:", result.stdout) < 1e-3
    assert "note: d3 left" not in result.stdout  # the default motion stays physical


@pytest.mark.slow
def test_simulation_writes_plots(tmp_path):
    pytest.importorskip("matplotlib")
    result = run("--out", str(tmp_path), "--duration", "0.3", "--track-duration", "1.5")
    assert result.returncode == 0, result.stdout + result.stderr
    for name in ("free_motion_joints.png", "energy_drift.png", "tracking_error.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_missing_extra_is_named_in_one_line(tmp_path):
    """Without scipy the example says which extra to install instead of a traceback."""
    blocker = tmp_path / "scipy"
    blocker.mkdir()
    (blocker / "__init__.py").write_text("raise ImportError('blocked for the test')\n")
    import os

    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    result = subprocess.run([sys.executable, str(SCRIPT), "--no-plots"], capture_output=True, text=True, env=env,
                            timeout=120)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert result.stderr.strip() == "simulate_rrp.py needs scipy (and matplotlib for its plots): pip install '.[examples]'"
