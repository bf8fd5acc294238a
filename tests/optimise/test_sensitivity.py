"""optimise/two_axle_sensitivity.py reproduces docs/studies.md's table ("Study 2: what
the gains depend on") from the committed runs in optimise/results/study2_sensitivity,
so the documented table can be re-checked without re-running the searches."""

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "optimise" / "two_axle_sensitivity.py"
DOCS = ROOT / "docs" / "studies.md"
SECTION = "### Study 2: what the gains depend on"


@pytest.fixture(scope="module")
def script():
    import sys

    sys.path.insert(0, str(SCRIPT.parent))  # the script imports its sibling, as when run
    try:
        spec = importlib.util.spec_from_file_location("two_axle_sensitivity", SCRIPT)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(SCRIPT.parent))
    return mod


def _docs_table() -> str:
    text = DOCS.read_text()
    assert SECTION in text, f"{DOCS} has no section {SECTION!r}"
    section = text.split(SECTION, 1)[1].split("\n## ", 1)[0].split("\n### ", 1)[0]
    first = section.index("| ride track, measure |")
    lines = []
    for line in section[first:].splitlines():
        if not line.startswith("|"):
            break
        lines.append(line)
    return "\n".join(lines)


def test_the_script_reproduces_the_documented_table(script, capsys):
    assert script.main([]) == 0
    assert capsys.readouterr().out.strip() == _docs_table()


def test_the_study_row_repeats_study_2s_searches(script):
    # the sensitivity job's "study" variant is study 2's set-up: its gains at the default
    # Kx are the ones study 2's table gives (from the full 312-search run)
    study = _docs_table().splitlines()[2].split(" | ")
    assert study[0].startswith("| random, seed 1") and study[2] == "1"
    text = DOCS.read_text()
    hall = re.search(r"\| Ly1 \+ HALL bush \(Lx2\) \| ([\d.]+) %", text).group(1)
    ly6 = re.search(r"\| Ly6 \| ([\d.]+) %", text).group(1)
    assert (study[4], study[5]) == (f"{hall} %", f"{ly6} %")


def test_a_bound_is_marked_and_groups_parse(script):
    assert script.parse_group("Ly1+Lx2 narrow seed 3") == ("Ly1+Lx2", "narrow", 3)
    assert script.parse_group("Ly6+Lx1") == ("Ly6+Lx1", "", 1)
    assert script._value(1.0e5, 1.0e4, 1.0e5, 1e3, "kN s/m") == "100* kN s/m"
    assert script._value(4.2e4, 1.0e4, 1.0e5, 1e3, "kN s/m") == "42 kN s/m"
