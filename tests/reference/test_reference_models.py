"""Self-checks of the independent analytic reference in ``tests/reference``.

These tests check the reference against theory (closed forms, limits, conservation,
kinematics, reference tables) so that it can be trusted when it is used to check the
simulator.  They do not touch :mod:`railmj`.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.reference import networks_ref as nr
from tests.reference import two_axle as ta
from tests.reference import two_mass as tm

INF = np.inf
S = 1j * 2 * np.pi * np.array([0.05, 0.3, 1.0, 2.7, 8.0, 25.0, 90.0]) - 0.2

P_ALL = {
    "Ky": 2.555e5, "c": 1.51e4, "k": 1.2e6, "b": 2.0e3, "bp": 350.0,
    "Kx": 1.0e6, "csx": 4.0e3, "ksx": 5.0e6,
    "ky": 2.55e5, "cs": 5.2e4, "ks": 2.99e5, "bs": 6.67e3, "bs2": 4e3,
    "kby": 1.752e6, "cby": 1.75e3, "k1y": 3.75e6, "bby": 800.0,
}  # fmt: skip

GN_P = {"k1": 2.0e6, "k2": 3.0e5, "k3": 1.5e6, "k4": 4.0e6, "c": 2.0e4, "b": 3.0e3}


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b)) / np.abs(b)))


# --------------------------------------------------------------------------------
# Networks
# --------------------------------------------------------------------------------


def _closed_forms(p: dict, s: np.ndarray) -> dict[str, np.ndarray]:
    """Admittances typed from networks.md / vehicles.md, independent of the circuits."""
    Ky, c, k, b, bp = p["Ky"], p["c"], p["k"], p["b"], p["bp"]
    ky, cs, ks, bs, bs2 = p["ky"], p["cs"], p["ks"], p["bs"], p["bs2"]
    return {
        "Ly1": Ky / s + c,
        "Ly2": Ky / s + c + bp * s,
        "Ly3": Ky / s + 1 / (s / k + 1 / c),
        "Ly4": Ky / s + 1 / (s / k + 1 / c) + bp * s,
        "Ly5": Ky / s + 1 / (s / k + 1 / c + 1 / (b * s)),
        "Ly6": Ky / s + 1 / (s / k + 1 / c + 1 / (b * s)) + bp * s,
        "Lx1": p["Kx"] / s + p["csx"],
        "Lx2": p["Kx"] / s + 1 / (s / p["ksx"] + 1 / p["csx"]),
        "L1": ky / s + cs,
        "L2": ky / s + cs + bs * s,
        "L3": ky / s + 1 / (s / ks + 1 / cs),
        "L4": ky / s + 1 / (s / ks + 1 / cs) + bs * s,
        "L5": ky / s + 1 / (s / ks + 1 / cs + 1 / (bs * s)),
        "L6": ky / s + 1 / (s / ks + 1 / cs + 1 / (bs * s)) + bs2 * s,
        "S1": p["kby"] / s + 1 / (1 / p["cby"] + s / p["k1y"]),
        "S3": p["kby"] / s + 1 / (s / p["k1y"] + 1 / (p["cby"] + p["bby"] * s)),
    }


@pytest.mark.parametrize("layout", sorted(_closed_forms(P_ALL, S)))
def test_named_layout_admittance_matches_closed_form(layout: str) -> None:
    expected = _closed_forms(P_ALL, S)[layout]
    assert _rel(nr.admittance(layout, P_ALL, S), expected) < 1e-13


@pytest.mark.parametrize(
    ("layout", "change", "expected"),
    [
        ("Ly3", {"k": INF}, lambda p, s: p["Ky"] / s + p["c"]),
        ("Ly3", {"k": 0.0}, lambda p, s: p["Ky"] / s),
        ("Ly3", {"c": 0.0}, lambda p, s: p["Ky"] / s),
        ("Ly3", {"c": INF}, lambda p, s: (p["Ky"] + p["k"]) / s),
        ("Ly5", {"b": INF}, lambda p, s: nr.admittance("Ly3", p, s)),
        ("Ly5", {"b": 0.0}, lambda p, s: p["Ky"] / s),
        ("Ly5", {"c": INF}, lambda p, s: p["Ky"] / s + 1 / (s / p["k"] + 1 / (p["b"] * s))),
        ("Ly5", {"k": INF}, lambda p, s: p["Ky"] / s + 1 / (1 / p["c"] + 1 / (p["b"] * s))),
        ("Ly6", {"b": 0.0}, lambda p, s: p["Ky"] / s + p["bp"] * s),
        ("Ly4", {"bp": 0.0}, lambda p, s: nr.admittance("Ly3", p, s)),
        ("Lx2", {"ksx": INF}, lambda p, s: nr.admittance("Lx1", p, s)),
        ("S3", {"bby": 0.0}, lambda p, s: nr.admittance("S1", p, s)),
        ("L6", {"bs2": 0.0}, lambda p, s: nr.admittance("L5", p, s)),
    ],
)
def test_series_parallel_limits(layout: str, change: dict, expected) -> None:
    p = dict(P_ALL, **change)
    assert _rel(nr.admittance(layout, p, S), expected(dict(P_ALL), S)) < 1e-13


def test_gn_circuit_matches_derived_rational_form() -> None:
    rng = np.random.default_rng(1)
    for _ in range(6):
        p = {f"k{i}": 10 ** rng.uniform(5, 7) for i in range(1, 5)}
        p.update(c=10 ** rng.uniform(3, 4.7), b=10 ** rng.uniform(1, 3.8))
        for net in ("GN1", "GN2"):
            assert _rel(nr.admittance(net, p, S), nr.gn_rational_admittance(net, p, S)) < 1e-12


def test_gn_collapse_covers_all_eight_layouts() -> None:
    table = nr.gn_collapse_table()
    named = [e for e in table if e["layout"] is not None]
    by_net = {net: {e["layout"] for e in named if e["network"] == net} for net in ("GN1", "GN2")}
    assert by_net["GN1"] == {"k||c||b", "k-(c||b)", "b||(k-c)", "c||(k-b)"}
    assert by_net["GN2"] == {"k-c-b", "k||(c-b)", "b-(k||c)", "c-(k||b)"}
    assert by_net["GN1"] | by_net["GN2"] == set(nr.ONE_K_ONE_C_ONE_B)


def test_gn_collapse_admittances_and_published_formula() -> None:
    rng = np.random.default_rng(2)
    for entry in nr.gn_collapse_table():
        if entry["layout"] is None:
            continue
        p = {f"k{i}": 10 ** rng.uniform(5, 7) for i in range(1, 5)}
        p.update(c=10 ** rng.uniform(3, 4.7), b=10 ** rng.uniform(1, 3.8))
        p_pat = {**p, **{k: v for k, v in entry["pattern"].items() if v != "value"}}
        y_circ = nr.admittance(entry["network"], p_pat, S)
        k_eq = p[entry["spring"]]
        y_named = nr.ONE_K_ONE_C_ONE_B[entry["layout"]](k_eq, p["c"], p["b"], S)
        assert _rel(y_circ, y_named) < 1e-12, entry["topology"]
        assert _rel(entry["admittance"](p, S), y_named) < 1e-12
        # the published (damaged) formula is exact in every single-spring collapse
        assert _rel(nr.gn_published_admittance(entry["network"], p_pat, S), y_named) < 1e-12


def test_gn_published_formula_is_damaged_in_general() -> None:
    for net in ("GN1", "GN2"):
        err = _rel(nr.gn_published_admittance(net, GN_P, S), nr.admittance(net, GN_P, S))
        assert err > 0.05


def test_gn_static_stiffness() -> None:
    k1, k2, k3, k4 = (GN_P[f"k{i}"] for i in range(1, 5))
    assert nr.static_stiffness("GN1", {**GN_P, "Kstatic": 1e5}) == pytest.approx(k2 + 1e5)
    k_inner = k4 + k2 * k3 / (k2 + k3)
    assert nr.static_stiffness("GN2", GN_P) == pytest.approx(1 / (1 / k1 + 1 / k_inner))


def _ss_cases() -> list[tuple[str, dict]]:
    cases = [(lay, P_ALL) for lay in nr.LAYOUTS if not lay.startswith("GN")]
    cases += [("GN1", GN_P), ("GN2", GN_P), ("GN1", {**GN_P, "Kstatic": 2e5})]
    cases += [(e["network"], {**GN_P, **{k: v for k, v in e["pattern"].items() if v != "value"}})
              for e in nr.gn_collapse_table()]  # fmt: skip
    for change in ({"k": INF}, {"c": INF}, {"b": INF}, {"k": 0.0}, {"bp": 0.0}):
        cases += [(lay, {**P_ALL, **change}) for lay in ("Ly3", "Ly4", "Ly5", "Ly6")]
    return cases


def test_state_space_reproduces_impedance_and_is_stable() -> None:
    for layout, p in _ss_cases():
        ss = nr.state_space(layout, p)
        z_ss = nr.ss_impedance(ss, S)
        z = nr.impedance(layout, p, S)
        assert _rel(z_ss, z) < 1e-9, (layout, p)
        if ss.A.size:
            ev = np.linalg.eigvals(ss.A)
            assert np.all(ev.real <= 1e-9 * np.max(np.abs(ev))), (layout, ev)


def test_networks_are_passive() -> None:
    w = 1j * 2 * np.pi * np.logspace(-2, 2.5, 200)
    for layout, p in _ss_cases():
        y = nr.admittance(layout, p, w)
        assert np.all(y.real >= -1e-9 * np.abs(y)), layout


# --------------------------------------------------------------------------------
# Two-mass model A
# --------------------------------------------------------------------------------

F_A = 1e4
T_A = np.linspace(0.0, 10.0, 5001)


def test_model_a_matches_modal_closed_form() -> None:
    r = tm.model_a_response(T_A, force=F_A)
    p = tm.MODEL_A
    M = np.array([[p["m1"] + p["b"], -p["b"]], [-p["b"], p["m2"] + p["b"]]])
    K = np.array([[p["K"] + p["Ks"], -p["Ks"]], [-p["Ks"], p["Ks"]]])
    w2, phi = np.linalg.eig(np.linalg.solve(M, K))
    phi = phi / np.sqrt(np.einsum("ij,ik,kj->j", phi, M, phi))  # mass-normalise
    w = np.sqrt(w2.real)
    g = phi.T @ np.array([0.0, F_A])
    x = phi @ ((g / w2)[:, None] * (1 - np.cos(np.outer(w, T_A))))
    a = phi @ (g[:, None] * np.cos(np.outer(w, T_A)))
    scale = np.max(np.abs(x))
    assert np.max(np.abs(r["x1"] - x[0])) < 1e-10 * scale
    assert np.max(np.abs(r["x2"] - x[1])) < 1e-10 * scale
    assert np.max(np.abs(r["a2"] - a[1])) < 1e-10 * np.max(np.abs(a))
    # mean displacement over whole periods equals the static deflection K^-1 F
    x_static = np.linalg.solve(K, [0.0, F_A])
    assert np.allclose(x_static, phi @ (g / w2), rtol=1e-12)


def test_model_a_initial_acceleration() -> None:
    p = tm.MODEL_A
    det = (p["m1"] + p["b"]) * (p["m2"] + p["b"]) - p["b"] ** 2
    r = tm.model_a_response([0.0, 1e-3], force=F_A)
    assert r["a2"][0] == pytest.approx(F_A * (p["m1"] + p["b"]) / det, rel=1e-12)
    assert r["a1"][0] == pytest.approx(F_A * p["b"] / det, rel=1e-12)
    rc = tm.model_a_response([0.0, 1e-3], force=F_A, end_stiffness=1e8)
    assert rc["a2"][0] == pytest.approx(F_A / p["m2"], rel=1e-12)  # coupling not yet loaded
    assert rc["a1"][0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("coupling", [None, (5e7, 0.0, 0.0), (5e7, 0.0, 50.0), (5e7, 3e4, 0.0)])
def test_model_a_energy_balance(coupling) -> None:
    ke, ce, be = coupling if coupling else (None, 0.0, 0.0)
    t = np.linspace(0.0, 2.0, 2001)
    r = tm.model_a_response(t, force=F_A, end_stiffness=ke, end_damping=ce, end_inertance=be)
    M, C, K, _ = tm.model_a_matrices(ke, ce, be)
    names = ["1", "2", "q"][: M.shape[0]]
    x = np.stack([r["x" + n] for n in names])
    v = np.stack([r["v" + n] for n in names])
    energy = 0.5 * np.einsum("it,ij,jt->t", v, M, v) + 0.5 * np.einsum("it,ij,jt->t", x, K, x)
    work = F_A * r["x2"]
    if ce == 0.0:
        assert np.max(np.abs(energy - work)) < 1e-9 * np.max(work)
    else:
        dissipated = work - energy  # must be non-negative and non-decreasing
        assert np.all(np.diff(dissipated) >= -1e-9 * np.max(work))
        assert dissipated[-1] > 1e-8 * work[-1]


def test_model_a_end_stiffness_limit_and_ringing() -> None:
    p = tm.MODEL_A
    t = np.linspace(0.0, 1.0, 4001)
    ideal = tm.model_a_response(t, force=F_A)
    errs = [
        np.max(np.abs(tm.model_a_response(t, force=F_A, end_stiffness=ke)["x2"] - ideal["x2"]))
        for ke in (1e8, 1e10)
    ]
    assert errs[1] < errs[0] / 50  # displacement converges ~ 1/ke
    # the acceleration ringing does not vanish: its amplitude is the jump between the
    # compliant (F/m2) and ideal initial accelerations
    det = (p["m1"] + p["b"]) * (p["m2"] + p["b"]) - p["b"] ** 2
    jump = F_A / p["m2"] - F_A * (p["m1"] + p["b"]) / det
    late = t >= 0.5
    ring = tm.model_a_response(t, force=F_A, end_stiffness=1e9)["a2"] - ideal["a2"]
    assert np.max(np.abs(ring[late])) == pytest.approx(jump, rel=0.05)
    damped = tm.model_a_response(t, force=F_A, end_stiffness=1e9, end_damping=2.9e5)
    assert np.max(np.abs(damped["a2"] - ideal["a2"])[late]) < 0.02 * jump


def test_model_a_inertance_only_coupling_is_series_inerter() -> None:
    # b in series with a pure inerter be is an ideal inerter b be / (b + be)
    p = tm.MODEL_A
    be = 700.0
    t = np.linspace(0.0, 3.0, 601)
    r = tm.model_a_response(t, force=F_A, end_stiffness=0.0, end_inertance=be)
    ideal = tm.model_a_response(t, force=F_A, b=p["b"] * be / (p["b"] + be))
    for key in ("x1", "v2", "a2"):
        assert np.max(np.abs(r[key] - ideal[key])) < 1e-9 * np.max(np.abs(ideal[key]))


# --------------------------------------------------------------------------------
# Two-mass model B
# --------------------------------------------------------------------------------

L_LAYOUTS = ("L1", "L2", "L3", "L4", "L5", "L6")


@pytest.mark.parametrize("layout", L_LAYOUTS)
def test_model_b_static_limit(layout: str) -> None:
    r = tm.model_b_response([0.0, 80.0], layout, {"Fs1": 1e4, "Fs2": 1.5e3})
    p = tm.MODEL_B
    K = np.array([[p["k1"] + p["k3"] + p["ky"], -p["k3"] - p["ky"]],
                  [-p["k3"] - p["ky"], p["k2"] + p["k3"] + p["ky"]]])  # fmt: skip
    x = np.linalg.solve(K, [1e4, 1.5e3])
    assert r["x1"][-1] == pytest.approx(x[0], rel=1e-9)
    assert r["x2"][-1] == pytest.approx(x[1], rel=1e-9)
    assert abs(r["v1"][-1]) < 1e-9 and r["x1"][0] == 0.0


@pytest.mark.parametrize("layout", L_LAYOUTS)
def test_model_b_harmonic_matches_frequency_response(layout: str) -> None:
    t = np.array([70.0, 70.07, 70.31, 70.5])
    forcing = {
        "Fs1": {"type": "harmonic", "amplitude": 1e4, "frequency": 2.3, "phase": 0.4},
        "Fs2": {"type": "harmonic", "amplitude": 1.5e3, "frequency": 4.1},
    }
    r = tm.model_b_response(t, layout, forcing)
    for out in ("x1", "v2", "a1", "a2"):
        ss = 0.0
        for inp, amp, f, ph in (("Fs1", 1e4, 2.3, 0.4), ("Fs2", 1.5e3, 4.1, 0.0)):
            H = tm.model_b_frequency_response(f, layout, input=inp, output=out)
            ss = ss + np.real(H * amp * np.exp(1j * (2 * np.pi * f * t + ph - np.pi / 2)))
        assert np.max(np.abs(r[out] - ss)) < 1e-8 * np.max(np.abs(ss)), out


def test_model_b_location_matrix_factorisations_agree() -> None:
    t = np.linspace(0.0, 3.0, 301)
    V = np.array([[1.0, 1.0, 5.0], [-1.0, -34.6, 0.0]])
    Lm = V @ V.T
    lam, Q = np.linalg.eigh(Lm)
    U, sv, _ = np.linalg.svd(V)
    forcing = {"Fs1": 1e4, "Fs2": {"type": "harmonic", "amplitude": 1.5e3, "frequency": 1.7}}
    for layout in ("L3", "L6"):
        ref = tm.model_b_response(t, layout, forcing, location=V)
        for Vf in (Q * np.sqrt(np.clip(lam, 0, None)), U[:, :2] * sv):
            other = tm.model_b_response(t, layout, forcing, location=Vf)
            for key in ("x1", "x2", "a1", "a2"):
                assert np.max(np.abs(other[key] - ref[key])) < 1e-9 * np.max(np.abs(ref[key]))
        H = tm.model_b_frequency_response(1.7, layout, input="Fs2", output="x2", location=V)
        Hf = tm.model_b_frequency_response(1.7, layout, input="Fs2", output="x2", location=U * sv)
        assert abs(H - Hf) < 1e-12 * abs(H)


def test_model_b_default_location_and_gn_equivalence() -> None:
    t = np.linspace(0.0, 2.0, 201)
    forcing = {"Fs1": 1e4, "Fs2": 1.5e3}
    ref = tm.model_b_response(t, "L5", forcing)
    for loc in ([[1.0], [-1.0]], [[-1.0], [1.0]]):
        other = tm.model_b_response(t, "L5", forcing, location=loc)
        assert np.max(np.abs(other["x2"] - ref["x2"])) < 1e-12 * np.max(np.abs(ref["x2"]))
    # GN2 collapsed onto k-c-b, plus the static spring, is L5 (different realisation)
    p = tm.MODEL_B
    gn = {"k1": p["ks"], "k2": 0.0, "k3": 0.0, "k4": 0.0, "c": p["cs"], "b": p["bs"],
          "Kstatic": p["ky"]}  # fmt: skip
    other = tm.model_b_response(t, "GN2", forcing, network_params=gn)
    for key in ("x1", "a2"):
        assert np.max(np.abs(other[key] - ref[key])) < 1e-9 * np.max(np.abs(ref[key]))


# --------------------------------------------------------------------------------
# Two-axle vehicle
# --------------------------------------------------------------------------------

FREE = {"lateral_params": {"Ky": 0.0, "c": 0.0}, "long_params": {"Kx": 0.0, "csx": 0.0}}


def test_creep_coefficients_match_reference_values() -> None:
    p = ta.vehicle_parameters()
    assert p["f11"] == pytest.approx(1.291e7, rel=1e-3)
    assert p["f22"] == pytest.approx(1.119e7, rel=1e-3)
    assert p["f23"] == pytest.approx(2.835e4, rel=1e-3)
    assert p["eps"] == pytest.approx(50.7 * 0.15)
    h = ta.vehicle_parameters(half_creep=True)
    assert h["f11"] == pytest.approx(p["f11"] / 2) and h["f23"] == pytest.approx(p["f23"] / 2)


@pytest.mark.parametrize(("V", "scale", "tol"), [(1.0, 1.0, 1e-4), (30.0, 1e4, 1e-8)])
def test_free_wheelset_kinematic_frequency(V: float, scale: float, tol: float) -> None:
    p = ta.vehicle_parameters()
    # scale f11, f22 (not f23, which would change the gravitational stiffness Kg)
    ev = ta.eigenvalues(V, f11=p["f11"] * scale, f22=p["f22"] * scale, **FREE)
    lam_kin = 2 * np.pi * np.sqrt(p["r0"] * p["lwy"] / p["lam"])
    f_kin = V / lam_kin
    assert ta.kinematic_frequency(V) == pytest.approx(f_kin)
    f = np.abs(ev.imag) / (2 * np.pi)
    assert np.min(np.abs(f / f_kin - 1)) < tol


FRF_CASES = [
    ("Ly1", None, "Lx1", None),
    ("Ly4", {"k": 1.0e6, "bp": 300.0}, "Lx2", {"ksx": 5e6}),
    ("Ly6", {"k": 1.0e6, "b": 2e3, "bp": 300.0}, "Lx1", None),
    ("GN2", {"Kstatic": 2.555e5, **GN_P}, "Lx1", None),
]


@pytest.mark.parametrize(("lat", "latp", "lon", "lonp"), FRF_CASES)
def test_two_axle_frf_direct_equals_state_space(lat, latp, lon, lonp) -> None:
    f = np.array([0.2, 0.9, 3.3, 7.0, 14.0])
    kw = {"lateral_layout": lat, "lateral_params": latp, "long_layout": lon,
          "long_params": lonp}  # fmt: skip
    for out, order, xp in (("accel", 0, 0.0), ("accel", 0, 4.5), ("y1", 0, 0), ("psic", 1, 0)):
        h1 = ta.frf(f, 31.0, output=out, order=order, x_point=xp, **kw)
        h2 = ta.frf(f, 31.0, output=out, order=order, x_point=xp, method="state_space", **kw)
        assert _rel(h2, h1) < 1e-9, out
    hf = ta.frf(f, 31.0, inputs="front", **kw)
    hr = ta.frf(f, 31.0, inputs="rear", **kw)
    Td = 2 * 4.5 / 31.0
    assert _rel(ta.carbody_accel_frf(f, 31.0, **kw), hf + hr * np.exp(-2j * np.pi * f * Td)) < 1e-12


def test_uniform_track_shift_is_followed_quasi_statically() -> None:
    for out, target in (("yc", 1.0), ("y1", 1.0), ("y2", 1.0), ("psic", 0.0), ("psi1", 0.0)):
        h = ta.frf(1e-5, 31.0, output=out, inputs="same")
        assert abs(h - target) < 1e-5, out
    assert abs(ta.frf(1e-5, 31.0, output="accel", inputs="same")) < 1e-8


def test_steady_state_accel_matches_time_simulation_from_rest() -> None:
    V = 31.0
    amps = np.array([2e-3, 1e-3, 5e-4])
    Om = np.array([0.2, 0.9, 2.1])  # rad/m
    ph = np.array([0.3, -1.2, 2.0])
    A, B, names = ta.mck_matrices(V)
    assert np.max(ta.eigenvalues(V).real) < -0.5  # transients decay
    lwx, Td = 4.5, 2 * 4.5 / V
    omega = Om * V
    blocks, cols = [], []
    for a, w, om, p in zip(amps, omega, Om, ph, strict=True):
        th1, th2 = om * lwx + p, om * lwx + p - w * Td  # yt_i = a cos(w t + th_i)
        blocks.append(np.array([[0.0, -w], [w, 0.0]]))  # state [cos wt, sin wt]
        G = np.array([[np.cos(th1), -np.sin(th1)], [np.cos(th2), -np.sin(th2)]]) * a
        cols.append(B @ G)
    W = np.zeros((6, 6))
    for i, blk in enumerate(blocks):
        W[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = blk
    E = np.hstack(cols)
    t = np.linspace(0.0, 30.0, 3001)
    _, zd = tm.lti_exo_response(A, E, W, np.tile([1.0, 0.0], 3), t)
    acc_sim = zd[:, names.index("dyc")] + 2.0 * zd[:, names.index("dpsic")]
    acc_ref = ta.steady_state_accel(t, V, amps, Om, ph, x_point=2.0)
    late = t >= 28.0
    assert np.max(np.abs(acc_sim - acc_ref)[late]) < 1e-9 * np.max(np.abs(acc_ref))


def test_rms_from_psd_units() -> None:
    V, Al = 31.0, 1.886e-9
    psd = ta.random_track_psd(Al)
    f = np.array([0.5, 3.0, 11.0])
    vel_psd = psd(2 * np.pi * f / V) * 2 * np.pi / V * (2 * np.pi * f) ** 2
    assert np.allclose(vel_psd, 4 * np.pi**2 * Al * V, rtol=1e-12)
    # harmonic superposition on a fine wavenumber grid = the frequency-domain integral
    rms = ta.rms_from_psd(V, psd, (0.3, 15.0))
    edges = np.linspace(2 * np.pi * 0.3 / V, 2 * np.pi * 15.0 / V, 40001)
    om = 0.5 * (edges[1:] + edges[:-1])
    dOm = np.diff(edges)
    amp2 = 2 * psd(om) * dOm
    H = ta.carbody_accel_frf(om * V / (2 * np.pi), V)
    assert np.sqrt(np.sum(0.5 * amp2 * np.abs(H) ** 2)) == pytest.approx(rms, rel=1e-4)


@pytest.mark.parametrize(
    ("level", "band", "expected_mm"),
    [("low", (3, 25), 0.71), ("low", (1, 80), 1.50), ("low", (3, 150), 2.08),
     ("high", (3, 25), 1.21), ("high", (1, 80), 2.56), ("high", (3, 150), 3.53)],
)  # fmt: skip
def test_erri_alignment_rms_matches_track_reference(level, band, expected_mm) -> None:
    import scipy.integrate

    psd = ta.erri_alignment_psd(level)
    val, _ = scipy.integrate.quad(psd, 2 * np.pi / band[1], 2 * np.pi / band[0], limit=200)
    assert np.sqrt(val) * 1e3 == pytest.approx(expected_mm, abs=0.01)


def test_steady_curving_pure_rolling_without_yaw_stiffness() -> None:
    V, R = 20.0, 1000.0
    cant = V**2 / (ta.TWO_AXLE["g"] * R)  # no cant deficiency
    p = ta.vehicle_parameters()
    y_roll = p["r0"] * p["lwy"] / (p["lam"] * R)
    c = ta.steady_curving(V, R, cant, long_params={"Kx": 0.0})
    assert c["y1"] == pytest.approx(-y_roll, rel=1e-10)  # outwards (right) in a left curve
    assert c["y2"] == pytest.approx(-y_roll, rel=1e-10)
    assert np.max(np.abs(c["xi_x"])) < 1e-12
    w = ta.steady_curving(V, R, cant, long_params={"Kx": 0.0}, convention="as_written")
    assert w["y1"] == pytest.approx(+y_roll, rel=1e-10)
    assert np.max(np.abs(w["xi_x"])) < 1e-12


def test_steady_curving_geometry() -> None:
    V, R, cant = 31.0, 1000.0, np.pi / 30
    base = ta.steady_curving(V, R, cant)
    # very stiff yaw suspension: wheelsets parallel to the carbody (error ~ 1/Kx)
    for kx, tol in ((1e11, 2e-3), (1e13, 2e-5)):
        stiff = ta.steady_curving(V, R, cant, long_params={"Kx": kx})
        assert stiff["psi2"] - stiff["psi1"] == pytest.approx(2 * 4.5 / R, rel=tol)
    # the versine only shifts the carbody by lwx^2 / (2R)
    nov = ta.steady_curving(V, R, cant, versine=False)
    assert base["yc"] - nov["yc"] == pytest.approx(4.5**2 / (2 * R), rel=1e-10)
    for key in ("y1", "psi1", "y2", "psi2", "psic"):
        assert base[key] == pytest.approx(nov[key], rel=1e-10, abs=1e-15)
    # mirror symmetry
    mirror = ta.steady_curving(V, -R, -cant)
    for key in ta.STATE_NAMES:
        assert mirror[key] == pytest.approx(-base[key], rel=1e-10)
    assert np.allclose(mirror["Tgamma"][[1, 0, 3, 2]], base["Tgamma"], rtol=1e-10)
    assert ta.steady_curving(V, np.inf, 0.0)["Tgamma_mean"] == 0.0


def test_steady_curving_wheel_forces_balance_the_equations() -> None:
    V, R, cant = 31.0, 800.0, 0.08
    p = ta.vehicle_parameters()
    c = ta.steady_curving(V, R, cant, long_params={"Kx": 2e6})
    a_ld = V**2 / R - p["g"] * cant
    # carbody: lateral network forces balance the inertial load (physical convention)
    assert 2 * c["Ky_static"] * np.sum(c["u"]) == pytest.approx(-p["mv"] * a_ld, rel=1e-10)
    for i, (y, wl) in enumerate(((c["y1"], 0), (c["y2"], 2))):
        Fx, Fy = c["Fx"][wl : wl + 2], c["Fy"][wl : wl + 2]
        yaw = -p["lwy"] * Fx[0] + p["lwy"] * Fx[1] + 2 * 2e6 * c["dpsi"][i]
        assert abs(yaw) < 1e-9 * abs(p["lwy"] * Fx[0])
        lat = Fy.sum() - 2 * p["eps"] * p["N"] / p["lwy"] * y
        lat += 2 * c["Ky_static"] * c["u"][i] - p["mw"] * a_ld
        assert abs(lat) < 1e-9 * abs(Fy[0])
    tg = np.abs(c["Fx"] * c["xi_x"]) + np.abs(c["Fy"] * c["xi_y"])
    assert np.allclose(c["Tgamma"], tg) and c["Tgamma_mean"] == pytest.approx(tg.mean())
