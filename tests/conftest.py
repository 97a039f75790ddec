"""Shared fixtures: a private build cache and the golden-file switch (helpers: ``support``).

The suite compiles its robots at ``-O0`` (``$RRPGEN_OPTIMIZE``, unless set already): three times
quicker to compile, with no SIMD batch, single calls the same bit for bit as the default ``-O2``'s,
which ``backends/test_build.py::test_every_optimization_level_gives_the_same_bits`` shows on every
kind of kernel.  Tests that run many states or test the SIMD batches name ``optimize=2``."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

import rrpgen  # noqa: F401  (before any test module imports sympy: rrpgen sizes sympy's cache)

TESTS = Path(__file__).parent
ROOT = TESTS.parent
sys.path.insert(0, str(TESTS))
os.environ.setdefault("RRPGEN_OPTIMIZE", "0")


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true", help="rewrite generated/ from examples/")


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory, worker_id: str) -> Path:
    """Every test builds into one cache of this run's own, never the user's; the parallel workers
    (pytest-xdist) share it, so a robot one worker built is served to the other (the cache is safe
    for concurrent builds)."""
    run = tmp_path_factory.getbasetemp() if worker_id == "master" else tmp_path_factory.getbasetemp().parent
    path = run / "rrpgen-cache"
    path.mkdir(exist_ok=True)
    patch = pytest.MonkeyPatch()
    patch.setenv("RRPGEN_CACHE_DIR", str(path))
    yield path
    patch.undo()
