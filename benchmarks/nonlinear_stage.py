"""The nonlinear stage's throughput on 2 workers, and study 3's optima at every grid point.

Study 3's stage (``optimise/four_axle_pys_nonlinear.toml``, ``[nonlinear]``): a
candidate is the four-axle vehicle in the time domain on S1002/UIC60 with Polach's law
at mu = 0.32, 12 s runs (2 s settling), one run per grid point, each point's conicity
realised by the gauge. The candidates are the committed designs of
``optimise/results/study3_nonlinear/``: the base vehicle, the linear optimum
(``best_S1_wide.toml``) and the nonlinear one (``best_S1_wide_nonlinear.toml``),
evaluated as the stage evaluates a generation (``nonlinear._Stage.batch``: one map of
single runs over ``ProcessExecutor(2)``). A warm-up batch at the two binding points
first (each worker's contact tables and compiled vehicles), then the timed batch at all
nine points of the grid. It prints the evaluations and runs per hour, and, as a check
of what the stage's binding points leave out, every point's RMS ratio (design / base
vehicle) against its limit.

Target: the study's stage (1 base vehicle + 3 top designs + 32 continued, at its 2
binding points) within 45 minutes on 2 workers, at the measured rate per run.

Run: ``.venv/bin/python benchmarks/nonlinear_stage.py [--check]`` (about 4 min on a
loaded 2-core machine).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import _bench

ROOT = Path(__file__).resolve().parents[1]
JOB = ROOT / "optimise" / "four_axle_pys_nonlinear.toml"
TARGET = 45 * 60.0  # s for the study's stage on 2 workers
BINDING = ("33.5 m/s, conicity 0.3", "33.5 m/s, conicity 0.5")
RESULTS = ROOT / "optimise" / "results" / "study3_nonlinear"
DESIGNS = ("best_S1_wide.toml", "best_S1_wide_nonlinear.toml")


def main(argv=None) -> int:
    from railmj.core.tables import load_toml
    from railmj.optimise import nonlinear as nl
    from railmj.optimise.executors import ProcessExecutor
    from railmj.optimise.job import load_job

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args(argv)
    print(_bench.machine_line())
    job = load_job(JOB)
    spec = job.nonlinear
    names = ("base vehicle", "linear optimum", "nonlinear optimum")
    cfgs = [job.base] + [load_toml(RESULTS / f) for f in DESIGNS]
    every = nl.grid_points(job)
    with ProcessExecutor(2) as ex:
        warm = nl._Stage(job, spec, [p for p in every if p["name"] in BINDING], ex)
        warm.runs_of(cfgs)
        stage = nl._Stage(job, spec, every, ex)
        t = time.perf_counter()
        runs = stage.runs_of(cfgs)
        wall = time.perf_counter() - t
    per_run = wall / stage.runs
    print(
        f"{len(cfgs)} designs x {len(every)} points = {stage.runs} runs of "
        f"{spec['simulation']['duration']:g} s in {wall:.0f} s on 2 workers: "
        f"{3600.0 / per_run:.0f} runs per hour, {3600.0 / per_run / len(every):.0f} "
        f"evaluations per hour at 9 points, {3600.0 / per_run / len(BINDING):.0f} at the "
        f"{len(BINDING)} binding points"
    )
    ref = runs[0]
    print(f"{'RMS ratio to the base vehicle':34s} " + " ".join(f"{n:>18s}" for n in names[1:]))
    for k, p in enumerate(every):
        cells = []
        for r in runs[1:]:
            if "error" in r[k] or "error" in ref[k]:
                cells.append(f"{'failed':>18s}")
            else:
                v = r[k]["rms"] / ref[k]["rms"]
                cells.append(
                    f"{v:8.4f} (<= {p['max_ratio']:g}){'!' if v > p['max_ratio'] else ' '}"
                )
        print(f"  {p['name']:32s} " + " ".join(cells))
    n_stage = 1 + spec["top_k"] + spec["max_evals"]
    ok = _bench.print_targets(
        [
            {
                "what": f"study 3's stage ({n_stage} evaluations x {len(BINDING)} points) "
                "on 2 workers [s]",
                "value": n_stage * len(BINDING) * per_run,
                "target": TARGET,
                "fmt": "{:.0f}",
            }
        ]
    )
    return 1 if args.check and not ok else 0


if __name__ == "__main__":
    raise SystemExit(main())
