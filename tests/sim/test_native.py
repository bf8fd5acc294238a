"""railmj.sim.native: the C path's own parts. With the extension: the linearisation's
central differences in C give the bits of the Python loop, and a kept plan is used only
while it reads the current tables. Always: switched off by RAILMJ_NATIVE=0 the path says
why and does nothing, and the pointer scan that finds mjData's time finds a word where
it lies (and only at a word boundary).
"""

import ctypes
import struct

import numpy as np
import pytest

from railmj.sim import native
from tests.sim.suspensions import LY6


@pytest.mark.native
def test_c_difference_loop_equals_the_python_loop():
    """The linearisation's central differences over the state in C give the same bits
    as the Python loop they replace (same operations, same order), and run."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim import native
    from railmj.vehicles import load_vehicle_params

    lat = dict(LY6)
    for params in (
        load_vehicle_params(None, {"suspension": {"lateral": lat}}),
        load_vehicle_params(None, {"contact": {"kind": "profiles"}}, "four-axle"),
    ):
        veh = vehicle_at(params, 31.0)
        fast = linearise(veh)
        plan = veh._linearisation
        assert plan.path == "native" and native._forward_skip() is not None
        plan.c_loop = False
        try:
            ref = linearise(veh)
        finally:
            plan.c_loop = True
        for m in ("A", "B0", "B1", "C", "D0", "D1"):
            np.testing.assert_array_equal(getattr(fast, m), getattr(ref, m), err_msg=m)
        assert np.abs(fast.A).max() > 0


@pytest.mark.native
def test_a_kept_native_plan_is_used_only_while_it_reads_the_current_tables():
    """The linearisation keeps its native plan across candidates; ``reads`` must refuse
    it once any table it points to is another array (a new contact table, new loads)
    or was copied on the way in (then in-place changes would not reach the C code)."""
    from railmj.analysis.linear import linearise, vehicle_at
    from railmj.sim import native
    from railmj.vehicles import load_vehicle_params

    veh = vehicle_at(load_vehicle_params(None, {"contact": {"kind": "profiles"}}), 30.0)
    linearise(veh)
    plan = veh._linearisation
    ft, d = plan.ft, plan.d
    kept = plan._native_plan
    assert kept is not None and kept.reads(ft, d)
    linearise(veh)
    assert plan._native_plan is kept  # used again: nothing changed
    tab = ft.prof_tab[0]
    ft.prof_tab[0] = tab.copy()
    assert not kept.reads(ft, d)
    ft.prof_tab[0] = tab
    assert kept.reads(ft, d)
    F = ft.F
    ft.F = F.copy()
    assert not kept.reads(ft, d)
    ft.F = F
    other = native.NativeForces(d, ft)
    other._copied = True  # as if an array had needed a copy
    assert not other.reads(ft, d)
    assert not kept.reads(ft, type(d)(veh.model))  # another MjData


def test_switched_off_the_native_path_says_why_and_does_nothing(monkeypatch):
    monkeypatch.setenv(native.SWITCH, "0")
    monkeypatch.setattr(native, "_FORWARD_SKIP", [])  # its answer is kept: keep it out
    assert not native.available()
    assert native.reason_unavailable() == f"switched off by {native.SWITCH}=0"
    assert native._module() is None
    # the contact points and the C difference loop decline, the callers use Python
    assert native.profile_points(None, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) is None
    out = np.zeros((2, 1))
    assert native.central_columns(None, None, np.zeros(1), 0, out, 1e-6) is False
    assert not np.any(out)


def test_the_pointer_scan_finds_an_aligned_word_only():
    """_scan_pointer returns the byte offset from a base address of the first 8-byte
    word equal to a value, counting only words at a multiple of 8 from the base."""
    value = 0x0123456789ABCDEF
    buf = ctypes.create_string_buffer(4 * native._PAGE)
    base = ctypes.addressof(buf) + 16
    word = struct.pack("<Q", value)
    ctypes.memmove(base + 203, word, 8)  # misaligned: not a word of the struct
    ctypes.memmove(base + 1000, word, 8)
    assert native._scan_pointer(base, value) == 1000
