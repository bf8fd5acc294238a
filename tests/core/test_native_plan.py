"""The native plan's layout has one definition (railmj/core/native_plan.py): the C header is
generated from it, the C code defines none of it again, and the built extension, the
Python plan and the force tables all follow it."""

import re
from pathlib import Path

import pytest

from railmj.core import native_plan as plan
from railmj.sim import native

SIM = Path(native.__file__).parent


def test_the_c_header_is_the_one_the_table_gives():
    """setup.py writes railmj/sim/_native_plan.h from the table before compiling; the
    committed header must be that one (else rebuild: pip install -e ".[dev]")."""
    assert (SIM / "_native_plan.h").read_text() == plan.header()


def test_the_c_code_defines_nothing_of_the_table_again():
    src = (SIM / "_native.c").read_text()
    assert '#include "_native_plan.h"' in src
    generated = set(re.findall(r"^#define (\w+)", plan.header(), flags=re.M))
    defined = set(re.findall(r"^\s*#define (\w+)", src, flags=re.M))
    assert not generated & defined
    assert not re.search(r"I\[[1-9]\d*\]", src)  # slots are read through PLAN_SLOTS only
    assert re.search(r"PLAN_SLOTS\(PLAN_MEMBER", src) and re.search(r"PLAN_SLOTS\(GET_", src)


def test_the_slots_name_arrays_the_force_tables_have():
    from railmj.sim.forces import ForceTables

    fields = set(ForceTables.__dataclass_fields__)
    for s in plan.PLAN_SLOTS:
        src = s.source.removeprefix("len:")
        if not src.startswith("data") and src != "tables":
            assert src in fields, s
    assert {a for a in native._PLAN_ARRAYS} <= fields
    assert len({s.member for s in plan.PLAN_SLOTS}) == len(plan.PLAN_SLOTS)


@pytest.mark.native
def test_the_built_extension_and_a_run_plan_follow_the_table():
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.vehicles import load_vehicle_params

    assert native._module().PLAN_LAYOUT == plan.LAYOUT
    veh = vehicle_at(load_vehicle_params(None, {"contact": {"kind": "profiles"}}), 30.0)
    linearise(veh)
    kept = veh._linearisation._native_plan
    assert kept.plan.size == 1 + len(plan.PLAN_SLOTS) and kept.plan[0] == plan.LAYOUT
    assert veh.wheelsets[0].contact.native_parameters().__len__() == len(plan.NATIVE_PARAMETERS)
