"""Rigid contact geometry of a wheelset on two rails, tabulated against its lateral shift.

The wheelset carries two identical wheel profiles (the right one the mirror image of
the left), the track two identical rails, on straight track. For each lateral
displacement ``y`` of the wheelset centre (yaw zero) :class:`ContactGeometry` finds the
roll angle and centre height at which the minimum *vertical* gap between wheel and rail
is zero on both sides, and reports per wheel where the contact lies and its local
geometry; :func:`contact_table` tabulates that once per profile pair over a grid of
``y`` and of gauge variations, and :meth:`ContactTable.at` interpolates it.

Conventions (railmj: x forward, y left, z up; per-wheel arrays end in ``[left, right]``)
-----------------------------------------------------------------------------------------
* ``y > 0``: the wheelset is displaced to the left, the left wheel towards its flange.
* ``roll > 0``: left side up.  ``delta_r = r_left - r_right`` (> 0 for y > 0).
* ``contact_angle`` (track frame): the angle between the contact normal on the wheel
  (the direction of the rail's normal force on it) and the vertical, **positive when
  that normal tilts towards the track centre** - i.e. to -y on the left wheel, to +y on
  the right - so both are about the tread's conicity with the wheelset centred, and
  ``contact_angle_left - contact_angle_right = 2 eps y / e`` in the linear model. Relative
  to the wheelset axle the angles are ``contact_angle -/+ roll`` (left/right).
* ``wheel_y``, ``rail_y``: lateral position of the contact in each profile's own axes
  (:mod:`railmj.contact.profiles`: positive towards the field side; the rail's the axes
  of its data, before any inclination is applied); ``track_y`` in track axes.
* ``A``, ``B``: Hertz's relative curvatures [1/m] in the rolling and lateral directions,
  ``A = cos(gamma_w) / (2 r)`` (the wheel's normal curvature along the rolling
  direction, gamma_w the contact angle relative to the axle; straight rail) and
  ``B = (k_wheel - k_rail) / 2`` with ``k`` the profiles' signed curvatures (a convex
  wheel and a convex rail crown both add to B).
* The second contact point is the lowest *other* local minimum of the gap along the
  same wheel (separated from the primary by a rise of at least 1 µm); ``gap2`` is its
  vertical gap, and it counts as a two-point contact when ``gap2 <= two_point_tol``.

Yaw is taken as zero. With yaw the contact points move ahead of or behind the axle
(the flange contact leads by about ``r tan(gamma) tan(psi)``, 2-3 mm at the ~10 mrad
of tangent track) and the rolling radii change only to second order in yaw; that lead
matters for flange forces in tight curves, not for Δr, the contact angles or the
equivalent conicity on tangent track, which EN 15302 and the Manchester benchmark's
geometry case also evaluate at zero yaw.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq

from railmj.contact.profiles import Profile
from railmj.core.errors import ConfigError, ParameterError, check_finite
from railmj.core.files import atomic_write

__all__ = [
    "GeometryParameters",
    "ContactGeometry",
    "ContactState",
    "ContactTable",
    "LinearGeometry",
    "contact_table",
    "equivalent_conicity",
    "equivalent_conicity_3mm",
    "clear_table_cache",
    "table_key",
]

_VERSION = "railmj-contact-geometry-1"
_COARSE_STEP = 1e-4  # wheel sampling of the roll search [m]; the gap is refined on 0.02 mm
_ROLL_BRACKET = 0.08  # |roll| searched [rad]
_HILL = 1e-6  # rise of the gap that separates two contact points [m]
_EDGE = 3  # a contact within this many coarse samples of a profile end is "at the edge"


def _within(name, value, unit, lo, hi, *, scale=1.0, hint=""):
    v = check_finite(name, value, unit)
    if not lo <= v <= hi:
        raise ParameterError(
            f"{name} must be in [{lo * scale:g}, {hi * scale:g}] "
            f"[{unit if scale == 1.0 else 'mm'}], got {v * scale:g} "
            f"{unit if scale == 1.0 else 'mm'}{hint}"
        )
    return v


@dataclass(frozen=True)
class GeometryParameters:
    """Track and wheelset dimensions, and the tabulation grid.

    Parameters
    ----------
    gauge : float
        Track gauge [m], between the gauge faces at ``gauge_depth`` below the rail top.
    flange_back : float
        Wheelset flange-back spacing (inner faces of the wheels) [m].
    r0 : float
        Nominal rolling radius (at the tape circle) [m].
    rail_inclination : float
        Inclination (cant) of the rails on the sleepers, as a slope [-] (1/40 =
        0.025); the rail profile is rotated by the difference between this and the
        inclination already in its data (none for the shipped, pre-inclined UIC60).
    gauge_depth : float
        Depth below the rail top at which the gauge is measured [m].
    y_max : float
        Tabulated lateral displacements run from ``-y_max`` to ``y_max`` [m].
    dy : float
        Step of the lateral displacement grid [m].
    gauge_offsets : tuple of float
        Gauge variations tabulated about ``gauge`` [m] (``ContactTable.at`` then
        interpolates linearly between them).
    two_point_tol : float
        A second contact point closer than this (vertical gap) counts as a two-point
        contact [m]. The default, 0.05 mm, is about the elastic approach of a
        wheel-rail contact under 50-100 kN: a gap this small closes under load.
    flange_angle : float
        Contact angles above this count as flange contact [rad] (default 45°).
    """

    gauge: float = 1.435
    flange_back: float = 1.360
    r0: float = 0.46
    rail_inclination: float = 1.0 / 40.0
    gauge_depth: float = 0.014
    y_max: float = 0.015
    dy: float = 1e-4
    gauge_offsets: tuple = (-0.003, -0.0015, 0.0, 0.0015, 0.003)
    two_point_tol: float = 5e-5
    flange_angle: float = math.radians(45.0)

    def __post_init__(self):
        mm = 1e3
        _within(
            "gauge", self.gauge, "m", 0.5, 2.0, scale=mm,
            hint=" (give the gauge in metres, e.g. 1.435)" if self.gauge > 100 else "",
        )  # fmt: skip
        _within("flange_back", self.flange_back, "m", 0.4, 2.0, scale=mm)
        if self.flange_back >= self.gauge:
            raise ParameterError(
                f"flange_back ({self.flange_back * mm:g} mm) must be less than the gauge "
                f"({self.gauge * mm:g} mm): the wheels' inner faces sit inside the rails"
            )
        _within("r0", self.r0, "m", 0.1, 1.0, scale=mm)
        _within("rail_inclination", self.rail_inclination, "-", -0.2, 0.2)
        _within("gauge_depth", self.gauge_depth, "m", 0.0, 0.03, scale=mm)
        _within("y_max", self.y_max, "m", 1e-4, 0.05, scale=mm)
        _within("dy", self.dy, "m", 1e-6, 1e-3, scale=mm)
        n = self.y_max / self.dy
        if abs(n - round(n)) > 1e-6 * n or round(n) < 2:
            raise ParameterError(
                f"y_max ({self.y_max * mm:g} mm) must be a whole number (>= 2) of steps "
                f"dy ({self.dy * mm:g} mm)"
            )
        offs = tuple(float(g) for g in np.atleast_1d(np.asarray(self.gauge_offsets, float)))
        if not offs or any(not math.isfinite(g) or abs(g) > 0.03 for g in offs):
            raise ParameterError(
                f"gauge_offsets must be finite and within ±30 mm [m], got {self.gauge_offsets!r}"
            )
        if any(b <= a for a, b in zip(offs, offs[1:], strict=False)):
            raise ParameterError(
                f"gauge_offsets must increase strictly [m], got {self.gauge_offsets!r}"
            )
        object.__setattr__(self, "gauge_offsets", offs)
        _within("two_point_tol", self.two_point_tol, "m", 0.0, 1e-3, scale=mm)
        _within("flange_angle", self.flange_angle, "rad", 0.1, 1.5)

    def key(self) -> str:
        """Canonical text of the parameters (part of the table's cache key)."""
        return repr(tuple((f.name, getattr(self, f.name)) for f in fields(self)))


# ---------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------

_WHEEL_QUANTITIES = (
    "wheel_y",
    "rail_y",
    "track_y",
    "rolling_radius",
    "contact_angle",
    "wheel_curvature",
    "rail_curvature",
    "A",
    "B",
    "gap2",
    "wheel_y2",
    "rail_y2",
    "track_y2",
    "rolling_radius2",
    "contact_angle2",
    "A2",
    "B2",
    "flange_gap",
)
_WHEELSET_QUANTITIES = ("delta_r", "roll", "height")


@dataclass(frozen=True)
class ContactState:
    """Contact geometry at given lateral displacements (from :meth:`ContactTable.at`).

    Per-wheel arrays have shape ``y.shape + (2,)`` (last axis ``[left, right]``),
    per-wheelset arrays ``y.shape``. Lengths in m, angles in rad, curvatures in 1/m;
    see the module docstring for the signs.

    Attributes
    ----------
    y : ndarray
        Lateral displacement of the wheelset [m] (positive left).
    wheel_y, rail_y, track_y : ndarray
        Lateral position of the contact point on the wheel profile, on the rail profile
        (each in its own axes) and in track axes [m].
    rolling_radius : ndarray
        Rolling radius at the contact point [m].
    contact_angle : ndarray
        Contact angle in the track frame, positive when the normal on the wheel tilts
        towards the track centre [rad].
    wheel_curvature, rail_curvature : ndarray
        Signed lateral curvatures of the profiles at the contact [1/m].
    A, B : ndarray
        Hertz relative curvatures along x and y [1/m].
    gap2 : ndarray
        Vertical gap at the second contact candidate [m]; NaN where there is none.
    wheel_y2, rail_y2, track_y2, rolling_radius2, contact_angle2, A2, B2 : ndarray
        The same quantities at the second contact candidate (NaN where none).
    flange_gap : ndarray
        Smallest vertical gap over the wheel's flange (slope above ``flange_angle``)
        [m]; 0 in flange contact, NaN where no part of the flange lies over the rail.
    delta_r : ndarray
        Rolling-radius difference ``r_left - r_right`` [m].
    roll : ndarray
        Wheelset roll angle, positive left side up [rad].
    height : ndarray
        Height of the axle centre above the plane of the rail tops [m].
    two_point_tol : float
        The table's two-point tolerance [m].
    """

    y: np.ndarray
    wheel_y: np.ndarray
    rail_y: np.ndarray
    track_y: np.ndarray
    rolling_radius: np.ndarray
    contact_angle: np.ndarray
    wheel_curvature: np.ndarray
    rail_curvature: np.ndarray
    A: np.ndarray
    B: np.ndarray
    gap2: np.ndarray
    wheel_y2: np.ndarray
    rail_y2: np.ndarray
    track_y2: np.ndarray
    rolling_radius2: np.ndarray
    contact_angle2: np.ndarray
    A2: np.ndarray
    B2: np.ndarray
    flange_gap: np.ndarray
    delta_r: np.ndarray
    roll: np.ndarray
    height: np.ndarray
    two_point_tol: float

    @property
    def two_point(self) -> np.ndarray:
        """True where a second point is within ``two_point_tol`` (bool, per wheel)."""
        with np.errstate(invalid="ignore"):
            return np.asarray(self.gap2 <= self.two_point_tol)

    @property
    def flange_contact(self) -> np.ndarray:
        """True where the flange touches (within ``two_point_tol``), per wheel."""
        return np.asarray(self.flange_gap <= self.two_point_tol)


class LinearGeometry(NamedTuple):
    """Equivalent linear contact geometry at small ``y`` (:meth:`ContactTable.linearised`).

    Attributes
    ----------
    conicity : float
        lambda in ``delta_r = 2 lambda y`` [-].
    epsilon : float
        Contact-angle parameter in ``gamma_L - gamma_R = 2 epsilon y / e`` [-].
    sigma : float
        Roll coefficient in ``roll = sigma y`` [rad/m].
    e : float
        Half the lateral distance between the contact points at y = 0 [m].
    gamma0 : float
        Contact angle at y = 0 [rad].
    r0 : float
        Rolling radius at y = 0 [m].
    y_max : float
        Largest |y| of the least-squares fit [m].
    """

    conicity: float
    epsilon: float
    sigma: float
    e: float
    gamma0: float
    r0: float
    y_max: float


class ContactTable:
    """Tabulated contact geometry of one profile pair (build with :func:`contact_table`).

    Attributes
    ----------
    y : ndarray, shape (ny,)
        Lateral displacements [m].
    gauge_offsets : ndarray, shape (ng,)
        Gauge variations about the nominal gauge [m].
    params : GeometryParameters
        The parameters it was built with.
    wheel, rail : Profile
        The profiles.
    key : str
        Content hash of the inputs (the cache key).
    flange_onset : ndarray, shape (ng,)
        Smallest y at which the left wheel's flange touches (rigid, gap 0) [m]; the
        right wheel's is its negative. ``inf`` if beyond ``y_max``.
    flange_onset_tol : ndarray, shape (ng,)
        Smallest y at which the flange comes within ``two_point_tol`` [m].
    """

    quantities = _WHEEL_QUANTITIES + _WHEELSET_QUANTITIES
    """Names of the tabulated quantities (per wheel first, then per wheelset)."""

    def __init__(self, y, gauge_offsets, wheel_data, wheelset_data, params, wheel, rail, key,
                 flange_onset, flange_onset_tol, build_seconds=0.0):  # fmt: skip
        self.y = np.asarray(y, float)
        self.gauge_offsets = np.asarray(gauge_offsets, float)
        self._pw = np.asarray(wheel_data, float)  # (ng, ny, nq_w, 2)
        self._ws = np.asarray(wheelset_data, float)  # (ng, ny, nq_s)
        self.params = params
        self.wheel = wheel
        self.rail = rail
        self.key = key
        self.flange_onset = np.asarray(flange_onset, float)
        self.flange_onset_tol = np.asarray(flange_onset_tol, float)
        self.build_seconds = float(build_seconds)
        for a in (self.y, self.gauge_offsets, self._pw, self._ws):
            a.flags.writeable = False

    def __repr__(self) -> str:
        return (
            f"ContactTable(wheel={self.wheel.name!r}, rail={self.rail.name!r}, "
            f"y=±{1e3 * self.y[-1]:g} mm step {1e3 * (self.y[1] - self.y[0]):g} mm, "
            f"gauge offsets {[round(1e3 * g, 3) for g in self.gauge_offsets]} mm)"
        )

    def _weights(self, y, gauge):
        y = np.asarray(y, dtype=float)
        g = np.broadcast_to(np.asarray(gauge, dtype=float), y.shape)
        if not np.all(np.isfinite(y)):
            raise ParameterError(f"y must be finite [m], got {y!r}")
        lo, hi = self.y[0], self.y[-1]
        if np.any(np.abs(y) > hi * (1 + 1e-12)):
            bad = float(y[np.abs(y) > hi * (1 + 1e-12)].flat[0])
            raise ParameterError(
                f"y = {1e3 * bad:.4g} mm is outside the table's range ±{1e3 * hi:g} mm "
                f"(the wheelset is beyond the tabulated flange contact); build the table "
                f"with a larger y_max"
            )
        dyg = self.y[1] - self.y[0]
        t = (y - lo) / dyg
        t = np.where(np.abs(t - np.round(t)) < 1e-9, np.round(t), t)  # grid points exact
        t = np.clip(t, 0.0, self.y.size - 1)
        iy = np.minimum(np.floor(t).astype(int), self.y.size - 2)
        wy = t - iy
        offs = self.gauge_offsets
        if offs.size == 1:
            if np.any(np.abs(g - offs[0]) > 1e-12):
                raise ParameterError(
                    f"gauge offset must be {1e3 * offs[0]:g} mm (the only one tabulated) "
                    f"[m], got {1e3 * float(g.flat[0]):g} mm"
                )
            ig = np.zeros(y.shape, int)
            wg = np.zeros(y.shape)
        else:
            if np.any((g < offs[0] - 1e-12) | (g > offs[-1] + 1e-12)) or not np.all(np.isfinite(g)):
                raise ParameterError(
                    f"gauge offset must be within the tabulated "
                    f"[{1e3 * offs[0]:g}, {1e3 * offs[-1]:g}] mm [m], got "
                    f"{1e3 * float(g.flat[0]):g} mm"
                )
            ig = np.clip(np.searchsorted(offs, g, side="right") - 1, 0, offs.size - 2)
            wg = np.clip((g - offs[ig]) / (offs[ig + 1] - offs[ig]), 0.0, 1.0)
        return y, iy, wy, ig, wg

    @staticmethod
    def _lerp(data, iy, wy, ig, wg):
        """Bilinear interpolation; a node with weight 0 does not contribute (even NaN)."""

        def mix(lo, hi, w):
            return np.where(w == 0, lo, np.where(w == 1, hi, lo + w * (hi - lo)))

        sh = (...,) + (None,) * (data.ndim - 2)
        wy, wg = wy[sh], wg[sh]
        lo = mix(data[ig, iy], data[ig, iy + 1], wy)
        if data.shape[0] == 1:
            return lo
        hi = mix(data[ig + 1, iy], data[ig + 1, iy + 1], wy)
        return mix(lo, hi, wg)

    def at(self, y, gauge=0.0) -> ContactState:
        """Interpolate every tabulated quantity at lateral displacements ``y``.

        Linear in ``y`` and in the gauge offset. Where the contact point jumps (onset
        of a two-point contact) the interpolated position, angle and radius pass
        through intermediate values within one grid step, as in any tabulated contact
        model.

        Parameters
        ----------
        y : float or array_like
            Lateral displacement(s) of the wheelset [m], any shape, within ±y_max.
        gauge : float or array_like
            Gauge variation about the nominal gauge [m], broadcastable to ``y``, within
            the tabulated offsets.

        Returns
        -------
        ContactState
            Per-wheel arrays of shape ``y.shape + (2,)``, per-wheelset ``y.shape``.

        Raises
        ------
        ParameterError
            ``y`` or ``gauge`` outside the table, or not finite.
        """
        y, iy, wy, ig, wg = self._weights(y, gauge)
        with np.errstate(invalid="ignore"):
            pw = self._lerp(self._pw, iy, wy, ig, wg)  # y.shape + (nq_w, 2)
            ws = self._lerp(self._ws, iy, wy, ig, wg)  # y.shape + (nq_s,)
        kw = {name: pw[..., i, :] for i, name in enumerate(_WHEEL_QUANTITIES)}
        kw.update({name: ws[..., i] for i, name in enumerate(_WHEELSET_QUANTITIES)})
        return ContactState(y=y, two_point_tol=self.params.two_point_tol, **kw)

    def linearised(self, y_max: float = 1e-3, gauge: float = 0.0) -> LinearGeometry:
        """Equivalent linear geometry: least-squares slopes over ``0 < y <= y_max``.

        ``lambda = sum(delta_r y) / (2 sum y²)``, ``epsilon = e sum((gamma_L -
        gamma_R) y) / (2 sum y²)``, ``sigma = sum(roll y) / sum y²`` over the grid
        points, and ``e`` the half distance between the contact points (in track axes)
        at y = 0. (The functions are odd in y for a symmetric wheelset, so the fit
        through the origin over y > 0 equals one over ±y_max.)

        Parameters
        ----------
        y_max : float
            Largest displacement of the fit [m]; at least 3 grid steps.
        gauge : float
            Gauge variation [m].

        Returns
        -------
        LinearGeometry
        """
        step = float(self.y[1] - self.y[0])
        y_max = _within("y_max", y_max, "m", 3 * step * (1 - 1e-9), float(self.y[-1]), scale=1e3)
        yy = self.y[(self.y > 0.5 * step) & (self.y <= y_max * (1 + 1e-9))]
        st = self.at(yy, gauge)
        s0 = self.at(0.0, gauge)
        e = 0.5 * float(s0.track_y[0] - s0.track_y[1])
        syy = float(np.sum(yy * yy))
        lam = float(np.sum(st.delta_r * yy)) / (2 * syy)
        dgam = st.contact_angle[:, 0] - st.contact_angle[:, 1]
        eps = e * float(np.sum(dgam * yy)) / (2 * syy)
        sig = float(np.sum(st.roll * yy)) / syy
        return LinearGeometry(
            conicity=lam,
            epsilon=eps,
            sigma=sig,
            e=e,
            gamma0=float(s0.contact_angle[0]),
            r0=float(s0.rolling_radius[0]),
            y_max=float(y_max),
        )

    # -- persistence ----------------------------------------------------------------

    def _arrays(self) -> dict:
        return {
            "key": np.array(self.key),
            "y": self.y,
            "gauge_offsets": self.gauge_offsets,
            "wheel_data": self._pw,
            "wheelset_data": self._ws,
            "flange_onset": self.flange_onset,
            "flange_onset_tol": self.flange_onset_tol,
        }


# ---------------------------------------------------------------------------------------
# The solver
# ---------------------------------------------------------------------------------------


class ContactGeometry:
    """Rigid contact of a wheelset with two mirrored wheels on two mirrored rails.

    Parameters
    ----------
    wheel, rail : Profile
        The wheel and rail profiles (kinds "wheel" and "rail", unmirrored).
    params : GeometryParameters, optional
        Dimensions; keyword arguments override single fields
        (``ContactGeometry(w, r, gauge=1.437)``).

    Raises
    ------
    ParameterError
        Wrong kinds, mirrored profiles, a rail that does not reach the gauge
        measuring depth, a wheelset that does not fit the track (gauge/flange-back
        inconsistent) or profiles that do not overlap.
    """

    def __init__(self, wheel: Profile, rail: Profile, params=None, **overrides):
        if not isinstance(wheel, Profile) or wheel.kind != "wheel":
            raise ParameterError(f"wheel must be a wheel Profile, got {wheel!r}")
        if not isinstance(rail, Profile) or rail.kind != "rail":
            raise ParameterError(f"rail must be a rail Profile, got {rail!r}")
        for p in (wheel, rail):
            if p.mirrored:
                raise ParameterError(
                    f"{p.kind} profile {p.name!r} is mirrored; give the unmirrored profile "
                    f"(y towards the field side) - the right side is mirrored internally"
                )
        if params is None:
            params = GeometryParameters(**overrides)
        elif overrides:
            kw = {f.name: getattr(params, f.name) for f in fields(params)}
            kw.update(overrides)
            params = GeometryParameters(**kw)
        elif not isinstance(params, GeometryParameters):
            raise ParameterError(f"params must be GeometryParameters, got {params!r}")
        self.wheel, self.rail, self.params = wheel, rail, params
        self._prepare()

    # -- set-up ---------------------------------------------------------------------

    def _prepare(self):
        p = self.params
        wd = self.wheel.dense
        self._u = wd["y"]
        self._zw = wd["z"]
        self._thw = wd["angle"]
        self._kw = wd["curvature"]
        step = max(1, int(round(_COARSE_STEP / (wd["s"][1] - wd["s"][0]))))
        self._m = step
        self._ic = np.arange(0, self._u.size, step)
        self._lw = 0.5 * p.flange_back - self.wheel.flange_back
        self._tip = int(np.argmin(self._zw))
        self._flange_mask = (self._thw[self._ic] >= p.flange_angle) & (self._u[self._ic] < 0)

        rd = self.rail.dense
        delta = math.atan(p.rail_inclination) - math.atan(self.rail.inclination)
        self._delta = delta
        c, s = math.cos(delta), math.sin(delta)
        yr = rd["y"] * c - rd["z"] * s
        zr = rd["y"] * s + rd["z"] * c
        order_ok = np.all(np.diff(yr) >= 0)
        yr = np.maximum.accumulate(yr) if not order_ok else yr
        self._yr, self._zr_raw = yr, zr
        self._kr = rd["curvature"]
        itop = int(np.argmax(zr))
        self._ztop = float(zr[itop])
        target = self._ztop - p.gauge_depth
        below = np.nonzero(zr[: itop + 1] <= target)[0]
        if below.size == 0:
            raise ParameterError(
                f"rail profile {self.rail.name!r} reaches only "
                f"{1e3 * (self._ztop - zr[0]):.3f} mm below its top on the gauge side; "
                f"the gauge is measured {1e3 * p.gauge_depth:g} mm below it (gauge_depth)"
            )
        j = int(below[-1])
        f = (target - zr[j]) / (zr[j + 1] - zr[j])
        self._y_gauge = float(yr[j] + f * (yr[j + 1] - yr[j]))
        # Rail heights relative to the plane of the rail tops.
        self._zr = zr - self._ztop
        self._check_fit()

    def rail_offset(self, gauge_offset=0.0):
        """Lateral track position of the rail profile's (inclined) origin [m], left rail."""
        return 0.5 * (self.params.gauge + np.asarray(gauge_offset, float)) - self._y_gauge

    def _check_fit(self):
        g = np.asarray(self.params.gauge_offsets)
        sol = self._solve(np.zeros(g.size), g, check=False)
        bad = sol["flange_gap"][:, 0] <= 1e-9
        if np.any(bad):
            go = float(g[bad][0])
            raise ParameterError(
                f"gauge {1e3 * (self.params.gauge + go):.4g} mm and flange-back spacing "
                f"{1e3 * self.params.flange_back:.4g} mm are inconsistent: with the "
                f"wheelset centred the flanges already touch the rails (no flangeway "
                f"clearance); widen the gauge or narrow the flange-back spacing"
            )
        self._raise_bad(sol, np.zeros(g.size), g)

    # -- gaps -------------------------------------------------------------------------

    def _gaps(self, y, phi, goff, idx):
        """Vertical gaps of the LEFT wheel at wheel samples ``idx``; shape (P, K).

        The right wheel's are ``_gaps(-y, -phi, goff, idx)`` (mirror symmetry).
        ``idx`` is (K,) or (P, K). Also returns the track lateral positions of the
        samples and the rail coordinate under them.
        """
        c = np.cos(phi)[:, None]
        s = np.sin(phi)[:, None]
        eta = self._lw + self._u[idx]
        zeta = -self.params.r0 + self._zw[idx]
        yt = y[:, None] + eta * c - zeta * s
        zrel = eta * s + zeta * c
        yr = yt - self.rail_offset(goff)[:, None]
        zr = np.interp(yr, self._yr, self._zr, left=np.nan, right=np.nan)
        gap = zrel - zr
        gap[np.isnan(gap)] = np.inf
        return gap, yt, yr

    @staticmethod
    def _refined_min(gap):
        """Minimum over the last axis, refined by a parabola through its neighbours.

        Returns the refined minimum, the index of the smallest sample and the vertex
        offset from it in samples (0 where a neighbour is missing).
        """
        k = np.argmin(gap, axis=1)
        rows = np.arange(gap.shape[0])
        last = gap.shape[1] - 1
        g0 = gap[rows, k]
        gm = gap[rows, np.clip(k - 1, 0, last)]
        gp = gap[rows, np.clip(k + 1, 0, last)]
        ok = (k > 0) & (k < last) & np.isfinite(gm) & np.isfinite(gp) & np.isfinite(g0)
        gm = np.where(ok, gm, 0.0)
        gp = np.where(ok, gp, 0.0)
        den = gm - 2 * np.where(ok, g0, 0.0) + gp
        ok &= den > 0
        t = np.where(ok, 0.5 * (gm - gp) / np.where(ok, den, 1.0), 0.0)
        t = np.clip(t, -0.5, 0.5)
        return np.where(ok, g0 - 0.25 * (gm - gp) * t, g0), k, t

    def _min_gap(self, y, phi, goff):
        gap, _, _ = self._gaps(y, phi, goff, self._ic)
        return self._refined_min(gap)[0]

    def _solve_roll(self, y, goff):
        """Roll angle with equal minimum gaps on both sides (Illinois regula falsi)."""

        def h(phi):
            with np.errstate(invalid="ignore"):
                return self._min_gap(y, phi, goff) - self._min_gap(-y, -phi, goff)

        zero = np.zeros(y.shape)
        for side, sign in (("left", 1.0), ("right", -1.0)):
            apart = ~np.isfinite(self._min_gap(sign * y, zero, goff))
            if np.any(apart):
                i = int(np.argmax(apart))
                lo = self._lw + self._u[0] + sign * y[i]
                hi = self._lw + self._u[-1] + sign * y[i]
                r0 = float(self.rail_offset(goff[i]))
                raise ParameterError(
                    f"no contact found: the {side} wheel and rail profiles do not overlap "
                    f"laterally at y = {1e3 * y[i]:.4g} mm (gauge "
                    f"{1e3 * (self.params.gauge + goff[i]):.5g} mm, flange-back "
                    f"{1e3 * self.params.flange_back:.5g} mm): the wheel spans "
                    f"{1e3 * lo:.1f} to {1e3 * hi:.1f} mm from the track centre, the rail "
                    f"{1e3 * (r0 + self._yr[0]):.1f} to {1e3 * (r0 + self._yr[-1]):.1f} mm"
                )
        a = np.full(y.shape, -_ROLL_BRACKET)
        b = np.full(y.shape, _ROLL_BRACKET)
        fa, fb = h(a), h(b)
        bad = ~((fa < 0) & (fb > 0))
        if np.any(bad):
            i = int(np.argmax(bad))
            raise ParameterError(
                f"no contact found: at y = {1e3 * y[i]:.4g} mm (gauge offset "
                f"{1e3 * goff[i]:.4g} mm) no roll angle within ±{_ROLL_BRACKET} rad puts "
                f"both wheels on the rails (the wheelset would lift off one rail); "
                f"check that the wheel and rail profiles overlap laterally"
            )
        side = np.zeros(y.shape, int)
        phi = 0.5 * (a + b)
        done = np.zeros(y.shape, bool)
        for _ in range(100):
            den = fb - fa
            c = np.where(den > 0, (a * fb - b * fa) / np.where(den > 0, den, 1.0), 0.5 * (a + b))
            fc = h(c)
            phi = np.where(done, phi, c)
            done |= (np.abs(fc) < 1e-12) | (b - a < 1e-13)
            if np.all(done):
                break
            neg = fc < 0
            # Illinois: halve the kept end's value when the same end is replaced twice.
            fb = np.where(neg & (side == -1), 0.5 * fb, fb)
            fa = np.where(~neg & (side == 1), 0.5 * fa, fa)
            a, fa = np.where(neg, c, a), np.where(neg, fc, fa)
            b, fb = np.where(neg, b, c), np.where(neg, fb, fc)
            side = np.where(neg, -1, 1)
        return phi

    def _contact(self, y, phi, goff, k_coarse):
        """Refine the contact around coarse samples ``k_coarse`` on the 0.02 mm grid."""
        m = self._m
        n = self._u.size
        j0 = np.clip(self._ic[k_coarse] - 2 * m, 0, n - 1 - 4 * m)
        idx = j0[:, None] + np.arange(4 * m + 1)[None, :]
        rows = np.arange(y.size)
        gap, _, _ = self._gaps(y, phi, goff, idx)
        gmin, kk, t = self._refined_min(gap)
        jf = idx[rows, kk] + t  # fractional dense index
        dense = np.arange(n)
        u = np.interp(jf, dense, self._u)
        zw = np.interp(jf, dense, self._zw)
        yt_c = y + (self._lw + u) * np.cos(phi) - (zw - self.params.r0) * np.sin(phi)
        yr_c = yt_c - self.rail_offset(goff)
        thw = np.interp(jf, dense, self._thw)
        kw = np.interp(jf, dense, self._kw)
        kr = np.interp(yr_c, self._yr, self._kr)
        r = self.params.r0 - zw
        gamma = thw + phi
        # Rail coordinate back in the rail data's own (uninclined) axes.
        zr_c = np.interp(yr_c, self._yr, self._zr_raw)
        cd, sd = math.cos(self._delta), math.sin(self._delta)
        rail_y = yr_c * cd + zr_c * sd
        A = 0.5 * np.cos(thw) / r
        B = 0.5 * (kw - kr)
        return {
            "gap": gmin,
            "wheel_y": u,
            "rail_y": rail_y,
            "track_y": yt_c,
            "rolling_radius": r,
            "contact_angle": gamma,
            "wheel_curvature": kw,
            "rail_curvature": kr,
            "A": A,
            "B": B,
        }

    def _side(self, y, phi, goff):
        """Primary and secondary contact and flange gap of the left wheel."""
        gap, _, yr = self._gaps(y, phi, goff, self._ic)
        P, K = gap.shape
        rows = np.arange(P)
        k1 = np.argmin(gap, axis=1)
        prim = self._contact(y, phi, goff, k1)
        finite = np.isfinite(gap)
        first = np.argmax(finite, axis=1)
        last = K - 1 - np.argmax(finite[:, ::-1], axis=1)
        rail_lo, rail_hi = self._yr[0], self._yr[-1]
        edge_w = (k1 - first < _EDGE) | (last - k1 < _EDGE)
        yrk = yr[rows, k1]
        edge_r = (yrk - rail_lo < _EDGE * _COARSE_STEP) | (rail_hi - yrk < _EDGE * _COARSE_STEP)
        none = ~np.any(finite, axis=1)
        # Secondary: lowest other local minimum, separated by a rise of at least _HILL.
        gm = np.concatenate([np.full((P, 1), np.inf), gap[:, :-1]], axis=1)
        gp = np.concatenate([gap[:, 1:], np.full((P, 1), np.inf)], axis=1)
        locmin = (gap < gm) & (gap <= gp) & finite
        cand = np.where(locmin, gap, np.inf)
        # running maximum of the gap between the primary and each sample
        big = np.where(finite, gap, -np.inf)
        kk = np.arange(K)[None, :]
        right = np.where(kk >= k1[:, None], big, -np.inf)
        left_ = np.where(kk <= k1[:, None], big, -np.inf)
        run_r = np.maximum.accumulate(right, axis=1)
        run_l = np.maximum.accumulate(left_[:, ::-1], axis=1)[:, ::-1]
        hill = np.where(kk >= k1[:, None], run_r, run_l)
        sep = hill >= cand + _HILL
        cand = np.where(sep & (kk != k1[:, None]), cand, np.inf)
        k2 = np.argmin(cand, axis=1)
        has2 = np.isfinite(cand[rows, k2])
        sec = self._contact(y, phi, goff, k2)
        # Flange gap: zero if the primary point is on the flange, else the refined
        # minimum over the flange (or the second point's gap if that lies on it).
        fl = np.where(self._flange_mask[None, :], gap, np.inf)
        flange_gap = self._refined_min(fl)[0] if np.any(self._flange_mask) else np.full(P, np.inf)
        fa = self.params.flange_angle
        flange_gap = np.where(np.interp(prim["wheel_y"], self._u, self._thw) >= fa,
                              prim["gap"], flange_gap)  # fmt: skip
        with np.errstate(invalid="ignore"):
            on2 = has2 & (np.interp(sec["wheel_y"], self._u, self._thw) >= fa)
        flange_gap = np.where(on2, np.minimum(flange_gap, sec["gap"]), flange_gap)
        for v in sec.values():
            v[~has2] = np.nan
        return {
            "primary": prim,
            "secondary": sec,
            "flange_gap": flange_gap,
            "edge_wheel": edge_w & ~none,
            "edge_rail": edge_r & ~none,
            "none": none,
            "beyond_tip": prim["wheel_y"] <= self._u[self._tip] + 2 * _COARSE_STEP,
            "min_gap": prim["gap"],
        }

    def _solve(self, y, goff, *, check=True):
        y = np.asarray(y, float)
        goff = np.asarray(goff, float)
        phi = self._solve_roll(y, goff)
        left = self._side(y, phi, goff)
        right = self._side(-y, -phi, goff)
        out = {"y": y, "gauge_offset": goff, "roll": phi, "_left": left, "_right": right}
        out["height"] = -0.5 * (left["min_gap"] + right["min_gap"])
        for name in ("wheel_y", "rail_y", "track_y", "rolling_radius", "contact_angle",
                     "wheel_curvature", "rail_curvature", "A", "B"):  # fmt: skip
            lv, rv = left["primary"][name], right["primary"][name]
            if name == "track_y":
                rv = -rv
            out[name] = np.stack([lv, rv], axis=-1)
        for name in ("wheel_y", "rail_y", "track_y", "rolling_radius", "contact_angle",
                     "A", "B"):  # fmt: skip
            lv, rv = left["secondary"][name], right["secondary"][name]
            if name == "track_y":
                rv = -rv
            out[name + "2"] = np.stack([lv, rv], axis=-1)
        # Gaps relative to each side's own minimum: the primary gap is zero there.
        out["gap2"] = np.stack(
            [np.maximum(s["secondary"]["gap"] - s["min_gap"], 0.0) for s in (left, right)],
            axis=-1,
        )
        out["flange_gap"] = np.stack(
            [
                np.maximum(left["flange_gap"] - left["min_gap"], 0.0),
                np.maximum(right["flange_gap"] - right["min_gap"], 0.0),
            ],
            axis=-1,
        )
        out["flange_gap"][~np.isfinite(out["flange_gap"])] = np.nan
        out["delta_r"] = out["rolling_radius"][..., 0] - out["rolling_radius"][..., 1]
        if check:
            self._raise_bad(out, y, goff)
        return out

    def _raise_bad(self, sol, y, goff):
        for side, key in (("left", "_left"), ("right", "_right")):
            s = sol[key]
            for flag, what in (
                ("none", "the wheel and rail profiles do not overlap laterally"),
                ("edge_wheel", "the minimum gap lies at an end of the wheel profile's data"),
                ("edge_rail", "the minimum gap lies at an end of the rail profile's data"),
                ("beyond_tip", "the contact lies beyond the flange tip (wheelset lifted / "
                 "derailed: the flange has climbed the rail)"),
            ):  # fmt: skip
                bad = np.asarray(s[flag])
                if np.any(bad):
                    i = int(np.argmax(bad))
                    g = self.params.gauge + float(goff[i])
                    prim = s["primary"]
                    raise ParameterError(
                        f"no valid contact on the {side} wheel at y = {1e3 * y[i]:.4g} mm "
                        f"(gauge {1e3 * g:.5g} mm, flange-back {1e3 * self.params.flange_back:.5g}"
                        f" mm): {what} (wheel y = {1e3 * prim['wheel_y'][i]:.3f} mm, "
                        f"rail y = {1e3 * prim['rail_y'][i]:.3f} mm; wheel profile spans "
                        f"[{1e3 * self.wheel.y[0]:.1f}, {1e3 * self.wheel.y[-1]:.1f}] mm, rail "
                        f"[{1e3 * self.rail.y[0]:.1f}, {1e3 * self.rail.y[-1]:.1f}] mm)"
                    )

    # -- public -----------------------------------------------------------------------

    def solve(self, y, gauge_offset=0.0) -> dict:
        """Solve the contact at lateral displacements ``y`` directly (no table).

        Parameters
        ----------
        y : float or array_like, shape (n,)
            Lateral displacements [m].
        gauge_offset : float or array_like
            Gauge variation [m], broadcastable to ``y``.

        Returns
        -------
        dict
            The quantities of :class:`ContactState` as arrays of shape (n, 2) per wheel
            and (n,) per wheelset, plus ``gauge_offset``.

        Raises
        ------
        ParameterError
            No contact found, profiles not overlapping, contact at a profile's end or
            beyond the flange tip (lifted wheelset).
        """
        y = np.atleast_1d(np.asarray(y, dtype=float)).ravel()
        if not np.all(np.isfinite(y)) or np.any(np.abs(y) > 0.05):
            raise ParameterError(f"y must be finite and within ±50 mm [m], got {y!r}")
        goff = np.broadcast_to(np.asarray(gauge_offset, dtype=float), y.shape).copy()
        sol = self._solve(y, goff)
        return {k: v for k, v in sol.items() if not k.startswith("_")}

    def _onset(self, goff, y_lo, y_hi, tol):
        """Smallest y in [y_lo, y_hi] where the left flange gap is <= tol (bisection)."""

        def touching(yv):
            s = self._solve(np.array([yv]), np.array([goff]), check=False)
            return bool(s["flange_gap"][0, 0] <= tol)  # NaN (no flange over rail): no

        if not touching(y_hi):
            return math.inf
        lo, hi = y_lo, y_hi
        while hi - lo > 1e-7:
            mid = 0.5 * (lo + hi)
            if touching(mid):
                hi = mid
            else:
                lo = mid
        return hi

    def table(self) -> ContactTable:
        """Tabulate over the parameters' y grid and gauge offsets (no caching)."""
        import time

        t0 = time.perf_counter()
        p = self.params
        n = int(round(p.y_max / p.dy))
        ypos = np.arange(n + 1) * p.dy
        offs = np.asarray(p.gauge_offsets)
        yy = np.tile(ypos, offs.size)
        gg = np.repeat(offs, ypos.size)
        sol = self._solve(yy, gg)
        ng, ny = offs.size, ypos.size
        full_y = np.concatenate([-ypos[:0:-1], ypos])
        pw = np.empty((ng, 2 * n + 1, len(_WHEEL_QUANTITIES), 2))
        ws = np.empty((ng, 2 * n + 1, len(_WHEELSET_QUANTITIES)))
        for i, name in enumerate(_WHEEL_QUANTITIES):
            v = sol[name].reshape(ng, ny, 2)
            mirror = v[:, :0:-1, ::-1].copy()  # left(-y) = right(y)
            if name in ("track_y", "track_y2"):
                mirror = -mirror
            pw[:, :, i, :] = np.concatenate([mirror, v], axis=1)
        pw[~np.isfinite(pw)] = np.nan  # no second point / no flange over the rail
        # y = 0 is symmetric: remove the rounding-level (1e-17) asymmetry of the solve.
        for i, name in enumerate(_WHEEL_QUANTITIES):
            sign = -1.0 if name in ("track_y", "track_y2") else 1.0
            pw[:, n, i, 1] = sign * pw[:, n, i, 0]
        for i, name in enumerate(_WHEELSET_QUANTITIES):
            v = sol[name].reshape(ng, ny)
            sign = 1.0 if name == "height" else -1.0
            ws[:, :, i] = np.concatenate([sign * v[:, :0:-1], v], axis=1)
        ws[:, n, _WHEELSET_QUANTITIES.index("delta_r")] = 0.0
        ws[:, n, _WHEELSET_QUANTITIES.index("roll")] = 0.0
        onset, onset_tol = [], []
        fg = sol["flange_gap"][:, 0].reshape(ng, ny)
        for ig, go in enumerate(offs):
            for tol, out in ((0.0, onset), (p.two_point_tol, onset_tol)):
                hit = np.nonzero(fg[ig] <= max(tol, 1e-10))[0]
                if hit.size == 0:
                    out.append(math.inf)
                    continue
                j = int(hit[0])
                lo = ypos[max(j - 1, 0)]
                out.append(self._onset(float(go), float(lo), float(ypos[j]), max(tol, 1e-10)))
        return ContactTable(
            full_y, offs, pw, ws, p, self.wheel, self.rail, table_key(self.wheel, self.rail, p),
            onset, onset_tol, build_seconds=time.perf_counter() - t0,
        )  # fmt: skip


# ---------------------------------------------------------------------------------------
# Tables, cached
# ---------------------------------------------------------------------------------------

_TABLE_CACHE: dict[str, ContactTable] = {}


def table_key(wheel: Profile, rail: Profile, params: GeometryParameters) -> str:
    """Cache key: SHA-256 of both profiles' contents, the parameters and the version."""
    h = hashlib.sha256()
    for part in (_VERSION, wheel.content_hash(), rail.content_hash(), params.key()):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def clear_table_cache(key: str | None = None) -> None:
    """Forget the in-memory tables, or the one with ``key`` (disk caches are kept)."""
    if key is None:
        _TABLE_CACHE.clear()
    else:
        _TABLE_CACHE.pop(key, None)


def contact_table(
    wheel: Profile, rail: Profile, params=None, *, cache_dir=None, **overrides
) -> ContactTable:
    """The contact table of a profile pair, built once and cached.

    Parameters
    ----------
    wheel, rail : Profile
        The profiles (see :class:`ContactGeometry`).
    params : GeometryParameters, optional
        Dimensions and grid; keyword arguments override single fields.
    cache_dir : str or Path, optional
        Also keep tables on disk here (``contact-<key>.npz``, written to a temporary
        file and renamed); a table found there is loaded instead of rebuilt.

    Returns
    -------
    ContactTable
        From the in-memory cache when the same inputs (by content hash) were
        tabulated before in this process.

    Raises
    ------
    ParameterError
        See :class:`ContactGeometry`.
    ConfigError
        An unreadable file in ``cache_dir``.

    Examples
    --------
    >>> from railmj.contact.profiles import shipped_profile
    >>> t = contact_table(shipped_profile("S1002"), shipped_profile("UIC60"),
    ...                   gauge_offsets=(0.0,), y_max=2e-3)
    >>> s = t.at([0.0, 1e-3])
    >>> s.delta_r.shape, s.contact_angle.shape
    ((2,), (2, 2))
    """
    if params is None:
        params = GeometryParameters(**overrides)
    elif overrides:
        kw = {f.name: getattr(params, f.name) for f in fields(params)}
        kw.update(overrides)
        params = GeometryParameters(**kw)
    key = table_key(wheel, rail, params)
    if key in _TABLE_CACHE:
        return _TABLE_CACHE[key]
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"contact-{key[:32]}.npz"
        if path.is_file():
            try:
                with np.load(path, allow_pickle=False) as f:
                    if str(f["key"]) == key:
                        table = ContactTable(
                            f["y"], f["gauge_offsets"], f["wheel_data"], f["wheelset_data"],
                            params, wheel, rail, key, f["flange_onset"], f["flange_onset_tol"],
                        )  # fmt: skip
                        _TABLE_CACHE[key] = table
                        return table
            except (OSError, KeyError, ValueError) as exc:
                raise ConfigError(
                    f"contact table cache {str(path)!r} is unreadable: {exc}"
                ) from exc
    table = ContactGeometry(wheel, rail, params).table()
    _TABLE_CACHE[key] = table
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = table._arrays()

        def write(tmp: Path) -> None:
            with tmp.open("wb") as fh:
                np.savez(fh, **arrays)

        atomic_write(path, write)
    return table


# ---------------------------------------------------------------------------------------
# Equivalent conicity (EN 15302)
# ---------------------------------------------------------------------------------------

_EQC_METHODS = ("integration", "regression")


def _delta_r_function(table: ContactTable, gauge: float):
    """Δr on the table's grid at a gauge offset (piecewise linear between nodes)."""
    return table.y, table.at(table.y, gauge).delta_r


def _s_of(y, yg, dr, S):
    """S(y) = integral of the piecewise-linear Δr from yg[0] (exact, piecewise quadratic)."""
    h = yg[1] - yg[0]
    i = np.clip(np.floor((y - yg[0]) / h).astype(int), 0, yg.size - 2)
    t = y - yg[i]
    slope = (dr[i + 1] - dr[i]) / h
    return S[i] + dr[i] * t + 0.5 * slope * t * t


def equivalent_conicity(
    table: ContactTable, amplitudes, *, gauge: float = 0.0, method: str = "integration"
):
    """Equivalent conicity against the amplitude of a kinematic oscillation (EN 15302).

    The wheelset is taken through a kinematic (Klingel) oscillation of lateral
    amplitude ``A``, and ``lambda_e(A)`` is the conicity of the coned wheelset that
    matches it. Two of EN 15302's calculation methods (EN 15302:2008+A1:2010,
    informative annexes):

    * ``"integration"`` (default; Annex B, integration of the nonlinear kinematic
      equation ``y'' = -Δr(y) / (2 e r0)``): with ``S(y)`` the integral of Δr, the
      turning points ``y1 < 0 < y2`` satisfy ``S(y1) = S(y2)`` and ``y2 - y1 = 2 A``;
      the half wavelength is ``sqrt(e r0) H`` with ``H = integral dy / sqrt(S(y2) -
      S(y))``, so Klingel's ``L = 2 pi sqrt(e r0 / lambda_e)`` gives ``lambda_e =
      (pi / H)²``, independent of e and r0. This is the method the standard's
      reference results (its Annex E benchmark) follow: it reproduces them to 0.001.
    * ``"regression"`` (Annex C, linear regression of the Δr function): the
      Δr values met by a sinusoidal motion ``y = A sin(theta)``, sampled evenly in
      time, are fitted by a straight line ``c + 2 lambda_e y``; the slope of that fit
      is the harmonic linearisation
      ``lambda_e = 1/(2 pi A) integral_0^{2 pi} Δr(A sin theta) sin theta d theta``.

    Both return the cone's slope for a coned wheelset (``Δr = 2 lambda y``). For a
    nonlinear Δr they differ (the regression weights the turning points as a sinusoid
    does; the integration follows the true, non-sinusoidal motion).

    Parameters
    ----------
    table : ContactTable
        The contact table (its Δr function is interpolated linearly on its grid).
    amplitudes : float or array_like
        Amplitudes ``A`` of the lateral oscillation [m], each in (0, y_max].
    gauge : float
        Gauge variation [m].
    method : {"integration", "regression"}
        See above.

    Returns
    -------
    float or ndarray
        ``lambda_e`` [-], the shape of ``amplitudes``.

    Raises
    ------
    ParameterError
        An amplitude outside (0, y_max], an unknown method, or (integration) a Δr
        function with no restoring effect (no turning points).

    Examples
    --------
    >>> from railmj.contact.profiles import shipped_profile
    >>> t = contact_table(shipped_profile("S1002"), shipped_profile("UIC60"),
    ...                   gauge_offsets=(0.0,), y_max=2e-3)
    >>> lam = equivalent_conicity(t, [1e-3, 2e-3])
    >>> bool(0.0 < lam[0] < 0.5)
    True
    """
    if method not in _EQC_METHODS:
        raise ParameterError(f"method must be one of {list(_EQC_METHODS)}, got {method!r}")
    amp = np.asarray(amplitudes, dtype=float)
    ymax = float(table.y[-1])
    if not np.all(np.isfinite(amp)) or np.any(amp <= 0) or np.any(amp > ymax * (1 + 1e-9)):
        bad = amp[~(np.isfinite(amp) & (amp > 0) & (amp <= ymax * (1 + 1e-9)))]
        raise ParameterError(
            f"amplitude must be in (0, {1e3 * ymax:g}] mm (the table's y_max) [m], got "
            f"{1e3 * float(bad.flat[0]):.4g} mm"
        )
    yg, dr = _delta_r_function(table, gauge)
    flat = amp.ravel()
    if method == "regression":
        n = 4096
        theta = (np.arange(n) + 0.5) * (2 * np.pi / n)
        st = np.sin(theta)
        ys = np.clip(flat[:, None] * st[None, :], yg[0], yg[-1])
        lam = np.mean(np.interp(ys, yg, dr) * st[None, :], axis=1) / flat
        return lam.reshape(amp.shape)[()]
    h = yg[1] - yg[0]
    S = np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * h)])
    xg, wg = np.polynomial.legendre.leggauss(8)
    npan = 128
    edges = np.linspace(-0.5 * np.pi, 0.5 * np.pi, npan + 1)
    th = (0.5 * (edges[:-1] + edges[1:]))[:, None] + 0.5 * (edges[1] - edges[0]) * xg[None, :]
    wt = (0.5 * (edges[1] - edges[0]) * np.broadcast_to(wg, th.shape)).ravel()
    th = th.ravel()
    out = np.empty(flat.size)
    for i, a in enumerate(flat):

        def f(y2, a=a):
            return _s_of(np.array([y2]), yg, dr, S)[0] - _s_of(np.array([y2 - 2 * a]), yg, dr, S)[0]

        lo, hi = max(yg[0] + 2 * a, 0.0), min(2 * a, yg[-1])
        try:
            y2 = brentq(f, lo, hi, xtol=1e-13) if f(lo) * f(hi) < 0 else a
        except ValueError:  # pragma: no cover - guarded by the sign test
            y2 = a
        y1 = y2 - 2 * a
        c = 0.5 * (y1 + y2)
        s2 = _s_of(np.array([y2]), yg, dr, S)[0]
        yy = c + a * np.sin(th)
        diff = s2 - _s_of(yy, yg, dr, S)
        if np.any(diff <= 0):
            raise ParameterError(
                f"equivalent conicity by integration: Δr gives no kinematic oscillation of "
                f"amplitude {1e3 * a:.4g} mm (S(y) not above its turning-point value inside)"
            )
        H = float(np.sum(wt * a * np.cos(th) / np.sqrt(diff)))
        out[i] = (np.pi / H) ** 2
    return out.reshape(amp.shape)[()]


def equivalent_conicity_3mm(
    table: ContactTable, *, gauge: float = 0.0, method: str = "integration"
) -> float:
    """Equivalent conicity at 3 mm amplitude, the value EN 14363 / UK practice quote.

    Parameters
    ----------
    table : ContactTable
        The contact table (``y_max`` >= 3 mm).
    gauge : float
        Gauge variation [m].
    method : {"integration", "regression"}
        As in :func:`equivalent_conicity`.

    Returns
    -------
    float
        ``lambda_e(3 mm)`` [-].
    """
    return float(equivalent_conicity(table, 3e-3, gauge=gauge, method=method))
