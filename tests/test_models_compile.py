"""Tier A: every shipped MJCF model, bare and with its networks realised, compiles and
runs 1 s of simulated time without a MuJoCo warning."""

from pathlib import Path

import mujoco
import pytest

from railmj.modelcheck import load_model, run_warnings
from railmj.models.two_mass import build_model_a, build_model_b
from railmj.realise import InerterCoupling

MJCF = Path(__file__).resolve().parents[1] / "mjcf"
FILES = sorted(MJCF.glob("*/*.xml"))


def test_there_are_shipped_models():
    assert len(FILES) >= 2


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(MJCF)) for p in FILES])
def test_shipped_file_runs_without_warnings(path):
    model = load_model(path)
    assert run_warnings(model, 1.0) == {}


def _excite(model):
    d = mujoco.MjData(model)
    d.ctrl[:] = 1.0e4
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, d)
    return {i: d.warning[i].number for i in range(len(d.warning)) if d.warning[i].number}


@pytest.mark.parametrize("lay", ["L1", "L2", "L3", "L4", "L5", "L6", "GN1", "GN2"])
def test_realised_two_mass_b_runs_without_warnings(lay):
    from railmj.layouts import layout

    net = (
        layout(lay)
        if lay.startswith("L")
        else layout(lay, ky=2.55e5, k1=3e5, k2=4e5, k3=5e5, k4=6e5, c=2e4, b=3e3)
    )
    tm = build_model_b(net)
    assert _excite(tm.model) == {}


def test_realised_two_mass_a_runs_without_warnings():
    for coupling in (None, InerterCoupling(end_stiffness=2e7, end_damping=1e4)):
        assert _excite(build_model_a(coupling=coupling).model) == {}
