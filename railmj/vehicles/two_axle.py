"""The two-axle vehicle in the lateral–yaw plane: data file plus builder.

Coordinates ``y1, psi1, y2, psi2, yc, psic`` (front wheelset 1 at ``+lwx``, rear 2 at
``-lwx``), track-following; the model, its sign conventions and the two corrections
railmj made to its source are in ``docs/two_axle.md``. At each of the four axle boxes
a lateral network (site ``lateral``, default ``Ly1``) joins the wheelset to the
carbody point above it and a longitudinal network (site ``longitudinal``, default
``Lx1``) acts at lateral offset ``±lx`` on the relative yaw.
"""

from __future__ import annotations

import mujoco

from railmj.contact.coefficients import seed_creep_coefficients
from railmj.contact.linear_wheelset import LinearWheelset
from railmj.core.constants import MU
from railmj.core.schema import Num
from railmj.vehicles.base import Body, SiteSpec, Vehicle, Wheelset, physical, vehicle_schema

__all__ = ["TwoAxleVehicle"]


class TwoAxleVehicle(Vehicle):
    """The two-axle vehicle (``vehicle.name = "two-axle"``); see the module docstring."""

    kind = "two-axle"
    folder = "two_axle"
    SITES = (
        SiteSpec("lateral", "lateral network per axle box, wheelset to carbody"),
        SiteSpec("longitudinal", "longitudinal network per axle box, at +-lx"),
    )
    RIDE_POINTS = ("cog",)
    WHEEL_NAMES = ("front_left", "front_right", "rear_left", "rear_right")

    #: the parameter table of ``vehicle.toml`` (suspension and points checked apart)
    SCHEMA = vehicle_schema(
        {
            "carbody": {"mass": physical("kg"), "yaw_inertia": physical("kg m^2")},
            "wheelset": {"mass": physical("kg"), "yaw_inertia": physical("kg m^2")},
            "geometry": {
                "semi_wheelbase": physical("m"),
                "half_gauge": physical("m"),
                "long_semi_spacing": physical("m"),
                "rolling_radius": physical("m"),
                "carbody_height": physical("m", default=1.6),
            },
        },
        {
            "youngs_modulus": physical("Pa"),
            "poisson_ratio": Num("-", lo=0.0, hi=0.5, hi_open=True),
            "C11": physical("-"),
            "C22": physical("-"),
            "C23": physical("-"),
        },
        MU,
        {},
    )

    @property
    def lwx(self) -> float:
        return float(self.params["geometry"]["semi_wheelbase"])

    @property
    def lwy(self) -> float:
        return float(self.params["geometry"]["half_gauge"])

    @property
    def lx(self) -> float:
        return float(self.params["geometry"]["long_semi_spacing"])

    @property
    def r0(self) -> float:
        return float(self.params["geometry"]["rolling_radius"])

    def _build_bodies(self, spec: mujoco.MjSpec) -> list[Body]:
        p = self.params
        mv, Iv = float(p["carbody"]["mass"]), float(p["carbody"]["yaw_inertia"])
        mw, Iw = float(p["wheelset"]["mass"]), float(p["wheelset"]["yaw_inertia"])
        hc = float(p["geometry"]["carbody_height"])
        spec.body("carbody").pos = [0.0, 0.0, hc]
        spec.body("wheelset1").pos = [self.lwx, 0.0, self.r0]
        spec.body("wheelset2").pos = [-self.lwx, 0.0, self.r0]
        # the bodies turn about z only: one inertia value is all the model uses
        return [
            Body("carbody", 0.0, hc, mv, (Iv, Iv, Iv), {"y": "yc", "psi": "psic"}, self.lwx),
            Body(
                "wheelset1", self.lwx, self.r0, mw, (Iw,) * 3, {"y": "y1", "psi": "psi1"}, self.lwy
            ),
            Body(
                "wheelset2", -self.lwx, self.r0, mw, (Iw,) * 3, {"y": "y2", "psi": "psi2"}, self.lwy
            ),
        ]

    def _build_suspension(self, spec: mujoco.MjSpec) -> None:
        lwx, lx = self.lwx, self.lx
        for i, sign in (("1", 1.0), ("2", -1.0)):
            for side, ysign in (("l", 1.0), ("r", -1.0)):
                box = (sign * lwx, ysign * lx, 1.0)
                # lateral: carbody point above the wheelset minus the wheelset
                self._add(
                    spec,
                    "lateral",
                    f"ly{i}{side}",
                    ({"yc": 1.0, "psic": sign * lwx}, {f"y{i}": 1.0}),
                    pos=box,
                )
                # longitudinal at lateral offset +-lx: extension -+lx (psic - psi_i)
                self._add(
                    spec,
                    "longitudinal",
                    f"lx{i}{side}",
                    ({"psic": -ysign * lx}, {f"psi{i}": -ysign * lx}),
                    pos=(box[0], box[1], 0.8),
                )

    @property
    def nominal_radius(self) -> float:
        return self.r0

    def linear_contact(self) -> LinearWheelset:
        c = self.params["contact"]
        f11, f22, f23 = seed_creep_coefficients(
            float(c["normal_load"]),
            self.r0,
            E=float(c["youngs_modulus"]),
            nu=float(c["poisson_ratio"]),
            C11=float(c["C11"]),
            C22=float(c["C22"]),
            C23=float(c["C23"]),
        )
        scale = 0.5 if c["creep"] == "half" else 1.0
        lam = float(c["conicity"])
        return LinearWheelset(
            speed=self.speed,
            f11=scale * f11,
            f22=scale * f22,
            f23=scale * f23,
            conicity=lam,
            epsilon=float(c["contact_angle_constant"]) * (lam - float(c["base_cone_angle"])),
            half_gauge=self.lwy,
            rolling_radius=self.r0,
            normal_load=float(c["normal_load"]),
            law=c["law"],
            mu=float(c["mu"]),
            flange_clearance=float(c["flange_clearance"]),
            flange_stiffness=float(c["flange_stiffness"]),
        )

    def _build_wheelsets(self) -> list[Wheelset]:
        names = self.WHEEL_NAMES
        return [
            Wheelset(0, "1", self.bodies["wheelset1"], names[0:2], self.contact_model()),
            Wheelset(1, "2", self.bodies["wheelset2"], names[2:4], self.contact_model()),
        ]
