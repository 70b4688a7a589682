"""The code's shape: no function over 60 lines outside generated code (issue 14's limit)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "sagittal"


def test_no_function_is_over_sixty_lines() -> None:
    long = []
    for path in sorted(ROOT.rglob("*.py")):
        if "_generated" in path.parts or path.name.startswith("_winter_"):
            continue  # printed by the derivation, not written
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = (node.end_lineno or node.lineno) - node.lineno + 1
                if lines > 60:
                    long.append(f"{path.relative_to(ROOT)}:{node.name} ({lines} lines)")
    assert not long, long
