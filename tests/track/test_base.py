"""railmj.track.base: the track interface (its docstrings and docs/tracks.md): a sum of
tracks samples channel-wise and its PSD is the sum of the PSDs; a grid track returns its
own samples at the nodes and refuses positions outside its range; make_track refuses
configs naming what is wrong; a file-reading kind is not served from the cache; every
kind's describe() rebuilds the same track; the registry, with kinds from entry points."""

from __future__ import annotations

import importlib.metadata
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import railmj.track.base as track_base
from railmj.core.errors import ParameterError, TrackError
from railmj.track import Curve, Kink, Track, make_track, write_measured_csv
from railmj.track.base import SumTrack, TrackSample, register_track_kind, track_kinds
from tests.track.published import SPECTRAL_KINDS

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


def test_describe_rebuilds_identical_tracks(tmp_path):
    path = tmp_path / "m.csv"
    s = np.linspace(0.0, 50.0, 201)
    write_measured_csv(path, s, make_track({"kind": "erri-low", "length": 200.0}).sample(s))
    configs = [
        {"kind": "random", "length": 500.0, "seed": 3, "h1": True, "speed": 20.0},
        {"kind": "fra-3", "length": 500.0, "seed": 1, "n_harmonics": 100},
        {"kind": "measured", "path": str(path)},
        {"kind": "curve", "radius": -300.0, "cant": 0.05, "transition_in": 30.0,
         "steady": 60.0, "transition_out": 30.0},
        {"kind": "kink", "amplitude": 0.0117, "start": 10.0, "length": 6.0},
        {"kind": "sum", "tracks": [{"kind": "kink", "amplitude": 0.01, "start": 1.0,
                                    "length": 2.0}, {"kind": "erri-high", "length": 300.0}]},
    ]  # fmt: skip
    x = np.linspace(0.0, 50.0, 333)
    for config in configs:
        track = make_track(config)
        described = track.describe()
        rebuilt = make_track(json.loads(json.dumps(described)))
        assert rebuilt.describe() == described
        for name in TrackSample.__dataclass_fields__:
            assert_array_equal(getattr(track.sample(x), name), getattr(rebuilt.sample(x), name))


@pytest.mark.parametrize(
    ("config", "error", "pattern"),
    [
        ({"kind": "erri-high", "length": -5.0}, ParameterError, r"erri-high.length.*\[m\].*-5"),
        ({"kind": "erri-high", "length": "6000"}, ParameterError, "erri-high.length"),
        ({"kind": "erri-high", "length": 100.0}, ParameterError, "wavelength_max = 150"),
        ({"kind": "fra-2", "wavelength_min": 30.0, "wavelength_max": 20.0}, ParameterError,
         "wavelength_min must be <"),
        ({"kind": "fra-2", "grid_step": 1.0}, ParameterError, r"grid_step must be <= .*0.375"),
        ({"kind": "fra-2", "seed": -1}, ParameterError, "fra-2.seed"),
        ({"kind": "fra-2", "seed": 1.5}, ParameterError, "fra-2.seed"),
        ({"kind": "fra-2", "n_harmonics": 10**6}, ParameterError, "n_harmonics must be between"),
        ({"kind": "fra-2", "channels": ["lateral", "roll"]}, TrackError, "roll"),
        ({"kind": "fra-2", "evaluation": "fast"}, TrackError, "evaluation"),
        ({"kind": "random", "h1": True}, TrackError, "speed"),
        ({"kind": "random", "speed": 30.0}, TrackError, "h1 = true"),
        ({"kind": "random", "al": 0.0}, ParameterError, r"random.al must be > 0 \[m\]"),
        ({"kind": "random", "wavelength": 3.0}, TrackError, "unknown key 'wavelength'.*'random'"),
        ({"kind": "kink", "amplitude": 11.7, "start": 0.0, "length": 6.0}, ParameterError,
         r"kink.amplitude.*\[m\]"),
        ({"kind": "kink", "amplitude": 0.01, "start": 0.0}, TrackError,
         "kind 'kink' requires key 'length'"),
        ({"kind": "curve", "radius": 0.0, "transition_in": 1.0, "steady": 1.0,
          "transition_out": 1.0}, ParameterError, "curve.radius"),
        ({"kind": "curve", "radius": 100.0, "cant": 100.0, "transition_in": 1.0,
          "steady": 1.0, "transition_out": 1.0}, ParameterError, r"curve.cant.*rad"),
        ({"kind": "curve", "radius": 100.0, "transition_in": 0.0, "steady": 1.0,
          "transition_out": 1.0}, ParameterError, "curve.transition_in must be > 0"),
        ({"kind": "curve", "radius": 100.0, "speed": 10.0, "times": [1, 2, 3]}, TrackError,
         "got 3 values"),
        ({"kind": "curve", "radius": 100.0, "speed": 10.0, "times": [1, 1, 1, 1],
          "steady": 3.0}, TrackError, "unknown key 'steady'"),
        ({"kind": "sum", "tracks": []}, TrackError, "at least one"),
    ],
)  # fmt: skip
def test_bad_configs(config, error, pattern):
    with pytest.raises(error, match=pattern):
        make_track(config)


def test_no_psd_for_deterministic_kinds():
    kink = Kink(amplitude=0.01, start=0.0, length=2.0)
    assert not kink.has_psd
    with pytest.raises(TrackError, match="no PSD"):
        kink.lateral_psd(np.array([1.0]))


def test_sum_adds_channels():
    curve = Curve(radius=600.0, cant=0.085, transition_in=50.0, steady=500.0, transition_out=50.0)
    kink = Kink(amplitude=0.0117, start=200.0, length=6.0)
    rand = make_track({"kind": "erri-low", "length": 1000.0, "seed": 2})
    total = make_track({"kind": "sum", "tracks": [curve.describe(), kink.describe(),
                                                   rand.describe()]})  # fmt: skip
    s = np.linspace(0.0, 1000.0, 501)
    parts = [t.sample(s) for t in (curve, kink, rand)]
    for name in TrackSample.__dataclass_fields__:
        assert_array_equal(getattr(total.sample(s), name), sum(getattr(p, name) for p in parts))
    assert total.s_range == (0.0, 1000.0)
    assert not total.has_psd
    both = rand + make_track({"kind": "erri-low", "length": 2000.0, "seed": 3})
    assert isinstance(both, SumTrack) and both.has_psd and both.s_range == (0.0, 1000.0)
    w = np.array([0.5])
    assert_allclose(both.lateral_psd(w), 2 * rand.lateral_psd(w), rtol=1e-15)


def test_unknown_kind_lists_known_kinds():
    with pytest.raises(TrackError, match="unknown track kind 'erri-medium'.*erri-high.*kink"):
        make_track({"kind": "erri-medium"})
    with pytest.raises(TrackError, match="'kind' key"):
        make_track({"length": 3.0})
    kinds = track_kinds()
    for kind in ["random", "measured", "curve", "kink", "sum", *SPECTRAL_KINDS]:
        assert kind in kinds


class _Flat(Track):
    kind = "flat"

    def __init__(self, offset: float) -> None:
        self.offset = offset

    def sample(self, s):
        z = np.zeros(np.shape(s))
        return TrackSample(z + self.offset, z, z, z, z, z, z, z)

    def describe(self):
        return {"kind": "flat", "offset": self.offset}


class _FakeEntryPoint:
    name = "flat"
    value = "fake_plugin:make_flat"

    def load(self):
        return lambda config: _Flat(**config)


def test_entry_point_discovery(monkeypatch):
    monkeypatch.setattr(track_base, "_REGISTRY", dict(track_base._REGISTRY))
    calls = []

    def fake_entry_points(*, group):
        calls.append(group)
        return [_FakeEntryPoint()]

    monkeypatch.setattr(importlib.metadata, "entry_points", fake_entry_points)
    track = make_track({"kind": "flat", "offset": 0.002})
    assert calls == ["railmj.tracks"]
    assert track.sample([1.0, 2.0]).lateral.tolist() == [0.002, 0.002]
    assert "flat" in track_kinds()
    with pytest.raises(TrackError, match="already registered"):
        register_track_kind("flat", lambda config: _Flat(0.0))


def test_broken_entry_point_warns_and_keeps_builtins(monkeypatch):
    monkeypatch.setattr(track_base, "_REGISTRY", dict(track_base._REGISTRY))

    class Broken:
        name, value = "broken", "nowhere:thing"

        def load(self):
            raise ImportError("no module named nowhere")

    monkeypatch.setattr(importlib.metadata, "entry_points", lambda *, group: [Broken()])
    with pytest.warns(RuntimeWarning, match="broken"):
        kinds = track_kinds()
    assert "kink" in kinds and "broken" not in kinds


def test_a_mistyped_track_kind_or_key_gets_a_did_you_mean():
    from railmj.core.errors import TrackError
    from railmj.track import make_track

    with pytest.raises(
        TrackError, match=r"unknown track kind 'ranodm' \(did you mean 'random'\?\)"
    ):
        make_track({"kind": "ranodm"})
    with pytest.raises(TrackError, match=r"\(did you mean 'length'\?\)"):
        make_track({"kind": "random", "lenght": 100.0})
