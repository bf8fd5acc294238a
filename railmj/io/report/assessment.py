"""An assessment's page (``railmj assess --out``): the verdict, the checks table, the
sections of the cases (:mod:`.sections`), the notes and the runs."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from railmj.assess.names import ASSESSMENT_ARRAYS, FAILED, INSUFFICIENT, PASSED, UNSTABLE
from railmj.assess.runner import rests_on, verdict
from railmj.core.errors import ConfigError
from railmj.io.report.page import Page, esc, num, plain, records_table, verdict_html
from railmj.io.report.sections import (
    curve_section,
    friendliness_section,
    kink_section,
    peaks_section,
    ride_section,
    stability_section,
)


def assessment_page(folder: Path, a: Mapping, Figure) -> Page:
    npz_path = folder / ASSESSMENT_ARRAYS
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
    page = Page(f"railmj assessment: {veh.get('kind', '')} vehicle")
    status = a.get("status", "")
    words = {
        PASSED: "Every check with a limit passed.",
        FAILED: "At least one check failed.",
        UNSTABLE: "The design is UNSTABLE: the checks below that need a stable run give "
        "no numbers.",
        INSUFFICIENT: "INSUFFICIENT DATA: no check failed, but at least one rests on fewer "
        "peaks or windows than its minimum (column “rests on”); more track gives more.",
    }
    banner = words.get(status, esc(status))
    if a.get("indicative"):
        banner += (
            " These verdicts are INDICATIVE: a quick assessment (--quick) shortens every "
            "run; the full assessment decides."
        )
    if status == UNSTABLE:
        banner += (
            "<ul>"
            + "".join(
                f"<li>{esc(u.get('what'))}: {esc(u.get('reason'))}</li>"
                for u in a.get("unstable", [])
            )
            + "</ul>"
        )
    style = ' style="background:#fff4d6"' if status == INSUFFICIENT else ""
    page.raw(f'<div class="banner {esc(status)}"{style}>{banner}</div>')
    fl = ct.get("flange_angle", {})
    contact = f"{esc(ct.get('kind'))} contact"
    if ct.get("kind") == "profiles":
        contact += f" ({esc(ct.get('wheel'))} on {esc(ct.get('rail'))}, {esc(ct.get('law'))} creep)"
    decided = ct.get("decided_by_assessment") or {}
    page.p(
        f"Config <code>{esc(a.get('config'))}</code>{' (quick)' if a.get('quick') else ''}; "
        f"{contact}, μ = {num(ct.get('mu'))}"
        + (f" (chosen by the assessment: {esc(plain(decided))})" if decided else "")
        + f"; flange angle {num(fl.get('degrees'), '°')} ({esc(fl.get('source'))}), "
        f"Nadal limit {num(ct.get('nadal_limit'))}; vehicle mass {num(veh.get('mass'), 'kg')}, "
        f"static axle loads {esc(plain(veh.get('axle_loads')))} N."
    )
    page.h("Checks")
    rows = []
    for c in a.get("checks", []):
        if c.get("status") == "unstable":
            value = '<span class="unstable">unstable</span>'
        elif c.get("value_text"):
            value = esc(f"{c['value_text']} {c.get('unit', '')}")
        else:
            value = num(c.get("value"), c.get("unit", ""))
        limit = "–"
        if c.get("limit") is not None:
            limit = ("≥ " if c.get("bound") == "min" else "≤ ") + num(c["limit"], c.get("unit", ""))
        note = c.get("reason") or c.get("where") or ""
        if c.get("indication"):
            note += f"; its {c['count']} {c['count_of']} indicate {c['indication']}"
        if c.get("change_percent") is not None:
            note += (
                f"; default vehicle {plain(c.get('default'))}, change {c['change_percent']:+.1f} %"
            )
        rows.append(
            [
                esc(c.get("group")),
                esc(c.get("name")),
                value,
                limit,
                num(c.get("ratio")),
                esc(rests_on(c)) or "–",
                _verdict_cell(c),
                esc(note),
            ]
        )
    page.table(
        ["part", "check", "value", "limit", "ratio", "rests on", "verdict", "where / why"], rows
    )
    ride_section(page, a, arrays, Figure)
    peaks_section(page, a, arrays, Figure)
    curve_section(page, a, arrays, Figure)
    kink_section(page, a, arrays, Figure)
    stability_section(page, a, arrays, Figure)
    friendliness_section(page, a, arrays, Figure)
    if a.get("notes"):
        page.h("Notes")
        page.raw("<ul>" + "".join(f"<li>{esc(n)}</li>" for n in a["notes"]) + "</ul>")
    if a.get("runs"):
        page.h("Runs")
        page.raw('<div class="scroll">' + records_table(a["runs"]) + "</div>")
    return page


def _verdict_cell(c: Mapping) -> str:
    if verdict(c) == INSUFFICIENT:
        return '<span class="info"><b>insufficient data</b></span>'
    return verdict_html(c)
