"""railmj.optimise.model: a searched parameter's map between CMA-ES's normalised [0, 1]
and its physical value (linear, logarithmic, with the ends standing for 0 and inf)."""

import math

import pytest

from railmj.optimise.model import Job, Parameter


def test_a_linear_parameter_maps_its_range_onto_the_unit_interval():
    p = Parameter("suspension.lateral.c", 1.0e3, 5.0e4, "N s/m", log=False)
    assert p.to_physical(0.0) == 1.0e3 and p.to_physical(1.0) == 5.0e4
    assert p.to_physical(0.5) == pytest.approx(2.55e4, rel=1e-15)
    assert p.to_unit(2.55e4) == pytest.approx(0.5, rel=1e-15)
    # CMA-ES may ask outside [0, 1]: the value is held at the bounds
    assert p.to_physical(-0.3) == 1.0e3 and p.to_physical(7.0) == 5.0e4


def test_a_log_parameter_is_uniform_in_decades_and_round_trips():
    p = Parameter("suspension.lateral.bp", 1.0, 1.0e4, "kg", log=True)
    # four decades: each quarter of the unit interval is one decade
    for u, x in ((0.0, 1.0), (0.25, 10.0), (0.5, 100.0), (0.75, 1.0e3), (1.0, 1.0e4)):
        assert p.to_physical(u) == pytest.approx(x, rel=1e-12)
        assert p.to_unit(x) == pytest.approx(u, abs=1e-12)
    for u in (0.1, 0.37, 0.9):
        assert p.to_unit(p.to_physical(u)) == pytest.approx(u, abs=1e-12)


def test_a_spring_with_limits_reaches_zero_and_infinity():
    """With ``limits`` the first and last LIMIT_BAND of the unit interval stand for 0
    and inf; the range between maps onto the bounds (log here) and round-trips."""
    p = Parameter("suspension.lateral.k1", 1.0e4, 1.0e7, "N/m", log=True, limits=True)
    b = Parameter.LIMIT_BAND
    assert 0.0 < b < 0.5
    assert p.to_physical(0.0) == 0.0 and p.to_physical(0.5 * b) == 0.0
    assert p.to_physical(1.0) == math.inf and p.to_physical(1.0 - 0.5 * b) == math.inf
    assert p.to_physical(b) == pytest.approx(1.0e4, rel=1e-12)
    assert p.to_physical(1.0 - b) == pytest.approx(1.0e7, rel=1e-12)
    assert p.to_physical(0.5) == pytest.approx(10**5.5, rel=1e-12)  # mid-band, mid-decades
    # the bounds too: an initial value at max starts at max, not at inf (in floating
    # point b + (1 - 2 b) is above 1 - b)
    for x in (1.0e4, 3.0e5, 1.0e7):
        u = p.to_unit(x)
        assert b <= u <= 1.0 - b
        assert p.to_physical(u) == pytest.approx(x, rel=1e-12)


def test_a_job_is_run_as_its_resolved_source():
    job = Job("j", "frequency", {"kind": "rms"}, {}, [], {}, {}, source={"job": {"name": "j"}})
    assert job.resolved() == {"job": {"name": "j"}}
    assert job.sweep == {} and job.assess == {}
