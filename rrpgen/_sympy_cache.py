"""sympy's cache, sized for derivations.

sympy memoizes its constructors and queries in LRU caches of ``SYMPY_CACHE_SIZE`` entries (1000
unless the environment says otherwise), a size fixed when sympy is imported.  A derivation works
on tens of thousands of expressions at once, and with 1000 entries sympy recomputes them over and
over (a 15-joint arm: 44 s; with ``CACHE_SIZE``: 20 s).  ``rrpgen`` imports this module before
anything imports sympy: it imports sympy with ``CACHE_SIZE`` entries unless the process chose a
size (the variable is set) or imported sympy already (then sympy keeps its size: builds give the
same kernels, more slowly).  The environment is left as it was.
"""

from __future__ import annotations

import os
import sys

CACHE_SIZE = 1 << 16
"""Entries of each of sympy's caches (about 50 MB more memory than sympy's 1000 on a 15-joint arm)."""

if "sympy" not in sys.modules and "SYMPY_CACHE_SIZE" not in os.environ:
    os.environ["SYMPY_CACHE_SIZE"] = str(CACHE_SIZE)
    try:
        import sympy  # noqa: F401  (the import that fixes the size)
    finally:
        del os.environ["SYMPY_CACHE_SIZE"]
