"""Linearisation (railmj.analysis.linearisation): the eigenvalues of the linearised
MuJoCo model against the independent analytic 6-DOF model in tests/reference.
"""

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from railmj.analysis.linear import linearise, vehicle_at
from tests.analysis.common import LY1, LY6, params
from tests.reference import two_axle as ref


def match(ref_ev, sim_ev):
    """Relative distance of each analytic eigenvalue to its assigned MuJoCo eigenvalue.

    The realised model has more states than the analytic one (left and right axle-box
    networks separately, flywheel couplings, network drift), so each analytic
    eigenvalue is paired one-to-one with the closest MuJoCo eigenvalues (Hungarian)."""
    ref_ev = ref_ev[np.abs(ref_ev) > 1e-6]
    cost = np.abs(ref_ev[:, None] - sim_ev[None, :]) / np.abs(ref_ev)[:, None]
    r, c = linear_sum_assignment(cost)
    return cost[r, c]


@pytest.mark.python_path
@pytest.mark.parametrize("layout,lat", [("Ly1", LY1), ("Ly6", LY6)])
@pytest.mark.parametrize("V", [10.0, 20.0, 31.0])
def test_eigenvalues_match_analytic_model(layout, lat, V):
    lin = linearise(vehicle_at(params(layout, lat), V))
    sim = np.array([m.eigenvalue for m in lin.modes()])
    err = match(ref.eigenvalues(V, lateral_layout=layout, lateral_params=lat), sim)
    # 1 % (the issue's tolerance); measured <= 5e-4: the flywheel couplings' 1e-4
    # compliance and rounding of the central differences (exact for a linear model)
    assert err.max() < 0.01, f"{layout} at {V} m/s: worst eigenvalue error {err.max():.2e}"
