"""Lines, functions and functions over 60 lines per package of ``src/sagittal`` (generated code left out).

``python scripts/function_sizes.py [--list]`` prints one row per package (lines / functions /
functions over 60 lines) and, with ``--list``, each function over 60 lines. Generated modules
(``_generated/``, the ``_winter_*`` Fourier tables) are not counted: they are printed by the
derivation, not written. ``tests/test_code_shape.py`` holds the 60-line limit.
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "sagittal"
LIMIT = 60


def generated(path: Path) -> bool:
    """Whether ``path`` is a generated module."""
    return "_generated" in path.parts or path.name.startswith("_winter_")


def functions(path: Path) -> list[tuple[str, int]]:
    """(name, lines) of every function and method in the module at ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)  # type: ignore[operator]
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)]


def main(argv: list[str]) -> int:
    rows: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0])
    long: list[str] = []
    for path in sorted(ROOT.rglob("*.py")):
        if generated(path):
            continue
        parts = path.relative_to(ROOT).parts
        row = rows[parts[0] if len(parts) > 1 else "(top)"]
        row[0] += path.read_text(encoding="utf-8").count("\n")
        for name, n in functions(path):
            row[1] += 1
            if n > LIMIT:
                row[2] += 1
                long.append(f"{n:4d} {path.relative_to(ROOT)}:{name}")
    total = [sum(r[i] for r in rows.values()) for i in range(3)]
    for name, (lines, count, over) in [*sorted(rows.items()), ("total", total)]:
        print(f"{name:10s} {lines:6d} lines  {count:5d} functions  {over:3d} over {LIMIT} lines")
    if "--list" in argv:
        print("\n".join(long))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
