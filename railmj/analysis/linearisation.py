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

from collections.abc import Sequence

import mujoco
import numpy as np

from railmj.analysis.statespace import COMPONENTS, VehicleStateSpace
from railmj.core.errors import ParameterError, SimulationError
from railmj.sim.forces import prescribed_forces
from railmj.sim.outputs import OutputModel, TrackAt
from railmj.vehicles.base import Vehicle

__all__ = ["linearise"]

_INPUT_PREFIX = {"lateral": "ya", "vertical": "zv", "cross_level": "cl"}
_KIND_WORD = {"y": "lateral", "z": "vertical", "phi": "roll", "theta": "pitch", "psi": "yaw"}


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
        from railmj.core.callbacks import native_callback
        from railmj.sim import native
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
