"""Linear analysis: eigenvalues, critical speed, frequency-domain ride (issue 4).

The expected values come from the independent analytic 6-DOF model in tests/reference.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from railmj.analysis.frequency import frequency_run
from railmj.analysis.linear import critical_speed, least_damped, linearise, vehicle_at
from railmj.core.errors import SimulationError
from railmj.sim.metrics import en12299
from railmj.vehicles import load_vehicle_params
from tests.clihelp import REQUIRED_JSON_KEYS, railmj
from tests.reference import two_axle as ref

ROOT = Path(__file__).resolve().parents[2]
LY6 = {"Ky": 2.555e5, "k": 5.0e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0}
LY1 = {"Ky": 2.555e5, "c": 1.51e4}


def params(layout="Ly1", lat=LY1, **contact):
    over = {"suspension": {"lateral": {"layout": layout, **lat}}}
    if contact:
        over["contact"] = contact
    return load_vehicle_params(None, over)


def match(ref_ev, sim_ev):
    """Relative distance of each analytic eigenvalue to its assigned MuJoCo eigenvalue.

    The realised model has more states than the analytic one (left and right axle-box
    networks separately, flywheel couplings, network drift), so each analytic
    eigenvalue is paired one-to-one with the closest MuJoCo eigenvalues (Hungarian)."""
    ref_ev = ref_ev[np.abs(ref_ev) > 1e-6]
    cost = np.abs(ref_ev[:, None] - sim_ev[None, :]) / np.abs(ref_ev)[:, None]
    r, c = linear_sum_assignment(cost)
    return cost[r, c]


@pytest.mark.python_path
@pytest.mark.parametrize("layout,lat", [("Ly1", LY1), ("Ly6", LY6)])
@pytest.mark.parametrize("V", [10.0, 20.0, 31.0])
def test_eigenvalues_match_analytic_model(layout, lat, V):
    lin = linearise(vehicle_at(params(layout, lat), V))
    sim = np.array([m.eigenvalue for m in lin.modes()])
    err = match(ref.eigenvalues(V, lateral_layout=layout, lateral_params=lat), sim)
    # 1 % (the issue's tolerance); measured <= 5e-4: the flywheel couplings' 1e-4
    # compliance and rounding of the central differences (exact for a linear model)
    assert err.max() < 0.01, f"{layout} at {V} m/s: worst eigenvalue error {err.max():.2e}"


def _ref_critical_speed(Kx=1.0e6, lam=0.2, lo=20.0, hi=80.0, tol=0.01):
    def z(V):
        ev = ref.eigenvalues(V, long_params={"Kx": Kx, "csx": 4.0e3}, lam=lam)
        ev = ev[np.abs(ev) > 1e-6]
        return np.min(-ev.real / np.abs(ev))

    assert z(lo) > 0 > z(hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if z(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.python_path
def test_critical_speed_against_analytic_model():
    cs = critical_speed(params(), v_min=20.0, v_max=80.0, step=5.0, tol=0.01)
    assert cs.speed is not None and cs.mode.label.startswith("wheelset")
    assert cs.speed == pytest.approx(_ref_critical_speed(), rel=0.01)


def test_critical_speed_trends():
    """Stiffer primary yaw (Kx) raises the critical speed; higher conicity lowers it."""

    def vc(**over):
        p = load_vehicle_params(None, over)
        return critical_speed(p, v_min=5.0, v_max=150.0, step=5.0, tol=0.05).speed

    by_kx = [
        vc(suspension={"longitudinal": {"layout": "Lx1", "Kx": kx, "csx": 4.0e3}})
        for kx in (0.5e6, 1.0e6, 2.0e6)
    ]
    by_lam = [vc(contact={"conicity": lam}) for lam in (0.1, 0.2, 0.3)]
    assert all(v is not None for v in by_kx + by_lam)
    assert by_kx[0] < by_kx[1] < by_kx[2], by_kx
    assert by_lam[0] > by_lam[1] > by_lam[2], by_lam


def test_unstable_vehicle_is_reported_not_evaluated():
    cfg = {
        "track": {"kind": "random", "seed": 1, "length": 3000.0},
        "simulation": {"speed": 70.0, "duration": 20.0, "settle": 5.0},
    }
    with pytest.raises(SimulationError, match=r"unstable at 70.0 m/s: least damping ratio -"):
        frequency_run(cfg)
    lin = linearise(vehicle_at(params(), 70.0))
    weak = least_damped(lin.modes())
    assert weak.damping_ratio < 0 and "wheelset" in weak.label


def test_psd_and_realisation_agree():
    """RMS from the PSD and from a long realisation of the same spectrum agree (the
    realisation's mean square over its whole period is the band integral exactly)."""
    cfg = {
        "track": {"kind": "random", "seed": 5, "length": 5000.0},
        "simulation": {"speed": 31.0, "duration": 155.0, "settle": 0.1},
    }
    out = frequency_run(cfg)
    # the window covers 96 % of the track period: a few % of statistical scatter
    assert out["rms_lateral_accel"] == pytest.approx(out["rms_lateral_accel_psd"], rel=0.05)


def test_wd_weighting_shape():
    # lateral Wd: ~flat (gain 1) between 0.5 and 2 Hz, falling ~1/f above 2 Hz
    assert en12299(1.0, "Wd") == pytest.approx(1.0, abs=0.05)
    assert en12299(16.0, "Wd") == pytest.approx(2.0 / 16.0, rel=0.15)
    assert en12299(0.05, "Wd") < 0.05


def test_cli_modes_and_frequency_run():
    r = railmj("modes", "examples/ride.toml", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["stable"] and {m["label"] for m in out["modes"]} >= {
        "carbody lateral",
        "carbody yaw",
    }
    r = railmj(
        "run",
        "examples/ride.toml",
        "--method",
        "frequency",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in REQUIRED_JSON_KEYS:
        assert key in out, key
    r = railmj(
        "run",
        "examples/ride.toml",
        "--method",
        "frequency",
        "--set",
        "simulation.speed=70",
    )
    assert r.returncode == 1 and "unstable" in r.stderr


def test_measured_track_goes_through_its_fft(tmp_path):
    """A realisation written to CSV and read back as `measured` (grid FFT path) gives the
    same frequency-domain ride as the generated track (harmonics path)."""
    from railmj.track import make_track, write_measured_csv

    gen_cfg = {"kind": "random", "seed": 9, "length": 2000.0, "grid_step": 0.05}
    track = make_track(gen_cfg)
    s = np.arange(0.0, 2000.0, 0.05)
    path = tmp_path / "track.csv"
    write_measured_csv(path, s, track.sample(s))
    sim = {"speed": 31.0, "duration": 50.0, "settle": 10.0}
    a = frequency_run({"track": gen_cfg, "simulation": sim}, psd=False)
    b = frequency_run({"track": {"kind": "measured", "path": str(path)}, "simulation": sim})
    # the CSV is the realisation sampled every 5 cm (cubic-spline read back): the spectra
    # agree far inside the band, so the RMS agrees to well under 1 %
    assert b["rms_lateral_accel"] == pytest.approx(a["rms_lateral_accel"], rel=0.01)
