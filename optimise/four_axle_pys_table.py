"""Study 3's table from ``railmj optimise`` output: layout, element values, PYS.

    python optimise/four_axle_pys_table.py out/study3 [--json table.json]

Reads ``summary.json`` of ``optimise/four_axle_pys.toml`` and prints a Markdown table,
one row per search: the layout reached (a generic network names the layout it
collapsed to), the tuned element values, kbx, the primary yaw stiffness per wheelset
``PYS = 2 a² (kbx + Ksx)`` [MN m/rad] and its share of the default vehicle's, the
binding constraint (least margin) and whether the design is stable up to the
assessment's speed (critical speed per conicity).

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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="output folder of railmj optimise")
    ap.add_argument("--json", type=Path, help="also write the table as JSON")
    args = ap.parse_args(argv)
    table = rows(args.out)
    print(markdown(table))
    if args.json:
        args.json.write_text(json.dumps(table, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
