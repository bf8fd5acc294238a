"""railmj.core.callbacks: MuJoCo's process-global control callback installed only inside
a block and restored on exit, even on error; an exception raised in the callback
re-raised at the block's end; native blocks sharing one installation and keeping a
Python callback out until they end; the network controls following their tendons."""

from __future__ import annotations

import threading
import time

import mujoco
import numpy as np
import pytest

from railmj.core.callbacks import NetworkControls, control_callback, native_callback
from railmj.core.errors import SimulationError
from railmj.networks.layouts import layout
from railmj.networks.realise import add_network

XML = """<mujoco><worldbody><body><joint name="x" type="slide" axis="1 0 0"/>
<geom size="0.1" mass="1"/></body></worldbody></mujoco>"""


@pytest.fixture
def md():
    m = mujoco.MjModel.from_xml_string(XML)
    return m, mujoco.MjData(m)


@pytest.fixture(autouse=True)
def no_callback_left():
    assert mujoco.get_mjcb_control() is None
    yield
    assert mujoco.get_mjcb_control() is None, "a test left a callback installed"


def test_the_callback_runs_inside_the_block_only(md):
    m, d = md
    calls = []

    def fn(m_, d_):
        calls.append(d_.time)
        d_.qfrc_applied[0] = 7.0

    with control_callback(fn):
        assert mujoco.get_mjcb_control() is not None
        mujoco.mj_forward(m, d)
    assert len(calls) == 1 and d.qacc[0] == pytest.approx(7.0)
    mujoco.mj_forward(m, d)
    assert len(calls) == 1


def test_the_previous_callback_is_restored_even_on_error(md):
    m, d = md

    def outer(m_, d_):
        d_.qfrc_applied[0] = 1.0

    def inner(m_, d_):
        d_.qfrc_applied[0] = 2.0

    with control_callback(outer):
        with pytest.raises(RuntimeError, match="boom"), control_callback(inner):
            raise RuntimeError("boom")
        mujoco.mj_forward(m, d)
        assert d.qfrc_applied[0] == 1.0  # the outer one is back


@pytest.mark.parametrize("exc", [SimulationError("diverged"), ValueError("bad value")])
def test_an_exception_in_the_callback_is_raised_at_the_end(md, exc):
    """MuJoCo cannot carry a Python exception through its C code: the first one is
    stored, the callback is not called again, and the exception is raised on exit."""
    m, d = md
    calls = []

    def fn(m_, d_):
        calls.append(1)
        raise exc

    with pytest.raises(type(exc), match=str(exc)), control_callback(fn):
        for _ in range(5):
            mujoco.mj_step(m, d)
    assert len(calls) == 1


def test_network_controls_follow_their_tendons():
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="A")
    body.add_joint(name="a", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    body.add_geom(size=[0.1, 0, 0], mass=1.0)
    handles = [add_network(spec, layout("maxwell", k=1e5, c=1e3), {"a": s}, f"n{i}")
               for i, s in enumerate((1.0, -3.0))]  # fmt: skip
    m = spec.compile()
    d = mujoco.MjData(m)
    bound = [h.bind(m) for h in handles]
    controls = NetworkControls(bound)
    assert controls and list(controls.actuators) == [0, 1]
    d.qpos[0] = 0.02
    mujoco.mj_kinematics(m, d)
    mujoco.mj_tendon(m, d)
    controls(m, d)
    np.testing.assert_allclose(d.ctrl, [0.02, -0.06], rtol=1e-12)
    assert not NetworkControls([])


def _native_plan():
    from railmj.sim.forces import straight_force_tables
    from railmj.sim.native import NativeForces
    from railmj.sim.runconfig import resolve_config
    from railmj.vehicles import build_vehicle

    veh = build_vehicle(resolve_config({}).vehicle, 31.0, 1e-3, "rk4")
    d = mujoco.MjData(veh.model)
    return veh, d, NativeForces.from_tables(straight_force_tables(veh), d)


@pytest.mark.native
def test_native_blocks_share_one_installation_and_hold_python_callbacks_off():
    veh, d, plan = _native_plan()
    _, d2, plan2 = _native_plan()
    entered = threading.Event()
    with native_callback(plan):
        installed = mujoco.get_mjcb_control()
        assert installed is not None
        with native_callback(plan2):  # a second run at the same time: the same callback
            assert mujoco.get_mjcb_control() == installed
        assert mujoco.get_mjcb_control() == installed  # still used by the first

        def python_run():
            with control_callback(lambda m, d: None):
                entered.set()

        t = threading.Thread(target=python_run)
        t.start()
        time.sleep(0.2)
        assert not entered.is_set()  # waits for the native block to end
        d.qpos[veh.qadr("y1")] = 1e-3
        mujoco.mj_forward(veh.model, d)
        assert d.qfrc_applied[veh.dof("y1")] != 0.0  # the native forces are applied
    t.join(timeout=10)
    assert entered.is_set()


def test_a_model_compiles_on_another_thread_without_seeing_a_run_s_python_callback(md):
    """Compiling runs mj_forward, which calls the installed mjcb_control: a compilation
    on another thread while a Python callback block is in progress waits for the block
    to end, so the run's callback never sees the other model (which failed both: the
    compilation with "engine error: Python exception raised", simulate_many's threads)."""
    from railmj.core.callbacks import compile_spec

    m, d = md
    seen, compiled = [], []

    def fn(model, data):
        seen.append(model is m)

    def compile_other():
        spec = mujoco.MjSpec.from_string(
            "<mujoco><worldbody><body><joint type='slide'/><geom size='0.1'/></body>"
            "</worldbody></mujoco>"
        )
        compiled.append(compile_spec(spec))

    with control_callback(fn):
        t = threading.Thread(target=compile_other)
        t.start()
        time.sleep(0.3)  # the compilation is waiting for this block
        assert not compiled
        mujoco.mj_forward(m, d)
    t.join(timeout=30)
    assert compiled and compiled[0].nq == 1
    assert seen and all(seen)  # the callback saw its own model only
