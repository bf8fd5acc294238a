"""railmj.analysis.linear, the documented entry point of the linear analysis: each name
it exports is the very object of the module its docstring says holds it (one
definition, no copies), and it exports nothing else."""

import pytest

from railmj.analysis import compiled, linear, linearisation, stability, statespace

HOMES = {
    compiled: ["vehicle_at"],
    linearisation: ["linearise"],
    statespace: ["COMPONENTS", "Mode", "VehicleStateSpace"],
    stability: ["CriticalSpeed", "critical_speed", "least_damped"],
}


@pytest.mark.parametrize("home", HOMES, ids=lambda m: m.__name__.rsplit(".", 1)[1])
def test_each_name_is_its_home_modules_object(home):
    for name in HOMES[home]:
        assert getattr(linear, name) is getattr(home, name), name
        assert f":mod:`{home.__name__}`" in linear.__doc__, home.__name__


def test_it_exports_the_names_of_its_homes_only():
    assert sorted(linear.__all__) == sorted(n for names in HOMES.values() for n in names)
