"""The import paths of railmj 0.2 (flat layout) still import, as aliases of the modules
that hold the code now (``railmj/_moved.py``, docs/architecture.md)."""

import importlib
import subprocess
import sys

import pytest

from railmj._moved import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_path_is_a_view_of_the_new_module(old):
    alias = importlib.import_module(old)
    new = importlib.import_module(MOVED[old])
    names = [n for n in getattr(new, "__all__", dir(new)) if not n.startswith("__")]
    assert names, f"{MOVED[old]} has no names to compare"
    for name in names:
        assert getattr(alias, name) is getattr(new, name), f"{old}.{name}"


def test_every_alias_target_is_a_real_module_and_no_old_path_is_one():
    for old, new in MOVED.items():
        spec = importlib.util.find_spec(new)
        assert spec is not None and spec.origin and spec.origin.endswith(".py"), new
        assert not importlib.util.find_spec(old).origin, f"{old} is still a real module"


def test_simulate_stays_the_function_after_importing_the_old_module_path():
    # in a fresh process: importing the old module path sets the package attribute
    code = (
        "import railmj.simulate, railmj\n"
        "from railmj.run.simulate import simulate\n"
        "r = railmj.simulate({'track': {'kind': 'random', 'seed': 1, 'length': 300.0},"
        " 'simulation': {'duration': 1.0, 'settle': 0.5}})\n"
        "s = simulate({'track': {'kind': 'random', 'seed': 1, 'length': 300.0},"
        " 'simulation': {'duration': 1.0, 'settle': 0.5}})\n"
        "assert r.rms_lateral_accel() == s.rms_lateral_accel() > 0\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
