"""The ride measure's cost per candidate: the PSD against the single realisation.

Study 3's ride constraints (``optimise/four_axle_pys.toml``) for one candidate: the
four-axle vehicle on the 3 x 3 grid of speeds 11.2, 22.4, 33.5 m/s and equivalent
conicities 0.1, 0.3, 0.5 (ERRI low, all four components, 1500 m), evaluated by
``railmj.analysis.frequency.ride_evaluation`` with ``ride.measure = "realisation"``
(today's: the FRF at the realisation's 3 x 491 lattice frequencies, an inverse FFT,
the window's RMS) and with ``ride.measure = "psd"`` (the FRF on the PSD's log grid,
at least 400 points per component, and its integral). The candidates are those of
``frequency_grid.py`` (element values scattered around the default); each is timed
with both measures, in alternating order, one process, one BLAS thread. Prints the
median time per candidate of each, the median of the per-candidate ratios PSD /
realisation (target <= 1.5) and the two measures at the last candidate's grid points.

Run: ``.venv/bin/python benchmarks/ride_psd.py`` (about 15 s; ``--check`` exits 1 if
the target is missed).
"""

from __future__ import annotations

import argparse
import sys
import time

import _bench  # noqa: F401  (one BLAS thread; before NumPy)
import numpy as np
from frequency_grid import CONICITIES, SPEEDS, candidate

from railmj.analysis.frequency import ride_evaluation
from railmj.optimise.evaluation import _grid_configs

TARGET = 1.5  # PSD / realisation, per candidate
MEASURES = ("realisation", "psd")


def _time(cfg: dict, measure: str, grid: dict) -> tuple[float, list]:
    configs = _grid_configs({**cfg, "ride": {"measure": measure}}, grid)
    t0 = time.perf_counter()
    res = [ride_evaluation(c)["rms_lateral_accel"] for c in configs]
    return time.perf_counter() - t0, res


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the target is missed")
    parser.add_argument("--candidates", type=int, default=15, help="timed candidates (15)")
    args = parser.parse_args(argv)
    print(_bench.machine_line())
    rng, grid = np.random.default_rng(0), {"speeds": SPEEDS, "conicities": CONICITIES}
    for m in MEASURES:  # the vehicle compiled, the track generated: not timed
        _time(candidate(rng), m, grid)
    times: dict[str, list[float]] = {m: [] for m in MEASURES}
    ratios, last = [], {}
    for k in range(args.candidates):
        cfg = candidate(rng)
        for m in MEASURES if k % 2 == 0 else MEASURES[::-1]:
            t, last[m] = _time(cfg, m, grid)
            times[m].append(t)
        ratios.append(times["psd"][-1] / times["realisation"][-1])
    print(
        "four-axle ride_evaluation on the 3 x 3 grid of study 3 (ERRI low seed 1, 1500 m): "
        f"{args.candidates} candidates, each with both measures, alternating order"
    )
    for m in MEASURES:
        print(f"per candidate, {m:<11}: median {_bench.median(times[m]):.3f} s")
    print("RMS lateral floor acceleration [m/s2] of the last candidate, realisation / PSD:")
    print(f"{'V [m/s]':<9}" + "".join(f"{'lambda ' + str(lam):>20}" for lam in CONICITIES))
    for i, V in enumerate(SPEEDS):
        cells = [
            f"{last['realisation'][3 * i + j]:.5f}/{last['psd'][3 * i + j]:.5f}" for j in range(3)
        ]
        print(f"{V:<9g}" + "".join(f"{c:>20}" for c in cells))
    ok, line = _bench.target_line(
        "PSD / realisation, time per candidate", _bench.median(ratios), TARGET, samples=ratios,
        fmt="{:.2f}",
    )  # fmt: skip
    print(line)
    return 1 if (args.check and not ok) else 0


if __name__ == "__main__":
    sys.exit(main())
