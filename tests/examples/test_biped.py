"""The floating-base example: the biped's free fall and the torques that hold it standing."""

from __future__ import annotations

import runpy

from support import ROOT


def test_the_biped_falls_freely_and_stands(capsys):
    main = runpy.run_path(str(ROOT / "examples" / "biped_floating.py"), run_name="example")["main"]
    assert main(["--time", "0.2"]) == 0
    printed = capsys.readouterr().out
    assert "4 joints (left_hip, left_knee, right_hip, right_knee) on a floating base, nq = 11, nv = 10" in printed
    assert "vertical forces 196.200 N = weight 196.200 N" in printed
