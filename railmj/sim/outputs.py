"""What a run measures, defined once for the time domain and the linear analysis.

:class:`OutputModel` turns a vehicle's state (positions, velocities, the accelerations
of its bodies) and the track under it into named signals:

* at every measurement point ``P``: ``a_y_track@P`` (lateral acceleration relative to
  the reference track frame, ``lin + ang x r``), ``a_y@P`` (a body-fixed lateral
  accelerometer: ``a_y_track + V² kappa_c - g cbar + g phi``, the last term from the
  body's roll) and ``a_z@P`` (vertical, the constant g left out);
* every coordinate by its joint name, in its body's own track frame;
* per wheel ``w``: creepages ``xi_x@w``, ``xi_y@w``, creep forces of the rail on the
  wheel ``Fx@w``, ``Fy@w``, the lateral force of the wheel on the rail ``Y@w``, the
  vertical wheel load ``Q@w`` and ``tgamma@w``; per wheelset ``sumY@<name>`` (the
  track-shift force); with real-profile contact also the tread and flange contacts'
  forces ``Y_tread@w``, ``Y_flange@w``, ``Q_tread@w``, ``Q_flange@w`` and the tread's
  contact angle ``gamma_tread@w``.

The time domain evaluates it on the recorded samples; :mod:`railmj.analysis.linear` takes its
central differences to build the output matrices, so both use the same definitions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railmj.core.constants import GRAVITY
from railmj.core.errors import ParameterError
from railmj.sim.native import contact_forces

__all__ = ["OutputModel", "TrackAt"]


@dataclass
class TrackAt:
    """The track under the vehicle at ``n`` samples (arrays of shape (n, nbody) per
    body, (n, nws) per wheelset, (n,) for the carbody)."""

    v: np.ndarray  # (n, nbody) versine of each body's own frame [m]
    h: np.ndarray  # (n, nbody) heading [rad]
    vd: np.ndarray
    hd: np.ndarray
    ya: np.ndarray  # (n, nws) alignment [m]
    curv: np.ndarray  # (n, nws) curvature at each wheelset [1/m]
    zw: np.ndarray  # (n, nws) prescribed vertical displacement [m]
    phiw: np.ndarray  # (n, nws) prescribed roll [rad]
    zw_dot: np.ndarray
    phiw_dot: np.ndarray
    curv_c: np.ndarray  # (n,) curvature at the carbody centre [1/m]
    cbar: np.ndarray  # (n,) roll reference (averaged cant) [rad]

    @classmethod
    def zeros(cls, n: int, nbody: int, nws: int) -> TrackAt:
        zb, zw, zc = np.zeros((n, nbody)), np.zeros((n, nws)), np.zeros(n)
        return cls(zb, zb, zb, zb, zw, zw, zw, zw, zw, zw, zc, zc)

    @classmethod
    def from_table(cls, veh, tab, idx) -> TrackAt:
        from railmj.sim.forces import wheel_inputs

        wi = tab.wheel_index
        zw, phiw, zw_dot, phiw_dot = wheel_inputs(veh, tab, idx)
        return cls(
            tab.v[idx], tab.h[idx], tab.vd[idx], tab.hd[idx], tab.ya[idx], tab.curv[idx][:, wi],
            zw, phiw, zw_dot, phiw_dot, _carbody_curv(veh, tab, idx), tab.cbar[idx],
        )  # fmt: skip


def _carbody_curv(veh, tab, idx) -> np.ndarray:
    b = list(veh.bodies).index("carbody")
    return tab.curv[idx][:, b]


#: per-wheel signals of the profile contact: the tread and flange contacts' lateral (Y)
#: and vertical (Q) forces on the rail, and the tread contact's angle [rad]
_POINT_SIGNALS = ("Y_tread", "Y_flange", "Q_tread", "Q_flange", "gamma_tread")


def _point_signal(name: str, wq: dict) -> np.ndarray:
    slot = 0 if name.endswith("tread") else 1
    key = {"Y": "Y_point", "Q": "Q_point", "g": "gamma_point"}[name[0]]
    return wq[key][..., slot]


class OutputModel:
    """Named signals of a vehicle (see the module docstring)."""

    def __init__(self, veh):
        self.veh = veh
        self.bodies = list(veh.bodies.values())
        self.body_index = {b.name: i for i, b in enumerate(self.bodies)}
        self.box_index = {id(pe): k for k, pe in enumerate(veh._prescribed)}
        self.profiles = veh.contact_kind == "profiles"
        self._point_names = set(self.point_names())
        self._joint_names = set(veh.vehicle_joints)
        self._wheel_names = set(self.wheel_names()) | {f"tgamma@{w}" for w in veh.wheel_names}
        self._names = self._point_names | self._joint_names | self._wheel_names

    # -- names ----------------------------------------------------------------------

    def point_names(self) -> list[str]:
        return [f"{q}@{p}" for p in self.veh.points for q in ("a_y", "a_y_track", "a_z")]

    def wheel_names(self) -> list[str]:
        out = []
        for q in ("xi_x", "xi_y", "Fx", "Fy", "Y", "Q"):
            out += [f"{q}@{w}" for w in self.veh.wheel_names]
        if self.profiles:
            for q in _POINT_SIGNALS:
                out += [f"{q}@{w}" for w in self.veh.wheel_names]
        out += [f"sumY@{ws.name}" for ws in self.veh.wheelsets]
        return out

    def names(self) -> list[str]:
        return self.point_names() + list(self.veh.vehicle_joints) + self.wheel_names()

    # -- evaluation -----------------------------------------------------------------

    def points(self, qpos, body_acc, track: TrackAt) -> dict[str, np.ndarray]:
        """Point signals from the bodies' accelerations ``body_acc[body] = (lin, ang)``
        (each (n, 3), world axes) and positions (for the accelerometer's gravity)."""
        veh = self.veh
        V = veh.speed
        out = {}
        for name, p in veh.points.items():
            body = veh.bodies[p.body]
            lin, ang = body_acc[p.body]
            dx = p.station - body.station
            dh = p.height - body.height
            a_y_track = lin[:, 1] + ang[:, 2] * dx - ang[:, 0] * dh
            a_z = lin[:, 2] + ang[:, 0] * p.lateral - ang[:, 1] * dx
            a_y = a_y_track + (V * V * track.curv_c - GRAVITY * track.cbar)
            if "phi" in body.joints:
                a_y = a_y + GRAVITY * qpos[:, veh.qadr(body.joints["phi"])]
            out[f"a_y@{name}"] = a_y
            out[f"a_y_track@{name}"] = a_y_track
            out[f"a_z@{name}"] = a_z
        return out

    def coordinates(self, qpos, track: TrackAt) -> dict[str, np.ndarray]:
        """Every coordinate in its body's own track frame."""
        veh = self.veh
        out = {}
        for b, body in enumerate(self.bodies):
            for kind, joint in body.joints.items():
                q = qpos[:, veh.qadr(joint)]
                if kind == "y":
                    q = q - track.v[:, b]
                elif kind == "psi":
                    q = q - track.h[:, b]
                out[joint] = q
        return out

    def wheels(self, qpos, qvel, track: TrackAt) -> dict[str, np.ndarray]:
        """Per-wheel quantities, each (n, nwheel) in :attr:`Vehicle.wheel_names` order,
        and ``sumY`` (n, nwheelset)."""
        veh = self.veh
        keys = ("xi_x", "xi_y", "Fx", "Fy", "Y", "tgamma", "Q")
        if self.profiles:
            keys = keys + _POINT_SIGNALS
        cols: dict[str, list] = {k: [] for k in keys}
        sumY = []
        for i, ws in enumerate(veh.wheelsets):
            b = self.body_index[ws.body.name]
            jy, jp = ws.body.joints["y"], ws.body.joints["psi"]
            y = qpos[:, veh.qadr(jy)] - track.v[:, b]
            psi = qpos[:, veh.qadr(jp)] - track.h[:, b]
            ydot = qvel[:, veh.dof(jy)] - track.vd[:, b]
            psidot = qvel[:, veh.dof(jp)] - track.hd[:, b]
            args = (y, psi, ydot, psidot, track.ya[:, i], track.curv[:, i])
            if self.profiles:
                dW, dM = self._box_dynamic(i, ws, qpos, qvel, track)
                yr, kap = y - track.ya[:, i], track.curv[:, i]
                c = contact_forces(ws.contact, yr, psi, ydot, psidot, kap, dW, dM)
                wq = ws.contact.wheel_quantities(*args, dW, dM, contact=c)
                for k in _POINT_SIGNALS:
                    cols[k].append(_point_signal(k, wq))
            else:
                wq = ws.contact.wheel_quantities(*args)
            for k in ("xi_x", "xi_y", "Fx", "Fy", "Y", "tgamma"):
                cols[k].append(wq[k])
            sy = wq["Y"][:, 0] + wq["Y"][:, 1]
            sumY.append(sy)
            if self.profiles:
                cols["Q"].append(wq["Q"])
            else:
                cols["Q"].append(self._wheel_loads(i, ws, qpos, qvel, track, sy))
        out = {k: np.concatenate(v, axis=1) for k, v in cols.items()}
        out["sumY"] = np.column_stack(sumY)
        return out

    def _box_dynamic(self, i, ws, qpos, qvel, track: TrackAt):
        """The wheelset's vertical load and roll moment beyond the static ones from its
        primary suspension's dynamic forces ``(dW, dM)``, each (n,) [N], [N m]."""
        veh = self.veh
        dW = np.zeros(qpos.shape[0])
        dM = np.zeros(qpos.shape[0])
        for pe in ws.boxes:
            w = track.zw[:, i] + pe.side * pe.arm * track.phiw[:, i]
            wd = track.zw_dot[:, i] + pe.side * pe.arm * track.phiw_dot[:, i]
            u = sum(c * qpos[:, veh.qadr(j)] for j, c in pe.terminal.items()) - w
            ud = sum(c * qvel[:, veh.dof(j)] for j, c in pe.terminal.items()) - wd
            F = -(pe.stiffness * u + pe.damping * ud)
            dW = dW + F
            dM = dM + pe.side * pe.arm * F
        return dW, dM

    def _wheel_loads(self, i, ws, qpos, qvel, track: TrackAt, sumY) -> np.ndarray:
        """Q_L, Q_R (n, 2): the wheelset's weight and its suspension's vertical forces,
        split by their moments and the lateral forces' load transfer
        (``Q_L - Q_R = (sum(side arm F) + r0 sumY) / e``)."""
        veh = self.veh
        e = ws.contact.half_gauge
        transfer = ws.contact.rolling_radius * sumY / e
        if not ws.boxes:
            N = ws.contact.normal_load
            return np.column_stack([N + 0.5 * transfer, N - 0.5 * transfer])
        static_f = veh.static_box_forces()  # cached by the vehicle for its values
        dW, dM = self._box_dynamic(i, ws, qpos, qvel, track)
        idx = [self.box_index[id(pe)] for pe in ws.boxes]
        total = ws.body.mass * GRAVITY + static_f[idx].sum() + dW
        moment = sum(pe.side * pe.arm * static_f[k] for pe, k in zip(ws.boxes, idx, strict=True))
        diff = (moment + dM) / e + transfer
        return np.column_stack([0.5 * (total + diff), 0.5 * (total - diff)])

    def check_name(self, name: str) -> str:
        """``name`` if it is a signal of this vehicle, else a ParameterError listing them."""
        if name not in self._names:
            raise ParameterError(
                f"unknown signal {name!r} of the {self.veh.kind} vehicle; its signals: "
                f"{', '.join(self.names())}"
            )
        return name

    def evaluate(self, qpos, qvel, body_acc, track: TrackAt, names=None) -> dict[str, np.ndarray]:
        """The named signals, each (n,): all of them, or at least those in ``names``
        (only the groups that hold them are computed)."""
        want = self._names if names is None else set(names)
        out = {}
        if want & self._point_names:
            out.update(self.points(qpos, body_acc, track))
        if want & self._joint_names:
            out.update(self.coordinates(qpos, track))
        if not want & self._wheel_names:
            return out
        w = self.wheels(qpos, qvel, track)
        for k in ("xi_x", "xi_y", "Fx", "Fy", "Y", "Q", "tgamma") + (
            _POINT_SIGNALS if self.profiles else ()
        ):
            for j, name in enumerate(self.veh.wheel_names):
                out[f"{k}@{name}"] = w[k][:, j]
        for j, ws in enumerate(self.veh.wheelsets):
            out[f"sumY@{ws.name}"] = w["sumY"][:, j]
        return out
