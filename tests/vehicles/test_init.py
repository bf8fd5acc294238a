"""railmj.vehicles (its __init__): load_vehicle_params' memo of checked vehicle tables
gives what a fresh load gives, still refuses bad values, and keys a relative data-file
path by the folder it is resolved in.
"""

import pytest


def test_vehicle_table_reuse_equals_a_fresh_load_and_still_checks_values():
    """load_vehicle_params serves a call that differs from an earlier one only in element
    values from that call's checked table: the result must be what a fresh load gives,
    and a bad value must still be refused (the same check as a fresh load)."""
    import railmj.vehicles as V
    from railmj.core.errors import RailmjError

    def over(c):
        return {"suspension": {"lateral": {"layout": "Ly2", "c": c, "bp": 300.0}}}

    V._TEMPLATES.clear()
    first = V.load_vehicle_params(None, over(1.0e4))
    assert len(V._TEMPLATES) == 1
    reused = V.load_vehicle_params(None, over(2.5e4))
    V._TEMPLATES.clear()
    fresh = V.load_vehicle_params(None, over(2.5e4))
    assert reused == fresh and reused != first
    assert reused["suspension"]["lateral"]["c"] == 2.5e4
    V.load_vehicle_params(None, over(1.0e4))  # the template again
    for bad in (-1.0, float("nan"), True):
        with pytest.raises(RailmjError, match="lateral"):
            V.load_vehicle_params(None, over(bad))


def test_vehicle_table_reuse_tells_the_same_relative_path_in_two_folders(tmp_path, monkeypatch):
    """The memo of vehicle tables keys a relative data-file path by the folder it is
    resolved in: the same name in another working directory is another file."""
    import os
    import shutil

    import railmj.vehicles as V
    from railmj.core.paths import mjcf_path

    src = mjcf_path("two_axle")
    stamp = 1_700_000_000_000_000_000  # one modification time for both files [ns]
    for name, mass in (("a", "3.0e4"), ("b", "3.1e4")):  # the same size
        d = tmp_path / name
        shutil.copytree(src, d / "veh")
        f = d / "veh" / "vehicle.toml"
        text = f.read_text()
        assert "[carbody]\nmass = 3.0e4" in text
        f.write_text(text.replace("[carbody]\nmass = 3.0e4", f"[carbody]\nmass = {mass}", 1))
        os.utime(f, ns=(stamp, stamp))
    V._TEMPLATES.clear()
    monkeypatch.chdir(tmp_path / "a")
    a = V.load_vehicle_params("veh/vehicle.toml")
    monkeypatch.chdir(tmp_path / "b")
    b = V.load_vehicle_params("veh/vehicle.toml")
    assert (a["carbody"]["mass"], b["carbody"]["mass"]) == (3.0e4, 3.1e4)
