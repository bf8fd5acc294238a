"""Shared test set-up.

``@pytest.mark.native``: the test needs the native (C) force path; it is skipped, with
the reason, where that path is unavailable (not built, or ``RAILMJ_NATIVE=0``).
"""

import pytest


def pytest_collection_modifyitems(config, items):
    from railmj.sim import native

    if native.available():
        return
    skip = pytest.mark.skip(reason=f"native force path: {native.reason_unavailable()}")
    for item in items:
        if item.get_closest_marker("native") is not None:
            item.add_marker(skip)
