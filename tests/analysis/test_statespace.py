"""railmj.analysis.statespace: the frequency responses of a VehicleStateSpace (the modal
sum, and the direct solves it falls back to) against the definition C (jw - A)^-1 B
solved directly, and against closed forms of small systems (real modes only, a
defective A).
"""

import numpy as np
import pytest

from tests.analysis.common import LY6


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
        lat = {"layout": "Ly6", **LY6}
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

    lat = {"layout": "Ly6", **LY6}
    lin = linearise(vehicle_at(load_vehicle_params(None, {"suspension": {"lateral": lat}}), 31.0))
    f = np.geomspace(0.05, 40.0, 200)
    modal = lin.frf(f, component="lateral")
    assert lin.modal
    lin._modal_cache = ()  # as if the eigenvector check had failed
    direct = lin.frf(f, component="lateral")
    assert not lin.modal
    np.testing.assert_allclose(direct, modal, rtol=0, atol=1e-9 * np.abs(modal).max())
