r"""Linear two-axle vehicle, lateral-yaw plane (``vehicles.md`` section C).

Coordinates and conventions
---------------------------
Generalised coordinates ``q = [y1, psi1, y2, psi2, yc, psic]``: lateral displacement
(positive to the left) and yaw (positive nose-left) of the front wheelset 1 (at
``+lwx`` ahead of the carbody centre), the rear wheelset 2 (at ``-lwx``) and the
carbody, all relative to the design track centre line.  ``sigma_1 = +1`` (front),
``sigma_2 = -1`` (rear).

Equations of motion (linear full creep; ``eps = ac (lam - lam0)``,
``Kg = (2 eps / lwy)(N - f23 / r0)``; ``yti`` the lateral alignment under wheelset i)::

    mw yi''   = -(2 f22/V) yi' + 2 f22 psi_i - Kg (yi - yti) + 2 F_y,i
    Iw psi_i''= -(2 f11 lwy^2/V) psi_i' - (2 f11 lam lwy / r0)(yi - yti) + 2 lx^2 F_x,i
    mv yc''   = -2 (F_y,1 + F_y,2)
    Iv psic'' = -2 lwx (F_y,1 - F_y,2) - 2 lx^2 (F_x,1 + F_x,2)

where ``F_y,i = Zy(s) u_i`` is the force of one axle-box lateral network (layout ``Ly*``,
acting on ``u_i = yc + sigma_i lwx psic - yi``) and ``F_x,i = Zx(s) dpsi_i`` the
longitudinal network (layout ``Lx*``) written per unit relative yaw
``dpsi_i = psic - psi_i``: the two boxes at ``+-lx`` see ``-+lx dpsi_i`` and together
apply the moment ``2 lx^2 Zx dpsi_i`` to the wheelset.  ``Z = s Y`` with ``Y`` from
:func:`networks_ref.admittance`.  Creep coefficients ``ab = (1.5 (1 - nu^2) N r0 /
E)^(2/3)``, ``f11 = E C11 ab``, ``f22 = E C22 ab``, ``f23 = E C23 ab^1.5``; with
``half_creep`` all three are halved (also inside ``Kg``).

Only the displacement of the alignment enters the forces: the lateral creepage
``y'/V - psi`` is a slip velocity relative to the stationary rail, so no derivative of
``yt`` appears and ``B_track`` of :func:`mck_matrices` multiplies ``[yt1, yt2]``
directly.

The first-order state is ``[q, q', z_y1, z_y2, z_x1, z_x2]`` where ``z_yi`` are the
internal states of the lateral network of wheelset i (one box; both boxes have the
same states) driven by ``u_i``, and ``z_xi`` those of the longitudinal network driven
by ``dpsi_i`` (in rad; the physical left-box states are ``-lx`` times these).  Network
inerters acting directly across the terminals are included in the mass matrix.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import scipy.integrate

from . import networks_ref as nr

__all__ = [
    "DEFAULT_LATERAL",
    "DEFAULT_LONGITUDINAL",
    "STATE_NAMES",
    "TWO_AXLE",
    "carbody_accel_frf",
    "eigenvalues",
    "erri_alignment_psd",
    "frf",
    "kinematic_frequency",
    "mck_matrices",
    "random_track_psd",
    "rms_from_psd",
    "steady_curving",
    "steady_state_accel",
    "steady_state_response",
    "vehicle_parameters",
]

#: Two-axle vehicle data (``vehicles.md`` table C), SI.  ``lam`` is the conicity.
TWO_AXLE: dict[str, float] = {
    "mw": 1250.0,
    "Iw": 700.0,
    "mv": 3.0e4,
    "Iv": 5.58e5,
    "lx": 1.0,
    "lwx": 4.5,
    "lwy": 0.7,
    "lam": 0.2,
    "lam0": 0.05,
    "r0": 0.45,
    "g": 9.81,
    "nu": 0.3,
    "E": 2e11,
    "N": 7.971e4,
    "ac": 50.7,
    "C11": 1.65,
    "C22": 1.43,
    "C23": 0.579,
}

#: Default lateral network (Ly1) per axle box.
DEFAULT_LATERAL: dict[str, float] = {"Ky": 2.555e5, "c": 1.51e4}
#: Default longitudinal network (Lx1) per axle box.
DEFAULT_LONGITUDINAL: dict[str, float] = {"Kx": 1.0e6, "csx": 4.0e3}

#: Names of the generalised coordinates, in order.
STATE_NAMES: tuple[str, ...] = ("y1", "psi1", "y2", "psi2", "yc", "psic")
_IDX = {name: i for i, name in enumerate(STATE_NAMES)}
_SIGMA = (1.0, -1.0)


def vehicle_parameters(
    half_creep: bool = False, creep_scale: float = 1.0, **overrides: float
) -> dict[str, float]:
    """Vehicle parameters with the derived contact quantities.

    Parameters
    ----------
    half_creep : bool
        Halve ``f11, f22, f23`` (linear half creep).
    creep_scale : float
        Further factor on all creep coefficients (e.g. a large value for the
        kinematic limit).
    **overrides
        Any key of :data:`TWO_AXLE`, or ``f11``, ``f22``, ``f23`` to set a creep
        coefficient directly (before ``half_creep``/``creep_scale``).

    Returns
    -------
    dict
        :data:`TWO_AXLE` updated, plus ``ab`` (m^2), ``f11``, ``f22`` (N), ``f23``
        (N m), ``eps`` and ``Kg`` (N/m, gravitational stiffness with spin, per
        wheelset).
    """
    allowed = set(TWO_AXLE) | {"f11", "f22", "f23"}
    unknown = set(overrides) - allowed
    if unknown:
        raise TypeError(f"unknown parameter(s): {sorted(unknown)}")
    p = dict(TWO_AXLE)
    p.update({k: float(v) for k, v in overrides.items() if k in TWO_AXLE})
    ab = (1.5 * (1 - p["nu"] ** 2) * p["N"] * p["r0"] / p["E"]) ** (2.0 / 3.0)
    p["ab"] = ab
    f = {
        "f11": p["E"] * p["C11"] * ab,
        "f22": p["E"] * p["C22"] * ab,
        "f23": p["E"] * p["C23"] * ab**1.5,
    }
    scale = creep_scale * (0.5 if half_creep else 1.0)
    for key in f:
        p[key] = float(overrides.get(key, f[key])) * scale
    p["eps"] = p["ac"] * (p["lam"] - p["lam0"])
    p["Kg"] = 2 * p["eps"] / p["lwy"] * (p["N"] - p["f23"] / p["r0"])
    return p


def kinematic_frequency(V: float, **overrides: float) -> float:
    """Klingel frequency ``V / Lambda``, ``Lambda = 2 pi sqrt(r0 lwy / lam)``, Hz."""
    p = vehicle_parameters(**overrides)
    return V / (2 * np.pi * np.sqrt(p["r0"] * p["lwy"] / p["lam"]))


def _net_params(defaults: Mapping[str, float], given: Mapping[str, float] | None) -> dict:
    out = dict(defaults)
    if given:
        out.update(given)
    return out


def _assemble(
    V: float,
    lateral_layout: str,
    lateral_params: Mapping[str, float] | None,
    long_layout: str,
    long_params: Mapping[str, float] | None,
    half_creep: bool,
    creep_scale: float,
    overrides: Mapping[str, float],
) -> dict[str, Any]:
    p = vehicle_parameters(half_creep=half_creep, creep_scale=creep_scale, **overrides)
    if not V > 0:
        raise ValueError("speed V must be > 0")
    lat = _net_params(DEFAULT_LATERAL, lateral_params)
    lon = _net_params(DEFAULT_LONGITUDINAL, long_params)
    mw, Iw, mv, Iv = p["mw"], p["Iw"], p["mv"], p["Iv"]
    f11, f22, lwy, lam, r0 = p["f11"], p["f22"], p["lwy"], p["lam"], p["r0"]
    M0 = np.diag([mw, Iw, mw, Iw, mv, Iv])
    C0 = np.zeros((6, 6))
    K0 = np.zeros((6, 6))
    Bt = np.zeros((6, 2))
    kyaw = 2 * f11 * lam * lwy / r0
    for i, (iy, ip) in enumerate(((0, 1), (2, 3))):
        C0[iy, iy] = 2 * f22 / V
        C0[ip, ip] = 2 * f11 * lwy**2 / V
        K0[iy, iy] = p["Kg"]
        K0[iy, ip] = -2 * f22
        K0[ip, iy] = kyaw
        Bt[iy, i] = p["Kg"]
        Bt[ip, i] = kyaw
    e_vecs, d_vecs = [], []
    for i, (iy, ip) in enumerate(((0, 1), (2, 3))):
        e = np.zeros(6)
        e[iy], e[4], e[5] = -1.0, 1.0, _SIGMA[i] * p["lwx"]
        d = np.zeros(6)
        d[ip], d[5] = -1.0, 1.0
        e_vecs.append(e)
        d_vecs.append(d)
    return {
        "p": p,
        "M0": M0,
        "C0": C0,
        "K0": K0,
        "Bt": Bt,
        "e": e_vecs,
        "d": d_vecs,
        "lat": (lateral_layout, lat),
        "lon": (long_layout, lon),
        "gy": 2.0,
        "gx": 2.0 * p["lx"] ** 2,
    }


def _first_order(asm: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, list[str]]:
    ssy = nr.state_space(*asm["lat"])
    ssx = nr.state_space(*asm["lon"])
    copies = [
        ("zy1", asm["e"][0], asm["gy"], ssy),
        ("zy2", asm["e"][1], asm["gy"], ssy),
        ("zx1", asm["d"][0], asm["gx"], ssx),
        ("zx2", asm["d"][1], asm["gx"], ssx),
    ]
    M, C, K = asm["M0"].copy(), asm["C0"].copy(), asm["K0"].copy()
    for _, v, g, ss in copies:
        vv = g * np.outer(v, v)
        M += ss.D[2] * vv
        C += ss.D[1] * vv
        K += ss.D[0] * vv
    Minv = np.linalg.inv(M)
    nz = sum(ss.A.shape[0] for *_, ss in copies)
    n = 12 + nz
    A = np.zeros((n, n))
    A[:6, 6:12] = np.eye(6)
    A[6:12, :6] = -Minv @ K
    A[6:12, 6:12] = -Minv @ C
    names = list(STATE_NAMES) + ["d" + nm for nm in STATE_NAMES]
    start = 12
    for label, v, g, ss in copies:
        m = ss.A.shape[0]
        sl = slice(start, start + m)
        A[6:12, sl] = -Minv @ (g * np.outer(v, ss.C))
        A[sl, sl] = ss.A
        A[sl, :6] = np.outer(ss.B, v)
        names += [f"{label}_{j}" for j in range(m)]
        start += m
    B = np.zeros((n, 2))
    B[6:12] = Minv @ asm["Bt"]
    return A, B, names


def mck_matrices(
    V: float,
    lateral_layout: str = "Ly1",
    lateral_params: Mapping[str, float] | None = None,
    long_layout: str = "Lx1",
    long_params: Mapping[str, float] | None = None,
    half_creep: bool = False,
    creep_scale: float = 1.0,
    **overrides: float,
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """First-order linear system of the two-axle vehicle on straight track.

    Parameters
    ----------
    V : float
        Speed, m/s.
    lateral_layout : str
        Lateral network per axle box (``Ly1``..``Ly6`` or any layout of
        :mod:`networks_ref`).
    lateral_params : mapping, optional
        Its element values (keys ``Ky, c, k, b, bp``); updates
        :data:`DEFAULT_LATERAL`.
    long_layout : str
        Longitudinal network per axle box (``Lx1``, ``Lx2``, ...).
    long_params : mapping, optional
        Keys ``Kx, csx, ksx``; updates :data:`DEFAULT_LONGITUDINAL`.
    half_creep : bool
        Halve all creep coefficients.
    creep_scale : float
        Extra factor on the creep coefficients.
    **overrides
        Vehicle parameters (:func:`vehicle_parameters`), e.g. ``lam=0.3``.

    Returns
    -------
    A : ndarray, shape (n, n)
        ``X' = A X + B_track [yt1, yt2]``.
    B_track : ndarray, shape (n, 2)
        Input matrix of the lateral alignment under the front and rear wheelsets
        (displacements only; no derivative of the alignment enters).
    names : list of str
        State names: ``y1, psi1, y2, psi2, yc, psic``, their rates ``dy1 .. dpsic``,
        then network states ``zy1_j, zy2_j, zx1_j, zx2_j``.
    """
    asm = _assemble(
        V,
        lateral_layout,
        lateral_params,
        long_layout,
        long_params,
        half_creep,
        creep_scale,
        overrides,
    )
    return _first_order(asm)


def eigenvalues(V: float, **kwargs: Any) -> np.ndarray:
    """Eigenvalues (1/s) of :func:`mck_matrices` ``A``; same keyword arguments."""
    A, _, _ = mck_matrices(V, **kwargs)
    return np.linalg.eigvals(A)


def _input_vector(omega: np.ndarray, Td: float, inputs: str) -> np.ndarray:
    one = np.ones_like(omega, dtype=complex)
    if inputs == "delayed":
        return np.stack([one, np.exp(-1j * omega * Td)], axis=-1)
    if inputs == "front":
        return np.stack([one, 0 * one], axis=-1)
    if inputs == "rear":
        return np.stack([0 * one, one], axis=-1)
    if inputs == "same":
        return np.stack([one, one], axis=-1)
    raise ValueError("inputs must be 'delayed', 'front', 'rear' or 'same'")


def _output_weights(output: str, order: int, x_point: float) -> tuple[np.ndarray, int]:
    w = np.zeros(6)
    if output == "accel":
        w[4], w[5] = 1.0, x_point
        return w, 2
    if output not in _IDX:
        raise ValueError(f"output must be 'accel' or one of {STATE_NAMES}")
    w[_IDX[output]] = 1.0
    return w, order


def frf(
    freq_hz: Any,
    V: float,
    output: str = "accel",
    order: int = 0,
    x_point: float = 0.0,
    inputs: str = "delayed",
    method: str = "direct",
    lateral_layout: str = "Ly1",
    lateral_params: Mapping[str, float] | None = None,
    long_layout: str = "Lx1",
    long_params: Mapping[str, float] | None = None,
    half_creep: bool = False,
    creep_scale: float = 1.0,
    **overrides: float,
) -> np.ndarray:
    """Complex frequency response from the front wheelset's alignment to an output.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies, Hz (> 0).
    V : float
        Speed, m/s.
    output : str
        ``"accel"``: carbody lateral acceleration ``yc'' + x_point psic''`` at
        ``x_point`` metres ahead of the centre of mass; or a coordinate name from
        :data:`STATE_NAMES`, differentiated ``order`` times (0, 1, 2).
    order : int
        Time-derivative order for coordinate outputs.
    x_point : float
        Longitudinal position of the acceleration point, m (forward positive).
    inputs : {"delayed", "front", "rear", "same"}
        ``"delayed"``: ``yt2(t) = yt1(t - 2 lwx / V)`` (straight-track geometry);
        ``"front"``/``"rear"``: only that wheelset is excited (per unit of its own
        input); ``"same"``: both in phase.
    method : {"direct", "state_space"}
        ``"direct"`` solves the 6-DOF dynamic stiffness with the network impedances
        ``s Y(s)`` from :func:`networks_ref.admittance`; ``"state_space"`` uses the
        resolvent of :func:`mck_matrices`.  They agree to round-off.
    lateral_layout, lateral_params, long_layout, long_params, half_creep, creep_scale
        See :func:`mck_matrices`.
    **overrides
        Vehicle parameters.

    Returns
    -------
    numpy.ndarray
        Complex response per metre of front alignment (units of the output per m).
    """
    asm = _assemble(
        V,
        lateral_layout,
        lateral_params,
        long_layout,
        long_params,
        half_creep,
        creep_scale,
        overrides,
    )
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    omega = 2 * np.pi * f
    s = 1j * omega
    Td = 2 * asm["p"]["lwx"] / V
    u = _input_vector(omega, Td, inputs)
    w, ordr = _output_weights(output, order, x_point)
    H = np.empty(f.size, dtype=complex)
    if method == "direct":
        Zy = nr.impedance(*asm["lat"], s)
        Zx = nr.impedance(*asm["lon"], s)
        ee = sum(np.outer(e, e) for e in asm["e"]) * asm["gy"]
        dd = sum(np.outer(d, d) for d in asm["d"]) * asm["gx"]
        for i in range(f.size):
            Dyn = s[i] ** 2 * asm["M0"] + s[i] * asm["C0"] + asm["K0"] + Zy[i] * ee + Zx[i] * dd
            Q = np.linalg.solve(Dyn, asm["Bt"] @ u[i])
            H[i] = (w @ Q) * s[i] ** ordr
    elif method == "state_space":
        A, B, _ = _first_order(asm)
        n = A.shape[0]
        for i in range(f.size):
            X = np.linalg.solve(s[i] * np.eye(n) - A, B @ u[i])
            if ordr == 0:
                H[i] = w @ X[:6]
            elif ordr == 1:
                H[i] = w @ X[6:12]
            else:
                H[i] = w @ (A[6:12] @ X + B[6:12] @ u[i])
    else:
        raise ValueError("method must be 'direct' or 'state_space'")
    return H.reshape(np.shape(freq_hz)) if np.ndim(freq_hz) else H[0]


def carbody_accel_frf(freq_hz: Any, V: float, **kwargs: Any) -> np.ndarray:
    """Front-alignment to carbody lateral acceleration at the CoG (rear delayed).

    Shorthand for :func:`frf` with ``output="accel"``; all keywords of :func:`frf`
    (``x_point``, ``inputs``, layouts, overrides, ...) are accepted, including other
    outputs.  Units (m/s^2)/m.
    """
    kwargs.setdefault("output", "accel")
    return frf(freq_hz, V, **kwargs)


def steady_state_response(
    t: Any,
    V: float,
    amplitudes: Sequence[float],
    wavenumbers: Sequence[float],
    phases: Sequence[float],
    **kwargs: Any,
) -> np.ndarray:
    """Exact steady-state output for a sum-of-cosines lateral alignment.

    The alignment is ``yt(x) = sum_k a_k cos(Omega_k x + phi_k)`` (``x`` distance
    along the track, m; ``Omega`` in rad/m); the front wheelset is at
    ``x1(t) = V t + lwx`` and the rear at ``x2(t) = V t - lwx``.  Hence
    ``yt1(t) = sum a_k cos(Omega_k V t + Omega_k lwx + phi_k)`` and ``yt2(t) =
    yt1(t - 2 lwx / V)``, and the output is
    ``sum_k a_k Re[H(Omega_k V) exp(i (Omega_k V t + Omega_k lwx + phi_k))]`` with ``H``
    from :func:`frf` (``inputs="delayed"``).

    Parameters
    ----------
    t : array_like
        Times, s.
    V : float
        Speed, m/s.
    amplitudes, wavenumbers, phases : sequence of float
        ``a_k`` (m), ``Omega_k`` (rad/m, > 0), ``phi_k`` (rad).
    **kwargs
        Keywords of :func:`frf` (``output``, ``order``, ``x_point``, layouts, ...).

    Returns
    -------
    numpy.ndarray
        Output time series at ``t``.
    """
    a = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    Om = np.atleast_1d(np.asarray(wavenumbers, dtype=float))
    ph = np.atleast_1d(np.asarray(phases, dtype=float))
    if np.any(Om <= 0):
        raise ValueError("wavenumbers must be > 0")
    kwargs = dict(kwargs)
    if kwargs.get("inputs", "delayed") != "delayed":
        raise ValueError("steady_state_response uses the delayed (track) inputs")
    lwx = vehicle_parameters(**{k: v for k, v in kwargs.items() if k in TWO_AXLE})["lwx"]
    H = np.atleast_1d(frf(Om * V / (2 * np.pi), V, **kwargs))
    t = np.asarray(t, dtype=float)
    omega = Om * V
    arg = np.multiply.outer(t, omega) + Om * lwx + ph
    return np.real(np.exp(1j * arg) @ (a * H))


def steady_state_accel(
    t: Any,
    V: float,
    amplitudes: Sequence[float],
    wavenumbers: Sequence[float],
    phases: Sequence[float],
    x_point: float = 0.0,
    **kwargs: Any,
) -> np.ndarray:
    """Steady-state carbody lateral acceleration (m/s^2) for a sum-of-cosines alignment.

    See :func:`steady_state_response`; the output is ``yc'' + x_point psic''``.
    """
    kwargs["output"] = "accel"
    return steady_state_response(t, V, amplitudes, wavenumbers, phases, x_point=x_point, **kwargs)


def random_track_psd(Al: float = 1.886e-9) -> Callable[[Any], np.ndarray]:
    """The seed's random track ``S(fs) = Al / fs^2`` as a function of Omega.

    Returns
    -------
    callable
        ``S_Omega(Omega) = 2 pi Al / Omega^2`` in m^2/(rad/m), one-sided (the
        conversion ``S_Omega(Omega) = S_f(Omega / 2 pi) / (2 pi)``).  In time at speed
        V this is a white lateral velocity PSD ``4 pi^2 Al V`` (m^2/s^2 per Hz).
    """
    return lambda Om: 2 * np.pi * Al / np.asarray(Om, dtype=float) ** 2


def erri_alignment_psd(level: str = "low") -> Callable[[Any], np.ndarray]:
    """ERRI B176 alignment PSD ``A_a Oc^2 / ((O^2 + Or^2)(O^2 + Oc^2))``, m^2/(rad/m).

    Parameters
    ----------
    level : {"low", "high"}
        ``A_a = 2.119e-7`` (low) or ``6.125e-7`` (high) m rad.
    """
    A_a = {"low": 2.119e-7, "high": 6.125e-7}[level]
    oc, orr = 0.8246, 0.0206

    def psd(Om: Any) -> np.ndarray:
        o2 = np.asarray(Om, dtype=float) ** 2
        return A_a * oc**2 / ((o2 + orr**2) * (o2 + oc**2))

    return psd


def rms_from_psd(
    V: float,
    psd_fn: Callable[[Any], Any],
    f_band_hz: tuple[float, float],
    epsrel: float = 1e-8,
    **kwargs: Any,
) -> float:
    """RMS of an output for a one-sided spatial alignment PSD, with the axle delay.

    ``rms^2 = int_{f1}^{f2} |H(f)|^2 S_t(f) df`` with the temporal PSD of the front
    input ``S_t(f) = psd_fn(2 pi f / V) * 2 pi / V`` (m^2/Hz) and ``H`` the delayed-input
    response of :func:`frf`; the rear wheelset sees the same realisation delayed by
    ``2 lwx / V`` (fully coherent), which is what the delayed ``H`` accounts for.

    Parameters
    ----------
    V : float
        Speed, m/s.
    psd_fn : callable
        ``S(Omega)`` in m^2/(rad/m), one-sided, Omega in rad/m.
    f_band_hz : (float, float)
        Temporal frequency band, Hz.
    epsrel : float
        Relative tolerance of the adaptive quadrature.
    **kwargs
        Keywords of :func:`frf` (default output: carbody CoG acceleration).

    Returns
    -------
    float
        RMS of the output (m/s^2 for the acceleration).
    """
    kwargs = dict(kwargs)
    kwargs.setdefault("output", "accel")
    f1, f2 = (float(x) for x in f_band_hz)
    fw_keys = (
        "lateral_layout",
        "lateral_params",
        "long_layout",
        "long_params",
        "half_creep",
        "creep_scale",
    )
    ev_kwargs = {
        k: v
        for k, v in kwargs.items()
        if k in fw_keys or k in TWO_AXLE or k in ("f11", "f22", "f23")
    }
    ev = eigenvalues(V, **ev_kwargs)
    pts = np.unique(np.abs(ev.imag) / (2 * np.pi))
    pts = [float(x) for x in pts if f1 < x < f2]

    def integrand(f: float) -> float:
        if f <= 0.0:
            return 0.0
        H = frf(f, V, **kwargs)
        return float(abs(H) ** 2 * psd_fn(2 * np.pi * f / V) * 2 * np.pi / V)

    val, _ = scipy.integrate.quad(
        integrand, f1, f2, points=pts or None, limit=2000, epsabs=0.0, epsrel=epsrel
    )
    return float(np.sqrt(val))


def steady_curving(
    V: float,
    R: float,
    cant: float,
    lateral_layout: str = "Ly1",
    lateral_params: Mapping[str, float] | None = None,
    long_layout: str = "Lx1",
    long_params: Mapping[str, float] | None = None,
    versine: bool = True,
    convention: str = "physical",
    half_creep: bool = False,
    creep_scale: float = 1.0,
    **overrides: float,
) -> dict[str, Any]:
    r"""Static solution of the two-axle vehicle in a steady curve.

    Parameters
    ----------
    V : float
        Speed, m/s.
    R : float
        Signed curve radius, m; ``R > 0`` is a left curve, ``numpy.inf`` straight.
        Curvature ``rho = 1/R``.
    cant : float
        Cant angle, rad, with the sign of the curvature it balances (outer rail up).
    lateral_layout, lateral_params, long_layout, long_params, half_creep, creep_scale
        As in :func:`mck_matrices`; only the static stiffness of each network (``Ky``
        for Ly*, ``Kx`` for Lx*) matters.
    versine : bool
        If True the lateral networks act on ``yc + sigma_i lwx psic - lwx^2 rho / 2 -
        yi`` (the carbody is straight: above each wheelset it lies ``lwx^2 / (2 R)``
        to the outside of the track); if False on ``yc + sigma_i lwx psic - yi``.
        The relative yaw is always ``dpsi_i = psic - psi_i - sigma_i lwx rho`` (track
        tangent at the front wheelset turned by ``+lwx rho`` from the tangent at the
        carbody centre).
    convention : {"physical", "as_written"}
        ``"physical"`` (default): consistent with ``y`` left, ``R > 0`` left and the
        geometry above: loads ``-mw (V^2 rho - g cant)`` on each wheelset,
        ``-mv (V^2 rho - g cant)`` on the carbody and creep yaw moment
        ``-2 f11 lwy^2 rho`` on each wheelset (centrifugal force and the outer wheel's
        longer path both act outwards, to the right in a left curve); left-wheel
        longitudinal creepage ``xi_x = -(lwy psi'/V + lam y / r0 + lwy rho)``
        (right: opposite), wheel forces ``Fx = -f11 xi_x`` and ``Fy = -f22 xi_y +
        f23 phi`` (the forces that appear in the equations of motion).  Pure rolling is
        then at ``y = -r0 lwy rho / lam`` (outwards).
        ``"as_written"``: the signs literally as in ``vehicles.md`` C and the brief:
        loads ``+mw (V^2 rho - g cant)``, ``+mv (...)``, moment ``+2 f11 lwy^2 rho``,
        ``xi_x = +-(lwy psi'/V - lam y / r0 + lwy rho)``, ``Fx = f11 xi_x``,
        ``Fy = f22 xi_y + f23 phi``, with the same geometry (versine and tangent
        rotation) as above.  These load signs correspond to ``R > 0`` being a *right*
        curve, so combined with the left-curve geometry they are not a consistent
        model; provided for comparison only.
    **overrides
        Vehicle parameters.

    Returns
    -------
    dict
        ``y1, psi1, y2, psi2, yc, psic`` (m, rad); per wheel (order front-left,
        front-right, rear-left, rear-right) arrays ``xi_x, xi_y, phi`` (spin
        ``eps y / (r0 lwy)``, 1/m), ``Fx, Fy`` (N) and ``Tgamma`` (N); their means
        ``xi_x_mean, ..., Tgamma_mean``; ``u`` (lateral network deflections, m),
        ``dpsi`` (relative yaws, rad), ``Ky_static``, ``Kx_static``, ``wheels``.
        Both ``psi'`` and ``y'`` vanish in the steady state, so ``xi_y = -psi``.
    """
    if convention not in ("physical", "as_written"):
        raise ValueError("convention must be 'physical' or 'as_written'")
    asm = _assemble(
        V,
        lateral_layout,
        lateral_params,
        long_layout,
        long_params,
        half_creep,
        creep_scale,
        overrides,
    )
    p = asm["p"]
    rho = 0.0 if np.isinf(R) else 1.0 / float(R)
    kys = nr.static_stiffness(*asm["lat"])
    kxs = nr.static_stiffness(*asm["lon"])
    Ks = asm["K0"].copy()
    rhs = np.zeros(6)
    vers = p["lwx"] ** 2 * rho / 2 if versine else 0.0
    for i in range(2):
        e, d = asm["e"][i], asm["d"][i]
        Ks += asm["gy"] * kys * np.outer(e, e) + asm["gx"] * kxs * np.outer(d, d)
        rhs += asm["gy"] * kys * vers * e
        rhs += asm["gx"] * kxs * _SIGMA[i] * p["lwx"] * rho * d
    sgn = -1.0 if convention == "physical" else 1.0
    a_ld = V**2 * rho - p["g"] * cant
    f11, f22, f23 = p["f11"], p["f22"], p["f23"]
    for iy, ip in ((0, 1), (2, 3)):
        rhs[iy] += sgn * p["mw"] * a_ld
        rhs[ip] += sgn * 2 * f11 * p["lwy"] ** 2 * rho
    rhs[4] += sgn * p["mv"] * a_ld
    q = np.linalg.solve(Ks, rhs)
    lam, r0, lwy = p["lam"], p["r0"], p["lwy"]
    xi_x, xi_y, phi, Fx, Fy = (np.zeros(4) for _ in range(5))
    for i, (iy, ip) in enumerate(((0, 1), (2, 3))):
        y, psi = q[iy], q[ip]
        for j, side in enumerate((1.0, -1.0)):  # left, right
            w = 2 * i + j
            if convention == "physical":
                xi_x[w] = -side * (lam * y / r0 + lwy * rho)
                Fx[w] = -f11 * xi_x[w]
            else:
                xi_x[w] = side * (-lam * y / r0 + lwy * rho)
                Fx[w] = f11 * xi_x[w]
            xi_y[w] = -psi
            phi[w] = p["eps"] * y / (r0 * lwy)
            if convention == "physical":
                Fy[w] = -f22 * xi_y[w] + f23 * phi[w]
            else:
                Fy[w] = f22 * xi_y[w] + f23 * phi[w]
    tg = np.abs(Fx * xi_x) + np.abs(Fy * xi_y)
    out: dict[str, Any] = {name: float(q[k]) for k, name in enumerate(STATE_NAMES)}
    per_wheel = {"xi_x": xi_x, "xi_y": xi_y, "phi": phi, "Fx": Fx, "Fy": Fy, "Tgamma": tg}
    out.update(per_wheel)
    out.update({k + "_mean": float(np.mean(v)) for k, v in per_wheel.items()})
    out["u"] = np.array([asm["e"][i] @ q - vers for i in range(2)])
    out["dpsi"] = np.array([asm["d"][i] @ q - _SIGMA[i] * p["lwx"] * rho for i in range(2)])
    out["Ky_static"] = kys
    out["Kx_static"] = kxs
    out["wheels"] = ("front-left", "front-right", "rear-left", "rear-right")
    return out
