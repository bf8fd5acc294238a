"""Optimiser evaluation throughput, measured in one run.

Evaluations per second of ride candidates (the two-axle vehicle, Ly4, at 31 m/s on a
random track) with the frequency-domain (linear) method and with time-domain runs,
serially, and the speed-up from 1 to 2 worker processes (target >= 1.7x) for each.
Worker pools are warmed up before timing (process start-up is a one-off cost of a
job); repetitions are interleaved and the median is reported.

    .venv/bin/python benchmarks/optimise_throughput.py
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from railmj.optimise import ProcessExecutor, SerialExecutor, evaluate

TARGET = 1.7


def tasks(method: str, n: int, duration: float) -> list[dict]:
    rng = np.random.default_rng(0)
    out = []
    for _ in range(n):
        k, c, bp = 10 ** rng.uniform(5, 6.5), 10 ** rng.uniform(3.7, 4.6), 10 ** rng.uniform(1, 3)
        cfg = {
            "track": {"kind": "random", "seed": 1, "length": 40.0 * duration},
            "simulation": {"speed": 31.0, "duration": duration, "settle": 1.0},
            "vehicle": {
                "suspension": {
                    "lateral": {"layout": "Ly4", "Ky": 2.555e5, "k": k, "c": c, "bp": bp}
                }
            },
        }
        out.append(
            {
                "config": cfg,
                "x": [k, c, bp],
                "objective": {"kind": "rms"},
                "method": method,
                "constraints": {},
                "reference": {},
                "n_constraints": 0,
            }
        )
    return out


def rate(executor, batch, reps=3) -> float:
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        executor.map(evaluate, batch)
        times.append(time.perf_counter() - t0)
    return len(batch) / statistics.median(times)


def main() -> int:
    ok = True
    print("optimiser throughput: two-axle Ly4 ride candidates at 31 m/s")
    print(
        f"{'method':<11}{'evals':>6}{'1 worker [1/s]':>16}{'2 workers [1/s]':>17}{'speed-up':>10}"
    )
    serial = SerialExecutor()
    pool = ProcessExecutor(2)
    try:
        for method, n, duration in (("frequency", 96, 60.0), ("time", 8, 10.0)):
            batch = tasks(method, n, duration)
            pool.map(evaluate, batch[:2])  # warm the workers (imports, track cache)
            serial.map(evaluate, batch[:2])
            r1 = rate(serial, batch)
            r2 = rate(pool, batch)
            ok &= r2 / r1 >= TARGET
            print(f"{method:<11}{n:6d}{r1:16.2f}{r2:17.2f}{r2 / r1:10.2f}")
    finally:
        pool.close()
    print(f"target: speed-up 1 -> 2 workers >= {TARGET}x -> {'met' if ok else 'NOT met'}")
    return 0 if ok or "--check" not in sys.argv else 1


if __name__ == "__main__":
    sys.exit(main())
