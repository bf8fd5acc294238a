"""The README's two commands are the ones .ci/run executes, and the CLI answers."""

import re
from pathlib import Path

from tests.clihelp import railmj as _railmj

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Set up and run (two commands)", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.*?)\n```", section, flags=re.S)


def test_readme_has_two_commands_and_ci_runs_them():
    cmds = _readme_commands()
    assert len(cmds) == 2, cmds
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    for cmd in cmds:
        assert cmd.strip() in [line.strip() for line in ci], f"{cmd!r} not in .ci/run"


def test_cli_version_and_help():
    import railmj

    r = _railmj("--version")
    assert r.returncode == 0 and railmj.__version__ in r.stdout
    r = _railmj("--help")
    assert r.returncode == 0
    for cmd in ["check-model", "validate", "demo"]:
        assert cmd in r.stdout


def test_cli_check_model_lists_parts():
    r = _railmj("check-model", "mjcf/two_mass_b/model.xml", "--json")
    assert r.returncode == 0, r.stderr
    import json

    info = json.loads(r.stdout)
    assert {j["name"] for j in info["joints"]} == {"x1", "x2"}
    assert info["warnings"] == {}


def test_cli_check_model_bad_input():
    r = _railmj("check-model", "does/not/exist.xml")
    assert r.returncode == 2 and "does not exist" in r.stderr
    bad = ROOT / "tests" / "_bad_model.xml"
    bad.write_text("<mujoco><worldbody><body><joint type='slide'/></body></worldbody></mujoco>")
    try:
        r = _railmj("check-model", str(bad))
        assert r.returncode == 2 and "does not compile" in r.stderr
    finally:
        bad.unlink()


def test_cli_validate_two_mass_json():
    import json

    r = _railmj("validate", "two-mass", "--json", "--quick")
    assert r.returncode == 0, r.stdout + r.stderr
    out = json.loads(r.stdout)
    assert out["passed"] and len(out["checks"]) >= 10
    for c in out["checks"]:
        assert c["error"] <= c["tolerance"] or c["at_least"]
