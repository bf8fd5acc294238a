"""The package's layers (docs/architecture.md): every import of a railmj module, at
module level or inside a function, goes to its own layer or one below it; layers of one
rank (networks, contact, track) do not import each other; ``railmj/`` itself holds only
the public API and the table of moved paths."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "railmj"

#: the layers from the ground up; a layer imports only those of a lower rank
RANK = {
    "core": 0,
    "networks": 1,
    "contact": 1,
    "track": 1,
    "vehicles": 2,
    "sim": 3,
    "analysis": 4,
    "run": 5,
    "assess": 6,
    "io": 7,
    "optimise": 8,
    "cli": 9,
}


def _imports(path: Path):
    """``(line, target layer)`` of every absolute ``railmj.<layer>`` import."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "railmj" and len(parts) > 1:
                yield node.lineno, parts[1]


def test_railmj_itself_holds_only_the_public_api_and_the_moved_paths():
    top = sorted(p.name for p in ROOT.glob("*.py"))
    assert top == ["__init__.py", "_moved.py"]
    assert {p.name for p in ROOT.iterdir() if p.is_dir() and (p / "__init__.py").exists()} == set(
        RANK
    )


def test_no_import_goes_up_or_sideways():
    bad = []
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT)
        if len(rel.parts) == 1:
            continue  # the public API and the aliases name modules as strings
        own = rel.parts[0]
        for line, target in _imports(path):
            if target not in RANK:
                bad.append(f"{rel}:{line} imports railmj.{target}, which is not a layer")
            elif target != own and RANK[target] >= RANK[own]:
                bad.append(f"{rel}:{line} ({own}) imports railmj.{target}")
    assert not bad, "\n".join(bad)
