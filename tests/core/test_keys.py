"""The shared string keys (railmj.core.keys): each name has its own value, and what a
run writes is what the names say, so a reader importing the name finds it."""

import json

from railmj.core import keys
from tests.clihelp import railmj

_RUN = (
    "run", "--set", "simulation.duration=2.0", "--set", "simulation.settle=0.5",
    "--set", "track.length=300.0",
)  # fmt: skip


def test_every_key_name_has_its_own_value():
    names = [n for n in keys.__all__ if isinstance(getattr(keys, n), str)]
    values = [getattr(keys, n) for n in names]
    twice = {v for v in values if values.count(v) > 1}
    assert not twice, f"one value under two names: {twice}"


def test_a_run_folder_holds_the_run_files_and_the_summary_keys(tmp_path):
    out = tmp_path / "out"
    r = railmj(*_RUN, "--out", out)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == sorted(
        keys.RUN_FILES
    )
    s = json.loads((out / keys.SUMMARY).read_text())
    for name in (keys.RMS_LATERAL_ACCEL, keys.RMS_LATERAL_ACCEL_WD, keys.PEAK_LATERAL_ACCEL,
                 keys.TGAMMA_MEAN, keys.TGAMMA_PER_WHEEL):  # fmt: skip
        assert name in s, name
    for point in s["points"].values():
        for name in (keys.POINT_RMS_A_Y, keys.POINT_RMS_A_Y_WD, keys.POINT_PEAK_A_Y):
            assert name in point, name
    # the summary's mean over the ride points is the mean of the points' own values
    ride = [s["points"][p][keys.POINT_RMS_A_Y] for p in s["points"]]
    assert abs(s[keys.RMS_LATERAL_ACCEL] - sum(ride) / len(ride)) <= 1e-15 * max(ride)


def test_a_frequency_run_reports_its_psd_keys():
    r = railmj(*_RUN, "--method", "frequency", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    for name in (keys.RMS_LATERAL_ACCEL, keys.RMS_LATERAL_ACCEL_PSD, keys.LEAST_DAMPING_RATIO):
        assert name in s, name
