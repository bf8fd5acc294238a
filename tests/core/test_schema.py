"""railmj.core.schema: the one validation layer (its module and class docstrings are the
contract): every field type accepts what it documents and refuses the rest with a
message naming the field, the value and the unit; bounds open or closed; defaults filled;
unknown and missing keys; nested schemas; the command-line type."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from railmj.core import schema as S
from railmj.core.errors import ConfigError, ParameterError
from railmj.core.schema import (
    REQUIRED,
    Choice,
    Flag,
    Int,
    Names,
    Num,
    NumList,
    Table,
    Text,
    cli_type,
    is_number,
    validate,
)


def _refused(exc_type, fn, *fragments):
    with pytest.raises(exc_type) as info:
        fn()
    msg = str(info.value)
    for f in fragments:
        assert f in msg, (f, msg)
    return msg


# ------------------------------------------------------------------ is_number


@pytest.mark.parametrize("v", [0, -3, 2.5, math.inf, math.nan, 10**30])
def test_numbers_are_numbers(v):
    assert is_number(v)


@pytest.mark.parametrize("v", [True, False, "1", None, [1], {"a": 1}, 1j])
def test_booleans_strings_and_containers_are_not(v):
    assert not is_number(v)


# ------------------------------------------------------------------------- Num


def test_num_returns_a_float_of_the_value():
    got = Num("m").check("x", 3)
    assert got == 3.0 and type(got) is float


@pytest.mark.parametrize("v", [True, False, "3", None, [3]])
def test_num_refuses_non_numbers_naming_field_value_and_unit(v):
    _refused(ConfigError, lambda: Num("m/s").check("sim.speed", v), "sim.speed", repr(v), "[m/s]")


@pytest.mark.parametrize("v", [math.nan, math.inf, -math.inf])
def test_num_refuses_non_finite(v):
    _refused(ParameterError, lambda: Num("N").check("k", v), "k", "finite", "[N]", repr(v))


def test_inf_ok_takes_plus_inf_only():
    spec = Num("N/m", inf_ok=True, lo=0.0)
    assert spec.check("k", math.inf) == math.inf
    _refused(ParameterError, lambda: spec.check("k", -math.inf), "finite")
    _refused(ParameterError, lambda: spec.check("k", math.nan), "finite")


@pytest.mark.parametrize(
    "spec,ok,bad,want",
    [
        (Num("m", lo=0.0), [0.0, 1e9], [-1e-12], ">= 0"),
        (Num("m", lo=0.0, lo_open=True), [1e-300], [0.0, -1.0], "> 0"),
        (Num("m", hi=2.0), [2.0, -1e9], [2.0000001], "<= 2"),
        (Num("m", hi=2.0, hi_open=True), [1.999], [2.0], "< 2"),
        (Num("m", lo=0.0, hi=1.0), [0.0, 1.0], [-0.1, 1.1], "in [0, 1]"),
        (Num("m", lo=0.0, hi=1.0, lo_open=True), [1.0], [0.0], "in (0, 1]"),
        (Num("m", lo=0.0, hi=1.0, hi_open=True), [0.0], [1.0], "in [0, 1)"),
    ],
)
def test_num_bounds_open_and_closed(spec, ok, bad, want):
    for v in ok:
        assert spec.check("x", v) == v
    for v in bad:
        msg = _refused(ParameterError, lambda v=v: spec.check("x", v), "x", want, "[m]")
        assert f"got {v!r} m" in msg


def test_auto_is_taken_only_where_allowed():
    assert Num("s", auto=True).check("dt", "auto") == "auto"
    _refused(ConfigError, lambda: Num("s", auto=True).check("dt", "AUTO"), 'or "auto"', "'AUTO'")
    msg = _refused(ConfigError, lambda: Num("s").check("dt", "auto"), "dt", "[s]")
    assert '"auto"' not in msg


# ------------------------------------------------------------------------- Int


def test_int_takes_integral_floats_and_refuses_the_rest():
    assert Int().check("n", 2.0) == 2 and type(Int().check("n", 2.0)) is int
    for v in (2.5, True, "2", math.inf, math.nan, None):
        _refused(ConfigError, lambda v=v: Int().check("n", v), "n", "integer", repr(v))


@pytest.mark.parametrize(
    "spec,ok,bad,want",
    [
        (Int(lo=1), [1, 10**12], [0], ">= 1"),
        (Int(hi=5), [5, -7], [6], "<= 5"),
        (Int(lo=0, hi=3, unit="count"), [0, 3], [-1, 4], "in [0, 3] [count]"),
    ],
)
def test_int_bounds_are_inclusive(spec, ok, bad, want):
    for v in ok:
        assert spec.check("n", v) == v
    for v in bad:
        _refused(ParameterError, lambda v=v: spec.check("n", v), "n", want, repr(v))


# --------------------------------------------------------------------- NumList


def test_numlist_checks_every_item_with_its_index():
    spec = NumList(Num("s", lo=0.0))
    assert spec.check("w", (1, 2.5)) == [1.0, 2.5]
    _refused(ParameterError, lambda: spec.check("w", [1.0, -2.0]), "w[1]", ">= 0", "[s]")
    _refused(ConfigError, lambda: spec.check("w", [1.0, True]), "w[1]", "True")
    _refused(ConfigError, lambda: spec.check("w", 1.0), "w", "list of numbers", "[s]")
    _refused(ConfigError, lambda: spec.check("w", "12"), "w", "'12'")


def test_numlist_lengths():
    _refused(ConfigError, lambda: NumList(Num("m"), length=2).check("p", [1]), "2 values", "[1]")
    assert NumList(Num("m"), length=2).check("p", [1, 2]) == [1.0, 2.0]
    _refused(ConfigError, lambda: NumList(Num("m"), min_length=2).check("p", [1]), "at least 2")
    _refused(ConfigError, lambda: NumList(Num("m"), max_length=1).check("p", [1, 2]), "at most 1")


# -------------------------------------------------------- Choice, Text, Names, Flag, Table


def test_choice_lists_the_options():
    spec = Choice(("rk4", "euler"))
    assert spec.check("i", "rk4") == "rk4"
    for v in ("RK4", 1, None):
        _refused(ConfigError, lambda v=v: spec.check("i", v), "i", "['rk4', 'euler']", repr(v))


def test_text_names_flag_table():
    assert Text().check("p", "a.csv") == "a.csv"
    _refused(ConfigError, lambda: Text().check("p", 5), "p", "string", "5")
    assert Names().check("n", ("a", "b")) == ["a", "b"]
    _refused(ConfigError, lambda: Names().check("n", ["a", 1]), "n", "list of names")
    _refused(ConfigError, lambda: Names().check("n", "ab"), "n", "'ab'")
    assert Flag().check("f", False) is False
    for v in (0, 1, "true", None):
        _refused(ConfigError, lambda v=v: Flag().check("f", v), "f", "true or false", repr(v))
    assert Table().check("t", {"a": 1}) == {"a": 1}
    _refused(ConfigError, lambda: Table().check("t", [1]), "t", "table", "[1]")


# -------------------------------------------------------------------- validate

SCHEMA = {
    "speed": Num("m/s", default=31.0, lo=0.0, lo_open=True),
    "mass": Num("kg"),  # required
    "note": Text(default=None),
    "inner": {"k": Num("N/m", default=1.0e6, lo=0.0), "n": Int(default=3)},
}


def test_validate_fills_defaults_and_leaves_out_none_defaults():
    out = validate({"mass": 1000}, SCHEMA)
    assert out == {"speed": 31.0, "mass": 1000.0, "inner": {"k": 1.0e6, "n": 3}}
    assert "note" not in out


def test_validate_does_not_change_its_input():
    data = {"mass": 1000, "inner": {"n": 5}}
    validate(data, SCHEMA)
    assert data == {"mass": 1000, "inner": {"n": 5}}


def test_missing_required_key_names_field_and_unit():
    _refused(ConfigError, lambda: validate({}, SCHEMA, "veh."), "veh.mass [kg] is missing")
    assert REQUIRED is Num("kg").default


def test_unknown_key_lists_the_known_keys():
    _refused(
        ConfigError,
        lambda: validate({"mass": 1, "spede": 3}, SCHEMA, "sim."),
        "'sim.spede'",
        "known keys of sim:",
        str(sorted(SCHEMA)),
    )


def test_nested_schema_prefixes_the_field_names():
    _refused(ParameterError, lambda: validate({"mass": 1, "inner": {"k": -1}}, SCHEMA, "v."),
             "v.inner.k", ">= 0", "[N/m]")  # fmt: skip
    _refused(ConfigError, lambda: validate({"mass": 1, "inner": {"q": 1}}, SCHEMA),
             "'inner.q'", "['k', 'n']")  # fmt: skip
    _refused(ConfigError, lambda: validate({"mass": 1, "inner": 5}, SCHEMA), "inner", "table", "5")


def test_a_non_table_is_refused_at_the_top_level():
    _refused(ConfigError, lambda: validate([1], SCHEMA), "the top level", "table", "[1]")


def test_booleans_are_not_numbers_in_validate():
    _refused(ConfigError, lambda: validate({"mass": True}, SCHEMA), "mass", "number", "True")


# ---------------------------------------------------------------------- cli_type


def test_cli_type_checks_as_the_config_field():
    parse = cli_type(Num("s", lo=0.0, lo_open=True), "--duration")
    assert parse("2.5") == 2.5
    assert parse.__name__ == "duration"
    for text, want in [("nan", "finite"), ("0", "> 0"), ("abc", "a number [s]")]:
        with pytest.raises(argparse.ArgumentTypeError) as info:
            parse(text)
        assert want in str(info.value) and not str(info.value).startswith("--duration")
    with pytest.raises(argparse.ArgumentTypeError, match=r"an integer \[-\]"):
        cli_type(Int(lo=1), "--seed")("1.5")
    assert cli_type(Int(lo=1), "--seed")("7") == 7


def test_list_and_table_defaults_are_fresh_copies():
    schema = {"window": NumList(Num("s"), default=[]), "extra": Table(default={})}
    first = validate({}, schema)
    first["window"].append(1.0)
    first["extra"]["x"] = 1
    assert validate({}, schema) == {"window": [], "extra": {}}
    assert schema["window"].default == [] and schema["extra"].default == {}


@pytest.mark.parametrize("v", [0, -2.5, 1e300, np.float64(3.0), np.array(2.0), np.int64(7)])
def test_check_finite_returns_a_float_of_numbers_numpy_s_too(v):
    """Single values go through the same Num check as config values (a string or a bool
    is not a number, as in a config file)."""
    got = S.check_finite("k", v, "N/m")
    assert type(got) is float and got == float(v)


@pytest.mark.parametrize(
    "v,want",
    [(math.nan, "finite"), (math.inf, "finite"), (-math.inf, "finite"), ("abc", "a number"),
     ("4.5", "a number"), (True, "a number"), (None, "a number"), ([1], "a number")],
)  # fmt: skip
def test_check_finite_refuses_naming_field_value_and_unit(v, want):
    with pytest.raises(ParameterError) as info:
        S.check_finite("suspension.k", v, "N/m")
    msg = str(info.value)
    assert "suspension.k" in msg and want in msg and "[N/m]" in msg and repr(v) in msg


def test_check_positive_bounds():
    assert S.check_positive("m", 2, "kg") == 2.0
    assert S.check_positive("c", 0.0, "N s/m", allow_zero=True) == 0.0
    with pytest.raises(ParameterError, match=r"m must be > 0 \[kg\], got 0 kg"):
        S.check_positive("m", 0, "kg")
    with pytest.raises(ParameterError, match=r"c must be >= 0 \[N s/m\], got -1.0 N s/m"):
        S.check_positive("c", -1.0, "N s/m", allow_zero=True)
    with pytest.raises(ParameterError, match="finite"):
        S.check_positive("m", math.inf, "kg")


def test_single_value_checks_are_the_num_and_int_checks():
    """check_int, check_in_range and check_nu give the messages of Int and Num."""
    assert S.check_int("n", np.int64(3), minimum=1) == 3
    with pytest.raises(ParameterError, match=r"n must be an integer >= 1 \[-\], got 0"):
        S.check_int("n", 0, minimum=1)
    with pytest.raises(ParameterError, match=r"scale must be in \(0, 1\] \[-\], got 2.0 -"):
        S.check_in_range("scale", 2.0, "-", 0.0, 1.0)
    with pytest.raises(ParameterError, match=r"nu must be in \[0, 0.5\) \[-\], got 0.5 -"):
        S.check_nu(0.5)


def test_a_mistyped_key_or_choice_gets_a_did_you_mean():
    """An unknown key or choice names the closest known one; a name unlike any gets
    no guess."""
    assert S.did_you_mean("sped", ["speed", "duration"]) == " (did you mean 'speed'?)"
    assert S.did_you_mean("xyz", ["speed", "duration"]) == ""
    schema = {"speed": S.Num("m/s"), "law": S.Choice(("linear", "polach"), default="linear")}
    with pytest.raises(
        ConfigError, match=r"unknown key 'simulation.sped' \(did you mean 'speed'\?\)"
    ):
        S.validate({"sped": 3.0}, schema, "simulation.")
    with pytest.raises(ConfigError, match=r"got 'polack' \(did you mean 'polach'\?\)"):
        S.validate({"speed": 3.0, "law": "polack"}, schema, "contact.")
    with pytest.raises(ConfigError, match=r"'track.seeed' \(did you mean 'seed'\?\)"):
        S.check_keys({"seeed": 1}, {"seed": None, "kind": None}, "track.")


def test_a_message_echoes_a_long_value_cut_to_its_start_and_size():
    """A list of a million numbers is refused naming the field and its size, not in a
    message of megabytes."""
    with pytest.raises(ConfigError) as info:
        S.Num("m").check("track.length", [0.5] * 1_000_000)
    msg = str(info.value)
    assert len(msg) < 200 and "track.length" in msg and "1000000 items" in msg
    assert S.shown([1, 2]) == "[1, 2]"
