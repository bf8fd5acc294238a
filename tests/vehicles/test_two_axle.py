"""Tier C: the two-axle vehicle against the independent analytic model.

tests/reference/two_axle.py was written from shared/reference alone (it shares no code
with railmj); it solves the same linear 6-DOF equations in the frequency domain and
statically.
"""

import numpy as np
import pytest

from railmj.run.simulate import simulate
from railmj.track import make_track
from tests.reference import two_axle as ref

V = 31.0
LAYOUTS = {
    "Ly1": {"Ky": 2.555e5, "c": 1.51e4},
    "Ly4": {"Ky": 2.555e5, "k": 6.0e5, "c": 2.0e4, "bp": 400.0},
    "Ly6": {"Ky": 2.555e5, "k": 5.0e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0},
}
SETTLE = 40.0
DURATION = 70.0


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_ride_rms_matches_frequency_domain_solution(name):
    params = LAYOUTS[name]
    track_cfg = {"kind": "random", "seed": 3, "length": 2600.0}
    cfg = {
        "track": track_cfg,
        "simulation": {"speed": V, "duration": DURATION, "settle": SETTLE},
        "vehicle": {"suspension": {"lateral": {"layout": name, **params}}},
    }
    r = simulate(cfg)
    h = make_track(track_cfg).harmonics["lateral"]
    mask = r.time >= SETTLE
    s0 = 4.5  # the carbody starts at s = lwx (rear wheelset at s = 0)
    a = ref.steady_state_accel(
        r.time[mask],
        V,
        h.amplitude,
        h.omega,
        h.phase + h.omega * s0,
        lateral_layout=name,
        lateral_params=params,
    )
    rms_sim = np.sqrt(np.mean(r.signal("a_y@cog")[mask] ** 2))
    rms_ref = np.sqrt(np.mean(a**2))
    # The run starts from rest; the reference is the steady state. What is left of the
    # start-up transient after SETTLE is bounded by exp(-sigma_min SETTLE) with sigma_min
    # the least decay rate of the analytic model: require that bound < 0.5 % so the 2 %
    # tolerance (the issue's) is not used up by it. RK4 at 1.7 ms and the flywheel
    # coupling (1e-4-relative) contribute < 0.1 %.
    sigma_min = -np.max(ref.eigenvalues(V, lateral_layout=name, lateral_params=params).real)
    assert sigma_min > 0 and np.exp(-sigma_min * SETTLE) < 0.005, sigma_min
    assert rms_sim == pytest.approx(rms_ref, rel=0.02), f"{name}: RMS lateral acceleration"
    # issue 4: the linearised model in the frequency domain, on the same realisation and
    # window, equals the time-domain run within 2 % (measured < 1e-4)
    from railmj.analysis.frequency import frequency_run

    freq = frequency_run(cfg)
    assert freq["rms_lateral_accel"] == pytest.approx(rms_sim, rel=0.02)
    assert freq["tgamma_mean"] == pytest.approx(r.summary()["tgamma_mean"], rel=0.02)
    # EN 12299 Wd-weighted RMS: one definition (the window's FFT) on both sides
    assert freq["rms_lateral_accel_wd"] == pytest.approx(
        r.summary()["rms_lateral_accel_wd"], rel=0.02
    )


@pytest.mark.parametrize("Kx", [1.0e6, 2.0e6])
def test_steady_curving_matches_static_solution(Kx):
    R, cant = 1000.0, np.pi / 30
    cfg = {
        "track": {"kind": "curve", "radius": R, "cant": cant, "speed": V, "times": [2, 1, 22, 1]},
        "simulation": {"speed": V, "duration": 24.0, "settle": 1.0, "metrics_window": [22, 24]},
        "vehicle": {"suspension": {"longitudinal": {"layout": "Lx1", "Kx": Kx, "csx": 4.0e3}}},
    }
    r = simulate(cfg)
    sc = ref.steady_curving(V, R, cant, long_params={"Kx": Kx, "csx": 4.0e3})
    i = r.time.searchsorted(23.0)
    sim = {k: r.signal(k)[i] for k in ("y1", "psi1", "y2", "psi2", "yc", "psic")}
    # 20 s into the steady curve the transient has decayed by exp(-0.17*20) ~ 3e-2 of
    # a response that is itself small (the ramps are quasi-static); measured ~1e-10.
    for k, v in sim.items():
        assert v == pytest.approx(sc[k], rel=0.01), f"{k} at Kx = {Kx}"
    np.testing.assert_allclose(
        r.wheel_array("tgamma")[i],
        sc["Tgamma"],
        rtol=0.01,
        err_msg=f"T-gamma per wheel at Kx = {Kx}",
    )
    assert r.summary()["tgamma_mean"] == pytest.approx(sc["Tgamma_mean"], rel=0.01)


def test_tgamma_rises_with_kx():
    """Primary yaw stiffness makes wheelsets scrub: mean T-gamma grows with Kx."""
    out = []
    for Kx in (0.5e6, 1.0e6, 2.0e6, 4.0e6):
        sc = ref.steady_curving(V, 1000.0, np.pi / 30, long_params={"Kx": Kx, "csx": 4.0e3})
        out.append(sc["Tgamma_mean"])
    assert np.all(np.diff(out) > 0)


def test_single_wheelset_kinematic_frequency():
    """A free wheelset on linear conicity oscillates at V / Lambda (Klingel)."""
    Vs = 5.0
    cfg = {
        "track": {"kind": "straight"},
        "simulation": {
            "speed": Vs,
            "duration": 12.0,
            "settle": 0.5,
            "initial": {"y1": 0.003, "y2": 0.003},
        },
        # no suspension: the wheelsets are free
        "vehicle": {
            "suspension": {
                "lateral": {"layout": "Ly1", "Ky": 0.0, "c": 0.0},
                "longitudinal": {"layout": "Lx1", "Kx": 0.0, "csx": 0.0},
            }
        },
    }
    r = simulate(cfg)
    y = r.signal("y1")
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    t_up = r.time[up] - y[up] * (r.time[up + 1] - r.time[up]) / (y[up + 1] - y[up])
    f_sim = 1.0 / np.mean(np.diff(t_up))
    lam, r0, e = 0.2, 0.45, 0.7
    f_kin = Vs / (2 * np.pi * np.sqrt(r0 * e / lam))
    # inertia and gravitational stiffness shift the frequency from the kinematic value;
    # the shift is what the independent eigenvalue model gives for a free wheelset
    ev = ref.eigenvalues(
        Vs, lateral_params={"Ky": 0.0, "c": 0.0}, long_params={"Kx": 0.0, "csx": 0.0}
    )
    osc = ev[(ev.imag > 0.5 * 2 * np.pi * f_kin) & (ev.imag < 2 * 2 * np.pi * f_kin)]
    f_ref = osc.imag.max() / (2 * np.pi)
    assert f_sim == pytest.approx(f_ref, rel=5e-3), "free wheelset vs eigenvalue model"
    # and it is the kinematic frequency to within the (computed) inertial correction
    assert abs(f_ref / f_kin - 1) < 0.03
    assert f_sim == pytest.approx(f_kin, rel=0.03), "free wheelset vs V / Lambda"


@pytest.mark.parametrize("speed", [5.0, 35.0])
def test_stable_over_speed_range(speed):
    """The automatic time step keeps RK4 stable with margin for the model's fastest
    eigenvalue and passes its step-doubling accuracy check, at 5 and 35 m/s."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.run.simulate import STABILITY_LIMIT, TIMESTEP_TOLERANCE

    cfg = {
        "track": {"kind": "random", "seed": 2, "length": 600.0},
        "simulation": {"speed": speed, "duration": 8.0, "settle": 2.0},
    }
    r = simulate(cfg)
    assert np.all(np.isfinite(r.signal("a_y@cog")))
    lam = linearise(vehicle_at(r.config["vehicle"], speed)).eig()[0]
    assert np.max(np.abs(lam)) * r.timestep <= STABILITY_LIMIT + 1e-9
    check = r.timestep_check
    assert check["timestep"] == r.timestep
    assert check["checks"][-1]["error_estimate"] <= TIMESTEP_TOLERANCE
    assert r.rms_lateral_accel() < 1.0


@pytest.mark.parametrize("speed", [5.0, 35.0])
def test_ride_accuracy_at_the_ends_of_the_speed_range(speed):
    """dt follows the creep time constants (0.28 ms at 5 m/s): still accurate."""
    params = LAYOUTS["Ly1"]
    track_cfg = {"kind": "random", "seed": 7, "length": 70.0 * speed + 20.0}
    settle = 30.0
    cfg = {"track": track_cfg, "simulation": {"speed": speed, "duration": 60.0, "settle": settle}}
    r = simulate(cfg)
    h = make_track(track_cfg).harmonics["lateral"]
    mask = r.time >= settle
    a = ref.steady_state_accel(
        r.time[mask], speed, h.amplitude, h.omega, h.phase + h.omega * 4.5, lateral_params=params
    )
    sigma_min = -np.max(ref.eigenvalues(speed, lateral_params=params).real)
    assert np.exp(-sigma_min * settle) < 0.005
    rms = np.sqrt(np.mean(r.signal("a_y@cog")[mask] ** 2))
    assert rms == pytest.approx(np.sqrt(np.mean(a**2)), rel=0.02)


def test_callbacks_are_removed_after_runs_and_errors():
    import mujoco

    from railmj.core.errors import SimulationError

    assert mujoco.get_mjcb_control() is None
    simulate(
        {
            "track": {"kind": "random", "length": 200.0},
            "simulation": {"duration": 1.0, "settle": 0.1},
        }
    )
    assert mujoco.get_mjcb_control() is None
    with pytest.raises(SimulationError, match="diverged"):
        simulate(
            {
                "track": {"kind": "random", "length": 300.0},
                "simulation": {"duration": 3.0, "settle": 0.1, "timestep": 0.02},
            }
        )
    assert mujoco.get_mjcb_control() is None


def test_johnson_vermeulen_is_linear_at_small_creep_and_saturates():
    base = {
        "track": {"kind": "random", "seed": 1, "length": 900.0},
        "simulation": {"speed": 31.0, "duration": 20.0, "settle": 5.0},
    }
    lin = simulate(base)
    jv = simulate({**base, "vehicle": {"contact": {"law": "johnson-vermeulen", "mu": 0.6}}})
    # ride creep forces, spin included (f23 phi ~ 2 kN at y ~ 3 mm), against mu N ~ 48 kN:
    # u <~ 0.05, so JV = linear x (1 - u/3) differs by < 1.7 % in force, less in RMS
    assert jv.rms_lateral_accel() == pytest.approx(lin.rms_lateral_accel(), rel=0.01)
    assert jv.rms_lateral_accel() != lin.rms_lateral_accel()
    # a tight curve with little friction: the resultant creep force per wheel <= mu N
    mu, N = 0.15, 7.971e4
    tight = {
        "track": {
            "kind": "curve",
            "radius": 150.0,
            "cant": 0.0,
            "speed": 15.0,
            "times": [1, 1, 6, 1],
        },
        "simulation": {"speed": 15.0, "duration": 8.0, "settle": 1.0},
        "vehicle": {"contact": {"law": "johnson-vermeulen", "mu": mu}},
    }
    r = simulate(tight)
    F = np.hypot(r.wheel_array("Fx"), r.wheel_array("Fy"))
    assert F.max() <= mu * N * (1 + 1e-9)
    lin_tight = simulate({**tight, "vehicle": {}})
    assert np.hypot(lin_tight.wheel_array("Fx"), lin_tight.wheel_array("Fy")).max() > mu * N


def test_rcf_damage_in_a_tight_curve():
    """RCF damage per axle passage (wheel-rail.md, WLRM type) from the steady T-gamma."""
    cfg = {
        "track": {
            "kind": "curve",
            "radius": 300.0,
            "cant": 0.1,
            "speed": 20.0,
            "times": [1, 1, 12, 1],
        },
        "simulation": {"speed": 20.0, "duration": 13.0, "settle": 1.0, "metrics_window": [11, 13]},
        "vehicle": {"suspension": {"longitudinal": {"layout": "Lx1", "Kx": 2.0e6, "csx": 4.0e3}}},
    }
    s = simulate(cfg).summary()

    def wlrm(tg):  # typed from shared/reference/wheel-rail.md
        if tg < 20:
            return 0.0
        if tg <= 65:
            return 2.22e-7 * tg - 4.44e-6
        if tg <= 175:
            return max(-9.09e-8 * tg + 1.59e-5, 0.0)
        return 0.0

    front = s["tgamma_per_wheel"]["front_left"]
    assert 20 < front < 175, front  # the case is chosen to damage the rail
    # steady curve: T-gamma is constant over the window, so mean(damage) = damage(mean)
    assert s["rcf_damage_per_wheel"]["front_left"] == pytest.approx(wlrm(front), rel=1e-6)


def test_timestep_check_sees_fourth_order_convergence(monkeypatch):
    """With a tolerance no step can meet, the check halves dt four times; RK4 with the
    forces evaluated at every stage is fourth order, so each halving divides the error
    estimate by about 2^4 = 16 (asymptotically; 8-32 allowed for the pre-asymptotic
    first halving and rounding)."""
    import railmj.run.simulate as sim

    monkeypatch.setattr(sim, "TIMESTEP_TOLERANCE", 1e-15)
    cfg = {
        "track": {"kind": "random", "seed": 2, "length": 300.0},
        "simulation": {"speed": 31.0, "duration": 2.0, "settle": 0.5},
    }
    pr = sim.prepare_run(cfg)
    errs = [c["error_estimate"] for c in pr.timestep_check["checks"]]
    assert len(errs) == 5 and all(e is not None for e in errs)
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 8) & (ratios < 32)), ratios
