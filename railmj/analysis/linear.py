"""Linear analysis of any railmj vehicle, taken from the MuJoCo model itself.

Linearisation
-------------
About straight-track running at speed V, the state ``x = [qpos, qvel, act]`` of the
compiled model (vehicle coordinates, flywheel hinges, node joints, spring–damper
activations) obeys ``x' = f(x, u, u')`` with ``u`` the track under each wheelset:
alignment ``ya_i`` [m], vertical profile ``zv_i`` [m] and cross-level ``cl_i`` [rad]
(the gauge has no effect on linear contact). ``f`` is evaluated by ``mj_forward`` with
the run's force models installed (wheel–rail forces, the prescribed motion of the
wheelsets on the primary suspension), and the **continuous-time** Jacobians
``A = df/dx``, ``B0 = df/du``, ``B1 = df/du'`` come from central differences.
``mjd_transitionFD`` is not used: it refuses RK4 and its Euler-discrete eigenvalues
carry O(dt) error. The model is linear in x, u and u', so central differences are exact
up to rounding (step 1e-6 in SI units).

Inputs enter with geometric delays: wheelset i sees the front wheelset's track delayed
by ``(x_front - x_i)/V``. Outputs are the named signals of
:class:`railmj.sim.outputs.OutputModel` (point accelerations, coordinates, per-wheel
creepages and forces), with ``y = C x + D0 u + D1 u'``.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from railmj.core.constants import NEUTRAL_RATE
from railmj.core.errors import ParameterError, RailmjError, SimulationError, check_positive
from railmj.core.tables import tree_copy
from railmj.sim.forces import prescribed_forces
from railmj.sim.outputs import OutputModel, TrackAt
from railmj.vehicles import build_vehicle
from railmj.vehicles.base import Vehicle

__all__ = [
    "COMPONENTS",
    "CriticalSpeed",
    "Mode",
    "VehicleStateSpace",
    "critical_speed",
    "least_damped",
    "linearise",
    "vehicle_at",
]

#: track components a linear model takes as inputs, per wheelset
COMPONENTS = ("lateral", "vertical", "cross_level")
_INPUT_PREFIX = {"lateral": "ya", "vertical": "zv", "cross_level": "cl"}
_KIND_WORD = {"y": "lateral", "z": "vertical", "phi": "roll", "theta": "pitch", "psi": "yaw"}


@dataclass
class Mode:
    """One eigenvalue of the linearised vehicle."""

    eigenvalue: complex
    frequency: float  # Hz (damped, |Im| / 2 pi)
    damping_ratio: float  # -Re / |lambda|
    label: str  # dominant body and coordinate, e.g. "wheelset 1 lateral"
    participation: dict[str, float]  # share of each vehicle coordinate (and "internal")

    def as_dict(self) -> dict:
        return {
            "eigenvalue_re": self.eigenvalue.real,
            "eigenvalue_im": self.eigenvalue.imag,
            "frequency_hz": self.frequency,
            "damping_ratio": self.damping_ratio,
            "label": self.label,
            "participation": self.participation,
        }


@dataclass
class VehicleStateSpace:
    """``x' = A x + B0 u + B1 u'``, ``y = C x + D0 u + D1 u'`` (continuous time).

    Inputs ``u`` are the track components under each wheelset (``input_names``:
    ``ya1, zv1, cl1, ya2, ...`` [m, m, rad]); ``delays`` [s] are the inputs' delays
    behind the front wheelset, ``components`` their track component. Outputs are named
    signals (:mod:`railmj.sim.outputs`).
    """

    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    C: np.ndarray
    D0: np.ndarray
    D1: np.ndarray
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    delays: np.ndarray
    components: list[str]
    speed: float
    vehicle_states: list[str] = field(default_factory=list)
    labels: dict[str, str] = field(default_factory=dict)
    scales: np.ndarray = field(repr=False, default=None)
    _modal_cache: tuple | None = field(default=None, repr=False)
    _eig: tuple | None = field(default=None, repr=False)

    def output_index(self, name: str) -> int:
        try:
            return self.output_names.index(name)
        except ValueError:
            raise ParameterError(
                f"unknown output {name!r}; outputs: {', '.join(self.output_names)}"
            ) from None

    def _inputs_of(self, component: str) -> np.ndarray:
        if component not in COMPONENTS:
            raise ParameterError(f"component must be one of {list(COMPONENTS)}, got {component!r}")
        return np.array([i for i, c in enumerate(self.components) if c == component])

    def frf(
        self,
        freq_hz,
        outputs: Sequence[str] | None = None,
        component: str = "lateral",
    ) -> np.ndarray:
        """Response (nf, nout) to one track component: the front wheelset's input, the
        others delayed. ``H(jw) = sum_i [C (jw - A)^-1 (B0 + jw B1)_i + D0_i + jw D1_i]
        exp(-jw delay_i)`` over the inputs of that component."""
        w = 2 * np.pi * np.atleast_1d(np.asarray(freq_hz, dtype=float))
        idx = (
            list(range(len(self.output_names)))
            if outputs is None
            else [self.output_index(o) for o in outputs]
        )
        cols = self._inputs_of(component)
        phase = _delay_phase(w, self.delays[cols])  # exp(-j w delay), (nf, nin)
        D0, D1 = self.D0[np.ix_(idx, cols)], self.D1[np.ix_(idx, cols)]
        direct = phase @ D0.T
        if np.any(D1):
            direct += (1j * w)[:, None] * (phase @ D1.T)
        modal = self._modal()
        if modal is not None:
            return _modal_response(w, phase, *modal, idx, cols) + direct
        n = self.A.shape[0]
        C = self.C[idx]
        out = np.empty((w.size, len(idx)), dtype=complex)
        eye = np.eye(n)
        B0, B1 = self.B0[:, cols], self.B1[:, cols]
        chunk = 256
        for a in range(0, w.size, chunk):
            ws = w[a : a + chunk]
            M = 1j * ws[:, None, None] * eye[None] - self.A[None]
            rhs = B0[None] + 1j * ws[:, None, None] * B1[None]
            X = np.linalg.solve(M, rhs)  # (nc, n, nin)
            H = np.einsum("on,cni->coi", C, X)
            out[a : a + chunk] = np.einsum("coi,ci->co", H, phase[a : a + chunk])
        return out + direct

    def _modal(self):
        """``(lambda, C V, V^-1 B0, V^-1 B1)`` if the eigendecomposition is accurate,
        else None (then every frequency is a direct solve).

        Checked against a direct solve at two test frequencies: a (nearly) defective A
        makes the modal form inaccurate; so are eigenvalues that do not come in
        conjugate pairs, which the modal sum of :func:`_modal_response` relies on.
        """
        if self._modal_cache is not None:
            return self._modal_cache or None
        lam, Vm = self.eig()
        nin = self.B0.shape[1]
        if np.count_nonzero(lam.imag > 0) != np.count_nonzero(lam.imag < 0):
            self._modal_cache = ()  # not conjugate pairs (LAPACK gives them for a real A)
            return None
        try:
            WB = np.linalg.solve(Vm, np.hstack([self.B0, self.B1]))
        except np.linalg.LinAlgError:
            self._modal_cache = ()
            return None
        WB0, WB1 = WB[:, :nin], WB[:, nin:]
        CV = self.C @ Vm
        # the modal sum as frf evaluates it, against direct solves at two test
        # frequencies, every input with its own weight (so no error cancels in the sum)
        wt = 2 * np.pi * np.array([0.7, 9.3])
        jw = 1j * wt[:, None, None]
        B = self.B0[None] + jw * self.B1[None]
        direct = self.C[None] @ np.linalg.solve(jw * np.eye(len(lam))[None] - self.A[None], B)
        weights = np.tile(1.0 + np.arange(nin), (wt.size, 1))
        direct = np.einsum("foi,fi->fo", direct, weights)
        every = list(range(self.C.shape[0]))
        modal = _modal_response(wt, weights, lam, CV, WB0, WB1, every, list(range(nin)))
        scale = np.max(np.abs(direct), axis=1)
        scale[scale == 0] = 1.0
        ok = bool(np.all(np.max(np.abs(modal - direct), axis=1) <= 1e-9 * scale))
        self._modal_cache = (lam, CV, WB0, WB1) if ok else ()
        return self._modal_cache or None

    @property
    def modal(self) -> bool:
        """Whether :meth:`frf` uses the modal form (False: direct solves, because the
        eigenvector matrix is ill-conditioned)."""
        return self._modal() is not None

    def eig(self) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues and eigenvectors of A (computed once)."""
        if self._eig is None:
            self._eig = np.linalg.eig(self.A)
        return self._eig

    def least_damped(self) -> Mode:
        """The mode of least damping ratio (neutral drift modes excluded), labelled;
        the same as :func:`least_damped` of :meth:`modes`, without labelling every mode."""
        lam, _ = self.eig()
        mag = np.abs(lam)
        ok = mag > NEUTRAL_RATE
        zeta = np.where(ok, -lam.real / np.where(ok, mag, 1.0), np.inf)
        k = int(np.argmin(zeta))
        return self._mode(k)

    def _mode(self, k: int) -> Mode:
        lam, vec = self.eig()
        nveh = len(self.vehicle_states)
        npos = len(self.scales)
        mag = abs(lam[k])
        zeta = -lam[k].real / mag if mag > 1e-9 else 0.0
        disp = np.abs(vec[:npos, k]) * self.scales
        veh = disp[:nveh].sum()
        tot = disp.sum() or 1.0
        part = {name: float(disp[i] / (veh or 1.0)) for i, name in enumerate(self.vehicle_states)}
        part["internal"] = float(disp[nveh:].sum() / tot)
        return Mode(
            complex(lam[k]), abs(lam[k].imag) / (2 * np.pi), float(zeta), self._label(part, mag),
            part,
        )  # fmt: skip

    def modes(self) -> list[Mode]:
        """All eigenvalues with frequency, damping ratio and a label, slowest first."""
        lam, _ = self.eig()
        modes = [self._mode(k) for k in range(lam.size)]
        modes.sort(key=lambda m: (abs(m.eigenvalue), -m.eigenvalue.imag))
        return modes

    def _label(self, part: Mapping[str, float], mag: float) -> str:
        if mag < 1e-9:
            return "neutral (network drift)"
        if part["internal"] > 0.9:
            return "suspension internal"
        joint = max(self.vehicle_states, key=lambda d: part[d])
        body, kind = self.labels[joint].rsplit(" ", 1)
        stem = body.split(" ")[0]
        if stem in ("wheelset", "bogie"):
            share: dict[str, float] = {}
            for j, lab in self.labels.items():
                b = lab.rsplit(" ", 1)[0]
                if b.startswith(stem):
                    share[b] = share.get(b, 0.0) + part[j]
            top = max(share.values())
            if sum(1 for v in share.values() if v > 0.25 * top) > 1:
                body = stem + "s"
        return f"{body} {kind}"


# ------------------------------------------------------------------ compiled vehicles


_LOCAL = threading.local()  # one cache per thread: a vehicle is mutated when reused


def _cache() -> dict:
    if not hasattr(_LOCAL, "vehicles"):
        _LOCAL.vehicles = {}
    return _LOCAL.vehicles


def _reuse_key(params: Mapping) -> tuple[str, dict]:
    """(cache key, element values per site): the key holds everything but the element
    values (with each site's simplified topology) and the linear contact's values."""
    rest = {k: v for k, v in params.items() if k not in ("suspension", "contact")}
    # the contact's kind and profile pair decide the model's structure (its outputs and
    # force tables); only the linear contact's values are updated in place
    contact = params.get("contact", {})
    rest["contact"] = [contact.get("kind", "linear"), contact.get("profiles")]
    sig, values = {}, {}
    for site, sus in params["suspension"].items():
        vals = {k: float(v) for k, v in sus.items() if k != "layout"}
        # the simplified topology depends on the values only through which are 0 or inf
        pattern = tuple(
            sorted((k, v if v == 0.0 or math.isinf(v) else 1.0) for k, v in vals.items())
        )
        # the pattern itself too: two patterns can simplify to the same topology with
        # different elements in it (GN1 with k1 = inf or with k2 = inf is one spring)
        limits = [[k, repr(v)] for k, v in pattern if v != 1.0]
        sig[site] = [sus["layout"], _signature_of(sus["layout"], pattern), sorted(vals), limits]
        values[site] = vals
    return json.dumps([rest, sig], sort_keys=True, default=repr), values


@functools.lru_cache(maxsize=256)
def _signature_of(layout: str, pattern: tuple) -> str:
    from railmj.networks.layouts import layout as make_layout

    return repr(make_layout(layout, **dict(pattern)).signature())


def vehicle_at(
    params: Mapping, speed: float, reuse: bool = True, data_dir: str | Path | None = None
) -> Vehicle:
    """The compiled vehicle at ``speed`` (the time step does not enter the Jacobian);
    ``data_dir`` is the folder of the vehicle's data file (``RunConfig.data_dir``;
    default: the shipped vehicle's).

    With ``reuse``, a vehicle compiled earlier in this thread with the same parameters
    apart from the suspension element values (same simplified topologies) and the
    contact values is updated in place — element values through the compiled model's
    fields, speed and contact through the contact models — instead of being rebuilt:
    what an optimiser evaluating many candidates of one layout wants.
    ``tests/test_fast_paths`` checks that a reused vehicle linearises exactly as a fresh
    build.
    """
    if not reuse:
        return build_vehicle(copy.deepcopy(dict(params)), speed, 1e-3, "rk4", data_dir)
    key, values = _reuse_key(params)
    key = (key, None if data_dir is None else str(data_dir))
    cache = _cache()
    veh = cache.get(key)
    if veh is not None:
        try:
            for site, vals in values.items():
                if vals != {
                    k: float(v) for k, v in veh.params["suspension"][site].items() if k != "layout"
                }:
                    veh.set_site(site, **vals)
            speed = check_positive("speed", speed, "m/s")
            if veh.params["contact"] != params["contact"] or veh.speed != speed:
                veh.params["contact"] = tree_copy(dict(params["contact"]))
                veh.speed = speed
                veh.refresh_contact()
            else:
                veh._attach_static_loads()  # the element values may move the static loads
            return veh
        except RailmjError:
            cache.pop(key, None)
    veh = build_vehicle(copy.deepcopy(dict(params)), speed, 1e-3, "rk4", data_dir)
    if len(cache) >= 4:
        cache.pop(next(iter(cache)))
    cache[key] = veh
    return veh


# ------------------------------------------------------------------- linearisation


class _Linearisation:
    """The parts of a vehicle's linearisation that do not change with element values,
    speed or contact: built once per compiled vehicle (:func:`linearise` keeps it on the
    vehicle), so an optimiser's candidates pay only for the differences themselves."""

    def __init__(self, veh: Vehicle):
        from railmj.sim.forces import straight_force_tables

        m = veh.model
        self.veh = veh
        self.d = mujoco.MjData(m)
        nq, nv, na = m.nq, m.nv, m.na
        if nq != nv:
            raise ParameterError("linearise supports models without free/ball joints")
        self.nq, self.nv, self.na = nq, nv, na
        self.n = nq + nv + na
        self.nws = len(veh.wheelsets)
        self.ft = straight_force_tables(veh)
        self.path = "numpy"  # set with the contact values (_refresh_values)
        #: the state's central differences in C when the force path is native (False:
        #: the Python loop, which the tests compare it with)
        self.c_loop = True
        self.column = {int(dof): j for j, dof in enumerate(self.ft.dofs)}
        self.out = OutputModel(veh)
        self.bodies_with_points = sorted({p.body for p in veh.points.values()})
        state_names = (
            [f"q:{_jname(m, i)}" for i in range(nq)]
            + [f"v:{_jname(m, i)}" for i in range(nv)]
            + [f"act:{mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i)}" for i in range(na)]
        )
        # reorder the state so the vehicle coordinates come first (labels use that)
        vjoints = veh.vehicle_joints
        order = [veh.qadr(j) for j in vjoints]
        perm = order + [i for i in range(nq) if i not in order]
        scales = np.ones(nq)
        labels = {}
        for b in veh.bodies.values():
            for kind, jn in b.joints.items():
                k = vjoints.index(jn)
                scales[k] = b.size if kind in ("phi", "theta", "psi") else 1.0
                labels[jn] = f"{b.label} {_KIND_WORD[kind]}"
        for k in range(len(vjoints), nq):
            jid = int(m.dof_jntid[perm[k]])
            scales[k] = 0.1 if m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_HINGE else 1.0
        self.P = np.concatenate([perm, [nq + q for q in perm], np.arange(2 * nq, self.n)])
        self.P = self.P.astype(int)
        self.state_names = [state_names[q] for q in self.P]
        self.scales, self.labels, self.vjoints = scales, labels, list(vjoints)
        self.inputs = [f"{_INPUT_PREFIX[c]}{ws.name}" for ws in veh.wheelsets for c in COMPONENTS]
        self.components = [c for _ in veh.wheelsets for c in COMPONENTS]
        self._values_key = None
        self._output_maps: dict = {}
        self._native_plan = None

    def _refresh_values(self) -> None:
        """Contact constants and the prescribed-motion force map (linear in the inputs
        and their rates, tabulated from unit inputs) from the vehicle's current values."""
        from railmj.sim import native
        from railmj.sim.forces import _box_terms, set_contact_params

        veh, ft, nws = self.veh, self.ft, self.nws
        set_contact_params(ft, [ws.contact for ws in veh.wheelsets])
        self.path = "native" if (ft.native and native.available()) else "numpy"
        key = repr(sorted((s, sorted(v.items())) for s, v in veh.params["suspension"].items()))
        if key == self._values_key:
            return
        ft.box_par[:] = _box_terms(veh)[1]
        F = ft.F[0]
        self.Pz = np.zeros((F.size, 2 * nws))
        self.Pd = np.zeros((F.size, 2 * nws))
        eye = np.eye(2 * nws)
        zero_w = np.zeros(nws)
        for j in range(2 * nws if veh._prescribed else 0):
            zv, cl = eye[j, :nws], eye[j, nws:]
            for P, args in (
                (self.Pz, (zv, -cl, zero_w, zero_w)),
                (self.Pd, (zero_w, zero_w, zv, -cl)),
            ):  # noqa: E501
                for dof, val in prescribed_forces(veh, *args).items():
                    P[self.column[dof], j] += val
        self._values_key = key

    def _output_map(self, names: Sequence[str], step: float) -> tuple[np.ndarray, ...]:
        """``(Gx, Ga, Gu, Gd)``: the outputs' derivatives with respect to the state, the
        accelerations, the inputs and the inputs' rates (central differences of the
        :class:`~railmj.sim.outputs.OutputModel` on one batch of unit perturbations)."""
        veh, out = self.veh, self.out
        nq, nv, n, nws = self.nq, self.nv, self.n, self.nws
        nin = 3 * nws
        ncol = n + nv + 2 * nin
        if not names:
            z = np.zeros((0, ncol))
            return z[:, :n], z[:, n : n + nv], z[:, n + nv : n + nv + nin], z[:, n + nv + nin :]
        E = step * np.eye(ncol)
        Z = np.concatenate([E, -E])
        X, qacc = Z[:, :n], Z[:, n : n + nv]
        U, Ud = Z[:, n + nv : n + nv + nin], Z[:, n + nv + nin :]
        acc = {}
        for bname in self.bodies_with_points:
            b = veh.bodies[bname]
            lin = np.zeros((Z.shape[0], 3))
            ang = np.zeros((Z.shape[0], 3))
            for k, col in (("y", 1), ("z", 2)):
                if k in b.joints:
                    lin[:, col] = qacc[:, veh.dof(b.joints[k])]
            for k, col in (("phi", 0), ("theta", 1), ("psi", 2)):
                if k in b.joints:
                    ang[:, col] = qacc[:, veh.dof(b.joints[k])]
            acc[bname] = (lin, ang)
        track = TrackAt.zeros(Z.shape[0], len(veh.bodies), nws)
        uu = U.reshape(-1, nws, 3)
        ud = Ud.reshape(-1, nws, 3)
        track.ya = uu[:, :, 0]
        track.zw, track.phiw = uu[:, :, 1], -uu[:, :, 2]
        track.zw_dot, track.phiw_dot = ud[:, :, 1], -ud[:, :, 2]
        sig = out.evaluate(X[:, :nq], X[:, nq : nq + nv], acc, track, names=names)
        Y = np.column_stack([sig[k] for k in names])  # (2 ncol, nout)
        G = ((Y[:ncol] - Y[ncol:]) / (2 * step)).T
        return G[:, :n], G[:, n : n + nv], G[:, n + nv : n + nv + nin], G[:, n + nv + nin :]

    def __call__(self, step: float, outputs: Sequence[str] | None) -> VehicleStateSpace:
        from railmj.sim import native
        from railmj.sim.callbacks import native_callback
        from railmj.sim.forces import box_inputs, installed_forces

        veh, ft, d, m = self.veh, self.ft, self.d, self.veh.model
        nq, nv, n, nws = self.nq, self.nv, self.n, self.nws
        nin = 3 * nws
        self._refresh_values()
        F = ft.F[0]
        ya = ft.ws_tab[0, 4::6]
        Pz, Pd = self.Pz, self.Pd

        boxes = ft.box_tab[0]
        profile = bool(np.any(ft.ws_kind)) and boxes.size > 0

        prescribed = bool(veh._prescribed)  # else the prescribed-motion loads stay 0
        F[:] = 0.0

        def set_inputs(u, udot):
            uu, ud = u.reshape(nws, 3), udot.reshape(nws, 3)
            ya[:] = uu[:, 0]
            if prescribed:
                F[:] = Pz @ np.concatenate([uu[:, 1], uu[:, 2]]) + Pd @ np.concatenate(
                    [ud[:, 1], ud[:, 2]]
                )
            if profile:  # the wheel loads follow the suspension ends' prescribed motion
                boxes[:] = box_inputs(veh, uu[:, 1], -uu[:, 2], ud[:, 1], -ud[:, 2])

        POS, VEL = mujoco.mjtStage.mjSTAGE_POS, mujoco.mjtStage.mjSTAGE_VEL
        NONE = mujoco.mjtStage.mjSTAGE_NONE
        qpos, qvel, act, qacc, act_dot = d.qpos, d.qvel, d.act, d.qacc, d.act_dot
        na = self.na
        nva = nv + na

        def g(skip=NONE):
            # the accelerations and activation rates at the state now in ``d``; ``skip``:
            # the stages whose inputs equal the last call's (a velocity or activation
            # column leaves the positions as they were, an input column the positions
            # and velocities) are not recomputed; nor are the sensors (the outputs come
            # from railmj's output model)
            d.time = 0.0
            mujoco.mj_forwardSkip(m, d, skip, 1)
            out = np.empty(nva)
            out[:nv] = qacc
            out[nv:] = act_dot
            return out

        zero_u = np.zeros(nin)
        set_inputs(zero_u, zero_u)
        qpos[:] = 0.0
        qvel[:] = 0.0
        act[:] = 0.0
        if self.path == "native":  # the plan of the last call, if it still fits
            plan = self._native_plan
            if plan is None or not plan.reads(ft, d):
                plan = self._native_plan = native.NativeForces(d, ft)
            forces = native_callback(plan)
        else:
            forces = installed_forces(ft, d, self.path)
        with forces:
            f0 = g()
            if np.max(np.abs(f0)) > 1e-9:
                raise SimulationError(
                    f"the model is not in equilibrium at rest (|f| = {np.max(np.abs(f0)):.3g})"
                )
            # x' = (qvel, qacc, act_dot): the first block is the state's own velocities
            # (hinge and slide joints, nq == nv), exactly; the rest by central differences
            A = np.zeros((n, n))
            A[:nq, nq : nq + nv] = np.eye(nq)
            lower = A[nq:]
            h2 = 2 * step
            for blk, vec, skip in ((0, qpos, NONE), (nq, qvel, POS), (nq + nv, act, VEL)):
                cols = lower[:, blk : blk + vec.size]
                in_c = self.path == "native" and self.c_loop
                if not (in_c and native.central_columns(m, d, vec, skip, cols, step)):
                    for i in range(vec.size):  # the reference loop (the C one's operations)
                        vec[i] = step
                        fp = g(skip)
                        vec[i] = -step
                        lower[:, blk + i] = (fp - g(skip)) / h2
                        vec[i] = 0.0
                if blk == 0:
                    g()  # positions back at rest for the velocity columns
                elif blk == nq:
                    g(POS)  # velocities back at rest for the activation columns
            B0 = np.zeros((n, nin))
            B1 = np.zeros((n, nin))
            for B, rate in ((B0, False), (B1, True)):
                for j in range(nin):
                    if rate and j % 3 == 0:
                        continue  # the alignment's rate does not enter linear contact
                    if j % 3 and not veh._prescribed:
                        continue  # no suspension end follows the wheelsets' vertical motion
                    vec = np.zeros(nin)
                    vec[j] = step
                    set_inputs(zero_u, vec) if rate else set_inputs(vec, zero_u)
                    fp = g(VEL)
                    set_inputs(zero_u, -vec) if rate else set_inputs(-vec, zero_u)
                    B[nq:, j] = (fp - g(VEL)) / h2
            set_inputs(zero_u, zero_u)
        out = self.out
        names = out.names() if outputs is None else [out.check_name(o) for o in outputs]
        iv = slice(nq, nq + nv)
        # y = Gx x + Ga qacc + Gu u + Gd u': the output model's own maps do not depend
        # on the element values (only on the outputs asked for, the speed and the
        # contact), so an optimiser's candidates pay only for the products
        key = (tuple(names), veh.speed, tuple(repr(ws.contact) for ws in veh.wheelsets))
        G = self._output_maps.get(key)
        if G is None:
            G = self._output_maps[key] = self._output_map(names, step)
            if len(self._output_maps) > 8:
                self._output_maps.pop(next(iter(self._output_maps)))
        Gx, Ga, Gu, Gd = G
        C = Gx + Ga @ A[iv]
        D0 = Gu + Ga @ B0[iv]
        D1 = Gd + Ga @ B1[iv]
        P = self.P
        A, B0, B1, C = A[np.ix_(P, P)], B0[P], B1[P], C[:, P]
        x_front = max(ws.body.station for ws in veh.wheelsets)
        delays = np.repeat([(x_front - ws.body.station) / veh.speed for ws in veh.wheelsets], 3)
        return VehicleStateSpace(
            A, B0, B1, C, D0, D1, list(self.state_names), list(self.inputs), names, delays,
            list(self.components), veh.speed, vehicle_states=list(self.vjoints),
            labels=dict(self.labels), scales=self.scales,
        )  # fmt: skip


_PHASES: dict = {}


def _delay_phase(w: np.ndarray, delays: np.ndarray) -> np.ndarray:
    """``exp(-j w delay)`` (nf, nin), kept for the last few (w, delays): an optimiser's
    candidates share the frequencies of the track and the delays of the geometry."""
    key = (w.size, hash(w.tobytes()), delays.tobytes())
    phase = _PHASES.get(key)
    if phase is None:
        arg = np.outer(w, delays)
        phase = np.cos(arg) - 1j * np.sin(arg)
        phase.flags.writeable = False
        if len(_PHASES) >= 8:
            _PHASES.pop(next(iter(_PHASES)))
        _PHASES[key] = phase
    return phase


def _modal_response(w, phase, lam, CV, WB0, WB1, idx, cols) -> np.ndarray:
    """``sum_i phase_i sum_m CV_om (WB0 + jw WB1)_mi / (jw - lambda_m)`` (nf, nout).

    A real A has its complex eigenvalues in conjugate pairs whose residues are
    conjugate; a pair's two terms are one with a real denominator polynomial,
    ``(a jw + b) / (|lambda|^2 - w^2 - 2 Re(lambda) jw)`` with real ``a, b``, so a pair
    costs one complex reciprocal, in real arithmetic, and the sums over modes are real
    matrix products. Real eigenvalues keep their own terms. (:meth:`VehicleStateSpace._modal`
    checked that the eigenvalues pair up.)
    """
    nout, nin = len(idx), len(cols)
    R0 = CV[idx][:, :, None] * WB0[:, cols][None]  # residues (nout, n, nin)
    R1 = CV[idx][:, :, None] * WB1[:, cols][None]
    has_rate = bool(np.any(R1))
    jw = 1j * w[:, None]
    up, real = lam.imag > 0, lam.imag == 0
    lp = lam[up]
    jw3 = jw[:, :, None]
    G = np.zeros((w.size, nout, nin), dtype=complex)
    if lp.size:
        # a pair's numerator: r / (jw - l) + conj(r) / (jw - conj l)
        #   = (2 Re r jw - 2 Re(r conj l)) / ((jw)^2 - 2 Re l jw + |l|^2)
        coef = []
        for R in (R0, R1) if has_rate else (R0,):
            Rp = R[:, up, :]
            coef += [2.0 * Rp.real, -2.0 * (Rp * np.conj(lp)[None, :, None]).real]
        co = np.concatenate([c.transpose(1, 0, 2).reshape(lp.size, -1) for c in coef], axis=1)
        # 1 / D = (Dr - j Di) / (Dr^2 + Di^2), D = Dr + j Di; in place (the arrays are
        # large enough for memory traffic to matter)
        Dr = (lp.real**2 + lp.imag**2)[None, :] - (w * w)[:, None]
        Di = np.multiply.outer(w, -2.0 * lp.real)
        den = Dr * Dr
        den += Di * Di
        Dr /= den
        Di /= den
        S = np.empty((w.size, co.shape[1]), dtype=complex)  # (nf, ncoef * nout * nin)
        S.real = Dr @ co
        S.imag = -(Di @ co)
        S = S.reshape(w.size, len(coef), nout, nin)
        G += jw3 * S[:, 0] + S[:, 1]  # (a jw + b) / D of B0
        if has_rate:
            G += jw3 * (jw3 * S[:, 2] + S[:, 3])
    if np.any(real):
        Q = 1.0 / (jw - lam[real].real[None, :])  # (nf, nreal)
        G += np.einsum("fm,omi->foi", Q, R0[:, real, :])
        if has_rate:
            G += jw3 * np.einsum("fm,omi->foi", Q, R1[:, real, :])
    return (G * phase[:, None, :]).sum(axis=2)


def linearise(
    veh: Vehicle, step: float = 1e-6, outputs: Sequence[str] | None = None
) -> VehicleStateSpace:
    """Continuous-time state-space model of ``veh`` about straight running (see the
    module docstring).

    ``outputs`` limits the output matrices to the named signals (default all of
    :class:`railmj.sim.outputs.OutputModel`): an optimiser that needs the ride points only
    skips the rest. The force models are the run's own (the native C callback when it
    is built), so each state derivative costs one ``mj_forward``.
    """
    plan = getattr(veh, "_linearisation", None)
    if plan is None or plan.veh is not veh:
        plan = veh._linearisation = _Linearisation(veh)
    return plan(step, outputs)


def _jname(m, dof: int) -> str:
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.dof_jntid[dof])) or str(dof)


def least_damped(modes: Sequence[Mode], max_rate: float | None = None) -> Mode:
    """The mode of least damping ratio (neutral drift modes excluded)."""
    hi = math.inf if max_rate is None else max_rate
    cand = [mo for mo in modes if NEUTRAL_RATE < abs(mo.eigenvalue) <= hi]
    return min(cand, key=lambda mo: mo.damping_ratio)


@dataclass
class CriticalSpeed:
    speed: float | None  # m/s, None if stable over the whole sweep
    tolerance: float  # m/s
    mode: Mode | None
    sweep: list[tuple[float, float]]  # (speed, least damping ratio)


def critical_speed(
    params: Mapping,
    v_min: float = 1.0,
    v_max: float = 80.0,
    step: float = 2.0,
    tol: float = 0.01,
    data_dir: str | Path | None = None,
) -> CriticalSpeed:
    """Lowest speed where the least damping ratio crosses zero: sweep, then bisection.

    The sweep (``step`` m/s) brackets the first sign change; bisection narrows it to
    ``tol`` m/s. Returns ``speed=None`` when no crossing lies in [v_min, v_max].
    ``data_dir``: the folder of the vehicle's data file (``RunConfig.data_dir``).
    """
    check_positive("v_min", v_min, "m/s")
    check_positive("step", step, "m/s")
    check_positive("tol", tol, "m/s")
    if v_max <= v_min:
        raise ParameterError(f"v_max ({v_max} m/s) must exceed v_min ({v_min} m/s)")
    if (v_max - v_min) / step > 10_000 or (v_max - v_min) / tol > 1e9:
        raise ParameterError(
            f"the sweep from {v_min} to {v_max} m/s in steps of {step} m/s (tolerance "
            f"{tol} m/s) is too fine: at most 10000 steps"
        )

    def zeta(V):
        lin = linearise(vehicle_at(params, V, data_dir=data_dir))
        mo = least_damped(lin.modes())
        return mo.damping_ratio, mo

    sweep = []
    prev_v, (prev_z, _) = v_min, zeta(v_min)
    sweep.append((prev_v, prev_z))
    if prev_z < 0:
        return CriticalSpeed(v_min, 0.0, zeta(v_min)[1], sweep)
    nsteps = int(math.ceil((v_max - v_min) / step))
    for k in range(1, nsteps + 1):
        V = min(v_min + k * step, v_max)
        z, _ = zeta(V)
        sweep.append((V, z))
        if z < 0:
            lo, hi = prev_v, V
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                zm, _ = zeta(mid)
                if zm < 0:
                    hi = mid
                else:
                    lo = mid
            vc = 0.5 * (lo + hi)
            return CriticalSpeed(vc, 0.5 * (hi - lo), zeta(vc)[1], sweep)
        prev_v = V
    return CriticalSpeed(None, tol, None, sweep)
