"""Optimiser throughput, 1 worker against 2 worker processes, and the whole study 1.

1. **Evaluations per second** of ride candidates (the two-axle vehicle, Ly4, scattered
   +-25 % around study 1's optimum, 31 m/s on the random track) with the frequency
   method (study 1's job: 90 s, 3000 m) and with time-domain runs (10 s), on one worker
   (``SerialExecutor``) and on two worker processes (``ProcessExecutor(2)``). The whole
   measurement runs in a child process started with ``OPENBLAS_NUM_THREADS=1`` (and
   the other BLAS variables of ``railmj.core.constants.BLAS_THREAD_VARS``), as the command
   line sets one BLAS thread per process. Both sides evaluate the whole batch once
   before timing (process start-up is a one-off cost of a job; a short warm-up left one
   worker cold and the first timed batch ~30 % slow); serial and pool batches alternate;
   medians. Target: speed-up 1 -> 2 workers >= 1.8x for each method. For information,
   the time-domain batch also on two threads of one process (``ThreadExecutor(2)``,
   ``railmj optimise --threads``: the runs stepped at once by ``mujoco.rollout``).
2. **Study 1 end to end**: ``railmj optimise optimise/two_axle_ride.toml --no-replay
   --out TMP --workers 1`` and ``--workers 2`` as subprocesses, wall times of
   ``--study-repeats`` (2) repetitions each, interleaved (1, 2, 2, 1, ...). Target:
   <= 15 s on 2 workers; their ratio is printed.

Run: ``.venv/bin/python benchmarks/optimise_throughput.py`` (about 2.5 min on a loaded
2-core machine, most of it study 1; ``--no-study`` skips part 2; ``--check`` exits 1
if a target is missed).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _bench  # noqa: F401  (one BLAS thread; before NumPy)

ROOT = Path(__file__).resolve().parents[1]
TARGET_SPEEDUP = 1.8
TARGET_STUDY_2W = 15.0  # s
LY4 = {"k": 3.14e5, "c": 2.88e4, "bp": 930.0}  # study 1's optimum (README)


def one_blas_env() -> dict:
    from railmj.core.constants import BLAS_THREAD_VARS

    env = dict(os.environ)
    env.update({k: "1" for k in BLAS_THREAD_VARS})
    return env


# ------------------------------------------------------------------ the child's part


def tasks(method: str, n: int) -> list[dict]:
    import numpy as np

    from railmj.core.tables import load_toml

    job = load_toml(ROOT / "optimise" / "two_axle_ride.toml")
    rng = np.random.default_rng(0)
    out = []
    for _ in range(n):
        vals = {k: v * rng.uniform(0.8, 1.25) for k, v in LY4.items()}
        if method == "frequency":
            track, sim = dict(job["base"]["track"]), dict(job["base"]["simulation"])
        else:
            track = {"kind": "random", "seed": 1, "length": 31.0 * 10.0 + 100.0}
            sim = {"speed": 31.0, "duration": 10.0, "settle": 1.0}
        cfg = {
            "track": track,
            "simulation": sim,
            "vehicle": {"suspension": {"lateral": {"layout": "Ly4", "Ky": 2.555e5, **vals}}},
        }
        out.append(
            {
                "config": cfg,
                "x": [vals["k"], vals["c"], vals["bp"]],
                "objective": {"kind": "rms"},
                "method": method,
                "constraints": {},
                "reference": {},
                "n_constraints": 0,
            }
        )
    return out


def inner(reps: int) -> dict:
    """Evaluations per second, 1 and 2 workers, for each method (in this process)."""
    from railmj.optimise import ProcessExecutor, SerialExecutor, ThreadExecutor, evaluate

    serial = SerialExecutor()
    pool = ProcessExecutor(2)
    threads = ThreadExecutor(2)
    res = {"blas": os.environ.get("OPENBLAS_NUM_THREADS")}
    try:
        for method, n in (("frequency", 100), ("time", 8)):
            batch = tasks(method, n)
            # the time domain also on 2 threads of this process (--threads: the runs
            # stepped at once by mujoco.rollout with the C callback), for information
            sides = {"1": serial, "2": pool, **({"threads": threads} if method == "time" else {})}
            # warm every side on the whole batch (imports, the compiled vehicle, the track,
            # the kept plans): a short warm-up can leave one worker cold, and the first
            # timed batch then measures its start, not the throughput
            for ex in sides.values():
                ex.map(evaluate, batch)
            t = {w: [] for w in sides}
            for rep in range(reps):
                for w in list(sides) if rep % 2 == 0 else list(reversed(sides)):
                    t0 = time.perf_counter()
                    out = sides[w].map(evaluate, batch)
                    t[w].append(time.perf_counter() - t0)
            feasible = sum(1 for o in out if o.get("feasible"))
            res[method] = {"n": n, "times": t, "feasible": feasible}
    finally:
        pool.close()
    return res


# ----------------------------------------------------------------- the parent's part


def study(workers: int, out_dir: str) -> tuple[float, int]:
    """Wall time of one study 1 run [s] and its evaluations (from its summary)."""
    exe = Path(sys.executable).with_name("railmj")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-c",
                                           "import sys; from railmj.cli import main; "
                                           "sys.exit(main())"]  # fmt: skip
    cmd += ["optimise", str(ROOT / "optimise" / "two_axle_ride.toml"), "--no-replay", "--out",
            out_dir, "--workers", str(workers)]  # fmt: skip
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=one_blas_env(), cwd=ROOT)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"study 1 on {workers} workers exited {p.returncode}: "
                           f"{p.stderr.strip()[-800:]}")  # fmt: skip
    summary = json.loads((Path(out_dir) / "summary.json").read_text())
    return dt, sum(int(r["evaluations"]) for r in summary["searches"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="throughput batches (3)")
    parser.add_argument("--study-repeats", type=int, default=2, help="study 1 runs each (2)")
    parser.add_argument("--no-study", action="store_true", help="skip study 1")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    parser.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.inner:
        print(json.dumps(inner(args.repeats)))
        return 0
    print(_bench.machine_line())
    p = subprocess.run(
        [sys.executable, __file__, "--inner", "--repeats", str(args.repeats)],
        capture_output=True, text=True, env=one_blas_env(), cwd=ROOT,
    )  # fmt: skip
    if p.returncode != 0:
        raise RuntimeError(f"the measurement process failed: {p.stderr.strip()[-1500:]}")
    res = json.loads(p.stdout.strip().splitlines()[-1])
    print(
        "(1) optimiser throughput: two-axle Ly4 ride candidates at 31 m/s; measured in a child "
        f"process with OPENBLAS_NUM_THREADS={res['blas']}; median of {args.repeats} batches, "
        "serial and pool alternating"
    )
    print(f"{'method':<11}{'evals':>6}{'feasible':>9}{'1 worker [1/s]':>16}"
          f"{'2 workers [1/s]':>17}{'speed-up':>10}")  # fmt: skip
    verdicts = []
    for method in ("frequency", "time"):
        r = res[method]
        t1, t2 = _bench.median(r["times"]["1"]), _bench.median(r["times"]["2"])
        n = r["n"]
        paired = [a / b for a, b in zip(r["times"]["1"], r["times"]["2"], strict=True)]
        print(f"{method:<11}{n:6d}{r['feasible']:9d}{n / t1:16.1f}{n / t2:17.1f}{t1 / t2:10.2f}")
        verdicts.append((f"(1) {method}: speed-up 1 -> 2 workers", t1 / t2, TARGET_SPEEDUP, False,
                         paired, "{:.2f}"))  # fmt: skip
        if "threads" in r["times"]:
            tt = _bench.median(r["times"]["threads"])
            print(f"{'':<11}{'':>6}{'':>9}{'':>16}{n / tt:17.1f}{t1 / tt:10.2f}"
                  f"   (2 threads of one process, --threads)")  # fmt: skip
    if not args.no_study:
        print()
        times = {1: [], 2: []}
        evals = set()
        with tempfile.TemporaryDirectory(prefix="railmj-study1-") as tmp:
            k = 0
            for rep in range(args.study_repeats):
                for w in (1, 2) if rep % 2 == 0 else (2, 1):
                    dt, n = study(w, os.path.join(tmp, f"run{k}"))
                    times[w].append(dt)
                    evals.add(n)
                    k += 1
        m1, m2 = _bench.median(times[1]), _bench.median(times[2])
        same = "" if len(evals) == 1 else " (NOT the same in every run)"
        print(
            "(2) study 1 end to end (railmj optimise optimise/two_axle_ride.toml --no-replay; "
            f"{'/'.join(map(str, sorted(evals)))} evaluations{same}), {args.study_repeats} "
            "interleaved runs each:"
        )
        for w, v in times.items():
            print(f"  --workers {w}: median {_bench.median(v):6.1f} s  (runs: "
                  f"{', '.join(f'{x:.1f}' for x in v)} s)")  # fmt: skip
        print(f"  ratio workers 1 / workers 2: {m1 / m2:.2f}")
        verdicts.append(("(2) study 1 on 2 workers [s]", m2, TARGET_STUDY_2W, True, times[2],
                         "{:.1f}"))  # fmt: skip
    print()
    keys = ("what", "value", "target", "upper", "samples", "fmt")
    all_met = _bench.print_targets([dict(zip(keys, v, strict=True)) for v in verdicts])
    return 1 if (args.check and not all_met) else 0


if __name__ == "__main__":
    sys.exit(main())
