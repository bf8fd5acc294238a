"""railmj.contact.profile_checks: the checks on a profile's points (enough finite points,
y strictly increasing, a plausible extent, the length unit named when it looks wrong)
and on a wheel's flange. Read from a file, each message names the file, the line, the
value and the unit; built directly, a Profile is checked the same way.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.profile_checks import FLANGE_HEIGHT_MIN, MIN_POINTS, check_points
from railmj.contact.profile_files import read_profile
from railmj.contact.profiles import Profile
from railmj.core.errors import ParameterError
from tests.contact.profile_csv import DATA, write_csv


def test_non_monotonic_profile_names_the_line(tmp_path, s1002):
    y = s1002.y.copy()
    y[100], y[101] = y[101], y[100]
    f = write_csv(tmp_path / "swap.csv", y, s1002.z)
    # Header on line 2 after one comment line, so point k (0-based) is on line k + 3.
    with pytest.raises(ParameterError, match=r"swap\.csv, line 104: y must increase.*mm"):
        read_profile(f, "wheel")


def test_nan_names_the_line_and_unit(tmp_path, s1002):
    z = s1002.z.copy()
    z[10] = np.nan
    f = write_csv(tmp_path / "nan.csv", s1002.y, z)
    with pytest.raises(ParameterError, match=r"nan\.csv, line 13: z must be finite \[mm\]"):
        read_profile(f, "wheel")


def test_wrong_units_are_caught_and_named(tmp_path, s1002):
    # metres written under a mm header: a wheel 0.13 mm wide
    f = write_csv(tmp_path / "m_as_mm.csv", s1002.y, s1002.z, "y_mm,z_mm", 1.0)
    with pytest.raises(ParameterError, match="metres read as millimetres"):
        read_profile(f, "wheel")
    # millimetres under a m header: a wheel 130 m wide
    f = write_csv(tmp_path / "mm_as_m.csv", s1002.y, s1002.z, "y_m,z_m", 1e3)
    with pytest.raises(ParameterError, match=r"129\.6\d* m .*millimetres read as metres"):
        read_profile(f, "wheel")
    # a SIMPACK file whose units factor says metres while its points are in mm
    text = open(f"{DATA}/MBench_S1002_v3.prw").read().replace("+1.000000000000000e+03", "1.0")
    bad = tmp_path / "units.prw"
    bad.write_text(text)
    with pytest.raises(ParameterError, match=r"units\.prw.*millimetres read as metres"):
        read_profile(bad)


def test_wheel_with_z_downwards_is_refused(tmp_path, s1002):
    f = write_csv(tmp_path / "zdown.csv", s1002.y, -s1002.z)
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
    short = write_csv(tmp_path / "short.csv", s1002.y[:5], s1002.z[:5])
    with pytest.raises(ParameterError, match="at least 20 points, got 5"):
        read_profile(short, "wheel")


def test_check_points_names_where_and_unit_without_a_file():
    """Called directly (no file lines), the index of the bad point is named instead."""
    y = np.linspace(-0.03, 0.03, MIN_POINTS)
    z = np.zeros_like(y)
    lines = tuple(f"point {i}" for i in range(y.size))
    check_points(y, z, "here", "rail", lines, "m")  # a valid profile passes
    with pytest.raises(ParameterError, match=rf"at least {MIN_POINTS} points, got {y.size - 1}"):
        check_points(y[1:], z[1:], "here", "rail", lines, "m")
    z[3] = np.inf
    with pytest.raises(ParameterError, match=r"profile here, point 3: z must be finite \[mm\]"):
        check_points(y, z, "here", "rail", lines, "m")


def test_a_wheel_flange_back_and_origin_are_checked(s1002):
    """check_wheel: the tape circle (y = 0) inside the profile, the flange back beyond
    the flange tip (and within 200 mm), no points beyond the flange back; a flange
    shallower than FLANGE_HEIGHT_MIN is no flange."""
    y, z = np.asarray(s1002.y), np.asarray(s1002.z)
    Profile(y, z, "wheel", name="ok", flange_back=s1002.flange_back)  # as shipped: passes
    with pytest.raises(ParameterError, match=r"wheel profile tip: flange_back must lie beyond"):
        Profile(y, z, "wheel", name="tip", flange_back=-0.050)  # inside the flange
    with pytest.raises(ParameterError, match="within 200 mm, got -250.000 mm"):
        Profile(y, z, "wheel", name="far", flange_back=-0.250)
    with pytest.raises(ParameterError, match=r"lie beyond the flange back at -65\.000 mm"):
        Profile(y, z, "wheel", name="short", flange_back=-0.065)  # points reach -69.6 mm
    tread = y > -0.030
    with pytest.raises(ParameterError, match=r"origin \(tape circle, y = 0\) must lie within"):
        Profile(y[tread] + 0.040, z[tread], "wheel", name="shifted")
    shallow = np.maximum(z, -0.9 * FLANGE_HEIGHT_MIN)
    with pytest.raises(ParameterError, match="no flange found on the track-centre side"):
        Profile(y, shallow, "wheel", name="shallow")
