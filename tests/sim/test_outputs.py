"""railmj.sim.outputs: the named signals of a known state against their closed forms
(the module docstring and docs/two_axle.md, docs/conventions.md): a rigid-body
acceleration seen at an offset point (``lin + ang x r``), the body-fixed accelerometer
(``+ V² κ_c - g c̄``), coordinates in each body's own track frame, and per wheel the
creepages, creep forces, ``Y`` of the wheel on the rail, ``ΣY`` and the load transfer
``Q_L - Q_R = r0 ΣY / e`` of the two-axle vehicle with linear contact."""

from __future__ import annotations

import numpy as np
import pytest

from railmj.core.constants import GRAVITY
from railmj.core.errors import ParameterError
from railmj.sim.outputs import OutputModel, TrackAt
from railmj.sim.runconfig import resolve_config
from railmj.vehicles import build_vehicle
from tests.reference import two_axle as ref

V = 31.0
N_SAMPLES = 50
#: an extra point on the carbody, off its centre in all three directions [m]
FRONT = {"body": "carbody", "x": 4.0, "y": 0.5, "z": 2.0}


@pytest.fixture(scope="module")
def veh():
    rc = resolve_config({"vehicle": {"points": {"front": FRONT}}})
    return build_vehicle(rc.vehicle, V, 1e-3, "rk4")


@pytest.fixture(scope="module")
def model(veh):
    return OutputModel(veh)


def _track(veh, rng, n=N_SAMPLES):
    tr = TrackAt.zeros(n, len(veh.bodies), len(veh.wheelsets))
    nb, nw = len(veh.bodies), len(veh.wheelsets)
    return TrackAt(
        v=rng.normal(0, 1e-3, (n, nb)), h=rng.normal(0, 1e-4, (n, nb)),
        vd=rng.normal(0, 1e-2, (n, nb)), hd=rng.normal(0, 1e-3, (n, nb)),
        ya=rng.normal(0, 1e-3, (n, nw)), curv=rng.uniform(-1e-3, 1e-3, (n, nw)),
        zw=tr.zw, phiw=tr.phiw, zw_dot=tr.zw_dot, phiw_dot=tr.phiw_dot,
        curv_c=rng.uniform(-1e-3, 1e-3, n), cbar=rng.uniform(-0.1, 0.1, n),
    )  # fmt: skip


def test_names_cover_points_coordinates_and_wheels(veh, model):
    names = model.names()
    assert len(names) == len(set(names))
    for p in ("cog", "front"):
        assert {f"a_y@{p}", f"a_y_track@{p}", f"a_z@{p}"} <= set(names)
    assert set(veh.vehicle_joints) == {"yc", "psic", "y1", "psi1", "y2", "psi2"} <= set(names)
    for w in ("front_left", "front_right", "rear_left", "rear_right"):
        assert {f"{q}@{w}" for q in ("xi_x", "xi_y", "Fx", "Fy", "Y", "Q")} <= set(names)
    assert {"sumY@1", "sumY@2"} <= set(names)  # wheelsets by number, leading first
    assert model.check_name("a_y@front") == "a_y@front"
    with pytest.raises(ParameterError) as info:
        model.check_name("a_y@nowhere")
    assert "'a_y@nowhere'" in str(info.value) and "a_y@cog" in str(info.value)


def test_points_of_a_rigid_body_acceleration(veh, model):
    """A carbody with linear acceleration a and angular acceleration α: at the point
    r from its centre of mass, ``a + α x r`` (no centripetal term: small rates), and the
    accelerometer adds ``V² κ_c - g c̄`` (the carbody does not roll)."""
    rng = np.random.default_rng(1)
    n = N_SAMPLES
    lin, ang = rng.normal(0, 1.0, (n, 3)), rng.normal(0, 0.1, (n, 3))
    body_acc = {name: (np.zeros((n, 3)), np.zeros((n, 3))) for name in veh.bodies}
    body_acc["carbody"] = (lin, ang)
    track = _track(veh, rng)
    qpos = np.zeros((n, veh.model.nq))
    out = model.evaluate(qpos, None, body_acc, track, names=["a_y@front"])
    car = veh.bodies["carbody"]
    r = np.array([FRONT["x"] - car.station, FRONT["y"], FRONT["z"] - car.height])
    a = lin + np.cross(ang, r)
    np.testing.assert_allclose(out["a_y_track@front"], a[:, 1], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(out["a_z@front"], a[:, 2], rtol=1e-13, atol=1e-13)
    a_y = a[:, 1] + V**2 * track.curv_c - GRAVITY * track.cbar
    np.testing.assert_allclose(out["a_y@front"], a_y, rtol=1e-12, atol=1e-12)
    # the centre of gravity sees the centre's acceleration
    np.testing.assert_allclose(out["a_y_track@cog"], lin[:, 1], rtol=1e-13, atol=1e-13)
    assert "y1" not in out  # only the groups asked for


def test_coordinates_of_a_rigid_shift_are_the_shift(veh, model):
    """Every body displaced by a constant c from its own track frame (qpos = v_B + c,
    psi = h_B + β): each coordinate signal is c (β), whatever the frames."""
    rng = np.random.default_rng(2)
    track = _track(veh, rng)
    c, beta = 3e-3, -2e-4
    qpos = np.zeros((N_SAMPLES, veh.model.nq))
    for b, body in enumerate(veh.bodies.values()):
        qpos[:, veh.qadr(body.joints["y"])] = track.v[:, b] + c
        qpos[:, veh.qadr(body.joints["psi"])] = track.h[:, b] + beta
    out = model.evaluate(qpos, None, {}, track, names=veh.vehicle_joints)
    for body in veh.bodies.values():
        np.testing.assert_allclose(out[body.joints["y"]], c, rtol=1e-12)
        np.testing.assert_allclose(out[body.joints["psi"]], beta, rtol=1e-12)


def test_wheel_signals_equal_the_documented_creep_formulas(veh, model):
    """docs/two_axle.md per wheel (left upper sign): ``ξx = ∓(e ψ'/V + λ yr/r0 + e κ)``,
    ``ξy = y'/V - ψ``, ``φ = -ε yr/(r0 e)``, ``Fx = -f11 ξx``, ``Fy = -f22 ξy - f23 φ``,
    ``Tγ = |Fx ξx| + |Fy ξy|``; ``Y`` of the wheel on the rail is minus the creep force
    minus half the normal forces' term ``-(2 ε N/e) yr``; ``ΣY = Y_L + Y_R``; each wheel
    carries ``N ± r0 ΣY/(2e)``."""
    p = ref.vehicle_parameters()
    e, r0, lam, eps, N = p["lwy"], p["r0"], p["lam"], p["eps"], p["N"]
    rng = np.random.default_rng(3)
    track = _track(veh, rng)
    n = N_SAMPLES
    qpos = rng.normal(0, 2e-3, (n, veh.model.nq))
    qvel = rng.normal(0, 2e-2, (n, veh.model.nv))
    zeros = (np.zeros((n, 3)), np.zeros((n, 3)))
    out = model.evaluate(qpos, qvel, dict.fromkeys(veh.bodies, zeros), track)
    names = list(veh.bodies)
    for i, ws in enumerate(veh.wheelsets):
        b = names.index(ws.body.name)
        j = ws.body.joints
        y = qpos[:, veh.qadr(j["y"])] - track.v[:, b]
        psi = qpos[:, veh.qadr(j["psi"])] - track.h[:, b]
        ydot = qvel[:, veh.dof(j["y"])] - track.vd[:, b]
        psidot = qvel[:, veh.dof(j["psi"])] - track.hd[:, b]
        yr = y - track.ya[:, i]
        bracket = e * psidot / V + lam * yr / r0 + e * track.curv[:, i]
        xi_y = ydot / V - psi
        phi = -eps * yr / (r0 * e)
        left, right = ws.wheels
        sum_y = 0.0
        for wheel, sign in ((left, -1.0), (right, 1.0)):
            xi_x = sign * bracket
            fx, fy = -p["f11"] * xi_x, -p["f22"] * xi_y - p["f23"] * phi
            Y = -(fy - eps * N / e * yr)
            np.testing.assert_allclose(out[f"xi_x@{wheel}"], xi_x, rtol=1e-10, atol=1e-15)
            np.testing.assert_allclose(out[f"xi_y@{wheel}"], xi_y, rtol=1e-10, atol=1e-15)
            np.testing.assert_allclose(out[f"Fx@{wheel}"], fx, rtol=1e-10, atol=1e-6)
            np.testing.assert_allclose(out[f"Fy@{wheel}"], fy, rtol=1e-10, atol=1e-6)
            np.testing.assert_allclose(out[f"Y@{wheel}"], Y, rtol=1e-10, atol=1e-6)
            tg = np.abs(fx * xi_x) + np.abs(fy * xi_y)
            np.testing.assert_allclose(out[f"tgamma@{wheel}"], tg, rtol=1e-10, atol=1e-9)
            sum_y = sum_y + Y
        np.testing.assert_allclose(out[f"sumY@{ws.name}"], sum_y, rtol=1e-10, atol=1e-6)
        transfer = r0 * sum_y / (2 * e)
        np.testing.assert_allclose(out[f"Q@{left}"], N + transfer, rtol=1e-12)
        np.testing.assert_allclose(out[f"Q@{right}"], N - transfer, rtol=1e-12)
        assert np.ptp(sum_y) > 1e3  # the state is not at rest
