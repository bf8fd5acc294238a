"""Tier C: the realised networks against the ideal equations (vehicles.md §A, §B).

Two references: the package's own (railmj.analytic, which `railmj validate` uses) and
the independent one in tests/analytic, written from shared/reference without the
simulator's code. Tolerances are justified in railmj/validate.py's docstring and next
to each assertion.
"""

import numpy as np
import pytest

from railmj.models.two_mass import (
    analytic_model_b,
    build_model_a,
    build_model_b,
    peak_error,
    simulate_two_mass,
)
from railmj.realise import InerterCoupling
from railmj.validate import (
    FORCINGS,
    location_checks,
    model_a_checks,
)

LAYOUTS = ["L1", "L2", "L3", "L4", "L5", "L6"]


def test_model_a_checks_pass():
    for c in model_a_checks():
        assert c.passed, c.line()


def test_location_checks_pass():
    for c in location_checks():
        assert c.passed, c.line()


@pytest.mark.parametrize("lay", LAYOUTS)
@pytest.mark.parametrize("forcing", sorted(FORCINGS))
def test_model_b_against_package_reference(lay, forcing):
    f = FORCINGS[forcing]
    sim = simulate_two_mass(build_model_b(lay), 10.0, f)
    ref = analytic_model_b(lay).response(sim["t"], f)
    for k in range(2):
        # 1 % of peak: see railmj/validate.py (first-order step, omega dt ~ 5e-3)
        assert peak_error(sim["q"][:, k], ref["q"][:, k]) < 0.01, f"{lay} x{k + 1}"
        assert peak_error(sim["v"][:, k], ref["v"][:, k]) < 0.01, f"{lay} v{k + 1}"


def test_values_change_without_recompile():
    """Element values written into the compiled model equal a fresh build."""
    f = FORCINGS["step"]
    tm = build_model_b("L6")
    tm.networks[0].set_values(ks=4.0e5, cs=3.0e4, bs=5.0e3, bs2=1.0e3)
    changed = simulate_two_mass(tm, 2.0, f)
    from railmj.layouts import layout

    fresh = simulate_two_mass(
        build_model_b(layout("L6", ks=4.0e5, cs=3.0e4, bs=5.0e3, bs2=1.0e3)), 2.0, f
    )
    # same model numbers -> same floating-point operations
    np.testing.assert_allclose(changed["q"], fresh["q"], rtol=0, atol=1e-14)


def test_topology_change_needs_rebuild():
    from railmj.errors import NetworkError

    tm = build_model_b("L6")
    with pytest.raises(NetworkError, match="rebuild the model"):
        tm.networks[0].set_values(bs=0.0)


def test_coupling_mapping_is_physical():
    tm = build_model_a(
        coupling=InerterCoupling(end_stiffness=3e6, end_damping=2e3, end_inertance=5.0)
    )
    eq = tm.networks[0].coupling_equivalents()[0]
    assert eq["end_stiffness"] == pytest.approx(3e6, rel=1e-12)
    assert eq["end_damping"] == pytest.approx(2e3, rel=1e-12)
    assert eq["end_inertance"] == pytest.approx(5.0, rel=1e-12)
