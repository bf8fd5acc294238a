"""railmj.track.geometry: design geometry in closed form (its docstrings and
docs/tracks.md, docs/conventions.md): cant angle and cant deficiency, the curve's
piecewise-linear curvature and cant (signed with the curve: positive rolled left), its
exact slopes and lengths, the triangular kink, and the refusals naming field and unit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from railmj.core.errors import ParameterError, TrackError
from railmj.track import make_track
from railmj.track.geometry import TRACK_WIDTH, Curve, Kink, cant_angle, cant_deficiency


def test_cant_angle_is_the_arcsine_of_height_over_width():
    assert TRACK_WIDTH == 1.5
    for h in (0.0, 0.05, 0.15, -0.1):
        assert cant_angle(h) == pytest.approx(math.asin(h / 1.5), rel=1e-15, abs=0)
    assert cant_angle(0.1, track_width=1.0) == pytest.approx(math.asin(0.1))
    with pytest.raises(ParameterError, match=r"height must be below track_width = 1.5 m"):
        cant_angle(1.6)


def test_cant_deficiency():
    """docs/tracks.md: ``h_d = 1.5 m (V²/(g R) - sin cant)``; the radius' sign ignored."""
    V, R, cant = 30.0, 800.0, 0.08
    want = 1.5 * (V**2 / (9.81 * R) - math.sin(cant))
    assert cant_deficiency(V, R, cant) == pytest.approx(want, rel=1e-12)
    assert cant_deficiency(V, -R, cant) == cant_deficiency(V, R, cant)
    # the balance speed has none
    vb = math.sqrt(9.81 * R * math.sin(cant))
    assert cant_deficiency(vb, R, cant) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ParameterError, match=r"radius must be nonzero \[m\]"):
        cant_deficiency(V, 0.0, cant)


LEN = dict(straight_in=40.0, transition_in=20.0, steady=120.0, transition_out=30.0,
           straight_out=10.0)  # fmt: skip


@pytest.mark.parametrize("radius", [500.0, -500.0])
def test_curve_is_piecewise_linear_in_closed_form(radius):
    cant = 0.1
    c = Curve(radius=radius, cant=cant, **LEN)
    k, sgn = 1.0 / radius, math.copysign(1.0, radius)
    s = np.array([-5.0, 0.0, 40.0, 45.0, 50.0, 60.0, 100.0, 180.0, 195.0, 210.0, 215.0, 1e4])
    frac = np.clip((s - 40.0) / 20.0, 0, 1) - np.clip((s - 180.0) / 30.0, 0, 1)
    smp = c.sample(s)
    np.testing.assert_allclose(smp.curvature, k * frac, rtol=1e-14, atol=1e-18)
    # the cant is signed with the curve: positive rolled left (docs/conventions.md)
    np.testing.assert_allclose(smp.cant, sgn * cant * frac, rtol=1e-14, atol=1e-18)
    slope = np.where((s >= 40.0) & (s < 60.0), k / 20.0, 0.0)
    slope = np.where((s >= 180.0) & (s < 210.0), -k / 30.0, slope)
    np.testing.assert_allclose(smp.curvature_ds, slope, rtol=1e-14, atol=0)
    for name in ("lateral", "vertical", "gauge", "cross_level"):
        assert not np.any(getattr(smp, name)), name
    assert c.steady_range == (60.0, 180.0)
    assert c.length == pytest.approx(220.0)


def test_curve_from_times_is_lengths_at_speed():
    V = 25.0
    a = Curve.from_times(V, [1.0, 2.0, 3.0, 2.0, 0.5], radius=700.0, cant=0.05)
    b = Curve(radius=700.0, cant=0.05, straight_in=25.0, transition_in=50.0, steady=75.0,
              transition_out=50.0, straight_out=12.5)  # fmt: skip
    assert a.describe() == b.describe()
    via = make_track({"kind": "curve", "radius": 700.0, "cant": 0.05, "speed": V,
                      "times": [1.0, 2.0, 3.0, 2.0, 0.5]})  # fmt: skip
    assert via.describe() == b.describe()


@pytest.mark.parametrize(
    "kw,exc,fragments",
    [
        ({"radius": 0.0}, ParameterError, ["curve.radius", "10 to 100000 m", "got 0.0 m"]),
        ({"cant": 0.6}, ParameterError, ["curve.cant", "< 0.5", "rad", "curve.cant_height [m]"]),
        ({"cant": -0.1}, ParameterError, ["curve.cant", "rad"]),
        ({"transition_in": 0.0}, ParameterError, ["curve.transition_in", "m"]),
        ({"steady": -1.0}, ParameterError, ["curve.steady", "m"]),
    ],
)
def test_curve_refusals(kw, exc, fragments):
    args = {"radius": 500.0, "cant": 0.1, **LEN, **kw}
    with pytest.raises(exc) as info:
        Curve(**args)
    for f in fragments:
        assert f in str(info.value), (f, str(info.value))


def test_curve_times_refusals():
    with pytest.raises(TrackError, match=r"curve.times must list .* got 3 values"):
        Curve.from_times(20.0, [1, 1, 1], radius=500.0)
    with pytest.raises(TrackError, match=r"curve.times"):
        Curve.from_times(20.0, "1,1,1,1", radius=500.0)


def test_kink_is_a_triangle():
    A, s0, L = -0.012, 100.0, 8.0
    k = Kink(amplitude=A, start=s0, length=L)
    s = np.array([90.0, 100.0, 102.0, 104.0, 106.0, 108.0, 120.0])
    want = A * np.maximum(0.0, 1.0 - np.abs(s - (s0 + L / 2)) / (L / 2))
    smp = k.sample(s)
    np.testing.assert_allclose(smp.lateral, want, rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(smp.lateral_ds, [0, 2 * A / L, 2 * A / L, -2 * A / L,
                                                -2 * A / L, 0, 0], rtol=1e-14)  # fmt: skip
    assert not np.any(smp.curvature) and not np.any(smp.vertical)
    assert k.describe() == {"kind": "kink", "amplitude": A, "start": s0, "length": L}
    with pytest.raises(ParameterError, match=r"kink.amplitude must be below 0.1 m"):
        Kink(amplitude=11.7, start=0.0, length=6.0)
    with pytest.raises(ParameterError, match=r"kink.length"):
        Kink(amplitude=0.01, start=0.0, length=0.0)


def test_curve_from_times_matches_lengths():
    v, radius, cant = 20.0, -500.0, 0.08
    timed = Curve.from_times(v, [2, 1, 6, 1], radius=radius, cant=cant)
    by_length = make_track(
        {"kind": "curve", "radius": radius, "cant": cant, "straight_in": 40.0,
         "transition_in": 20.0, "steady": 120.0, "transition_out": 20.0}
    )  # fmt: skip
    by_config = make_track(
        {"kind": "curve", "radius": radius, "cant": cant, "speed": v, "times": [2, 1, 6, 1]}
    )
    assert timed.describe() == by_length.describe() == by_config.describe()
    k = 1 / radius
    s = np.array([0.0, 39.9, 50.0, 60.0, 100.0, 180.0, 190.0, 200.0, 1e4, -5.0])
    smp = timed.sample(s)
    # Exact piecewise-linear values (rtol 1e-14: a few roundings of s/length).
    assert_allclose(smp.curvature, [0, 0, k / 2, k, k, k, k / 2, 0, 0, 0], rtol=1e-14, atol=0)
    assert_allclose(smp.cant, np.sign(radius) * cant * smp.curvature / k, rtol=1e-14)
    assert_allclose(
        smp.curvature_ds, [0, 0, k / 20, 0, 0, -k / 20, -k / 20, 0, 0, 0], rtol=1e-14, atol=0
    )
    assert_array_equal(smp.lateral, 0.0)
    assert timed.length == pytest.approx(200.0)


def test_curve_reference_case_cant_deficiency():
    # track.md: R = 200 m, 100 mm cant, 18 m/s -> ~150 mm deficiency, 1:400 gradient.
    cant = cant_angle(0.100)
    curve = Curve(radius=200.0, cant=cant, transition_in=40.0, steady=100.0, transition_out=40.0)
    assert cant_deficiency(18.0, 200.0, cant) == pytest.approx(0.150, abs=0.003)
    height_gradient = 1.5 * math.sin(curve.sample(40.0).cant) / 40.0
    assert height_gradient == pytest.approx(1 / 400)
    # curvature_ds is the exact slope of curvature (central difference on a line).
    e = 1e-3
    s = np.array([10.0, 150.0, 170.0])
    fd = (curve.sample(s + e).curvature - curve.sample(s - e).curvature) / (2 * e)
    assert_allclose(curve.sample(s).curvature_ds, fd, rtol=1e-9)


def test_kink_peak_and_slope():
    kink = make_track({"kind": "kink", "amplitude": 0.0117, "start": 100.0, "length": 6.0})
    s = np.array([99.0, 100.0, 101.5, 103.0, 104.5, 106.0, 107.0])
    smp = kink.sample(s)
    assert_allclose(smp.lateral, [0, 0, 0.00585, 0.0117, 0.00585, 0, 0], rtol=1e-14, atol=1e-18)
    slope = 0.0117 / 3.0  # ≈ 0.0039 rad, the reference gradient
    assert_allclose(smp.lateral_ds, [0, slope, slope, -slope, -slope, 0, 0], rtol=1e-14)
    assert slope == pytest.approx(0.0039)


def test_a_curve_s_cant_as_an_angle_or_as_a_height_not_both():
    """``cant_height`` [m] over the 1.5 m track width is ``cant = asin(h / 1.5)`` [rad]:
    the same track either way; both at once, a height in mm, a radius or a length in mm
    are refused naming the field and the unit."""
    from railmj.track.geometry import cant_height

    base = {"kind": "curve", "radius": 600.0, "transition_in": 50.0, "steady": 100.0,
            "transition_out": 50.0}  # fmt: skip
    s = np.linspace(0.0, 200.0, 41)
    by_height = make_track({**base, "cant_height": 0.1}).sample(s)
    by_angle = make_track({**base, "cant": math.asin(0.1 / 1.5)}).sample(s)
    np.testing.assert_array_equal(by_height.cant, by_angle.cant)
    assert cant_height(cant_angle(0.128)) == pytest.approx(0.128, rel=1e-15)
    with pytest.raises(ParameterError, match=r"curve.cant \[rad\] and curve.cant_height \[m\]"):
        make_track({**base, "cant": 0.05, "cant_height": 0.1})
    with pytest.raises(ParameterError, match=r"curve.cant_height must be <= 0.25 \[m\], got 100"):
        make_track({**base, "cant_height": 100})
    with pytest.raises(
        ParameterError, match=r"curve.radius .* got 600000.0 m \(a radius in mm\?\)"
    ):
        make_track({**base, "radius": 6e5})
    with pytest.raises(ParameterError, match=r"curve.steady must be <= 100000 \[m\]"):
        make_track({**base, "steady": 1e6})


def test_the_straight_kind_is_zero_everywhere_and_refuses_keys():
    """``straight``: every channel zero at every s (the free wheelset's track, instead
    of a curve of huge radius, which is now refused as a radius in mm)."""
    t = make_track({"kind": "straight"})
    smp = t.sample(np.linspace(-100.0, 5000.0, 11))
    for f in dataclasses.fields(smp):
        assert not np.any(getattr(smp, f.name)), f.name
    with pytest.raises(TrackError, match="unknown key 'radius' for track kind 'straight'"):
        make_track({"kind": "straight", "radius": 1e9})
