"""The example arms the benchmarks run: names in examples/ or paths to spec (YAML) or URDF files."""

from __future__ import annotations

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def find_specs(names: list[str] | None, default: tuple[str, ...]) -> tuple[list[tuple[str, Path]], list[str]]:
    """(name, path) of each arm to run, and a note for each one that has no spec."""
    present = {p.stem: p for p in sorted([*EXAMPLES.glob("*.urdf"), *EXAMPLES.glob("*.yaml")])}
    specs: list[tuple[str, Path]] = []
    notes: list[str] = []
    for name in names or default:
        given = Path(name)
        if given.suffix in (".yaml", ".yml", ".urdf") and given.is_file():
            specs.append((given.stem, given))
        elif name in present:
            specs.append((name, present[name]))
        else:
            notes.append(f"{name}: no spec (examples/{name}.yaml or .urdf missing), skipped")
    return specs, notes
