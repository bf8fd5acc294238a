"""A study report a person can read: one self-contained HTML page.

``railmj report DIR`` reads the output folder of a study (``railmj optimise --out``:
``summary.json``, ``history.csv``, ``best_*.toml``) or of an assessment (``railmj
assess --out``: ``assessment.json``, ``assessment.npz``) and writes one HTML page with
its tables and its figures, the figures embedded as base64 PNG images and also written
beside the page as PNG files. The page needs nothing else: no server, no script, no
style sheet or font from elsewhere; it opens from disk in any browser.

A study's page holds the ranking of its searches, their stop reasons, the convergence
of each search (best feasible objective against evaluations), the parameters of the best
designs, every other table of the summary (any list of records is rendered as a table,
so the tables a sweep or trade-off job adds appear without code of their own) and, for a
sweep, the objective and the assessed values against the swept value.

An assessment's page holds every check with its value, limit, ratio and verdict, and
the figures of its cases: RMS against speed, PSD, spectrograms, the peak distribution
with the acceptance line, Y/Q through the curve transition, the track-shift force's
sliding mean across the kink, the stability sliding RMS and Tγ per curve radius. A part
that found the design unstable says so instead of showing numbers.

The figures need matplotlib (the ``viz`` extra); without it the command says so and
stops (exit 2).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from railmj.core.errors import ConfigError, DataFileNotFoundError, RailmjError

__all__ = ["MissingDependencyError", "build_report"]


class MissingDependencyError(RailmjError, ImportError):
    """An optional package a command needs is not installed."""


def _matplotlib():
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingDependencyError(
            "railmj report draws its figures with matplotlib, which is not installed "
            f"({exc}): install the viz extra, e.g. pip install 'railmj[viz]'"
        ) from None
    return matplotlib, Figure


# ---------------------------------------------------------------------------- html


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _num(v: Any, unit: str = "") -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        s = str(v)
    elif isinstance(v, float):
        if math.isnan(v):
            return "–"
        if math.isinf(v):
            s = "∞" if v > 0 else "−∞"
        else:
            a = abs(v)
            s = f"{v:.4g}" if a == 0 or 1e-3 <= a < 1e6 else f"{v:.3e}"
    else:
        return _e(v)
    return _e(f"{s} {unit}".strip())


def _cell(v: Any) -> str:
    if isinstance(v, Mapping):
        return _e(", ".join(f"{k}={_plain(x)}" for k, x in v.items()))
    if isinstance(v, list | tuple):
        return _e(", ".join(_plain(x) for x in v))
    return _num(v)


def _plain(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{k}={_plain(x)}" for k, x in v.items()) + "}"
    return str(v)


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], cls: str = "") -> str:
    """An HTML table; ``rows`` hold already-escaped cell HTML."""
    head = "".join(f"<th>{_e(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    c = f' class="{cls}"' if cls else ""
    return f"<table{c}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _records_table(records: Sequence[Mapping]) -> str:
    """Any list of records as a table: the union of their keys (nested tables
    flattened to dotted keys), in order of first appearance."""
    flat = []
    for r in records:
        f: dict[str, Any] = {}
        _flatten("", r, f)
        flat.append(f)
    keys: list[str] = []
    for f in flat:
        for k in f:
            if k not in keys:
                keys.append(k)
    return _table(keys, [[_cell(f.get(k)) for k in keys] for f in flat])


def _flatten(prefix: str, v: Any, out: dict) -> None:
    if isinstance(v, Mapping) and v and len(out) < 400:
        for k, x in v.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), x, out)
    else:
        out[prefix or "value"] = v


_CSS = """
body{font-family:sans-serif;margin:2em auto;max-width:1100px;color:#222;line-height:1.4}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.6em 0;font-size:.85em}
th,td{border:1px solid #ccc;padding:.2em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}tr:nth-child(even) td{background:#fafafa}
.pass{color:#176b1a;font-weight:bold}.fail{color:#b00020;font-weight:bold}
.unstable{color:#b00020;font-weight:bold}.info{color:#666}
.banner{padding:.6em 1em;border-radius:4px;font-weight:bold;margin:1em 0}
.banner.passed{background:#e6f4e7}.banner.failed,.banner.unstable{background:#fde7ea}
figure{margin:1em 0}figcaption{font-size:.85em;color:#555}
img{max-width:100%;border:1px solid #ddd}
.scroll{overflow-x:auto}
"""


class _Page:
    def __init__(self, title: str):
        self.title = title
        self.parts: list[str] = []
        self.figures: list[tuple[str, bytes]] = []

    def h(self, text: str, level: int = 2) -> None:
        self.parts.append(f"<h{level}>{_e(text)}</h{level}>")

    def p(self, text_html: str) -> None:
        self.parts.append(f"<p>{text_html}</p>")

    def raw(self, html_text: str) -> None:
        self.parts.append(html_text)

    def table(self, headers, rows) -> None:
        self.parts.append('<div class="scroll">' + _table(headers, rows) + "</div>")

    def figure(self, name: str, fig, caption: str) -> None:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
        png = buf.getvalue()
        self.figures.append((name, png))
        b64 = base64.b64encode(png).decode("ascii")
        self.parts.append(
            f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{b64}">'
            f"<figcaption>{_e(caption)}</figcaption></figure>"
        )

    def html(self) -> str:
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{_e(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{_e(self.title)}</h1>" + "\n".join(self.parts) + "</body></html>\n"
        )


def _new_fig(Figure, w: float = 7.5, h: float = 4.0):
    fig = Figure(figsize=(w, h), layout="constrained")
    return fig, fig.add_subplot()


# --------------------------------------------------------------------------- study


def _read_history(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _float(v: Any) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _stop_text(stop: Any) -> str:
    if isinstance(stop, Mapping):
        return ", ".join(f"{k} = {_plain(v)}" for k, v in stop.items()) or "–"
    return str(stop)


def _study(folder: Path, summary: Mapping, Figure) -> _Page:
    page = _Page(f"railmj study: {summary.get('job', folder.name)}")
    units = summary.get("units", {})
    ounit = units.get("objective", "")
    page.p(
        f"Folder <code>{_e(folder)}</code>; method <b>{_e(summary.get('method'))}</b>, "
        f"objective <b>{_e(summary.get('objective'))}</b> [{_e(ounit)}], "
        f"{_num(summary.get('wall_time'), 's')} of computing."
    )
    searches = list(summary.get("searches", []))
    ranked = sorted(searches, key=lambda r: (r.get("rank") is None, r.get("rank") or 0))
    page.h("Ranking")
    rows = []
    for r in ranked:
        rows.append(
            [
                _num(r.get("rank")),
                _e(r.get("search")),
                _num(r.get("objective"), ounit) if r.get("feasible") else "infeasible",
                _num(r.get("rms"), "m/s²"),
                _num(
                    None
                    if r.get("improvement_over_first_search") is None
                    else 100.0 * r["improvement_over_first_search"],
                    "%",
                ),
                _num(r.get("evaluations")),
                _num(r.get("generations")),
                _e(_stop_text(r.get("stop"))),
                _e(r.get("collapsed_layout", "")),
                _e(r.get("vehicle_config", "")),
            ]
        )
    page.table(
        [
            "rank",
            "search",
            "objective",
            "RMS",
            "improvement over the first search",
            "evaluations",
            "generations",
            "stop",
            "layout reached",
            "best design file",
        ],
        rows,
    )
    page.h("Stop reasons")
    page.p(
        "Why each search stopped (CMA-ES's own termination criteria such as "
        "<code>tolx</code>, or the job's evaluation budget <code>max_evals</code>):"
    )
    page.table(
        ["search", "stop reason", "value"],
        [
            [_e(r.get("search")), _e(k), _cell(v)]
            for r in ranked
            for k, v in (r.get("stop") or {"–": None}).items()
        ],
    )
    history = _read_history(folder / "history.csv")
    if history:
        _convergence(page, history, ranked, ounit, Figure)
    best = [r for r in ranked if r.get("feasible") and r.get("parameters")]
    if best:
        page.h("Parameters of the best designs")
        keys: list[str] = []
        for r in best:
            for k in r["parameters"]:
                if k not in keys:
                    keys.append(k)
        page.table(
            ["search", *keys],
            [
                [_e(r["search"])]
                + [
                    _num(r["parameters"][k]["value"], r["parameters"][k].get("unit", ""))
                    if k in r["parameters"]
                    else "–"
                    for k in keys
                ]
                for r in best
            ],
        )
    _sweep_figures(page, summary, searches, ounit, Figure)
    extra = []
    _find_tables("", {k: v for k, v in summary.items() if k != "searches"}, extra)
    for r in searches:
        _find_tables(f"searches[{r.get('search')}]", r, extra)
    for where, v in summary.items():
        if isinstance(v, Mapping) and v and where not in ("units",) and not _has_tables(v):
            extra.append((where, [v]))
    if extra:
        page.h("Other tables of the summary")
        for where, records in extra:
            page.raw(f"<h3>{_e(where)}</h3>")
            page.raw('<div class="scroll">' + _records_table(records) + "</div>")
    page.h("All searches")
    page.raw('<div class="scroll">' + _records_table(searches) + "</div>")
    page.p(f"Units: {_e(_plain(units))}")
    return page


def _has_tables(v: Any) -> bool:
    if isinstance(v, list) and v and all(isinstance(x, Mapping) for x in v):
        return True
    if isinstance(v, Mapping):
        return any(_has_tables(x) for x in v.values())
    return False


def _find_tables(where: str, v: Any, out: list) -> None:
    """Every list of records under ``v`` (``where`` its dotted path)."""
    if isinstance(v, list) and v and all(isinstance(x, Mapping) for x in v):
        out.append((where, v))
        return
    if isinstance(v, Mapping):
        for k, x in v.items():
            _find_tables(f"{where}.{k}" if where else str(k), x, out)


def _convergence(page: _Page, history, ranked, ounit: str, Figure) -> None:
    order = [r.get("search") for r in ranked]
    series: dict[str, tuple[list, list]] = {}
    counts: dict[str, int] = {}
    for row in history:
        name = row.get("search", "")
        counts[name] = counts.get(name, 0) + 1
        obj = _float(row.get("objective"))
        feasible = str(row.get("feasible", "True")).lower() not in ("false", "0", "")
        if obj is None or not feasible:
            continue
        xs, ys = series.setdefault(name, ([], []))
        best = obj if not ys else min(ys[-1], obj)
        xs.append(counts[name])
        ys.append(best)
    if not series:
        return
    shown = [n for n in order if n in series][:12]
    fig, ax = _new_fig(Figure)
    for n in shown:
        xs, ys = series[n]
        ax.step(xs, ys, where="post", label=str(n))
    ax.set_xlabel("evaluations of the search")
    ax.set_ylabel(f"best feasible objective [{ounit}]")
    ax.grid(True, alpha=0.3)
    if all(y > 0 for n in shown for y in series[n][1]):
        ax.set_yscale("log")
    ax.legend(fontsize=7, ncol=2)
    page.h("Convergence")
    more = f" (the {len(shown)} best of {len(series)} searches)" if len(series) > len(shown) else ""
    page.figure("convergence", fig, f"Best feasible objective against evaluations{more}")


def _sweep_figures(page: _Page, summary: Mapping, searches, ounit: str, Figure) -> None:
    with_sweep = [r for r in searches if isinstance(r.get("sweep"), Mapping) and r["sweep"]]
    if not with_sweep:
        return
    keys = list(with_sweep[0]["sweep"])
    xkey = next((k for k in keys if _float(with_sweep[0]["sweep"][k]) is not None), None)
    if xkey is None:
        return
    unit = (summary.get("sweep") or {}).get(xkey, {}).get("unit", "")
    others = [k for k in keys if k != xkey]

    def label(r):
        rest = ", ".join(f"{k}={_plain(r['sweep'].get(k))}" for k in others)
        return f"{r.get('group', r.get('search'))}" + (f" ({rest})" if rest else "")

    quantities = {"objective": (lambda r: r.get("objective"), ounit)}
    leaves: dict[str, Any] = {}
    for r in with_sweep:
        f: dict = {}
        _flatten("", r.get("assess") or {}, f)
        for k, v in f.items():
            if _float(v) is not None and not isinstance(v, bool):
                leaves.setdefault(k, None)
    for k in list(leaves)[:6]:
        quantities[f"assess.{k}"] = (lambda r, k=k: _leaf(r.get("assess") or {}, k), "")
    page.h(f"Against the swept {xkey}")
    for qname, (get, qunit) in quantities.items():
        groups: dict[str, tuple[list, list]] = {}
        for r in with_sweep:
            x, y = _float(r["sweep"].get(xkey)), _float(get(r))
            if x is None or y is None or not r.get("feasible", True):
                continue
            xs, ys = groups.setdefault(label(r), ([], []))
            xs.append(x)
            ys.append(y)
        if not groups:
            continue
        fig, ax = _new_fig(Figure)
        for name, (xs, ys) in list(groups.items())[:24]:
            o = np.argsort(xs)
            ax.plot(np.array(xs)[o], np.array(ys)[o], marker="o", ms=3, label=name)
        ax.set_xlabel(f"{xkey} [{unit}]" if unit else xkey)
        ax.set_ylabel(f"{qname} [{qunit}]" if qunit else qname)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        page.figure(f"sweep_{_safe(qname)}", fig, f"{qname} of the best design against {xkey}")
    leaf_names = [q for q in quantities if q != "objective"]
    if leaf_names:
        q = leaf_names[0]
        get = quantities[q][0]
        fig, ax = _new_fig(Figure)
        groups2: dict[str, tuple[list, list]] = {}
        for r in with_sweep:
            x, y = _float(get(r)), _float(r.get("objective"))
            if x is None or y is None:
                continue
            xs, ys = groups2.setdefault(label(r), ([], []))
            xs.append(x)
            ys.append(y)
        if groups2:
            for name, (xs, ys) in list(groups2.items())[:24]:
                ax.scatter(xs, ys, s=10, label=name)
            ax.set_xlabel(q)
            ax.set_ylabel(f"objective [{ounit}]")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=6, ncol=2)
            page.figure("tradeoff", fig, f"Trade-off: objective against {q}")


def _leaf(tree: Mapping, dotted: str):
    v: Any = tree
    for part in dotted.split("."):
        if not isinstance(v, Mapping) or part not in v:
            return None
        v = v[part]
    return v


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name)[:40]


# ---------------------------------------------------------------------- assessment


def _verdict_html(c: Mapping) -> str:
    if c.get("status") == "unstable":
        return '<span class="unstable">UNSTABLE</span>'
    if c.get("passed") is None:
        return '<span class="info">info</span>'
    return '<span class="pass">pass</span>' if c["passed"] else '<span class="fail">FAIL</span>'


def _assessment(folder: Path, a: Mapping, Figure) -> _Page:
    npz_path = folder / "assessment.npz"
    arrays: dict[str, np.ndarray] = {}
    if npz_path.is_file():
        try:
            with np.load(npz_path, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError) as exc:
            raise ConfigError(
                f"{str(npz_path)!r} is not a readable assessment.npz: {exc}"
            ) from None
    veh = a.get("vehicle", {})
    ct = a.get("contact", {})
    page = _Page(f"railmj assessment: {veh.get('kind', '')} vehicle")
    status = a.get("status", "")
    words = {
        "passed": "Every check with a limit passed.",
        "failed": "At least one check failed.",
        "unstable": "The design is UNSTABLE: the checks below that need a stable run give "
        "no numbers.",
    }
    banner = words.get(status, _e(status))
    if status == "unstable":
        banner += (
            "<ul>"
            + "".join(
                f"<li>{_e(u.get('what'))}: {_e(u.get('reason'))}</li>"
                for u in a.get("unstable", [])
            )
            + "</ul>"
        )
    page.raw(f'<div class="banner {_e(status)}">{banner}</div>')
    fl = ct.get("flange_angle", {})
    contact = f"{_e(ct.get('kind'))} contact"
    if ct.get("kind") == "profiles":
        contact += f" ({_e(ct.get('wheel'))} on {_e(ct.get('rail'))}, {_e(ct.get('law'))} creep)"
    decided = ct.get("decided_by_assessment") or {}
    page.p(
        f"Config <code>{_e(a.get('config'))}</code>{' (quick)' if a.get('quick') else ''}; "
        f"{contact}, μ = {_num(ct.get('mu'))}"
        + (f" (chosen by the assessment: {_e(_plain(decided))})" if decided else "")
        + f"; flange angle {_num(fl.get('degrees'), '°')} ({_e(fl.get('source'))}), "
        f"Nadal limit {_num(ct.get('nadal_limit'))}; vehicle mass {_num(veh.get('mass'), 'kg')}, "
        f"static axle loads {_e(_plain(veh.get('axle_loads')))} N."
    )
    page.h("Checks")
    rows = []
    for c in a.get("checks", []):
        if c.get("status") == "unstable":
            value = '<span class="unstable">unstable</span>'
        elif c.get("value_text"):
            value = _e(f"{c['value_text']} {c.get('unit', '')}")
        else:
            value = _num(c.get("value"), c.get("unit", ""))
        limit = "–"
        if c.get("limit") is not None:
            limit = ("≥ " if c.get("bound") == "min" else "≤ ") + _num(
                c["limit"], c.get("unit", "")
            )
        note = c.get("reason") or c.get("where") or ""
        if c.get("change_percent") is not None:
            note += (
                f"; default vehicle {_plain(c.get('default'))}, change {c['change_percent']:+.1f} %"
            )
        rows.append(
            [
                _e(c.get("group")),
                _e(c.get("name")),
                value,
                limit,
                _num(c.get("ratio")),
                _verdict_html(c),
                _e(note),
            ]
        )
    page.table(["part", "check", "value", "limit", "ratio", "verdict", "where / why"], rows)
    _ride_section(page, a, arrays, Figure)
    _peaks_section(page, a, arrays, Figure)
    _curve_section(page, a, arrays, Figure)
    _kink_section(page, a, arrays, Figure)
    _stability_section(page, a, arrays, Figure)
    _friendliness_section(page, a, arrays, Figure)
    if a.get("notes"):
        page.h("Notes")
        page.raw("<ul>" + "".join(f"<li>{_e(n)}</li>" for n in a["notes"]) + "</ul>")
    if a.get("runs"):
        page.h("Runs")
        page.raw('<div class="scroll">' + _records_table(a["runs"]) + "</div>")
    return page


def _unstable_note(page: _Page, part: Mapping) -> bool:
    if part.get("status") == "unstable":
        page.p(f'<span class="unstable">Unstable</span>: {_e(part.get("reason"))}')
        return True
    return False


def _ride_section(page: _Page, a: Mapping, z: Mapping, Figure) -> None:
    ride = a.get("ride")
    if not ride:
        return
    page.h("Ride against speed")
    page.p(_e(ride.get("method", "")))
    rows = []
    for r in ride["rows"]:
        if r["status"] != "ok":
            rows.append(
                [
                    _num(r["speed"], "m/s"),
                    '<span class="unstable">unstable</span>',
                    "–",
                    "–",
                    "–",
                    "–",
                    _num(r.get("least_damping_ratio")),
                    _e(r.get("reason", "")),
                ]
            )
            continue
        rows.append(
            [
                _num(r["speed"], "m/s"),
                _num(r["rms_lateral_accel"]),
                _num(r["rms_lateral_accel_wd"]),
                _num(r["rms_vertical_accel"]),
                _num(r["rms_vertical_accel_wb"]),
                _num(r.get("rms_lateral_accel_linear")),
                _num(r.get("least_damping_ratio")),
                _e(r.get("least_damped_mode", "")),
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
    if "ride__speed" in z:
        fig, ax = _new_fig(Figure)
        V = z["ride__speed"]
        for key, label, style in (
            ("ride__rms_lateral_accel", "lateral", "o-"),
            ("ride__rms_lateral_accel_wd", "lateral, Wd", "s--"),
            ("ride__rms_vertical_accel", "vertical", "^-"),
            ("ride__rms_vertical_accel_wb", "vertical, Wb", "v--"),
            ("ride__rms_lateral_accel_linear", "lateral, linearised vehicle", "x:"),
        ):
            if key in z and np.any(np.isfinite(z[key])):
                ax.plot(V, z[key], style, label=label, ms=4)
        bad = [r["speed"] for r in ride["rows"] if r["status"] != "ok"]
        if bad:
            ax.plot(bad, np.zeros(len(bad)), "rx", ms=9, label="unstable: no result")
        ax.set_xlabel("speed [m/s]")
        ax.set_ylabel("RMS floor acceleration [m/s²]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        page.figure(
            "ride_rms", fig, "RMS floor acceleration (mean over the ride points) against speed"
        )
    pts = a.get("vehicle", {}).get("ride_points") or []
    if pts:
        p0 = pts[0]
        fig, ax = _new_fig(Figure)
        n = 0
        for r in ride["rows"]:
            key = f"psd__a_y@{p0}__{r['speed']:g}"
            if f"{key}__f" in z:
                f, P = z[f"{key}__f"], z[f"{key}__P"]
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
        base = f"spectrogram__{key}"
        if f"{base}__S" not in z:
            continue
        f, t, S = z[f"{base}__f"], z[f"{base}__t"], z[f"{base}__S"]
        fig, ax = _new_fig(Figure, 7.5, 3.6)
        with np.errstate(divide="ignore"):
            level = 10.0 * np.log10(np.maximum(S, 1e-30))
        finite = level[np.isfinite(level)]
        vmax = float(finite.max()) if finite.size else 0.0
        mesh = ax.pcolormesh(t, f, level, shading="auto", vmin=vmax - 50.0, vmax=vmax)
        fig.colorbar(mesh, ax=ax, label="dB re 1 (m/s²)²/Hz")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("frequency [Hz]")
        page.figure(
            f"spectrogram_{_safe(key)}",
            fig,
            f"Spectrogram of {sp.get('signal')} at {sp.get('speed'):g} m/s "
            f"({sp.get('segment'):g} s segments)",
        )


def _peaks_section(page: _Page, a: Mapping, z: Mapping, Figure) -> None:
    pk = a.get("peak_counting")
    if not pk:
        return
    page.h("Peak counting")
    if _unstable_note(page, pk):
        return
    line = pk.get("line")
    page.p(
        f"Lateral acceleration peaks (one per half-wave, both directions) at "
        f"{_num(pk.get('speed'), 'm/s')}, low-passed at {_num(pk.get('lowpass_hz'), 'Hz')}, "
        f"dead band ±{_num(pk.get('hysteresis_g'), 'g')}; acceptance line: "
        + (_e(pk.get("line_source")) if line else "none given")
        + "."
    )
    levels = z.get("peaks__levels_g")
    fig, ax = _new_fig(Figure)
    drawn = False
    for p, d in pk.get("points", {}).items():
        key = f"peaks__{p}__percent"
        if levels is not None and key in z:
            ax.semilogy(
                levels, np.maximum(z[key], 1e-3), "o-", ms=4, label=f"{p} ({d['n_peaks']} peaks)"
            )
            drawn = True
        if d.get("line"):
            page.raw(f"<h3>{_e(p)}</h3>")
            page.table(
                ["level", "allowed above it", "found above it", "verdict"],
                [
                    [
                        _num(r["level_g"], "g"),
                        _num(r["max_percent"], "%"),
                        _num(r["percent"], "%"),
                        _verdict_html({"passed": r["passed"]}),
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


def _force_table(page: _Page, part: Mapping) -> None:
    rows = []
    for name, d in (part.get("sumY") or {}).items():
        rows.append(
            [
                _e(f"ΣY wheelset {name}"),
                _num(d["max"], "N"),
                _num(d["limit"], "N"),
                _num(d["ratio"]),
                _num(d["s_at_max"], "m"),
                _verdict_html({"passed": d["passed"]}),
            ]
        )
    for name, d in (part.get("yq") or {}).items():
        rows.append(
            [
                _e(f"Y/Q {name}"),
                _num(d["max"]),
                _num(d["limit"]),
                _num(d["ratio"]),
                _num(d["s_at_max"], "m"),
                _verdict_html({"passed": d["passed"]}),
            ]
        )
    if rows:
        page.table(["quantity", "largest 2 m mean", "limit", "ratio", "at s", "verdict"], rows)


def _curve_section(page: _Page, a: Mapping, z: Mapping, Figure) -> None:
    c = a.get("curve_transition")
    if not c:
        return
    page.h("Curve transition")
    page.p(
        f"R = {_num(c['radius'], 'm')}, cant {_num(1e3 * c['cant_height'], 'mm')} "
        f"({_num(c['cant'], 'rad')}), {_num(c['speed'], 'm/s')}, transitions of "
        f"{_num(c['transition_in'], 'm')}, steady curve {_num(c['steady'], 'm')}; cant "
        f"deficiency {_num(1e3 * c['cant_deficiency'], 'mm')}. Y/Q limit "
        f"{_num(c['yq_limit'])}, Nadal {_num(c['nadal_limit'])}; leading wheelsets "
        f"{_e(', '.join(c.get('leading_wheelsets', [])))}."
    )
    if _unstable_note(page, c):
        return
    _force_table(page, c)
    arr = c.get("arrays", {})
    fig, ax = _new_fig(Figure)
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
        ax.set_xlabel("position of the wheel along the track [m]")
        ax.set_ylabel("Y/Q towards the flange, 2 m mean [-]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        page.figure("curve_yq", fig, "Y/Q of the leading wheels through the curve transition")
    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    drawn = False
    for ws, wheels in (c.get("wheels") or {}).items():
        s_key = f"curve__{ws}__s_raw"
        if s_key not in z:
            continue
        for name in wheels:
            if f"curve__Y__{name}" in z:
                ax1.plot(z[s_key], z[f"curve__Y__{name}"] / 1e3, lw=1, label=name)
                ax2.plot(z[s_key], z[f"curve__Q__{name}"] / 1e3, lw=1, label=name)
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


def _kink_section(page: _Page, a: Mapping, z: Mapping, Figure) -> None:
    k = a.get("kink")
    if not k:
        return
    page.h("Kink in a steady curve")
    page.p(
        f"R = {_num(k['radius'], 'm')}, cant {_num(1e3 * k['cant_height'], 'mm')}, "
        f"{_num(k['speed'], 'm/s')} (cant deficiency {_num(1e3 * k['cant_deficiency'], 'mm')}); "
        f"kink of {_num(1e3 * k['amplitude'], 'mm')} {_e(k.get('direction', ''))} over "
        f"{_num(k['length'], 'm')} from s = {_num(k['start'], 'm')}; each wheelset assessed "
        f"over s = {_num(k['assessed_range'][0])} … {_num(k['assessed_range'][1], 'm')}. "
        "ΣY low-passed at 20 Hz, 2 m sliding mean every 0.5 m, against 10 kN + P/3; Y/Q "
        f"against {_num(k['yq_limit'])} and Nadal {_num(k['nadal_limit'])}."
    )
    if _unstable_note(page, k):
        return
    _force_table(page, k)
    arr = k.get("arrays", {})
    fig, ax = _new_fig(Figure)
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
        ax.set_xlabel("position of the wheelset along the track [m]")
        ax.set_ylabel("ΣY, 2 m sliding mean [kN]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        page.figure("kink_sumY", fig, "Track-shift force across the kink against its limit")


def _stability_section(page: _Page, a: Mapping, z: Mapping, Figure) -> None:
    st = a.get("stability")
    lin = a.get("linear_stability")
    if not st and not lin:
        return
    page.h("Stability")
    if lin:
        cs = lin.get("critical_speed")
        page.p(
            "Linear critical speed: "
            + (
                f"{_num(cs, 'm/s')} ({_e(lin.get('mode'))}, "
                f"{_num(lin.get('mode_frequency'), 'Hz')})"
                if cs is not None
                else f"none up to {_num(lin['range'][1], 'm/s')}"
            )
            + "."
        )
        if "stability__sweep_speed" in z:
            fig, ax = _new_fig(Figure, 7.5, 3.2)
            ax.plot(z["stability__sweep_speed"], z["stability__sweep_zeta"], "o-", ms=3)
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
        f"At {_num(st['speed'], 'm/s')}: each wheelset's ΣY band-passed to f0 ± "
        f"{_num(st['half_width'], 'Hz')} with f0 = {_num(st['f0'], 'Hz')} "
        f"({_e(st['f0_source'])}; the PSD peak is at {_num(st.get('f0_psd_peak'), 'Hz')}), "
        "sliding RMS over 100 m every 10 m, against half the track-shift limit."
    )
    fig, ax = _new_fig(Figure)
    lim = None
    for name, d in st.get("wheelsets", {}).items():
        if f"stability__{name}__s" in z:
            ax.plot(
                z[f"stability__{name}__s"],
                z[f"stability__{name}__rms"] / 1e3,
                label=f"wheelset {name}",
            )
            lim = d["limit"]
    if lim is not None:
        ax.axhline(lim / 1e3, color="r", ls="--", label=f"limit {lim / 1e3:.1f} kN")
        ax.set_ylim(bottom=0)
        ax.set_xlabel("position of the wheelset along the track [m]")
        ax.set_ylabel("sliding RMS of ΣY [kN]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        page.figure("stability", fig, "Stability: sliding RMS of the sum of guiding forces")


def _friendliness_section(page: _Page, a: Mapping, z: Mapping, Figure) -> None:
    fr = a.get("track_friendliness")
    if not fr:
        return
    page.h("Track friendliness")
    page.p(f"Steady curves; the comparison is with {_e(fr.get('default_vehicle'))}.")
    rows = []
    for r in fr["rows"]:
        d, b = r["design"], r["default"]
        if d["status"] != "ok":
            rows.append(
                [
                    _num(r["radius"], "m"),
                    _num(1e3 * r["cant_height"], "mm"),
                    _num(r["speed"], "m/s"),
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
                _num(r["radius"], "m"),
                _num(1e3 * r["cant_height"], "mm"),
                _num(r["speed"], "m/s"),
                _num(d["tgamma_mean"], "N"),
                _num(b.get("tgamma_mean"), "N"),
                _num(r.get("tgamma_mean_change"), "%"),
                _num(d["rcf_damage_mean"]),
                _num(r.get("rcf_damage_mean_change"), "%"),
                _num(d["sumY_total"], "N") + " / " + _num(d["sumY_expected"], "N"),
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
    if "friendliness__radius" in z and wheels:
        R = z["friendliness__radius"]
        fig, ax = _new_fig(Figure)
        for who, style in (("design", "-"), ("default", ":")):
            T = z.get(f"friendliness__tgamma__{who}")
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


# ------------------------------------------------------------------------------ main


def _load_json(path: Path, what: str) -> dict:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{what} {str(path)!r} is not readable JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{what} {str(path)!r} must hold a JSON object")
    return data


def build_report(folder: str | Path, out: str | Path | None = None) -> dict:
    """Write the HTML report of a study or assessment folder (see the module
    docstring): ``out`` (default ``folder/report.html``) and its figures beside it as
    ``<stem>_<figure>.png``. Returns ``{"html": path, "figures": [paths], "kind":
    "study" | "assessment"}``."""
    from railmj.core.files import atomic_write
    from railmj.core.paths import output_file

    d = Path(folder)
    if not d.is_dir():
        raise DataFileNotFoundError(
            f"report folder {str(d)!r} "
            + ("is a file, not a folder" if d.exists() else "does not exist")
        )
    target = output_file(Path(out) if out else d / "report.html", "--out", make_parents=True)
    if (d / "assessment.json").is_file():
        kind = "assessment"
        data = _load_json(d / "assessment.json", "assessment")
    elif (d / "summary.json").is_file():
        data = _load_json(d / "summary.json", "study summary")
        if "searches" not in data:
            raise ConfigError(
                f"{str(d / 'summary.json')!r} is not the summary of a railmj optimise study "
                "(it has no 'searches'); railmj report reads optimise and assess output folders"
            )
        kind = "study"
    else:
        raise DataFileNotFoundError(
            f"report folder {str(d)!r} holds neither assessment.json (railmj assess --out) "
            "nor summary.json (railmj optimise --out)"
        )
    _, Figure = _matplotlib()
    if not target.parent.is_dir():
        try:
            target.parent.mkdir(parents=True)
        except OSError as exc:
            from railmj.core.errors import OutputError

            raise OutputError(f"--out {str(target)!r}: {exc.strerror or exc}") from None
    page = _study(d, data, Figure) if kind == "study" else _assessment(d, data, Figure)
    figures = []
    for name, png in page.figures:
        p = target.with_name(f"{target.stem}_{name}.png")
        atomic_write(p, lambda q, b=png: q.write_bytes(b))
        figures.append(p)
    text = page.html()
    atomic_write(target, lambda q: q.write_text(text, encoding="utf-8"))
    return {"html": target, "figures": figures, "kind": kind}
