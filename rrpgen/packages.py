"""Generated packages on disk: installed into an output folder atomically, and imported under a
name unique to their build, so that two robots, or two builds of one robot, never clash."""

from __future__ import annotations

import hashlib
import importlib.util
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

from .cache import locked


def install_package(package: Path, out_dir: Path) -> Path:
    """Copy a built package to ``out_dir/<name>`` atomically, replacing an older copy; return it."""
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / package.name
    digest = hashlib.sha256(str(target.resolve()).encode()).hexdigest()[:20]
    with locked(Path(tempfile.gettempdir()) / f"rrpgen-out-{digest}.lock"):
        staging = Path(tempfile.mkdtemp(prefix=f".{package.name}-", dir=out_dir))
        try:
            for item in sorted(package.iterdir()):
                if item.is_file():
                    shutil.copy2(item, staging / item.name)
            if target.exists():
                retired = Path(tempfile.mkdtemp(prefix=f".{package.name}-old-", dir=out_dir))
                os.replace(target, retired / package.name)
                os.replace(staging, target)
                shutil.rmtree(retired, ignore_errors=True)
            else:
                os.replace(staging, target)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return target


_loaded: dict[Path, ModuleType] = {}


def load_package(package: Path, key: str) -> ModuleType:
    """Import the package at ``package`` under a name unique to its build key (once per process)."""
    package = package.resolve()
    if package in _loaded:
        return _loaded[package]
    module = import_package(package, f"{package.name}_{key[:12]}")
    _loaded[package] = module
    return module


def import_package(package: Path, module_name: str) -> ModuleType:
    """Import the package folder ``package`` as ``module_name`` (afresh, replacing any module of that name)."""
    spec = importlib.util.spec_from_file_location(
        module_name, Path(package) / "__init__.py", submodule_search_locations=[str(package)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    return module
