"""railmj.track.base: the track interface (its docstrings and docs/tracks.md): a sum of
tracks samples channel-wise and its PSD is the sum of the PSDs; a grid track returns its
own samples at the nodes and refuses positions outside its range; make_track refuses
configs naming what is wrong; a file-reading kind is not served from the cache."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.core.errors import TrackError
from railmj.track import Track, make_track, write_measured_csv
from railmj.track.base import SumTrack, TrackSample, track_kinds

FIELDS = list(TrackSample.__dataclass_fields__)
KINK = {"kind": "kink", "amplitude": 0.01, "start": 10.0, "length": 6.0}
CURVE = {"kind": "curve", "radius": -400.0, "cant": 0.05, "straight_in": 5.0,
         "transition_in": 20.0, "steady": 100.0, "transition_out": 20.0}  # fmt: skip


def test_sum_samples_channel_wise():
    a, b, c = make_track(KINK), make_track(CURVE), make_track({"kind": "erri-low", "seed": 3})
    total = make_track({"kind": "sum", "tracks": [KINK, CURVE, c.describe()]})
    assert isinstance(total, SumTrack) and isinstance(a + b, SumTrack)
    s = np.linspace(0.0, 150.0, 301)
    got = total.sample(s)
    for f in FIELDS:
        want = getattr(a.sample(s), f) + getattr(b.sample(s), f) + getattr(c.sample(s), f)
        np.testing.assert_allclose(getattr(got, f), want, rtol=1e-13, atol=1e-18, err_msg=f)
    assert total.steady_range == b.steady_range  # the one curve's steady part
    assert np.any(got.curvature) and np.any(got.lateral) and np.any(got.vertical)


def test_sum_psd_is_the_sum_of_psds_and_needs_every_component_to_have_one():
    a = make_track({"kind": "random", "seed": 1, "length": 500.0})
    b = make_track({"kind": "erri-low", "seed": 2, "length": 500.0})
    om = np.array([0.1, 0.5, 1.0, 3.0])
    np.testing.assert_allclose((a + b).psd("lateral", om), a.psd("lateral", om) +
                               b.psd("lateral", om), rtol=1e-14)  # fmt: skip
    with pytest.raises(TrackError, match=r"has no PSD"):
        (a + make_track(KINK)).psd("lateral", om)
    with pytest.raises(TrackError, match=r"kind 'kink' has no PSD"):
        make_track(KINK).lateral_psd(om)


def test_a_grid_track_returns_its_samples_at_the_nodes_and_refuses_outside(tmp_path):
    s = np.linspace(0.0, 50.0, 101)
    src = make_track({"kind": "erri-low", "seed": 4, "length": 200.0}).sample(s)
    path = tmp_path / "m.csv"
    write_measured_csv(path, s, src)
    t = make_track({"kind": "measured", "path": str(path)})
    got = t.sample(s)
    for f in ("lateral", "vertical", "gauge", "cross_level"):
        np.testing.assert_allclose(getattr(got, f), getattr(src, f), rtol=1e-15, atol=1e-18)
    assert t.s_range == (0.0, 50.0)
    for bad in (50.5, -1.0, math.nan):
        with pytest.raises(TrackError, match=r"kind 'measured' is defined for s in \[0.0, 50.0\]"):
            t.sample(np.array([1.0, bad]))
    with pytest.raises(TrackError, match=r"got s = 50.30\d* m"):  # the first one outside
        t.sample(np.linspace(0.0, 60.0, 100))
    # a file-reading kind is not cached: a changed file is read again
    write_measured_csv(path, s, src + src)
    again = make_track({"kind": "measured", "path": str(path)})
    np.testing.assert_allclose(again.sample(s).lateral, 2 * src.lateral, rtol=1e-14, atol=1e-18)


@pytest.mark.parametrize(
    "cfg,fragments",
    [
        ("random", ["mapping with a 'kind'"]),
        ({"seed": 1}, ["needs a 'kind' key", "'random'", "['seed']"]),
        ({"kind": "bumpy"}, ["unknown track kind 'bumpy'", "kink", "measured"]),
        ({"kind": "kink", "amplitude": 0.01, "start": 0.0}, ["kink", "'length'"]),
        ({**KINK, "speed": 3.0}, ["'speed'", "kink"]),
        ({"kind": "sum", "tracks": []}, ["at least one track"]),
        ({"kind": "sum", "tracks": "kink"}, ["sum.tracks must be a list"]),
    ],
)
def test_make_track_refusals(cfg, fragments):
    with pytest.raises(TrackError) as info:
        make_track(cfg)
    for f in fragments:
        assert f in str(info.value), (f, str(info.value))


def test_the_documented_kinds_are_registered():
    kinds = set(track_kinds())
    documented = {"random", "erri-low", "erri-high", "measured", "curve", "kink", "sum"}
    documented |= {f"fra-{i}" for i in range(1, 7)}
    assert documented <= kinds
    # a generated track is a function of its config: the same config, the same track
    first = make_track({"kind": "random", "seed": 1})
    assert isinstance(first, Track) and make_track({"kind": "random", "seed": 1}) is first
