"""Cost per step of a full two-axle run against the bare ``mj_step`` loop.

Measured in one process, with interleaved repetitions and the median of each:

- **full**: ``run_prepared`` of a ``prepare_run`` — the ``simulate`` path without
  building the model and the track table: the per-stage wheel–rail callback (track
  look-up, creep forces, network controls), recording the states, divergence checks
  and post-processing. No rerun recording.
- **bare**: a Python loop of ``mujoco.mj_step`` on the same compiled model (same
  integrator and time step, suspension networks included) with no callback
  installed, so no wheel–rail forces.

The ratio full/bare is what the Python callback costs; the target is <= 6. The
real-time factor is simulated seconds per wall second of the full run.

Run: ``.venv/bin/python benchmarks/step_cost.py`` (about 20 s; ``--help`` for options).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import mujoco

from railmj.simulate import PreparedRun, prepare_run, run_prepared

TARGET_RATIO = 6.0
SPEED = 31.0  # m/s
LAYOUTS = {
    "Ly1": {"layout": "Ly1"},
    "Ly6": {"layout": "Ly6", "Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0},
}


def _config(lateral: dict, duration: float) -> dict:
    return {
        "vehicle": {"suspension": {"lateral": lateral}},
        # long enough for the run plus the wheelbase, short enough to build quickly
        "track": {"kind": "random", "seed": 1, "length": SPEED * duration + 100.0},
        "simulation": {"speed": SPEED, "duration": duration, "settle": 1.0},
    }


def _bare(pr: PreparedRun, nstep: int) -> float:
    """Wall time [s] of ``nstep`` plain ``mj_step`` calls on the run's model."""
    if mujoco.get_mjcb_control() is not None:
        raise RuntimeError("an mjcb_control callback is installed; the bare loop needs none")
    m = pr.vehicle.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0) if m.nkey else mujoco.mj_resetData(m, d)
    step = mujoco.mj_step
    t0 = time.perf_counter()
    for _ in range(nstep):
        step(m, d)
    return time.perf_counter() - t0


def _full(pr: PreparedRun) -> tuple[float, float]:
    """Wall time [s] of ``run_prepared`` and of its stepping loop alone."""
    t0 = time.perf_counter()
    result = run_prepared(pr)
    return time.perf_counter() - t0, result.wall_time


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=8.0, help="simulated s per run (8)")
    parser.add_argument("--repeats", type=int, default=5, help="timed repetitions (5)")
    parser.add_argument(
        "--check", action="store_true", help="exit with status 1 if the target is missed"
    )
    args = parser.parse_args(argv)

    prepared = {name: prepare_run(_config(lat, args.duration)) for name, lat in LAYOUTS.items()}
    nsteps = {name: pr.nsteps + 1 for name, pr in prepared.items()}  # run_prepared's loop
    times: dict[str, dict[str, list[float]]] = {
        name: {"bare": [], "full": [], "loop": []} for name in prepared
    }
    for name, pr in prepared.items():  # warm-up, not timed
        _bare(pr, nsteps[name])
        _full(pr)
    for rep in range(args.repeats):
        for name, pr in prepared.items():
            # alternate the order so neither side always runs on a warmer cache
            order = ("bare", "full") if rep % 2 == 0 else ("full", "bare")
            for kind in order:
                if kind == "bare":
                    times[name]["bare"].append(_bare(pr, nsteps[name]))
                else:
                    total, loop = _full(pr)
                    times[name]["full"].append(total)
                    times[name]["loop"].append(loop)

    first = next(iter(prepared.values()))
    m = first.vehicle.model
    integ = mujoco.mjtIntegrator(m.opt.integrator).name.removeprefix("mjINT_").lower()
    print(
        f"step cost, two-axle vehicle at {SPEED:g} m/s on a random track: "
        f"{args.duration:g} s simulated, {integ}, dt = {m.opt.timestep * 1e3:.3f} ms; "
        f"median of {args.repeats} interleaved repetitions"
    )
    header = (
        f"{'layout':<7}{'steps':>7}{'bare':>12}{'full':>12}{'loop only':>12}"
        f"{'ratio':>11}{'real-time':>11}"
    )
    print(header)
    print(
        f"{'':<7}{'':>7}{'[us/step]':>12}{'[us/step]':>12}{'[us/step]':>12}{'full/bare':>11}"
        f"{'factor':>11}"
    )
    met = True
    for name, pr in prepared.items():
        n = nsteps[name]
        bare = statistics.median(times[name]["bare"]) / n
        full = statistics.median(times[name]["full"]) / n
        loop = statistics.median(times[name]["loop"]) / n
        ratio = full / bare
        rtf = pr.vehicle.model.opt.timestep / full  # simulated s per wall s
        met &= ratio <= TARGET_RATIO
        print(
            f"{name:<7}{n:>7}{bare * 1e6:>12.2f}{full * 1e6:>12.2f}{loop * 1e6:>12.2f}"
            f"{ratio:>11.2f}{rtf:>11.1f}"
        )
    print(
        f"target: full/bare <= {TARGET_RATIO:g} for every layout -> {'met' if met else 'NOT met'}"
    )
    return 1 if (args.check and not met) else 0


if __name__ == "__main__":
    sys.exit(main())
