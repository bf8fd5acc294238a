"""Linear analysis of a railmj vehicle, taken from the MuJoCo model itself.

Linearisation
-------------
About straight-track running at speed V (no curvature, no irregularity), the state
``x = [qpos, qvel, act]`` of the compiled model (vehicle DOFs, flywheel hinges, node
joints, spring–damper activations) obeys ``x' = f(x, u)`` with ``u`` the lateral
irregularity under each wheelset. ``f`` is evaluated by ``mj_forward`` with the
wheel–rail callback installed (so the creep forces are included exactly as the time
domain applies them), and the **continuous-time** Jacobians ``A = df/dx``,
``B = df/du`` come from central differences. ``mjd_transitionFD`` is not used: it
refuses RK4 and its Euler-discrete eigenvalues carry O(dt) error. The model is linear
in x and u, so central differences are exact up to rounding (step 1e-6 in SI units).

Inputs enter with geometric delays: wheelset i sees the front wheelset's irregularity
delayed by ``(x_front - x_i)/V`` (``2 lwx / V`` for the rear one).

Outputs: carbody lateral acceleration at named points along the body (``accel_cog``,
``accel_x=<x>``), the body displacements ``y1 psi1 y2 psi2 yc psic``, and per-wheel
creepages and creep forces (``xi_x_fl`` ... ``Fy_rr``).
"""

from __future__ import annotations

import copy
import math
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
import scipy.fft as sp_fft

from railmj.callbacks import control_callback
from railmj.errors import ParameterError, RailmjError, SimulationError, check_positive
from railmj.vehicle.two_axle import WHEEL_NAMES, TwoAxleVehicle

__all__ = [
    "Mode",
    "VehicleStateSpace",
    "critical_speed",
    "en12299_wd",
    "frequency_run",
    "least_damped",
    "linearise",
    "vehicle_at",
]

_SHORT = {"front_left": "fl", "front_right": "fr", "rear_left": "rl", "rear_right": "rr"}
DOFS = ("y1", "psi1", "y2", "psi2", "yc", "psic")


@dataclass
class Mode:
    """One eigenvalue of the linearised vehicle."""

    eigenvalue: complex
    frequency: float  # Hz (damped, |Im| / 2 pi)
    damping_ratio: float  # -Re / |lambda|
    label: str  # dominant body and DOF, e.g. "wheelset 1 lateral"
    participation: dict[str, float]  # share of each vehicle DOF (and "internal")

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
    """``x' = A x + B u``, ``y = C x + D u`` (continuous time) with named signals.

    ``u`` is the lateral irregularity under each wheelset [m]; ``delays`` [s] are the
    input delays relative to the front wheelset. Units of outputs: m/s², m, rad, -, N.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    delays: np.ndarray
    speed: float
    scales: np.ndarray = field(repr=False, default=None)

    def output_index(self, name: str) -> int:
        try:
            return self.output_names.index(name)
        except ValueError:
            raise ParameterError(
                f"unknown output {name!r}; outputs: {', '.join(self.output_names)}"
            ) from None

    def frf(self, freq_hz: np.ndarray, outputs: Sequence[str] | None = None) -> np.ndarray:
        """Response (nf, nout) to the front wheelset's irregularity, the others delayed.

        ``H(jw) = sum_i [C (jw - A)^-1 B_i + D_i] exp(-jw delay_i)``.
        """
        w = 2 * np.pi * np.atleast_1d(np.asarray(freq_hz, dtype=float))
        idx = (
            list(range(len(self.output_names)))
            if outputs is None
            else [self.output_index(o) for o in outputs]
        )
        C, D = self.C[idx], self.D[idx]
        phase = np.exp(-1j * w[:, None] * self.delays[None, :])  # (nf, nin)
        modal = self._modal()
        if modal is not None:
            lam, CV, WB = modal
            G = 1.0 / (1j * w[:, None] - lam[None, :])  # (nf, n)
            # H(w) = CV diag(G) WB + D, contracted with the input phases
            # plain einsum loops: for these thin shapes they beat BLAS calls, which are
            # slow on machines where OPENBLAS_CORETYPE is pinned
            u = np.einsum("ni,fi->fn", WB, phase)
            return np.einsum("fn,on->fo", G * u, CV[idx]) + np.einsum("fi,oi->fo", phase, D)
        n = self.A.shape[0]
        out = np.empty((w.size, len(idx)), dtype=complex)
        eye = np.eye(n)
        chunk = 256
        for a in range(0, w.size, chunk):
            ws = w[a : a + chunk]
            M = 1j * ws[:, None, None] * eye[None] - self.A[None]
            rhs = np.broadcast_to(self.B, (ws.size, *self.B.shape))
            X = np.linalg.solve(M, rhs)  # (nc, n, nin)
            H = np.einsum("on,cni->coi", C, X) + D[None]
            out[a : a + chunk] = np.einsum("coi,ci->co", H, phase[a : a + chunk])
        return out

    def _modal(self):
        """Eigen-decomposition ``(lambda, C V, V^-1 B)`` if it is accurate, else None.

        Checked against a direct solve at a test frequency: a (nearly) defective A makes
        the modal form inaccurate, and then the direct solves are used.
        """
        if getattr(self, "_modal_cache", None) is not None:
            return self._modal_cache or None
        lam, Vm = np.linalg.eig(self.A)
        try:
            WB = np.linalg.solve(Vm, self.B)
        except np.linalg.LinAlgError:
            self._modal_cache = ()
            return None
        CV = self.C @ Vm
        ok = True
        for wt in (2 * np.pi * 0.7, 2 * np.pi * 9.3):
            direct = self.C @ np.linalg.solve(1j * wt * np.eye(len(lam)) - self.A, self.B)
            modal = (CV / (1j * wt - lam)[None, :]) @ WB
            scale = np.max(np.abs(direct)) or 1.0
            ok &= np.max(np.abs(modal - direct)) <= 1e-9 * scale
        self._modal_cache = (lam, CV, WB) if ok else ()
        return self._modal_cache or None

    def modes(self) -> list[Mode]:
        """All eigenvalues with frequency, damping ratio and a label, slowest first."""
        lam, vec = np.linalg.eig(self.A)
        modes = []
        npos = len(self.scales)
        for k in range(lam.size):
            mag = abs(lam[k])
            zeta = -lam[k].real / mag if mag > 1e-9 else 0.0
            disp = np.abs(vec[:npos, k]) * self.scales
            veh = disp[: len(DOFS)].sum()
            tot = disp.sum() or 1.0
            part = {name: float(disp[i] / (veh or 1.0)) for i, name in enumerate(DOFS)}
            # share of the internal network coordinates (flywheels, nodes) in the mode
            part["internal"] = float(disp[len(DOFS) :].sum() / tot)
            modes.append(
                Mode(
                    complex(lam[k]),
                    abs(lam[k].imag) / (2 * np.pi),
                    float(zeta),
                    _label(part, mag),
                    part,
                )
            )
        modes.sort(key=lambda m: (abs(m.eigenvalue), -m.eigenvalue.imag))
        return modes


def _label(part: Mapping[str, float], mag: float) -> str:
    if mag < 1e-9:
        return "neutral (network drift)"
    if part["internal"] > 0.9:
        return "suspension internal"
    dof = max(DOFS, key=lambda d: part[d])
    body = {
        "y1": "wheelset 1",
        "psi1": "wheelset 1",
        "y2": "wheelset 2",
        "psi2": "wheelset 2",
        "yc": "carbody",
        "psic": "carbody",
    }[dof]
    kind = "lateral" if dof.startswith("y") else "yaw"
    w1 = part["y1"] + part["psi1"]
    w2 = part["y2"] + part["psi2"]
    if body.startswith("wheelset") and min(w1, w2) > 0.25 * max(w1, w2):
        body = "wheelsets"
    return f"{body} {kind}"


def vehicle_at(params: Mapping, speed: float, reuse: bool = True) -> TwoAxleVehicle:
    """The compiled vehicle at ``speed`` (the time step does not enter the Jacobian).

    With ``reuse``, a vehicle compiled earlier in this process with the same parameters
    apart from the suspension element values (and the same simplified network
    topologies) is updated in place — element values through the compiled model's
    fields, speed through the wheel–rail model — instead of being rebuilt: what an
    optimiser evaluating many candidates of one layout wants. ``tests/test_fast_paths``
    checks that a reused vehicle linearises exactly as a fresh build.
    """
    if not reuse:
        return TwoAxleVehicle(copy.deepcopy(dict(params)), speed, 1e-3, "rk4")
    key, values = _reuse_key(params)
    cache = _cache()
    veh = cache.get(key)
    if veh is not None:
        try:
            for side, vals in values.items():
                veh.set_suspension(side, **vals)
            veh.set_speed(speed)
            return veh
        except RailmjError:
            cache.pop(key, None)
    veh = TwoAxleVehicle(copy.deepcopy(dict(params)), speed, 1e-3, "rk4")
    if len(cache) >= 4:
        cache.pop(next(iter(cache)))
    cache[key] = veh
    return veh


_LOCAL = threading.local()  # one cache per thread: a vehicle is mutated when reused


def _cache() -> dict:
    if not hasattr(_LOCAL, "vehicles"):
        _LOCAL.vehicles = {}
    return _LOCAL.vehicles


def _reuse_key(params: Mapping) -> tuple[str, dict]:
    """(cache key, element values per side): the key holds everything but the values."""
    import json

    from railmj.layouts import layout as make_layout

    rest = {k: v for k, v in params.items() if k != "suspension"}
    sig, values = {}, {}
    for side, sus in params["suspension"].items():
        vals = {k: float(v) for k, v in sus.items() if k != "layout"}
        net = make_layout(sus["layout"], **vals)
        sig[side] = [sus["layout"], repr(net.signature()), sorted(vals)]
        values[side] = vals
    return json.dumps([rest, sig], sort_keys=True, default=repr), values


def _linear_callback(veh: TwoAxleVehicle, u: np.ndarray) -> Callable:
    """Straight-track force callback reading the irregularities from ``u``."""
    from railmj.callbacks import NetworkControls

    controls = NetworkControls(veh.networks)
    wr = veh.wheelrail
    yq, pq, yd, pd = veh.y_q, veh.psi_q, veh.y_dof, veh.psi_dof
    zero = np.zeros(2)

    def callback(m, d):
        if controls:
            controls(m, d)
        lat, yaw = wr.wheelset_forces(d.qpos[yq], d.qpos[pq], d.qvel[yd], d.qvel[pd], u, zero)
        d.qfrc_applied[yd] = lat
        d.qfrc_applied[pd] = yaw
        d.qfrc_applied[veh.vadr["yc"]] = 0.0

    return callback


def linearise(
    veh: TwoAxleVehicle, points: Sequence[float] = (0.0,), step: float = 1e-6
) -> VehicleStateSpace:
    """Continuous-time state-space model of ``veh`` about straight running.

    ``points``: positions x [m] along the carbody (from its centre, forward positive)
    where the lateral acceleration is an output (``accel_cog`` for 0).
    """
    m = veh.model
    d = mujoco.MjData(m)
    nq, nv, na = m.nq, m.nv, m.na
    if nq != nv:
        raise ParameterError("linearise supports models without free/ball joints")
    n = nq + nv + na
    u = np.zeros(2)
    cb = _linear_callback(veh, u)
    wr = veh.wheelrail

    def f(x):
        d.qpos[:] = x[:nq]
        d.qvel[:] = x[nq : nq + nv]
        d.act[:] = x[nq + nv :]
        d.time = 0.0
        mujoco.mj_forward(m, d)
        return np.concatenate([d.qvel, d.qacc, d.act_dot])

    dof_q = [veh.qadr[k] for k in DOFS]

    def g(x, uu):
        """Outputs that are not state derivatives (displacements, creepages, forces), for
        a batch of states ``x`` (m, n) and inputs ``uu`` (m, 2)."""
        q, v = x[:, :nq], x[:, nq : nq + nv]
        yr = q[:, veh.y_q] - uu
        xi_x, xi_y, phi = wr.creepages(
            yr, q[:, veh.psi_q], v[:, veh.y_dof], v[:, veh.psi_dof], np.zeros(2)
        )
        Fx, Fy = wr.wheel_forces(xi_x, xi_y, phi)
        m_ = x.shape[0]
        return np.concatenate(
            [
                q[:, dof_q],
                xi_x.reshape(m_, 4),
                np.repeat(xi_y, 2, axis=1),
                Fx.reshape(m_, 4),
                Fy.reshape(m_, 4),
            ],
            axis=1,
        )

    x0 = np.zeros(n)
    with control_callback(cb):
        f0 = f(x0)
        if np.max(np.abs(f0)) > 1e-9:
            raise SimulationError(
                f"the model is not in equilibrium at rest (|f| = {np.max(np.abs(f0)):.3g})"
            )
        A = np.empty((n, n))
        for i in range(n):
            e = np.zeros(n)
            e[i] = step
            A[:, i] = (f(x0 + e) - f(x0 - e)) / (2 * step)
        B = np.empty((n, 2))
        for j in range(2):
            u[:] = 0.0
            u[j] = step
            fp = f(x0)
            u[j] = -step
            fm = f(x0)
            u[:] = 0.0
            B[:, j] = (fp - fm) / (2 * step)
    E = step * np.eye(n)
    zu = np.zeros((n, 2))
    Gx = ((g(E, zu) - g(-E, zu)) / (2 * step)).T
    Eu = step * np.eye(2)
    zx = np.zeros((2, n))
    Gu = ((g(zx, Eu) - g(zx, -Eu)) / (2 * step)).T
    # accelerations at points along the carbody: yc'' + x psic''
    acc_rows, acc_d, acc_names = [], [], []
    iyc = nq + veh.vadr["yc"]
    ipc = nq + veh.vadr["psic"]
    for xp in points:
        acc_rows.append(A[iyc] + xp * A[ipc])
        acc_d.append(B[iyc] + xp * B[ipc])
        acc_names.append("accel_cog" if xp == 0 else f"accel_x={xp:g}")
    wn = [_SHORT[w] for w in WHEEL_NAMES]
    out_names = (
        acc_names
        + list(DOFS)
        + [f"xi_x_{w}" for w in wn]
        + [f"xi_y_{w}" for w in wn]
        + [f"Fx_{w}" for w in wn]
        + [f"Fy_{w}" for w in wn]
    )
    C = np.vstack([np.array(acc_rows), Gx])
    D = np.vstack([np.array(acc_d), Gu])
    names = (
        [f"q:{_jname(m, i)}" for i in range(nq)]
        + [f"v:{_jname(m, i)}" for i in range(nv)]
        + [f"act:{mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i)}" for i in range(na)]
    )
    # displacement scales for mode labels: lateral in m, yaw times a body length
    scales = np.ones(nq)
    order = [veh.qadr[k] for k in DOFS]
    perm = order + [i for i in range(nq) if i not in order]
    lengths = {"psi1": veh.lwy, "psi2": veh.lwy, "psic": veh.lwx}
    for k in DOFS:
        scales[DOFS.index(k)] = lengths.get(k, 1.0)
    for j in range(len(DOFS), nq):
        jid = int(m.dof_jntid[perm[j]])
        scales[j] = 0.1 if m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_HINGE else 1.0
    # reorder the state so the vehicle DOFs come first (labels use that)
    P = np.concatenate([perm, [nq + p for p in perm], np.arange(2 * nq, n)])
    A, B, C = A[np.ix_(P, P)], B[P], C[:, P]
    names = [names[p] for p in P]
    delays = (veh.station[0] - veh.station) / veh.speed
    return VehicleStateSpace(
        A, B, C, D, names, ["yt1", "yt2"], out_names, delays, veh.speed, scales
    )


def _jname(m, dof: int) -> str:
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.dof_jntid[dof])) or str(dof)


def least_damped(modes: Sequence[Mode], max_rate: float | None = None) -> Mode:
    """The mode of least damping ratio (neutral drift modes excluded)."""
    cand = [
        mo
        for mo in modes
        if abs(mo.eigenvalue) > 1e-6 and (max_rate is None or abs(mo.eigenvalue) <= max_rate)
    ]
    return min(cand, key=lambda mo: mo.damping_ratio)


@dataclass
class CriticalSpeed:
    speed: float | None  # m/s, None if stable over the whole sweep
    tolerance: float  # m/s
    mode: Mode | None
    sweep: list[tuple[float, float]]  # (speed, least damping ratio)


def critical_speed(
    params: Mapping, v_min: float = 1.0, v_max: float = 80.0, step: float = 2.0, tol: float = 0.01
) -> CriticalSpeed:
    """Lowest speed where the least damping ratio crosses zero: sweep, then bisection.

    The sweep (``step`` m/s) brackets the first sign change; bisection narrows it to
    ``tol`` m/s. Returns ``speed=None`` when no crossing lies in [v_min, v_max].
    """
    check_positive("v_min", v_min, "m/s")
    check_positive("step", step, "m/s")
    check_positive("tol", tol, "m/s")
    if v_max <= v_min:
        raise ParameterError(f"v_max ({v_max} m/s) must exceed v_min ({v_min} m/s)")

    def zeta(V):
        lin = linearise(vehicle_at(params, V))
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


def en12299_wd(freq_hz: np.ndarray) -> np.ndarray:
    """|Wd(j 2 pi f)|, the EN 12299 / ISO 2631 lateral weighting (assessment.md)."""
    f = np.asarray(freq_hz, dtype=float)
    s = 2j * np.pi * f
    w1, w2, w3, w4 = (2 * np.pi * x for x in (0.4, 100.0, 2.0, 2.0))
    Q1, Q2 = 0.71, 0.63
    hp = s**2 / (s**2 + w1 * s / Q1 + w1**2)
    lp = w2**2 / (s**2 + w2 * s / Q1 + w2**2)
    tr = (1 + s / w3) / (1 + s / (Q2 * w4) + s**2 / w4**2)
    return np.abs(hp * lp * tr)


def psd_rms(
    lin: VehicleStateSpace,
    track,
    output: str = "accel_cog",
    weighting: bool = False,
    npts: int = 2000,
) -> float:
    """RMS of ``output`` for a track given by its one-sided lateral PSD (band of the track).

    ``RMS² = ∫ |H(ω)|² S(Ω)/V dω`` with ω = V Ω, over the track's wavelength band,
    integrated on a log-spaced grid (trapezoid, ``npts`` points).
    """
    if not getattr(track, "has_psd", False):
        raise ParameterError(f"track kind {track.kind!r} has no PSD; use its realisation")
    lo, hi = track.band or (1.0, 100.0)
    Om = np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, npts)
    V = lin.speed
    f = V * Om / (2 * np.pi)
    H = lin.frf(f, [output])[:, 0]
    if weighting:
        H = H * en12299_wd(f)
    S = track.lateral_psd(Om)
    return float(np.sqrt(np.trapezoid(np.abs(H) ** 2 * S, Om)))


def realisation_response(
    lin: VehicleStateSpace, track, outputs: Sequence[str], weighting: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Steady-state outputs along a grid track's realisation.

    The lateral irregularity on the track's grid is Fourier-transformed over its whole
    length (periodic, as the generated tracks are by construction; a measured record is
    treated as one period), each harmonic goes through the FRF with the wheelsets'
    geometric delays, and the inverse transform gives every output as a function of
    the front wheelset's position. Returns ``(s, Y)``: grid positions [m] (n,) and the
    outputs (n, nout).
    """
    s, lat = track.realisation("lateral")
    ds = float(s[1] - s[0])
    if not np.allclose(np.diff(s), ds, rtol=1e-6):
        raise ParameterError("realisation_response needs a track on a uniform grid")
    harm = getattr(track, "harmonics", {}).get("lateral")
    if harm is not None and float(s[0]) == 0.0:
        # generated tracks: the harmonics on the Fourier lattice of the track length are
        # the spectrum itself (no FFT of the grid needed)
        L = float(harm.length)
        n = int(round(L / ds))
        X = np.zeros(int(harm.index.max()) + 1, dtype=complex)
        X[harm.index] = 0.5 * n * harm.amplitude * np.exp(1j * harm.phase)
    else:
        n = s.size - 1 if np.isclose(lat[0], lat[-1]) and s.size % 2 == 1 else s.size
        L = n * ds
        X = np.fft.rfft(lat[:n])
    k = np.arange(X.size)
    Om = 2 * np.pi * k / L
    keep = (k > 0) & (np.abs(X) > 1e-9 * np.abs(X).max(initial=0.0))
    if getattr(track, "band", None):  # generated tracks carry nothing outside their band
        lo, hi = track.band
        keep &= (Om >= 2 * np.pi / hi * (1 - 1e-9)) & (Om <= 2 * np.pi / lo * (1 + 1e-9))
    f = lin.speed * Om[keep] / (2 * np.pi)
    # outputs whose rows of [C D] are equal or opposite (e.g. the two wheels' lateral
    # creepages of one wheelset) are transformed once
    rows = [
        np.concatenate([lin.C[lin.output_index(o)], lin.D[lin.output_index(o)]]) for o in outputs
    ]
    unique: list[int] = []
    source: list[tuple[int, float]] = []
    for r in rows:
        for u_i, j in enumerate(unique):
            if np.array_equal(r, rows[j]):
                source.append((u_i, 1.0))
                break
            if np.array_equal(r, -rows[j]):
                source.append((u_i, -1.0))
                break
        else:
            source.append((len(unique), 1.0))
            unique.append(len(source) - 1)
    H = lin.frf(f, [outputs[j] for j in unique])
    if weighting:
        H = H * en12299_wd(f)[:, None]
    # Output grid: 4 points per shortest wavelength in the band (twice Nyquist; the
    # products in T-gamma need more than 2), far fewer than the track's own grid.
    kmax = int(k[keep].max()) if keep.any() else 1
    n_out = sp_fft.next_fast_len(max(8 * kmax + 2, 64), real=True)
    Z = np.zeros((len(unique), n_out // 2 + 1), dtype=complex)
    kk = k[keep]
    Z[:, kk] = (X[keep][:, None] * H).T * (n_out / n)
    base = sp_fft.irfft(Z, n_out, axis=1)
    idx = np.array([u_i for u_i, _ in source])
    sign = np.array([sg for _, sg in source])
    out = base[idx].T * sign
    s_out = s[0] + np.arange(n_out) * (L / n_out)
    return s_out, out


def frequency_run(cfg: Mapping, psd: bool = True) -> dict:
    """``railmj run --method frequency``: the linear ride on the run's track.

    For a track with a PSD the RMS comes from the PSD over its band; the time series
    metrics (Tγ) and the RMS over the run's metrics window come from the realisation
    through its FFT. Same summary keys as the time-domain run; with ``psd`` also the
    PSD-based RMS (unweighted and Wd-weighted) for tracks that have a PSD.
    """
    import time as _time

    from railmj.simulate import SUMMARY_UNITS, rcf_per_wheel, resolve_config
    from railmj.track import make_track

    t0 = _time.perf_counter()
    cfg = resolve_config(cfg)
    sim = cfg["simulation"]
    V = float(sim["speed"])
    params = {**cfg["vehicle"], "_dir": cfg["_vehicle_dir"]}
    veh = vehicle_at(params, V)
    lin = linearise(veh)
    modes = lin.modes()
    weak = least_damped(modes)
    if weak.damping_ratio <= 0:
        raise SimulationError(
            f"the vehicle is unstable at {V} m/s: least damping ratio {weak.damping_ratio:.4f} "
            f"({weak.label}, {weak.frequency:.3f} Hz); a ride RMS would be meaningless"
        )
    track = make_track(cfg["track"])
    from railmj.track import SpectralTrack

    straight = isinstance(track, SpectralTrack) or not np.any(
        track.sample(np.linspace(*(track.s_range or (0.0, 1000.0)), 2001)).curvature
    )
    if not straight:
        raise ParameterError(
            "--method frequency handles straight track with irregularities; this track has "
            "curvature: use --method time"
        )
    outs = ["accel_cog"] + [
        f"{q}_{w}" for q in ("xi_x", "xi_y", "Fx", "Fy") for w in ("fl", "fr", "rl", "rr")
    ]
    s_grid, series = realisation_response(lin, track, outs)
    s0 = veh.lwx if sim["start"] == "auto" else float(sim["start"])
    t_end = float(sim["duration"])
    win = sim["metrics_window"] or [sim["settle"], t_end]
    # the response is a function of the front wheelset's position s0 + lwx + V t
    sf0 = s0 + veh.station[0]
    s_hi = sf0 + V * t_end
    lo, hi = getattr(track, "s_range", None) or (-np.inf, np.inf)
    if s_hi > hi + 1e-9 or s0 + veh.station[-1] < lo - 1e-9:
        raise ParameterError(
            f"the run needs the track up to s = {s_hi:.1f} m, but the track covers "
            f"{lo:.1f} .. {hi:.1f} m: shorten simulation.duration or lengthen track.length"
        )
    mask = (s_grid >= sf0 + V * win[0]) & (s_grid <= sf0 + V * win[1])
    if mask.sum() < 10:
        raise ParameterError(f"the metrics window {win} s covers too little of the track")
    series = series[mask]
    acc = series[:, 0]
    _, weighted = realisation_response(lin, track, ["accel_cog"], weighting=True)
    acc_wd = weighted[mask, 0]
    xi_x, xi_y, Fx, Fy = (series[:, 1 + 4 * i : 5 + 4 * i] for i in range(4))
    dt = float(s_grid[1] - s_grid[0]) / V
    tg = np.abs(Fx * xi_x) + np.abs(Fy * xi_y)
    tg_mean = tg.mean(axis=0)
    out = {
        "rms_lateral_accel_cog": float(np.sqrt(np.mean(acc**2))),
        "rms_lateral_accel_cog_wd": float(np.sqrt(np.mean(acc_wd**2))),
        "tgamma_mean": float(tg_mean.mean()),
        "tgamma_per_wheel": {w: float(v) for w, v in zip(WHEEL_NAMES, tg_mean, strict=True)},
        "rcf_damage_per_wheel": rcf_per_wheel(tg),
        "peak_lateral_accel_cog": float(np.max(np.abs(acc))),
        "speed": V,
        "duration": t_end,
        "metrics_window": [float(win[0]), float(win[1])],
        "steps": 0,
        "timestep": dt,
        "integrator": "linear frequency domain",
        "wall_time": _time.perf_counter() - t0,
        "real_time_factor": None,
        "lateral_layout": cfg["vehicle"]["suspension"]["lateral"]["layout"],
        "longitudinal_layout": cfg["vehicle"]["suspension"]["longitudinal"]["layout"],
        "track": cfg["track"].get("kind"),
        "least_damping_ratio": weak.damping_ratio,
        "least_damped_mode": weak.label,
        "units": SUMMARY_UNITS,
    }
    if psd and getattr(track, "has_psd", False):
        out["rms_lateral_accel_cog_psd"] = psd_rms(lin, track)
        out["rms_lateral_accel_cog_wd_psd"] = psd_rms(lin, track, weighting=True)
    out["wall_time"] = _time.perf_counter() - t0
    return out
