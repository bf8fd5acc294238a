"""Fixtures of the report tests."""

from __future__ import annotations

import pytest

from railmj.optimise import run_job
from tests.optimise.jobs import LY2, quiet, ride_job


@pytest.fixture(scope="package")
def study(tmp_path_factory):
    """A small two-search study's output folder (run once for the report tests)."""
    out = tmp_path_factory.mktemp("study")
    ly1 = {"layout": "Ly1", "parameters": {"lateral.c": {"min": 1e3, "max": 1e5, "unit": "N s/m"}}}
    run_job(ride_job(max_evals=12, searches=[ly1, LY2]), out, workers=1, log=quiet, replay=False)
    return out
