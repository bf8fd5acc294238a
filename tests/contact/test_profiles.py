"""Wheel and rail profiles: reading (SIMPACK, CSV), checks on load, the interpolant.

The shipped files are the Manchester contact benchmark's S1002 wheel and UIC60 rail
(v3), sampled from their analytic definitions to 8 significant figures; tolerances
below come from that sampling or from the spline's known interpolation error.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.profiles import (
    SHIPPED_PROFILES,
    Profile,
    read_profile,
    shipped_profile,
)
from railmj.core.errors import ConfigError, DataFileNotFoundError, ParameterError

DATA = shipped_profile("S1002").source.split(" (")[0].rsplit("/", 1)[0]


@pytest.fixture(scope="module")
def s1002() -> Profile:
    return shipped_profile("S1002")


@pytest.fixture(scope="module")
def uic60() -> Profile:
    return shipped_profile("UIC60")


def _write_csv(path, y, z, header="y_mm,z_mm", scale=1e3):
    rows = "\n".join(f"{a * scale:.9g},{b * scale:.9g}" for a, b in zip(y, z, strict=True))
    path.write_text(f"# test profile\n{header}\n{rows}\n")
    return path


# ---------------------------------------------------------------------------------------
# The shipped profiles
# ---------------------------------------------------------------------------------------


def test_s1002_orientation_and_landmarks(s1002):
    # After SIMPACK's mirror.y / inversion the flange lies at negative y; the file's
    # first point (y = 70 mm, the flange back) is commented out, so data start 0.387 mm
    # inside the -70 mm flange back. z is turned up: the flange tip ~28 mm below.
    assert s1002.kind == "wheel" and not s1002.mirrored
    assert s1002.flange_back == pytest.approx(-0.070)
    np.testing.assert_allclose(s1002.y[[0, -1]], [-0.069612628, 0.060], atol=1e-12)
    assert np.all(np.diff(s1002.y) > 0)
    i_tip = np.argmin(s1002.z)
    # Highest z_down in the file: 27.999518 mm at y = 54.892493 mm (before mirroring).
    assert s1002.y[i_tip] == pytest.approx(-0.054892493, abs=1e-12)
    assert s1002.z[i_tip] == pytest.approx(-0.027999518, abs=1e-12)
    # Tape circle at the origin.
    assert abs(float(s1002.height(0.0))) < 1e-6


def test_uic60_is_inclined_and_has_the_60e1_radii(uic60):
    assert uic60.kind == "rail" and uic60.inclination == pytest.approx(1 / 40)
    # 60E1 head: R300 crown, R80 shoulders, R13 gauge corner. The shipped points lie on
    # those arcs to 1e-6 mm; an interpolating cubic spline through points ~0.3-1 mm
    # apart reproduces a circle's curvature to O((h/R)^2), well under 0.5 %.
    for y, radius in ((-0.0015, 0.300), (-0.010, 0.300), (-0.020, 0.080), (-0.035, 0.013)):
        np.testing.assert_allclose(
            -1.0 / uic60.curvature(y), radius, rtol=5e-3, err_msg=f"radius at {y} m"
        )
    # Top of rail close to the origin (the benchmark's reference point).
    assert abs(uic60.z.max()) < 1e-6


def test_spline_interpolates_the_points(s1002, uic60):
    # Interpolating spline: at the data points the height equals the data (points
    # closer than 0.01 mm to a neighbour are dropped first, which moves the curve by
    # far less than the 1e-9 m tolerance on the tread, where no points are dropped).
    for prof in (s1002, uic60):
        inner = (prof.y > prof.y[0] + 5e-3) & (prof.y < prof.y[-1] - 5e-3)
        flat = inner & (np.abs(np.gradient(prof.z, prof.y)) < 3.0)
        np.testing.assert_allclose(prof.height(prof.y[flat]), prof.z[flat], atol=1e-9)


def test_slope_and_curvature_of_a_circular_arc():
    # A circle sampled every 0.5 mm: slope -y/sqrt(R^2-y^2) and curvature -1/R exactly;
    # the spline's errors are O(h^4) in height and O(h^2) in curvature, (h/R)^2 = 3e-6.
    R = 0.3
    y = np.linspace(-0.04, 0.04, 161)
    z = np.sqrt(R * R - y * y) - R
    p = Profile(y, z, "rail", name="arc")
    yq = np.linspace(-0.03, 0.03, 13)
    np.testing.assert_allclose(p.slope(yq), -yq / np.sqrt(R * R - yq * yq), atol=1e-8)
    np.testing.assert_allclose(p.curvature(yq), -1.0 / R, rtol=1e-4)


def test_mirror_round_trip(s1002):
    m = s1002.mirror()
    assert m.mirrored and m.flange_back == pytest.approx(0.070)
    np.testing.assert_array_equal(m.y, -s1002.y[::-1])
    np.testing.assert_allclose(m.height(0.03), s1002.height(-0.03), atol=1e-12)
    back = m.mirror()
    np.testing.assert_array_equal(back.y, s1002.y)
    assert not back.mirrored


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


def test_profile_constructor_checks():
    y = np.linspace(-0.03, 0.03, 50)
    with pytest.raises(ParameterError, match="kind must be one of"):
        Profile(y, 0 * y, "axle")
    with pytest.raises(ParameterError, match="same length"):
        Profile(y, y[:-1], "rail")
    with pytest.raises(ParameterError, match="inclination"):
        Profile(y, -(y**2), "rail", inclination=0.5)
    with pytest.raises(ParameterError, match="flange_back is for wheels only"):
        Profile(y, -(y**2), "rail", flange_back=-0.07)
    with pytest.raises(ParameterError, match="must lie within the rail profile"):
        Profile(y, -(y**2), "rail").height(0.05)
