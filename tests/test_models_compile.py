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


LY = {
    "Ly1": {"Ky": 2.555e5, "c": 1.51e4},
    "Ly2": {"Ky": 2.555e5, "c": 1.51e4, "bp": 300.0},
    "Ly3": {"Ky": 2.555e5, "k": 6e5, "c": 2e4},
    "Ly4": {"Ky": 2.555e5, "k": 6e5, "c": 2e4, "bp": 400.0},
    "Ly5": {"Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0},
    "Ly6": {"Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0},
}


@pytest.mark.parametrize("lay", sorted(LY))
def test_exported_two_axle_models_compile_and_run(tmp_path, lay):
    """railmj export-model writes the realised vehicle; it compiles on its own, shows its
    flywheels, and runs 1 s in plain MuJoCo without a warning."""
    from clihelp import railmj

    sets = [f"--set=vehicle.suspension.lateral.layout={lay}"] + [
        f"--set=vehicle.suspension.lateral.{k}={v}" for k, v in LY[lay].items()
    ]
    out = tmp_path / f"{lay}.xml"
    r = railmj("export-model", *sets, "--out", out)
    assert r.returncode == 0, r.stderr
    model = load_model(out)
    n_inerters = {"Ly2": 1, "Ly4": 1, "Ly5": 1, "Ly6": 2}.get(lay, 0)
    flywheels = [model.body(i).name for i in range(model.nbody) if "flywheel" in model.body(i).name]
    assert len(flywheels) == 4 * n_inerters  # one per inerter per axle box
    assert run_warnings(model, 1.0) == {}
