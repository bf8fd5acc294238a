"""railmj.networks.realise: a network realised in MuJoCo applies the force its
elements define (docs/networks.md, "Realisation in MuJoCo"), checked on two sliding
masses against the closed forms: a spring and a damper on the tendon of the extension,
a spring and damper in series as a first-order actuator (time constant c/k), an inerter
as a flywheel ``J = b r²`` adding ``b`` to the inertia; the soft coupling's parameters
invert; values change in place unless the topology would."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from railmj.core.callbacks import NetworkControls, control_callback
from railmj.core.errors import ModelError, NetworkError, ParameterError
from railmj.networks.layouts import layout
from railmj.networks.realise import (
    InerterCoupling,
    add_network,
    coupling_equivalent,
    integrator_enum,
)

MA, MB = 100.0, 300.0  # kg


def _spec(dt=1e-3):
    spec = mujoco.MjSpec()
    spec.option.timestep = dt
    spec.option.gravity = [0.0, 0.0, 0.0]
    for name, m, y in (("A", MA, 0.0), ("B", MB, 1.0)):
        body = spec.worldbody.add_body(name=name, pos=[0, y, 0])
        body.mass = m
        body.inertia = [1.0, 1.0, 1.0]
        body.add_joint(name=name.lower(), type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.1, 0, 0], mass=0,
                      contype=0, conaffinity=0)  # fmt: skip
    return spec


def _build(net, terminals=("a", "b"), **kw):
    spec = _spec()
    h = add_network(spec, net, terminals, "n", **kw)
    m = spec.compile()
    return m, mujoco.MjData(m), h.bind(m)


def _forward(m, d, bound=None):
    if bound is not None and bound.maxwell_actuators.size:
        with control_callback(NetworkControls([bound])):
            mujoco.mj_forward(m, d)
    else:
        mujoco.mj_forward(m, d)


def test_spring_and_damper_act_on_the_extension():
    """Ly1 = Ky ∥ c between A and B: the force on A is ``-(Ky x + c x')`` with the
    extension ``x = q_a - q_b``, equal and opposite on B."""
    Ky, c = 2.5e5, 1.5e4
    m, d, bound = _build(layout("Ly1", Ky=Ky, c=c))
    d.qpos[:] = [0.003, -0.001]
    d.qvel[:] = [0.02, 0.05]
    _forward(m, d)
    x, xd = 0.004, -0.03
    f = -(Ky * x + c * xd)
    np.testing.assert_allclose(d.qfrc_passive, [f, -f], rtol=1e-12)


def test_a_terminal_combination_scales_the_extension():
    """A terminal ``{a: 2, b: -1}`` to the ground: extension ``2 q_a - q_b``, forces
    ``-k x`` times each coefficient."""
    k = 1e5
    m, d, bound = _build(layout("spring", k=k), terminals={"a": 2.0, "b": -1.0})
    d.qpos[:] = [0.01, 0.005]
    _forward(m, d)
    x = 2 * 0.01 - 0.005
    np.testing.assert_allclose(d.qfrc_passive, [-2 * k * x, k * x], rtol=1e-12)


def test_series_spring_damper_is_a_first_order_element():
    """maxwell = k — c: with the damper's extension u (the actuator's activation) the
    force is ``-k (x - u)`` and ``u' = (x - u) k / c`` (the damper carries the spring's
    force), exact with no internal node."""
    k, c = 4e5, 2e4
    m, d, bound = _build(layout("maxwell", k=k, c=c))
    assert m.nq == 2 and m.nu == 1 and m.na == 1  # no node: one actuator state
    d.qpos[:] = [0.006, 0.001]
    d.act[:] = [0.002]
    _forward(m, d, bound)
    x, u = 0.005, 0.002
    f = -k * (x - u)
    np.testing.assert_allclose(d.qfrc_actuator, [f, -f], rtol=1e-12)
    np.testing.assert_allclose(d.act_dot, [(x - u) * k / c], rtol=1e-12)


def test_an_inerter_adds_its_inertance():
    """An inerter b from A to the ground: a flywheel of inertia ``b r²`` held to the
    extension by the soft tendon equality. A force F on A accelerates it at
    ``F / (m_A + b_eff)``: the ideal ``b`` in series with the regularisation's inerter
    ``1/R``, ``R = (1 - d)/d A`` (InerterCoupling: d = 0.9999 by default, ``A = 1/m_A +
    1/b`` the constraint's inverse inertia), so ``b_eff = b / (1 + b R)``."""
    b, r = 500.0, 0.1
    m, d, bound = _build(layout("Ly2", Ky=0.0, c=0.0, bp=b), terminals="a")
    fly = m.body("n/flywheel0").id
    np.testing.assert_allclose(m.body_inertia[fly], [b * r * r] * 3, rtol=1e-12)
    F = 1.0e3
    d.qfrc_applied[0] = F
    _forward(m, d)
    imp = 0.9999
    R = (1 - imp) / imp * (1 / MA + 1 / b)
    b_eff = b / (1 + b * R)
    assert d.qacc[0] == pytest.approx(F / (MA + b_eff), rel=1e-9)
    assert abs(b_eff / b - 1) < 1e-3  # near-rigid: the realised inertance is close to b
    assert d.qacc[1] == pytest.approx(0.0, abs=1e-9)  # B is not connected
    assert bound.flywheel_qpos == [m.jnt_qposadr[m.joint("n/flywheel0/theta").id]]
    eq = bound.coupling_equivalents()[0]
    assert eq["end_inertance"] == pytest.approx(1 / R, rel=1e-9)


def test_set_values_changes_the_compiled_model_in_place():
    m, d, bound = _build(layout("Ly1", Ky=1e5, c=1e3))
    bound.set_values(Ky=3e5, c=2e3)
    d.qpos[:] = [0.01, 0.0]
    d.qvel[:] = [0.1, 0.0]
    _forward(m, d)
    assert d.qfrc_passive[0] == pytest.approx(-(3e5 * 0.01 + 2e3 * 0.1), rel=1e-12)
    m2, d2, b2 = _build(layout("maxwell", k=4e5, c=2e4))
    b2.set_values(k=1e5, c=1e4)
    d2.qpos[:] = [0.004, 0.0]
    _forward(m2, d2, b2)
    np.testing.assert_allclose(d2.act_dot, [0.004 * 1e5 / 1e4], rtol=1e-12)


def test_a_value_that_changes_the_topology_needs_a_rebuild():
    _, _, bound = _build(layout("Ly3", Ky=1e5, k=2e5, c=1e4))
    with pytest.raises(NetworkError, match="changes its topology.*rebuild"):
        bound.set_values(k=math.inf)


def test_terminals_that_cancel_or_name_no_joint_are_refused():
    with pytest.raises(ModelError, match="cancel"):
        add_network(_spec(), layout("spring", k=1.0), ({"a": 1.0}, {"a": 1.0}), "x")
    with pytest.raises(ModelError, match="'zz'.*not in the model"):
        add_network(_spec(), layout("spring", k=1.0), "zz", "x")


def test_coupling_parameters_invert():
    """solver_params and coupling_equivalent are inverses (docs: the soft constraint is
    a spring k_ref/R, a damper b_ref/R and an inerter 1/R)."""
    for invweight in (1e-3, 0.02):
        c = InerterCoupling(end_stiffness=5e7, end_damping=2e4, end_inertance=0.5)
        solref, solimp = c.solver_params(invweight)
        got = coupling_equivalent(solref, solimp, invweight)
        assert got["end_stiffness"] == pytest.approx(5e7, rel=1e-10)
        assert got["end_damping"] == pytest.approx(2e4, rel=1e-10)
        assert got["end_inertance"] == pytest.approx(0.5, rel=1e-10)
    # the default: near-rigid, impedance 0.9999
    solref, solimp = InerterCoupling().solver_params(0.01)
    assert list(solref) == [0.02, 1.0] and solimp[0] == solimp[1] == 0.9999


def test_coupling_refusals_name_fields_and_units():
    with pytest.raises(ParameterError, match=r"end_damping and end_inertance need an end_stiff"):
        InerterCoupling(end_damping=10.0)
    with pytest.raises(ParameterError, match=r"radius.*m"):
        InerterCoupling(radius=0.0)
    with pytest.raises(ParameterError, match="constant impedance"):
        coupling_equivalent([0.02, 1.0], [0.9, 0.95, 0.001, 0.5, 2.0], 0.1)


def test_integrator_names():
    assert integrator_enum("RK4") == mujoco.mjtIntegrator.mjINT_RK4
    assert integrator_enum("implicitfast") == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    with pytest.raises(ParameterError, match=r"one of \['euler', 'implicit'"):
        integrator_enum("leapfrog")
