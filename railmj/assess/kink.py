"""The kink case: the track-shift force and Y/Q across a lateral kink in a steady
curve."""

from __future__ import annotations

from railmj.assess import acceptance as acc
from railmj.assess.checks import (
    force_check_names,
    force_rows,
    force_summary,
    store_forces,
    wheel_force_checks,
)
from railmj.assess.runner import Runner
from railmj.assess.settings import QUICK, kink_steady_start


def run_kink(runner: Runner) -> dict:
    from railmj.track.geometry import cant_angle, cant_deficiency

    plan = runner.plan
    k = plan.settings["kink"]
    R, V = float(k["radius"]), float(k["speed"])
    cant = cant_angle(k["cant_height"])
    start, length = float(k["start"]), float(k["length"])
    steady_start = kink_steady_start(plan.span)
    if runner.quick:
        start = min(start, steady_start + QUICK["kink_into_curve"])
    curve = {
        "kind": "curve",
        "radius": R,
        "cant": cant,
        "straight_in": steady_start - 60.0,  # every wheelset starts on straight track
        "transition_in": 60.0,
        "steady": max(400.0, start + length + 50.0 - steady_start),
        "transition_out": 60.0,
        "straight_out": 30.0 + plan.span,
    }
    track = {
        "kind": "sum",
        "tracks": [
            curve,
            {"kind": "kink", "amplitude": -float(k["amplitude"]), "start": start, "length": length},
        ],
    }
    s_range = (start - 100.0, start + length + 15.0)
    duration = (s_range[1] + 1.0) / V  # the rear wheelset (at s = 0 at t = 0) passes it
    cfg = runner.config(track, V, duration, 0.5)
    nadal = acc.nadal_limit(plan.flange["value"], plan.mu)
    out = {
        "radius": R,
        "cant": cant,
        "cant_height": k["cant_height"],
        "speed": V,
        "cant_deficiency": cant_deficiency(V, R, cant),
        "amplitude": k["amplitude"],
        "direction": "outwards (to the right in the left-hand curve)",
        "start": start,
        "length": length,
        "assessed_range": list(s_range),
        "yq_limit": k["yq_limit"],
        "nadal_limit": nadal,
        "flange_angle": plan.flange,
        "mu": plan.mu,
        "axle_loads": plan.axle_loads,
        "units": {
            "radius": "m",
            "cant": "rad",
            "cant_height": "m",
            "speed": "m/s",
            "cant_deficiency": "m",
            "amplitude": "m",
            "start": "m",
            "length": "m",
            "assessed_range": "m (each wheelset's own position)",
            "sumY": "N",
            "axle_loads": "N",
        },
    }
    r, reason = runner.run("kink", cfg, V)
    if r is None:
        names = force_check_names(plan.wheelsets)
        runner.unstable_checks("kink", names, reason)
        out.update(status="unstable", reason=reason)
        return out
    res = wheel_force_checks(
        r,
        plan.wheelsets,
        plan.axle_loads,
        yq_limit=float(k["yq_limit"]),
        flange_angle_rad=plan.flange["value"],
        mu=plan.mu,
        s_range=s_range,
    )
    force_rows(runner, "kink", res, plan.wheelsets, f"R {R:g} m, {V:g} m/s", nadal)
    out["status"] = "ok"
    out.update(force_summary(res))
    out["arrays"] = store_forces(runner, "kink", res)
    return out
