"""railmj against what a competent NumPy user would write for the same linear model.

Both peers start from railmj's own linear state space of the vehicle
(``railmj.analysis.linear.linearise(vehicle_at(...))``: ``x' = A x + B0 u + B1 u'``,
``y = C x + D0 u + D1 u'``, inputs per wheelset with their delays), so each pair
computes the same numbers by different code; the RMS must agree.

(a) **Time domain.** railmj's run of ``examples/ride.toml`` (two-axle Ly1, 60 s at
31 m/s, random track seed 1; ``run_prepared`` of a ``prepare_run``: native force path,
every signal post-processed) against a fixed-step RK4 in NumPy of the same state space
at the same time step, driven by the same track-table inputs (the alignment under each
wheelset at the half steps, so the delays are those of the run), inputs precomputed
and multiplied by ``B`` in one matrix product, and ``a_y@cog = C x + D0 u + D1 u'`` in
one product at the end. Timed: railmj's ``run_prepared`` + RMS; the peer's ``B u``
product + RK4 loop + outputs + RMS (building the model, the track table and the state
space is common set-up, not timed). Also printed, for information: the same RK4 with
its one-step map precomputed (``x+ = Phi x + h/6 (P0 b0 + P1 b1/2 + b1)``, one
matrix-vector product per step; algebraically the same RK4, only rounding differs).
Targets: RMS equal to <= 1e-6 relative; railmj >= 1.5x faster than the stage-by-stage
NumPy RK4. Also printed, for information: "MuJoCo floor", ``mujoco.rollout`` of a
model with the vehicle's joints and nothing else (no suspension, geometry, sensors or
callback; same dt and integrator): what MuJoCo's RK4 step costs before any physics, so
NumPy RK4 / floor bounds the speed-up any run stepped by MuJoCo could show.

(b) **Frequency domain.** ``railmj.analysis.frequency.ride_evaluation(config)`` of one two-axle
candidate, configs differing per call only in element values (as the optimiser calls
it: config -> linearisation -> eigendecomposition -> FRF -> RMS), against a "modal
script" that is *given* the candidate's state-space matrices (not timed: it skips the
linearisation) and does one eigendecomposition, the FRF as a sum over modes with the
input delays, the inverse FFT over the same realisation (the track's harmonics
arrays, on the same output grid of 8 points per shortest wavelength) and the RMS over
the same window. Targets: ride_evaluation <= 2 ms per candidate and <= 2x the modal
script; RMS equal to <= 1e-9 relative. Layouts Ly1, Ly4, Ly6.

Run: ``.venv/bin/python benchmarks/peers.py`` (about 30 s; ``--check`` exits 1 if a
target is missed).
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import _bench  # first: one BLAS thread, before NumPy
import mujoco
import numpy as np
import scipy.fft

from railmj.analysis.frequency import ride_evaluation
from railmj.analysis.linear import linearise, vehicle_at
from railmj.core.tables import load_toml
from railmj.run.simulate import prepare_run, run_prepared
from railmj.sim.runconfig import resolve_config
from railmj.track import make_track

ROOT = Path(__file__).resolve().parents[1]
TARGET_SPEEDUP = 1.5  # railmj run vs NumPy RK4
TARGET_AGREE_TIME = 1e-6
TARGET_EVAL = 2e-3  # s per candidate
TARGET_VS_MODAL = 2.0
TARGET_AGREE_FREQ = 1e-9
# tuned values of study 1 (README); candidates scatter +-25 % around them
CANDIDATES = {
    "Ly1": {"c": 1.15e4},
    "Ly4": {"k": 3.14e5, "c": 2.88e4, "bp": 930.0},
    "Ly6": {"k": 2.04e5, "c": 3.84e4, "b": 4331.0, "bp": 835.0},
}
OUTPUT = "a_y@cog"


# ----------------------------------------------------------------- (a) time domain


def table_inputs(tab, nws: int) -> tuple[np.ndarray, np.ndarray]:
    """``(U, Ud)`` (nhalf, 3 nws): the state space's inputs ``ya_i, zv_i, cl_i`` and their
    rates at the half steps, straight from the run's track table."""
    U = np.zeros((tab.nhalf, 3 * nws))
    Ud = np.zeros_like(U)
    for i in range(nws):
        U[:, 3 * i], U[:, 3 * i + 1], U[:, 3 * i + 2] = tab.ya[:, i], tab.zv[:, i], tab.cl[:, i]
        Ud[:, 3 * i + 1], Ud[:, 3 * i + 2] = tab.zv_dot[:, i], tab.cl_dot[:, i]
    return U, Ud


def rk4_stages(lin, U, Ud, h: float, n: int) -> np.ndarray:
    """Classic RK4, stage by stage, inputs at t, t + h/2, t + h; returns the output
    (n + 1, nout) at the step starts."""
    A, C = lin.A, lin.C
    Bu = U @ lin.B0.T + Ud @ lin.B1.T  # every stage's input term, one product
    X = np.empty((n + 1, A.shape[0]))
    x = np.zeros(A.shape[0])
    X[0] = x
    hh, h6 = 0.5 * h, h / 6.0
    for k in range(n):
        b0, b1, b2 = Bu[2 * k], Bu[2 * k + 1], Bu[2 * k + 2]
        k1 = A @ x + b0
        k2 = A @ (x + hh * k1) + b1
        k3 = A @ (x + hh * k2) + b1
        k4 = A @ (x + h * k3) + b2
        x = x + h6 * (k1 + 2.0 * (k2 + k3) + k4)
        X[k + 1] = x
    return X @ C.T + U[: 2 * n + 1 : 2] @ lin.D0.T + Ud[: 2 * n + 1 : 2] @ lin.D1.T


def rk4_map(lin, U, Ud, h: float, n: int) -> np.ndarray:
    """The same RK4 with its one-step map precomputed: for ``x' = A x + b(t)``,
    ``x+ = Phi x + h/6 (P0 b(t) + P1 b(t + h/2) + b(t + h))``."""
    A, C = lin.A, lin.C
    I = np.eye(A.shape[0])  # noqa: E741
    hA = h * A
    hA2 = hA @ hA
    hA3 = hA2 @ hA
    Phi = I + hA + hA2 / 2 + hA3 / 6 + hA3 @ hA / 24
    P0 = I + hA + hA2 / 2 + hA3 / 4
    P1 = 4 * I + 2 * hA + hA2 / 2
    Bu = U @ lin.B0.T + Ud @ lin.B1.T
    G = (h / 6) * (Bu[: 2 * n : 2] @ P0.T + Bu[1 : 2 * n : 2] @ P1.T + Bu[2 : 2 * n + 1 : 2])
    X = np.empty((n + 1, A.shape[0]))
    x = np.zeros(A.shape[0])
    X[0] = x
    for k in range(n):
        x = Phi @ x + G[k]
        X[k + 1] = x
    return X @ C.T + U[: 2 * n + 1 : 2] @ lin.D0.T + Ud[: 2 * n + 1 : 2] @ lin.D1.T


def floor_model(m) -> mujoco.MjModel:
    """A model with the joints of ``m`` (same kinds, one per body) and nothing else: no
    suspension, no geometry, no sensors, contact off; same time step and integrator.
    What MuJoCo's stepping of that many coordinates costs before any physics."""
    kinds = {int(mujoco.mjtJoint.mjJNT_SLIDE): "slide", int(mujoco.mjtJoint.mjJNT_HINGE): "hinge"}
    bodies = "".join(
        f'<body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        f'<joint type="{kinds[int(m.jnt_type[j])]}" axis="0 1 0"/></body>'
        for j in range(m.njnt)
    )
    integ = mujoco.mjtIntegrator(m.opt.integrator).name.removeprefix("mjINT_")
    return mujoco.MjModel.from_xml_string(
        f'<mujoco><option timestep="{m.opt.timestep!r}" integrator="{integ}" gravity="0 0 0">'
        f'<flag contact="disable"/></option><worldbody>{bodies}</worldbody></mujoco>'
    )


def part_a(repeats: int) -> list[tuple]:
    cfg = load_toml(ROOT / "examples" / "ride.toml")
    pr = prepare_run(cfg)
    veh, V = pr.vehicle, pr.cfg.speed
    h, n = veh.model.opt.timestep, pr.nsteps
    lin = linearise(vehicle_at(pr.cfg.vehicle, V), outputs=[OUTPUT])
    U, Ud = table_inputs(pr.table, len(veh.wheelsets))
    t = np.arange(n + 1) * h
    mask = (t >= pr.window[0] - 1e-12) & (t <= pr.window[1] + 1e-12)

    def railmj_run():
        r = run_prepared(pr, force="native")
        return r, r.rms_lateral_accel()

    def peer(fn):
        y = fn(lin, U, Ud, h, n)[:, 0]
        return y, float(np.sqrt(np.mean(y[mask] ** 2)))

    runs = {
        "railmj": railmj_run,
        "rk4": lambda: peer(rk4_stages),
        "map": lambda: peer(rk4_map),
        "floor": lambda: _bench.rollout_seconds(floor_model(veh.model), n),
    }
    out = {k: f() for k, f in runs.items()}  # warm-up; results kept for the comparison
    times = {k: [] for k in runs}
    for rep in range(repeats):
        order = list(runs) if rep % 2 == 0 else list(reversed(runs))
        for k in order:
            t0 = time.perf_counter()
            runs[k]()
            times[k].append(time.perf_counter() - t0)
    r = out["railmj"][0]
    rms_r = r.summary()["rms_lateral_accel"]
    a_r = r.signal(OUTPUT)
    med = {k: _bench.median(v) for k, v in times.items()}
    print(
        f"(a) time domain: examples/ride.toml (two-axle Ly1, {pr.cfg.simulation['duration']:g} s "
        f"at {V:g} m/s, random track seed 1), rk4 at dt = {h * 1e3:g} ms (auto), {n} steps, "
        f"{lin.A.shape[0]} states; window {pr.window[0]:g}-{pr.window[1]:g} s; median of "
        f"{repeats} interleaved repetitions"
    )
    print(f"{'':<34}{'RMS a_y@cog [m/s2]':>20}{'rel. diff':>11}{'max|diff| a_y':>15}"
          f"{'wall [s]':>10}{'us/step':>9}")  # fmt: skip
    print(f"{'railmj run_prepared (native)':<34}{rms_r:>20.12g}{'':>11}{'':>15}"
          f"{med['railmj']:>10.3f}{med['railmj'] / n * 1e6:>9.2f}")  # fmt: skip
    verdicts = []
    for k, label in (("rk4", "NumPy RK4, stage by stage"), ("map", "NumPy RK4, map precomputed")):
        y, rms = out[k]
        rel = abs(rms / rms_r - 1)
        dmax = float(np.max(np.abs(y - a_r)) / np.max(np.abs(a_r)))
        print(f"{label:<34}{rms:>20.12g}{rel:>11.2e}{dmax:>15.2e}{med[k]:>10.3f}"
              f"{med[k] / n * 1e6:>9.2f}")  # fmt: skip
        verdicts.append((f"(a) |RMS {label} / RMS railmj - 1|", rel, TARGET_AGREE_TIME, True,
                         None, "{:.2g}"))  # fmt: skip
    print(f"{'MuJoCo floor (joints only)':<34}{'':>20}{'':>11}{'':>15}"
          f"{med['floor']:>10.3f}{med['floor'] / n * 1e6:>9.2f}")  # fmt: skip
    print("(max|diff| a_y: largest difference of the a_y@cog series over all samples, relative "
          "to its peak. MuJoCo floor: mujoco.rollout of a model with the vehicle's "
          f"{veh.model.njnt} joints and nothing else, same dt and integrator: no run stepped by "
          f"MuJoCo can be faster; NumPy RK4 / floor = {med['rk4'] / med['floor']:.2f}x is the "
          "largest speed-up such a run could show)")  # fmt: skip
    paired = [p / q for p, q in zip(times["rk4"], times["railmj"], strict=True)]
    paired_map = [p / q for p, q in zip(times["map"], times["railmj"], strict=True)]
    print(f"speed-up railmj vs NumPy RK4 stages: {med['rk4'] / med['railmj']:.2f}x; vs the "
          f"precomputed map: {med['map'] / med['railmj']:.2f}x")  # fmt: skip
    verdicts.append(("(a) speed-up railmj vs NumPy RK4 (stages)", med["rk4"] / med["railmj"],
                     TARGET_SPEEDUP, False, paired, "{:.2f}"))  # fmt: skip
    verdicts.append(
        (
            "(a) speed-up railmj vs NumPy RK4 map [info, not checked]",
            med["map"] / med["railmj"],
            TARGET_SPEEDUP,
            False,
            paired_map,
            "{:.2f}",
        )
    )
    return verdicts


# ------------------------------------------------------------ (b) frequency domain


class ModalScript:
    """The realisation and window of one run config, set up once (the track's harmonics
    arrays, the output grid, the window in front-wheelset position), then the RMS of any
    state space on it (:meth:`rms`)."""

    def __init__(self, cfg: dict, points_per_wavelength: int = 8):
        rc = resolve_config(cfg)
        veh = vehicle_at(rc.vehicle, rc.speed)
        track = make_track(rc.track)
        self.V = rc.speed
        lo, hi = track.band
        self.spectra = {}
        kmax = 1
        for comp, harm in track.harmonics.items():
            k = np.asarray(harm.index)
            om = 2 * np.pi * k / harm.length
            keep = (om >= 2 * np.pi / hi * (1 - 1e-9)) & (om <= 2 * np.pi / lo * (1 + 1e-9))
            if comp == "gauge" or not keep.any():
                continue  # the gauge does not enter linear contact
            xn = 0.5 * harm.amplitude[keep] * np.exp(1j * harm.phase[keep])
            self.spectra[comp] = (k[keep], xn)
            kmax = max(kmax, int(k[keep].max()))
            self.L = float(harm.length)
        self.n_out = scipy.fft.next_fast_len(max(points_per_wavelength * kmax + 2, 64), real=True)
        st = [b.station for b in veh.bodies.values()]
        x_front = max(ws.body.station for ws in veh.wheelsets)
        sf0 = -min(st) + x_front  # the front wheelset at t = 0 (start = auto)
        sim = rc.simulation
        w0, w1 = sim["metrics_window"] or [sim["settle"], sim["duration"]]
        s = np.arange(self.n_out) * (self.L / self.n_out)
        self.mask = (s >= sf0 + self.V * w0) & (s <= sf0 + self.V * w1)

    def rms(self, A, B0, B1, C, D0, D1, delays, components) -> tuple[np.ndarray, float]:
        """RMS of every output over the window, and the least damping ratio."""
        lam, Vm = np.linalg.eig(A)
        n = lam.size
        W = np.linalg.solve(Vm, np.hstack([B0, B1]))
        W0, W1 = W[:, : B0.shape[1]], W[:, B0.shape[1] :]
        CV = C @ Vm
        Z = np.zeros((C.shape[0], self.n_out // 2 + 1), dtype=complex)
        comps = np.asarray(components)
        for comp, (k, xn) in self.spectra.items():
            cols = np.flatnonzero(comps == comp)
            w = self.V * 2 * np.pi * k / self.L
            phase = np.exp(-1j * np.outer(w, delays[cols]))  # (nf, nin): the delays
            jw = 1j * w[:, None]
            u = phase @ W0[:, cols].T
            H = phase @ D0[:, cols].T
            if np.any(W1[:, cols]):
                u += jw * (phase @ W1[:, cols].T)
            if np.any(D1[:, cols]):
                H += jw * (phase @ D1[:, cols].T)
            H += (u / (jw - lam[None, :n])) @ CV.T  # the sum over modes
            Z[:, k] += (xn[:, None] * H).T * self.n_out
        y = scipy.fft.irfft(Z, self.n_out, axis=1)
        rms = np.sqrt(np.mean(y[:, self.mask] ** 2, axis=1))
        mag = np.abs(lam)
        zeta = np.min(-lam.real[mag > 1e-6] / mag[mag > 1e-6])
        return rms, float(zeta)


def candidates(layout: str, n: int, seed: int = 0) -> list[dict]:
    cfg = load_toml(ROOT / "optimise" / "two_axle_ride.toml")
    base = {"track": cfg["base"]["track"], "simulation": cfg["base"]["simulation"]}
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        lat = {"layout": layout, "Ky": 2.555e5}
        lat.update({k: v * rng.uniform(0.8, 1.25) for k, v in CANDIDATES[layout].items()})
        c = copy.deepcopy(base)
        c["vehicle"] = {"suspension": {"lateral": lat}}
        out.append(c)
    return out


def part_b(n: int) -> list[tuple]:
    print(
        f"(b) frequency domain: one two-axle candidate (study 1's job: 31 m/s, random track "
        f"seed 1, 3000 m, window 5-90 s), {n} candidates per layout differing only in "
        "element values (+-25 % around study 1's optimum), interleaved; median per candidate"
    )
    print(f"{'layout':<8}{'states':>7}{'harmonics':>10}{'ride_evaluation':>16}{'modal':>9}"
          f"{'ratio':>7}{'RMS ride_evaluation':>21}{'max rel. diff':>15}")  # fmt: skip
    print(f"{'':<8}{'':>7}{'':>10}{'[ms]':>16}{'[ms]':>9}{'':>7}{'(last candidate)':>21}"
          f"{'(all)':>15}")  # fmt: skip
    verdicts = []
    for layout in CANDIDATES:
        cands = candidates(layout, n + 1)
        script = ModalScript(cands[0])
        ride_evaluation(cands[0])  # warm-up: the compiled vehicle, the track, the plans
        t_re, t_mo, diffs = [], [], []
        # the matrices each candidate linearises to (the modal script's set-up), all first:
        # linearising a candidate just before its ride_evaluation would leave the reused
        # vehicle at its values and spare ride_evaluation the update a real candidate costs
        all_mats = []
        for c in cands[1:]:
            rc = resolve_config(c)
            lin = linearise(vehicle_at(rc.vehicle, rc.speed), outputs=[OUTPUT])
            all_mats.append((lin.A.copy(), lin.B0.copy(), lin.B1.copy(), lin.C.copy(),
                             lin.D0.copy(), lin.D1.copy(), lin.delays.copy(),
                             list(lin.components)))  # fmt: skip
        ride_evaluation(cands[0])  # the vehicle back at another candidate's values
        for i, (c, mats) in enumerate(zip(cands[1:], all_mats, strict=True)):
            for which in ("re", "mo") if i % 2 == 0 else ("mo", "re"):
                t0 = time.perf_counter()
                if which == "re":
                    res = ride_evaluation(c)
                    t_re.append(time.perf_counter() - t0)
                else:
                    rms, zeta = script.rms(*mats)
                    t_mo.append(time.perf_counter() - t0)
            diffs.append(abs(float(rms.mean()) / res["rms_lateral_accel"] - 1))
        re_, mo = _bench.median(t_re), _bench.median(t_mo)
        nh = sum(k.size for k, _ in script.spectra.values())
        print(f"{layout:<8}{mats[0].shape[0]:>7}{nh:>10}{re_ * 1e3:>16.3f}{mo * 1e3:>9.3f}"
              f"{re_ / mo:>7.2f}{res['rms_lateral_accel']:>21.10g}{max(diffs):>15.2e}")  # fmt: skip
        paired = [p / q for p, q in zip(t_re, t_mo, strict=True)]
        verdicts += [
            (f"(b) {layout}: ride_evaluation [ms per candidate]", re_ * 1e3, TARGET_EVAL * 1e3,
             True, [x * 1e3 for x in t_re], "{:.2f}"),
            (f"(b) {layout}: ride_evaluation / modal script", re_ / mo, TARGET_VS_MODAL, True,
             paired, "{:.2f}"),
            (f"(b) {layout}: max |RMS modal / RMS ride_evaluation - 1|", max(diffs),
             TARGET_AGREE_FREQ, True, None, "{:.2g}"),
        ]  # fmt: skip
    print(
        "(modal: given the matrices: eig, modal FRF with the delays, irfft, RMS, least "
        "damping ratio; ride_evaluation: from the config, linearisation included)"
    )
    return verdicts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5, help="(a) repetitions (5)")
    parser.add_argument("--candidates", type=int, default=40, help="(b) per layout (40)")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = parser.parse_args(argv)
    print(_bench.machine_line())
    verdicts = part_a(args.repeats)
    print()
    verdicts += part_b(args.candidates)
    print()
    keys = ("what", "value", "target", "upper", "samples", "fmt")
    all_met = _bench.print_targets([dict(zip(keys, v, strict=True)) for v in verdicts])
    return 1 if (args.check and not all_met) else 0


if __name__ == "__main__":
    sys.exit(main())
