"""railmj.track.table: the track as a run sees it (the module and class docstrings are
the contract). Channels at the stage times ``k dt/2`` equal the track's own samples at
each body's station; a constant curve gives κ = 1/R, the cant angle, and the frame
offsets ``h_B = x_B/R``, ``v_B = x_B²/(2R)`` in closed form; the rates are the time
derivatives of the channels; a run beyond the track is refused."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.core.errors import ParameterError
from railmj.track import make_track
from railmj.track.table import TrackTable

V = 31.0
#: two-axle-like stations [m] (front wheelset, carbody, rear wheelset): wheelsets 0, 2
STATIONS = np.array([4.5, 0.0, -4.5])
WHEELS = np.array([0, 2])
S0 = 4.5  # the rear wheelset at s = 0
#: the table integrates the heading on a 0.05 m grid and interpolates linearly: on a
#: curve of radius R, Phi (quadratic) is off by at most (1/R) step² / 8 between nodes,
#: twice that for a difference of two values
STEP = 0.05


def _table(track, dt=2e-3, nsteps=1000, **kw):
    return TrackTable.build(track, V, STATIONS, WHEELS, S0, dt, nsteps, 9.0, **kw)


def test_stage_times_and_wheel_channels_equal_the_tracks_samples():
    track = make_track({"kind": "erri-low", "seed": 2, "length": 400.0})
    dt, n = 2e-3, 1500
    tab = _table(track, dt, n)
    k = np.arange(2 * n + 3)
    np.testing.assert_allclose(tab.s_c, S0 + V * k * dt / 2, rtol=0, atol=1e-12)
    assert tab.nhalf == 2 * n + 3
    for i, b in enumerate(WHEELS):
        smp = track.sample(tab.s_c + STATIONS[b])
        np.testing.assert_array_equal(tab.ya[:, i], smp.lateral)
        np.testing.assert_array_equal(tab.zv[:, i], smp.vertical)
        np.testing.assert_array_equal(tab.cl[:, i], smp.cross_level)
        np.testing.assert_array_equal(tab.gauge[:, i], smp.gauge)
        assert np.ptp(smp.lateral) > 1e-4  # the channels are not empty
    # a straight track: no frame offsets, no curvature, no cant
    for name in ("v", "vd", "vdd", "h", "hd", "hdd", "curv", "cant", "cbar", "r"):
        assert not np.any(getattr(tab, name)), name


def test_rates_are_the_time_derivatives_of_the_channels():
    track = make_track({"kind": "erri-low", "seed": 5, "length": 400.0})
    dt = 2e-3
    tab = _table(track, dt, 1500)
    half = dt / 2
    for i in range(len(WHEELS)):
        want = np.gradient(tab.zv[:, i], half)[1:-1]
        got = tab.zv_dot[1:-1, i]
        assert np.max(np.abs(got - want)) < 2e-3 * np.max(np.abs(want)), i
        want = np.gradient(tab.cl[:, i], half)[1:-1]
        got = tab.cl_dot[1:-1, i]
        assert np.max(np.abs(got - want)) < 2e-3 * np.max(np.abs(want)), i
    off = _table(track, dt, 1500, vertical=False)
    assert not np.any(off.zv_dot) and not np.any(off.cl_dot)
    np.testing.assert_array_equal(off.zv, tab.zv)


R, CANT = 600.0, 0.1
LEN = {"straight_in": 40.0, "transition_in": 60.0, "steady": 200.0, "transition_out": 60.0}


def _theta_phi(s, radius):
    """Closed-form heading Theta = ∫κ and Phi = ∫Theta of the curve (in and steady)."""
    a, lt = LEN["straight_in"], LEN["transition_in"]
    k = 1.0 / radius
    u = np.clip(s - a, 0.0, lt)
    w = np.clip(s - a - lt, 0.0, None)
    theta = k * u**2 / (2 * lt) + k * w
    phi = k * u**3 / (6 * lt) + (k * lt / 2) * w + k * w**2 / 2
    return theta, phi


def _curve(radius):
    return make_track({"kind": "curve", "radius": radius, "cant": CANT, **LEN})


def _steady(tab):
    a = LEN["straight_in"] + LEN["transition_in"]
    b = a + LEN["steady"]
    return (tab.s_c + STATIONS.min() > a + 1.0) & (tab.s_c + STATIONS.max() < b - 1.0)


def test_constant_curve_in_closed_form():
    tab = _table(_curve(R), 2e-3, 4000)
    st = _steady(tab)
    assert st.sum() > 1000
    np.testing.assert_allclose(tab.curv[st], 1.0 / R, rtol=1e-12)
    np.testing.assert_allclose(tab.cant[st], CANT, rtol=1e-12)
    np.testing.assert_allclose(tab.cbar[st], CANT, rtol=1e-9)
    np.testing.assert_allclose(tab.r[st], 0.0, atol=1e-9)
    x = STATIONS[None, :]
    np.testing.assert_allclose(tab.h[st], np.broadcast_to(x / R, tab.h[st].shape), atol=1e-9)
    v_want = np.broadcast_to(x**2 / (2 * R), tab.v[st].shape)
    np.testing.assert_allclose(tab.v[st], v_want, rtol=0, atol=2 * STEP**2 / (8 * R))
    for name in ("hd", "hdd", "vd", "vdd"):
        np.testing.assert_allclose(getattr(tab, name)[st], 0.0, atol=1e-9, err_msg=name)


def test_frame_offsets_through_the_transition_equal_the_closed_form():
    """docs: ``h_B = Theta(s_B) - Theta(s_c)``, ``v_B = Phi(s_B) - Phi(s_c) - x_B
    Theta(s_c)``, with Theta and Phi integrated here in closed form."""
    tab = _table(_curve(R), 2e-3, 4000)
    s_end = LEN["straight_in"] + LEN["transition_in"] + LEN["steady"]
    keep = tab.s_c + STATIONS.max() < s_end
    s_c = tab.s_c[keep]
    th_c, ph_c = _theta_phi(s_c, R)
    for b, x in enumerate(STATIONS):
        th_b, ph_b = _theta_phi(s_c + x, R)
        np.testing.assert_allclose(tab.h[keep, b], th_b - th_c, atol=1e-8)
        v_want = ph_b - ph_c - x * th_c
        np.testing.assert_allclose(tab.v[keep, b], v_want, rtol=0, atol=2 * STEP**2 / (8 * R))
    # and the rates are their time derivatives: a central difference is off by at most
    # the half step times the largest second derivative (where the curvature has corners)
    half = tab.dt / 2
    lt = LEN["transition_in"]
    for b, x in enumerate(STATIONS):
        hd = np.gradient(tab.h[keep, b], half)[1:-1]
        bound = half * 2 * V**2 / (R * lt)
        np.testing.assert_allclose(tab.hd[keep, b][1:-1], hd, rtol=0, atol=bound)
        vd = np.gradient(tab.v[keep, b], half)[1:-1]
        bound = half * (V**2 / R + abs(x) * V**2 / (R * lt))
        np.testing.assert_allclose(tab.vd[keep, b][1:-1], vd, rtol=0, atol=bound)


def test_a_right_hand_curve_mirrors_the_left_one_in_plan():
    left, right = _table(_curve(R), 2e-3, 4000), _table(_curve(-R), 2e-3, 4000)
    for name in ("curv", "h", "hd", "v", "vd"):
        np.testing.assert_allclose(getattr(right, name), -getattr(left, name), atol=1e-15)


def test_a_right_hand_curve_is_canted_to_the_right():
    """docs/conventions.md: cant positive when the track is rolled towards the left, so
    a right-hand curve's cant is negative (``Curve.sample`` gives -CANT)."""
    tab = _table(_curve(-R), 2e-3, 4000)
    st = _steady(tab)
    assert np.all(_curve(-R).sample(tab.s_c[st]).cant == -CANT)
    np.testing.assert_allclose(tab.cant[st], -CANT, rtol=1e-12)


def test_a_run_beyond_the_track_is_refused_naming_the_range():
    track = make_track({"kind": "random", "seed": 1, "length": 100.0})
    with pytest.raises(ParameterError) as info:
        _table(track, 2e-3, 5000)  # 10 s at 31 m/s: 310 m
    msg = str(info.value)
    for part in ("from s = ", "m to", "covers", "simulation.duration", "track.length"):
        assert part in msg, (part, msg)
