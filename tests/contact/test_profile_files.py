"""Reading profiles from files (SIMPACK, CSV): the points and kind read, and malformed
files refused with the file named.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.profile_files import read_profile
from railmj.core.errors import ConfigError, DataFileNotFoundError
from tests.contact.profile_csv import DATA, write_csv

# ---------------------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------------------


def test_csv_round_trip_mm_and_m(tmp_path, s1002):
    for header, scale in (("y_mm,z_mm", 1e3), ("y [m], z [m]", 1.0)):
        f = write_csv(tmp_path / f"w{scale}.csv", s1002.y, s1002.z, header, scale)
        p = read_profile(f)
        assert p.kind == "wheel"  # told from the shape: a deep minimum at one end
        np.testing.assert_allclose(p.y, s1002.y, atol=1e-11)
        np.testing.assert_allclose(p.z, s1002.z, atol=1e-11)


def test_csv_wheel_with_flange_on_the_positive_side_is_mirrored(tmp_path, s1002):
    f = write_csv(tmp_path / "flipped.csv", -s1002.y[::-1], s1002.z[::-1])
    p = read_profile(f, "wheel")
    assert "mirrored" in p.source
    np.testing.assert_allclose(p.y, s1002.y, atol=1e-11)


def test_csv_rail_kind_from_shape(tmp_path, uic60):
    p = read_profile(write_csv(tmp_path / "rail.csv", uic60.y, uic60.z))
    assert p.kind == "rail" and p.inclination == 0.0


# ---------------------------------------------------------------------------------------
# Malformed files (the checks of the points read are tests/contact/test_profile_checks.py)
# ---------------------------------------------------------------------------------------


def test_malformed_files(tmp_path):
    f = tmp_path / "nohead.csv"
    f.write_text("1.0,2.0\n3.0,4.0\n")
    with pytest.raises(ConfigError, match="needs a header.*y_mm,z_mm"):
        read_profile(f, "rail")
    f = tmp_path / "badhead.csv"
    f.write_text("lateral,height\n1,2\n")
    with pytest.raises(ConfigError, match="y_mm,z_mm"):
        read_profile(f, "rail")
    f = tmp_path / "nopoints.prr"
    f.write_text("header.begin\n type = 0\nheader.end\n")
    with pytest.raises(ConfigError, match="no 'point.begin'"):
        read_profile(f)
    with pytest.raises(DataFileNotFoundError, match="does not exist"):
        read_profile(tmp_path / "missing.prw")


def test_kind_mismatch_is_refused():
    with pytest.raises(ConfigError, match="describes a wheel profile.*kind='rail'"):
        read_profile(f"{DATA}/MBench_S1002_v3.prw", "rail")
