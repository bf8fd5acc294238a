"""Tier B: fast paths equal the reference path exactly (fixed seeds)."""

import json

import numpy as np
import pytest

from railmj.sim.simulate import simulate

#: a two-axle Ly6 lateral suspension (inerters, so flywheels and equalities in the model)
LY6 = {"layout": "Ly6", "Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0}

#: the fast force paths compared with the NumPy reference (the C one where it is built)
FAST_PATHS = ["python", pytest.param("native", marks=pytest.mark.native)]

#: what CI runs again without the C extension (pyproject.toml: marker python_path)
PYTHON_PATH = pytest.mark.python_path

_NUMPY_RUNS: dict = {}


def _numpy_run(cfg):
    """The NumPy reference run of ``cfg``, once per config for the paths compared."""
    key = json.dumps(cfg, sort_keys=True)
    if key not in _NUMPY_RUNS:
        _NUMPY_RUNS[key] = simulate(cfg, force="numpy")
    return _NUMPY_RUNS[key]


_RANDOM = {"kind": "random", "seed": 4, "length": 400.0}
_CURVE = {"kind": "curve", "radius": 400.0, "cant": 0.05, "speed": 25.0,
          "times": [0.5, 0.5, 1, 0.5]}  # fmt: skip
_LY1 = {"layout": "Ly1", "Ky": 2.555e5, "c": 1.51e4}


@pytest.mark.parametrize(
    "track,lateral",
    [
        pytest.param(_RANDOM, _LY1, marks=PYTHON_PATH),
        (_RANDOM, LY6),
        (_CURVE, _LY1),
        pytest.param(_CURVE, LY6, marks=PYTHON_PATH),
    ],
)
@pytest.mark.parametrize("path", FAST_PATHS)
def test_plain_float_callback_equals_numpy_path(track, lateral, path):
    cfg = {
        "track": track,
        "simulation": {"speed": 25.0, "duration": 3.0, "settle": 0.5},
        "vehicle": {"suspension": {"lateral": lateral}},
    }
    ref = _numpy_run(cfg)
    fast = simulate(cfg, force=path)
    assert fast.force_path == path
    assert set(fast.signals) == set(ref.signals)
    for name in fast.signals:
        np.testing.assert_array_equal(
            fast.signals[name], ref.signals[name], err_msg=f"{path}: {name}"
        )


@pytest.mark.parametrize(
    "track",
    [
        pytest.param({"kind": "erri-low", "seed": 2, "length": 300.0}, marks=PYTHON_PATH),
        {
            "kind": "curve",
            "radius": 500.0,
            "cant": 0.06,
            "speed": 30.0,
            "times": [0.3, 0.5, 1, 0.5],
        },
    ],
)
@pytest.mark.parametrize("path", FAST_PATHS)
def test_four_axle_force_paths_are_identical(track, path):
    """The C callback, the plain-float and the NumPy paths give the same bits on the
    four-axle vehicle (all four track components, a curve transition)."""
    cfg = {
        "vehicle": {"name": "four-axle"},
        "track": track,
        "simulation": {"speed": 30.0, "duration": 1.5, "settle": 0.2},
    }
    run = simulate(cfg, force=path)
    assert run.force_path == path
    for name, ref in _numpy_run(cfg).signals.items():
        np.testing.assert_array_equal(run.signals[name], ref, err_msg=f"{path}: {name}")


def test_chunked_stepping_equals_one_rollout(monkeypatch):
    """Stepping in chunks (warm start carried over) equals one long rollout, bit for bit,
    with flywheel inerters (equality constraints) in the model."""
    import railmj.sim.simulate as sim

    cfg = {
        "vehicle": {"suspension": {"lateral": dict(LY6)}},
        "track": {"kind": "random", "seed": 4, "length": 200.0},
        "simulation": {"speed": 25.0, "duration": 2.0, "settle": 0.5},
    }  # fmt: skip
    whole = simulate(cfg)
    monkeypatch.setattr(sim, "CHUNK_STEPS", 97)
    chunked = simulate(cfg)
    for name, ref in whole.signals.items():
        np.testing.assert_array_equal(chunked.signals[name], ref, err_msg=name)


def test_reused_vehicle_linearises_exactly_as_a_fresh_build():
    """vehicle_at(reuse=True) updates a compiled vehicle in place (element values through
    the model's fields, speed through the wheel-rail model): same matrices bit for bit."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.vehicles import load_vehicle_params

    def params(k, c, b, bp):
        return load_vehicle_params(
            None,
            {
                "suspension": {
                    "lateral": {"layout": "Ly6", "Ky": 2.555e5, "k": k, "c": c, "b": b, "bp": bp}
                }
            },
        )

    vehicle_at(params(4e5, 2e4, 2000.0, 300.0), 25.0)  # compiled and cached
    p = params(6e5, 3.1e4, 4100.0, 770.0)
    reused = linearise(vehicle_at(p, 31.0))
    fresh = linearise(vehicle_at(p, 31.0, reuse=False))
    for name in ("A", "B0", "B1", "C", "D0", "D1"):
        np.testing.assert_array_equal(getattr(reused, name), getattr(fresh, name), err_msg=name)


def test_vehicle_table_reuse_equals_a_fresh_load_and_still_checks_values():
    """load_vehicle_params serves a call that differs from an earlier one only in element
    values from that call's checked table: the result must be what a fresh load gives,
    and a bad value must still be refused (the same check as a fresh load)."""
    import railmj.vehicles as V
    from railmj.core.errors import RailmjError

    def over(c):
        return {"suspension": {"lateral": {"layout": "Ly2", "c": c, "bp": 300.0}}}

    V._TEMPLATES.clear()
    first = V.load_vehicle_params(None, over(1.0e4))
    assert len(V._TEMPLATES) == 1
    reused = V.load_vehicle_params(None, over(2.5e4))
    V._TEMPLATES.clear()
    fresh = V.load_vehicle_params(None, over(2.5e4))
    assert reused == fresh and reused != first
    assert reused["suspension"]["lateral"]["c"] == 2.5e4
    V.load_vehicle_params(None, over(1.0e4))  # the template again
    for bad in (-1.0, float("nan"), True):
        with pytest.raises(RailmjError, match="lateral"):
            V.load_vehicle_params(None, over(bad))


def test_vehicle_table_reuse_tells_the_same_relative_path_in_two_folders(tmp_path, monkeypatch):
    """The memo of vehicle tables keys a relative data-file path by the folder it is
    resolved in: the same name in another working directory is another file."""
    import os
    import shutil

    import railmj.vehicles as V
    from railmj.core.paths import mjcf_path

    src = mjcf_path("two_axle")
    stamp = 1_700_000_000_000_000_000  # one modification time for both files [ns]
    for name, mass in (("a", "3.0e4"), ("b", "3.1e4")):  # the same size
        d = tmp_path / name
        shutil.copytree(src, d / "veh")
        f = d / "veh" / "vehicle.toml"
        text = f.read_text()
        assert "[carbody]\nmass = 3.0e4" in text
        f.write_text(text.replace("[carbody]\nmass = 3.0e4", f"[carbody]\nmass = {mass}", 1))
        os.utime(f, ns=(stamp, stamp))
    V._TEMPLATES.clear()
    monkeypatch.chdir(tmp_path / "a")
    a = V.load_vehicle_params("veh/vehicle.toml")
    monkeypatch.chdir(tmp_path / "b")
    b = V.load_vehicle_params("veh/vehicle.toml")
    assert (a["carbody"]["mass"], b["carbody"]["mass"]) == (3.0e4, 3.1e4)


def _direct_frf(lin, f, component):
    """``C (jw - A)^-1 (B0 + jw B1) + D0 + jw D1`` with the delays, one solve per
    frequency: the definition, written out independently of ``frf``."""
    cols = [i for i, c in enumerate(lin.components) if c == component]
    out = []
    for fi in f:
        jw = 2j * np.pi * fi
        ph = np.exp(-jw * lin.delays[cols])
        B = (lin.B0[:, cols] + jw * lin.B1[:, cols]) @ ph
        x = np.linalg.solve(jw * np.eye(lin.A.shape[0]) - lin.A, B)
        out.append(lin.C @ x + (lin.D0[:, cols] + jw * lin.D1[:, cols]) @ ph)
    return np.array(out)


@pytest.mark.parametrize("name", ["two-axle Ly6", "four-axle"])
def test_modal_frf_equals_direct_solves(name):
    """The modal FRF (conjugate pairs summed in real arithmetic, real modes on their
    own, rate inputs) equals direct solves of the definition. Two-axle Ly6: complex
    modes only; four-axle: real modes too, and rate inputs (B1) for the vertical and
    cross-level components. Tolerance 1e-9 of each component's largest response: both
    are exact formulas, their difference is rounding amplified by the eigenvector
    condition number, which ``_modal`` bounds the same way."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.vehicles import load_vehicle_params

    if name == "four-axle":
        params = load_vehicle_params(None, {}, "four-axle")
    else:
        lat = dict(LY6)
        params = load_vehicle_params(None, {"suspension": {"lateral": lat}})
    lin = linearise(vehicle_at(params, 33.0))
    lam = lin.eig()[0]
    assert lin.modal
    f = np.geomspace(0.05, 40.0, 120)
    for comp in ("lateral", "vertical", "cross_level"):
        ref = _direct_frf(lin, f, comp)
        if not np.any(ref):
            continue
        got = lin.frf(f, component=comp)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * np.abs(ref).max(), err_msg=comp)
    if name == "four-axle":
        assert np.any(lam.imag == 0) and np.any(lin.B1)  # the branches this case is for


@pytest.mark.native
def test_c_difference_loop_equals_the_python_loop():
    """The linearisation's central differences over the state in C give the same bits
    as the Python loop they replace (same operations, same order), and run."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim import native
    from railmj.vehicles import load_vehicle_params

    lat = dict(LY6)
    for params in (
        load_vehicle_params(None, {"suspension": {"lateral": lat}}),
        load_vehicle_params(None, {"contact": {"kind": "profiles"}}, "four-axle"),
    ):
        veh = vehicle_at(params, 31.0)
        fast = linearise(veh)
        plan = veh._linearisation
        assert plan.path == "native" and native._forward_skip() is not None
        plan.c_loop = False
        try:
            ref = linearise(veh)
        finally:
            plan.c_loop = True
        for m in ("A", "B0", "B1", "C", "D0", "D1"):
            np.testing.assert_array_equal(getattr(fast, m), getattr(ref, m), err_msg=m)
        assert np.abs(fast.A).max() > 0


@pytest.mark.native
def test_a_kept_native_plan_is_used_only_while_it_reads_the_current_tables():
    """The linearisation keeps its native plan across candidates; ``reads`` must refuse
    it once any table it points to is another array (a new contact table, new loads)
    or was copied on the way in (then in-place changes would not reach the C code)."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim import native
    from railmj.vehicles import load_vehicle_params

    veh = vehicle_at(load_vehicle_params(None, {"contact": {"kind": "profiles"}}), 30.0)
    linearise(veh)
    plan = veh._linearisation
    ft, d = plan.ft, plan.d
    kept = plan._native_plan
    assert kept is not None and kept.reads(ft, d)
    linearise(veh)
    assert plan._native_plan is kept  # used again: nothing changed
    tab = ft.prof_tab[0]
    ft.prof_tab[0] = tab.copy()
    assert not kept.reads(ft, d)
    ft.prof_tab[0] = tab
    assert kept.reads(ft, d)
    F = ft.F
    ft.F = F.copy()
    assert not kept.reads(ft, d)
    ft.F = F
    other = native.NativeForces(d, ft)
    other._copied = True  # as if an array had needed a copy
    assert not other.reads(ft, d)
    assert not kept.reads(ft, type(d)(veh.model))  # another MjData


def _state_space(A, B0):
    from railmj.analysis.linear import VehicleStateSpace

    n = A.shape[0]
    B = np.zeros((n, 3))
    B[:, 0] = B0
    C = np.zeros((1, n))
    C[0, 0] = 1.0
    z = np.zeros((1, 3))
    return VehicleStateSpace(
        A, B, np.zeros((n, 3)), C, z, z, [f"x{i}" for i in range(n)], ["ya1", "zv1", "cl1"],
        ["y"], np.zeros(3), ["lateral", "vertical", "cross_level"], 10.0,
    )  # fmt: skip


def test_frf_of_real_modes_only_and_of_a_defective_matrix():
    """The modal sum with real eigenvalues only (no pairs), and the fallback to direct
    solves for a defective A (a Jordan block: no eigenvector basis), both against the
    closed forms: y = x0 with x0' = -x0 + x1 (+ 2 x0 below), x1' = -x1 + u."""
    w = 2 * np.pi * np.array([0.05, 0.3, 1.0, 7.0])
    s = 1j * w
    jordan = _state_space(np.array([[-1.0, 1.0], [0.0, -1.0]]), [0.0, 1.0])
    assert not jordan.modal  # V^-1 does not exist to working precision
    np.testing.assert_allclose(jordan.frf(w / (2 * np.pi))[:, 0], 1 / (s + 1) ** 2, rtol=1e-12)
    real = _state_space(np.array([[-3.0, 1.0], [0.0, -1.0]]), [0.0, 1.0])
    assert real.modal and np.all(real.eig()[0].imag == 0)
    np.testing.assert_allclose(real.frf(w / (2 * np.pi))[:, 0], 1 / ((s + 3) * (s + 1)),
                               rtol=1e-12)  # fmt: skip


def test_direct_solves_equal_the_modal_frf_of_a_vehicle():
    """The direct-solve path (what an ill-conditioned vehicle gets) and the modal path
    give the same FRF for a well-conditioned one (to 1e-9 of the largest response)."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.vehicles import load_vehicle_params

    lat = dict(LY6)
    lin = linearise(vehicle_at(load_vehicle_params(None, {"suspension": {"lateral": lat}}), 31.0))
    f = np.geomspace(0.05, 40.0, 200)
    modal = lin.frf(f, component="lateral")
    assert lin.modal
    lin._modal_cache = ()  # as if the eigenvector check had failed
    direct = lin.frf(f, component="lateral")
    assert not lin.modal
    np.testing.assert_allclose(direct, modal, rtol=0, atol=1e-9 * np.abs(modal).max())


@pytest.mark.native
def test_runs_on_threads_equal_runs_one_after_the_other():
    """simulate_many on threads (each thread builds, checks the time step of and steps
    its run; the native runs share the C callback's installation) gives every run's
    signals to the last bit, keeps a bad config's error in its place, and runs a
    Python-path config (linear contact with a flange spring) among them without mixing
    the callbacks."""
    from railmj.core.errors import RailmjError
    from railmj.sim.simulate import simulate_many

    base = {
        "track": {"kind": "random", "seed": 2, "length": 200.0},
        "simulation": {"speed": 30.0, "duration": 1.5, "settle": 0.5},
    }
    lats = [{"layout": "Ly1", "Ky": 2.555e5, "c": c} for c in (8e3, 1.2e4, 1.6e4)]
    lats.append(dict(LY6))
    configs = [{**base, "vehicle": {"suspension": {"lateral": lat}}} for lat in lats]
    configs.insert(2, {**base, "vehicle": {"suspension": {"lateral": {"layout": "Ly1", "c": -1}}}})
    configs.append({**base, "vehicle": {"contact": {"flange_stiffness": 1e7}}})  # Python path
    serial = simulate_many(configs, threads=1)
    threaded = simulate_many(configs, threads=3)
    assert isinstance(serial[2], RailmjError) and isinstance(threaded[2], RailmjError)
    assert str(serial[2]) == str(threaded[2])
    assert serial[-1].force_path == threaded[-1].force_path == "numpy"
    for a, b in zip(serial, threaded, strict=True):
        if isinstance(a, RailmjError):
            continue
        assert a.timestep == b.timestep
        for name in ("a_y@cog", "y1", "psi2"):
            np.testing.assert_array_equal(a.signal(name), b.signal(name), err_msg=name)
