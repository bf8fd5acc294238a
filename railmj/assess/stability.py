"""The stability check at the highest sweep speed: the sliding RMS of each
wheelset's sum of guiding forces, band-passed around the hunting frequency."""

from __future__ import annotations

from collections.abc import Mapping

from railmj.assess import acceptance as acc
from railmj.assess.checks import f32
from railmj.assess.names import stability_arrays
from railmj.assess.runner import Runner, check_row


def _hunting_mode(params: Mapping, V: float, data_dir) -> dict | None:
    """The least damped mode of the linearised vehicle at ``V`` whose participation in
    the wheelsets' lateral and yaw coordinates is at least 30 % (hunting), or None."""
    from railmj.analysis.linear import linearise, vehicle_at

    veh = vehicle_at(params, V, data_dir=data_dir)
    ws_coords = {j for ws in veh.wheelsets for k, j in ws.body.joints.items() if k in ("y", "psi")}
    best = None
    for mo in linearise(veh, outputs=[]).modes():
        if mo.eigenvalue.imag <= 0:
            continue
        share = sum(v for k, v in mo.participation.items() if k in ws_coords)
        if share >= 0.3 and (best is None or mo.damping_ratio < best[0].damping_ratio):
            best = (mo, share)
    if best is None:
        return None
    mo, share = best
    return {
        "frequency": float(mo.frequency),
        "damping_ratio": float(mo.damping_ratio),
        "label": mo.label,
        "wheelset_share": float(share),
    }


def run_stability(runner: Runner, r, m, V: float) -> dict:
    """Sliding RMS of each wheelset's ΣY at the highest sweep speed."""
    plan = runner.plan
    st = plan.settings["stability"]
    mode = _hunting_mode(plan.params, V, plan.data_dir)
    t = r.time[m]
    lead = plan.wheelsets[0]["name"]
    f_psd = acc.dominant_frequency(
        r.signals[f"sumY@{lead}"][m],
        1.0 / r.timestep,
        1.0,
        20.0,
        segment=min(runner.opt["psd_segment"], (t[-1] - t[0]) / 4.0),
    )
    if mode is not None and mode["frequency"] > 1.0:
        f0, f0_source = mode["frequency"], f"linearised vehicle's hunting mode ({mode['label']})"
    else:
        f0, f0_source = f_psd, f"PSD peak of wheelset {lead}'s sum of guiding forces (1-20 Hz)"
    hw = min(float(st["half_width"]), 0.8 * f0)
    out = {
        "speed": V,
        "min_windows": st["min_windows"],
        "f0": f0,
        "f0_source": f0_source,
        "f0_psd_peak": f_psd,
        "hunting_mode": mode,
        "half_width": hw,
        "wheelsets": {},
        "units": {
            "f0": "Hz",
            "half_width": "Hz",
            "max": "N",
            "limit": "N",
            "s": "m",
            "windows": "100 m windows every 10 m",
        },
    }
    for ws in plan.wheelsets:
        name = ws["name"]
        s = r.track_s[m] + ws["station"]
        res = acc.stability_check(
            s, r.signals[f"sumY@{name}"][m], t, f0, plan.axle_loads[name], half_width=hw
        )
        s_name, rms_name = stability_arrays(name)
        runner.arrays[s_name] = f32(res["s"])
        runner.arrays[rms_name] = f32(res["values"])
        out["wheelsets"][name] = {
            **{k: res[k] for k in ("max", "s_at_max", "limit", "ratio", "passed")},
            "windows": int(res["s"].size),
        }
        runner.checks.append(
            check_row(
                "stability",
                f"sliding RMS of ΣY, wheelset {name}",
                res["max"],
                "N",
                res["limit"],
                where=f"{V:g} m/s, s = {res['s_at_max']:.0f} m, f0 = {f0:.2f} Hz",
                count=res["s"].size,
                count_of="windows",
                min_count=st["min_windows"],
                fail_is_final=True,  # more track can only raise the largest window's RMS
            )
        )
    return out
