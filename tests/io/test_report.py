"""railmj report: one self-contained HTML page of a study or of an assessment."""

from __future__ import annotations

import base64
import json
import re
import shutil
import sys

import pytest

from railmj.optimise import run_job
from tests.assess.quick import quick_assessment
from tests.clihelp import railmj
from tests.optimise.jobs import LY2, quiet, ride_job

IMG = 'src="data:image/png;base64,'
DATA_URI = re.compile(r"data:image/png;base64,[A-Za-z0-9+/=]+")


def _page(path):
    text = path.read_text(encoding="utf-8")
    # base64 text can hold any four letters by chance ("http" about once per 17 M
    # characters), so links are looked for outside the embedded images
    return text, DATA_URI.sub("", text)


def _self_contained(text, rest):
    assert IMG in text
    assert "http" not in rest and "//" not in rest.replace("<!DOCTYPE html>", "")
    for tag in ("<script", "<link", "@import", "url("):
        assert tag not in rest, tag


def _images_match_files(text, html_path):
    """Every embedded image is one of the PNG files written beside the page."""
    pngs = {p.read_bytes() for p in html_path.parent.glob(f"{html_path.stem}_*.png")}
    found = [base64.b64decode(m[len("data:image/png;base64,") :]) for m in DATA_URI.findall(text)]
    assert found and all(f in pngs for f in found)
    assert len(pngs) == len(found)
    return len(found)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    ly1 = {"layout": "Ly1", "parameters": {"lateral.c": {"min": 1e3, "max": 1e5, "unit": "N s/m"}}}
    run_job(ride_job(max_evals=12, searches=[ly1, LY2]), out, workers=1, log=quiet, replay=False)
    return out


def test_report_of_a_study(study, tmp_path):
    html = tmp_path / "pages" / "study.html"  # its folder is created
    r = railmj("report", study, "--out", html)
    assert r.returncode == 0, r.stderr
    text, rest = _page(html)
    _self_contained(text, rest)
    assert _images_match_files(text, html) >= 1  # the convergence figure
    summary = json.loads((study / "summary.json").read_text())
    for heading in ("Ranking", "Stop reasons", "Convergence", "Parameters of the best designs"):
        assert f"<h2>{heading}</h2>" in text
    assert rest.count("<table") >= 4
    for row in summary["searches"]:
        assert f"<td>{row['search']}</td>" in text
        for reason in row["stop"]:
            assert reason in text
        for path in row["parameters"]:
            assert path in text
    # the ranking lists the searches in rank order
    first, second = summary["ranking"]
    assert text.index(f"<td>1</td><td>{first}</td>") < text.index(f"<td>2</td><td>{second}</td>")


def test_report_renders_extra_tables_and_sweeps_generically(study, tmp_path):
    """A sweep or trade-off job's summary holds tables and sweep values of its own; the
    report shows them without knowing them."""
    d = tmp_path / "study"
    shutil.copytree(study, d)
    s = json.loads((d / "summary.json").read_text())
    s["tradeoff_table"] = [
        {"Kx": 5e5, "layout": "Ly4", "tgamma_mean": 12.5},
        {"Kx": 1e6, "layout": "Ly4", "tgamma_mean": 17.25},
    ]
    s["sweep"] = {"longitudinal.Kx": {"values": [5e5, 1e6], "unit": "N/m"}}
    for i, row in enumerate(s["searches"]):
        row["group"] = "Ly"
        row["sweep"] = {"longitudinal.Kx": [5e5, 1e6][i]}
        row["assess"] = {"curving": {"tgamma_mean": [12.5, 17.25][i]}}
        row["constraints"] = [{"speed": 31.0, "conicity": 0.3, "ratio": 0.9, "margin": 0.2}]
    (d / "summary.json").write_text(json.dumps(s))
    r = railmj("report", d)
    assert r.returncode == 0, r.stderr
    text, rest = _page(d / "report.html")
    _self_contained(text, rest)
    assert "<h3>tradeoff_table</h3>" in text and "<th>tgamma_mean</th>" in text
    assert "<td>17.25</td>" in text
    assert "constraints" in text and "<th>margin</th>" in text
    assert "Against the swept longitudinal.Kx" in text
    assert (d / "report_tradeoff.png").is_file()
    assert _images_match_files(text, d / "report.html") >= 3


@pytest.mark.slow_without_native
def test_report_of_a_quick_assessment(tmp_path_factory, tmp_path):
    folder, _ = quick_assessment(tmp_path_factory)
    a = json.loads((folder / "assessment.json").read_text())
    html = tmp_path / "assessment.html"
    r = railmj("report", folder, "--out", html)
    assert r.returncode == 0, r.stderr
    text, rest = _page(html)
    _self_contained(text, rest)
    n = _images_match_files(text, html)
    assert n >= 8  # RMS, PSD, two spectrograms, peaks, curve Y/Q and forces, stability...
    assert "<h2>Checks</h2>" in text
    import html as h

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


def test_report_without_matplotlib_says_so(study, tmp_path):
    """A matplotlib that cannot be imported (a stub first on the path) stands for one
    that is not installed."""
    stub = tmp_path / "stub" / "matplotlib"
    stub.mkdir(parents=True)
    (stub / "__init__.py").write_text("raise ImportError('No module named matplotlib')\n")
    import os
    import subprocess

    env = {**os.environ, "PYTHONPATH": str(tmp_path / "stub")}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "railmj.cli",
            "report",
            str(study),
            "--out",
            str(tmp_path / "x.html"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert "matplotlib" in r.stderr and "railmj[viz]" in r.stderr
    assert not (tmp_path / "x.html").exists()


def test_report_of_a_folder_without_results(tmp_path):
    r = railmj("report", tmp_path)
    assert r.returncode == 2 and "neither assessment.json" in r.stderr
    r = railmj("report", tmp_path / "missing")
    assert r.returncode == 2 and "does not exist" in r.stderr
    (tmp_path / "summary.json").write_text('{"job": 1}')
    r = railmj("report", tmp_path)
    assert r.returncode == 2 and "not the summary of a railmj optimise study" in r.stderr
