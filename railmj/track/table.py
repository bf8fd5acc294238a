"""The track as a run sees it: every channel precomputed at the integrator's stage times.

RK4 evaluates forces at ``t``, ``t + dt/2`` and ``t + dt``, so every channel is
tabulated on the half-step grid ``t_k = k dt/2``. Each body samples the track at its
own station ``s_c(t) + x_B`` (``s_c = s0 + V t`` the carbody centre), so the delays
between bodies come from the geometry.

Moving frames (``docs/conventions.md``). In plan, every body's coordinates are
measured in the track frame at the carbody centre; the frame at body B's own station is
offset from it by the versine ``v_B`` and heading ``h_B`` (from the heading
``Theta(s) = int kappa`` and ``Phi(s) = int Theta``):

    ``h_B = Theta(s_B) - Theta(s_c)``,  ``v_B = Phi(s_B) - Phi(s_c) - x_B Theta(s_c)``

with their first and second time derivatives. In roll, the reference is the cant
averaged over the vehicle's span ``L`` (smooth where the cant has corners):
``cbar(s) = (C(s + L/2) - C(s - L/2)) / L``, ``C = int cant``; each wheelset's track
differs from it by ``r_i = -(cant_i - cbar)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railmj.core.errors import ParameterError
from railmj.track import Track

__all__ = ["TrackTable"]

_HEADING_STEP = 0.05  # m, grid of the heading and cant integrals
_DS = 1e-3  # m, half-width of the central differences of the vertical channels


@dataclass
class TrackTable:
    """Track channels at the stage times ``k dt/2``.

    Arrays of shape ``(nhalf, nbody)`` per body station: versine ``v`` [m], heading
    ``h`` [rad] and their time derivatives, curvature ``curv`` [1/m] and signed cant
    ``cant`` [rad] (positive: rolled towards the left); ``(nhalf,)``: carbody-centre
    position ``s_c`` [m], roll reference ``cbar`` [rad] and its time derivatives.
    Per wheelset ``(nhalf, nws)``: alignment ``ya`` [m], vertical profile ``zv`` [m],
    cross-level ``cl`` [rad], gauge variation ``gauge`` [m], roll offset ``r`` [rad],
    and the time derivatives ``zv_dot``, ``cl_dot``, ``r_dot``.
    """

    speed: float
    dt: float
    stations: np.ndarray
    wheel_index: np.ndarray
    s_c: np.ndarray
    v: np.ndarray
    vd: np.ndarray
    vdd: np.ndarray
    h: np.ndarray
    hd: np.ndarray
    hdd: np.ndarray
    curv: np.ndarray
    cant: np.ndarray
    cbar: np.ndarray
    cbar_dot: np.ndarray
    cbar_ddot: np.ndarray
    ya: np.ndarray
    zv: np.ndarray
    zv_dot: np.ndarray
    cl: np.ndarray
    cl_dot: np.ndarray
    gauge: np.ndarray
    r: np.ndarray
    r_dot: np.ndarray

    @property
    def nhalf(self) -> int:
        return self.s_c.shape[0]

    @classmethod
    def build(
        cls,
        track: Track,
        speed: float,
        stations: np.ndarray,
        wheel_index: np.ndarray,
        s0: float,
        dt: float,
        nsteps: int,
        roll_span: float,
        *,
        vertical: bool = True,
        roll: bool = True,
    ) -> TrackTable:
        """Tabulate ``track`` for bodies at ``stations`` [m] (wheelsets at the columns
        ``wheel_index``), carbody centre at ``s0`` [m] at t = 0, speed [m/s], time step
        [s], ``nsteps`` steps; ``roll_span`` [m] is the length the roll reference
        averages the cant over (0: the cant at the carbody centre). ``vertical=False``
        skips the rates of the wheelsets' prescribed motion and ``roll=False`` the roll
        reference's rates (zeros: for a vehicle without those coordinates)."""
        V = float(speed)
        stations = np.asarray(stations, dtype=float)
        tk = np.arange(2 * nsteps + 3) * (0.5 * dt)
        s_c = s0 + V * tk
        s_b = s_c[:, None] + stations[None, :]
        half = 0.5 * roll_span
        smin = float(min(s_b.min(), s_c.min() - half))
        smax = float(max(s_b.max(), s_c.max() + half))
        lo, hi = getattr(track, "s_range", None) or (-np.inf, np.inf)
        if smin < lo - 1e-9 or smax > hi + 1e-9:
            raise ParameterError(
                f"the run needs the track from s = {smin:.1f} m to {smax:.1f} m, but the track "
                f"covers {lo:.1f} .. {hi:.1f} m: shorten simulation.duration "
                f"or lengthen track.length"
            )
        samp_b = track.sample(s_b)
        samp_c = track.sample(s_c)
        # heading Theta(s) = int kappa and Phi(s) = int Theta on a fine grid
        step = _HEADING_STEP
        grid = np.arange(smin, smax + step, step)
        grid = np.clip(grid, max(smin, lo), min(smax, hi))
        gsamp = track.sample(grid)
        kap = gsamp.curvature
        h_grid = np.diff(grid)  # the last interval may be shorter (the grid is clipped)
        theta = np.concatenate([[0.0], np.cumsum(0.5 * (kap[1:] + kap[:-1]) * h_grid)])
        phi = np.concatenate([[0.0], np.cumsum(0.5 * (theta[1:] + theta[:-1]) * h_grid)])
        th_b, th_c = np.interp(s_b, grid, theta), np.interp(s_c, grid, theta)
        ph_b, ph_c = np.interp(s_b, grid, phi), np.interp(s_c, grid, phi)
        L = stations[None, :]
        h = th_b - th_c[:, None]
        v = ph_b - ph_c[:, None] - L * th_c[:, None]
        kc = samp_c.curvature[:, None]
        kcd = samp_c.curvature_ds[:, None]
        hd = V * (samp_b.curvature - kc)
        hdd = V**2 * (samp_b.curvature_ds - kcd)
        vd = V * h - L * V * kc
        vdd = V**2 * (samp_b.curvature - kc) - L * V**2 * kcd
        cant_b = samp_b.cant
        cant_c = samp_c.cant
        # roll reference: the cant averaged over the span, and its derivatives
        wi = np.asarray(wheel_index, dtype=int)
        s_w = s_b[:, wi]
        if roll_span > 0:
            gcant = gsamp.cant
            C = np.concatenate([[0.0], np.cumsum(0.5 * (gcant[1:] + gcant[:-1]) * h_grid)])
            up, dn = s_c + half, s_c - half
            cbar = (np.interp(up, grid, C) - np.interp(dn, grid, C)) / roll_span
        else:
            cbar = cant_c
        zeros_w = np.zeros_like(s_w)
        zeros_c = np.zeros_like(s_c)
        cbar_dot = cbar_ddot = zeros_c
        zv_dot = cl_dot = r_dot = zeros_w
        if roll:
            # the reference frame's roll rate and acceleration (bounded: the average is
            # smooth where the cant has corners)
            if roll_span > 0:
                cup, cdn = track.sample(up).cant, track.sample(dn).cant
                cbar_dot = V * (cup - cdn) / roll_span
                dup, ddn = (_ds(track, x, lambda q: q.cant) for x in (up, dn))
                cbar_ddot = V**2 * (dup - ddn) / roll_span
            else:
                cbar_dot = V * _ds(track, s_c, lambda q: q.cant)
        if vertical:
            # one pair of samples gives every rate the wheelsets' prescribed motion needs
            rates = _ds_all(track, s_w)
            zv_dot = V * rates.vertical
            cl_dot = V * rates.cross_level
            r_dot = -(V * rates.cant - cbar_dot[:, None])
        r = -(cant_b[:, wi] - cbar[:, None])
        return cls(
            speed=V,
            dt=float(dt),
            stations=stations,
            wheel_index=wi,
            s_c=s_c,
            v=v,
            vd=vd,
            vdd=vdd,
            h=h,
            hd=hd,
            hdd=hdd,
            curv=samp_b.curvature,
            cant=cant_b,
            cbar=cbar,
            cbar_dot=cbar_dot,
            cbar_ddot=cbar_ddot,
            ya=samp_b.lateral[:, wi],
            zv=samp_b.vertical[:, wi],
            zv_dot=zv_dot,
            cl=samp_b.cross_level[:, wi],
            cl_dot=cl_dot,
            gauge=samp_b.gauge[:, wi],
            r=r,
            r_dot=r_dot,
        )


def _ends(track: Track, s: np.ndarray):
    lo, hi = getattr(track, "s_range", None) or (-np.inf, np.inf)
    a = np.clip(s - _DS, lo, hi)
    b = np.clip(s + _DS, lo, hi)
    return a, b, np.where(b > a, b - a, 1.0)


def _ds(track: Track, s: np.ndarray, channel) -> np.ndarray:
    """Central difference d/ds of ``channel(sample)`` with half-width 1 mm, kept inside
    the track's range."""
    a, b, width = _ends(track, s)
    return (channel(track.sample(b)) - channel(track.sample(a))) / width


@dataclass
class _Rates:
    vertical: np.ndarray
    cross_level: np.ndarray
    cant: np.ndarray


def _ds_all(track: Track, s: np.ndarray) -> _Rates:
    """d/ds of the vertical profile, cross-level and cant from one pair of samples."""
    a, b, width = _ends(track, s)
    sa, sb = track.sample(a), track.sample(b)
    return _Rates(
        (sb.vertical - sa.vertical) / width,
        (sb.cross_level - sa.cross_level) / width,
        (sb.cant - sa.cant) / width,
    )
