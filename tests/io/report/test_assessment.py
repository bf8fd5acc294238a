"""railmj.io.report.assessment: an assessment's page (the verdict, every check, the
sections of its cases, the notes and the runs)."""

from __future__ import annotations

import html as h
import json

import pytest

from tests.assess.quick import quick_assessment
from tests.clihelp import railmj
from tests.io.report.pages import assert_self_contained, images_match_files, read_page


@pytest.mark.slow_without_native
def test_report_of_a_quick_assessment(tmp_path_factory, tmp_path):
    folder, _ = quick_assessment(tmp_path_factory)
    a = json.loads((folder / "assessment.json").read_text())
    html = tmp_path / "assessment.html"
    r = railmj("report", folder, "--out", html)
    assert r.returncode == 0, r.stderr
    text, rest = read_page(html)
    assert_self_contained(text, rest)
    n = images_match_files(text, html)
    assert n >= 8  # RMS, PSD, two spectrograms, peaks, curve Y/Q and forces, stability...
    assert "<h2>Checks</h2>" in text
    for c in a["checks"]:
        assert h.escape(c["name"]) in text
    assert text.count('class="pass"') + text.count('class="fail"') >= sum(
        1 for c in a["checks"] if c["passed"] is not None and c["status"] == "ok"
    )
    for heading in ("Ride against speed", "Peak counting", "Curve transition", "Kink in a steady "
                    "curve", "Stability", "Track friendliness"):  # fmt: skip
        assert f"<h2>{heading}</h2>" in text
    if a["status"] == "unstable":
        assert "UNSTABLE" in text
        for u in a["unstable"]:
            assert h.escape(u["reason"]) in text
