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


def _synopsis() -> dict[str, set[str]]:
    """The README's command-line synopsis: the options each command lists."""
    text = (ROOT / "README.md").read_text()
    block = text.split("## Command line", 1)[1].split("```", 2)[1]
    opts: dict[str, set[str]] = {}
    cmd = None
    for line in block.splitlines():
        m = re.match(r"railmj ([a-z-]+)", line)
        if m:
            cmd = m.group(1)
            opts.setdefault(cmd, set())
        if cmd and line.strip():
            opts[cmd] |= set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", line))
    opts.pop("--version", None)
    return opts


def test_the_readme_synopsis_lists_every_command_and_option_of_the_parser():
    """Every command of ``railmj --help`` and every option of its ``--help`` is in the
    README's synopsis, and the synopsis lists no option the parser does not have."""
    import argparse

    from railmj.cli.main import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    readme = _synopsis()
    assert set(sub.choices) == set(readme) - {"--version"}
    for name, parser in sub.choices.items():
        have = {o for a in parser._actions for o in a.option_strings if o.startswith("--")}
        assert readme[name] == have - {"--help"}, name
