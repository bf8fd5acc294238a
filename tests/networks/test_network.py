"""Networks as data: admittances, state-space forms, collapse of generic networks, errors.

The expected admittances are the formulas of shared/reference/networks.md typed in by
hand; the tolerance 1e-12 (relative) is rounding of a few complex operations.
"""

import numpy as np
import pytest

import railmj
from railmj import NetworkError, layout
from railmj.networks.layouts import LAYOUTS, collapsed_layout
from railmj.networks.network import Network, damper, inerter, parallel, series, spring

S = np.array([0.3j, 2j * np.pi * 1.0, 2j * np.pi * 7.5, 2j * np.pi * 15.0, -1.0 + 40j])
RTOL = 1e-12

V = {"Ky": 2.555e5, "k": 4.1e5, "c": 1.7e4, "b": 820.0, "bp": 310.0}
HAND = {
    "Ly1": lambda s, p: p["Ky"] / s + p["c"],
    "Ly2": lambda s, p: p["Ky"] / s + p["c"] + p["bp"] * s,
    "Ly3": lambda s, p: p["Ky"] / s + 1 / (s / p["k"] + 1 / p["c"]),
    "Ly4": lambda s, p: p["Ky"] / s + 1 / (s / p["k"] + 1 / p["c"]) + p["bp"] * s,
    "Ly5": lambda s, p: p["Ky"] / s + 1 / (s / p["k"] + 1 / p["c"] + 1 / (p["b"] * s)),
    "Ly6": lambda s, p: (
        p["Ky"] / s + 1 / (s / p["k"] + 1 / p["c"] + 1 / (p["b"] * s)) + p["bp"] * s
    ),
}


@pytest.mark.parametrize("name", sorted(HAND))
def test_lateral_layouts_match_hand_formulas(name):
    spec = LAYOUTS[name]
    vals = {p: V[p] for p in ["Ky", *spec.optimisable]}
    net = layout(name, **vals)
    np.testing.assert_allclose(
        net.admittance(S), HAND[name](S, vals), rtol=RTOL, err_msg=f"admittance of {name}"
    )


def test_two_mass_layouts_match_hand_formulas():
    p = {"ky": 2.55e5, "ks": 2.99e5, "cs": 5.20e4, "bs": 6.67e3, "bs2": 4e3}
    s = S
    hand = {
        "L1": p["ky"] / s + p["cs"],
        "L2": p["ky"] / s + p["cs"] + p["bs"] * s,
        "L3": p["ky"] / s + 1 / (s / p["ks"] + 1 / p["cs"]),
        "L4": p["ky"] / s + 1 / (s / p["ks"] + 1 / p["cs"]) + p["bs"] * s,
        "L5": p["ky"] / s + 1 / (s / p["ks"] + 1 / p["cs"] + 1 / (p["bs"] * s)),
        "L6": p["ky"] / s + 1 / (s / p["ks"] + 1 / p["cs"] + 1 / (p["bs"] * s)) + p["bs2"] * s,
    }
    for name, y in hand.items():
        # the defaults of L1..L6 are the values of vehicles.md §B
        np.testing.assert_allclose(layout(name).admittance(s), y, rtol=RTOL, err_msg=name)


def test_longitudinal_and_four_axle_layouts():
    s = S
    Kx, csx, ksx = 1.0e6, 4.0e3, 3.0e6
    np.testing.assert_allclose(layout("Lx1").admittance(s), Kx / s + csx, rtol=RTOL)
    np.testing.assert_allclose(
        layout("Lx2", ksx=ksx).admittance(s), Kx / s + 1 / (s / ksx + 1 / csx), rtol=RTOL
    )
    kby, cby, k1y, bby = 1.752e6, 1.75e3, 3.75e6, 500.0
    np.testing.assert_allclose(
        layout("S1").admittance(s), kby / s + 1 / (1 / cby + s / k1y), rtol=RTOL
    )
    np.testing.assert_allclose(
        layout("S3", k1y=k1y, cby=cby, bby=bby).admittance(s),
        kby / s + 1 / (s / k1y + 1 / (cby + bby * s)),
        rtol=RTOL,
    )


GN = {
    "ky": 2.0e5,
    "k1": 3.0e5,
    "k2": 4.0e5,
    "k3": 5.0e5,
    "k4": 6.0e5,
    "c": 1.0e4,
    "b": 700.0,
}


def test_generic_networks_hand_circuits():
    s = S
    p = GN
    gn1 = p["ky"] / s + 1 / (
        s / p["k1"]
        + 1 / (p["k2"] / s + 1 / (s / p["k3"] + 1 / (p["b"] * s)) + 1 / (s / p["k4"] + 1 / p["c"]))
    )
    gn2 = (
        p["ky"] / s
        + p["k2"] / s
        + 1 / (s / p["k1"] + 1 / (p["b"] * s + p["k3"] / s) + 1 / (p["c"] + p["k4"] / s))
    )
    np.testing.assert_allclose(layout("GN1", **p).admittance(s), gn1, rtol=RTOL)
    np.testing.assert_allclose(layout("GN2", **p).admittance(s), gn2, rtol=RTOL)


INF = np.inf
# (generic, springs set to limits, the one finite spring, expected 1k1c1b layout, formula)
COLLAPSE = [
    (
        "GN1",
        {"k1": 3e5, "k2": 0, "k3": INF, "k4": INF},
        "k1",
        "k—(c∥b)",
        lambda s, k, c, b: 1 / (s / k + 1 / (c + b * s)),
    ),
    (
        "GN1",
        {"k1": INF, "k2": 3e5, "k3": INF, "k4": INF},
        "k2",
        "k∥c∥b",
        lambda s, k, c, b: k / s + c + b * s,
    ),
    (
        "GN1",
        {"k1": INF, "k2": 0, "k3": 3e5, "k4": INF},
        "k3",
        "c∥(k—b)",
        lambda s, k, c, b: c + 1 / (s / k + 1 / (b * s)),
    ),
    (
        "GN1",
        {"k1": INF, "k2": 0, "k3": INF, "k4": 3e5},
        "k4",
        "b∥(k—c)",
        lambda s, k, c, b: b * s + 1 / (s / k + 1 / c),
    ),
    (
        "GN2",
        {"k1": 3e5, "k2": 0, "k3": 0, "k4": 0},
        "k1",
        "k—c—b",
        lambda s, k, c, b: 1 / (s / k + 1 / c + 1 / (b * s)),
    ),
    (
        "GN2",
        {"k1": INF, "k2": 3e5, "k3": 0, "k4": 0},
        "k2",
        "k∥(c—b)",
        lambda s, k, c, b: k / s + 1 / (1 / c + 1 / (b * s)),
    ),
    (
        "GN2",
        {"k1": INF, "k2": 0, "k3": 3e5, "k4": 0},
        "k3",
        "c—(k∥b)",
        lambda s, k, c, b: 1 / (1 / c + 1 / (k / s + b * s)),
    ),
    (
        "GN2",
        {"k1": INF, "k2": 0, "k3": 0, "k4": 3e5},
        "k4",
        "b—(k∥c)",
        lambda s, k, c, b: 1 / (1 / (b * s) + 1 / (k / s + c)),
    ),
]


@pytest.mark.parametrize(
    "gn,springs,finite,expected,formula", COLLAPSE, ids=[f"{c[0]}-{c[3]}" for c in COLLAPSE]
)
def test_generic_networks_collapse(gn, springs, finite, expected, formula):
    ky, c, b = 2.0e5, 1.2e4, 900.0
    net = layout(gn, ky=ky, c=c, b=b, **springs)
    assert collapsed_layout(net, static="ky") == expected
    np.testing.assert_allclose(
        net.admittance(S),
        ky / S + formula(S, springs[finite], c, b),
        rtol=RTOL,
        err_msg=f"{gn} collapsed to {expected}",
    )


def test_all_eight_layouts_reached():
    assert len({c[3] for c in COLLAPSE}) == 8


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_state_space_reproduces_impedance(name):
    spec = LAYOUTS[name]
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    vals = {
        p: rng.uniform(0.5, 2.0)
        * {"spring": 3e5, "damper": 1e4, "inerter": 1e3}[
            spec.network(**{q: 1.0 for q in spec.topology.params()}).kind_of(p)
        ]
        for p in spec.topology.params()
    }
    net = spec.network(**vals)
    ss = net.state_space()
    np.testing.assert_allclose(
        ss.impedance(S), S * net.admittance(S), rtol=1e-9, err_msg=f"state space of {name}"
    )


def test_port_model_reproduces_impedance():
    """The node algebra used for the MuJoCo realisation equals the tree admittance."""
    for name in ["Ly3", "Ly5", "Ly6", "Lx2", "GN1", "GN2", "S1", "S3"]:
        spec = LAYOUTS[name]
        vals = {p: 1.0 + 0.1 * i for i, p in enumerate(spec.topology.params())}
        net = spec.network(**vals)
        pm = net.port_model()
        for s in S:
            np.testing.assert_allclose(
                pm.port_impedance(s, net.values), s * net.admittance(s), rtol=1e-10, err_msg=name
            )


# ------------------------------------------------------------------ bad input


def test_unknown_layout_and_element():
    with pytest.raises(NetworkError, match="unknown network layout 'Ly9'"):
        layout("Ly9")
    with pytest.raises(NetworkError, match="unknown element kind 'bushing'"):
        railmj.networks.network.Element("bushing", "kb")
    with pytest.raises(NetworkError, match="has no element named"):
        layout("Ly1", kz=1.0)


@pytest.mark.parametrize(
    "value,msg",
    [
        (-5.0, r"damper c must be >= 0 \[N s/m\], got -5 N s/m"),
        (float("nan"), r"damper c must be a number \[N s/m\]"),
        ("abc", r"damper c must be a number"),
    ],
)
def test_negative_or_nan_value(value, msg):
    with pytest.raises(NetworkError, match=msg):
        layout("Ly1", c=value)


def test_negative_inerter_names_unit():
    with pytest.raises(NetworkError, match=r"inerter bp must be >= 0 \[kg\], got -1 kg"):
        layout("Ly2", c=1e4, bp=-1.0)


def test_missing_value_names_unit():
    with pytest.raises(NetworkError, match=r"missing values for \['k'\].*k \[N/m\]"):
        layout("Ly3", c=1e4)


def test_infinite_damper_rejected():
    with pytest.raises(NetworkError, match="damper c must be finite"):
        layout("Ly1", c=np.inf)


def test_series_node_without_inertia_or_stiffness():
    # c1 — (c2 ∥ (c3 — b)): the node after c1 is reached only by dampers
    net = Network(
        series(damper("c1"), parallel(damper("c2"), series(damper("c3"), inerter("b")))),
        {"c1": 1e3, "c2": 2e3, "c3": 3e3, "b": 500.0},
        "bad",
    )
    with pytest.raises(
        NetworkError,
        match=r"internal node with no inertia and no stiffness"
        r".*c\[c1\]",
    ):
        net.port_model()


def test_like_elements_in_series_merge_instead_of_making_nodes():
    net = Network(series(damper("c1"), damper("c2")), {"c1": 1e3, "c2": 3e3})
    assert net.port_model().nnode == 0
    np.testing.assert_allclose(net.admittance(S), 750.0 + 0 * S, rtol=RTOL)


def test_rigid_network_rejected():
    net = Network(parallel(spring("k"), damper("c")), {"k": np.inf, "c": 1.0})
    with pytest.raises(NetworkError, match="rigid"):
        net.port_model()


def test_terminal_naming_a_missing_joint():
    import mujoco

    from railmj.core.errors import ModelError
    from railmj.core.paths import mjcf_path
    from railmj.networks.realise import add_network

    spec = mujoco.MjSpec.from_file(str(mjcf_path("two_mass_b", "model.xml")))
    with pytest.raises(ModelError, match=r"terminal names joint 'x9', which is not in the model"):
        add_network(spec, layout("L1"), ({"x1": 1.0}, {"x9": 1.0}), "bad")
    with pytest.raises(ModelError, match="cancel"):
        add_network(spec, layout("L1"), ({"x1": 1.0}, {"x1": 1.0}), "bad")
