"""``rrpgen new``: a starter spec for a joint string such as ``RRP``.

Takes the joint string (R revolute, P prismatic), the DH convention and the robot's name; gives
YAML text with one named parameter per value (placeholders to replace), comments on every field,
and a DH row per joint.  The text is checked with ``parse_spec`` before it is returned, so it always
builds as written.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import UsageError
from ..frontends.spec import CONVENTIONS, parse_spec

_JOINTS = re.compile(r"[RP]{1,30}\Z")
_KINDS = {"R": "revolute", "P": "prismatic"}
_CONVENTION_NOTES = {
    "modified": "frame i from frame i-1: Rx(alpha) Tx(a) Rz(theta) Tz(d), with a, alpha = a_{i-1}, alpha_{i-1} (Craig)",
    "standard": "frame i from frame i-1: Rz(theta) Tz(d) Tx(a) Rx(alpha), with a, alpha = a_i, alpha_i",
}
_TWISTS = ("90 deg", "-90 deg")
_COLUMN = 34


def starter_spec(joints: str, convention: str = "modified", name: str = "arm") -> str:
    """YAML of a starter spec for ``joints`` (e.g. ``"RRP"``); raises ``UsageError`` for bad input."""
    if not isinstance(joints, str) or not _JOINTS.match(joints.upper()):
        raise UsageError(f"joints: expected 1 to 30 letters R (revolute) or P (prismatic), such as RRP; got {joints!r}")
    if convention not in CONVENTIONS:
        raise UsageError(f"convention: expected one of {', '.join(CONVENTIONS)}, got {convention!r}")
    joints = joints.upper()
    rows = [
        (f"# A starter spec for a {len(joints)}-joint {joints} arm, written by `rrpgen new`.", ""),
        ("# Every number under `parameters` is a placeholder (SI units: m, kg, kg m^2): replace them with", ""),
        ("# your robot's values, then read its model with `rrpgen show` or compile it with `rrpgen build`.", ""),
        (f"name: {name}", "identifier: names the generated module and its C prefix"),
        (f"convention: {convention}", _CONVENTION_NOTES[convention]),
        ("gravity: [0, 0, -g]", "gravitational acceleration in the world frame: the base frame, unless base: places it"),
        ("parameters:", "named constants, usable in any value below (+ - * / ** sqrt sin cos pi deg)"),
        ("  g: 9.81", ""),
    ]
    for i, kind in enumerate(joints, start=1):
        first = i == 1
        rows += [
            (f"  # link {i}: {_KINDS[kind]} joint q{i}", ""),
            (f"  a{i}: {'0.0' if first and convention == 'modified' else '0.1'}", "link length" if first else ""),
            (f"  d{i}: 0.2", "link offset along the joint axis" if first else ""),
            (f"  m{i}: 1.0", "mass: positive" if first else ""),
            (f"  Ixx{i}: 0.01", "principal moments of inertia about the centre of mass:" if first else ""),
            (f"  Iyy{i}: 0.01", "positive, each at most the sum of the other two" if first else ""),
            (f"  Izz{i}: 0.005", ""),
        ]
    rows.append(("links:", "one DH row per joint, base to tip"))
    for i, kind in enumerate(joints, start=1):
        first = i == 1
        rows += [
            (f"  - name: q{i}", "joint variable: its symbol in M, C, g and the module's joint_names" if first else ""),
            (f"    joint: {_KINDS[kind]}", "revolute (q is an angle) or prismatic (q is a length)" if first else ""),
            (f"    a: a{i}", "link length, along x" if first else ""),
            (f"    alpha: {'0' if first else _TWISTS[i % 2]}", 'link twist about x: radians, or "90 deg", "pi/2"' if first else ""),
            (f"    d: d{i}", "link offset along z; a prismatic joint adds q to it" if first else ""),
            ("    theta: 0", "joint angle about z; a revolute joint adds q to it" if first else ""),
            (f"    mass: m{i}", ""),
            (f"    com: [0, 0, -d{i}/2]", "centre of mass in link frame i" if first else ""),
            (f"    inertia: {{xx: Ixx{i}, yy: Iyy{i}, zz: Izz{i}}}",
             "about the centre of mass, frame-i axes; xy, xz, yz default to 0" if first else ""),
        ]
    text = "".join(f"{code.ljust(max(_COLUMN, len(code) + 2))}# {note}\n" if note else f"{code}\n" for code, note in rows)
    parse_spec(text, source="new spec")
    return text


def default_name(path: str | Path | None) -> str:
    """The robot name for a spec written to ``path``: its stem if that is an identifier, else ``arm``."""
    stem = Path(path).stem if path else ""
    return stem if re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", stem) else "arm"


def write_spec(text: str, path: str | Path, force: bool = False) -> Path:
    """Write ``text`` to ``path``; an existing file is kept (``UsageError``) unless ``force``."""
    path = Path(path)
    try:
        with path.open("w" if force else "x", encoding="utf-8") as file:
            file.write(text)
    except FileExistsError:
        raise UsageError(f"{path} exists; use --force to overwrite it") from None
    return path
