"""railmj.sim.forces: the generalised forces a run applies, for a given state, against
the formulas of docs/two_axle.md computed here by hand (creep coefficients from the
circular Hertz patch, the linear wheelset forces), the curving loads of the module
docstring, and the three force paths (plain floats, NumPy, C) giving the same bits."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from railmj.core.constants import GRAVITY
from railmj.core.native_plan import WS_TAB
from railmj.sim.forces import force_tables, installed_forces, load_table, straight_force_tables
from railmj.sim.runconfig import resolve_config
from railmj.track.table import TrackTable
from railmj.vehicles import build_vehicle
from tests.reference import two_axle as ref

V = 31.0


def _doc_forces(y, psi, ydot, psidot, ya=0.0, kappa=0.0, half=False):
    """docs/two_axle.md: lateral force and yaw moment of a wheelset, with the
    coefficients of the independent reference model (tests/reference/two_axle.py)."""
    p = ref.vehicle_parameters(half_creep=half)
    f11, f22, e, r0 = p["f11"], p["f22"], p["lwy"], p["r0"]
    yr = y - ya
    lat = -(2 * f22 / V) * ydot + 2 * f22 * psi - p["Kg"] * yr
    yaw = -(2 * f11 * e**2 / V) * psidot - (2 * f11 * p["lam"] * e / r0) * yr
    return lat, yaw - 2 * f11 * e**2 * kappa


def _vehicle(**contact):
    rc = resolve_config({"simulation": {"speed": V}, "vehicle": {"contact": contact}})
    return build_vehicle(rc.vehicle, V, 1e-3, "rk4")


PATHS = ["python", "numpy", pytest.param("native", marks=pytest.mark.native)]

pytestmark = pytest.mark.python_path  # CI runs these again without the C extension


def test_documented_coefficients():
    """The values quoted in docs/two_axle.md follow from its formulas."""
    p = ref.vehicle_parameters()
    assert p["f11"] == pytest.approx(1.291e7, rel=1e-3)
    assert p["f22"] == pytest.approx(1.119e7, rel=1e-3)
    assert p["f23"] == pytest.approx(2.835e4, rel=1e-3)
    assert ref.vehicle_parameters(half_creep=True)["f22"] == pytest.approx(p["f22"] / 2)


def _state(veh, rng):
    """A random state of the wheelsets (and of the rest of the vehicle)."""
    d = mujoco.MjData(veh.model)
    d.qpos[:] = rng.normal(0.0, 1e-3, veh.model.nq)
    d.qvel[:] = rng.normal(0.0, 1e-2, veh.model.nv)
    return d


def _wheelset_coords(veh, d):
    out = []
    for ws in veh.wheelsets:
        j = ws.body.joints
        out.append(
            (
                float(d.qpos[veh.qadr(j["y"])]),
                float(d.qpos[veh.qadr(j["psi"])]),
                float(d.qvel[veh.dof(j["y"])]),
                float(d.qvel[veh.dof(j["psi"])]),
                veh.dof(j["y"]),
                veh.dof(j["psi"]),
            )
        )
    return out


def _applied(veh, ft, d, path):
    d.qfrc_applied[:] = 0.0
    with installed_forces(ft, d, path):
        mujoco.mj_forward(veh.model, d)
    return d.qfrc_applied.copy()


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("creep", ["full", "half"])
def test_wheelset_forces_equal_the_documented_formulas(path, creep):
    """Straight track, no input: each wheelset's lateral force and yaw moment for a
    random state are the linear formulas of docs/two_axle.md (half creep: f11, f22,
    f23 halved); nothing else is loaded."""
    veh = _vehicle(creep=creep)
    ft = straight_force_tables(veh)
    assert ft.linear
    d = _state(veh, np.random.default_rng(7))
    f = _applied(veh, ft, d, path)
    loaded = set()
    for y, psi, ydot, psidot, dy, dp in _wheelset_coords(veh, d):
        lat, yaw = _doc_forces(y, psi, ydot, psidot, half=creep == "half")
        assert f[dy] == pytest.approx(lat, rel=1e-9, abs=1e-6)
        assert f[dp] == pytest.approx(yaw, rel=1e-9, abs=1e-6)
        assert abs(lat) > 1e2 and abs(yaw) > 1e2  # the state is not at rest
        loaded |= {dy, dp}
    others = [i for i in range(veh.model.nv) if i not in loaded]
    assert np.all(f[others] == 0.0)


@pytest.mark.parametrize("path", PATHS)
def test_track_columns_enter_as_the_documented_relative_coordinates(path):
    """With track columns written in (frame offsets v, v', h, h', alignment ya and
    curvature kappa per wheelset), the forces are the formulas of the coordinates
    relative to the frame, ``yr = y - v - ya`` and the creep yaw moment ``-2 f11 e² κ``."""
    veh = _vehicle()
    ft = straight_force_tables(veh)
    rng = np.random.default_rng(3)
    nws = len(veh.wheelsets)
    cols = rng.normal(0.0, 1e-3, (nws, len(WS_TAB)))
    cols[:, 5] = [1 / 800.0, -1 / 1200.0][:nws]  # curvature [1/m]
    ft.ws_tab[0] = cols.ravel()
    d = _state(veh, rng)
    f = _applied(veh, ft, d, path)
    for i, (y, psi, ydot, psidot, dy, dp) in enumerate(_wheelset_coords(veh, d)):
        v, vd, h, hd, ya, kappa = cols[i]
        lat, yaw = _doc_forces(y - v, psi - h, ydot - vd, psidot - hd, ya=ya, kappa=kappa)
        assert f[dy] == pytest.approx(lat, rel=1e-9, abs=1e-6)
        assert f[dp] == pytest.approx(yaw, rel=1e-9, abs=1e-6)


def test_python_numpy_and_native_paths_give_the_same_bits():
    veh = _vehicle()
    ft = straight_force_tables(veh)
    ft.ws_tab[0] = np.random.default_rng(5).normal(0.0, 1e-3, ft.ws_tab.shape[1])
    got = {}
    from railmj.sim import native

    paths = ["python", "numpy"] + (["native"] if native.available() else [])
    for path in paths:
        d = _state(veh, np.random.default_rng(11))
        got[path] = _applied(veh, ft, d, path)
    for path in paths[1:]:
        np.testing.assert_array_equal(got[path], got["python"], err_msg=path)


def _table(veh, track, dt, duration):
    """The track table of a run (as railmj.run.simulate builds it: rearmost wheelset at
    s = 0, roll reference over the wheelbase)."""
    stations = np.array([b.station for b in veh.bodies.values()])
    names = list(veh.bodies)
    wi = np.array([names.index(ws.body.name) for ws in veh.wheelsets])
    span = float(stations[wi].max() - stations[wi].min())
    n = int(math.ceil(duration / dt))
    return TrackTable.build(track, V, stations, wi, -stations.min(), dt, n, span)


@pytest.mark.parametrize("radius", [1000.0, -1000.0])
def test_curving_loads_of_a_steady_curve(radius):
    """load_table on a constant curve (left or right): each body's lateral load is the
    module docstring's ``-m (V² κ - g cant)`` with κ = 1/R and the cant signed as the
    curve (no frame acceleration in the steady part), and no yaw load there."""
    from railmj.track import make_track

    cant = 0.1
    times = [1.0, 1.0, 2.0, 1.0]
    cfg = {"kind": "curve", "radius": radius, "cant": cant, "speed": V, "times": times}
    track = make_track(resolve_config({"track": cfg}).track)
    veh = _vehicle()
    tab = _table(veh, track, 2e-3, 4.0)
    dofs, F = load_table(veh, tab)
    s_in, s_out = V * sum(times[:2]), V * sum(times[:3])  # the steady part [m]
    st = tab.stations
    steady = (tab.s_c + st.min() > s_in + 1.0) & (tab.s_c + st.max() < s_out - 1.0)
    assert steady.sum() > 100
    col = {int(dof): F[:, k] for k, dof in enumerate(dofs)}
    sign = math.copysign(1.0, radius)
    for body in veh.bodies.values():
        j = body.joints
        want = -body.mass * (V**2 / radius - GRAVITY * sign * cant)
        np.testing.assert_allclose(col[veh.dof(j["y"])][steady], want, rtol=1e-9)
        if veh.dof(j["psi"]) in col:
            np.testing.assert_allclose(col[veh.dof(j["psi"])][steady], 0.0, atol=1e-6)
    assert np.all(np.abs(col[veh.dof(veh.wheelsets[0].body.joints["y"])][:10]) < 1e-9)


def test_force_tables_hold_the_track_columns_of_each_wheelset():
    """force_tables writes each wheelset's [v, v', h, h', ya, κ] columns from the track
    table at the wheelset's own station, in the documented order."""
    from railmj.track import make_track

    track = make_track(resolve_config({"track": {"kind": "random", "seed": 3}}).track)
    veh = _vehicle()
    tab = _table(veh, track, 2e-3, 1.0)
    ft = force_tables(veh, tab)
    nws = len(veh.wheelsets)
    cols = ft.ws_tab.reshape(tab.nhalf, nws, len(WS_TAB))
    for i, b in enumerate(tab.wheel_index):
        np.testing.assert_array_equal(cols[:, i, 0], tab.v[:, b])
        np.testing.assert_array_equal(cols[:, i, 1], tab.vd[:, b])
        np.testing.assert_array_equal(cols[:, i, 2], tab.h[:, b])
        np.testing.assert_array_equal(cols[:, i, 3], tab.hd[:, b])
        np.testing.assert_array_equal(cols[:, i, 4], tab.ya[:, i])
        np.testing.assert_array_equal(cols[:, i, 5], tab.curv[:, b])
    p = ref.vehicle_parameters()
    for row in ft.ws_par:
        want = [p["lwy"], p["r0"], p["lam"], V, p["f11"], p["f22"], p["f23"], p["eps"],
                2 * p["eps"] * p["N"] / p["lwy"]]  # fmt: skip
        np.testing.assert_allclose(row, want, rtol=1e-12)
