"""The quick assessment the assess and report tests share (a support module, no tests)."""

import json
from pathlib import Path
from types import SimpleNamespace

from tests.clihelp import ROOT, railmj

EXAMPLE = ROOT / "examples" / "assess_four_axle.toml"


#: the quick assessment the tests share (test_report.py too): the example, quick, with
#: the sweep cut to 33.5-44.7 m/s and one friendliness curve, to keep the suite short
QUICK_SETS = (
    "assess.speeds=[33.5, 44.7]",
    "assess.friendliness.radii=[600.0]",
    "assess.friendliness.cant_heights=[0.15]",
    "assess.friendliness.speeds=[26.8]",
)


def quick_assessment(tmp_path_factory) -> tuple[Path, object]:
    """Run the shared quick assessment once per test session; ``(folder, process)``."""
    base = tmp_path_factory.getbasetemp() / "shared_quick_assessment"
    done = base / "assessment.json"
    rc_file = base.parent / "shared_quick_assessment.rc"
    if not done.is_file():
        args = ["assess", str(EXAMPLE), "--quick", "--out", str(base)]
        for s in QUICK_SETS:
            args += ["--set", s]
        r = railmj(*args)
        assert done.is_file(), r.stdout + r.stderr
        rc_file.write_text(json.dumps({"rc": r.returncode, "out": r.stdout, "err": r.stderr}))
    return base, SimpleNamespace(**json.loads(rc_file.read_text()))
