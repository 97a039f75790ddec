"""The house: imports run one way, from later stages to earlier ones, with no circle; each
subpackage says what it holds; no module grows past about 600 lines; the wheel lists every
subpackage; the build cache's fingerprint covers every subpackage and template."""

from __future__ import annotations

import ast
import shutil
import tomllib

import pytest
from support import ROOT

from rrpgen.compiler import source_fingerprint

PACKAGE = ROOT / "rrpgen"

LAYERS = [
    {"_sympy_cache", "_sympy_floats", "_version", "errors", "arithmetic", "model", "cache"},
    {"frontends"},
    {"derive"},
    {"kernels"},
    {"backends"},
    {"packages"},
    {"compiler", "remote"},
    {"tools", "testing"},
    {"cli", "__init__", "__main__"},
]
"""Each module's layer is that of its first name under rrpgen; a module imports only from its own
layer or lower ones."""


def modules() -> dict[str, ast.Module]:
    """Every module of rrpgen by dotted name (``rrpgen.derive.tape``), parsed."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = ast.parse(path.read_text(encoding="utf-8"))
    return found


def imports(name: str, tree: ast.Module, known: set[str], package: bool) -> set[str]:
    """The rrpgen modules that module ``name`` imports, anywhere in it (function bodies included)."""
    here = name.split(".") if package else name.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = here[: len(here) - node.level + 1] if node.level else []
            target = ".".join([*base, *(node.module.split(".") if node.module else [])])
            if not node.level and not target.startswith("rrpgen"):
                continue
            for alias in node.names:
                full = f"{target}.{alias.name}"
                found.add(full if full in known else target)
        elif isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.startswith("rrpgen")}
    return {module for module in found if module in known and module != name}


def layer(name: str) -> int:
    parts = name.split(".")
    first = parts[1] if len(parts) > 1 else "__init__"
    return next(index for index, names in enumerate(LAYERS) if first in names)


def graph() -> dict[str, set[str]]:
    parsed = modules()
    packages = {p.relative_to(ROOT).parent.as_posix().replace("/", ".") for p in PACKAGE.rglob("__init__.py")}
    return {name: imports(name, tree, set(parsed), name in packages) for name, tree in parsed.items()}


def test_every_module_has_a_layer():
    for name in graph():
        assert layer(name) >= 0, name


def test_no_import_runs_up_a_layer():
    upward = [(name, target) for name, targets in graph().items() for target in targets
              if layer(target) > layer(name) and not target == "rrpgen"]
    assert not upward, upward


def test_a_module_never_imports_the_package_top():
    offenders = [name for name, targets in graph().items() if "rrpgen" in targets and name not in ("rrpgen", "rrpgen.__main__")]
    assert not offenders, offenders


def test_the_back_ends_read_only_the_kernels_and_their_common_module():
    for name, targets in graph().items():
        if name.startswith("rrpgen.backends.c"):
            assert not any(t.startswith("rrpgen.backends.casadi") for t in targets), name
        if name.startswith("rrpgen.backends.casadi"):
            assert not any(t.startswith("rrpgen.backends.c.") or t == "rrpgen.backends.c" for t in targets), name
        if name.startswith("rrpgen.backends"):
            allowed = ("rrpgen.backends", "rrpgen.kernels", "rrpgen.arithmetic", "rrpgen._version", "rrpgen.errors",
                       "rrpgen.cache")
            assert all(t.startswith(allowed) for t in targets), (name, targets)


def test_no_import_circle():
    edges = graph()
    state: dict[str, int] = {}

    def visit(name: str, path: list[str]) -> None:
        state[name] = 1
        for target in sorted(edges[name]):
            if target == "rrpgen":
                continue
            if state.get(target) == 1:
                pytest.fail("import circle: " + " -> ".join([*path, name, target][path.index(target) if target in path else 0:]))
            if not state.get(target):
                visit(target, [*path, name])
        state[name] = 2

    for name in sorted(edges):
        if not state.get(name):
            visit(name, [])


def test_each_subpackage_says_what_it_holds():
    for init in PACKAGE.rglob("__init__.py"):
        assert ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))), init


def test_no_module_is_over_600_lines():
    long = {str(p.relative_to(ROOT)): n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > 600}
    assert not long, long


def test_the_wheel_lists_every_subpackage():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    found = {p.parent.relative_to(ROOT).as_posix().replace("/", ".") for p in PACKAGE.rglob("__init__.py")}
    templates = {f"rrpgen.templates.{d.name}" for d in (ROOT / "templates").iterdir() if d.is_dir()}
    assert set(config["packages"]) == found | templates
    assert config["package-dir"]["rrpgen.templates"] == "templates"
    assert all(config["package-data"][t] == ["*.jinja"] for t in templates), "every template folder ships"
    assert not any(p.is_symlink() for p in PACKAGE.rglob("*")), "no symlinks in the package"


@pytest.mark.parametrize("edit", ["derive/tape.py", "backends/c/emit.py", "templates/c/robot.c.jinja"])
def test_the_cache_fingerprint_covers_every_subpackage_and_template(tmp_path, edit):
    package, templates = tmp_path / "rrpgen", tmp_path / "templates"
    shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "templates", templates)
    before = source_fingerprint(package, templates)
    target = templates / edit.removeprefix("templates/") if edit.startswith("templates/") else package / edit
    target.write_text(target.read_text() + "\n")
    assert source_fingerprint(package, templates) != before
