"""The installed package holds every subpackage of the source tree (pyproject.toml lists
them by hand: a subpackage left out works in an editable install and is missing from a
wheel)."""

from __future__ import annotations

from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in (ROOT / "railmj").rglob("__init__.py")
        if "__pycache__" not in init.parts
    }
    assert found - listed == set(), "subpackages missing from pyproject.toml's packages"
    assert listed - found <= {"railmj.mjcf"}, "listed packages that do not exist"
