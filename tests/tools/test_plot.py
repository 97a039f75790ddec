"""``rrpgen show --plot``: the picture is a deterministic PNG of the robot, drawn from the very
poses the built module computes, and a bad configuration or file is refused in one line."""

from __future__ import annotations

import sys

import matplotlib
import matplotlib.image
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import ROOT, random_arm

import rrpgen
from rrpgen.cli import main
from rrpgen.errors import UsageError
from rrpgen.frontends.robot import load_robot
from rrpgen.tools.plot import DPI, SIZE, configuration, plot, scene

EXAMPLES = ROOT / "examples"
RRP = EXAMPLES / "rrp.yaml"
RRP_ROBOT = load_robot(RRP)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
ROBOTS = {
    "rrp": (RRP, {}),
    "puma560": (EXAMPLES / "puma560.yaml", {}),
    "ur5": (EXAMPLES / "ur5.urdf", {}),
    "panda": (EXAMPLES / "panda.urdf", {"tip": "panda_hand"}),
}


def configurations(n: int, seed: int, count: int = 4) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.5, 1.5, (count, n))


@pytest.mark.parametrize("robot", list(ROBOTS))
def test_the_picture_is_a_png_of_the_configured_size(tmp_path, robot):
    path, choices = ROBOTS[robot]
    loaded = load_robot(path, **choices)
    written = plot(loaded, tmp_path / "robot.png", configurations(loaded.n, 1, 1)[0])
    assert written == tmp_path / "robot.png"
    assert written.read_bytes()[:8] == PNG_SIGNATURE
    image = matplotlib.image.imread(written)
    assert image.shape == (round(SIZE[1] * DPI), round(SIZE[0] * DPI), 4)
    colours = np.unique((image[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 50  # drawn on, not a blank canvas
    assert [p.name for p in tmp_path.iterdir()] == ["robot.png"]  # no temporary file left


def test_the_same_robot_and_q_give_the_same_bytes_whatever_the_users_style(tmp_path):
    q = [0.5, 0.6, 0.35]
    first = plot(RRP, tmp_path / "first.png", q).read_bytes()
    with matplotlib.rc_context({"lines.linewidth": 7.0, "font.size": 20, "axes.facecolor": "black"}):
        second = plot(RRP, tmp_path / "second.png", q).read_bytes()
    assert first == second
    assert b"tIME" not in first and b"Software" not in first


def test_different_configurations_give_different_pictures(tmp_path):
    at_zero = plot(RRP, tmp_path / "zero.png").read_bytes()
    assert plot(RRP, tmp_path / "zero_again.png", [0, 0, 0]).read_bytes() == at_zero
    assert plot(RRP, tmp_path / "moved.png", [0.5, 0.6, 0.35]).read_bytes() != at_zero


def test_the_matplotlib_backend_is_left_alone(tmp_path):
    backend = matplotlib.get_backend()
    plot(RRP, tmp_path / "robot.png")
    assert matplotlib.get_backend() == backend
    assert "matplotlib.pyplot" not in sys.modules or sys.modules["matplotlib.pyplot"].get_fignums() == []


def _assert_drawn_from_the_module(robot, module, q_rows: np.ndarray) -> None:
    """Frames = link_poses, tool = forward_kinematics, joint axes = the Jacobian's columns, and
    the centres of mass weighted by mass give potential_energy, all to 1e-12."""
    gravity = np.array(robot.numeric().gravity, dtype=float).reshape(3)
    for q in q_rows:
        drawn = scene(robot, q)
        np.testing.assert_allclose(drawn.frames, module.link_poses(q).reshape(robot.n + 1, 4, 4), rtol=0, atol=1e-12)
        np.testing.assert_allclose(drawn.tool, module.forward_kinematics(q).reshape(4, 4), rtol=0, atol=1e-12)
        J = module.jacobian(q)
        for i, revolute in enumerate(drawn.revolute):
            if revolute:  # angular part the axis, linear part axis x (tool - a point on the axis)
                np.testing.assert_allclose(J[3:, i], drawn.axes[i], rtol=0, atol=1e-12)
                arm = drawn.tool[:3, 3] - drawn.joints[i]
                np.testing.assert_allclose(J[:3, i], np.cross(drawn.axes[i], arm), rtol=0, atol=1e-12)
            else:
                np.testing.assert_allclose(J[:3, i], drawn.axes[i], rtol=0, atol=1e-12)
                np.testing.assert_allclose(J[3:, i], 0, rtol=0, atol=1e-12)
        potential = -float(gravity @ (drawn.masses @ drawn.coms))
        assert abs(potential - float(module.potential_energy(q))) <= 1e-12 * max(1.0, abs(potential))


def test_the_rrp_arm_is_drawn_where_the_module_puts_it():
    robot = load_robot(RRP)
    _assert_drawn_from_the_module(robot, rrpgen.build(RRP), configurations(3, 2))
    drawn = scene(robot, [0.5, 0.6, 0.35])
    assert drawn.revolute == (True, True, False)
    np.testing.assert_allclose(drawn.frames[1, :3, 3], [0, 0, 0.4], atol=1e-15)  # h1 above the base
    np.testing.assert_allclose(drawn.coms[0], [0, 0, 0.2], atol=1e-15)  # at -h1/2 in link frame 1
    # the prismatic link's centre l3/2 behind frame 3 along its axis z3
    np.testing.assert_allclose(drawn.coms[2], drawn.frames[3, :3, 3] - 0.25 * drawn.frames[3, :3, 2], atol=1e-15)
    np.testing.assert_allclose(drawn.masses, [4.0, 2.5, 1.5])


def test_a_standard_dh_arm_with_a_tool_is_drawn_where_the_module_puts_it(tmp_path):
    text = random_arm(5, 3, "standard", "RPR") + "tool: {xyz: [0.05, -0.02, 0.1], rpy: [0.3, 0, -0.2]}\n"
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    _assert_drawn_from_the_module(load_robot(path), rrpgen.build(path), configurations(3, 3))


@pytest.mark.slow
def test_a_urdf_arm_is_drawn_where_the_module_puts_it():
    path = EXAMPLES / "rrp.urdf"
    _assert_drawn_from_the_module(load_robot(path), rrpgen.build(path), configurations(3, 4))


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:.*triangle inequality:RuntimeWarning")  # the PUMA 560's published inertias
@pytest.mark.parametrize("robot", ["puma560", "ur5", "panda"])
def test_the_example_arms_are_drawn_where_their_modules_put_them(robot):
    path, choices = ROBOTS[robot]
    loaded = load_robot(path, **choices)
    _assert_drawn_from_the_module(loaded, rrpgen.build(path, **choices), configurations(loaded.n, 5))


def test_the_command_line_draws_the_same_picture(tmp_path, capsys):
    out = tmp_path / "rrp.png"
    assert main(["show", str(RRP), "--plot", str(out), "--q", "0.5, 0.6,0.35"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == f"wrote {out}\n"
    assert out.read_bytes() == plot(RRP, tmp_path / "api.png", [0.5, 0.6, 0.35]).read_bytes()
    urdf = tmp_path / "panda.png"
    assert main(["show", str(EXAMPLES / "panda.urdf"), "--tip", "panda_hand", "--plot", str(urdf),
                 "--q=-0.3,0,0,-1.5,0,1.5,0.8"]) == 0
    assert urdf.read_bytes()[:8] == PNG_SIGNATURE


def refused(capsys, tmp_path, argv: list[str], expected: str) -> None:
    """``rrpgen show RRP argv`` exits 1 with one error line containing ``expected`` and writes nothing."""
    before = sorted(tmp_path.rglob("*"))
    assert main(["show", str(RRP), *argv]) == 1
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rrpgen: error: "), captured.err
    assert expected in lines[0], lines[0]
    assert "Traceback" not in captured.err and captured.out == ""
    assert sorted(tmp_path.rglob("*")) == before


@pytest.mark.parametrize(("q", "expected"), [
    ("0.1,0.2", "--q: expected 3 values (theta1, theta2, d3), got 2"),
    ("0.1,0.2,0.3,0.4", "--q: expected 3 values (theta1, theta2, d3), got 4"),
    ("0.1,x,0.3", "--q '0.1,x,0.3': 'x' is not a number"),
    ("0.1,,0.3", "--q '0.1,,0.3': '' is not a number"),
    ("0.1,nan,0.3", "--q: nan is not a finite number"),
    ("1e999,0,0", "--q: inf is not a finite number"),
])
def test_a_bad_configuration_is_one_line_naming_q(capsys, tmp_path, q, expected):
    refused(capsys, tmp_path, ["--plot", str(tmp_path / "robot.png"), f"--q={q}"], expected)


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("0123456789.,+-eEinfaINF _x")), max_size=24) | st.text(max_size=16))
def test_any_q_is_read_as_three_finite_numbers_or_refused_in_one_line(text):
    try:
        values = configuration(RRP_ROBOT, text, "--q")
    except UsageError as error:
        assert str(error).startswith("--q") and "\n" not in str(error)
    else:
        assert values.shape == (3,) and np.all(np.isfinite(values))
        assert list(values) == [float(item) for item in text.split(",")]


def test_q_without_plot_and_plot_with_text_options_are_refused(capsys, tmp_path):
    refused(capsys, tmp_path, ["--q", "0,0,0"], "--q is the configuration of --plot")
    refused(capsys, tmp_path, ["--plot", str(tmp_path / "robot.png"), "--tau", "--format", "latex"],
            "leave out --format, --tau")


def test_a_file_that_cannot_be_written_is_one_line(capsys, tmp_path):
    missing = tmp_path / "missing" / "robot.png"
    refused(capsys, tmp_path, ["--plot", str(missing)], f"{missing}: cannot write the picture")
    folder = tmp_path / "folder.png"
    folder.mkdir()
    refused(capsys, tmp_path, ["--plot", str(folder)], f"{folder}: cannot write the picture")
    refused(capsys, tmp_path, ["--plot", str(tmp_path / "robot.svg")], "the picture is a PNG; name a .png file")


def test_a_failed_drawing_leaves_no_file(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", fail)
    with pytest.raises(RuntimeError, match="disk full"):
        plot(RRP, tmp_path / "robot.png")
    assert list(tmp_path.iterdir()) == []


def test_without_matplotlib_the_error_says_what_to_install(capsys, tmp_path, monkeypatch):
    for name in [name for name in sys.modules if name == "matplotlib" or name.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib raises ImportError
    refused(capsys, tmp_path, ["--plot", str(tmp_path / "robot.png")], "pip install 'rrpgen[plot]'")


def test_a_tree_is_drawn_with_a_frame_at_each_leaf(tmp_path):
    """A tree: links from each body's parent, a tool frame at each leaf, as the module's kinematics."""
    from support import ROOT

    tree = ROOT / "examples" / "twin_rrp.yaml"
    q = np.linspace(-0.6, 0.6, 7)
    drawn = scene(tree, q)
    assert drawn.tools.shape == (2, 4, 4) and drawn.tool_names == ("left3", "right3")
    assert drawn.parents == (-1, 0, 1, 2, 0, 4, 5)
    path = tmp_path / "tree.png"
    plot(tree, path, q)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_the_drawn_tree_is_the_modules(tmp_path):
    from support import ROOT

    tree = ROOT / "examples" / "twin_rrp.yaml"
    module, q = rrpgen.build(tree), np.linspace(-0.6, 0.6, 7)
    drawn = scene(tree, q)
    np.testing.assert_allclose(drawn.tools, module.forward_kinematics(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(drawn.frames, module.link_poses(q), rtol=0, atol=1e-12)
