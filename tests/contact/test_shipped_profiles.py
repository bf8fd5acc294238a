"""The shipped profiles: their names, and the benchmark rail recognised by content."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.profile_files import read_profile
from railmj.contact.shipped_profiles import SHIPPED_PROFILES, shipped_profile
from railmj.core.errors import ParameterError

DATA = shipped_profile("S1002").source.split(" (")[0].rsplit("/", 1)[0]


def test_shipped_names_and_unknown_name():
    assert set(SHIPPED_PROFILES) == {"S1002", "UIC60"}
    assert shipped_profile("60E1") is shipped_profile("uic60")
    with pytest.raises(ParameterError, match="S1002.*UIC60.*got 'S1003'"):
        shipped_profile("S1003")


def test_reading_the_benchmark_rail_by_path_keeps_its_inclination(uic60):
    # Recognised by content: the benchmark file is already inclined 1:40.
    p = read_profile(f"{DATA}/MBench_UIC60_v3.prr")
    assert p.inclination == pytest.approx(1 / 40)
    np.testing.assert_array_equal(p.y, uic60.y)


def test_an_unknown_profile_name_lists_the_shipped_ones_and_the_closest():
    from railmj.contact.shipped_profiles import load_profile
    from railmj.core.errors import DataFileNotFoundError

    with pytest.raises(
        DataFileNotFoundError, match=r"shipped: \['S1002', 'UIC60'\]\) \(did you mean 'S1002'\?\)"
    ):
        load_profile("S1020", "wheel")
