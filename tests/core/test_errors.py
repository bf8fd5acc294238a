"""railmj.core.errors: every error is a RailmjError and also the matching built-in type
(the module docstring's contract); a non-finite output anywhere in a result tree is
named by its path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.core import errors as E

BUILTIN = {
    E.ParameterError: ValueError,
    E.ConfigError: ValueError,
    E.NetworkError: ValueError,
    E.ModelError: ValueError,
    E.TrackError: ValueError,
    E.DataFileNotFoundError: FileNotFoundError,
    E.SimulationError: RuntimeError,
    E.ResourceError: ValueError,
    E.OutputError: OSError,
}


@pytest.mark.parametrize("cls", list(BUILTIN), ids=lambda c: c.__name__)
def test_every_error_is_a_railmj_error_and_its_builtin(cls):
    assert issubclass(cls, E.RailmjError) and issubclass(cls, BUILTIN[cls])
    with pytest.raises(BUILTIN[cls]):
        raise cls("x")


def test_check_finite_tree_names_the_path_of_the_first_bad_value():
    good = {"a": 1, "b": [1.0, None, {"c": 2j}], "n": True, "arr": np.ones(3), "s": "nan"}
    E.check_finite_tree(good, "run")
    cases = [
        ({"a": {"b": [0.0, math.nan]}}, "a.b[1]"),
        ({"x": 1 + math.inf * 1j}, "x"),
        ([{"k": -math.inf}], "[0].k"),
    ]
    for tree, path in cases:
        with pytest.raises(E.SimulationError) as info:
            E.check_finite_tree(tree, "sweep")
        msg = str(info.value)
        assert msg.startswith("sweep diverged") and f"output {path} is" in msg, msg
        assert "no result was written" in msg
    with pytest.raises(E.SimulationError, match=r"output m has non-finite values"):
        E.check_finite_tree({"m": np.array([1.0, np.nan])}, "run")
