"""Plot a run written with ``railmj run ... --out DIR`` (needs the [viz] extra).

    python viz/plot_run.py DIR [--save run.png]

Three panels: lateral carbody acceleration at the CoG [m/s²] with its RMS over the
metrics window, lateral displacements of the bodies [mm], and Tγ per wheel [N].
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path, help="output folder of railmj run --out")
    ap.add_argument("--save", type=Path, help="write the figure instead of showing it")
    args = ap.parse_args(argv)
    import matplotlib

    if args.save:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = np.load(args.dir / "timeseries.npz")
    s = json.loads((args.dir / "summary.json").read_text())
    t = d["time"]
    t0, t1 = s["metrics_window"]
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 8))
    ax[0].plot(t, d["accel"], lw=0.7)
    ax[0].axvspan(t0, t1, color="0.9", zorder=-1)
    ax[0].set_ylabel("carbody lateral acc. [m/s²]")
    ax[0].set_title(
        f"{s['lateral_layout']} / {s['longitudinal_layout']} on {s['track']} at "
        f"{s['speed']:.1f} m/s — RMS {s['rms_lateral_accel_cog']:.4f} m/s² "
        f"(shaded window)"
    )
    for i, name in enumerate(("y1", "y2")):
        ax[1].plot(t, 1e3 * d["y"][:, i], lw=0.8, label=name)
    ax[1].plot(t, 1e3 * d["yc"], lw=0.8, label="yc")
    ax[1].set_ylabel("lateral displacement [mm]")
    ax[1].legend(loc="upper right")
    for i, name in enumerate(("front left", "front right", "rear left", "rear right")):
        ax[2].plot(t, d["tgamma"][:, i], lw=0.8, label=name)
    ax[2].set_ylabel("Tγ [N]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(loc="upper right")
    fig.tight_layout()
    if args.save:
        fig.savefig(args.save, dpi=120)
    else:
        plt.show()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
