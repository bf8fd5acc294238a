r"""Exact solutions of the two-mass validation models A and B (``vehicles.md`` A, B).

Both models are linear and time invariant.  Responses from rest are computed exactly by
augmenting the state equations with an *exosystem* that generates the forcing (a
constant for a step, a ``cos``/``sin`` pair for a harmonic) and taking matrix
exponentials of the augmented matrix, so there is no integration error: results agree
with closed forms to round-off (~1e-12 relative on a 10 s window).

Model A (step force on mass 2)::

    ground --K-- m1 ==[ Ks || b ]== m2 <-- F (step at t = 0)

With a compliant inerter (``end_stiffness`` given) the inerter branch becomes
``b -- (ke || ce || be)`` (ideal inerter in series with a coupling of spring
``end_stiffness``, damper ``end_damping`` and inerter ``end_inertance``), introducing
the node ``q`` between the ideal inerter (attached to mass 1) and the coupling
(attached to mass 2).

Model B::

    ground --(k1 || c1)-- m1 --k3-- m2 --k2-- ground,   network Y(s) across (m1, m2)

The network (one of the layouts of :mod:`networks_ref`, default ``L1``..``L6`` with
keys ``ky, cs, ks, bs, bs2``) acts on ``u = x1 - x2`` or, with a location matrix
``V`` (shape ``(2, r)``), one copy of the network acts on each ``u_j = V[:, j] . x``
and applies the generalised force ``-V[:, j] F_j`` (``F_j`` the network force for
``u_j``, see :mod:`networks_ref`), i.e. the network enters through
``Lm = V V^T``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import scipy.linalg

from . import networks_ref as nr

__all__ = [
    "MODEL_A",
    "MODEL_B",
    "lti_exo_response",
    "model_a_matrices",
    "model_a_response",
    "model_b_frequency_response",
    "model_b_matrices",
    "model_b_response",
    "model_b_static",
]

#: Model A parameters (``vehicles.md`` table A), SI.
MODEL_A: dict[str, float] = {
    "m1": 1250.0,
    "m2": 15000.0,
    "b": 1000.0,
    "K": 0.35e6,
    "Ks": 2.5e6,
}

#: Model B parameters (``vehicles.md`` table B), SI.
MODEL_B: dict[str, float] = {
    "m1": 1250.0,
    "m2": 3000.0,
    "k1": 8e5,
    "k2": 9e5,
    "k3": 6.8e5,
    "c1": 6.3e4,
    "ky": 2.55e5,
    "ks": 2.99e5,
    "cs": 5.20e4,
    "bs": 6.67e3,
    "bs2": 4e3,
}


def _merge(defaults: Mapping[str, float], overrides: Mapping[str, Any]) -> dict[str, float]:
    unknown = set(overrides) - set(defaults)
    if unknown:
        raise TypeError(f"unknown parameter(s): {sorted(unknown)}")
    out = dict(defaults)
    out.update({k: float(v) for k, v in overrides.items()})
    return out


# ----------------------------------------------------------------------------------
# Exact LTI response with an exosystem
# ----------------------------------------------------------------------------------


def lti_exo_response(
    A: np.ndarray,
    E: np.ndarray,
    W: np.ndarray,
    w0: np.ndarray,
    t: Any,
    z0: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact response of ``z' = A z + E w``, ``w' = W w`` at times ``t``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    E : ndarray, shape (n, m)
    W : ndarray, shape (m, m)
        Exosystem generating the input, ``w(0) = w0``.
    w0 : ndarray, shape (m,)
    t : array_like
        Times >= 0, s.  A uniformly spaced grid is propagated with one transition
        matrix per step; otherwise one matrix exponential per time.
    z0 : ndarray, optional
        Initial state (default rest).

    Returns
    -------
    z, zdot : ndarray, shape (len(t), n)
        State and its exact time derivative.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if np.any(t < 0):
        raise ValueError("times must be >= 0 (the response starts from t = 0)")
    n, m = A.shape[0], W.shape[0]
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = A
    aug[:n, n:] = E
    aug[n:, n:] = W
    y0 = np.concatenate([np.zeros(n) if z0 is None else np.asarray(z0, float), w0])
    out = np.empty((t.size, n + m))
    dt = np.diff(t)
    uniform = t.size > 2 and np.all(dt > 0) and np.ptp(dt) <= 1e-12 * max(dt[0], 1e-300)
    if uniform:
        phi = scipy.linalg.expm(aug * dt[0])
        y = scipy.linalg.expm(aug * t[0]) @ y0
        for i in range(t.size):
            out[i] = y
            y = phi @ y
    else:
        for i, ti in enumerate(t):
            out[i] = scipy.linalg.expm(aug * ti) @ y0
    deriv = out @ aug.T
    return out[:, :n], deriv[:, :n]


def _second_order_first_order(
    M: np.ndarray, C: np.ndarray, K: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return (A, Minv) of ``[x; v]' = A [x; v] + [0; Minv f]``."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ C
    return A, Minv


# ----------------------------------------------------------------------------------
# Model A
# ----------------------------------------------------------------------------------


def model_a_matrices(
    end_stiffness: float | None = None,
    end_damping: float = 0.0,
    end_inertance: float = 0.0,
    **overrides: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Mass, damping and stiffness matrices of model A and the unit force vector.

    Parameters
    ----------
    end_stiffness : float or None
        None (or ``inf``): ideal inerter, DOFs ``[x1, x2]``.  Otherwise the inerter is
        ``b`` in series with ``end_stiffness || end_damping || end_inertance`` and the
        DOFs are ``[x1, x2, q]`` (``q`` the node between them).
    end_damping : float
        Damper in parallel with the end stiffness, N s/m.
    end_inertance : float
        Inerter in parallel with the end stiffness, kg.
    **overrides
        ``m1, m2, b, K, Ks``.

    Returns
    -------
    M, C, K, f : ndarray
        ``M x'' + C x' + K x = f F(t)``.
    """
    p = _merge(MODEL_A, overrides)
    m1, m2, b, k, ks = p["m1"], p["m2"], p["b"], p["K"], p["Ks"]
    if end_stiffness is None or np.isinf(end_stiffness):
        if end_damping or end_inertance:
            raise ValueError("end_damping/end_inertance need a finite end_stiffness")
        M = np.array([[m1 + b, -b], [-b, m2 + b]])
        K = np.array([[k + ks, -ks], [-ks, ks]])
        return M, np.zeros((2, 2)), K, np.array([0.0, 1.0])
    ke, ce, be = float(end_stiffness), float(end_damping), float(end_inertance)
    M = np.array([[m1 + b, 0.0, -b], [0.0, m2 + be, -be], [-b, -be, b + be]])
    K = np.array([[k + ks, -ks, 0.0], [-ks, ks + ke, -ke], [0.0, -ke, ke]])
    C = np.array([[0.0, 0.0, 0.0], [0.0, ce, -ce], [0.0, -ce, ce]])
    return M, C, K, np.array([0.0, 1.0, 0.0])


def model_a_response(
    t: Any,
    force: float = 1e4,
    end_stiffness: float | None = None,
    end_damping: float = 0.0,
    end_inertance: float = 0.0,
    **overrides: float,
) -> dict[str, np.ndarray]:
    """Exact step response of model A from rest.

    Parameters
    ----------
    t : array_like
        Times >= 0, s.
    force : float
        Step force on mass 2 from t = 0, N.
    end_stiffness, end_damping, end_inertance : float
        Compliant inerter coupling, see :func:`model_a_matrices`.
    **overrides
        ``m1, m2, b, K, Ks``.

    Returns
    -------
    dict
        ``x1, v1, a1, x2, v2, a2`` (m, m/s, m/s^2) at ``t``; with a compliant coupling
        also ``xq, vq, aq`` of the inerter/coupling node.
    """
    M, C, K, f = model_a_matrices(end_stiffness, end_damping, end_inertance, **overrides)
    A, Minv = _second_order_first_order(M, C, K)
    n = M.shape[0]
    E = np.concatenate([np.zeros(n), Minv @ f * force])[:, None]
    z, zd = lti_exo_response(A, E, np.zeros((1, 1)), np.ones(1), t)
    out = {}
    for i, name in enumerate(["1", "2", "q"][:n]):
        out["x" + name] = z[:, i]
        out["v" + name] = z[:, n + i]
        out["a" + name] = zd[:, n + i]
    return out


# ----------------------------------------------------------------------------------
# Model B
# ----------------------------------------------------------------------------------


def _location(location: Any) -> np.ndarray:
    if location is None:
        return np.array([[1.0], [-1.0]])
    V = np.asarray(location, dtype=float)
    if V.ndim == 1:
        V = V[:, None]
    if V.ndim != 2 or V.shape[0] != 2:
        raise ValueError("location matrix must have shape (2, r)")
    return V


def _network_params(p: Mapping[str, float]) -> dict[str, float]:
    return dict(p)


def model_b_matrices(
    layout: str,
    location: Any = None,
    network_params: Mapping[str, float] | None = None,
    **overrides: float,
) -> dict[str, Any]:
    """First-order matrices of model B with the network's internal states.

    Parameters
    ----------
    layout : str
        Network layout (``L1``..``L6`` or any layout of :mod:`networks_ref`).
    location : array_like, shape (2, r), optional
        Location matrix columns ``V[:, j]``; default ``[[1], [-1]]`` (``x1 - x2``).
    network_params : mapping, optional
        Element values for layouts whose keys are not in :data:`MODEL_B` (e.g. GN1);
        they update the model-B values.
    **overrides
        Any key of :data:`MODEL_B`.

    Returns
    -------
    dict
        ``A`` (first-order matrix, state ``[x1, x2, v1, v2, z_1, ..., z_r]``),
        ``Bf`` (``(n, 2)`` input matrix of ``[Fs1, Fs2]``), ``M``, ``C``, ``K``
        (mechanical matrices including the network's direct spring, damper and inerter
        terms), ``ss`` (the network :class:`networks_ref.NetworkSS`), ``V``.
    """
    p = _merge(MODEL_B, overrides)
    params = _network_params(p)
    if network_params:
        params.update(network_params)
    V = _location(location)
    r = V.shape[1]
    ss = nr.state_space(layout, params)
    nz = ss.A.shape[0]
    M = np.diag([p["m1"], p["m2"]])
    C = np.array([[p["c1"], 0.0], [0.0, 0.0]])
    K = np.array([[p["k1"] + p["k3"], -p["k3"]], [-p["k3"], p["k2"] + p["k3"]]])
    Lm = V @ V.T
    M = M + ss.D[2] * Lm
    C = C + ss.D[1] * Lm
    K = K + ss.D[0] * Lm
    Minv = np.linalg.inv(M)
    n = 4 + r * nz
    A = np.zeros((n, n))
    A[0:2, 2:4] = np.eye(2)
    A[2:4, 0:2] = -Minv @ K
    A[2:4, 2:4] = -Minv @ C
    for j in range(r):
        sl = slice(4 + j * nz, 4 + (j + 1) * nz)
        v = V[:, j]
        A[2:4, sl] = -Minv @ np.outer(v, ss.C)
        A[sl, sl] = ss.A
        A[sl, 0:2] = np.outer(ss.B, v)
    Bf = np.zeros((n, 2))
    Bf[2:4, :] = Minv
    return {"A": A, "Bf": Bf, "M": M, "C": C, "K": K, "ss": ss, "V": V}


def _forcing_terms(
    forcing: Mapping[str, Any],
) -> list[tuple[int, str, float, float, float]]:
    terms: list[tuple[int, str, float, float, float]] = []
    for key, spec in forcing.items():
        if key not in ("Fs1", "Fs2"):
            raise ValueError(f"forcing keys are 'Fs1' and 'Fs2', got {key!r}")
        idx = 0 if key == "Fs1" else 1
        specs: Sequence[Any] = spec if isinstance(spec, (list, tuple)) else [spec]
        for sp in specs:
            if isinstance(sp, (int, float, np.floating, np.integer)):
                terms.append((idx, "step", float(sp), 0.0, 0.0))
                continue
            kind = sp.get("type", "step")
            amp = float(sp["amplitude"])
            if kind == "step":
                terms.append((idx, "step", amp, 0.0, 0.0))
            elif kind == "harmonic":
                omega = 2 * np.pi * float(sp["frequency"])
                terms.append((idx, "harmonic", amp, omega, float(sp.get("phase", 0.0))))
            else:
                raise ValueError(f"unknown forcing type {kind!r}")
    return terms


def model_b_response(
    t: Any,
    layout: str,
    forcing: Mapping[str, Any],
    location: Any = None,
    network_params: Mapping[str, float] | None = None,
    **overrides: float,
) -> dict[str, np.ndarray]:
    """Exact response of model B from rest.

    Parameters
    ----------
    t : array_like
        Times >= 0, s.
    layout : str
        Network layout, e.g. ``"L1"`` .. ``"L6"``.
    forcing : dict
        ``{"Fs1": spec, "Fs2": spec}`` (a missing key means no force).  ``spec`` is

        * a number ``A``: a step ``F(t) = A`` for ``t >= 0``;
        * ``{"type": "step", "amplitude": A}``: the same;
        * ``{"type": "harmonic", "amplitude": A, "frequency": f_hz, "phase": phi}``:
          ``F(t) = A sin(2 pi f_hz t + phi)`` for ``t >= 0`` (``phase`` defaults to 0,
          radians);
        * a list of the above, which are summed.

        Forces act on the masses in the +x direction (N).
    location : array_like, shape (2, r), optional
        Location matrix ``V``; None means ``[[1], [-1]]``.
    network_params : mapping, optional
        Extra element values (for layouts other than L1..L6).
    **overrides
        Keys of :data:`MODEL_B`.

    Returns
    -------
    dict
        ``x1, v1, a1, x2, v2, a2`` at ``t`` (m, m/s, m/s^2).
    """
    sysm = model_b_matrices(layout, location, network_params, **overrides)
    A, Bf = sysm["A"], sysm["Bf"]
    terms = _forcing_terms(forcing)
    blocks: list[np.ndarray] = []
    w0: list[float] = []
    cols: list[np.ndarray] = []
    for idx, kind, amp, omega, phase in terms:
        if kind == "step":
            blocks.append(np.zeros((1, 1)))
            w0.append(1.0)
            cols.append(Bf[:, idx] * amp)
        else:
            # w = [cos wt, sin wt];  A sin(wt + phi) = A sin(phi) cos + A cos(phi) sin
            blocks.append(np.array([[0.0, -omega], [omega, 0.0]]))
            w0.extend([1.0, 0.0])
            cols.append(Bf[:, idx] * amp * np.sin(phase))
            cols.append(Bf[:, idx] * amp * np.cos(phase))
    if not blocks:
        blocks, w0, cols = [np.zeros((1, 1))], [0.0], [np.zeros(A.shape[0])]
    W = scipy.linalg.block_diag(*blocks)
    E = np.column_stack(cols)
    z, zd = lti_exo_response(A, E, W, np.array(w0), t)
    return {
        "x1": z[:, 0],
        "x2": z[:, 1],
        "v1": z[:, 2],
        "v2": z[:, 3],
        "a1": zd[:, 2],
        "a2": zd[:, 3],
    }


def model_b_static(
    layout: str,
    forces: Sequence[float],
    location: Any = None,
    network_params: Mapping[str, float] | None = None,
    **overrides: float,
) -> np.ndarray:
    """Static displacements ``[x1, x2]`` under constant forces ``[Fs1, Fs2]``.

    Uses the network's static stiffness (``ky`` for L1..L6) through ``Lm = V V^T``.
    """
    p = _merge(MODEL_B, overrides)
    params = _network_params(p)
    if network_params:
        params.update(network_params)
    V = _location(location)
    K = np.array([[p["k1"] + p["k3"], -p["k3"]], [-p["k3"], p["k2"] + p["k3"]]])
    K = K + nr.static_stiffness(layout, params) * (V @ V.T)
    return np.linalg.solve(K, np.asarray(forces, dtype=float))


def model_b_frequency_response(
    freq_hz: Any,
    layout: str,
    input: str = "Fs1",
    output: str = "x1",
    location: Any = None,
    network_params: Mapping[str, float] | None = None,
    **overrides: float,
) -> np.ndarray:
    """Complex frequency response of model B, from the network admittance.

    Computed from the dynamic stiffness ``-w^2 M + i w C + K + Lm s Y(s)`` with
    ``Y`` from :func:`networks_ref.admittance` (independent of the state-space path
    used by :func:`model_b_response`).  For ``F(t) = Re(F^ e^{i w t})`` the steady
    output is ``Re(H F^ e^{i w t})``.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies, Hz (> 0).
    layout : str
    input : {"Fs1", "Fs2"}
    output : {"x1", "x2", "v1", "v2", "a1", "a2"}
    location, network_params, **overrides
        As in :func:`model_b_response`.

    Returns
    -------
    numpy.ndarray
        Complex ``H`` (m/N, m/s/N or m/s^2/N).
    """
    p = _merge(MODEL_B, overrides)
    params = _network_params(p)
    if network_params:
        params.update(network_params)
    V = _location(location)
    Lm = V @ V.T
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    w = 2 * np.pi * f
    s = 1j * w
    Z = nr.impedance(layout, params, s)
    M = np.diag([p["m1"], p["m2"]])
    C = np.array([[p["c1"], 0.0], [0.0, 0.0]])
    K = np.array([[p["k1"] + p["k3"], -p["k3"]], [-p["k3"], p["k2"] + p["k3"]]])
    inp = {"Fs1": 0, "Fs2": 1}[input]
    rhs = np.zeros(2)
    rhs[inp] = 1.0
    which = {"x": 0, "v": 1, "a": 2}[output[0]]
    dof = {"1": 0, "2": 1}[output[1]]
    H = np.empty(f.size, dtype=complex)
    for i in range(f.size):
        Dyn = -(w[i] ** 2) * M + s[i] * C + K + Z[i] * Lm
        X = np.linalg.solve(Dyn, rhs)
        H[i] = X[dof] * s[i] ** which
    return H.reshape(np.shape(freq_hz)) if np.ndim(freq_hz) else H[0]
