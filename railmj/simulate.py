"""Time-domain runs of a vehicle over a track: ``simulate(config) -> RunResult``.

A run config (TOML or dict)::

    [vehicle]                 # the vehicle: a data file plus overrides of any of its keys
    file = "mjcf/two_axle/vehicle.toml"     # optional, default the shipped vehicle
    [vehicle.suspension.lateral]
    layout = "Ly4"
    k = 4.0e5
    ...
    [track]                   # any track kind (railmj.track): random, erri-low, curve, ...
    kind = "random"
    seed = 1
    [simulation]
    speed = 31.0              # m/s
    duration = 60.0           # s
    settle = 5.0              # s, left out of the metrics (initial transient)
    start = "auto"            # m, carbody position on the track at t = 0 (auto: rear
                              # wheelset at s = 0)
    integrator = "auto"       # auto | rk4 | implicitfast | euler
    timestep = "auto"         # s, or auto (from the creep time constants)
    metrics_window = []       # [t0, t1] s: RMS over this window instead of [settle, end]
    divergence_limit = 0.5    # m: a lateral displacement beyond this stops the run
    [simulation.initial]      # initial displacements, m or rad (own track frame)
    y1 = 0.002

Forces are computed in an ``mjcb_control`` callback from the state and ``data.time`` at
every integrator stage, with the track sampled at each wheelset's own position (so the
rear wheelset's delay comes from geometry). The track channels are precomputed on the
half-step grid of RK4's stage times.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from railmj.callbacks import NetworkControls, control_callback
from railmj.config import ANY, check_keys, deep_merge
from railmj.errors import (
    ConfigError,
    ParameterError,
    SimulationError,
    check_finite,
    check_positive,
)
from railmj.track import Track, make_track
from railmj.vehicle.two_axle import (
    GRAVITY,
    WHEEL_NAMES,
    TwoAxleVehicle,
    allowed_vehicle_keys,
    choose_timestep,
    load_vehicle_params,
)

__all__ = ["DEFAULT_SIMULATION", "RunResult", "TrackTable", "prepare_run", "simulate"]

DEFAULT_SIMULATION = {
    "speed": 31.0,
    "duration": 30.0,
    "settle": 5.0,
    "start": "auto",
    "integrator": "auto",
    "timestep": "auto",
    "metrics_window": [],
    "divergence_limit": 0.5,
    "initial": {},
}
_UNITS = {"speed": "m/s", "duration": "s", "settle": "s", "divergence_limit": "m"}

#: units of the run summary's keys (time- and frequency-domain runs alike)
SUMMARY_UNITS = {
    "rms_lateral_accel_cog": "m/s^2",
    "rms_lateral_accel_cog_wd": "m/s^2 (EN 12299 Wd-weighted)",
    "peak_lateral_accel_cog": "m/s^2",
    "tgamma": "N",
    "rcf_damage": "- (per axle passage)",
    "speed": "m/s",
    "duration": "s",
    "wall_time": "s",
    "timestep": "s",
}

RUN_KEYS = {
    "vehicle": {**allowed_vehicle_keys(), "file": None},
    "track": ANY,
    "simulation": {
        **{k: None for k in DEFAULT_SIMULATION},
        "initial": {k: None for k in ("y1", "psi1", "y2", "psi2", "yc", "psic")},
        "timestep_used": None,
        "integrator_used": None,
    },
    "output": {"rerun": None, "exaggeration": None, "decimate": None},
    "method": None,
}


def _sim_params(cfg: Mapping) -> dict:
    sim = {**DEFAULT_SIMULATION, **cfg.get("simulation", {})}
    for k, unit in _UNITS.items():
        check_positive(f"simulation.{k}", sim[k], unit, allow_zero=(k == "settle"))
    if sim["settle"] >= sim["duration"]:
        raise ParameterError(
            f"simulation.settle ({sim['settle']} s) must be shorter than simulation.duration "
            f"({sim['duration']} s)"
        )
    if sim["integrator"] not in ("auto", "rk4", "implicitfast", "implicit", "euler"):
        raise ConfigError(
            "simulation.integrator must be auto, rk4, implicitfast, implicit or euler, "
            f"got {sim['integrator']!r}"
        )
    if sim["timestep"] != "auto":
        check_positive("simulation.timestep", sim["timestep"], "s")
    if sim["start"] != "auto":
        check_finite("simulation.start", sim["start"], "m")
    win = sim["metrics_window"]
    if win:
        if not (isinstance(win, list | tuple) and len(win) == 2) or not win[0] < win[1]:
            raise ParameterError(
                f"simulation.metrics_window must be [t0, t1] with t0 < t1 [s], got {win!r}"
            )
    for k, v in dict(sim.get("initial", {})).items():
        check_finite(f"simulation.initial.{k}", v, "rad" if k.startswith("psi") else "m")
    return sim


@dataclass
class TrackTable:
    """Track channels precomputed at the stage times ``k dt/2`` for each wheelset.

    Arrays have shape ``(nhalf, nws)`` (or ``(nhalf,)`` for the carbody): irregularity
    ``yt`` [m], curvature [1/m], signed cant [rad], and the frame offsets of the
    wheelset track frames from the carbody-centre frame: heading ``h`` [rad] with its
    rates, versine ``v`` [m] with its rates.
    """

    yt: np.ndarray
    curv: np.ndarray
    cant: np.ndarray
    h: np.ndarray
    hd: np.ndarray
    hdd: np.ndarray
    v: np.ndarray
    vd: np.ndarray
    vdd: np.ndarray
    curv_c: np.ndarray
    cant_c: np.ndarray
    s_c: np.ndarray

    @classmethod
    def build(
        cls, track: Track, speed: float, stations: np.ndarray, s0: float, dt: float, nsteps: int
    ) -> TrackTable:
        V = speed
        tk = np.arange(2 * nsteps + 3) * (0.5 * dt)
        s_c = s0 + V * tk
        s_w = s_c[:, None] + stations[None, :]
        smin, smax = float(s_w.min()), float(s_w.max())
        lo, hi = getattr(track, "s_range", None) or (-np.inf, np.inf)
        if smin < lo - 1e-9 or smax > hi + 1e-9:
            raise ParameterError(
                f"the run needs the track from s = {smin:.1f} m to {smax:.1f} m, but the track "
                f"covers {lo:.1f} .. {hi:.1f} m: shorten simulation.duration "
                f"or lengthen track.length"
            )
        samp_w = track.sample(s_w)
        samp_c = track.sample(s_c)
        # heading Theta(s) = int kappa and Phi(s) = int Theta on a fine grid
        step = 0.05
        grid = np.arange(smin, smax + step, step)
        grid = np.clip(grid, max(smin, lo), min(smax, hi))
        kap = track.sample(grid).curvature
        theta = np.concatenate([[0.0], np.cumsum(0.5 * (kap[1:] + kap[:-1]) * step)])
        phi = np.concatenate([[0.0], np.cumsum(0.5 * (theta[1:] + theta[:-1]) * step)])
        th_w, th_c = np.interp(s_w, grid, theta), np.interp(s_c, grid, theta)
        ph_w, ph_c = np.interp(s_w, grid, phi), np.interp(s_c, grid, phi)
        L = stations[None, :]
        h = th_w - th_c[:, None]
        v = ph_w - ph_c[:, None] - L * th_c[:, None]
        kc = samp_c.curvature[:, None]
        kcd = samp_c.curvature_ds[:, None]
        hd = V * (samp_w.curvature - kc)
        hdd = V**2 * (samp_w.curvature_ds - kcd)
        vd = V * h - L * V * kc
        vdd = V**2 * (samp_w.curvature - kc) - L * V**2 * kcd
        return cls(
            yt=samp_w.lateral,
            curv=samp_w.curvature,
            cant=samp_w.cant * np.sign(samp_w.curvature),
            h=h,
            hd=hd,
            hdd=hdd,
            v=v,
            vd=vd,
            vdd=vdd,
            curv_c=samp_c.curvature,
            cant_c=samp_c.cant * np.sign(samp_c.curvature),
            s_c=s_c,
        )


@dataclass
class RunResult:
    """Time series and metrics of a run. Arrays are sampled at ``time`` (n,)."""

    config: dict
    time: np.ndarray
    y: np.ndarray  # (n, 2) wheelset lateral, own track frame [m]
    psi: np.ndarray  # (n, 2) wheelset yaw, own track frame [rad]
    yc: np.ndarray  # (n,) carbody lateral [m]
    psic: np.ndarray  # (n,) carbody yaw [rad]
    accel: np.ndarray  # (n,) carbody lateral acceleration at the CoG [m/s^2]
    creepage_x: np.ndarray  # (n, 4) per wheel [-]
    creepage_y: np.ndarray  # (n, 4) per wheel [-]
    creep_fx: np.ndarray  # (n, 4) per wheel [N]
    creep_fy: np.ndarray  # (n, 4) per wheel [N]
    tgamma: np.ndarray  # (n, 4) per wheel [N]
    track_s: np.ndarray  # (n,) carbody position on the track [m]
    flywheels: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (n,) angle [rad]
    timestep: float = 0.0
    integrator: str = ""
    steps: int = 0
    wall_time: float = 0.0
    window: tuple[float, float] = (0.0, 0.0)

    @property
    def speed(self) -> float:
        return float(self.config["simulation"]["speed"])

    def _mask(self) -> np.ndarray:
        t0, t1 = self.window
        return (self.time >= t0 - 1e-12) & (self.time <= t1 + 1e-12)

    def rms_lateral_accel(self, window: tuple[float, float] | None = None) -> float:
        """RMS carbody lateral acceleration at the CoG [m/s²] over the metrics window."""
        if window is None:
            mask = self._mask()
        else:
            mask = (self.time >= window[0]) & (self.time <= window[1])
        return float(np.sqrt(np.mean(self.accel[mask] ** 2)))

    def rms_lateral_accel_wd(self) -> float:
        """EN 12299 Wd-weighted RMS lateral carbody acceleration [m/s²] over the window.

        The weighting is applied in the frequency domain (|Wd| on the FFT of the window,
        zero phase); RMS of a weighted signal does not depend on the filter's phase.
        """
        from railmj.linear import en12299_wd

        a = self.accel[self._mask()]
        dt = float(self.time[1] - self.time[0])
        A = np.fft.rfft(a - a.mean())
        f = np.fft.rfftfreq(a.size, dt)
        aw = np.fft.irfft(A * en12299_wd(f), a.size)
        return float(np.sqrt(np.mean(aw**2)))

    def tgamma_per_wheel(self) -> np.ndarray:
        """Mean Tγ of each wheel over the metrics window [N], (4,)."""
        return self.tgamma[self._mask()].mean(axis=0)

    def summary(self) -> dict[str, Any]:
        """The run's key numbers (what ``railmj run --json`` prints)."""
        tg = self.tgamma_per_wheel()
        sim = self.config["simulation"]
        lat = self.config["vehicle"]["suspension"]["lateral"]
        lon = self.config["vehicle"]["suspension"]["longitudinal"]
        return {
            "rms_lateral_accel_cog": self.rms_lateral_accel(),
            "rms_lateral_accel_cog_wd": self.rms_lateral_accel_wd(),
            "tgamma_mean": float(tg.mean()),
            "tgamma_per_wheel": {n: float(v) for n, v in zip(WHEEL_NAMES, tg, strict=True)},
            "rcf_damage_per_wheel": rcf_per_wheel(self.tgamma[self._mask()]),
            "peak_lateral_accel_cog": float(np.max(np.abs(self.accel[self._mask()]))),
            "speed": float(sim["speed"]),
            "duration": float(self.time[-1]),
            "metrics_window": list(self.window),
            "steps": int(self.steps),
            "timestep": float(self.timestep),
            "integrator": self.integrator,
            "wall_time": float(self.wall_time),
            "real_time_factor": float(self.time[-1] / self.wall_time) if self.wall_time else None,
            "lateral_layout": lat["layout"],
            "longitudinal_layout": lon["layout"],
            "track": self.config["track"].get("kind"),
            "units": SUMMARY_UNITS,
        }


def rcf_per_wheel(tgamma: np.ndarray) -> dict[str, float]:
    """Mean RCF damage per axle passage of each wheel (WLRM-type function of Tγ,
    railmj.contact.rcf_damage) over samples ``tgamma`` (n, 4) [N]."""
    from railmj.contact import rcf_damage

    d = np.asarray(rcf_damage(tgamma)).mean(axis=0)
    return {n: float(v) for n, v in zip(WHEEL_NAMES, d, strict=True)}


def resolve_config(config: Mapping) -> dict:
    """Check keys and fill defaults: the config a run actually used."""
    check_keys(config, RUN_KEYS)
    cfg = deep_merge({"simulation": DEFAULT_SIMULATION, "track": {"kind": "random"}}, config)
    veh = dict(cfg.get("vehicle", {}))
    file = veh.pop("file", None)
    params = load_vehicle_params(file, veh)
    cfg["vehicle"] = {k: v for k, v in params.items() if k != "_dir"}
    cfg["_vehicle_dir"] = params["_dir"]
    if file is not None:
        cfg["vehicle"]["file"] = str(file)
    cfg["simulation"] = _sim_params(cfg)
    if not isinstance(cfg.get("track"), Mapping) or "kind" not in cfg["track"]:
        raise ConfigError("track must be a table with a 'kind' (e.g. kind = \"random\")")
    return cfg


@dataclass
class PreparedRun:
    cfg: dict
    vehicle: TwoAxleVehicle
    track: Track
    table: TrackTable
    nsteps: int
    s0: float


def prepare_run(config: Mapping) -> PreparedRun:
    """Build the vehicle and the track table for a run (no stepping)."""
    cfg = resolve_config(config)
    sim = cfg["simulation"]
    V = float(sim["speed"])
    params = {**cfg["vehicle"], "_dir": cfg["_vehicle_dir"]}
    dt, integ = choose_timestep(V, params)
    if sim["timestep"] != "auto":
        dt = check_positive("simulation.timestep", sim["timestep"], "s")
    if sim["integrator"] != "auto":
        integ = str(sim["integrator"])
    vehicle = TwoAxleVehicle(params, V, dt, integ)
    track_cfg = dict(cfg["track"])
    track = make_track(track_cfg)
    nsteps = int(math.ceil(float(sim["duration"]) / dt - 1e-9))
    s0 = vehicle.lwx if sim["start"] == "auto" else float(sim["start"])
    table = TrackTable.build(track, V, vehicle.station, s0, dt, nsteps)
    cfg["simulation"] = {**sim, "timestep_used": dt, "integrator_used": integ}
    return PreparedRun(cfg, vehicle, track, table, nsteps, s0)


def _make_callback(veh: TwoAxleVehicle, tab: TrackTable, dt: float, fast: bool = True):
    """The per-stage force callback (wheel–rail, curving loads, network controls).

    For the linear creep law the callback works on plain Python floats (RK4 calls it
    four times a step, and NumPy's per-call overhead on length-2 arrays dominated the
    step cost); it performs the same floating-point operations in the same order as
    :meth:`WheelRailModel.wheelset_forces`, so both paths give identical results
    (``tests/test_fast_paths.py``). ``fast=False`` forces the NumPy path.
    """
    controls = NetworkControls(veh.networks)
    wr = veh.wheelrail
    V, mw, Iw, mv = veh.speed, veh.mw, veh.Iw, veh.mv
    yq, pq, yd, pd = veh.y_q, veh.psi_q, veh.y_dof, veh.psi_dof
    ycd = veh.vadr["yc"]
    inv_half = 2.0 / dt
    nmax = tab.yt.shape[0] - 1
    V2 = V * V
    curv_load_w = -mw * (V2 * tab.curv - GRAVITY * tab.cant) + mw * tab.vdd
    curv_moment_w = Iw * tab.hdd
    curv_load_c = -mv * (V2 * tab.curv_c - GRAVITY * tab.cant_c)
    yt, curv, h, hd, v, vd = tab.yt, tab.curv, tab.h, tab.hd, tab.v, tab.vd
    has_controls = bool(controls)

    if not (fast and wr.law == "linear"):

        def callback(m, d):
            if has_controls:
                controls(m, d)
            k = int(d.time * inv_half + 0.5)
            if k > nmax:
                k = nmax
            qpos, qvel = d.qpos, d.qvel
            y = qpos[yq] - v[k]
            ydot = qvel[yd] - vd[k]
            psi = qpos[pq] - h[k]
            psidot = qvel[pd] - hd[k]
            lat, yaw = wr.wheelset_forces(y, psi, ydot, psidot, yt[k], curv[k])
            f = d.qfrc_applied
            f[yd] = lat + curv_load_w[k]
            f[pd] = yaw + curv_moment_w[k]
            f[ycd] = curv_load_c[k]

        return callback

    # rows of plain floats per stage time: (v, vd, h, hd, yt, curv, load, moment) x 2
    cols = [v, vd, h, hd, yt, curv, curv_load_w, curv_moment_w]
    rows = np.column_stack([c[:, i] for i in range(2) for c in cols] + [curv_load_c]).tolist()
    e, r0, lam = wr.half_gauge, wr.rolling_radius, wr.conicity
    f11, f22, f23, eps = wr.f11, wr.f22, wr.f23, wr.epsilon
    kg = wr.grav_stiffness
    re = r0 * e
    iy1, iy2, ip1, ip2 = (int(x) for x in (yq[0], yq[1], pq[0], pq[1]))
    dy1, dy2, dp1, dp2 = (int(x) for x in (yd[0], yd[1], pd[0], pd[1]))
    ycd = int(ycd)

    def wheelset(y, ydot, psi, psidot, row, o):
        y = y - row[o]
        ydot = ydot - row[o + 1]
        psi = psi - row[o + 2]
        psidot = psidot - row[o + 3]
        yr = y - row[o + 4]
        a = e * psidot / V + lam * yr / r0 + e * row[o + 5]
        xi_y = ydot / V - psi
        phi = eps * yr / re
        fy = f22 * xi_y - f23 * phi
        lateral = -(fy + fy) - kg * yr
        yaw = e * (f11 * -a - f11 * a)
        return lateral + row[o + 6], yaw + row[o + 7]

    def callback(m, d):
        if has_controls:
            controls(m, d)
        k = int(d.time * inv_half + 0.5)
        if k > nmax:
            k = nmax
        row = rows[k]
        q = d.qpos
        u = d.qvel
        lat1, yaw1 = wheelset(float(q[iy1]), float(u[dy1]), float(q[ip1]), float(u[dp1]), row, 0)
        lat2, yaw2 = wheelset(float(q[iy2]), float(u[dy2]), float(q[ip2]), float(u[dp2]), row, 8)
        f = d.qfrc_applied
        f[dy1] = lat1
        f[dy2] = lat2
        f[dp1] = yaw1
        f[dp2] = yaw2
        f[ycd] = row[16]

    return callback


def _dof_name(m: mujoco.MjModel, dof: int) -> str:
    j = int(m.dof_jntid[dof])
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"dof {dof}"


def run_prepared(pr: PreparedRun, fast: bool = True) -> RunResult:
    """Step a prepared run and post-process it (``fast=False``: NumPy force path)."""
    veh, tab, cfg = pr.vehicle, pr.table, pr.cfg
    m = veh.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0) if m.nkey else mujoco.mj_resetData(m, d)
    for name, value in cfg["simulation"].get("initial", {}).items():
        value = float(value)
        offset = {
            "y1": tab.v[0, 0],
            "y2": tab.v[0, 1],
            "psi1": tab.h[0, 0],
            "psi2": tab.h[0, 1],
        }.get(name, 0.0)
        d.qpos[veh.qadr[name]] = value + offset
    dt = m.opt.timestep
    n = pr.nsteps + 1
    qpos = np.empty((n, m.nq))
    qvel = np.empty((n, m.nv))
    acc = np.empty(n)
    sadr = m.sensor_adr[veh.acc_sensor] + 1  # world y component
    limit = float(cfg["simulation"]["divergence_limit"])
    watch_q = np.array([veh.qadr[k] for k in ("y1", "y2", "yc")])
    badqacc = int(mujoco.mjtWarning.mjWARN_BADQACC)
    callback = _make_callback(veh, tab, dt, fast=fast)
    t0 = time.perf_counter()
    with control_callback(callback):
        for i in range(n):
            qpos[i] = d.qpos
            qvel[i] = d.qvel
            mujoco.mj_step(m, d)  # the step's first forward is at the sampled state
            acc[i] = d.sensordata[sadr]
            if d.warning[badqacc].number or not math.isfinite(acc[i]):
                dof = int(d.warning[badqacc].lastinfo)
                raise SimulationError(
                    f"run diverged at t = {i * dt:.4f} s: non-finite acceleration of "
                    f"{_dof_name(m, dof)} (speed {veh.speed} m/s, dt {dt} s, "
                    f"{mujoco.mjtIntegrator(m.opt.integrator).name}); no result was written"
                )
            if i % 50 == 0:
                big = np.abs(d.qpos[watch_q]) > limit
                if big.any():
                    name = ("y1", "y2", "yc")[int(np.argmax(big))]
                    raise SimulationError(
                        f"run diverged at t = {i * dt:.4f} s: {name} = "
                        f"{d.qpos[veh.qadr[name]]:.3g} m exceeds simulation.divergence_limit "
                        f"= {limit} m (unstable vehicle or too large a time step); "
                        "no result was written"
                    )
    wall = time.perf_counter() - t0
    t = np.arange(n) * dt
    idx = np.arange(n) * 2
    y = qpos[:, veh.y_q] - tab.v[idx]
    ydot = qvel[:, veh.y_dof] - tab.vd[idx]
    psi = qpos[:, veh.psi_q] - tab.h[idx]
    psidot = qvel[:, veh.psi_dof] - tab.hd[idx]
    wr = veh.wheelrail
    yr = y - tab.yt[idx]
    xi_x, xi_y, phi = wr.creepages(yr, psi, ydot, psidot, tab.curv[idx])
    Fx, Fy = wr.wheel_forces(xi_x, xi_y, phi)
    tg = wr.tgamma(y, psi, ydot, psidot, tab.yt[idx], tab.curv[idx])
    sim = cfg["simulation"]
    win = sim["metrics_window"]
    window = (float(win[0]), float(win[1])) if win else (float(sim["settle"]), float(t[-1]))
    flywheels = {}
    for net in veh.networks:
        for rec, adr in zip(net.handle.flywheels, net.flywheel_qpos, strict=True):
            flywheels[rec.body] = qpos[:, adr].copy()
    return RunResult(
        config={k: v for k, v in cfg.items() if not k.startswith("_")},
        time=t,
        y=y,
        psi=psi,
        yc=qpos[:, veh.qadr["yc"]].copy(),
        psic=qpos[:, veh.qadr["psic"]].copy(),
        accel=acc,
        creepage_x=xi_x.reshape(n, 4),
        creepage_y=np.repeat(xi_y, 2, axis=1),
        creep_fx=Fx.reshape(n, 4),
        creep_fy=Fy.reshape(n, 4),
        tgamma=tg.reshape(n, 4),
        track_s=tab.s_c[idx],
        flywheels=flywheels,
        timestep=dt,
        integrator=mujoco.mjtIntegrator(m.opt.integrator).name.removeprefix("mjINT_").lower(),
        steps=pr.nsteps,
        wall_time=wall,
        window=window,
    )


def simulate(config: Mapping, fast: bool = True) -> RunResult:
    """Run the vehicle over the track of ``config`` (see the module docstring)."""
    return run_prepared(prepare_run(config), fast=fast)
