"""Study 2's trade-off table, comfort gains and plot from ``railmj optimise`` output.

    python optimise/two_axle_tradeoff_plot.py out/study2 [--png tradeoff.png]

Reads ``summary.json`` of ``optimise/two_axle_tradeoff.toml`` and writes, next to it,

* ``tradeoff.csv``: one row per design (layout, longitudinal layout, creep, Kx [N/m],
  steady-curving T-gamma [N], tuned RMS lateral carbody acceleration [m/s²]);
* ``gains.json``: the comfort gain at equal T-gamma of each design family over the
  default family Ly1+Lx1 (same creep level), ``1 - RMS / RMS(Ly1+Lx1)``, and at the
  default Kx its spread over the job's recheck realisations (the same gain on each
  realisation no search saw: mean, sample std, min, max).

Equal T-gamma: the steady-curving T-gamma of a design depends only on its static
stiffnesses (Kx, Ky) and the creep level, so designs at the same Kx have the same
T-gamma; the script checks this (to ``TGAMMA_RTOL``) and compares them Kx by Kx.
It reports the gain at the default vehicle's Kx (1e6 N/m) and its range over the
sweep, and, on the trade-off front (the least RMS of a family over every Kx whose
T-gamma is at most a given value), the gain at the T-gamma of each Kx.

With ``--png`` (needs matplotlib, the ``[viz]`` extra) it plots T-gamma against RMS,
one curve per family, full and half creep side by side.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

from railmj.core.keys import (
    ENSEMBLE_VALUES,
    RECHECK_RMS,
    SEARCH_ASSESS,
    SEARCH_FEASIBLE,
    SEARCH_RECHECK,
    STUDY_SEARCHES,
    SUMMARY,
    TGAMMA_MEAN,
)

KX = "suspension.longitudinal.Kx"
CREEP = "contact.creep"
#: designs at equal Kx must have equal T-gamma to this relative tolerance. The curving
#: runs' residual transient is < 1e-5 for Lx1 designs (see the job file); a tuned HALL
#: bush relaxes with the time constant csx/ksx of its series spring and damper, up to
#: 1.7 s in study 2's designs, which leaves up to ~1e-3 of the transient in the window
#: (measured: 1.1e-3 for Ly6+Lx2 at Kx = 0.6 MN/m, half creep)
TGAMMA_RTOL = 5e-3
DEFAULT_KX = 1.0e6  # N/m, the default vehicle's


def load(out: Path) -> list[dict]:
    s = json.loads((out / SUMMARY).read_text())
    rows = []
    for r in s[STUDY_SEARCHES]:
        if not r[SEARCH_FEASIBLE] or "error" in r.get(SEARCH_ASSESS, {}).get(
            "curving", {"error": 1}
        ):
            rows.append({**_key(r), "tgamma": None, "rms": None})
            continue
        rows.append(
            {
                **_key(r),
                "tgamma": r[SEARCH_ASSESS]["curving"][TGAMMA_MEAN],
                "rms": r["rms"],
                "rms_realisations": r.get(SEARCH_RECHECK, {})
                .get(RECHECK_RMS, {})
                .get(ENSEMBLE_VALUES),
            }
        )
    return rows


def realisation_gains(rows: list[dict]) -> dict:
    """At the default Kx, each family's gain over Ly1+Lx1 on each recheck realisation
    (``1 - RMS / RMS(Ly1+Lx1)`` on the same realisation): mean, sample std, min, max."""
    import numpy as np

    at = {
        (r["creep"], r["layout"], r["longitudinal"]): r["rms_realisations"]
        for r in rows
        if r["Kx"] == DEFAULT_KX and r.get("rms_realisations")
    }
    out = {}
    for (creep, ly, lx), v in sorted(at.items()):
        ref = at.get((creep, "Ly1", "Lx1"))
        if (ly, lx) == ("Ly1", "Lx1") or ref is None:
            continue
        g = 1.0 - np.asarray(v) / np.asarray(ref)
        out[f"{ly}+{lx} ({creep} creep)"] = {
            "mean": float(g.mean()),
            "std": float(g.std(ddof=1)),
            "min": float(g.min()),
            "max": float(g.max()),
        }
    return out


def _key(r: dict) -> dict:
    ly, lx = r["group"].split("+")
    return {"layout": ly, "longitudinal": lx, "creep": r["sweep"][CREEP], "Kx": r["sweep"][KX]}


def families(rows: list[dict]) -> dict:
    """``{(creep, layout, longitudinal): [(Kx, tgamma, rms), ...] sorted by Kx}``."""
    fam: dict = {}
    for r in rows:
        if r["rms"] is None:
            continue
        fam.setdefault((r["creep"], r["layout"], r["longitudinal"]), []).append(
            (r["Kx"], r["tgamma"], r["rms"])
        )
    return {k: sorted(v) for k, v in fam.items()}


def front(curve: list[tuple]) -> list[tuple]:
    """The trade-off front of a family: at each T-gamma of the curve, the least RMS
    over the designs whose T-gamma is at most that."""
    pts = sorted(curve, key=lambda p: p[1])
    out, best = [], float("inf")
    for kx, tg, rms in pts:
        best = min(best, rms)
        out.append((kx, tg, best))
    return out


def gains(fam: dict) -> dict:
    out: dict = {}
    for (creep, ly, lx), curve in sorted(fam.items()):
        base = dict((kx, (tg, rms)) for kx, tg, rms in fam.get((creep, "Ly1", "Lx1"), []))
        if (ly, lx) == ("Ly1", "Lx1") or not base:
            continue
        per_kx = {}
        for kx, tg, rms in curve:
            if kx not in base:
                continue
            tg0, rms0 = base[kx]
            if abs(tg / tg0 - 1) > TGAMMA_RTOL:
                raise SystemExit(
                    f"{ly}+{lx} at Kx = {kx:g} N/m ({creep} creep): T-gamma {tg:.6g} N differs "
                    f"from Ly1+Lx1's {tg0:.6g} N by more than {TGAMMA_RTOL:g}"
                )
            per_kx[kx] = 1.0 - rms / rms0
        fr = {kx: rms for kx, _, rms in front(curve)}
        fr0 = {kx: rms for kx, _, rms in front(fam[(creep, "Ly1", "Lx1")])}
        on_front = {kx: 1.0 - fr[kx] / fr0[kx] for kx in fr if kx in fr0}
        vals = list(per_kx.values())
        out[f"{ly}+{lx} ({creep} creep)"] = {
            "gain_at_default_kx": per_kx.get(DEFAULT_KX),
            "gain_min": min(vals) if vals else None,
            "gain_max": max(vals) if vals else None,
            "gain_per_kx": {f"{k:g}": v for k, v in per_kx.items()},
            "gain_on_front_per_kx": {f"{k:g}": v for k, v in on_front.items()},
        }
    return out


def all_gains(rows: list[dict]) -> dict:
    """:func:`gains` of the families, each with its spread over the recheck's
    realisations at the default Kx (:func:`realisation_gains`)."""
    g = gains(families(rows))
    for name, v in realisation_gains(rows).items():
        g.setdefault(name, {})["gain_at_default_kx_realisations"] = v
    return g


#: the docs' table: its rows (family, label) in order
TABLE_ROWS = [
    ("Ly1+Lx2", "Ly1 + HALL bush (Lx2)"),
    ("Ly2+Lx1", "Ly2"),
    ("Ly4+Lx1", "Ly4"),
    ("Ly5+Lx1", "Ly5"),
    ("Ly6+Lx1", "Ly6"),
    ("Ly6+Lx2", "Ly6 + HALL bush"),
    ("Ly3+Lx1", "Ly3"),
]


def _pct(v: float) -> str:
    return f"{v * 100:.1f}".replace("-", "\u2212") + " %"


def markdown(g: dict) -> str:
    """docs/studies.md's gain table: per family and creep level the gain at the default
    Kx, its range over the sweep and its spread over the recheck's realisations."""
    head = ["design"]
    for creep in ("full", "half"):
        head += [
            f"{creep} creep, Kx = 1 MN/m",
            "over the sweep",
            "on 10 other realisations, mean ± std (min – max)",
        ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for fam, label in TABLE_ROWS:
        cells = [label]
        for creep in ("full", "half"):
            v = g.get(f"{fam} ({creep} creep)")
            if v is None or v.get("gain_at_default_kx") is None:
                cells += ["—", "—", "—"]
                continue
            sp = v.get("gain_at_default_kx_realisations")
            cells += [
                _pct(v["gain_at_default_kx"]),
                f"{_pct(v['gain_min'])[:-2]} – {_pct(v['gain_max'])}",
                f"{_pct(sp['mean'])[:-2]} ± {sp['std'] * 100:.1f} ({_pct(sp['min'])[:-2]} – "
                f"{_pct(sp['max'])})"
                if sp
                else "—",
            ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(fam: dict, png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    colours = dict(zip([f"Ly{i}" for i in range(1, 7)], plt.cm.tab10.colors, strict=False))
    for ax, creep in zip(axes, ("full", "half"), strict=True):
        for (c, ly, lx), curve in sorted(fam.items()):
            if c != creep:
                continue
            tg = [p[1] for p in curve]
            rms = [p[2] for p in curve]
            ax.plot(
                tg,
                rms,
                "-o" if lx == "Lx1" else "--s",
                ms=3,
                lw=1.2,
                color=colours[ly],
                label=f"{ly} + {lx}",
            )
        ax.set_xscale("log")
        ax.set_xlabel("steady-curving Tγ, mean of 4 wheels [N]  (R 1000 m, 31 m/s)")
        ax.set_title(f"{creep} creep")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("tuned RMS lateral carbody acc. [m/s²]  (31 m/s)")
    axes[1].legend(fontsize=7, ncol=2, loc="upper right")
    fig.suptitle("Two-axle vehicle: Tγ against ride as Kx goes 0.5–4.5 MN/m", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=90)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="output folder of railmj optimise")
    ap.add_argument("--png", type=Path, help="write the trade-off plot here")
    args = ap.parse_args(argv)
    rows = load(args.out)
    with (args.out / "tradeoff.csv").open("w", newline="") as f:
        w = csv.DictWriter(
            f,
            fieldnames=["layout", "longitudinal", "creep", "Kx", "tgamma", "rms"],
            extrasaction="ignore",
        )
        w.writeheader()
        w.writerows(rows)
    fam = families(rows)
    g = all_gains(rows)
    (args.out / "gains.json").write_text(json.dumps(g, indent=2))
    for name, v in g.items():
        at = v["gain_at_default_kx"]
        sp = v.get("gain_at_default_kx_realisations")
        on = (
            f"   on other realisations {sp['mean'] * 100:.1f} ± {sp['std'] * 100:.1f} % "
            f"({sp['min'] * 100:.1f} .. {sp['max'] * 100:.1f} %)"
            if sp
            else ""
        )
        print(
            f"{name:24s} gain at Kx 1e6: {at * 100 if at is not None else float('nan'):6.1f} %"
            f"   over the sweep {v['gain_min'] * 100:6.1f} .. {v['gain_max'] * 100:6.1f} %{on}"
        )
    print()
    print(markdown(g))
    if args.png:
        plot(fam, args.png)
        print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
