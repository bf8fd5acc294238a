"""The frequency-domain ride: the linearised vehicle on the run's track, for any vehicle.

``railmj run --method frequency`` evaluates a run through the FRF of the linearised
vehicle (:mod:`railmj.analysis.linear`): every track component that the track carries
(alignment, vertical profile, cross-level) goes through its FRF with the wheelsets'
geometric delays, and

* for a track with a PSD, the RMS comes from the PSD over the track's band
  (``RMS² = sum over components of ∫ |H(ω = V Ω)|² S(Ω) dΩ``): the expected mean
  square over the track's statistics. The components' cross-spectra are zero: every
  built-in random kind draws each channel (alignment, vertical profile, gauge,
  cross-level) from its own generator, and a ``sum`` track adds independent tracks, so
  no two channels share a process and the sum over components is exact;
* for every grid track, the realisation itself is Fourier-transformed (the generated
  tracks are periodic by construction; a measured record is treated as one period),
  each harmonic goes through the FRF and the inverse transform gives every signal as a
  function of the front wheelset's position: the same summary as a time-domain run
  (:mod:`railmj.sim.metrics`), over the same metrics window.

The linear responses to the components add, so each component's share of the mean
square is exact (:data:`~railmj.core.keys.RIDE_SHARES` on the realisation, with the
cross terms of the draw; :data:`~railmj.core.keys.RIDE_SHARES_PSD` from the PSDs). The
linearised vehicle takes no gauge input (linear contact: the gauge has no effect), so
the gauge's share is 0. The run config's ``[ride]`` table chooses the optimiser's ride
measure (:func:`ride_evaluation`): the realisation, the PSD, or an ensemble of
realisations (one linearisation for all of them).

Straight track only: a curve is refused with a clear error.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.fft as sp_fft

from railmj.analysis.linear import COMPONENTS, VehicleStateSpace, linearise, vehicle_at
from railmj.core.errors import ParameterError, SimulationError, check_finite_tree
from railmj.core.keys import (
    LEAST_DAMPED_MODE,
    LEAST_DAMPING_RATIO,
    RIDE_ENSEMBLE,
    RIDE_MEASURE,
    RIDE_SHARES,
    RIDE_SHARES_PSD,
    RMS_LATERAL_ACCEL,
    RMS_LATERAL_ACCEL_PSD,
    RMS_LATERAL_ACCEL_WD_PSD,
    SHARE_CROSS,
)
from railmj.sim.metrics import en12299, ensemble_summary, ensemble_value, summarise
from railmj.sim.runconfig import RunConfig, resolve_config
from railmj.track import make_track

__all__ = [
    "component_shares",
    "frequency_run",
    "psd_mean_squares",
    "psd_rms",
    "realisation_components",
    "realisation_response",
    "ride_evaluation",
]

#: the track's channels the shares name: the linear model's inputs and the gauge (no
#: input of the linearised vehicle: its share is 0)
SHARE_COMPONENTS = (*COMPONENTS, "gauge")
#: least points of the ride measure's PSD integral (log-spaced over the band, trapezoid,
#: error falling as 1/n²): against 20 000 points the four-axle's ride RMS at each point
#: of study 3's grid is within 2e-5 (measured: at most 1.3e-5)
PSD_POINTS = 400
#: most points of that integral (a lightly damped mode asks for more, :func:`_psd_grid`)
PSD_POINTS_MAX = 20_000


def _component_spectrum(track, channel: str):
    """``(X, L, n)``: the rfft of one channel over the track's period, or None when the
    track does not carry it (computed once per track object)."""
    cache = track.__dict__.setdefault("_railmj_spectra", {})
    if channel not in cache:
        cache[channel] = _spectrum_of(track, channel)
    return cache[channel]


def _spectrum_of(track, channel: str):
    s, x = track.realisation(channel)
    if not np.any(x):
        return None
    ds = float(s[1] - s[0])
    if not np.allclose(np.diff(s), ds, rtol=1e-6):
        raise ParameterError("the frequency method needs a track on a uniform grid")
    harm = getattr(track, "harmonics", {}).get(channel)
    if harm is not None and float(s[0]) == 0.0:
        # generated tracks: the harmonics on the Fourier lattice of the track length are
        # the spectrum itself (no FFT of the grid needed)
        L = float(harm.length)
        n = int(round(L / ds))
        X = np.zeros(int(harm.index.max()) + 1, dtype=complex)
        X[harm.index] = 0.5 * n * harm.amplitude * np.exp(1j * harm.phase)
    else:
        n = s.size - 1 if np.isclose(x[0], x[-1]) and s.size % 2 == 1 else s.size
        L = n * ds
        X = np.fft.rfft(x[:n])
    return X, L, n


def _response_plan(track, points_per_wavelength: int):
    """``(s0, L, n_out, {component: (harmonic numbers, amplitudes / n)})`` of a track's
    realisation (None if it is flat), computed once per track object."""
    cache = track.__dict__.setdefault("_railmj_plans", {})
    if points_per_wavelength in cache:
        return cache[points_per_wavelength]
    parts = {c: _component_spectrum(track, c) for c in COMPONENTS}
    parts = {c: p for c, p in parts.items() if p is not None}
    s0 = float(track.realisation("lateral")[0][0])
    if not parts:
        cache[points_per_wavelength] = None
        return None
    Ls = {round(p[1], 6) for p in parts.values()}
    if len(Ls) != 1:
        raise ParameterError(f"the track's channels have different periods {sorted(Ls)} m")
    L = next(iter(parts.values()))[1]
    kmax = 1
    spectra = {}
    for c, (X, _, n) in parts.items():
        k = np.arange(X.size)
        keep = (k > 0) & (np.abs(X) > 1e-9 * np.abs(X).max(initial=0.0))
        if getattr(track, "band", None):  # generated tracks carry nothing outside their band
            lo, hi = track.band
            Om = 2 * np.pi * k / L
            keep &= (Om >= 2 * np.pi / hi * (1 - 1e-9)) & (Om <= 2 * np.pi / lo * (1 + 1e-9))
        if keep.any():
            kmax = max(kmax, int(k[keep].max()))
            spectra[c] = (k[keep], X[keep] / n)
    # output grid: far fewer points than the track's own grid
    n_out = sp_fft.next_fast_len(max(points_per_wavelength * kmax + 2, 64), real=True)
    cache[points_per_wavelength] = (s0, L, n_out, spectra)
    return cache[points_per_wavelength]


def realisation_response(
    lin: VehicleStateSpace,
    track,
    outputs: Sequence[str],
    weighting: Mapping | None = None,
    points_per_wavelength: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """Steady-state outputs along a grid track's realisation.

    Returns ``(s, Y)``: positions of the front wheelset [m] (n,) and the outputs
    (n, nout), sampled ``points_per_wavelength`` times per shortest wavelength in the
    band (8 by default: products such as Tγ need more than Nyquist's 2; a mean square
    over a long window needs 4). ``weighting`` maps output names to an EN 12299
    weighting (``"Wd"``, ``"Wb"``) applied to their spectra.
    """
    prep = _response_plan(track, points_per_wavelength)
    if prep is None:
        s, _ = track.realisation("lateral")
        return s, np.zeros((s.size, len(outputs)))
    s0, L, n_out, spectra = prep
    Z = np.zeros((len(outputs), n_out // 2 + 1), dtype=complex)
    for c, (kk, Xn) in spectra.items():
        f = lin.speed * (2 * np.pi * kk / L) / (2 * np.pi)
        H = lin.frf(f, outputs, component=c)
        if weighting:
            for j, o in enumerate(outputs):
                if o in weighting:
                    H[:, j] = H[:, j] * en12299(f, weighting[o])
        Z[:, kk] += (Xn[:, None] * H).T * n_out
    out = sp_fft.irfft(Z, n_out, axis=1).T
    return _output_grid(s0, L, n_out), out


def realisation_components(
    lin: VehicleStateSpace,
    track,
    outputs: Sequence[str],
    points_per_wavelength: int = 8,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The steady-state outputs along a grid track's realisation, per track component:
    ``(s, {component: Y (n, nout)})`` on the grid of :func:`realisation_response`, whose
    ``Y`` is their sum (to round-off). Components the track does not carry are left out."""
    prep = _response_plan(track, points_per_wavelength)
    if prep is None:
        s, _ = track.realisation("lateral")
        return s, {}
    s0, L, n_out, spectra = prep
    out = {}
    for c, (kk, Xn) in spectra.items():
        f = lin.speed * (2 * np.pi * kk / L) / (2 * np.pi)
        Z = np.zeros((len(outputs), n_out // 2 + 1), dtype=complex)
        Z[:, kk] = (Xn[:, None] * lin.frf(f, outputs, component=c)).T * n_out
        out[c] = sp_fft.irfft(Z, n_out, axis=1).T
    return _output_grid(s0, L, n_out), out


def component_shares(parts: Mapping[str, np.ndarray]) -> dict:
    """Each component's share of the mean square of the sum of ``parts`` (component:
    samples (n, nout) over a window, the outputs' mean squares summed), and the cross
    terms ``2 mean(y_a y_b)`` of every pair as shares (:data:`SHARE_CROSS`): together
    they add to 1. A realisation of independent components has cross terms (its draw),
    whose expected value is 0."""
    names = list(parts)
    total = sum(parts.values())
    ms = float(np.sum(np.mean(total * total, axis=0)))
    if not ms > 0:
        return {c: 0.0 for c in SHARE_COMPONENTS} | {SHARE_CROSS: {}}
    out: dict = {c: 0.0 for c in SHARE_COMPONENTS}
    for c in names:
        out[c] = float(np.sum(np.mean(parts[c] ** 2, axis=0))) / ms
    cross = {}
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            cross[f"{a}+{b}"] = 2.0 * float(np.sum(np.mean(parts[a] * parts[b], axis=0))) / ms
    out[SHARE_CROSS] = cross
    return out


def _output_grid(s0: float, L: float, n_out: int) -> np.ndarray:
    s = s0 + np.arange(n_out) * (L / n_out)
    s.flags.writeable = False
    return s


def _psd_band(lin: VehicleStateSpace, track) -> tuple[float, float]:
    if not getattr(track, "has_psd", False):
        raise ParameterError(f"track kind {track.kind!r} has no PSD; use its realisation")
    return track.band or (1.0, 100.0)


def _psd_terms(lin, track, outputs, weighting, Om) -> dict[str, np.ndarray]:
    """Per component the trapezoid ``∫ |H_c|² S_c dΩ`` of each output on the grid ``Om``
    [rad/m] (components the track does not carry are left out)."""
    f = lin.speed * Om / (2 * np.pi)
    terms = {}
    for c in COMPONENTS:
        S = track.psd(c, Om)
        if not np.any(S):
            continue
        H = lin.frf(f, outputs, component=c)
        if weighting:
            H = H * en12299(f, weighting)[:, None]
        terms[c] = np.array([np.trapezoid(np.abs(H[:, j]) ** 2 * S, Om) for j in range(H.shape[1])])
    return terms


def psd_rms(
    lin: VehicleStateSpace,
    track,
    output: str,
    weighting: str | None = None,
    npts: int = 2000,
    components: Sequence[str] | None = None,
) -> float:
    """RMS of ``output`` for a track given by its one-sided PSDs (band of the track).

    ``RMS² = sum_c ∫ |H_c(ω)|² S_c(Ω) dΩ`` with ω = V Ω over the track's band, the
    components independent (see the module docstring), integrated on a log-spaced grid
    (trapezoid, ``npts``); over ``components`` only if given.
    """
    lo, hi = _psd_band(lin, track)
    Om = np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, npts)
    total = 0.0
    for c, term in _psd_terms(lin, track, [output], weighting, Om).items():
        if components is None or c in components:
            total += float(term[0])
    return float(np.sqrt(total))


def _psd_grid(lin: VehicleStateSpace, track, npts: int) -> np.ndarray:
    """The ride measure's PSD grid Ω [rad/m]: log-spaced over the band, ``npts`` points
    or more, so that the grid's step in log frequency is at most a quarter of the
    damping ratio of every mode in the band (a resonance's half-width in log frequency
    is its damping ratio), at most :data:`PSD_POINTS_MAX`."""
    lo, hi = _psd_band(lin, track)
    lam, _ = lin.eig()
    mag = np.abs(lam)
    f_lo, f_hi = lin.speed / hi, lin.speed / lo
    inside = (mag / (2 * np.pi) >= f_lo) & (mag / (2 * np.pi) <= f_hi) & (lam.imag != 0)
    n = npts
    if np.any(inside):
        zeta = float(np.min(-lam.real[inside] / mag[inside]))
        if zeta > 0:
            n = max(n, int(np.ceil(np.log(hi / lo) / (zeta / 4.0))) + 1)
    return np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, min(n, PSD_POINTS_MAX))


def psd_mean_squares(
    lin: VehicleStateSpace,
    track,
    outputs: Sequence[str],
    weighting: str | None = None,
    npts: int = PSD_POINTS,
) -> dict[str, np.ndarray]:
    """The expected mean square of each output [unit²] (nout,) per track component,
    ``∫ |H_c(ω = V Ω)|² S_c(Ω) dΩ`` over the track's band (:func:`_psd_grid`; one FRF
    of every output per component, the modal decomposition the FRF keeps): their sum
    over the components is the mean square (cross-spectra zero, module docstring)."""
    return _psd_terms(lin, track, outputs, weighting, _psd_grid(lin, track, npts))


def _psd_shares(terms: Mapping[str, np.ndarray]) -> dict:
    """Each component's share of the total of per-component mean squares (summed over
    the outputs)."""
    total = sum(float(np.sum(t)) for t in terms.values())
    out = {c: 0.0 for c in SHARE_COMPONENTS}
    for c, t in terms.items():
        out[c] = float(np.sum(t)) / total if total > 0 else 0.0
    return out


def _check_straight(track) -> None:
    from railmj.track import SpectralTrack

    if isinstance(track, SpectralTrack):
        return
    lo, hi = track.s_range or (0.0, 1000.0)
    samp = track.sample(np.linspace(lo, hi, 2001))
    if np.any(samp.curvature) or np.any(samp.cant):
        raise ParameterError(
            "--method frequency handles straight track with irregularities; this track has "
            "curvature: use --method time"
        )


def _prepare(config, outputs=None):
    """Resolve, linearise (only ``outputs``, or all), check stability and the track:
    ``(cfg, veh, lin, weak, track, window positions)``."""
    cfg = resolve_config(config)
    sim = cfg.simulation
    V = cfg.speed
    veh = vehicle_at(cfg.vehicle, V, data_dir=cfg.data_dir)
    names = None if outputs is None else list(outputs(veh))
    lin = linearise(veh, outputs=names)
    weak = lin.least_damped()
    if weak.damping_ratio <= 0:
        exc = SimulationError(
            f"the vehicle is unstable at {V} m/s: least damping ratio {weak.damping_ratio:.4f} "
            f"({weak.label}, {weak.frequency:.3f} Hz); a ride RMS would be meaningless"
        )
        exc.damping_ratio = weak.damping_ratio  # an optimiser ranks unstable candidates by it
        raise exc
    track = make_track(cfg.track)
    _check_straight(track)
    stations = [ws.body.station for ws in veh.wheelsets]
    x_front = max(stations)
    all_st = [b.station for b in veh.bodies.values()]
    s0 = -min(all_st) if sim["start"] == "auto" else float(sim["start"])
    t_end = float(sim["duration"])
    win = sim["metrics_window"] or [sim["settle"], t_end]
    sf0 = s0 + x_front
    s_hi = sf0 + V * t_end
    lo, hi = getattr(track, "s_range", None) or (-np.inf, np.inf)
    if s_hi > hi + 1e-9 or s0 + min(stations) < lo - 1e-9:
        raise ParameterError(
            f"the run needs the track up to s = {s_hi:.1f} m, but the track covers "
            f"{lo:.1f} .. {hi:.1f} m: shorten simulation.duration or lengthen track.length"
        )
    span = (sf0 + V * win[0], sf0 + V * win[1])
    return cfg, veh, lin, weak, track, span, [float(win[0]), float(win[1])]


def _window_mask(s_grid, span, win) -> slice:
    """The samples of the (ascending) grid with ``span[0] <= s <= span[1]``, as a slice."""
    a, b = np.searchsorted(s_grid, span[0], "left"), np.searchsorted(s_grid, span[1], "right")
    if b - a < 10:
        raise ParameterError(f"the metrics window {win} s covers too little of the track")
    return slice(int(a), int(b))


def _window_rms(lin, track, names, span, win) -> np.ndarray:
    """The RMS of each output over the run's window on ``track``'s realisation."""
    s_grid, series = realisation_response(lin, track, names)
    mask = _window_mask(s_grid, span, win)
    return np.sqrt(np.mean(series[mask] ** 2, axis=0))


def _ensemble_tracks(cfg: RunConfig, track) -> list:
    """The tracks of an ensemble (``cfg.ride["seeds"]``), ``track`` for its own seed."""
    own = cfg.track.get("seed", 0)
    return [track if s == own else make_track({**cfg.track, "seed": s}) for s in cfg.ride["seeds"]]


def _check_psd(track) -> None:
    if not getattr(track, "has_psd", False):
        raise ParameterError(
            f"ride.measure = 'psd' needs a track with a PSD (a random kind); track kind "
            f"{track.kind!r} has none: use measure = 'realisation'"
        )


def ride_evaluation(config: Mapping | RunConfig) -> dict:
    """What an optimiser needs of one candidate, and nothing more: the ride measure
    (``rms_lateral_accel``, body-fixed lateral acceleration averaged over the vehicle's
    ride points) and the least damping ratio. The measure is the run config's
    ``ride.measure`` (:data:`~railmj.core.keys.RIDE_MEASURE`):

    * ``realisation``: the RMS over the run's window on the track's realisation;
    * ``psd``: the expected RMS over the track's PSDs (:func:`psd_mean_squares`, no
      window: the track's statistics), with each component's share;
    * ``ensemble``: the realisation's RMS for each of ``ride.seeds``, one linearisation
      for all; its ``statistic`` (mean or worst) is the measure, the ensemble's
      statistics (:func:`railmj.sim.metrics.ensemble_summary`) are returned too.

    Only the ride points' outputs are built and transformed; the compiled vehicle is
    reused and updated in place (:func:`railmj.analysis.linear.vehicle_at`); one
    eigendecomposition serves the stability check and the modal FRF. Raises
    :class:`~railmj.core.errors.SimulationError` for an unstable vehicle.
    """
    cfg, veh, lin, weak, track, span, win = _prepare(
        config, lambda v: [f"a_y@{p}" for p in v.ride_points]
    )
    names = lin.output_names
    measure = cfg.ride["measure"]
    extra: dict = {}
    if measure == "psd":
        _check_psd(track)
        terms = psd_mean_squares(lin, track, names)
        rms = np.sqrt(sum(terms.values()))
        extra[RIDE_SHARES_PSD] = _psd_shares(terms)
        value = float(np.mean(rms))
    elif measure == "ensemble":
        tracks = _ensemble_tracks(cfg, track)
        per = np.array([_window_rms(lin, t, names, span, win) for t in tracks])
        ens = ensemble_summary(cfg.ride["seeds"], np.mean(per, axis=1), cfg.ride["statistic"])
        extra[RIDE_ENSEMBLE] = ens
        value = ensemble_value(ens)
        worst = per[int(np.argmax(np.mean(per, axis=1)))]
        rms = np.mean(per, axis=0) if ens["statistic"] == "mean" else worst
    else:
        rms = _window_rms(lin, track, names, span, win)
        value = float(np.mean(rms))
    check_finite_tree(rms, "the frequency-domain ride")
    return {
        RMS_LATERAL_ACCEL: value,
        "points": {n.split("@", 1)[1]: float(r) for n, r in zip(names, rms, strict=True)},
        LEAST_DAMPING_RATIO: weak.damping_ratio,
        LEAST_DAMPED_MODE: weak.label,
        "modal": lin.modal,
        "speed": cfg.speed,
        RIDE_MEASURE: measure,
        **extra,
    }


def frequency_run(config: Mapping | RunConfig, psd: bool = True) -> dict:
    """``railmj run --method frequency``: the linear ride on the run's track, with the
    same summary keys as a time-domain run (see the module docstring); with ``psd`` also
    the PSD-based ride RMS for tracks that have a PSD."""
    t0 = time.perf_counter()
    cfg, veh, lin, weak, track, span, win = _prepare(config)
    V = cfg.speed
    names = [o for o in lin.output_names if "@" in o]
    s_grid, series = realisation_response(lin, track, names)
    mask = _window_mask(s_grid, span, win)
    signals = {o: series[mask, j] for j, o in enumerate(names)}
    static_q = veh.static_wheel_loads().ravel()
    for j, w in enumerate(veh.wheel_names):
        signals[f"Q@{w}"] = signals[f"Q@{w}"] + static_q[j]
        signals[f"tgamma@{w}"] = np.abs(signals[f"Fx@{w}"] * signals[f"xi_x@{w}"]) + np.abs(
            signals[f"Fy@{w}"] * signals[f"xi_y@{w}"]
        )
    dt = float(s_grid[1] - s_grid[0]) / V
    info = {
        "speed": V,
        "duration": float(cfg.simulation["duration"]),
        "metrics_window": win,
        "steps": 0,
        "timestep": dt,
        "integrator": "linear frequency domain",
        "wall_time": 0.0,
        "real_time_factor": None,
        "track": cfg.track.get("kind"),
        LEAST_DAMPING_RATIO: weak.damping_ratio,
        LEAST_DAMPED_MODE: weak.label,
        "modal": lin.modal,
    }
    out = summarise(signals, vehicle=veh, dt=dt, info=info)
    ride = veh.ride_points
    ride_names = [f"a_y@{p}" for p in ride]
    _, parts = realisation_components(lin, track, ride_names)
    out[RIDE_SHARES] = component_shares({c: y[mask] for c, y in parts.items()})
    if psd and getattr(track, "has_psd", False):
        out[RMS_LATERAL_ACCEL_PSD] = float(np.mean([psd_rms(lin, track, f"a_y@{p}") for p in ride]))
        out[RMS_LATERAL_ACCEL_WD_PSD] = float(
            np.mean([psd_rms(lin, track, f"a_y@{p}", "Wd") for p in ride])
        )
        lo, hi = _psd_band(lin, track)
        Om = np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, 2000)  # psd_rms's grid
        out[RIDE_SHARES_PSD] = _psd_shares(_psd_terms(lin, track, ride_names, None, Om))
    measure = cfg.ride["measure"]
    out[RIDE_MEASURE] = measure
    if measure == "psd":
        _check_psd(track)
    if measure == "ensemble":
        values = [
            float(np.mean(_window_rms(lin, t, ride_names, span, win)))
            for t in _ensemble_tracks(cfg, track)
        ]
        out[RIDE_ENSEMBLE] = ensemble_summary(cfg.ride["seeds"], values, cfg.ride["statistic"])
    out["wall_time"] = time.perf_counter() - t0
    check_finite_tree(out, "the frequency-domain run")
    return out
