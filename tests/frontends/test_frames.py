"""Named frames of a YAML spec (``frames:``): on a chain and on a tree, against Pinocchio's frame
placements, LOCAL_WORLD_ALIGNED frame Jacobians and classical accelerations of a model built from
the same rows (operational frames placed after each row's DH link frame); and the one-line errors
of a wrong ``frames:``."""

from __future__ import annotations

import numpy as np
import pytest
from support import assert_refused, frames_agree, random_arm

import rrpgen
from rrpgen.frontends.spec import parse_spec
from rrpgen.testing import random_tree_arm
from rrpgen.testing.pinocchio import PinocchioArm

FRAMES = """frames:
  - {name: flange, link: j4, xyz: [0.02, -0.1, 0.3], rpy: [0.3, -0.2, 1.1]}
  - {name: elbow_camera, link: j2, xyz: [0.1, 0.05, 0], rpy: [0, 1.5707963267948966, 0]}
  - {name: wrist, link: j3}
"""


def agree_with_pinocchio(text: str, tmp_path, names: tuple[str, ...]) -> None:
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    frames_agree(rrpgen.build(path), PinocchioArm(parse_spec(text)), names, 4)


@pytest.mark.parametrize("convention", ["modified", pytest.param("standard", marks=pytest.mark.slow)])
def test_frames_on_a_chain_agree_with_pinocchio(convention, tmp_path):
    """Three frames on a 4-joint chain, in the order given; the kinematics kernels get their
    leading axis of frames."""
    agree_with_pinocchio(FRAMES + random_arm(31, 4, convention), tmp_path, ("flange", "elbow_camera", "wrist"))


@pytest.mark.slow
def test_frames_on_a_tree_replace_its_leaves(tmp_path):
    text = random_tree_arm(41, 5, "modified")
    leaf = parse_spec(text).links[-1].name
    frames = f"frames:\n  - {{name: tip, link: {leaf}, xyz: [0, 0, 0.2]}}\n  - {{name: inner, link: j2, rpy: [1, 2, 3]}}\n"
    agree_with_pinocchio(frames + text, tmp_path, ("tip", "inner"))


@pytest.mark.slow
def test_one_frame_keeps_the_shapes_of_a_tool(tmp_path):
    """A chain with one named frame has the shapes of a chain with a tool: (4, 4), (6, n), (6,)."""
    path = tmp_path / "arm.yaml"
    path.write_text("frames:\n  - {name: pen, link: j3, xyz: [0, 0, 0.1]}\n" + random_arm(32, 3, "standard"))
    module = rrpgen.build(path)
    assert not hasattr(module, "frame_names")  # one frame: a chain's module, as with a tool
    q = np.array([0.1, 0.2, 0.3])
    assert module.forward_kinematics(q).shape == (4, 4) and module.jacobian(q).shape == (6, 3)
    tool = tmp_path / "tool.yaml"
    tool.write_text("tool: {xyz: [0, 0, 0.1]}\n" + random_arm(32, 3, "standard"))
    np.testing.assert_array_equal(module.forward_kinematics(q), rrpgen.build(tool).forward_kinematics(q))


FRAME_ERRORS = {
    "not a list": ("frames: {name: a, link: j1}\n", "frames: expected a non-empty list of {name, link, xyz, rpy}"),
    "empty": ("frames: []\n", "frames: expected a non-empty list"),
    "unknown link": ("frames:\n  - {name: a, link: j7}\n", "frames[0].link: expected the name of a link (a row of links), got 'j7'"),
    "a close name": ("frames:\n  - {name: a, link: jj2}\n", "(did you mean 'j2'?)"),
    "no link": ("frames:\n  - {name: a}\n", "frames[0]"),
    "a name twice": ("frames:\n  - {name: a, link: j1}\n  - {name: a, link: j2}\n", "frames[1].name: frame name 'a' is used twice"),
    "a bad name": ("frames:\n  - {name: 3a, link: j1}\n", "frames[0].name"),
    "an unknown key": ("frames:\n  - {name: a, link: j1, quat: [0, 0, 0, 1]}\n", "frames[0]"),
    "a short xyz": ("frames:\n  - {name: a, link: j1, xyz: [0, 1]}\n", "frames[0].xyz"),
    "tool and frames": ("tool: {xyz: [0, 0, 1]}\nframes:\n  - {name: a, link: j1}\n", "tool: give the tool as one of frames"),
}


@pytest.mark.parametrize("case", sorted(FRAME_ERRORS))
def test_bad_frames_are_one_line(case, tmp_path, capsys):
    extra, expected = FRAME_ERRORS[case]
    path = tmp_path / "bad.yaml"
    path.write_text(extra + random_arm(6, 3, "modified"))
    assert_refused(capsys, path, expected)


# ---------------------------------------------------------------------------------------------
# URDF: --frames LINK,LINK (frames= in Python), against Pinocchio's own parser and its link frames.

def urdf_frames_agree(path, frames: list[str]) -> None:
    from rrpgen.testing.pinocchio import PinocchioUrdf

    frames_agree(rrpgen.build(path, frames=frames), PinocchioUrdf(path.read_text()), tuple(frames), 6)


@pytest.mark.slow
def test_urdf_frames_on_a_tree_agree_with_pinocchio(tmp_path):
    """Frames at inner links of a random tree, one behind a fixed joint, in the order given."""
    from rrpgen.testing import random_tree_urdf

    path = tmp_path / "tree.urdf"
    path.write_text(random_tree_urdf(1, 6))
    urdf_frames_agree(path, ["f4", "l1", "l5"])


@pytest.mark.slow
def test_urdf_frames_on_a_chain_agree_with_pinocchio():
    from support import ROOT

    urdf_frames_agree(ROOT / "examples" / "ur5.urdf", ["wrist_1_link", "tool0", "forearm_link"])


@pytest.mark.slow
def test_a_spec_that_points_at_a_urdf_records_its_frames(tmp_path):
    """``frames: [A, B]`` in a YAML spec with ``urdf:``, as ``--frames A,B`` gives them."""
    import shutil

    from support import ROOT

    shutil.copy(ROOT / "examples" / "ur5.urdf", tmp_path / "ur5.urdf")
    spec = tmp_path / "ur5.yaml"
    spec.write_text("urdf: ur5.urdf\nframes: [wrist_1_link, tool0]\n")
    recorded = rrpgen.build(spec)
    assert recorded.frame_names == ("wrist_1_link", "tool0")
    given = rrpgen.build(ROOT / "examples" / "ur5.urdf", frames=["wrist_1_link", "tool0"])
    q = np.linspace(-1, 1, 6)
    np.testing.assert_array_equal(recorded.jacobian(q), given.jacobian(q))


URDF_FRAME_ERRORS = {
    "unknown link": (["wrist1_link"], "frames[0]: link 'wrist1_link' is not in the URDF (did you mean 'wrist_1_link'?)"),
    "on the base": (["base_link"], "frames[0]: link 'base_link' is fixed to the base 'world'"),
    "a link twice": (["tool0", "tool0"], "frames[1]: link 'tool0' is named twice"),
}


@pytest.mark.parametrize("case", sorted(URDF_FRAME_ERRORS))
def test_bad_urdf_frames_are_one_line(case, tmp_path, capsys):
    from support import ROOT

    from rrpgen.cli import main

    frames, expected = URDF_FRAME_ERRORS[case]
    out = tmp_path / "out"
    assert main(["build", str(ROOT / "examples" / "ur5.urdf"), "--frames", ",".join(frames), "-o", str(out)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], lines
    assert not out.exists()


def test_frames_choose_links_of_urdf_files_only(tmp_path, capsys):
    """--frames names URDF links: refused for a YAML spec of DH rows and for MJCF in one line."""
    from support import ROOT

    from rrpgen.cli import main

    for path, expected in ((ROOT / "examples" / "rrp.yaml", "frames (links) apply to URDF and xacro files; a spec of DH rows"),
                           (ROOT / "examples" / "arm.xml", "frames apply to URDF and xacro files")):
        assert main(["build", str(path), "--frames", "a,b", "-o", str(tmp_path / "out")]) == 1
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], lines
