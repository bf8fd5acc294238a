"""The linear model of a vehicle and what is read from it: the continuous-time state
space ``x' = A x + B0 u + B1 u'``, ``y = C x + D0 u + D1 u'`` (:class:`VehicleStateSpace`,
built by :func:`railmj.analysis.linearisation.linearise`), its eigenvalues as labelled
:class:`Mode` s, and its frequency responses (the modal sum :func:`_modal_response`, with
the inputs' geometric delays :func:`_delay_phase`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from railmj.core.constants import NEUTRAL_RATE
from railmj.core.errors import ParameterError

__all__ = ["COMPONENTS", "Mode", "VehicleStateSpace"]

#: track components a linear model takes as inputs, per wheelset
COMPONENTS = ("lateral", "vertical", "cross_level")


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
        the same as :func:`railmj.analysis.stability.least_damped` of :meth:`modes`,
        without labelling every mode."""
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
