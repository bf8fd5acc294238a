"""railmj.optimise.design: a candidate's values into its run config, the paths and
units of the vehicle values a job may search, the static stiffness of a network."""

import math

import numpy as np
import pytest

from railmj.core.errors import ConfigError
from railmj.optimise import candidate_config, static_stiffness
from railmj.optimise.design import _expand, _value_unit, _vehicle_table
from railmj.optimise.model import Parameter
from railmj.sim.runconfig import resolve_config
from tests.optimise.jobs import BASE


def test_a_candidates_values_land_in_the_run_config_it_builds():
    """Each physical value at its dotted path under ``vehicle``; a new layout keeps only
    the elements it has (Ly1's c, not Ly2's bp); the base is not changed; the config
    resolves to a vehicle holding exactly those values."""
    base = {**BASE, "vehicle": {"contact": {"conicity": 0.3}}}
    params = [
        Parameter("suspension.lateral.c", 1e3, 1e5, "N s/m", log=False),
        Parameter("contact.mu", 0.1, 0.6, "-", log=False),
    ]
    over = {"suspension": {"lateral": {"layout": "Ly1", "Ky": 3.0e5, "bp": 650.0}}}
    cfg = candidate_config(base, over, params, [2.5e4, 0.4])
    assert cfg["vehicle"]["suspension"]["lateral"] == {"layout": "Ly1", "Ky": 3.0e5, "c": 2.5e4}
    assert cfg["vehicle"]["contact"] == {"conicity": 0.3, "mu": 0.4}
    assert cfg["track"] == BASE["track"] and cfg["simulation"] == BASE["simulation"]
    assert base["vehicle"] == {"contact": {"conicity": 0.3}}  # a copy was changed
    veh = resolve_config(cfg).vehicle
    assert veh["suspension"]["lateral"]["c"] == 2.5e4 and veh["suspension"]["lateral"]["Ky"] == 3e5
    assert veh["contact"]["mu"] == 0.4 and veh["contact"]["conicity"] == 0.3
    with pytest.raises(ValueError):  # one value per parameter
        candidate_config(base, over, params, [2.5e4])


def test_the_values_a_job_may_search_and_their_units():
    design = _vehicle_table({}, {"suspension": {"lateral": {"layout": "Ly2"}}})
    assert design["suspension"]["lateral"]["layout"] == "Ly2"
    assert design["suspension"]["longitudinal"]["Kx"] == 1.0e6  # the data file's
    assert _expand("lateral.bp") == "suspension.lateral.bp"
    assert _expand("contact.mu") == "contact.mu"
    assert _value_unit("w", "lateral.bp", design) == ("suspension.lateral.bp", "kg")
    assert _value_unit("w", "lateral.c", design) == ("suspension.lateral.c", "N s/m")
    assert _value_unit("w", "longitudinal.Kx", design) == ("suspension.longitudinal.Kx", "N/m")
    assert _value_unit("w", "contact.conicity", design) == ("contact.conicity", "-")
    with pytest.raises(ConfigError, match="w: layout Ly2 has no element 'k'; its elements"):
        _value_unit("w", "lateral.k", design)
    with pytest.raises(ConfigError, match="w: railmj can search or sweep suspension elements"):
        _value_unit("w", "carbody.mass", design)
    with pytest.raises(ConfigError, match="w: expected <site>.<element>"):
        _value_unit("w", "suspension.roof.k", design)


def test_static_stiffness_of_series_and_parallel_springs():
    """Parallel springs add; series springs add as reciprocals; a damper or an inerter
    carries no static load (in series it opens the branch), a rigid link (inf) in series
    leaves the other spring, rigid links alone are rigid."""
    from railmj.networks.network import damper, inerter, parallel, series, spring

    k = {"a": 2.0e5, "b": 3.0e5, "c": 1.0e4, "m": 500.0, "r": math.inf, "s": math.inf}
    assert static_stiffness(parallel(spring("a"), spring("b"), damper("c")), k) == 5.0e5
    assert static_stiffness(series(spring("a"), spring("b")), k) == pytest.approx(1.2e5)
    assert static_stiffness(parallel(spring("a"), series(spring("b"), damper("c"))), k) == 2.0e5
    assert static_stiffness(series(spring("b"), inerter("m")), k) == 0.0
    assert static_stiffness(series(spring("a"), spring("r")), k) == pytest.approx(2.0e5, rel=1e-15)
    assert static_stiffness(series(spring("r"), spring("s")), k) == math.inf


@pytest.mark.parametrize(
    "name,values",
    [
        ("S1", {"kby": 1.752e6, "cby": 5.0e4, "k1y": 1.0e7}),
        ("GN1", {"ky": 1.752e6, "k1": math.inf, "k2": 2.87e6, "k3": math.inf, "k4": 6.9e6,
                 "c": 5.0e4, "b": 5.7e3}),
        ("GN1", {"ky": 1.752e6, "k1": 3.0e6, "k2": 4.0e6, "k3": 0.0, "k4": 0.0,
                 "c": 5.0e4, "b": 5.7e3}),
        ("GN2", {"ky": 1.752e6, "k1": 3.0e6, "k2": 0.0, "k3": 2.0e6, "k4": 5.0e6,
                 "c": 5.0e4, "b": 5.7e3}),
        ("GN2", {"ky": 1.752e6, "k1": math.inf, "k2": 0.0, "k3": 0.0, "k4": 5.0e6,
                 "c": 5.0e4, "b": 5.7e3}),
        ("Ly6", {"Ky": 2.555e5, "k": 2.0e5, "c": 3.8e4, "b": 4.3e3, "bp": 835.0}),
    ],
)  # fmt: skip
def test_static_stiffness_is_the_zero_frequency_limit_of_the_admittance(name, values):
    """The static-stiffness constraint's value against the network's own admittance:
    ``s Y(s)`` as s -> 0 (at s = 1e-9 1/s, where the dampers and inerters add
    c s <= 5e-5 N/m, 3e-11 of the stiffness; tolerance 1e-9)."""
    from railmj.networks.layouts import layout
    from railmj.optimise import static_stiffness

    net = layout(name, **values)
    limit = float(np.real(1e-9 * net.admittance(np.array([1e-9]))[0]))
    assert static_stiffness(net.topology, net.values) == pytest.approx(limit, rel=1e-9)
