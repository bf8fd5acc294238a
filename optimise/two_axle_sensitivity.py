"""Study 2's comfort gains under other HALL-bush ranges, tracks and CMA-ES seeds.

    python optimise/two_axle_sensitivity.py [DIR]

Reads ``DIR/<variant>/summary.json`` and ``DIR/<variant>/job.toml`` (the output
folders of ``railmj optimise optimise/two_axle_sensitivity[_<variant>].toml``; default
DIR: the committed runs, ``optimise/results/study2_sensitivity``) and prints the table
of ``docs/studies.md`` ("Study 2: what the gains depend on"), one row per track variant,
HALL-bush range set and CMA-ES seed: the default vehicle's tuned RMS and the comfort
gains at equal Kx, ``1 - RMS / RMS(Ly1+Lx1)`` (Ly1+Lx1 of the same track and seed), of
the HALL bush (Ly1+Lx2) and of Ly6 (Ly6+Lx1) at the default Kx and at 0.5 MN/m, and
the HALL bush's tuned ksx and csx (or Ly6's inerters) at the default Kx (``*``: at a
bound of its range).

Search names: ``Ly1+Lx2 mid`` / ``narrow`` / ``csx`` are the HALL bush with narrower
ranges, ``Ly6+Lx1 inerter`` Ly6 with narrower inerter ranges, ``<search> seed N`` the
search from CMA-ES seed N (default 1).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from two_axle_tradeoff_plot import DEFAULT_KX, KX

from railmj.core.keys import (
    JOB,
    SEARCH_FEASIBLE,
    SEARCH_NAME,
    SEARCH_PARAMETERS,
    STUDY_SEARCHES,
    SUMMARY,
)
from railmj.core.tables import load_toml

DATA = Path(__file__).resolve().parent / "results" / "study2_sensitivity"
SOFT_KX = 0.5e6  # N/m
#: the variants' folders (job optimise/two_axle_sensitivity_<folder>.toml, "study" the
#: job without a suffix) and what their ride track and measure is, in table order
VARIANTS = {
    "study": "random, seed 1, realisation (study 2)",
    "seed2": "random, seed 2, realisation",
    "seed3": "random, seed 3, realisation",
    "psd": "random, PSD (expected RMS)",
    "erri_low": "ERRI low, seed 1, realisation",
    "erri_low_psd": "ERRI low, PSD (expected RMS)",
    "half_creep": "random, seed 1, realisation, half creep",
}
#: the range sets: search-name suffix -> label in the table (all but "inerter" are the
#: HALL bush's: Ly1+Lx2 searches; "inerter" is Ly6's: a Ly6+Lx1 search)
RANGES = {
    "": "shipped",  # ksx 0.1-100 MN/m, csx 1-1000 kN s/m; Ly6's b, bp 1-20 000 kg
    "mid": "½ decade in",  # ksx 0.316-31.6 MN/m, csx 3.16-316 kN s/m
    "narrow": "1 decade in",  # ksx 1-10 MN/m, csx 10-100 kN s/m
    "csx": "csx ≤ 100 kN s/m",  # ksx 0.1-100 MN/m, csx 1-100 kN s/m
    "inerter": "Ly6's b, bp ≤ 2 t",  # 1-2000 kg
}
#: a tuned value within this relative distance of a bound is "at the bound"
AT_BOUND = 1e-2
HALL = "Ly1+Lx2"
BASE = "Ly1+Lx1"
LY6 = "Ly6+Lx1"


def parse_group(group: str) -> tuple[str, str, int]:
    """``"Ly1+Lx2 narrow seed 2"`` -> ``("Ly1+Lx2", "narrow", 2)``."""
    words = group.split()
    seed = 1
    if len(words) >= 3 and words[-2] == "seed":
        seed = int(words[-1])
        words = words[:-2]
    return words[0], " ".join(words[1:]), seed


def load_variant(folder: Path) -> dict:
    """``{(search, ranges, seed, Kx): (rms, {parameter: (value, min, max)})}``."""
    summary = json.loads((folder / SUMMARY).read_text())
    bounds = {
        s["name"]: {p: (v["min"], v["max"]) for p, v in s["parameters"].items()}
        for s in load_toml(folder / JOB, "job file")["search"]
    }
    out = {}
    for r in summary[STUDY_SEARCHES]:
        if not r[SEARCH_FEASIBLE]:
            raise SystemExit(f"{folder}: search {r[SEARCH_NAME]!r} found no feasible design")
        search, ranges, seed = parse_group(r["group"])
        lim = bounds[r["group"]]
        params = {
            p.removeprefix("suspension."): v["value"] for p, v in r[SEARCH_PARAMETERS].items()
        }
        out[(search, ranges, seed, r["sweep"][KX])] = (
            r["rms"],
            {p: (v, *lim[p]) for p, v in params.items()},
        )
    return out


def gain(rms: float, rms_base: float) -> float:
    return 1.0 - rms / rms_base


def _value(v: float, lo: float, hi: float, scale: float, unit: str) -> str:
    mark = "*" if min(abs(math.log(v / lo)), abs(math.log(v / hi))) < AT_BOUND else ""
    x = v / scale
    return f"{x:.0f}{mark} {unit}" if x >= 1000 else f"{x:.3g}{mark} {unit}"


def _tuned(d: dict, ranges: str, seed: int) -> str:
    """The tuned values at the default Kx of the elements the row's ranges are about."""
    if (HALL, ranges, seed, DEFAULT_KX) in d:
        p = d[(HALL, ranges, seed, DEFAULT_KX)][1]
        return (
            _value(*p["longitudinal.ksx"], 1e6, "MN/m")
            + ", "
            + _value(*p["longitudinal.csx"], 1e3, "kN s/m")
        )
    p = d[(LY6, ranges, seed, DEFAULT_KX)][1]
    return f"Ly6 b, bp: {_value(*p['lateral.b'], 1.0, 'kg')}, {_value(*p['lateral.bp'], 1.0, 'kg')}"


def rows(data_dir: Path) -> list[list[str]]:
    table = []
    for variant, track in VARIANTS.items():
        folder = data_dir / variant
        if not (folder / SUMMARY).exists():
            continue
        d = load_variant(folder)
        keys = {(ranges, seed) for s, ranges, seed, _ in d if s in (HALL, LY6)}
        for ranges, seed in sorted(keys, key=lambda k: (k[1], list(RANGES).index(k[0]))):
            cells = [track, RANGES[ranges], str(seed), f"{d[(BASE, '', seed, DEFAULT_KX)][0]:.4g}"]
            for kx in (DEFAULT_KX, SOFT_KX):
                base = d.get((BASE, "", seed, kx))
                for search in (HALL, LY6):
                    r = d.get((search, ranges, seed, kx))
                    ok = r is not None and base is not None
                    cells.append(f"{100 * gain(r[0], base[0]):.1f} %" if ok else "–")
            cells.append(_tuned(d, ranges, seed))
            table.append(cells)
    return table


HEADER = [
    "ride track, measure",
    "ranges",
    "CMA-ES seed",
    "RMS Ly1+Lx1, 1 MN/m [m/s²]",
    "HALL bush, 1 MN/m",
    "Ly6, 1 MN/m",
    "HALL bush, 0.5 MN/m",
    "Ly6, 0.5 MN/m",
    "tuned at 1 MN/m (* at a bound)",
]


def markdown(table: list[list[str]]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in table]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "dir", type=Path, nargs="?", default=DATA, help="folder of the variants' outputs"
    )
    args = ap.parse_args(argv)
    table = rows(args.dir)
    if not table:
        raise SystemExit(f"{args.dir}: no variant's {SUMMARY} found (folders {list(VARIANTS)})")
    print(markdown(table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
