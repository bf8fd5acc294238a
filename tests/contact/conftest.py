"""Fixtures of the contact tests: the shipped benchmark profiles and their default
contact table (built once per session, cached in memory by ``contact_table``)."""

from __future__ import annotations

import pytest

from railmj.contact.shipped_profiles import shipped_profile
from railmj.contact.tabulation import ContactTable, contact_table


@pytest.fixture(scope="module")
def s1002():
    return shipped_profile("S1002")


@pytest.fixture(scope="module")
def uic60():
    return shipped_profile("UIC60")


@pytest.fixture(scope="module")
def table(s1002, uic60) -> ContactTable:
    """The benchmark pair at the default parameters (gauge 1435, flange-back 1360,
    r0 460 mm, ±15 mm at 0.1 mm, gauge offsets -3 ... +3 mm); built once, cached."""
    return contact_table(s1002, uic60)
