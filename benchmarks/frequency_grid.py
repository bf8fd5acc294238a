"""The four-axle frequency method on a constraint grid: one candidate, 9 grid points.

What study 3's optimiser (``optimise/four_axle_pys.toml``) evaluates per candidate for
its ride constraints: ``railmj.analysis.frequency.ride_evaluation`` of the four-axle vehicle on
the ERRI low track (seed 1, 1500 m, all four components, window 5-40 s) at the 3 x 3
grid of speeds 11.2, 22.4, 33.5 m/s and equivalent conicities 0.1, 0.3, 0.5 (the
optimiser's own ``_grid_configs``: speeds outer, conicities inner). Candidates differ
in element values (kbx, k1y, cby of the trailing-arm bush, scattered around the
default) as the optimiser's do; the compiled vehicle is reused across them, as in a
worker. One process, one thread (one BLAS thread, as the CLI's workers). Prints the
median wall time per candidate (target <= 0.2 s for the 9 points), the first
candidate's time (the vehicle compiled and the track generated), the time per grid
point, and the RMS at each point of the last candidate.

Run: ``.venv/bin/python benchmarks/frequency_grid.py`` (about 10 s; ``--check`` exits 1
if the target is missed).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import _bench  # noqa: F401  (one BLAS thread; before NumPy)
import numpy as np

from railmj.analysis.frequency import ride_evaluation
from railmj.core.tables import load_toml
from railmj.optimise.evaluation import _grid_configs

ROOT = Path(__file__).resolve().parents[1]
TARGET = 0.2  # s per candidate (9 grid points)
SPEEDS = [11.2, 22.4, 33.5]
CONICITIES = [0.1, 0.3, 0.5]
DEFAULTS = {("primary_longitudinal", "kbx"): 7.0e6, ("primary_lateral", "k1y"): 3.75e6,
            ("primary_lateral", "cby"): 1.75e3}  # fmt: skip


def candidate(rng) -> dict:
    job = load_toml(ROOT / "optimise" / "four_axle_pys.toml")
    cfg = {k: job["base"][k] for k in ("vehicle", "track", "simulation")}
    sus = cfg["vehicle"].setdefault("suspension", {})
    for (site, key), v in DEFAULTS.items():
        sus.setdefault(site, {})[key] = v * rng.uniform(0.5, 1.0)
    return cfg


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--candidates", type=int, default=15, help="timed candidates (15)")
    parser.add_argument("--check", action="store_true", help="exit 1 if the target is missed")
    args = parser.parse_args(argv)
    print(_bench.machine_line())
    grid = {"speeds": SPEEDS, "conicities": CONICITIES}
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    for c in _grid_configs(candidate(rng), grid):
        ride_evaluation(c)
    first = time.perf_counter() - t0
    per_cand, per_point = [], []
    for _ in range(args.candidates):
        configs = _grid_configs(candidate(rng), grid)
        t0 = time.perf_counter()
        res = []
        for c in configs:
            t1 = time.perf_counter()
            res.append(ride_evaluation(c))
            per_point.append(time.perf_counter() - t1)
        per_cand.append(time.perf_counter() - t0)
    med = _bench.median(per_cand)
    print(
        "four-axle frequency method (ride_evaluation) on the 3 x 3 grid of study 3 (ERRI low "
        f"track seed 1, 1500 m, window 5-40 s): {args.candidates} candidates, one process"
    )
    print(f"first candidate (vehicle compiled, track generated): {first:.3f} s")
    print(
        f"per candidate (9 points): median {med:.3f} s, min {min(per_cand):.3f} s, max "
        f"{max(per_cand):.3f} s; per grid point: median {_bench.median(per_point) * 1e3:.1f} ms"
    )
    print("RMS lateral floor acceleration [m/s2] of the last candidate (speeds x conicities):")
    print(f"{'V [m/s]':<9}" + "".join(f"{'lambda ' + str(lam):>14}" for lam in CONICITIES))
    for i, V in enumerate(SPEEDS):
        row = res[3 * i : 3 * i + 3]
        print(f"{V:<9g}" + "".join(f"{r['rms_lateral_accel']:>14.5f}" for r in row))
    ok, line = _bench.target_line(
        "s per candidate (9 grid points)", med, TARGET, samples=per_cand, fmt="{:.3f}"
    )
    print(line)
    return 1 if (args.check and not ok) else 0


if __name__ == "__main__":
    sys.exit(main())
