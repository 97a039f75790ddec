"""The checks of values that every front end shares: names, masses, inertia tensors, and
how a value from the input is shown in a one-line error.

Each raises ``SpecError`` with the path (a key path, or a file, line and XML element) it is given.
"""

from __future__ import annotations

import keyword
import math
import numbers
import re
from collections.abc import Mapping
from typing import Any

from ..errors import SpecError
from .expressions import RESERVED

IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
"""A module name and C prefix: a letter, then letters, digits or _."""
XACRO_ARGUMENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
"""The name of a xacro argument (``$(arg name)``): letters, digits or _, not a digit first."""

_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if "
    "inline int long register restrict return short signed sizeof static struct switch typedef "
    "union unsigned void volatile while".split()
)


def check_name(value: str, path: str = "name") -> str:
    """``value`` if it can name a module and C prefix; ``SpecError`` otherwise."""
    if not isinstance(value, str) or not IDENTIFIER.match(value):
        raise SpecError(f"{path}: expected an identifier (a letter, then letters, digits or _), got {shown(value)}")
    if is_reserved(value):
        raise SpecError(f"{path}: {value!r} is a reserved word; choose another name")
    return value


def is_reserved(name: str) -> bool:
    """Whether ``name`` is a Python or C keyword or a name the expression grammar reserves."""
    return keyword.iskeyword(name) or name in _C_KEYWORDS or name in RESERVED


def check_mass(mass: float, path: str) -> None:
    """Raise ``SpecError`` unless ``mass`` >= 0 (a massless link is fine)."""
    if not mass >= 0:
        raise SpecError(f"{path}: expected a mass >= 0, got {mass:g}")


def check_inertia(entries: tuple[float, ...], path: str, strict: bool) -> str | None:
    """Check (xx, yy, zz, xy, xz, yz) about the centre of mass: an error unless symmetric positive
    semi-definite; a warning (returned) if it breaks the triangle inequality, an error if ``strict``."""
    size = max(abs(e) for e in entries) or 1.0
    xx, yy, zz, xy, xz, yz = (e / size for e in entries)  # scaled: no overflow in the closed form
    moments = sorted(size * m for m in _symmetric_eigenvalues([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    if not all(math.isfinite(m) for m in moments):
        raise SpecError(f"{path}: inertia entries too large for a double's principal moments")
    scale = max(abs(m) for m in moments) or 1.0
    shown = ", ".join(f"{m:.6g}" for m in moments)
    if moments[0] < -1e-12 * scale:
        raise SpecError(f"{path}: expected a positive semi-definite inertia tensor about the centre of mass; "
                        f"its principal moments are {shown}")
    if moments[0] + moments[1] < moments[2] * (1 - 1e-9):
        problem = (f"{path}: principal moments {shown} break the triangle inequality (each must be at most "
                   "the sum of the other two): no rigid body has them")
        if strict:
            raise SpecError(problem + "; refused under strict")
        return problem + "; built as given"
    return None


def _symmetric_eigenvalues(tensor: list[list[float]]) -> list[float]:
    """Eigenvalues of a symmetric 3x3 matrix (closed form, no numpy needed)."""
    (a, d, e), (_, b, f), (_, _, c) = tensor
    p1 = d * d + e * e + f * f
    q = (a + b + c) / 3
    if p1 <= 1e-300 * max(1.0, q * q):
        return [a, b, c]
    p2 = (a - q) ** 2 + (b - q) ** 2 + (c - q) ** 2 + 2 * p1
    p = math.sqrt(p2 / 6)
    bm = [[(a - q) / p, d / p, e / p], [d / p, (b - q) / p, f / p], [e / p, f / p, (c - q) / p]]
    det = (
        bm[0][0] * (bm[1][1] * bm[2][2] - bm[1][2] * bm[2][1])
        - bm[0][1] * (bm[1][0] * bm[2][2] - bm[1][2] * bm[2][0])
        + bm[0][2] * (bm[1][0] * bm[2][1] - bm[1][1] * bm[2][0])
    )
    phi = math.acos(max(-1.0, min(1.0, det / 2))) / 3
    largest = q + 2 * p * math.cos(phi)
    smallest = q + 2 * p * math.cos(phi + 2 * math.pi / 3)
    return [largest, smallest, 3 * q - largest - smallest]


def xacro_arguments(value: Any, path: str) -> tuple[tuple[str, str], ...]:
    """A mapping of xacro argument names to strings, finite numbers or booleans (``None``: none) as
    the (name, text) pairs that xacro takes (``true``/``false`` for booleans), checked;
    ``SpecError`` naming ``path`` or ``path.name``."""
    if value is None:
        return ()
    if not isinstance(value, Mapping):
        raise SpecError(f"{path}: expected a mapping of xacro argument names to strings or numbers, got {kind_of(value)}")
    pairs = []
    for name, item in value.items():
        where = f"{path}.{printable(str(name))}"
        if not isinstance(name, str) or not XACRO_ARGUMENT.match(name):
            raise SpecError(f"{where}: expected a xacro argument name (letters, digits or _, not a digit first)")
        if isinstance(item, bool):
            text = "true" if item else "false"
        elif isinstance(item, numbers.Integral):
            text = str(int(item))
        elif isinstance(item, numbers.Real) and math.isfinite(item):
            text = repr(float(item))
        elif isinstance(item, str):
            text = item
        else:
            raise SpecError(f"{where}: expected a string or a finite number, got {shown(item)}")
        pairs.append((name, text))
    return tuple(pairs)


def printable(text: str) -> str:
    """``text`` as it is if printable on one line, else its repr."""
    return text if text.isprintable() else repr(text)


def kind_of(value: Any) -> str:
    """What a YAML value is, in words (a mapping, a list, a string, nothing, or its type)."""
    return {dict: "a mapping", list: "a list", str: "a string", type(None): "nothing"}.get(type(value), type(value).__name__)


def shown(value: Any) -> str:
    """A value from the input as a one-line error shows it: its kind, or its repr cut to 40 characters."""
    if isinstance(value, (dict, list)) or value is None:
        return kind_of(value)
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def robot_identifier(text: str) -> str:
    """A robot name made into an identifier: other characters become _, a leading digit gets r_."""
    name = re.sub(r"\W", "_", text, flags=re.ASCII).strip("_") or "robot"
    name = f"r_{name}" if name[0].isdigit() else name
    return f"{name}_robot" if is_reserved(name) else name


SHOWN = 6
"""Names listed in one note or error line before "and N more"."""


def capped(names: list[str]) -> str:
    """The first ``SHOWN`` names for a one-line message (as they are when printable, else as reprs),
    then how many more there are."""
    more = len(names) - SHOWN
    return ", ".join(printable(name) for name in names[:SHOWN]) + (f" and {more} more" if more > 0 else "")
