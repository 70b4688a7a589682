"""Using the models pays no derivation cost: sympy is never imported, and the layers stay ordered."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "sagittal"

#: Lower layers never import higher ones (docs/architecture.md).
LAYERS = ["conventions", "errors", "files", "tables", "params", "model", "reference", "balance",
          "inverse", "synthesis", "control", "sim", "audit", "analysis", "study", "cli"]


def test_models_work_without_importing_sympy() -> None:
    code = ("import sys, numpy as np, sagittal as sg\n"
            "b = sg.presets.winter_subject()\n"
            "sg.ReducedModel(b).forward_dynamics(np.zeros(5), np.zeros(5), np.zeros(5))\n"
            "sg.FullModel(b).mass_matrix(np.zeros(13))\n"
            "import sagittal.model.contact\n"
            "print('sympy' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "sagittal" or len(parts) < 2:
        return None
    name = "params" if parts[1] == "presets" else parts[1]
    return LAYERS.index(name) if name in LAYERS else None


def test_no_module_imports_a_higher_layer() -> None:
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC.parent).with_suffix("")
        own = _layer(".".join(rel.parts))
        if own is None:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
            for name in names:
                other = _layer(name)
                assert other is None or other <= own, f"{rel} imports {name}"
