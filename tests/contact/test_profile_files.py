"""Reading profiles from files (SIMPACK, CSV) and the checks on what is read: each
message names the file, the line and the value.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.profile_files import read_profile
from railmj.contact.shipped_profiles import shipped_profile
from railmj.core.errors import ConfigError, DataFileNotFoundError, ParameterError

DATA = shipped_profile("S1002").source.split(" (")[0].rsplit("/", 1)[0]


def _write_csv(path, y, z, header="y_mm,z_mm", scale=1e3):
    rows = "\n".join(f"{a * scale:.9g},{b * scale:.9g}" for a, b in zip(y, z, strict=True))
    path.write_text(f"# test profile\n{header}\n{rows}\n")
    return path


# ---------------------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------------------


def test_csv_round_trip_mm_and_m(tmp_path, s1002):
    for header, scale in (("y_mm,z_mm", 1e3), ("y [m], z [m]", 1.0)):
        f = _write_csv(tmp_path / f"w{scale}.csv", s1002.y, s1002.z, header, scale)
        p = read_profile(f)
        assert p.kind == "wheel"  # told from the shape: a deep minimum at one end
        np.testing.assert_allclose(p.y, s1002.y, atol=1e-11)
        np.testing.assert_allclose(p.z, s1002.z, atol=1e-11)


def test_csv_wheel_with_flange_on_the_positive_side_is_mirrored(tmp_path, s1002):
    f = _write_csv(tmp_path / "flipped.csv", -s1002.y[::-1], s1002.z[::-1])
    p = read_profile(f, "wheel")
    assert "mirrored" in p.source
    np.testing.assert_allclose(p.y, s1002.y, atol=1e-11)


def test_csv_rail_kind_from_shape(tmp_path, uic60):
    p = read_profile(_write_csv(tmp_path / "rail.csv", uic60.y, uic60.z))
    assert p.kind == "rail" and p.inclination == 0.0


# ---------------------------------------------------------------------------------------
# Bad profiles: errors name the file, the line, the value and the unit
# ---------------------------------------------------------------------------------------


def test_non_monotonic_profile_names_the_line(tmp_path, s1002):
    y = s1002.y.copy()
    y[100], y[101] = y[101], y[100]
    f = _write_csv(tmp_path / "swap.csv", y, s1002.z)
    # Header on line 2 after one comment line, so point k (0-based) is on line k + 3.
    with pytest.raises(ParameterError, match=r"swap\.csv, line 104: y must increase.*mm"):
        read_profile(f, "wheel")


def test_nan_names_the_line_and_unit(tmp_path, s1002):
    z = s1002.z.copy()
    z[10] = np.nan
    f = _write_csv(tmp_path / "nan.csv", s1002.y, z)
    with pytest.raises(ParameterError, match=r"nan\.csv, line 13: z must be finite \[mm\]"):
        read_profile(f, "wheel")


def test_wrong_units_are_caught_and_named(tmp_path, s1002):
    # metres written under a mm header: a wheel 0.13 mm wide
    f = _write_csv(tmp_path / "m_as_mm.csv", s1002.y, s1002.z, "y_mm,z_mm", 1.0)
    with pytest.raises(ParameterError, match="metres read as millimetres"):
        read_profile(f, "wheel")
    # millimetres under a m header: a wheel 130 m wide
    f = _write_csv(tmp_path / "mm_as_m.csv", s1002.y, s1002.z, "y_m,z_m", 1e3)
    with pytest.raises(ParameterError, match=r"129\.6\d* m .*millimetres read as metres"):
        read_profile(f, "wheel")
    # a SIMPACK file whose units factor says metres while its points are in mm
    text = open(f"{DATA}/MBench_S1002_v3.prw").read().replace("+1.000000000000000e+03", "1.0")
    bad = tmp_path / "units.prw"
    bad.write_text(text)
    with pytest.raises(ParameterError, match=r"units\.prw.*millimetres read as metres"):
        read_profile(bad)


def test_wheel_with_z_downwards_is_refused(tmp_path, s1002):
    f = _write_csv(tmp_path / "zdown.csv", s1002.y, -s1002.z)
    with pytest.raises(ParameterError, match="no flange found.*z measured downwards"):
        read_profile(f, "wheel")


def test_empty_and_short_files(tmp_path, s1002):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(ParameterError, match="at least 20 points, got 0 \\(empty\\)"):
        read_profile(empty, "rail")
    header_only = tmp_path / "header.csv"
    header_only.write_text("y_mm,z_mm\n")
    with pytest.raises(ParameterError, match="got 0"):
        read_profile(header_only, "rail")
    short = _write_csv(tmp_path / "short.csv", s1002.y[:5], s1002.z[:5])
    with pytest.raises(ParameterError, match="at least 20 points, got 5"):
        read_profile(short, "wheel")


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
