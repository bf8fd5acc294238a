"""Study 3's table from ``railmj optimise`` output: layout, element values, PYS.

    python optimise/four_axle_pys_table.py out/study3 [--json table.json] [--realisation]

Reads ``summary.json`` of ``optimise/four_axle_pys.toml`` and prints a Markdown table,
one row per search: the layout reached (a generic network names the layout it
collapsed to), the tuned element values, kbx, the primary yaw stiffness per wheelset
``PYS = 2 a² (kbx + Ksx)`` [MN m/rad] and its share of the default vehicle's, the
binding constraint (least margin) and whether the design is stable up to the
assessment's speed (critical speed per conicity). A second table gives each figure's
spread: the PYS each run of a restarted search reached (its starts) and the layouts
they collapsed to, and the best design on the recheck's realisations (feasible on k of
n, its binding constraint's margin as mean ± std and min..max, and on the PSD).

``a`` (the bushes' lateral semi-spacing) and ``Ksx`` (the coil springs' longitudinal
shear) come from each design's own vehicle table, so the script follows the vehicle
data file rather than repeating its numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from railmj.core.keys import (
    JOB,
    SEARCH_ASSESS,
    SEARCH_BINDING,
    SEARCH_COLLAPSED_LAYOUT,
    SEARCH_EVALUATIONS,
    SEARCH_FEASIBLE,
    SEARCH_NAME,
    SEARCH_PARAMETERS,
    SEARCH_RECHECK,
    SEARCH_STARTS,
    SEARCH_STOP,
    SEARCH_VEHICLE_CONFIG,
    STUDY_REFERENCE_ASSESS,
    STUDY_SEARCHES,
    SUMMARY,
)

KBX = "suspension.primary_longitudinal.kbx"


def pys(vehicle: dict) -> float:
    """Primary yaw stiffness per wheelset [N m/rad] of a resolved vehicle table."""
    a = float(vehicle["geometry"]["bush_semi_spacing"])
    kbx = float(vehicle["suspension"]["primary_longitudinal"]["kbx"])
    ksx = float(vehicle["suspension"]["primary_shear_longitudinal"]["k"])
    return 2.0 * a**2 * (kbx + ksx)


def _vehicle(config: dict) -> dict:
    from railmj.sim.runconfig import resolve_config

    return resolve_config(config).vehicle


def _with_kbx(vehicle: dict, kbx: float) -> dict:
    """A vehicle table with another kbx [N/m]."""
    sus = {**vehicle["suspension"]}
    sus["primary_longitudinal"] = {**sus["primary_longitudinal"], "kbx": kbx}
    return {**vehicle, "suspension": sus}


def _fmt(path: str, v: dict) -> str:
    name = path.rsplit(".", 1)[-1]
    val = v["value"]
    if val in (0.0, float("inf")):
        return f"{name} = {val:g}"
    return f"{name} = {val:.3g} {v['unit']}"


def rows(out: Path) -> list[dict]:
    from railmj.core.tables import load_toml

    s = json.loads((out / SUMMARY).read_text())
    job = load_toml(out / JOB)
    default = pys(_vehicle(job["base"]))  # the base vehicle's
    table = []
    for r in s[STUDY_SEARCHES]:
        row = {
            "search": r[SEARCH_NAME],
            "feasible": r[SEARCH_FEASIBLE],
            "evaluations": r[SEARCH_EVALUATIONS],
        }
        row["stop"] = ", ".join(f"{k}" for k in r[SEARCH_STOP])
        if r[SEARCH_FEASIBLE]:
            veh = _vehicle(load_toml(out / r[SEARCH_VEHICLE_CONFIG]))
            p = pys(veh)
            row.update(
                layout=r.get(SEARCH_COLLAPSED_LAYOUT)
                or veh["suspension"]["primary_lateral"]["layout"],
                elements=", ".join(_fmt(k, v) for k, v in r[SEARCH_PARAMETERS].items() if k != KBX),
                kbx=r[SEARCH_PARAMETERS][KBX]["value"],
                pys=p,
                pys_percent=100.0 * p / default,
                binding=r.get(SEARCH_BINDING, {}).get("name"),
                binding_margin=r.get(SEARCH_BINDING, {}).get("margin"),
            )
            starts = r.get(SEARCH_STARTS)
            if starts:
                # each run's best kbx in the design's vehicle: its PYS
                row["starts_pys_percent"] = [
                    None if k is None else 100.0 * pys(_with_kbx(veh, k)) / default
                    for k in starts["best"]
                ]
                row["starts_layouts"] = starts["layouts"]
            if SEARCH_RECHECK in r:
                row["recheck"] = r[SEARCH_RECHECK]
            st = r.get(SEARCH_ASSESS, {}).get("stability", {})
            if "conicities" in st:
                row["stable"] = st["stable"]
                row["critical_speeds"] = {
                    lam: c["critical_speed"] for lam, c in st["conicities"].items()
                }
        table.append(row)
    ref = s.get(STUDY_REFERENCE_ASSESS, {}).get("stability", {})
    base = _vehicle(job["base"])
    lat = base["suspension"]["primary_lateral"]
    return [
        {
            "search": "default vehicle",
            "feasible": True,
            "layout": lat["layout"],
            "elements": ", ".join(f"{k} = {v:.3g}" for k, v in lat.items() if k != "layout"),
            "kbx": float(base["suspension"]["primary_longitudinal"]["kbx"]),
            "pys": default,
            "pys_percent": 100.0,
            "stable": ref.get("stable"),
            "critical_speeds": {
                lam: c["critical_speed"] for lam, c in ref.get("conicities", {}).items()
            },
        },
        *table,
    ]


def markdown(table: list[dict]) -> str:
    lines = [
        "| search | layout reached | tuned elements | kbx [MN/m] | PYS [MN m/rad] | "
        "PYS vs default | binding constraint (least margin) | critical speed λ 0.1/0.3/0.5 [m/s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in table:
        if not r[SEARCH_FEASIBLE]:
            lines.append(f"| {r['search']} | no feasible design | | | | | | |")
            continue
        crit = "/".join(
            "> v_max" if v is None else f"{v:.1f}" for v in r.get("critical_speeds", {}).values()
        )
        kbx = "" if r.get("kbx") is None else f"{r['kbx'] / 1e6:.3f}"
        binding = r.get("binding") or "—"
        if r.get("binding_margin") is not None:
            binding += f" (margin {r['binding_margin']:.2g})"
        lines.append(
            f"| {r['search']} | {r['layout']} | {r['elements']} | {kbx} | "
            f"{r['pys'] / 1e6:.2f} | {r['pys_percent']:.1f} % | {binding} | "
            f"{crit} |"
        )
    return "\n".join(lines)


def _pm(sp: dict) -> str:
    return f"{sp['mean']:.2g} ± {sp['std']:.2g} ({sp['min']:.2g} .. {sp['max']:.2g})"


def spread_markdown(table: list[dict]) -> str:
    """The spread of each search's figures: over its starts and over the recheck's
    realisations (searches without a feasible design left out)."""
    lines = [
        "| search | PYS vs default, each run | layouts the runs reached | feasible on "
        "other realisations | binding constraint's margin on them, mean ± std (min .. max) | "
        "margin on the long track | least margin on them (min) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in table:
        rc = r.get("recheck")
        if not r[SEARCH_FEASIBLE] or rc is None:
            continue
        runs = r.get("starts_pys_percent")
        runs_text = ", ".join("—" if v is None else f"{v:.1f} %" for v in runs) if runs else "1 run"
        lays = "; ".join("—" if v is None else str(v) for v in r.get("starts_layouts", [])) or "—"
        if "error" in rc:
            lines.append(f"| {r['search']} | {runs_text} | {lays} | {rc['error']} | | | |")
            continue
        f, b, least = rc["feasible_on"], rc["binding_margin"], rc["least_margin"]
        seeds = rc["seeds"]
        lines.append(
            f"| {r['search']} | {runs_text} | {lays} | {f['feasible']} of {f['realisations']} "
            f"(seeds {seeds[0]}–{seeds[-1]}); {rc['long']}: {'yes' if f['long'] else 'no'} | "
            f"{_pm(b)} | {b['long']:.2g} | {least['min']:.2g} |"
        )
    return "\n".join(lines)


def realisation_check(out: Path) -> str:
    """A cross-check of a study run on the PSD: each best design (and the reference)
    evaluated again as the searches evaluate a candidate, with the ride on the track's
    one realisation (seed and length of the job's track) instead of the PSD: its least
    margin, binding constraint and feasibility there (one candidate's cost each)."""
    from railmj.core.tables import load_toml
    from railmj.optimise import evaluate, load_job
    from railmj.optimise.outputs import _constraint_table
    from railmj.optimise.search import _n_constraints, _reference

    src = load_toml(out / JOB)
    src["base"]["ride"] = {"measure": "realisation"}
    job = load_job(src)
    reference = _reference(job, None)
    s = json.loads((out / SUMMARY).read_text())
    lines = [
        "| search | least margin on the realisation | its constraint | feasible there |",
        "|---|---|---|---|",
    ]
    for r in s[STUDY_SEARCHES]:
        if not r[SEARCH_FEASIBLE]:
            continue
        design = load_toml(out / r[SEARCH_VEHICLE_CONFIG])
        design.pop("ride", None)  # the run's default: the realisation, as the reference's
        task = {
            "config": design,
            "x": [],
            "objective": job.objective,
            "method": job.method,
            "constraints": job.constraints,
            "reference": reference,
            "n_constraints": _n_constraints(job, reference),
        }
        res = evaluate(task)
        if "constraints" not in res or not res["constraints"]:
            lines.append(f"| {r[SEARCH_NAME]} | {res['reason']} | | no |")
            continue
        least = min(_constraint_table(job, res["constraints"]), key=lambda c: c["margin"])
        lines.append(
            f"| {r[SEARCH_NAME]} | {least['margin']:.2g} | {least['name']} | "
            f"{'yes' if res['feasible'] else 'no'} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="output folder of railmj optimise")
    ap.add_argument("--json", type=Path, help="also write the table as JSON")
    ap.add_argument(
        "--realisation",
        action="store_true",
        help="also evaluate each best design on the track's one realisation (a cross-check "
        "of a study run on the PSD; a candidate's cost per design)",
    )
    args = ap.parse_args(argv)
    table = rows(args.out)
    print(markdown(table))
    spread = spread_markdown(table)
    if spread.count("\n") > 1:
        print()
        print(spread)
    if args.realisation:
        print()
        print(realisation_check(args.out))
    if args.json:
        args.json.write_text(json.dumps(table, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
