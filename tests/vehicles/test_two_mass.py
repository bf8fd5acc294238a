"""Tier C: the realised networks against the ideal equations (vehicles.md §A, §B).

Two references: the package's own (railmj.networks.analytic, which `railmj validate` uses) and
the independent one in tests/reference, written from shared/reference without the
simulator's code. Tolerances are justified in railmj/vehicles/two_mass_checks.py's docstring
and next to each assertion.
"""

import numpy as np
import pytest

from railmj.networks.analytic import Harmonic, Step
from railmj.networks.realise import InerterCoupling
from railmj.vehicles.two_mass import (
    analytic_model_b,
    build_model_a,
    build_model_b,
    lm_from_vvt,
    peak_error,
    simulate_two_mass,
)
from railmj.vehicles.two_mass_checks import FORCINGS, V_EXAMPLE
from tests.reference import two_mass as indep

LAYOUTS = ["L1", "L2", "L3", "L4", "L5", "L6"]


@pytest.mark.parametrize("lay", LAYOUTS)
@pytest.mark.parametrize("forcing", sorted(FORCINGS))
def test_model_b_against_package_reference(lay, forcing):
    f = FORCINGS[forcing]
    sim = simulate_two_mass(build_model_b(lay), 10.0, f)
    ref = analytic_model_b(lay).response(sim["t"], f)
    for k in range(2):
        # 1 % of peak: see railmj/vehicles/two_mass_checks.py (first-order step, omega dt ~ 5e-3)
        assert peak_error(sim["q"][:, k], ref["q"][:, k]) < 0.01, f"{lay} x{k + 1}"
        assert peak_error(sim["v"][:, k], ref["v"][:, k]) < 0.01, f"{lay} v{k + 1}"


def test_values_change_without_recompile():
    """Element values written into the compiled model equal a fresh build."""
    f = FORCINGS["step"]
    tm = build_model_b("L6")
    tm.networks[0].set_values(ks=4.0e5, cs=3.0e4, bs=5.0e3, bs2=1.0e3)
    changed = simulate_two_mass(tm, 2.0, f)
    from railmj.networks.layouts import layout

    fresh = simulate_two_mass(
        build_model_b(layout("L6", ks=4.0e5, cs=3.0e4, bs=5.0e3, bs2=1.0e3)), 2.0, f
    )
    # same model numbers -> same floating-point operations
    np.testing.assert_allclose(changed["q"], fresh["q"], rtol=0, atol=1e-14)


def test_topology_change_needs_rebuild():
    from railmj.core.errors import NetworkError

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


# --------------------------------------------------- against the independent reference


INDEP_FORCING = {
    "harmonic": {
        "Fs1": {"type": "harmonic", "amplitude": 1.0e4, "frequency": 1.2, "phase": 0.0},
        "Fs2": {"type": "harmonic", "amplitude": 1.5e3, "frequency": 3.1, "phase": 0.4},
    },
    "step": {"Fs1": 1.0e4, "Fs2": 1.5e3},
}


@pytest.mark.parametrize("lay", LAYOUTS)
@pytest.mark.parametrize("forcing", sorted(FORCINGS))
def test_model_b_against_independent_reference(lay, forcing):
    sim = simulate_two_mass(build_model_b(lay), 10.0, FORCINGS[forcing])
    ref = indep.model_b_response(sim["t"], lay, INDEP_FORCING[forcing])
    for k, q in enumerate(("x1", "x2")):
        # 1 % of peak (the floor; measured 1e-9 .. 3e-4; railmj/vehicles/two_mass_checks.py)
        assert peak_error(sim["q"][:, k], ref[q]) < 0.01, f"{lay} {forcing} {q}"


def test_location_matrix_against_independent_reference():
    V = V_EXAMPLE
    f = FORCINGS["harmonic"]
    ref = None
    for loc in (V, lm_from_vvt(V @ V.T, "eig"), lm_from_vvt(V @ V.T, "svd")):
        sim = simulate_two_mass(build_model_b("L6", location=loc), 10.0, f)
        if ref is None:
            ref = indep.model_b_response(sim["t"], "L6", INDEP_FORCING["harmonic"], location=V)
        for k, q in enumerate(("x1", "x2")):
            assert peak_error(sim["q"][:, k], ref[q]) < 0.01, q


def test_model_a_against_independent_reference():
    from railmj.vehicles.two_mass_checks import COMPLIANT_END_STIFFNESS

    force = {"F_ext": Step(1.0e4)}
    sim = simulate_two_mass(build_model_a(), 5.0, force)
    ref = indep.model_a_response(sim["t"], force=1.0e4)
    # ideal inerter: 1 % of peak of mass 1's velocity (measured 3e-4)
    assert peak_error(sim["v"][:, 0], ref["v1"]) < 0.01
    # compliant coupling, no end damping: the independent ideal-plus-end-stiffness model
    # (with the coupling's physical values) predicts the ringing within 5 % of peak
    tm = build_model_a(coupling=InerterCoupling(end_stiffness=COMPLIANT_END_STIFFNESS))
    end = tm.networks[0].coupling_equivalents()[0]
    simc = simulate_two_mass(tm, 5.0, force)
    refc = indep.model_a_response(
        sim["t"],
        force=1.0e4,
        end_stiffness=end["end_stiffness"],
        end_damping=end["end_damping"],
        end_inertance=end["end_inertance"],
    )
    assert peak_error(simc["v"][:, 0], refc["v1"]) < 0.05
    assert peak_error(simc["a"][:, 0], refc["a1"]) < 0.05
    # and the ringing is really there: the ideal model misses it by far more than 5 %
    assert peak_error(simc["a"][:, 0], ref["a1"]) > 0.2


def test_frequency_response_against_independent_reference():
    f = np.array([0.3, 1.0, 2.5, 7.0, 15.0])
    for lay in LAYOUTS:
        lm = analytic_model_b(lay)
        for inp in ("Fs1", "Fs2"):
            for k, q in enumerate(("x1", "x2")):
                ours = lm.frequency_response(f, inp, k)
                theirs = indep.model_b_frequency_response(f, lay, input=inp, output=q)
                np.testing.assert_allclose(ours, theirs, rtol=1e-9, err_msg=f"{lay} {inp}->{q}")


def test_time_response_of_package_reference_is_its_frequency_response():
    """Harmonic steady state of the time-domain solution = the frequency response."""
    lm = analytic_model_b("L6")
    t = np.arange(0, 60.0, 1e-3)
    resp = lm.response(t, {"Fs1": Harmonic(1.0, 2.0)})
    H = lm.frequency_response([2.0], "Fs1", 0)[0]
    tail = t > 50
    steady = np.imag(H * np.exp(1j * 2 * np.pi * 2.0 * t[tail]))
    np.testing.assert_allclose(resp["q"][tail, 0], steady, atol=1e-9 * abs(H))
