"""What the XML readers share about the joints a model holds or couples: which joint drives a
mimic joint (through mimics of mimics), which joints the model moves, and the value of each one it
holds.  A reader that mixes ``HeldJoints`` in has ``joints`` (name → joint with ``name``, ``kind``,
``mimic`` (leader, multiplier, offset) or None, ``line``), ``parents`` (link → the joint above it),
``descendants(link)`` and ``where(line)``."""

from __future__ import annotations

from typing import Any

from ..errors import SpecError
from .checks import capped


class HeldJoints:
    """The rules of held and mimic joints (see the module's docstring for what a reader provides)."""

    def held_values(self, base: str, moving: set[str], lock: dict[str, float]) -> dict[str, float]:
        """Every movable joint below ``base`` that the model does not move, with its ``held_value``."""
        held = sorted((self.parents[link] for link in self.descendants(base) - {base}), key=lambda joint: joint.name)
        return {joint.name: self.held_value(joint, moving, lock, "its link to --tips (tips= in Python)")
                for joint in held if joint.kind != "fixed" and joint.name not in moving}

    def held_value(self, joint: Any, moving: set[str], lock: dict[str, float], remedy: str) -> float:
        """The value of a movable joint the model does not move: its ``lock`` value, 0, or a mimic
        joint's of its held driver; an error if its driver moves (``remedy`` says what to do)."""
        driver, multiplier, offset = self.driver(joint, lock)
        if driver in moving:
            raise SpecError(f"{self.where(joint.line)}: joint {joint.name!r} mimics {driver!r}, which the model moves, "
                            f"but is not in the model itself: add {remedy}, or hold it with --lock (lock= in Python)")
        return multiplier * lock.get(driver, self.rest(driver)) + offset

    def rest(self, joint: str) -> float:
        """The value of a held joint that ``lock`` does not name: 0 (the pose the file draws)."""
        return 0.0

    def driver(self, joint: Any, lock: dict[str, float]) -> tuple[str, float, float]:
        """The joint whose variable moves ``joint`` (itself, unless it is a mimic joint not in ``lock``;
        mimics of mimics followed) and m, o with joint = m·driver + o."""
        multiplier, offset, seen = 1.0, 0.0, [joint.name]
        while joint.mimic is not None and joint.name not in lock:
            leader, m, o = joint.mimic
            multiplier, offset = multiplier * m, offset + multiplier * o
            if leader in seen:
                raise SpecError(f"{self.where(joint.line)}: the mimic joints {capped(seen)} mimic one another in a "
                                "cycle; a mimic joint must lead to a joint that moves on its own")
            seen.append(leader)
            joint = self.joints[leader]
        return joint.name, multiplier, offset

    def driven(self, candidates: list[Any], lock: dict[str, float]) -> list[Any]:
        """The ``candidates`` the model moves: those with a variable of their own, and the mimic joints
        whose drivers are among them (another is held by its driver)."""
        own = {joint.name for joint in candidates if self.driver(joint, lock)[0] == joint.name}
        return [joint for joint in candidates if self.driver(joint, lock)[0] in own]
