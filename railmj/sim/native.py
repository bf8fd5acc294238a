"""The native (C) wheel-rail force path, and how a run hands its tables to it.

``railmj.sim._native`` is a small C extension built at install (optional: without a C
compiler railmj uses the Python path of :mod:`railmj.sim.forces`, which it is tested
against bit for bit). Its callback is a plain C function installed as MuJoCo's
``mjcb_control``: no Python runs during a step, so ``mujoco.rollout`` steps a whole run
in C, on several threads if asked.

A run's *plan* is an int64 array of the addresses of everything the callback reads and
writes (the MjData's arrays and ``time``, the load and wheelset tables) and their sizes;
the callback finds the plan of the MjData it is called with. The plan's arrays must
outlive its registration, which :class:`NativeForces` guarantees.

MuJoCo's Python bindings give the addresses of MjData's arrays but not of its scalar
``time``; it is found once per process in the struct (a few words before the first
pointer into MjData's buffer) by writing known values and reading them back. If that
fails, the native path is off and the Python path is used.

``RAILMJ_NATIVE=0`` in the environment switches the native path off (the extension is
then not even imported): every run takes the Python path, as without a C compiler.
"""

from __future__ import annotations

import ctypes
import os
import struct
from functools import cache

import mujoco
import numpy as np

from railmj.core.native_plan import LAYOUT, PLAN_SLOTS, POINT_VALUES, STATUS, WS_TAB

__all__ = [
    "POINT_VALUES",
    "SWITCH",
    "NativeForces",
    "available",
    "central_columns",
    "contact_forces",
    "profile_points",
    "reason_unavailable",
]

_CALLBACK_TYPE = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)
_PAGE = 4096
_MAX_SCAN = 1 << 26  # 64 MiB: far beyond any mjData header


#: the environment variable that switches the native path off (value ``0``)
SWITCH = "RAILMJ_NATIVE"


def _switched_off() -> bool:
    return os.environ.get(SWITCH, "").strip() == "0"


def _module():
    if _switched_off():
        return None
    try:
        from railmj.sim import _native
    except ImportError:
        return None
    return _native


def _scan_pointer(base: int, value: int) -> int | None:
    """Byte offset from ``base`` of the first 8-byte word equal to ``value``, reading
    whole pages from ``base``'s page on (so never past the page holding the word)."""
    start = base - base % _PAGE
    target = struct.pack("<Q", value)
    for page in range(start, base + _MAX_SCAN, _PAGE):
        chunk = ctypes.string_at(page, _PAGE)
        i = chunk.find(target)
        while i >= 0:
            if (page + i - base) % 8 == 0 and page + i >= base:
                return page + i - base
            i = chunk.find(target, i + 1)
    return None


@cache
def _time_offset() -> int | None:
    """Offset of ``mjData.time`` from the struct's address, checked, or None."""
    m = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><joint type='slide'/><geom size='.1'/></body>"
        "</worldbody></mujoco>"
    )
    d = mujoco.MjData(m)
    off = _scan_pointer(d._address, d.qpos.ctypes.data)
    if off is None or off < 64:
        return None
    # time lies a few words before the first pointer into the buffer (the buffer's own
    # address or qpos, which starts it): find it by value, then check it twice more
    window = 64 * 8
    lo = max(0, off - window)
    magic = 1234.5678125
    d.time = magic
    words = np.frombuffer(ctypes.string_at(d._address + lo, off - lo), dtype=np.float64)
    hits = np.flatnonzero(words == magic)
    if hits.size != 1:
        return None
    toff = lo + 8 * int(hits[0])
    for probe in (-0.0625, 3.0e7, 0.0):
        d.time = probe
        if ctypes.c_double.from_address(d._address + toff).value != probe:
            return None
    return toff


def reason_unavailable() -> str | None:
    """Why the native path is off (None when it is available)."""
    if _switched_off():
        return f"switched off by {SWITCH}=0"
    return _reason_unavailable()


@cache
def _reason_unavailable() -> str | None:
    if _module() is None:
        return "the C extension railmj.sim._native is not built (no C compiler at install?)"
    if getattr(_module(), "PLAN_LAYOUT", None) != LAYOUT:
        return (
            "the built C extension's plan layout is not railmj/core/native_plan.py's "
            '(rebuild it: pip install -e ".[dev]")'
        )
    if _time_offset() is None:
        return "this MuJoCo's mjData layout was not recognised"
    return None


def available() -> bool:
    """Whether the native force path can be used in this process."""
    return reason_unavailable() is None


def callback():
    """The C callback as a ctypes function pointer for ``mujoco.set_mjcb_control``."""
    return _CALLBACK_TYPE(_module().callback_address())


def _addr(a: np.ndarray) -> int:
    return int(a.ctypes.data)


_DTYPES = {"double": np.float64, "int64_t": np.int64}

#: the ForceTables arrays a plan points to (:data:`railmj.core.native_plan.PLAN_SLOTS`):
#: attribute -> (dtype, name in messages); the profile contact's node tables
#: (``ft.prof_tab``, a list) come on top
_PLAN_ARRAYS = {
    s.source: (_DTYPES[s.ctype.replace("const ", "").rstrip(" *")], s.member)
    for s in PLAN_SLOTS
    if s.kind == "ptr" and not s.source.startswith("data") and s.source != "tables"
}
#: arrays the caller changes in place while the plan is registered: never copied
_LIVE = tuple(s.member for s in PLAN_SLOTS if s.live)


def _plan_sources(ft) -> list:
    """The arrays of ``ft`` a plan of it reads, in one order."""
    return [getattr(ft, a) for a in _PLAN_ARRAYS] + [t for t in ft.prof_tab if t is not None]


def _word(slot, d: mujoco.MjData, ft, kept: dict, tables: np.ndarray) -> int:
    """The plan's word of ``slot`` (:class:`railmj.core.native_plan.Slot`)."""
    src = slot.source
    if src == "data":
        return d._address
    if src == "data.time":
        return d._address + _time_offset()
    if src.startswith("data."):
        return _addr(getattr(d, src[5:]))
    if src == "tables":
        return _addr(tables)
    if src.startswith("len:"):
        return int(kept[src[4:]].shape[0])
    if slot.kind == "int":
        return int(getattr(ft, src))
    if slot.kind == "dbl":
        return int(np.array([getattr(ft, src)], dtype=np.float64).view(np.int64)[0])
    return _addr(kept[src])


class NativeForces:
    """The plan of one run on one MjData; ``register()``/``unregister()`` it around the
    stepping (the arrays it points to are kept alive by this object)."""

    #: the C callback that reads the registered plans (:func:`callback`), for
    #: :func:`railmj.core.callbacks.native_callback` to install
    c_callback = staticmethod(callback)

    def __init__(self, d: mujoco.MjData, ft):
        self.d = d
        self._sources = _plan_sources(ft)  # ft's arrays as the plan found them
        self._copied = False

        # the C code reads these arrays live: a caller may change their values in place
        # (the linear analysis writes its inputs so), not their shapes
        def keep(a, dtype, name):
            out = np.ascontiguousarray(a, dtype=dtype)
            if out is not a and name in _LIVE:
                raise ValueError(f"native plan: {name} must be C-contiguous {dtype.__name__}")
            self._copied |= out is not a
            return out

        k = {a: keep(getattr(ft, a), dtype, name) for a, (dtype, name) in _PLAN_ARRAYS.items()}
        nws = k["ws_idx"].shape[0]
        tabs = [None if t is None else keep(t, np.float64, "prof_tab") for t in ft.prof_tab]
        pt = np.array([0 if t is None else _addr(t) for t in tabs], dtype=np.int64)
        nmax = int(ft.nmax)
        self._scalars = (float(ft.inv_half), nmax)
        rows = (nmax + 1, len(WS_TAB) * nws)
        if k["F"].shape != (nmax + 1, k["dofs"].size) or k["ws_tab"].shape != rows:
            raise ValueError("native plan: table shapes do not match")
        bw, pp = k["box_ws"], k["prof_par"]
        if (
            k["box_tab"].shape != (nmax + 1, 2 * bw.size)
            or pp.shape[0] != nws
            or k["ws_kind"].size != nws
        ):
            raise ValueError("native plan: contact table shapes do not match")
        self.keep = [*k.values(), pt, *tabs]
        plan = np.zeros(1 + len(PLAN_SLOTS), dtype=np.int64)
        plan[0] = LAYOUT
        plan[1:] = [_word(s, d, ft, k, pt) for s in PLAN_SLOTS]
        self.plan = plan

    def reads(self, ft, d: mujoco.MjData) -> bool:
        """Whether this plan reads ``ft``'s arrays as they are now, on ``d``: every
        array the same object it was built from and none copied on the way (then value
        changes made in place reach the C code), so it can be used again."""
        if d is not self.d or self._copied:
            return False
        now = _plan_sources(ft)
        same = len(now) == len(self._sources) and all(
            a is b for a, b in zip(now, self._sources, strict=True)
        )
        return same and (self._scalars == (float(ft.inv_half), int(ft.nmax)))

    @classmethod
    def from_tables(cls, ft, d: mujoco.MjData) -> NativeForces:
        """The plan of the force tables ``ft`` on ``d``."""
        return cls(d, ft)

    def register(self) -> None:
        _module().register(_addr(self.plan))

    def unregister(self) -> None:
        _module().unregister(self.d._address)


_FORWARD_SKIP: list = []  # [address or None] once known


def _forward_skip() -> int | None:
    """Address of ``mj_forwardSkip`` in the MuJoCo library the bindings run, or None.

    The library file beside the bindings is opened by ctypes; it counts as the same
    library only if its ``mjcb_control`` holds the native callback while a native run
    has installed it (the caller's block: checked once, then kept), so a call through
    the address runs the callbacks a run installs. Outside such a block the answer is
    None, and asked again next time."""
    if _FORWARD_SKIP:
        return _FORWARD_SKIP[0]
    import glob
    import os

    if not available():
        _FORWARD_SKIP.append(None)
        return None
    pkg = os.path.dirname(mujoco.__file__)
    libs = sorted(glob.glob(os.path.join(pkg, "libmujoco.so*")))
    libs += sorted(glob.glob(os.path.join(pkg, "libmujoco*.dylib")))
    try:
        lib = ctypes.CDLL(libs[0])
        fn = ctypes.cast(lib.mj_forwardSkip, ctypes.c_void_p).value
        slot = ctypes.c_void_p.in_dll(lib, "mjcb_control")
    except (IndexError, OSError, AttributeError, ValueError):
        _FORWARD_SKIP.append(None)
        return None
    if slot.value != _module().callback_address():
        # not inside a native block, or another copy of the library: no answer now
        # (the caller runs its own loop), asked again next time
        return None
    _FORWARD_SKIP.append(int(fn) if fn else None)
    return _FORWARD_SKIP[0]


def central_columns(m, d, vec: np.ndarray, skip: int, out: np.ndarray, step: float) -> bool:
    """Central differences of ``d.qacc`` and ``d.act_dot`` over the entries of ``vec``
    (``d.qpos``, ``d.qvel`` or ``d.act``), each at ``+-step``, written to the columns of
    ``out`` (nv + na rows, a view with unit column stride), in C. False (nothing done)
    where the C loop is not available; the caller then runs its own loop."""
    fwd = _forward_skip()
    if fwd is None or not hasattr(_module(), "central_columns"):
        return False
    if out.strides[1] != 8 or out.shape != (d.qacc.size + d.act_dot.size, vec.size):
        raise ValueError("central_columns: out must be (nv + na, n) with unit column stride")
    _module().central_columns(
        fwd, m._address, d._address, d._address + _time_offset(), _addr(vec), vec.size,
        int(skip), _addr(d.qacc), d.qacc.size, _addr(d.act_dot), d.act_dot.size, _addr(out),
        out.strides[0] // 8, float(step),
    )  # fmt: skip
    return True


def profile_points(contact, yr, psi, ydot, psidot, kap, dW, dM):
    """The contact points of a :class:`~railmj.contact.profile_wheelset.ProfileWheelset` at n
    states, computed by the native force code (the outputs of a run, as its callback
    computed its forces): ``(values (n, 2, 2, len(POINT_VALUES)), status (5,))``, or
    ``None`` where the native path is not available. ``status[0]`` is non-zero where a
    sample lifts a wheel (2) or leaves the table (1); the caller then takes the
    reference path, which raises with the message."""
    mod = _module()
    if not available() or not hasattr(mod, "profile_points"):
        return None
    ins = [np.ascontiguousarray(np.ravel(v), dtype=np.float64) for v in np.broadcast_arrays(
        yr, psi, ydot, psidot, kap, dW, dM
    )]  # fmt: skip
    n = ins[0].size
    par = np.ascontiguousarray(contact.native_parameters(), dtype=np.float64)
    tab = np.ascontiguousarray(contact._t["nodes"], dtype=np.float64)
    out = np.empty((n, 2, 2, len(POINT_VALUES)))
    status = np.zeros(len(STATUS))
    mod.profile_points(
        _addr(par), _addr(tab), n, *(_addr(v) for v in ins), _addr(out), _addr(status)
    )
    return out, status


def contact_forces(contact, yr, psi, ydot, psidot, curvature, dW, dM) -> dict:
    """A profile contact's points (``ProfileWheelset.contact_forces`` of
    :mod:`railmj.contact.profile_wheelset`) computed by the native force code where it
    is built and handles the contact's law (the same operations, equal to the NumPy
    reference to round-off); elsewhere, and for
    a sample the native code stops on (a wheel lifting, a shift beyond the table), the
    reference, which raises with the message."""
    from railmj.contact.profile_wheelset import with_resultants

    res = (
        None
        if contact.law == "fastsim"
        else profile_points(contact, yr, psi, ydot, psidot, curvature, dW, dM)
    )
    if res is None or res[1][0]:
        return contact.contact_forces(yr, psi, ydot, psidot, curvature, dW, dM)
    inputs = (yr, psi, ydot, psidot, curvature, dW, dM)
    shape = np.broadcast_shapes(*(np.shape(v) for v in inputs))
    pts = res[0].reshape(shape + (2, 2, len(POINT_VALUES)))
    return with_resultants({k: pts[..., i] for i, k in enumerate(POINT_VALUES)})
