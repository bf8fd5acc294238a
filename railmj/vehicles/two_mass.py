"""Validation models A and B (``docs/networks.md``, validation models).

The masses, joints and fixed springs live in ``mjcf/two_mass_a`` and
``mjcf/two_mass_b``; the suspension network is added here through MjSpec, so the same
code path that realises a vehicle's suspension is the one validated.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from railmj.core.callbacks import NetworkControls, compile_spec, control_callback
from railmj.core.errors import ModelError, ParameterError
from railmj.core.paths import mjcf_path
from railmj.core.schema import check_positive
from railmj.networks.analytic import Harmonic, LinearModel, Step
from railmj.networks.layouts import layout
from railmj.networks.network import Network, inerter, parallel, spring
from railmj.networks.realise import BoundNetwork, InerterCoupling, add_network, integrator_enum

__all__ = [
    "MODEL_A",
    "MODEL_B",
    "TwoMassModel",
    "build_model_a",
    "build_model_b",
    "simulate_two_mass",
    "analytic_model_a",
    "analytic_model_b",
    "location_columns",
]

#: validation model A
MODEL_A = {"m1": 1250.0, "m2": 15000.0, "b": 1000.0, "K": 0.35e6, "Ks": 2.5e6}
#: validation model B
MODEL_B = {"m1": 1250.0, "m2": 3000.0, "k1": 8e5, "k2": 9e5, "k3": 6.8e5, "c1": 6.3e4}


@dataclass
class TwoMassModel:
    """A compiled two-mass model with its realised networks bound."""

    model: mujoco.MjModel
    networks: list[BoundNetwork]
    joints: tuple[str, str] = ("x1", "x2")

    def qpos_index(self) -> list[int]:
        return [int(self.model.jnt_qposadr[self.model.joint(j).id]) for j in self.joints]

    def dof_index(self) -> list[int]:
        return [int(self.model.jnt_dofadr[self.model.joint(j).id]) for j in self.joints]


def _set_common(spec: mujoco.MjSpec, timestep: float, integrator: str, masses) -> None:
    spec.option.timestep = check_positive("timestep", timestep, "s")
    spec.option.integrator = integrator_enum(integrator)
    for body, m in zip(("mass1", "mass2"), masses, strict=True):
        spec.body(body).mass = check_positive(f"{body} mass", m, "kg")


def build_model_a(
    *,
    b: float = MODEL_A["b"],
    Ks: float = MODEL_A["Ks"],
    K: float = MODEL_A["K"],
    m1: float = MODEL_A["m1"],
    m2: float = MODEL_A["m2"],
    coupling: InerterCoupling | None = None,
    timestep: float = 1e-3,
    integrator: str = "rk4",
) -> TwoMassModel:
    """Model A: ``K`` to ground at mass 1, ``Ks ∥ b`` between the masses."""
    spec = mujoco.MjSpec.from_file(str(mjcf_path("two_mass_a", "model.xml")))
    _set_common(spec, timestep, integrator, (m1, m2))
    spec.tendon("K").stiffness = [check_positive("K", K, "N/m"), 0.0, 0.0]
    net = Network(parallel(spring("Ks"), inerter("b")), {"Ks": Ks, "b": b}, "Ks∥b")
    h = add_network(spec, net, ("x1", "x2"), "link", coupling=coupling)
    model = compile_spec(spec)
    return TwoMassModel(model, [h.bind(model)])


def location_columns(location) -> list[np.ndarray]:
    """Columns ``V[:, j]`` of a (2, r) location matrix; ``None`` means ``[1, -1]``."""
    if location is None:
        return [np.array([1.0, -1.0])]
    V = np.asarray(location, dtype=float)
    if V.ndim != 2 or V.shape[0] != 2 or not np.all(np.isfinite(V)):
        raise ParameterError(
            f"location matrix V must be a finite array of shape (2, r), got {np.shape(location)}"
        )
    return [V[:, j] for j in range(V.shape[1]) if np.any(V[:, j] != 0)]


def build_model_b(
    network: Network | str = "L1",
    *,
    location=None,
    coupling: InerterCoupling | None = None,
    timestep: float = 1e-3,
    integrator: str = "rk4",
    **overrides: float,
) -> TwoMassModel:
    """Model B with ``network`` (a Network or a layout name L1..L6) between the masses.

    ``location`` is a (2, r) matrix V: the network acts once on each column
    coordinate ``V[:, j] . x`` — the realisation of the location matrix ``Lm = V V^T``.
    ``overrides`` change model values (m1, m2, k1, k2, k3, c1).
    """
    p = {**MODEL_B}
    for k, v in overrides.items():
        if k not in p:
            raise ModelError(f"model B has no parameter {k!r}; parameters: {sorted(p)}")
        p[k] = v
    net = layout(network) if isinstance(network, str) else network
    spec = mujoco.MjSpec.from_file(str(mjcf_path("two_mass_b", "model.xml")))
    _set_common(spec, timestep, integrator, (p["m1"], p["m2"]))
    spec.tendon("k1c1").stiffness = [check_positive("k1", p["k1"], "N/m"), 0.0, 0.0]
    spec.tendon("k1c1").damping = [
        check_positive("c1", p["c1"], "N s/m", allow_zero=True),
        0.0,
        0.0,
    ]
    spec.tendon("k2").stiffness = [
        check_positive("k2", p["k2"], "N/m", allow_zero=True),
        0.0,
        0.0,
    ]
    spec.tendon("k3").stiffness = [
        check_positive("k3", p["k3"], "N/m", allow_zero=True),
        0.0,
        0.0,
    ]
    handles = []
    for j, col in enumerate(location_columns(location)):
        handles.append(
            add_network(
                spec,
                net,
                {"x1": col[0], "x2": col[1]},
                f"net{j}",
                coupling=coupling,
                flywheel_pos=(0.5 * j, 1.0, -1.0),
            )
        )
    model = compile_spec(spec)
    return TwoMassModel(model, [h.bind(model) for h in handles])


def _force_value(f, t: float) -> float:
    if isinstance(f, Step):
        return f.amplitude if t >= 0 else 0.0
    return float(f(t))


def simulate_two_mass(
    tm: TwoMassModel, duration: float, forcing: Mapping[str, Step | Harmonic]
) -> dict[str, np.ndarray]:
    """Run from rest; returns ``t``, ``q`` (n, 2), ``v`` (n, 2), ``a`` (n, 2).

    Forces are set through the model's motor actuators from an ``mjcb_control``
    callback, at every integrator stage: with RK4 at the stage time, with the one-stage
    integrators at the middle of the step (``t + dt/2``, which makes the zero-order hold
    of a harmonic force second-order accurate). A step force is exact from t = 0.
    Sample i is the state at ``t = i dt``; accelerations from ``mj_forward`` there.
    """
    m = tm.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    act = []
    for name, f in forcing.items():
        try:
            act.append((m.actuator(name).id, f))
        except KeyError:
            raise ModelError(
                f"no force input {name!r}; inputs: {[m.actuator(i).name for i in range(m.nu)]}"
            ) from None
    dt = m.opt.timestep
    shift = 0.0 if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 else 0.5 * dt
    controls = NetworkControls(tm.networks)
    sampling = [False]

    def control(m_, d_):
        controls(m_, d_)
        t = d_.time + (0.0 if sampling[0] else shift)
        for aid, f in act:
            d_.ctrl[aid] = _force_value(f, t)

    n = int(round(duration / dt)) + 1
    qi, di = tm.qpos_index(), tm.dof_index()
    q = np.empty((n, 2))
    v = np.empty((n, 2))
    a = np.empty((n, 2))
    t = np.arange(n) * dt
    with control_callback(control):
        for i in range(n):
            sampling[0] = True
            mujoco.mj_forward(m, d)
            sampling[0] = False
            q[i] = d.qpos[qi]
            v[i] = d.qvel[di]
            a[i] = d.qacc[di]
            if i + 1 < n:
                mujoco.mj_step(m, d)
    return {"t": t, "q": q, "v": v, "a": a}


def analytic_model_a(**p: float) -> LinearModel:
    """Ideal model A (model A) as a LinearModel with input ``F_ext`` on mass 2."""
    p = {**MODEL_A, **p}
    lm = LinearModel(
        M=np.diag([p["m1"], p["m2"]]),
        C=np.zeros((2, 2)),
        K=np.array([[p["K"], 0.0], [0.0, 0.0]]),
        inputs={"F_ext": np.array([0.0, 1.0])},
    )
    lm.add_network(
        Network(parallel(spring("Ks"), inerter("b")), {"Ks": p["Ks"], "b": p["b"]}),
        [1.0, -1.0],
    )
    return lm


def analytic_model_b(network: Network | str, location=None, **p: float) -> LinearModel:
    """Ideal model B (model B) with inputs ``Fs1``, ``Fs2``."""
    p = {**MODEL_B, **p}
    net = layout(network) if isinstance(network, str) else network
    K = np.array([[p["k1"] + p["k3"], -p["k3"]], [-p["k3"], p["k2"] + p["k3"]]])
    lm = LinearModel(
        M=np.diag([p["m1"], p["m2"]]),
        C=np.array([[p["c1"], 0.0], [0.0, 0.0]]),
        K=K,
        inputs={"Fs1": np.array([1.0, 0.0]), "Fs2": np.array([0.0, 1.0])},
    )
    for col in location_columns(location):
        lm.add_network(net, col)
    return lm


def peak_error(sim: np.ndarray, ref: np.ndarray) -> float:
    """Max |sim - ref| relative to max |ref|."""
    return float(np.max(np.abs(sim - ref)) / np.max(np.abs(ref)))


def lm_from_vvt(Lm: Sequence[Sequence[float]], method: str = "eig") -> np.ndarray:
    """Recover a location matrix V with ``V V^T = Lm`` (symmetric PSD, 2x2 here)."""
    Lm = np.asarray(Lm, dtype=float)
    if method == "eig":
        w, U = np.linalg.eigh(Lm)
        if w.min() < -1e-9 * max(1.0, w.max()):
            raise ParameterError(
                f"location matrix Lm must be positive semi-definite, eigenvalues {w}"
            )
        return U * np.sqrt(np.clip(w, 0, None))
    if method == "svd":
        U, s, _ = np.linalg.svd(Lm)
        return U * np.sqrt(s)
    raise ParameterError(f"method must be 'eig' or 'svd', got {method!r}")
