"""railmj.core.tables: TOML loading, ``--set`` overrides, merging and copying config
trees, writing TOML (the module and function docstrings are the contract)."""

from __future__ import annotations

import math
import sys

import pytest

from railmj.core.errors import ConfigError, DataFileNotFoundError
from railmj.core.tables import apply_overrides, deep_merge, load_toml, parse_set, to_toml, tree_copy

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


# ------------------------------------------------------------------- parse_set


@pytest.mark.parametrize(
    "item,path,value",
    [
        ("speed=31", ["speed"], 31),
        ("vehicle.suspension.lateral.k=2e6", ["vehicle", "suspension", "lateral", "k"], 2e6),
        ('a.b="Ly4"', ["a", "b"], "Ly4"),
        ("a=Ly4", ["a"], "Ly4"),  # a bare word that is not TOML: a string
        ("a=true", ["a"], True),
        ("t.times=[2, 1, 6, 1]", ["t", "times"], [2, 1, 6, 1]),
        ("x=a=b", ["x"], "a=b"),  # split at the first '='
        (" k =  5 ", ["k"], 5),
        ("v=inf", ["v"], math.inf),
        ("x={y=1}", ["x"], {"y": 1}),
    ],
)
def test_parse_set(item, path, value):
    assert parse_set(item) == (path, value)


@pytest.mark.parametrize(
    "item,fragment",
    [("speed", "dotted.key=value"), ("=3", "dotted names"), ("a..b=3", "'a..b'"),
     (".a=1", "'.a'")],
)  # fmt: skip
def test_parse_set_refuses(item, fragment):
    with pytest.raises(ConfigError, match=".*" + fragment.replace(".", r"\.")):
        parse_set(item)


# -------------------------------------------------------------- apply_overrides


def test_overrides_create_tables_and_leave_the_input_alone():
    cfg = {"track": {"kind": "random", "seed": 1}, "simulation": 5}
    out = apply_overrides(cfg, ["track.seed=4", "vehicle.contact.creep=half", "simulation.x=1"])
    assert out == {
        "track": {"kind": "random", "seed": 4},
        "vehicle": {"contact": {"creep": "half"}},
        "simulation": {"x": 1},  # a scalar in the way is replaced by a table
    }
    assert cfg == {"track": {"kind": "random", "seed": 1}, "simulation": 5}


def test_later_overrides_win():
    assert apply_overrides({}, ["a=1", "a=2"]) == {"a": 2}


def test_unknown_override_key_names_it_and_lists_the_known_keys():
    allowed = {"simulation": {"speed": None, "duration": None}, "track": {}}
    assert apply_overrides({}, ["simulation.speed=3"], allowed) == {"simulation": {"speed": 3}}
    with pytest.raises(ConfigError) as info:
        apply_overrides({}, ["simulation.sped=3"], allowed)
    msg = str(info.value)
    assert "'simulation.sped'" in msg and "'sped'" in msg and "of simulation" in msg
    assert "['duration', 'speed']" in msg
    with pytest.raises(ConfigError, match=r"top level; known keys: \['simulation', 'track'\]"):
        apply_overrides({}, ["simlation.speed=3"], allowed)


def test_a_mistyped_override_key_gets_a_did_you_mean():
    """``--set`` checks its keys as the validation layer does: the closest known key."""
    allowed = {"simulation": {"speed": None, "duration": None}, "track": {}}
    with pytest.raises(ConfigError, match=r"\(did you mean 'speed'\?\)$"):
        apply_overrides({}, ["simulation.sped=3"], allowed)
    with pytest.raises(ConfigError, match=r"\(did you mean 'simulation'\?\)$"):
        apply_overrides({}, ["simlation.speed=3"], allowed)


# ------------------------------------------------------- tree_copy, deep_merge


def test_tree_copy_shares_nothing():
    tree = {"a": [1, {"b": [2.0, None]}], "c": (True, "x"), "d": {"e": {}}}
    got = tree_copy(tree)
    assert got == tree
    got["a"][1]["b"].append(3)
    got["d"]["e"]["f"] = 1
    assert tree == {"a": [1, {"b": [2.0, None]}], "c": (True, "x"), "d": {"e": {}}}


def test_deep_merge_update_wins_and_shares_nothing():
    base = {"a": {"x": 1, "y": [1, 2]}, "b": 2, "c": {"k": 1}}
    upd = {"a": {"y": [3], "z": {"q": 1}}, "c": 5, "d": {"n": 1}}
    out = deep_merge(base, upd)
    assert out == {"a": {"x": 1, "y": [3], "z": {"q": 1}}, "b": 2, "c": 5, "d": {"n": 1}}
    out["a"]["y"].append(9)
    out["a"]["z"]["q"] = 2
    out["d"]["n"] = 2
    assert base == {"a": {"x": 1, "y": [1, 2]}, "b": 2, "c": {"k": 1}}
    assert upd == {"a": {"y": [3], "z": {"q": 1}}, "c": 5, "d": {"n": 1}}
    # a table replacing a scalar and a scalar replacing a table
    assert deep_merge({"a": 1}, {"a": {"b": 2}}) == {"a": {"b": 2}}


# -------------------------------------------------------------------- to_toml

TREE = {
    "name": "two-axle",
    "n": 3,
    "x": 0.1,
    "big": 1e300,
    "flag": False,
    "list": [1.5, 2, "a"],
    "quote": 'say "hi" \\ there',
    "inf": math.inf,
    "vehicle": {
        "suspension": {"lateral": {"layout": "Ly4", "k": 2.0e6}, "empty": {}},
        "lateral.c": 7.0,
    },
    "tracks": [{"kind": "kink", "amplitude": 0.01}, {"kind": "random", "seed": 1}],
}


def test_to_toml_round_trips_through_a_toml_reader():
    text = to_toml(TREE)
    assert text.endswith("\n")
    assert tomllib.loads(text) == TREE


def test_to_toml_floats_read_back_bit_exactly():
    values = {f"v{i}": x for i, x in enumerate([0.1 + 0.2, 1 / 3, 2.0**-1074, -0.0, 1e22])}
    back = tomllib.loads(to_toml(values))
    for k, x in values.items():
        assert back[k] == x and math.copysign(1.0, back[k]) == math.copysign(1.0, x)


def test_to_toml_refuses_what_toml_cannot_hold():
    with pytest.raises(ConfigError, match=r"cannot write .*object"):
        to_toml({"a": object()})
    with pytest.raises(ConfigError, match="None"):
        to_toml({"a": None})


# ------------------------------------------------------------------ load_toml


def test_load_toml_reads_and_returns_a_fresh_copy(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(to_toml(TREE), encoding="utf-8")
    first = load_toml(p)
    assert first == TREE
    first["vehicle"]["suspension"]["lateral"]["k"] = -1.0  # a caller changing its copy
    assert load_toml(p) == TREE
    p.write_text('name = "changed"\n', encoding="utf-8")  # changed: read again
    assert load_toml(str(p)) == {"name": "changed"}


@pytest.mark.parametrize(
    "content,fragments",
    [
        (b"a = [1,\n", ["my file", "is not valid TOML"]),
        (b'a = "\xff\xfe"\n', ["my file", "UTF-8"]),
    ],
)
def test_load_toml_refuses_bad_content_naming_the_file(tmp_path, content, fragments):
    p = tmp_path / "bad.toml"
    p.write_bytes(content)
    with pytest.raises(ConfigError) as info:
        load_toml(p, "my file")
    for f in fragments + [str(p)]:
        assert f in str(info.value)


def test_load_toml_missing_file_or_folder(tmp_path):
    with pytest.raises(DataFileNotFoundError, match="does not exist"):
        load_toml(tmp_path / "nowhere.toml", "vehicle.file")
    with pytest.raises(DataFileNotFoundError, match="vehicle.file .* is a folder"):
        load_toml(tmp_path, "vehicle.file")
