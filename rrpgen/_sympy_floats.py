"""A Float's ``is_zero`` read from its value while rrpgen's stages run: sympy's answer, faster.

sympy's product constructor asks the numeric coefficient of every product it builds whether it is
zero (``Mul.flatten``).  A Float that a product of Floats has just made has no assumptions yet, and
sympy's assumption system deduces them all to answer: about a fifth of a derivation's time (the
Panda's dynamics stage 1.18 s, 0.94 s with this).  Inside ``zero_from_value``, ``Float.is_zero`` is
the Float's value compared with zero, which is what sympy's own ``Float._eval_is_zero`` computes,
so every answer, and every kernel, is the same; outside it, sympy is as it was.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

from mpmath.libmp import fzero
from sympy import Float

_lock = threading.Lock()
_open = 0  # blocks open (a stage may run inside another, or in two threads at once)
_installed = False  # whether this module set Float.is_zero (not if something else had)


def _is_zero(number: Float) -> bool:
    return number._mpf_ == fzero


@contextmanager
def zero_from_value() -> Iterator[None]:
    """Within the block, ``Float.is_zero`` reads the Float's value instead of asking sympy's
    assumptions (the same answer); the class is as it was once the last open block ends."""
    global _open, _installed
    with _lock:
        if _open == 0 and "is_zero" not in Float.__dict__:
            Float.is_zero = property(_is_zero)
            _installed = True
        _open += 1
    try:
        yield
    finally:
        with _lock:
            _open -= 1
            if _open == 0 and _installed:
                del Float.is_zero
                _installed = False
