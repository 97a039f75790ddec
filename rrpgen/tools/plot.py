"""``rrpgen show --plot``: a picture of a robot at one configuration, to check a model by eye.

``scene`` computes what is drawn from the model alone (``Chain``, so every front end gives it):
the link frames and the tool frame exactly as the built module's ``link_poses(q)`` and
``forward_kinematics(q)`` give them (the same expressions, evaluated with numpy), each joint's
axis through its body-frame origin, and each body's centre of mass.  ``plot`` draws them with
matplotlib (the optional extra ``rrpgen[plot]``) into a PNG that depends on nothing but the robot
and q: the Agg canvas, matplotlib's default style, a fixed size, view and resolution, and no
timestamp.
"""

from __future__ import annotations

import os
import secrets
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..derive.frames import frames
from ..derive.kinematics import body_poses, flat, link_poses, tool_poses
from ..derive.tape import Tape
from ..errors import UsageError
from ..frontends.robot import Robot, as_robot
from ..frontends.spec import RobotSpec

SIZE = (7.0, 6.4)
"""Figure size in inches."""
DPI = 110
"""Resolution: the PNG is SIZE * DPI pixels (770 x 704)."""
VIEW = (22.0, 32.0)
"""Elevation and azimuth of the camera, degrees."""

_AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue
_LINK = "#9aa3ad"
_REVOLUTE = "#3b1f5c"
_PRISMATIC = "#e07b00"
_COM = "#f2c200"
_MAX_DOT = 260.0  # the area of the heaviest body's dot, points²
_RAIL = (0, (2, 1))  # the dashes of a prismatic joint's axis


@dataclass(frozen=True)
class Scene:
    """A robot's geometry at one configuration, in the base frame (metres).

    ``joint_names``: every joint's (mimic joints too); ``q``: the configuration (the coordinates); ``frames``: the base frame and every link frame, (n + 1, 4, 4), as
    ``link_poses(q)``;
    ``tools``: the tool frames (k, 4, 4), as ``forward_kinematics(q)`` (one for a chain), named
    ``tool_names`` and carried by the bodies ``tool_bodies``; ``parents``: each joint's parent body
    (-1: the base); ``joints`` (n, 3): the origin of each body frame, a point on the joint's axis;
    ``axes`` (n, 3): the unit joint axes; ``coms`` (n, 3) and ``masses`` (n,): the bodies' centres
    of mass and masses.
    """

    name: str
    joint_names: tuple[str, ...]
    revolute: tuple[bool, ...]
    q: np.ndarray
    frames: np.ndarray
    tools: np.ndarray
    tool_names: tuple[str, ...]
    tool_bodies: tuple[int, ...]
    parents: tuple[int, ...]
    joints: np.ndarray
    axes: np.ndarray
    coms: np.ndarray
    masses: np.ndarray

    @property
    def tool(self) -> np.ndarray:
        """The first (for a chain, the only) tool frame, (4, 4)."""
        return self.tools[0]

    @property
    def size(self) -> float:
        """The largest extent of the drawn points along a base axis (1 for a robot of one point)."""
        points = self.points()
        extent = float(np.max(np.ptp(points, axis=0)))
        return extent if extent > 1e-9 else 1.0

    def points(self) -> np.ndarray:
        """Every point drawn: frame origins, joint points, centres of mass, the tool origin."""
        return np.vstack([self.frames[:, :3, 3], self.joints, self.coms, self.tools[:, :3, 3]])


def configuration(robot: Robot, q: str | Sequence[float] | np.ndarray | None = None, label: str = "q") -> np.ndarray:
    """``q`` as robot.n finite floats: ``None`` gives zeros, a string is read as comma-separated
    numbers.  Raises ``UsageError`` naming ``label`` for a wrong count or a value that is not a
    finite number."""
    if q is None:
        return np.zeros(robot.n)
    if isinstance(q, str):
        values = []
        for item in q.split(","):
            try:
                values.append(float(item))
            except ValueError:
                raise UsageError(f"{label} {q!r}: {item.strip()!r} is not a number") from None
    else:
        try:
            array = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise UsageError(f"{label}: expected {robot.n} numbers, got {q!r}") from None
        if array.ndim != 1:
            raise UsageError(f"{label}: expected {robot.n} numbers, got an array of shape {array.shape}")
        values = [float(value) for value in array]
    if len(values) != robot.n:
        raise UsageError(f"{label}: expected {robot.n} value{'s' * (robot.n != 1)} "
                         f"({', '.join(robot.joint_names)}), got {len(values)}")
    bad = [value for value in values if not np.isfinite(value)]
    if bad:
        raise UsageError(f"{label}: {bad[0]} is not a finite number")
    return np.array(values)


def scene(robot: Robot | RobotSpec | str | Path, q: Sequence[float] | np.ndarray | None = None) -> Scene:
    """The geometry of ``robot`` (a ``Robot``, a ``RobotSpec`` or a description file) at ``q``
    (default zeros), from its numeric chain: no C is compiled."""
    robot = as_robot(robot)
    values = configuration(robot, q)
    chain = robot.numeric()
    tape = Tape()
    poses = body_poses(chain, tape, frames(chain, tape))
    links = link_poses(chain, tape, poses)
    tools = [entry for pose in tool_poses(chain, tape, poses) for entry in flat(pose)]
    bodies = [entry for rotation, origin in poses[:-1] for entry in (*rotation, *origin)]  # poses[-1]: the base
    joint_values = np.array(chain.coupling, dtype=float) @ values  # a mimic joint's is its driver's times the multiplier
    at_rest = dict(zip(chain.base_symbols[0], (0, 0, 0, 0, 0, 0, 1)))  # a floating base at the world's origin
    numbers = tape.evaluate([*links, *tools, *bodies], dict(zip(chain.q, joint_values)) | at_rest)
    numbers = np.array([float(value) for value in numbers])
    n, k = chain.n, len(chain.tool_frames)
    link_frames = numbers[:16 * (n + 1)].reshape(n + 1, 4, 4)
    tool_frames = numbers[16 * (n + 1):16 * (n + 1 + k)].reshape(k, 4, 4)
    body = numbers[16 * (n + 1 + k):].reshape(n, 12)
    rotations, origins = body[:, :9].reshape(n, 3, 3), body[:, 9:]
    axes = np.array([rotation @ np.array(joint.axis, dtype=float).reshape(3)
                     for rotation, joint in zip(rotations, chain.joints)])
    coms = np.array([rotation @ np.array(joint.com, dtype=float).reshape(3) + origin
                     for rotation, origin, joint in zip(rotations, origins, chain.joints)])
    masses = np.array([float(joint.mass) for joint in chain.joints])
    return Scene(robot.name, chain.joint_names, tuple(joint.revolute for joint in chain.joints), values,
                 link_frames, tool_frames, tuple(name for name, _, _ in chain.tool_frames),
                 tuple(body for _, body, _ in chain.tool_frames), chain.parent, origins, axes, coms.reshape(n, 3), masses)


def plot(robot: Robot | RobotSpec | str | Path, path: str | Path,
         q: Sequence[float] | np.ndarray | None = None) -> Path:
    """Draw ``robot`` at ``q`` (default zeros; radians or metres) into the PNG ``path`` and return
    the path.

    The picture shows the link frames (x red, y green, z blue), the links as segments between
    successive frame origins, each joint's axis (revolute: a solid line with a ring around it;
    prismatic: a dashed rail with square ends), the centres of mass as dots of area proportional
    to the mass, tied to their link frames by dotted lines, the tool frame, the joint names, and
    the robot's name and q in the title.  The same robot and q give the same bytes.  The file is
    written atomically.  Raises ``UsageError`` for a wrong q, a path that is not ``.png`` or
    cannot be written, or no matplotlib."""
    robot = as_robot(robot)
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise UsageError(f"{path}: the picture is a PNG; name a .png file")
    drawn = scene(robot, q)
    matplotlib, Figure, FigureCanvasAgg = _matplotlib()
    with matplotlib.style.context("default"):
        figure = Figure(figsize=SIZE, dpi=DPI)
        FigureCanvasAgg(figure)
        _draw(figure, drawn, robot.chain.source)
        _write(figure, path)
    return path


def _matplotlib():
    try:
        import matplotlib
        import matplotlib.style
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise UsageError("drawing a robot needs matplotlib: pip install 'rrpgen[plot]'") from None
    return matplotlib, Figure, FigureCanvasAgg


def _write(figure, path: Path) -> None:
    """Save ``figure`` as PNG into a temporary file beside ``path``, then rename it into place."""
    temp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(temp, "xb") as file:
            figure.savefig(file, format="png", dpi=DPI, metadata={"Software": None})
        os.replace(temp, path)
    except OSError as error:
        temp.unlink(missing_ok=True)
        raise UsageError(f"{path}: cannot write the picture ({error.strerror or error})") from None
    except BaseException:
        temp.unlink(missing_ok=True)
        raise


def _draw(figure, drawn: Scene, source: str) -> None:
    from matplotlib.lines import Line2D

    axes3d = figure.add_axes((-0.08, 0.07, 1.16, 0.86), projection="3d")
    axes3d.computed_zorder = False
    size = drawn.size
    frame_length, joint_length = 0.13 * size, 0.11 * size

    for links in _polylines(drawn):
        axes3d.plot(*links.T, color=_LINK, linewidth=6, solid_capstyle="round", zorder=1)
    for frame in drawn.frames:
        _frame(axes3d, frame, frame_length, linewidth=1.8)
    for tool in drawn.tools:
        _frame(axes3d, tool, frame_length * 1.25, linewidth=3.0)

    for point, axis, revolute in zip(drawn.joints, drawn.axes, drawn.revolute):
        ends = np.array([point - joint_length * axis, point + joint_length * axis])
        if revolute:
            axes3d.plot(*ends.T, color=_REVOLUTE, linewidth=4, alpha=0.75, zorder=2)
            axes3d.plot(*_ring(point, axis, 0.05 * size).T, color=_REVOLUTE, linewidth=1.8, zorder=4)
        else:
            axes3d.plot(*ends.T, color=_PRISMATIC, linewidth=4, alpha=0.9, linestyle=_RAIL, zorder=2)
            axes3d.plot(*ends.T, color=_PRISMATIC, linestyle="none", marker="s", markersize=6, zorder=4)

    heaviest = float(np.max(drawn.masses, initial=0.0))
    if heaviest > 0:
        for frame, com, mass in zip(drawn.frames[1:], drawn.coms, drawn.masses):
            if mass > 0:  # tie each centre of mass to its link frame
                axes3d.plot(*np.array([frame[:3, 3], com]).T, color="#555555", linewidth=0.9, linestyle=":", zorder=2)
        axes3d.scatter(*drawn.coms.T, s=_MAX_DOT * drawn.masses / heaviest, color=_COM, edgecolors="black",
                       linewidths=0.8, depthshade=False, zorder=5)

    offset = np.array([0.0, 0.0, 0.05]) * size
    label = {"zorder": 6, "bbox": {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none",
                                   "alpha": 0.75}}
    axes3d.text(*(drawn.frames[0, :3, 3] - offset), "base", fontsize=8, color="#444444", ha="center", va="top",
                **label)
    for point, names in _labels(drawn, 0.03 * size):
        axes3d.text(*(point + offset), ", ".join(names), fontsize=9, ha="left", va="bottom", **label)
    for tool, name in zip(drawn.tools, drawn.tool_names):
        axes3d.text(*(tool[:3, 3] - offset), name, fontsize=8, color="#444444", ha="right", va="top", **label)

    centre = (np.min(drawn.points(), axis=0) + np.max(drawn.points(), axis=0)) / 2
    half = 0.5 * size + frame_length * 1.3
    axes3d.set_xlim(centre[0] - half, centre[0] + half)
    axes3d.set_ylim(centre[1] - half, centre[1] + half)
    axes3d.set_zlim(centre[2] - half, centre[2] + half)
    axes3d.set_box_aspect((1, 1, 1))
    axes3d.set_proj_type("ortho")
    axes3d.view_init(elev=VIEW[0], azim=VIEW[1])
    axes3d.set_xlabel("x (m)")
    axes3d.set_ylabel("y (m)")
    axes3d.set_zlabel("z (m)")
    axes3d.tick_params(labelsize=7)

    kinds = "".join("R" if revolute else "P" for revolute in drawn.revolute)
    values = ", ".join(f"{value:.4g}" for value in drawn.q)
    title = f"{drawn.name}: {len(kinds)} joint{'s' * (len(kinds) != 1)} {kinds}, {source}"
    figure.suptitle(title, fontsize=12, y=0.975)
    figure.text(0.5, 0.915, "\n".join(textwrap.wrap(f"q = ({values})", 90)), ha="center", fontsize=9)

    legend = [Line2D([], [], color=colour, linewidth=2, label=f"{name} axis")
              for colour, name in zip(_AXIS_COLOURS, "xyz")]
    legend.append(Line2D([], [], color=_LINK, linewidth=6, label="link"))
    if any(drawn.revolute):
        legend.append(Line2D([], [], color=_REVOLUTE, linewidth=4, alpha=0.75, marker="o", markerfacecolor="none",
                             label="revolute joint"))
    if not all(drawn.revolute):
        legend.append(Line2D([], [], color=_PRISMATIC, linewidth=4, alpha=0.9, linestyle=_RAIL, marker="s",
                             markersize=6, label="prismatic joint"))
    if heaviest > 0:
        legend.append(Line2D([], [], color=_COM, linestyle="none", marker="o", markeredgecolor="black",
                             markersize=8, label="centre of mass (area ∝ mass)"))
    figure.legend(handles=legend, loc="lower center", ncol=4, fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.01))


def _frame(axes3d, frame: np.ndarray, length: float, linewidth: float) -> None:
    origin = frame[:3, 3]
    for k, colour in enumerate(_AXIS_COLOURS):
        end = origin + length * frame[:3, k]
        axes3d.plot(*np.array([origin, end]).T, color=colour, linewidth=linewidth, zorder=3)


def _polylines(drawn: Scene) -> list[np.ndarray]:
    """The links as polylines: for a chain one, base, then per joint its point and its link frame's
    origin, then the tool; for a tree one from each body's parent frame through its joint to its own
    frame, and one to each tool; repeats left out."""
    if drawn.parents == tuple(range(-1, len(drawn.parents) - 1)) and len(drawn.tools) == 1:
        points = [drawn.frames[0, :3, 3]]
        for point, frame in zip(drawn.joints, drawn.frames[1:]):
            points += [point, frame[:3, 3]]
        lines = [[*points, drawn.tool[:3, 3]]]
    else:
        lines = [[drawn.frames[up + 1, :3, 3], point, drawn.frames[i + 1, :3, 3]]
                 for i, (up, point) in enumerate(zip(drawn.parents, drawn.joints))]
        lines += [[drawn.frames[body + 1, :3, 3], tool[:3, 3]] for body, tool in zip(drawn.tool_bodies, drawn.tools)]
    result = []
    for points in lines:
        kept = [points[0]]
        for point in points[1:]:
            if np.linalg.norm(point - kept[-1]) > 1e-9 * drawn.size:
                kept.append(point)
        result.append(np.array(kept))
    return result


def _labels(drawn: Scene, near: float) -> list[tuple[np.ndarray, list[str]]]:
    """The joint names grouped by point: a joint within ``near`` of an earlier one shares its label."""
    groups: list[tuple[np.ndarray, list[str]]] = []
    for name, point in zip(drawn.joint_names, drawn.joints):
        for anchor, names in groups:
            if np.linalg.norm(point - anchor) <= near:
                names.append(name)
                break
        else:
            groups.append((point, [name]))
    return groups


def _ring(point: np.ndarray, axis: np.ndarray, radius: float) -> np.ndarray:
    """A circle of ``radius`` about ``axis`` through ``point``, 49 points."""
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    angles = np.linspace(0.0, 2 * np.pi, 49)
    return point + radius * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v))
