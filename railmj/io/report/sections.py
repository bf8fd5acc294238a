"""The sections of an assessment's page, one per case: their tables and figures, read
from ``assessment.json`` and the arrays of ``assessment.npz``."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from railmj.assess.names import (
    CURVE_TRANSITION,
    FRIENDLINESS_RADIUS,
    KINK,
    LINEAR_STABILITY,
    PEAK_COUNTING,
    PEAK_LEVELS,
    RCF_DAMAGE_MEAN,
    RCF_DAMAGE_MEAN_CHANGE,
    RIDE,
    RIDE_SPEED,
    RMS_LATERAL_ACCEL_LINEAR,
    STABILITY,
    STABILITY_SWEEP_SPEED,
    STABILITY_SWEEP_ZETA,
    SUMY_EXPECTED,
    SUMY_TOTAL,
    TGAMMA_MEAN_CHANGE,
    TRACK_FRIENDLINESS,
    curve_force_array,
    curve_position_array,
    friendliness_arrays,
    peak_arrays,
    psd_arrays,
    ride_array,
    spectrogram_arrays,
    stability_arrays,
)
from railmj.core.keys import (
    RMS_LATERAL_ACCEL,
    RMS_LATERAL_ACCEL_WD,
    RMS_VERTICAL_ACCEL,
    RMS_VERTICAL_ACCEL_WB,
    TGAMMA_MEAN,
)
from railmj.io.report.page import Page, esc, finish_figure, new_fig, num, safe_name, verdict_html


def _unstable_note(page: Page, part: Mapping) -> bool:
    if part.get("status") == "unstable":
        page.p(f'<span class="unstable">Unstable</span>: {esc(part.get("reason"))}')
        return True
    return False


def ride_section(page: Page, a: Mapping, z: Mapping, Figure) -> None:
    ride = a.get(RIDE)
    if not ride:
        return
    page.h("Ride against speed")
    page.p(esc(ride.get("method", "")))
    rows = []
    for r in ride["rows"]:
        if r["status"] != "ok":
            rows.append(
                [
                    num(r["speed"], "m/s"),
                    '<span class="unstable">unstable</span>',
                    "–",
                    "–",
                    "–",
                    "–",
                    num(r.get("least_damping_ratio")),
                    esc(r.get("reason", "")),
                ]
            )
            continue
        rows.append(
            [
                num(r["speed"], "m/s"),
                num(r[RMS_LATERAL_ACCEL]),
                num(r[RMS_LATERAL_ACCEL_WD]),
                num(r[RMS_VERTICAL_ACCEL]),
                num(r[RMS_VERTICAL_ACCEL_WB]),
                num(r.get(RMS_LATERAL_ACCEL_LINEAR)),
                num(r.get("least_damping_ratio")),
                esc(r.get("least_damped_mode", "")),
            ]
        )
    page.table(
        [
            "speed",
            "RMS a_y [m/s²]",
            "RMS a_y Wd",
            "RMS a_z",
            "RMS a_z Wb",
            "RMS a_y, linearised",
            "least damping ratio (linear)",
            "mode / why",
        ],
        rows,
    )
    if RIDE_SPEED in z:
        fig, ax = new_fig(Figure)
        V = z[RIDE_SPEED]
        for key, label, style in (
            (ride_array(RMS_LATERAL_ACCEL), "lateral", "o-"),
            (ride_array(RMS_LATERAL_ACCEL_WD), "lateral, Wd", "s--"),
            (ride_array(RMS_VERTICAL_ACCEL), "vertical", "^-"),
            (ride_array(RMS_VERTICAL_ACCEL_WB), "vertical, Wb", "v--"),
            (ride_array(RMS_LATERAL_ACCEL_LINEAR), "lateral, linearised vehicle", "x:"),
        ):
            if key in z and np.any(np.isfinite(z[key])):
                ax.plot(V, z[key], style, label=label, ms=4)
        bad = [r["speed"] for r in ride["rows"] if r["status"] != "ok"]
        if bad:
            ax.plot(bad, np.zeros(len(bad)), "rx", ms=9, label="unstable: no result")
        finish_figure(
            page,
            ("ride_rms", fig, ax),
            "speed [m/s]",
            "RMS floor acceleration [m/s²]",
            "RMS floor acceleration (mean over the ride points) against speed",
            legend_size=8,
        )
    pts = a.get("vehicle", {}).get("ride_points") or []
    if pts:
        p0 = pts[0]
        fig, ax = new_fig(Figure)
        n = 0
        for r in ride["rows"]:
            f_name, p_name = psd_arrays(f"a_y@{p0}", r["speed"])
            if f_name in z:
                f, P = z[f_name], z[p_name]
                sel = f > 0
                ax.loglog(f[sel], P[sel], label=f"{r['speed']:g} m/s", lw=1)
                n += 1
        if n:
            ax.set_xlabel("frequency [Hz]")
            ax.set_ylabel("PSD of a_y [(m/s²)²/Hz]")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7, ncol=2)
            page.figure("psd", fig, f"PSD of the lateral acceleration at {p0}")
    for key, sp in (ride.get("spectrograms") or {}).items():
        f_name, t_name, s_name = spectrogram_arrays(key)
        if s_name not in z:
            continue
        f, t, S = z[f_name], z[t_name], z[s_name]
        fig, ax = new_fig(Figure, 7.5, 3.6)
        with np.errstate(divide="ignore"):
            level = 10.0 * np.log10(np.maximum(S, 1e-30))
        finite = level[np.isfinite(level)]
        vmax = float(finite.max()) if finite.size else 0.0
        mesh = ax.pcolormesh(t, f, level, shading="auto", vmin=vmax - 50.0, vmax=vmax)
        fig.colorbar(mesh, ax=ax, label="dB re 1 (m/s²)²/Hz")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("frequency [Hz]")
        page.figure(
            f"spectrogram_{safe_name(key)}",
            fig,
            f"Spectrogram of {sp.get('signal')} at {sp.get('speed'):g} m/s "
            f"({sp.get('segment'):g} s segments)",
        )


def peaks_section(page: Page, a: Mapping, z: Mapping, Figure) -> None:
    pk = a.get(PEAK_COUNTING)
    if not pk:
        return
    page.h("Peak counting")
    if _unstable_note(page, pk):
        return
    line = pk.get("line")
    page.p(
        f"Lateral acceleration peaks (one per half-wave, both directions) at "
        f"{num(pk.get('speed'), 'm/s')}, low-passed at {num(pk.get('lowpass_hz'), 'Hz')}, "
        f"dead band ±{num(pk.get('hysteresis_g'), 'g')}; acceptance line: "
        + (esc(pk.get("line_source")) if line else "none given")
        + "."
    )
    levels = z.get(PEAK_LEVELS)
    fig, ax = new_fig(Figure)
    drawn = False
    for p, d in pk.get("points", {}).items():
        key = peak_arrays(p)[0]
        if levels is not None and key in z:
            ax.semilogy(
                levels, np.maximum(z[key], 1e-3), "o-", ms=4, label=f"{p} ({d['n_peaks']} peaks)"
            )
            drawn = True
        if d.get("line"):
            page.raw(f"<h3>{esc(p)}</h3>")
            if d.get("sufficient") is False:
                page.p(
                    f"{d['n_peaks']} peaks, fewer than the minimum {pk.get('min_peaks')}: "
                    "the verdicts below are indicative, the check's is insufficient data."
                )
            page.table(
                ["level", "allowed above it", "found above it", "verdict"],
                [
                    [
                        num(r["level_g"], "g"),
                        num(r["max_percent"], "%"),
                        num(r["percent"], "%"),
                        verdict_html({"passed": r["passed"]}),
                    ]
                    for r in d["line"]
                ],
            )
    if line:
        lv = [p[0] for p in line]
        mp = [max(p[1], 1e-3) for p in line]
        ax.semilogy(lv, mp, "kv--", ms=6, label="acceptance line (largest % allowed)")
        drawn = True
    if drawn:
        ax.set_xlabel("level [g]")
        ax.set_ylabel("peaks above the level [%] (0 drawn at 0.001)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        page.figure("peaks", fig, "Distribution of the lateral acceleration peaks")


def _force_table(page: Page, part: Mapping) -> None:
    rows = []
    for name, d in (part.get("sumY") or {}).items():
        rows.append(
            [
                esc(f"ΣY wheelset {name}"),
                num(d["max"], "N"),
                num(d["limit"], "N"),
                num(d["ratio"]),
                num(d["s_at_max"], "m"),
                verdict_html({"passed": d["passed"]}),
            ]
        )
    for name, d in (part.get("yq") or {}).items():
        rows.append(
            [
                esc(f"Y/Q {name}"),
                num(d["max"]),
                num(d["limit"]),
                num(d["ratio"]),
                num(d["s_at_max"], "m"),
                verdict_html({"passed": d["passed"]}),
            ]
        )
    if rows:
        page.table(["quantity", "largest 2 m mean", "limit", "ratio", "at s", "verdict"], rows)


def curve_section(page: Page, a: Mapping, z: Mapping, Figure) -> None:
    c = a.get(CURVE_TRANSITION)
    if not c:
        return
    page.h("Curve transition")
    page.p(
        f"R = {num(c['radius'], 'm')}, cant {num(1e3 * c['cant_height'], 'mm')} "
        f"({num(c['cant'], 'rad')}), {num(c['speed'], 'm/s')}, transitions of "
        f"{num(c['transition_in'], 'm')}, steady curve {num(c['steady'], 'm')}; cant "
        f"deficiency {num(1e3 * c['cant_deficiency'], 'mm')}. Y/Q limit "
        f"{num(c['yq_limit'])}, Nadal {num(c['nadal_limit'])}; leading wheelsets "
        f"{esc(', '.join(c.get('leading_wheelsets', [])))}."
    )
    if _unstable_note(page, c):
        return
    _force_table(page, c)
    arr = c.get("arrays", {})
    fig, ax = new_fig(Figure)
    drawn = False
    for name in c.get("yq", {}):
        k = arr.get(name)
        if k and k["s"] in z:
            ax.plot(z[k["s"]], z[k["values"]], label=f"Y/Q {name}")
            drawn = True
    if drawn:
        ax.axhline(c["yq_limit"], color="r", ls="--", label=f"limit {c['yq_limit']:g}")
        ax.axhline(c["nadal_limit"], color="k", ls=":", label=f"Nadal {c['nadal_limit']:.3f}")
        _curve_marks(ax, c)
        finish_figure(
            page,
            ("curve_yq", fig, ax),
            "position of the wheel along the track [m]",
            "Y/Q towards the flange, 2 m mean [-]",
            "Y/Q of the leading wheels through the curve transition",
        )
    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    drawn = False
    for ws, wheels in (c.get("wheels") or {}).items():
        s_key = curve_position_array(ws)
        if s_key not in z:
            continue
        for name in wheels:
            if curve_force_array("Y", name) in z:
                ax1.plot(z[s_key], z[curve_force_array("Y", name)] / 1e3, lw=1, label=name)
                ax2.plot(z[s_key], z[curve_force_array("Q", name)] / 1e3, lw=1, label=name)
                drawn = True
    if drawn:
        ax1.set_ylabel("Y [kN]")
        ax2.set_ylabel("Q [kN]")
        ax2.set_xlabel("position of the wheelset along the track [m]")
        for ax in (ax1, ax2):
            ax.grid(True, alpha=0.3)
        ax1.legend(fontsize=7, ncol=2)
        page.figure("curve_forces", fig, "Y and Q of the leading wheels (unfiltered)")


def _curve_marks(ax, c: Mapping) -> None:
    a = c.get("straight_in", 0.0)
    for x in (
        a,
        a + c["transition_in"],
        a + c["transition_in"] + c["steady"],
        a + 2 * c["transition_in"] + c["steady"],
    ):
        ax.axvline(x, color="0.6", lw=0.8)


def kink_section(page: Page, a: Mapping, z: Mapping, Figure) -> None:
    k = a.get(KINK)
    if not k:
        return
    page.h("Kink in a steady curve")
    page.p(
        f"R = {num(k['radius'], 'm')}, cant {num(1e3 * k['cant_height'], 'mm')}, "
        f"{num(k['speed'], 'm/s')} (cant deficiency {num(1e3 * k['cant_deficiency'], 'mm')}); "
        f"kink of {num(1e3 * k['amplitude'], 'mm')} {esc(k.get('direction', ''))} over "
        f"{num(k['length'], 'm')} from s = {num(k['start'], 'm')}; each wheelset assessed "
        f"over s = {num(k['assessed_range'][0])} … {num(k['assessed_range'][1], 'm')}. "
        "ΣY low-passed at 20 Hz, 2 m sliding mean every 0.5 m, against 10 kN + P/3; Y/Q "
        f"against {num(k['yq_limit'])} and Nadal {num(k['nadal_limit'])}."
    )
    if _unstable_note(page, k):
        return
    _force_table(page, k)
    arr = k.get("arrays", {})
    fig, ax = new_fig(Figure)
    lim = None
    for name, d in (k.get("sumY") or {}).items():
        key = arr.get(name)
        if key and key["s"] in z:
            ax.plot(z[key["s"]], z[key["values"]] / 1e3, label=f"ΣY wheelset {name}")
            lim = d["limit"]
    if lim is not None:
        ax.axhline(lim / 1e3, color="r", ls="--", label=f"±(10 kN + P/3) = ±{lim / 1e3:.1f} kN")
        ax.axhline(-lim / 1e3, color="r", ls="--")
        ax.axvspan(k["start"], k["start"] + k["length"], color="0.9")
        finish_figure(
            page,
            ("kink_sumY", fig, ax),
            "position of the wheelset along the track [m]",
            "ΣY, 2 m sliding mean [kN]",
            "Track-shift force across the kink against its limit",
        )


def stability_section(page: Page, a: Mapping, z: Mapping, Figure) -> None:
    st = a.get(STABILITY)
    lin = a.get(LINEAR_STABILITY)
    if not st and not lin:
        return
    page.h("Stability")
    if lin:
        cs = lin.get("critical_speed")
        page.p(
            "Linear critical speed: "
            + (
                f"{num(cs, 'm/s')} ({esc(lin.get('mode'))}, {num(lin.get('mode_frequency'), 'Hz')})"
                if cs is not None
                else f"none up to {num(lin['range'][1], 'm/s')}"
            )
            + "."
        )
        if STABILITY_SWEEP_SPEED in z:
            fig, ax = new_fig(Figure, 7.5, 3.2)
            ax.plot(z[STABILITY_SWEEP_SPEED], z[STABILITY_SWEEP_ZETA], "o-", ms=3)
            ax.axhline(0.0, color="r", lw=0.8)
            if cs is not None:
                ax.axvline(cs, color="r", ls="--", label=f"critical speed {cs:.1f} m/s")
                ax.legend(fontsize=8)
            ax.set_xlabel("speed [m/s]")
            ax.set_ylabel("least damping ratio [-]")
            ax.grid(True, alpha=0.3)
            page.figure("least_damping", fig, "Least damping ratio of the linearised vehicle")
    if not st:
        return
    if _unstable_note(page, st):
        return
    page.p(
        f"At {num(st['speed'], 'm/s')}: each wheelset's ΣY band-passed to f0 ± "
        f"{num(st['half_width'], 'Hz')} with f0 = {num(st['f0'], 'Hz')} "
        f"({esc(st['f0_source'])}; the PSD peak is at {num(st.get('f0_psd_peak'), 'Hz')}), "
        "sliding RMS over 100 m every 10 m, against half the track-shift limit."
    )
    fig, ax = new_fig(Figure)
    lim = None
    for name, d in st.get("wheelsets", {}).items():
        s_name, rms_name = stability_arrays(name)
        if s_name in z:
            ax.plot(
                z[s_name],
                z[rms_name] / 1e3,
                label=f"wheelset {name}",
            )
            lim = d["limit"]
    if lim is not None:
        ax.axhline(lim / 1e3, color="r", ls="--", label=f"limit {lim / 1e3:.1f} kN")
        ax.set_ylim(bottom=0)
        finish_figure(
            page,
            ("stability", fig, ax),
            "position of the wheelset along the track [m]",
            "sliding RMS of ΣY [kN]",
            "Stability: sliding RMS of the sum of guiding forces",
        )


def friendliness_section(page: Page, a: Mapping, z: Mapping, Figure) -> None:
    fr = a.get(TRACK_FRIENDLINESS)
    if not fr:
        return
    page.h("Track friendliness")
    page.p(f"Steady curves; the comparison is with {esc(fr.get('default_vehicle'))}.")
    rows = []
    for r in fr["rows"]:
        d, b = r["design"], r["default"]
        if d["status"] != "ok":
            rows.append(
                [
                    num(r["radius"], "m"),
                    num(1e3 * r["cant_height"], "mm"),
                    num(r["speed"], "m/s"),
                    '<span class="unstable">unstable</span>',
                    "–",
                    "–",
                    "–",
                    "–",
                    "–",
                ]
            )
            continue
        rows.append(
            [
                num(r["radius"], "m"),
                num(1e3 * r["cant_height"], "mm"),
                num(r["speed"], "m/s"),
                num(d[TGAMMA_MEAN], "N"),
                num(b.get(TGAMMA_MEAN), "N"),
                num(r.get(TGAMMA_MEAN_CHANGE), "%"),
                num(d[RCF_DAMAGE_MEAN]),
                num(r.get(RCF_DAMAGE_MEAN_CHANGE), "%"),
                num(d[SUMY_TOTAL], "N") + " / " + num(d[SUMY_EXPECTED], "N"),
            ]
        )
    page.table(
        [
            "radius",
            "cant",
            "speed",
            "mean Tγ",
            "default vehicle",
            "change",
            "mean RCF index",
            "change",
            "ΣY all wheelsets / −m(V²/R − g sin c)",
        ],
        rows,
    )
    wheels = fr.get("wheels", [])
    if FRIENDLINESS_RADIUS in z and wheels:
        R = z[FRIENDLINESS_RADIUS]
        fig, ax = new_fig(Figure)
        for who, style in (("design", "-"), ("default", ":")):
            T = z.get(friendliness_arrays(who)[0])
            if T is None:
                continue
            for j, w in enumerate(wheels):
                ax.plot(
                    R, T[:, j], style, marker="o", ms=3, color=f"C{j % 10}", label=f"{w} ({who})"
                )
        ax.set_xscale("log")
        ax.set_xlabel("curve radius [m]")
        ax.set_ylabel("Tγ [N]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        page.figure(
            "tgamma", fig, "Tγ per wheel against curve radius (solid: design, dotted: default)"
        )
