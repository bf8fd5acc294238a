"""Plot an optimisation study written with ``railmj optimise ... --out DIR`` ([viz] extra).

    python viz/plot_study.py DIR [--save study.png]

Left: best feasible objective against evaluations for each search (convergence).
Right: the ranked best objective of each search.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path, help="output folder of railmj optimise --out")
    ap.add_argument("--save", type=Path, help="write the figure instead of showing it")
    args = ap.parse_args(argv)
    import matplotlib

    if args.save:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = json.loads((args.dir / "summary.json").read_text())
    series: dict[str, list[tuple[int, float, bool]]] = {}
    with (args.dir / "history.csv").open() as f:
        for row in csv.DictReader(f):
            series.setdefault(row["search"], []).append(
                (int(row["evaluation"]), float(row["objective"]), row["feasible"] == "True")
            )
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    for name, rows in series.items():
        ev = np.array([r[0] for r in rows])
        obj = np.array([r[1] if r[2] else np.inf for r in rows])
        best = np.minimum.accumulate(obj)
        a.plot(ev, np.where(np.isfinite(best), best, np.nan), label=name)
    a.set_xlabel("evaluations")
    a.set_ylabel(f"best feasible objective ({summary['objective']})")
    a.set_yscale("log")
    a.legend()
    ranked = [r for r in summary["searches"] if r["feasible"]]
    ranked.sort(key=lambda r: r["objective"])
    b.barh([r["search"] for r in ranked][::-1], [r["objective"] for r in ranked][::-1])
    b.set_xlabel(f"best objective ({summary['objective']})")
    fig.suptitle(summary["job"])
    fig.tight_layout()
    if args.save:
        fig.savefig(args.save, dpi=120)
    else:
        plt.show()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
