"""What the benchmarks share: the example arms they run (names in examples/ or paths to spec (YAML) or
URDF files) and the Markdown tables they print.  Importing it puts the repository it belongs to
first on ``sys.path``, so that a benchmark measures the rrpgen of the checkout it is run from (a
fresh clone its own), not another one an environment has installed."""

from __future__ import annotations

import sys
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parent.parent
EXAMPLES = REPOSITORY / "examples"
sys.path.insert(0, str(REPOSITORY))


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


def table(headers: list[str], rows: list[list], text_columns: int = 1) -> str:
    """A Markdown table: the first ``text_columns`` columns left-aligned, the others right-aligned."""
    widths = [max(len(str(x)) for x in column) for column in zip(headers, *rows)]

    def line(cells) -> str:
        return "| " + " | ".join(str(c).ljust(w) if i < text_columns else str(c).rjust(w)
                                 for i, (c, w) in enumerate(zip(cells, widths))) + " |"

    return "\n".join([line(headers), "|" + "|".join("-" * (w + 2) for w in widths) + "|", *map(line, rows)])
