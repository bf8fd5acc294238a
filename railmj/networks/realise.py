"""Realise a :class:`~railmj.networks.network.Network` in a MuJoCo model through ``MjSpec``.

A network acts between two *terminals*. A terminal is a generalised location vector:
a mapping ``{joint name: coefficient}`` (a single joint name means coefficient 1, and
``None`` is the ground). The network's port extension is
``x = sum(a_j q_j) - sum(b_j q_j)`` over the terminals' joints, so one network can act
on ``yc + lwx psi_c - y1`` or on any column of ``V`` in ``Lm = V V^T``.

How each element is realised (see :class:`~railmj.networks.network.PortModel`):

* springs and dampers acting on the same extension share one **fixed tendon** with
  ``stiffness`` [N/m] and ``damping`` [N s/m] (physical values: MuJoCo applies
  ``-k (L - 0) - c L'`` along the tendon);
* every inerter is a **flywheel**: a body in its own kinematic tree with one hinge of
  inertia ``J = b r^2`` about its axis, coupled by a fixed tendon ``extension - r theta``
  held at zero by a **tendon equality** (see :class:`InerterCoupling` for the end
  stiffness this soft constraint has and how it maps to ``solref``/``solimp``);
* every internal node of a series chain is a **slide joint** on a light body (mass
  ``node_mass``) in its own tree. A node that an inerter reaches takes its inertia from
  the flywheel; the light mass only keeps MuJoCo's mass matrix positive definite.

What can change after compiling (:meth:`BoundNetwork.set_values`, no rebuild): every
element value that stays finite and non-zero (or stays 0 for a parallel spring or
damper), the node mass and the end-coupling options. What needs a rebuild: a change of
layout, a value moving to or from 0 or ∞ where that changes the simplified topology,
and the flywheel radius (it is a tendon coefficient).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from railmj.core.constants import FLYWHEEL_RADIUS
from railmj.core.errors import ModelError, NetworkError, ParameterError
from railmj.core.schema import check_positive
from railmj.networks.network import Network, PortModel

__all__ = [
    "BoundNetwork",
    "InerterCoupling",
    "NetworkHandle",
    "Terminal",
    "add_network",
    "coupling_equivalent",
    "integrator_enum",
]

Terminal = Mapping[str, float] | str | None

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}


def integrator_enum(name: str) -> int:
    """MuJoCo integrator enum for a name (case-insensitive)."""
    try:
        return _INTEGRATORS[name.lower()]
    except (KeyError, AttributeError):
        raise ParameterError(
            f"integrator must be one of {sorted(_INTEGRATORS)}, got {name!r}"
        ) from None


#: MuJoCo clamps impedance to [mjMINIMP, mjMAXIMP].
_MINIMP, _MAXIMP = 1e-4, 0.9999


@dataclass(frozen=True)
class InerterCoupling:
    """How a flywheel inerter is tied to its terminals (the soft tendon equality).

    MuJoCo's equality constraints are soft. For a constraint on the violation
    ``r = extension - r_f theta`` with regularisation ``R = (1 - d)/d * A`` (``A`` the
    constraint's inverse inertia, ``d`` the impedance of ``solimp``) and reference
    acceleration ``a_ref = -b_ref r' - k_ref r`` (from ``solref``), the constraint force
    is exactly ``f = (a_ref - r'') / R``: a spring ``k_ref/R`` [N/m], a damper
    ``b_ref/R`` [N s/m] and an inerter ``1/R`` [kg] in parallel, all in series with the
    flywheel's ideal inertance ``b``. This class specifies that coupling physically.

    Parameters
    ----------
    end_stiffness : float or None
        End stiffness ``ke`` [N/m]. ``None`` (default) gives a near-rigid coupling:
        ``solref = (0.02 s, 1)`` and a constant impedance ``d = 0.9999``, whose
        equivalent elements are ~1e4 times stiffer than the flywheel's own dynamics
        (the realised inertance is within 1e-4 of ``b`` at every frequency).
    end_damping : float
        End damping ``ce`` [N s/m] in parallel with ``ke`` (only with ``end_stiffness``).
    end_inertance : float or None
        The parasitic inerter ``1/R`` [kg] that MuJoCo's regularisation puts in parallel
        with ``ke``. Default ``1e-3`` of the coupling's effective mass, so the ringing
        frequency is that of ``ke`` alone within 0.05 %.
    radius : float
        Flywheel effective radius ``r`` [m]: ``J = b r^2``. Only changes how fast the
        flywheel turns (and what a recording shows), not the dynamics.
    """

    end_stiffness: float | None = None
    end_damping: float = 0.0
    end_inertance: float | None = None
    radius: float = FLYWHEEL_RADIUS

    def __post_init__(self) -> None:
        if self.end_stiffness is not None:
            check_positive("end_stiffness", self.end_stiffness, "N/m")
        check_positive("end_damping", self.end_damping, "N s/m", allow_zero=True)
        if self.end_inertance is not None:
            check_positive("end_inertance", self.end_inertance, "kg")
        check_positive("radius", self.radius, "m")
        if self.end_stiffness is None and (self.end_damping or self.end_inertance):
            raise ParameterError(
                "end_damping and end_inertance need an end_stiffness [N/m]; "
                f"got end_damping={self.end_damping} N s/m, "
                f"end_inertance={self.end_inertance} kg with end_stiffness=None"
            )

    def solver_params(self, invweight: float) -> tuple[np.ndarray, np.ndarray]:
        """``(solref, solimp)`` realising this coupling for inverse inertia ``invweight``."""
        if self.end_stiffness is None:
            return np.array([0.02, 1.0]), np.array([_MAXIMP, _MAXIMP, 0.001, 0.5, 2.0])
        be = self.end_inertance if self.end_inertance is not None else 1e-3 / invweight
        d = invweight * be / (1.0 + invweight * be)
        if not _MINIMP <= d <= _MAXIMP:
            raise ParameterError(
                f"end_inertance {be:g} kg is outside what MuJoCo can realise for this "
                f"coupling (effective mass {1 / invweight:g} kg): need "
                f"{_MINIMP / invweight:g} .. {_MAXIMP / ((1 - _MAXIMP) * invweight):g} kg"
            )
        # f = (a_ref - r'')/R with R = 1/be: k_ref = ke/be, b_ref = ce/be.
        # MuJoCo, negative solref: b_ref = -solref[1]/dmax, k_ref = -solref[0] d/dmax^2.
        k_ref = self.end_stiffness / be
        b_ref = self.end_damping / be
        solref = np.array([-k_ref * d, -b_ref * d])
        if b_ref == 0.0:
            solref[1] = -0.0
        return solref, np.array([d, d, 0.001, 0.5, 2.0])


def coupling_equivalent(solref, solimp, invweight: float) -> dict[str, float]:
    """Physical end stiffness [N/m], damping [N s/m] and inertance [kg] of a coupling.

    Inverse of :meth:`InerterCoupling.solver_params` for constant impedance
    (``solimp[0] == solimp[1]``), valid for either sign of ``solref``.
    """
    d = float(solimp[0])
    if abs(float(solimp[1]) - d) > 1e-12:
        raise ParameterError(
            f"coupling_equivalent needs constant impedance, got solimp {list(solimp)}"
        )
    dmax = d
    R = (1.0 - d) / d * invweight
    if solref[0] > 0:
        tc, zeta = float(solref[0]), float(solref[1])
        b_ref = 2.0 / (dmax * tc)
        k_ref = d / (dmax**2 * tc**2 * zeta**2)
    else:
        b_ref = -float(solref[1]) / dmax
        k_ref = -float(solref[0]) * d / dmax**2
    return {"end_stiffness": k_ref / R, "end_damping": b_ref / R, "end_inertance": 1.0 / R}


#: smallest node mass [kg]
NODE_MASS_MIN = 1e-3


def auto_node_masses(
    port: PortModel,
    values,
    timestep: float,
    integrator: int,
    node_mass: float | None = None,
) -> list[float]:
    """Mass [kg] of each light node: ``node_mass`` if given, else the lightest stable one.

    A node that no inerter reaches still needs a mass in MuJoCo. Its parasitic mode
    must stay stable at the time step ``dt``: the spring part needs
    ``sqrt(k_nn / m) dt <= 0.5`` (``m >= 4 dt^2 k_nn``); for explicit integrators
    (Euler's damping, RK4) the damping part needs ``c_nn dt / m <= 1``
    (``implicitfast`` integrates tendon damping implicitly, so it does not). The mass
    shows as a parasitic admittance error of about ``omega^2 m / k`` (or
    ``omega m / c``) at frequency omega: with dt = 1e-4 s and k = 1e6 N/m,
    m = 0.04 kg and the error at 20 Hz is 2.5e-5.
    """
    Bm, Cm, Km = port.matrices(values)
    implicit_damping = integrator in (
        int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST),
        int(mujoco.mjtIntegrator.mjINT_IMPLICIT),
    )
    out = []
    for i in range(port.nnode):
        if node_mass is not None:
            out.append(float(node_mass))
            continue
        m = max(NODE_MASS_MIN, 4.0 * timestep**2 * Km[1 + i, 1 + i])
        if not implicit_damping:
            m = max(m, timestep * Cm[1 + i, 1 + i])
        out.append(float(m))
    return out


def _set_inertial(body, mass: float, inertia) -> None:
    """Explicit inertial of a spec body (so that ``spec.to_xml()`` writes it too)."""
    body.mass = mass
    body.inertia = inertia
    body.ipos = [0.0, 0.0, 0.0]
    body.iquat = [1.0, 0.0, 0.0, 0.0]
    body.explicitinertial = True


def _terminal_coefs(terminal: Terminal, what: str) -> dict[str, float]:
    if terminal is None:
        return {}
    if isinstance(terminal, str):
        return {terminal: 1.0}
    if not isinstance(terminal, Mapping):
        raise ModelError(
            f"{what} must be a joint name, a mapping joint->coefficient or None, got {terminal!r}"
        )
    out = {}
    for j, c in terminal.items():
        c = float(c)
        if not math.isfinite(c):
            raise ModelError(f"{what} coefficient of joint {j!r} must be finite, got {c}")
        out[str(j)] = c
    return out


@dataclass
class _TendonRecord:
    name: str
    w: np.ndarray
    springs: list  # PortElements
    dampers: list


@dataclass
class _FlywheelRecord:
    element: object
    body: str
    joint: str
    tendon: str | None  # None: the flywheel is a node coordinate (no equality)
    equality: str | None


@dataclass
class _MaxwellRecord:
    element: object
    tendon: str
    actuator: str


@dataclass
class NetworkHandle:
    """What :func:`add_network` put in the spec (names), ready to :meth:`bind`."""

    name: str
    network: Network
    port: PortModel
    terminal: dict[str, float]
    coupling: InerterCoupling
    node_mass: float | None
    node_joints: list[str] = field(default_factory=list)
    node_bodies: list[str] = field(default_factory=list)
    node_index: list[int] = field(default_factory=list)
    tendons: list[_TendonRecord] = field(default_factory=list)
    flywheels: list[_FlywheelRecord] = field(default_factory=list)
    maxwells: list[_MaxwellRecord] = field(default_factory=list)

    def bind(self, model: mujoco.MjModel) -> BoundNetwork:
        """Resolve names to ids in a compiled ``model`` and apply the coupling."""
        return BoundNetwork(self, model)


def add_network(
    spec: mujoco.MjSpec,
    network: Network,
    terminals: tuple[Terminal, Terminal] | Terminal,
    name: str,
    *,
    coupling: InerterCoupling | None = None,
    node_mass: float | None = None,
    flywheel_pos: Sequence[float] = (0.0, 0.0, -1.0),
) -> NetworkHandle:
    """Add ``network`` between two terminals of the joints already in ``spec``.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The model being built; the terminal joints must already exist in it.
    network : Network
        The network (topology and values).
    terminals : (Terminal, Terminal) or Terminal
        ``(a, b)``: the extension is ``a . q - b . q``. A single terminal means
        ``(terminal, None)`` (the network acts between it and the ground).
    name : str
        Prefix of every element the network adds (unique in the model).
    coupling : InerterCoupling, optional
        End coupling of the flywheels (default near-rigid).
    node_mass : float, optional
        Mass [kg] of each internal node body that no inerter reaches (a light auxiliary
        DOF). Default: :func:`auto_node_masses` — the lightest mass that keeps the
        node's own mode stable at the spec's time step.
    flywheel_pos : sequence of 3 floats
        Where the flywheel and node bodies sit in the world [m] (visual only).
    """
    coupling = coupling or InerterCoupling()
    if node_mass is not None:
        check_positive(f"{name}: node_mass", node_mass, "kg")
    if not (isinstance(terminals, tuple) and len(terminals) == 2):
        terminals = (terminals, None)
    a = _terminal_coefs(terminals[0], f"{name}: first terminal")
    b = _terminal_coefs(terminals[1], f"{name}: second terminal")
    term = dict(a)
    for j, c in b.items():
        term[j] = term.get(j, 0.0) - c
    joint_names = {j.name for j in spec.joints}
    for j in term:
        if j not in joint_names:
            raise ModelError(
                f"network {name!r}: terminal names joint {j!r}, which is not in the model "
                f"(joints: {sorted(joint_names)})"
            )
    if not any(abs(c) > 0 for c in term.values()):
        raise ModelError(f"network {name!r}: its terminals cancel (extension is identically 0)")
    try:
        port = network.port_model()
    except NetworkError as exc:
        raise NetworkError(f"network {name!r}: {exc}") from None

    h = NetworkHandle(name, network, port, term, coupling, node_mass)
    masses = auto_node_masses(
        port, network.values, spec.option.timestep, int(spec.option.integrator), node_mass
    )
    pos = np.asarray(flywheel_pos, dtype=float)
    r = coupling.radius
    fly_nodes = port.flywheel_nodes()  # node index -> inerter element index
    fly_elem = {k: i for i, k in fly_nodes.items()}

    def add_flywheel(fname: str, e) -> None:
        J = e.value(network.values) * r * r
        body = spec.worldbody.add_body(name=fname, pos=pos)
        _set_inertial(body, 1e-3, [J, J, J])
        body.add_joint(name=f"{fname}/theta", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
        body.add_geom(
            name=f"{fname}/geom",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[r, 0.02, 0],
            contype=0,
            conaffinity=0,
            group=3,
            mass=0,
            rgba=[0.9, 0.6, 0.1, 1],
            quat=[0.7071068, 0.7071068, 0, 0],
        )

    # node coordinates: a flywheel hinge (z = r theta) where an inerter spans exactly
    # that node, otherwise a slide joint on a light body
    node_coord: list[tuple[str, float]] = []
    nfly = 0
    for i in range(port.nnode):
        if i in fly_nodes:
            fname = f"{name}/flywheel{nfly}"
            nfly += 1
            add_flywheel(fname, port.elements[fly_nodes[i]])
            h.flywheels.append(
                _FlywheelRecord(port.elements[fly_nodes[i]], fname, f"{fname}/theta", None, None)
            )
            node_coord.append((f"{fname}/theta", r))
        else:
            bname = f"{name}/node{i}"
            body = spec.worldbody.add_body(name=bname, pos=pos)
            _set_inertial(body, masses[i], [masses[i]] * 3)
            body.add_joint(name=f"{bname}/z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
            h.node_bodies.append(bname)
            h.node_index.append(i)
            h.node_joints.append(f"{bname}/z")
            node_coord.append((f"{bname}/z", 1.0))

    def coefs_of(w: np.ndarray) -> dict[str, float]:
        out: dict[str, float] = {}
        if w[0] != 0.0:
            for j, c in term.items():
                out[j] = out.get(j, 0.0) + w[0] * c
        for i, wi in enumerate(w[1:]):
            if wi != 0.0:
                j, scale = node_coord[i]
                out[j] = out.get(j, 0.0) + float(wi) * scale
        return {j: c for j, c in out.items() if c != 0.0}

    # springs and dampers on the same extension share a tendon
    groups: dict[tuple, _TendonRecord] = {}
    for e in port.elements:
        if e.kind in ("inerter", "maxwell"):
            continue
        key = tuple(np.round(e.w, 12))
        if key not in groups:
            groups[key] = _TendonRecord(f"{name}/t{len(groups)}", e.w, [], [])
        (groups[key].springs if e.kind == "spring" else groups[key].dampers).append(e)
    for rec in groups.values():
        ten = spec.add_tendon(name=rec.name)
        for j, c in coefs_of(rec.w).items():
            ten.wrap_joint(j, c)
        ten.stiffness = [sum(e.value(network.values) for e in rec.springs), 0.0, 0.0]
        ten.damping = [sum(e.value(network.values) for e in rec.dampers), 0.0, 0.0]
        ten.springlength = [0.0, 0.0]
        h.tendons.append(rec)

    # spring-damper pairs in series: an actuator with first-order (filter) dynamics on
    # a tendon T. Its activation is the damper's extension u: u' = (T - u)/tau with
    # tau = c/k, force -k (T - u). The control must follow T at every stage
    # (railmj.core.callbacks.NetworkControls does that), which makes the pair exact with no
    # internal node.
    for k, e in enumerate(x for x in port.elements if x.kind == "maxwell"):
        tname = f"{name}/maxwell{k}"
        ten = spec.add_tendon(name=tname)
        for j, c in coefs_of(e.w).items():
            ten.wrap_joint(j, c)
        kk, cc = e.value(network.values), e.damper_value(network.values)
        act = spec.add_actuator(name=f"{tname}/act", target=tname)
        act.trntype = mujoco.mjtTrn.mjTRN_TENDON
        _set_maxwell(act, kk, cc)
        act.ctrllimited = 0
        act.actlimited = 0
        h.maxwells.append(_MaxwellRecord(e, tname, f"{tname}/act"))

    # remaining inerters: flywheel coupled by a tendon equality (soft constraint)
    for k, e in enumerate(port.elements):
        if e.kind != "inerter" or k in fly_elem:
            continue
        fname = f"{name}/flywheel{nfly}"
        nfly += 1
        add_flywheel(fname, e)
        ten = spec.add_tendon(name=f"{fname}/coupling")
        for j, c in coefs_of(e.w).items():
            ten.wrap_joint(j, c)
        ten.wrap_joint(f"{fname}/theta", -r)
        eq = spec.add_equality(
            name=f"{fname}/eq",
            type=mujoco.mjtEq.mjEQ_TENDON,
            objtype=mujoco.mjtObj.mjOBJ_TENDON,
            name1=f"{fname}/coupling",
        )
        eq.solimp = [_MAXIMP, _MAXIMP, 0.001, 0.5, 2.0]
        h.flywheels.append(
            _FlywheelRecord(e, fname, f"{fname}/theta", f"{fname}/coupling", f"{fname}/eq")
        )
    return h


def _set_maxwell(act, k: float, c: float) -> None:
    """Spec actuator fields of a spring k [N/m] in series with a damper c [N s/m]."""
    act.dyntype = mujoco.mjtDyn.mjDYN_FILTER
    act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    act.dynprm = [c / k] + [0.0] * 9
    act.gainprm = [k] + [0.0] * 9
    act.biasprm = [0.0, -k] + [0.0] * 8


def _pattern(values: Mapping[str, float]) -> tuple:
    """Which element values are 0 or infinite (all the simplification looks at)."""
    return tuple(sorted((k, v == 0.0, math.isinf(v)) for k, v in values.items()))


class BoundNetwork:
    """A realised network resolved in a compiled model; values changeable in place."""

    def __init__(self, handle: NetworkHandle, model: mujoco.MjModel):
        self.handle = handle
        self.model = model
        try:
            self._tendon_ids = [model.tendon(t.name).id for t in handle.tendons]
            self._fly_body = [model.body(f.body).id for f in handle.flywheels]
            self._fly_joint = [model.joint(f.joint).id for f in handle.flywheels]
            self._fly_qpos = [model.jnt_qposadr[j] for j in self._fly_joint]
            coupled = [f for f in handle.flywheels if f.equality is not None]
            self._fly_tendon = [model.tendon(f.tendon).id for f in coupled]
            self._fly_eq = [model.equality(f.equality).id for f in coupled]
            self._node_body = [model.body(b).id for b in handle.node_bodies]
            self.maxwell_actuators = np.array(
                [model.actuator(x.actuator).id for x in handle.maxwells], dtype=int
            )
            self.maxwell_tendons = np.array(
                [model.tendon(x.tendon).id for x in handle.maxwells], dtype=int
            )
        except KeyError as exc:
            raise ModelError(
                f"network {handle.name!r} is not in this model (missing {exc}); "
                "bind the handle to the model compiled from the spec it was added to"
            ) from None
        self.values = dict(handle.network.values)
        self.coupling = handle.coupling
        self._data: dict[int, mujoco.MjData] = {}
        self._apply_coupling()

    @property
    def name(self) -> str:
        return self.handle.name

    @property
    def flywheel_qpos(self) -> list[int]:
        """qpos addresses of the flywheel hinges [rad]."""
        return list(self._fly_qpos)

    def set_values(
        self, model: mujoco.MjModel | None = None, *, refresh: bool = True, **values: float
    ) -> None:
        """Change element values in the compiled model (no recompile).

        Raises :class:`NetworkError` if a value change alters the simplified topology
        (a value moving to or from 0/∞) — that needs a rebuild. ``refresh=False`` leaves
        the model's derived constants to a later :meth:`refresh` (one for several
        networks of one model).
        """
        m = model if model is not None else self.model
        net = self.handle.network
        new = net.with_values(**{**self.values, **values})
        # the simplified topology depends on the values only through which are 0 or
        # infinite: compare the topologies only when that pattern changes
        if _pattern(new.values) != _pattern(net.values) and (
            new.signature() != net.signature() or new.port_model().nnode != self.handle.port.nnode
        ):
            raise NetworkError(
                f"network {self.name!r}: setting {values} changes its topology from "
                f"{net.describe()} to {new.describe()}; rebuild the model"
            )
        self.values = dict(new.values)
        for tid, rec in zip(self._tendon_ids, self.handle.tendons, strict=True):
            m.tendon_stiffness[tid] = sum(e.value(self.values) for e in rec.springs)
            m.tendon_damping[tid] = sum(e.value(self.values) for e in rec.dampers)
        for aid, rec in zip(self.maxwell_actuators, self.handle.maxwells, strict=True):
            k, c = rec.element.value(self.values), rec.element.damper_value(self.values)
            m.actuator_dynprm[aid, 0] = c / k
            m.actuator_gainprm[aid, 0] = k
            m.actuator_biasprm[aid, 1] = -k
        r = self.coupling.radius
        for bid, f in zip(self._fly_body, self.handle.flywheels, strict=True):
            J = f.element.value(self.values) * r * r
            m.body_inertia[bid] = [J, J, J]
        if self.handle.node_mass is None and self._node_body:
            masses = auto_node_masses(
                self.handle.port, self.values, m.opt.timestep, int(m.opt.integrator)
            )
            for bid, i in zip(self._node_body, self.handle.node_index, strict=True):
                m.body_mass[bid] = masses[i]
                m.body_inertia[bid] = [masses[i]] * 3
        if refresh:
            self._refresh(m)

    def refresh(self, model: mujoco.MjModel | None = None) -> None:
        """Recompute the model's constants after inertias changed (flywheels, nodes)."""
        self._refresh(model if model is not None else self.model)

    def _refresh(self, m: mujoco.MjModel) -> None:
        # inertia changed: recompute invweight0 (used by the constraint regulariser);
        # a network of springs and dampers changed no inertia
        if not (self._fly_body or self._node_body):
            return
        d = self._data.get(id(m))
        if d is None:
            d = self._data[id(m)] = mujoco.MjData(m)
        mujoco.mj_setConst(m, d)
        self._apply_coupling(m)

    def apply_coupling(self, model: mujoco.MjModel | None = None) -> None:
        """Set the flywheel couplings' solver parameters from the model's constants."""
        self._apply_coupling(model)

    def _apply_coupling(self, model: mujoco.MjModel | None = None) -> None:
        m = model if model is not None else self.model
        for tid, eid in zip(self._fly_tendon, self._fly_eq, strict=True):
            solref, solimp = self.coupling.solver_params(float(m.tendon_invweight0[tid]))
            m.eq_solref[eid] = solref
            m.eq_solimp[eid] = solimp

    def coupling_equivalents(self, model: mujoco.MjModel | None = None) -> list[dict]:
        """Physical end stiffness/damping/inertance of each flywheel coupling."""
        m = model if model is not None else self.model
        return [
            coupling_equivalent(m.eq_solref[e], m.eq_solimp[e], float(m.tendon_invweight0[t]))
            for t, e in zip(self._fly_tendon, self._fly_eq, strict=True)
        ]
