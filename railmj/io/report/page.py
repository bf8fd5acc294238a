"""The page of a report: one self-contained HTML page (:class:`Page`) with its figures
embedded, and the helpers that write its cells, tables and figures."""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Mapping, Sequence
from typing import Any

from railmj.core.errors import RailmjError


class MissingDependencyError(RailmjError, ImportError):
    """An optional package a command needs is not installed."""


def load_matplotlib():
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


def esc(x: Any) -> str:
    return html.escape(str(x), quote=True)


def num(v: Any, unit: str = "") -> str:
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
        return esc(v)
    return esc(f"{s} {unit}".strip())


def cell(v: Any) -> str:
    if isinstance(v, Mapping):
        return esc(", ".join(f"{k}={plain(x)}" for k, x in v.items()))
    if isinstance(v, list | tuple):
        return esc(", ".join(plain(x) for x in v))
    return num(v)


def plain(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{k}={plain(x)}" for k, x in v.items()) + "}"
    return str(v)


def table_html(headers: Sequence[str], rows: Sequence[Sequence[str]], cls: str = "") -> str:
    """An HTML table; ``rows`` hold already-escaped cell HTML."""
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in rows)
    c = f' class="{cls}"' if cls else ""
    return f"<table{c}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def records_table(records: Sequence[Mapping]) -> str:
    """Any list of records as a table: the union of their keys (nested tables
    flattened to dotted keys), in order of first appearance."""
    flat = []
    for r in records:
        f: dict[str, Any] = {}
        flatten("", r, f)
        flat.append(f)
    keys: list[str] = []
    for f in flat:
        for k in f:
            if k not in keys:
                keys.append(k)
    return table_html(keys, [[cell(f.get(k)) for k in keys] for f in flat])


def flatten(prefix: str, v: Any, out: dict) -> None:
    if isinstance(v, Mapping) and v and len(out) < 400:
        for k, x in v.items():
            flatten(f"{prefix}.{k}" if prefix else str(k), x, out)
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


class Page:
    def __init__(self, title: str):
        self.title = title
        self.parts: list[str] = []
        self.figures: list[tuple[str, bytes]] = []

    def h(self, text: str, level: int = 2) -> None:
        self.parts.append(f"<h{level}>{esc(text)}</h{level}>")

    def p(self, text_html: str) -> None:
        self.parts.append(f"<p>{text_html}</p>")

    def raw(self, html_text: str) -> None:
        self.parts.append(html_text)

    def table(self, headers, rows) -> None:
        self.parts.append('<div class="scroll">' + table_html(headers, rows) + "</div>")

    def figure(self, name: str, fig, caption: str) -> None:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
        png = buf.getvalue()
        self.figures.append((name, png))
        b64 = base64.b64encode(png).decode("ascii")
        self.parts.append(
            f'<figure><img alt="{esc(caption)}" src="data:image/png;base64,{b64}">'
            f"<figcaption>{esc(caption)}</figcaption></figure>"
        )

    def html(self) -> str:
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{esc(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{esc(self.title)}</h1>" + "\n".join(self.parts) + "</body></html>\n"
        )


def new_fig(Figure, w: float = 7.5, h: float = 4.0):
    fig = Figure(figsize=(w, h), layout="constrained")
    return fig, fig.add_subplot()


def safe_name(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name)[:40]


def verdict_html(c: Mapping) -> str:
    if c.get("status") == "unstable":
        return '<span class="unstable">UNSTABLE</span>'
    if c.get("passed") is None:
        return '<span class="info">info</span>'
    return '<span class="pass">pass</span>' if c["passed"] else '<span class="fail">FAIL</span>'


def finish_figure(
    page: Page, figure: tuple, xlabel: str, ylabel: str, caption: str, *, legend_size: int = 7
) -> None:
    """Label, grid and legend the axes of ``figure`` ``(name, fig, ax)`` and add it to
    ``page`` with ``caption``."""
    name, fig, ax = figure
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=legend_size)
    page.figure(name, fig, caption)
