"""The two-axle vehicle of ``shared/reference/vehicles.md`` §C: data file plus builder.

Coordinates are track-following: ``y1, psi1, y2, psi2, yc, psic`` relative to the track
frame at each body's own station (front wheelset 1 at ``+lwx``, rear 2 at ``-lwx``,
positive y to the left, positive yaw nose-left, curvature positive for a left curve).

Curves and the suspension
-------------------------
The track frames under the two wheelsets are turned (heading ``h_i``) and offset
(versine ``v_i``) from the frame at the carbody centre. The MuJoCo joints of a
wheelset therefore measure ``y_i' = y_i + v_i(t)`` and ``psi_i' = psi_i + h_i(t)`` —
the wheelset in the carbody-centre frame — so every suspension network acts on a plain
joint difference and needs no time-varying offset, whatever its topology. The
wheel–rail callback converts back to the wheelset's own frame and applies the
inertial correction ``m v_i''(t)``, ``I h_i''(t)`` that the change of coordinates
introduces. For a steady curve ``h_i = ±lwx/R`` and ``v_i = lwx²/(2R)``.

Sign conventions and two corrections to the reference
-----------------------------------------------------
With y left and R > 0 a left curve, the curving loads act outwards:
``-m (V²/R - g θ)`` on each body and a creep yaw moment ``-2 f11 lwy²/R`` on each
wheelset (§C prints them with + signs, which is consistent only for R > 0 to the
right; the independent reference in ``tests/analytic`` reached the same conclusion).
The per-wheel creepages follow from §C's equations of motion, which fix two signs that
§C's creepage formulas print differently: ``ξx = ∓(lwy ψ̇/V + λ y/r0 + lwy/R)`` (left
wheel upper sign; §C has ``-λ y``), and the lateral wheel–rail force is
``f22 ξy - f23 φ`` with ``φ = ε y/(r0 lwy)`` (§C has ``+f23 φ``, which contradicts the
spin term in its own gravitational-stiffness expression). In steady curving the first
changes nothing (ψ̇ = 0); the second changes Tγ by a few percent.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from railmj.config import check_keys, deep_merge, load_toml
from railmj.contact import JohnsonVermeulen, LinearCreep, seed_creep_coefficients
from railmj.errors import ConfigError, ModelError, ParameterError, check_finite, check_positive
from railmj.layouts import LAYOUTS, layout
from railmj.models.two_mass import integrator_enum
from railmj.paths import mjcf_path
from railmj.realise import BoundNetwork, InerterCoupling, add_network

__all__ = [
    "GRAVITY",
    "TwoAxleVehicle",
    "WheelRailModel",
    "default_vehicle_file",
    "load_vehicle_params",
]

GRAVITY = 9.81  # m/s^2 (vehicles.md §C)

_ALLOWED = {
    "name": None,
    "model": None,
    "carbody": {"mass": None, "yaw_inertia": None},
    "wheelset": {"mass": None, "yaw_inertia": None},
    "geometry": {
        "semi_wheelbase": None,
        "half_gauge": None,
        "long_semi_spacing": None,
        "rolling_radius": None,
    },
    "contact": {
        "conicity": None,
        "base_cone_angle": None,
        "contact_angle_constant": None,
        "normal_load": None,
        "youngs_modulus": None,
        "poisson_ratio": None,
        "C11": None,
        "C22": None,
        "C23": None,
        "creep": None,
        "law": None,
        "mu": None,
    },
    "suspension": {"lateral": None, "longitudinal": None},
    "inerter": {"radius": None, "end_stiffness": None, "end_damping": None, "end_inertance": None},
}
_UNITS = {
    "carbody.mass": "kg",
    "carbody.yaw_inertia": "kg m^2",
    "wheelset.mass": "kg",
    "wheelset.yaw_inertia": "kg m^2",
    "geometry.semi_wheelbase": "m",
    "geometry.half_gauge": "m",
    "geometry.long_semi_spacing": "m",
    "geometry.rolling_radius": "m",
    "contact.normal_load": "N",
    "contact.youngs_modulus": "Pa",
    "contact.base_cone_angle": "-",
    "contact.contact_angle_constant": "-",
    "contact.C11": "-",
    "contact.C22": "-",
    "contact.C23": "-",
}


def default_vehicle_file() -> Path:
    """The shipped vehicle data file (``mjcf/two_axle/vehicle.toml``)."""
    return mjcf_path("two_axle", "vehicle.toml")


def allowed_vehicle_keys() -> dict:
    """Nested dict of the keys a vehicle table may contain (suspension keys are free:
    they are checked against the layout)."""
    from railmj.config import ANY

    out = {k: (ANY if v is None else {kk: ANY for kk in v}) for k, v in _ALLOWED.items()}
    out["suspension"] = {"lateral": ANY, "longitudinal": ANY}
    return out


def load_vehicle_params(file: str | Path | None = None, overrides: Mapping | None = None) -> dict:
    """Vehicle parameters from a data file (default: the shipped one) plus overrides.

    Every value is checked: positive masses and lengths, conicity in (0, 1), known creep
    options; errors name the key, the value and the unit.
    """
    path = Path(file) if file is not None else default_vehicle_file()
    params = load_toml(path)
    params["_dir"] = str(path.parent.resolve())
    if overrides:
        check_keys(overrides, {**_ALLOWED, "file": None}, "vehicle.")
        params = deep_merge(params, {k: v for k, v in overrides.items() if k != "file"})
        # a new layout keeps the file's values of the elements it shares and drops the
        # rest (Ly1's c carries over to Ly2; a generic network does not inherit Ky)
        for side, sus in overrides.get("suspension", {}).items():
            new = sus.get("layout") if isinstance(sus, Mapping) else None
            if new in LAYOUTS:
                keep = set(LAYOUTS[new].topology.params()) | {"layout"}
                merged = params["suspension"][side]
                params["suspension"][side] = {k: v for k, v in merged.items() if k in keep}
    check_keys({k: v for k, v in params.items() if k != "_dir"}, _ALLOWED, "vehicle.")
    for key, unit in _UNITS.items():
        sect, name = key.split(".")
        try:
            v = params[sect][name]
        except KeyError:
            raise ConfigError(f"vehicle.{key} [{unit}] is missing from {str(path)!r}") from None
        if unit == "-" and name in ("base_cone_angle",):
            check_finite(f"vehicle.{key}", v, unit)
        else:
            check_positive(f"vehicle.{key}", v, unit)
    lam = params["contact"]["conicity"]
    check_finite("vehicle.contact.conicity", lam, "-")
    if not 0.0 < float(lam) < 1.0:
        raise ParameterError(f"vehicle.contact.conicity must be in (0, 1) [-], got {lam}")
    nu = check_finite("vehicle.contact.poisson_ratio", params["contact"]["poisson_ratio"], "-")
    if not 0.0 <= nu < 0.5:
        raise ParameterError(f"vehicle.contact.poisson_ratio must be in [0, 0.5) [-], got {nu}")
    creep = params["contact"].get("creep", "full")
    if creep not in ("full", "half"):
        raise ConfigError(f"vehicle.contact.creep must be 'full' or 'half', got {creep!r}")
    law = params["contact"].get("law", "linear")
    if law not in ("linear", "johnson-vermeulen"):
        raise ConfigError(
            f"vehicle.contact.law must be 'linear' or 'johnson-vermeulen', got {law!r}"
        )
    if law == "johnson-vermeulen":
        mu = check_finite("vehicle.contact.mu", params["contact"].get("mu", 0.6), "-")
        if not 0 < mu <= 1.5:
            raise ParameterError(f"vehicle.contact.mu must be in (0, 1.5] [-], got {mu}")
    for side, prefix in (("lateral", "Ly"), ("longitudinal", "Lx")):
        sus = params.get("suspension", {}).get(side)
        if not isinstance(sus, Mapping) or "layout" not in sus:
            raise ConfigError(f"vehicle.suspension.{side} needs a 'layout' ({prefix}...)")
        name = sus["layout"]
        if name not in LAYOUTS:
            # any network layout may be used (the generic GN1/GN2 for searches, say);
            # the named ones for this position are listed first
            known = [n for n in LAYOUTS if n.startswith(prefix)] + [
                n for n in LAYOUTS if not n.startswith(prefix)
            ]
            raise ConfigError(
                f"vehicle.suspension.{side}.layout must be one of {known}, got {name!r}"
            )
    return params


def _network(params: Mapping, side: str):
    sus = dict(params["suspension"][side])
    name = sus.pop("layout")
    return layout(name, **{k: float(v) for k, v in sus.items()})


@dataclass
class WheelRailModel:
    """Linear-conicity wheel–rail forces of the seed model (vehicles.md §C).

    ``forces`` works on arrays of shape ``(..., nws)``; it is the single definition used
    both inside the simulation callback and in post-processing (creepages, Tγ).
    """

    speed: float
    f11: float
    f22: float
    f23: float
    conicity: float
    epsilon: float
    half_gauge: float
    rolling_radius: float
    normal_load: float
    law: str = "linear"
    mu: float = 0.6
    _jv: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.law == "johnson-vermeulen":
            self._jv = JohnsonVermeulen(LinearCreep(self.f11, self.f22, self.f23), self.mu)

    @property
    def grav_stiffness(self) -> float:
        """Pure gravitational stiffness per wheelset ``2 ε N / lwy`` [N/m]."""
        return 2.0 * self.epsilon * self.normal_load / self.half_gauge

    def creepages(self, y, psi, ydot, psidot, curvature):
        """Per-wheel creepages: ``xi_x`` (..., nws, 2) [L, R], ``xi_y`` and ``phi``
        (..., nws) (the same on both wheels in this linear-geometry model)."""
        V, e, r0 = self.speed, self.half_gauge, self.rolling_radius
        a = e * psidot / V + self.conicity * y / r0 + e * curvature
        xi_x = np.stack([-a, a], axis=-1)
        xi_y = ydot / V - psi
        phi = self.epsilon * y / (r0 * e)
        return xi_x, xi_y, phi

    def wheel_forces(self, xi_x, xi_y, phi):
        """Per-wheel creep forces the wheels exert on the rails (§C form), (..., nws, 2).

        ``Fx = f11 ξx``, ``Fy = f22 ξy - f23 φ`` in the linear range (see the module
        docstring for the spin sign); Johnson–Vermeulen saturates the resultant.
        """
        xy = np.broadcast_to(xi_y[..., None], xi_x.shape)
        ph = np.broadcast_to(phi[..., None], xi_x.shape)
        if self._jv is None:
            return self.f11 * xi_x, self.f22 * xy - self.f23 * ph
        Fx, Fy, _ = self._jv.forces(xi_x, xy, -ph, self.normal_load)
        return Fx, Fy

    def wheelset_forces(self, y, psi, ydot, psidot, yt, curvature):
        """Lateral force [N] and yaw moment [N m] on each wheelset from the rails.

        ``y``, ``psi``: wheelset displacement and yaw relative to its own track frame;
        ``yt``: lateral track irregularity under it; ``curvature`` [1/m].
        """
        yr = y - yt
        xi_x, xi_y, phi = self.creepages(yr, psi, ydot, psidot, curvature)
        Fx, Fy = self.wheel_forces(xi_x, xi_y, phi)
        lateral = -(Fy[..., 0] + Fy[..., 1]) - self.grav_stiffness * yr
        yaw = self.half_gauge * (Fx[..., 0] - Fx[..., 1])
        return lateral, yaw

    def tgamma(self, y, psi, ydot, psidot, yt, curvature):
        """Tγ = |Fx ξx| + |Fy ξy| [N] per wheel, shape (..., nws, 2)."""
        xi_x, xi_y, phi = self.creepages(y - yt, psi, ydot, psidot, curvature)
        Fx, Fy = self.wheel_forces(xi_x, xi_y, phi)
        return np.abs(Fx * xi_x) + np.abs(Fy * xi_y[..., None])


WHEELSETS = ("1", "2")
WHEEL_NAMES = ("front_left", "front_right", "rear_left", "rear_right")


class TwoAxleVehicle:
    """Build the two-axle vehicle model from its parameters.

    Parameters
    ----------
    params : dict
        From :func:`load_vehicle_params`.
    speed : float
        Forward speed V [m/s] (the creep coefficients divide by it).
    timestep : float
        Integrator time step [s].
    integrator : str
        ``"rk4"`` (default), ``"implicitfast"``, ...
    """

    def __init__(self, params: Mapping, speed: float, timestep: float, integrator: str = "rk4"):
        self.params = params
        self.speed = check_positive("speed", speed, "m/s")
        g = params["geometry"]
        c = params["contact"]
        self.lwx = float(g["semi_wheelbase"])
        self.lwy = float(g["half_gauge"])
        self.lx = float(g["long_semi_spacing"])
        self.r0 = float(g["rolling_radius"])
        self.mw = float(params["wheelset"]["mass"])
        self.Iw = float(params["wheelset"]["yaw_inertia"])
        self.mv = float(params["carbody"]["mass"])
        self.Iv = float(params["carbody"]["yaw_inertia"])
        f11, f22, f23 = seed_creep_coefficients(
            float(c["normal_load"]),
            self.r0,
            E=float(c["youngs_modulus"]),
            nu=float(c["poisson_ratio"]),
            C11=float(c["C11"]),
            C22=float(c["C22"]),
            C23=float(c["C23"]),
        )
        scale = 0.5 if c.get("creep", "full") == "half" else 1.0
        self.wheelrail = WheelRailModel(
            speed=self.speed,
            f11=scale * f11,
            f22=scale * f22,
            f23=scale * f23,
            conicity=float(c["conicity"]),
            epsilon=float(c["contact_angle_constant"])
            * (float(c["conicity"]) - float(c["base_cone_angle"])),
            half_gauge=self.lwy,
            rolling_radius=self.r0,
            normal_load=float(c["normal_load"]),
            law=c.get("law", "linear"),
            mu=float(c.get("mu", 0.6)),
        )
        self.lateral_network = _network(params, "lateral")
        self.longitudinal_network = _network(params, "longitudinal")
        self.spec = self._build_spec(timestep, integrator)
        try:
            self.model = self.spec.compile()
        except ValueError as exc:  # pragma: no cover - shipped model compiles
            raise ModelError(f"two-axle model does not compile: {exc}") from None
        self.networks: list[BoundNetwork] = [h.bind(self.model) for h in self._handles]
        m = self.model
        jid = {n: m.joint(n).id for n in ("y1", "psi1", "y2", "psi2", "yc", "psic")}
        self.qadr = {n: int(m.jnt_qposadr[j]) for n, j in jid.items()}
        self.vadr = {n: int(m.jnt_dofadr[j]) for n, j in jid.items()}
        self.y_dof = np.array([self.vadr["y1"], self.vadr["y2"]])
        self.psi_dof = np.array([self.vadr["psi1"], self.vadr["psi2"]])
        self.y_q = np.array([self.qadr["y1"], self.qadr["y2"]])
        self.psi_q = np.array([self.qadr["psi1"], self.qadr["psi2"]])
        self.station = np.array([self.lwx, -self.lwx])  # longitudinal stations [m]
        self.acc_sensor = m.sensor("carbody_acc").id

    def _build_spec(self, timestep: float, integrator: str) -> mujoco.MjSpec:
        p = self.params
        model_file = Path(p.get("_dir", ".")) / p.get("model", "vehicle.xml")
        if not model_file.is_file():
            model_file = mjcf_path("two_axle", "vehicle.xml")
        spec = mujoco.MjSpec.from_file(str(model_file))
        spec.option.timestep = check_positive("timestep", timestep, "s")
        spec.option.integrator = integrator_enum(integrator)
        spec.option.gravity = [0.0, 0.0, 0.0]  # gravity acts through the contact model
        for body, mass, izz in (
            ("carbody", self.mv, self.Iv),
            ("wheelset1", self.mw, self.Iw),
            ("wheelset2", self.mw, self.Iw),
        ):
            b = spec.body(body)
            b.mass = mass
            b.inertia = [izz, izz, izz]
        spec.body("wheelset1").pos = [self.lwx, 0.0, self.r0]
        spec.body("wheelset2").pos = [-self.lwx, 0.0, self.r0]
        inert = p.get("inerter", {})
        coupling = InerterCoupling(
            end_stiffness=inert.get("end_stiffness"),
            end_damping=float(inert.get("end_damping", 0.0)),
            end_inertance=inert.get("end_inertance"),
            radius=float(inert.get("radius", 0.1)),
        )
        self._handles = []
        for i, sign in zip(WHEELSETS, (1.0, -1.0), strict=True):
            for side, ysign in (("left", 1.0), ("right", -1.0)):
                box_pos = (sign * self.lwx, ysign * self.lx, 1.0)
                # lateral: carbody point above the wheelset minus the wheelset
                self._handles.append(
                    add_network(
                        spec,
                        self.lateral_network,
                        ({"yc": 1.0, "psic": sign * self.lwx}, {f"y{i}": 1.0}),
                        f"ly{i}{side[0]}",
                        coupling=coupling,
                        flywheel_pos=box_pos,
                    )
                )
                # longitudinal at lateral offset +-lx: extension -+lx (psic - psi_i)
                self._handles.append(
                    add_network(
                        spec,
                        self.longitudinal_network,
                        ({"psic": -ysign * self.lx}, {f"psi{i}": -ysign * self.lx}),
                        f"lx{i}{side[0]}",
                        coupling=coupling,
                        flywheel_pos=(box_pos[0], box_pos[1], 0.8),
                    )
                )
        return spec

    # -- network values ----------------------------------------------------------

    def set_suspension(self, side: str, **values: float) -> None:
        """Change the lateral or longitudinal network values in the compiled model
        (no rebuild; raises NetworkError if the change alters the network's topology)."""
        prefix = {"lateral": "ly", "longitudinal": "lx"}[side]
        for n in self.networks:
            if n.name.startswith(prefix):
                n.set_values(**values)
        attr = f"{side}_network"
        setattr(self, attr, getattr(self, attr).with_values(**values))
        self.params["suspension"][side].update(values)

    def set_speed(self, speed: float) -> None:
        """Change the forward speed [m/s]: only the wheel-rail model depends on it."""
        from dataclasses import replace

        self.speed = check_positive("speed", speed, "m/s")
        self.wheelrail = replace(self.wheelrail, speed=self.speed)

    def creep_time_constant(self) -> float:
        """Fastest creep decay rate [1/s] (lateral or yaw creep damping over inertia)."""
        wr = self.wheelrail
        lat = 2.0 * wr.f22 / (self.speed * self.mw)
        yaw = 2.0 * wr.f11 * self.lwy**2 / (self.speed * self.Iw)
        return max(lat, yaw)

    def network_rate(self) -> float:
        """Fastest first-order rate [1/s] of the spring–damper pairs (k/c)."""
        rates = [0.0]
        for n in self.networks:
            for rec in n.handle.maxwells:
                k, c = rec.element.value(n.values), rec.element.damper_value(n.values)
                rates.append(k / c)
        return max(rates)

    def has_light_nodes(self) -> bool:
        return any(n.handle.node_bodies for n in self.networks)


def choose_timestep(speed: float, params: Mapping, dt_max: float = 2e-3) -> tuple[float, str]:
    """Integrator and time step from the creep and network time constants.

    RK4 integrates the callback forces at each stage (fourth order); its real-axis
    stability limit is ``|λ| dt < 2.785``. railmj keeps ``|λ| dt <= 1`` for the
    fastest first-order rate (creep damping ``2 f22 / (V mw)``, ``2 f11 lwy² / (V Iw)``,
    spring–damper pairs ``k/c``), which also keeps RK4's error on that mode below
    1e-2 per step, and never exceeds ``dt_max`` (2 ms: 25 steps per period at 20 Hz).
    At 31 m/s the creep rate is 583 1/s and dt = 1.7 ms; at 5 m/s, 0.28 ms.
    Networks with light internal nodes (only generic networks have them) use
    ``implicitfast`` with dt <= 0.25 ms (first-order, ~1 % RMS error, measured).
    """
    probe = TwoAxleVehicle(params, speed, 1e-3)
    rate = max(probe.creep_time_constant(), probe.network_rate())
    if probe.has_light_nodes():
        return min(2.5e-4, 1.0 / rate), "implicitfast"
    dt = min(dt_max, 1.0 / rate)
    # round down to a 3-significant-figure value so run lengths are tidy
    exp = math.floor(math.log10(dt))
    dt = math.floor(dt / 10 ** (exp - 2)) * 10 ** (exp - 2)
    return dt, "rk4"
