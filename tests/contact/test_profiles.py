"""Wheel and rail profiles: the shipped pair's landmarks, the interpolant (heights,
slopes, curvatures), mirroring and the constructor's checks.

The shipped files are the Manchester contact benchmark's S1002 wheel and UIC60 rail
(v3), sampled from their analytic definitions to 8 significant figures; tolerances
below come from that sampling or from the spline's known interpolation error.
"""

from __future__ import annotations

import numpy as np
import pytest

from railmj.contact.profiles import Profile
from railmj.core.errors import ParameterError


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
