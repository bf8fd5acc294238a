"""Cost per step of a full time-domain run against bare MuJoCo stepping of the same model.

Measured in one process, interleaved repetitions (the order alternates), medians:

- **full**: ``run_prepared`` of a ``prepare_run`` (the ``simulate`` path without
  building the model and the track table): native C wheel–rail force path at every
  integrator stage, ``mujoco.rollout`` in chunks with the divergence checks, and the
  post-processing of every signal. No rerun recording.
- **bare (Python loop)**: ``mujoco.mj_step`` called n times from Python on the same
  compiled model (same time step, same integrator, suspension networks included) with
  no callback installed, so no wheel–rail forces. **The targets use this one.**
- **bare (rollout)**: ``mujoco.rollout`` of the same bare model for the same n steps,
  recording states and sensors as a run does: no Python between steps, so it is the
  stricter baseline; printed for information.

Both bare versions start from a small velocity (1 mm/s on every dof) so the model
moves and the constraint solver of the inerter equalities iterates as it does in a run
(from rest it does not iterate at all, which made the bare loop ~15 % cheaper for Ly6).

Cases and targets: the two-axle vehicle (Ly1 and Ly6) at 31 m/s on the random track,
full/bare <= 1.5; the four-axle vehicle (default data, linear contact) at 33.5 m/s on
an ERRI low track (all four channels), full/bare <= 1.5 (the issue's target for it is
<= 4; both are reported); the four-axle vehicle with real-profile contact
(``vehicle.contact.kind = "profiles"``, laws polach and johnson-vermeulen), full run
per step <= 1.5x the same vehicle's linear-contact full run at the same time step
(forced through ``simulation.timestep``). Each run's time step is chosen automatically
from accuracy (``railmj.run.simulate.choose_timestep``); the chosen dt of each case is
printed, including the one the profile runs would choose themselves.

Run: ``.venv/bin/python benchmarks/step_cost.py`` (about 25 s on a loaded 2-core
machine; ``--check`` exits 1 if a target is missed; ``--help`` for options).
"""

from __future__ import annotations

import argparse
import sys
import time

import _bench  # first: one BLAS thread, before NumPy
import mujoco

from railmj.core.errors import RailmjError
from railmj.run.simulate import PreparedRun, prepare_run, run_prepared

TARGET = 1.5  # full / bare per step, every case (and profiles / linear)
TARGET_ISSUE_FOUR_AXLE = 4.0
LY6 = {"layout": "Ly6", "Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0}


def two_axle(lateral: dict, duration: float) -> dict:
    V = 31.0
    return {
        "vehicle": {"suspension": {"lateral": lateral}},
        "track": {"kind": "random", "seed": 1, "length": V * duration + 100.0},
        "simulation": {"speed": V, "duration": duration, "settle": 1.0},
    }


def four_axle(duration: float, contact: dict | None = None, dt: float | None = None) -> dict:
    V = 33.5
    cfg = {
        "vehicle": {"name": "four-axle"},
        "track": {"kind": "erri-low", "seed": 1, "length": V * duration + 100.0},
        "simulation": {"speed": V, "duration": duration, "settle": 1.0},
    }
    if contact:
        cfg["vehicle"]["contact"] = contact
    if dt is not None:
        cfg["simulation"]["timestep"] = dt
    return cfg


def profiles(law: str) -> dict:
    return {"kind": "profiles", "profiles": {"law": law}}


def bare_loop(pr: PreparedRun, nstep: int) -> float:
    """Wall time [s] of ``nstep`` plain ``mj_step`` calls from Python."""
    m = pr.vehicle.model
    d = _bench.bare_data(m)
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for _ in range(nstep):
        step(m, d)
    return time.perf_counter() - t0


def bare_rollout(pr: PreparedRun, nstep: int) -> float:
    """Wall time [s] of one ``mujoco.rollout`` of ``nstep`` steps (states and sensors
    recorded into preallocated arrays, as a run does)."""
    return _bench.rollout_seconds(pr.vehicle.model, nstep)


def full(pr: PreparedRun) -> tuple[float, float, str]:
    """Wall time [s] of ``run_prepared``, of its stepping alone, and the force path."""
    t0 = time.perf_counter()
    r = run_prepared(pr, force="native")
    return time.perf_counter() - t0, r.wall_time, r.force_path


def _integrator(m) -> str:
    return mujoco.mjtIntegrator(m.opt.integrator).name.removeprefix("mjINT_").lower()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration2", type=float, default=8.0, help="two-axle run [s] (8)")
    parser.add_argument("--duration4", type=float, default=5.0, help="four-axle run [s] (5)")
    parser.add_argument("--repeats", type=int, default=7, help="timed repetitions (7)")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = parser.parse_args(argv)
    print(_bench.machine_line())

    t_prep = time.perf_counter()
    cases: dict[str, PreparedRun] = {
        "two-axle Ly1": prepare_run(two_axle({"layout": "Ly1"}, args.duration2)),
        "two-axle Ly6": prepare_run(two_axle(LY6, args.duration2)),
        "four-axle": prepare_run(four_axle(args.duration4)),
    }
    dt4 = cases["four-axle"].vehicle.model.opt.timestep
    laws = ("polach", "johnson-vermeulen")
    auto_dt, failed = {}, {}
    for law in laws:  # the time step a profile run chooses itself (not timed further)
        try:
            pr = prepare_run(four_axle(2.0, profiles(law)))
            auto_dt[law] = pr.vehicle.model.opt.timestep
            cases[f"four-axle {law}"] = prepare_run(four_axle(args.duration4, profiles(law), dt4))
        except RailmjError as exc:  # reported, and the target counts as missed
            failed[law] = f"{type(exc).__name__}: {exc}"
    t_prep = time.perf_counter() - t_prep
    bare_cases = ("two-axle Ly1", "two-axle Ly6", "four-axle")
    nsteps = {k: pr.nsteps + 1 for k, pr in cases.items()}  # run_prepared's steps
    times = {k: {"bare": [], "roll": [], "full": [], "loop": []} for k in cases}
    paths = {}
    for k, pr in cases.items():  # warm-up, not timed
        if k in bare_cases:
            bare_loop(pr, min(nsteps[k], 500))
            bare_rollout(pr, min(nsteps[k], 500))
        paths[k] = full(pr)[2]
    for rep in range(args.repeats):
        for k, pr in cases.items():
            kinds = ["bare", "roll", "full"] if k in bare_cases else ["full"]
            if rep % 2:
                kinds.reverse()
            for kind in kinds:
                if kind == "bare":
                    times[k]["bare"].append(bare_loop(pr, nsteps[k]) / nsteps[k])
                elif kind == "roll":
                    times[k]["roll"].append(bare_rollout(pr, nsteps[k]) / nsteps[k])
                else:
                    tot, loop, _ = full(pr)
                    times[k]["full"].append(tot / nsteps[k])
                    times[k]["loop"].append(loop / nsteps[k])

    us = 1e6
    print(
        f"step cost: full run (prepare_run + run_prepared, native force path, no recording) "
        f"vs bare MuJoCo stepping of the same model; median of {args.repeats} interleaved "
        f"repetitions (models and tables prepared in {t_prep:.1f} s, not timed)"
    )
    print(
        f"{'case':<14}{'integ':>6}{'dt [ms]':>9}{'steps':>7}{'bare loop':>11}{'rollout':>10}"
        f"{'full':>10}{'loop only':>11}{'full/loop':>11}{'full/roll':>11}{'RTF':>7}"
    )
    print(f"{'':<14}{'':>6}{'(auto)':>9}{'':>7}{'[us/step]':>11}{'[us/step]':>10}"
          f"{'[us/step]':>10}{'[us/step]':>11}{'(target)':>11}{'(info)':>11}{'':>7}")  # fmt: skip
    verdicts = []
    for k in bare_cases:
        pr, t = cases[k], times[k]
        m = pr.vehicle.model
        b, ro, f, lo = (_bench.median(t[x]) for x in ("bare", "roll", "full", "loop"))
        print(
            f"{k:<14}{_integrator(m):>6}{m.opt.timestep * 1e3:>9.4g}{nsteps[k]:>7}{b * us:>11.2f}"
            f"{ro * us:>10.2f}{f * us:>10.2f}{lo * us:>11.2f}{f / b:>11.2f}{f / ro:>11.2f}"
            f"{m.opt.timestep / f:>7.0f}"
        )
        paired = [x / y for x, y in zip(t["full"], t["bare"], strict=True)]
        verdicts.append((f"{k}: full / bare mj_step loop", f / b, TARGET, paired))
        if k == "four-axle":
            verdicts.append(
                (f"{k}: full / bare mj_step loop (issue target)", f / b, TARGET_ISSUE_FOUR_AXLE,
                 paired)
            )  # fmt: skip
        verdicts.append((f"{k}: full / bare rollout [info, not checked]", f / ro, TARGET, None))
    print(
        "RTF: real-time factor of the full run (simulated s per wall s). Force path of the "
        f"full runs: {', '.join(sorted(set(paths.values())))}."
    )
    print()
    print(
        f"real-profile contact (four-axle, S1002/UIC60) per step against the same vehicle's "
        f"linear-contact run at the same dt = {dt4 * 1e3:.4g} ms (forced via simulation.timestep)"
    )
    print(f"{'law':<20}{'dt auto [ms]':>13}{'profiles':>11}{'linear':>10}{'loop only':>11}"
          f"{'ratio':>8}")  # fmt: skip
    print(f"{'':<20}{'':>13}{'[us/step]':>11}{'[us/step]':>10}{'[us/step]':>11}{'':>8}")
    lin = times["four-axle"]["full"]
    for law, why in failed.items():
        print(f"{law:<20} not measured: the run could not be prepared ({why})")
        verdicts.append(
            (f"four-axle {law}: profiles / linear per step", float("inf"), TARGET, None)
        )
    for law in auto_dt:
        t = times[f"four-axle {law}"]
        f, lo = _bench.median(t["full"]), _bench.median(t["loop"])
        fl = _bench.median(lin)
        print(
            f"{law:<20}{auto_dt[law] * 1e3:>13.4g}{f * us:>11.2f}{fl * us:>10.2f}{lo * us:>11.2f}"
            f"{f / fl:>8.2f}"
        )
        paired = [x / y for x, y in zip(t["full"], lin, strict=True)]
        verdicts.append((f"four-axle {law}: profiles / linear per step", f / fl, TARGET, paired))
    print()
    all_met = _bench.print_targets(
        [dict(what=w, value=v, target=t, samples=s, fmt="{:.2f}") for w, v, t, s in verdicts]
    )
    return 1 if (args.check and not all_met) else 0


if __name__ == "__main__":
    sys.exit(main())
