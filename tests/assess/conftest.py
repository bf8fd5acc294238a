"""The assess tests' shared fixture: the quick assessment of the example, run once per
session (:mod:`tests.assess.quick`)."""

from __future__ import annotations

import json

import pytest

from tests.assess.quick import quick_assessment


@pytest.fixture(scope="session")
def quick(tmp_path_factory):
    """``(folder, process, assessment)`` of the shared quick assessment."""
    folder, proc = quick_assessment(tmp_path_factory)
    return folder, proc, json.loads((folder / "assessment.json").read_text())
