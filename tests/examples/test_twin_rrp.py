"""The tree example: computed-torque control of two RRP arms on a turning torso."""

from __future__ import annotations

import runpy

import pytest
from support import ROOT


@pytest.mark.slow
def test_both_arms_track_their_references(capsys):
    main = runpy.run_path(str(ROOT / "examples" / "twin_rrp_control.py"), run_name="example")["main"]
    assert main(["--time", "1.5"]) == 0
    printed = capsys.readouterr().out
    assert "7 joints (torso, left1, left2, left3, right1, right2, right3), frames left3, right3" in printed
