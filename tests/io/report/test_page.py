"""railmj.io.report.page: the cells, tables and figures of a report page, and the page
itself (one self-contained HTML document)."""

from __future__ import annotations

import base64
import math

import pytest

from railmj.io.report.page import (
    Page,
    cell,
    esc,
    flatten,
    load_matplotlib,
    num,
    plain,
    records_table,
    safe_name,
    table_html,
    verdict_html,
)
from tests.io.report.pages import assert_self_contained, read_page


@pytest.mark.parametrize(
    "value,unit,text",
    [
        (None, "", "–"),
        (True, "", "yes"),
        (False, "", "no"),
        (3, "kg", "3 kg"),
        (0.0, "m", "0 m"),
        (12.345678, "m/s", "12.35 m/s"),
        (1.0e-4, "", "1.000e-04"),
        (2.5e6, "N/m", "2.500e+06 N/m"),
        (math.nan, "m", "–"),  # no NaN shown as a value
        (math.inf, "N/m", "∞ N/m"),
        (-math.inf, "", "−∞"),
        ("a<b", "", "a&lt;b"),
    ],
)
def test_num_formats_numbers_with_their_unit(value, unit, text):
    assert num(value, unit) == text


def test_cells_tables_and_records_are_escaped_and_flattened():
    assert esc('<a href="x">') == "&lt;a href=&quot;x&quot;&gt;"
    assert plain({"a": 0.123456, "b": {"c": 2}}) == "{a=0.1235, b={c=2}}"
    assert cell({"k": 1.5, "s": "<"}) == "k=1.5, s=&lt;"
    assert cell([1.0, 2.25]) == "1, 2.25"
    assert table_html(["a<", "b"], [["1", "2"]], cls="c") == (
        '<table class="c"><thead><tr><th>a&lt;</th><th>b</th></tr></thead>'
        "<tbody><tr><td>1</td><td>2</td></tr></tbody></table>"
    )
    out: dict = {}
    flatten("", {"a": {"b": 1, "c": {}}, "d": 2}, out)
    assert out == {"a.b": 1, "a.c": {}, "d": 2}
    # the union of the records' (flattened) keys, in order of first appearance; a key
    # a record lacks is an empty cell
    t = records_table([{"x": 1, "n": {"y": 2}}, {"z": 3, "x": 4}])
    assert t.startswith("<table><thead><tr><th>x</th><th>n.y</th><th>z</th></tr>")
    assert "<tr><td>1</td><td>2</td><td>–</td></tr><tr><td>4</td><td>–</td><td>3</td></tr>" in t


def test_verdicts_and_names():
    assert verdict_html({"status": "unstable", "passed": True}) == (
        '<span class="unstable">UNSTABLE</span>'
    )
    assert verdict_html({"passed": None}) == '<span class="info">info</span>'
    assert verdict_html({"passed": True}) == '<span class="pass">pass</span>'
    assert verdict_html({"passed": False}) == '<span class="fail">FAIL</span>'
    assert safe_name("a_y@cog, 33.5 m/s") == "a_y_cog__33_5_m_s"
    assert len(safe_name("x" * 100)) == 40


def test_a_page_embeds_its_figures_and_needs_nothing_else(tmp_path):
    _, Figure = load_matplotlib()
    page = Page("t <1>")
    page.h("Part")
    page.p("text")
    page.table(["a"], [["1"]])
    fig = Figure(figsize=(2, 1))
    fig.add_subplot().plot([0, 1], [0, 1])
    page.figure("line", fig, "a line")
    ((name, png),) = page.figures
    assert name == "line" and png[:8] == b"\x89PNG\r\n\x1a\n"
    path = tmp_path / "p.html"
    path.write_text(page.html(), encoding="utf-8")
    text, rest = read_page(path)
    assert_self_contained(text, rest)
    assert base64.b64encode(png).decode("ascii") in text  # the same image, embedded
    assert "<title>t &lt;1&gt;</title>" in text and "<h2>Part</h2>" in text
    assert text.index("<h2>Part</h2>") < text.index("<p>text</p>") < text.index("<figure>")
