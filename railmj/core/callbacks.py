"""MuJoCo callbacks, installed and removed safely.

``mujoco.set_mjcb_*`` callbacks are process-global (and hold the GIL): railmj only
installs them inside :func:`control_callback`, which restores the previous callback on
exit, even on error, so two simulations never see each other's forces.

The C force callback (:func:`native_callback`) is one function for every run: it finds
each run's plan by its MjData. Native runs therefore share its installation: the first
to enter installs it, the last to leave restores what was there, and runs on several
threads step at once. A Python callback (:func:`control_callback`) waits until no
native run is in progress and keeps the others out while its block lasts.

Compiling a model also runs ``mj_forward`` (``mj_setConst``), so it calls whatever
``mjcb_control`` is installed: :func:`compile_spec` compiles with no Python callback of
another thread's run installed (the C callback ignores an MjData it does not know).

``mjcb_control`` runs inside every ``mj_forward`` — at each RK4 stage — after positions
and velocities (tendon lengths and velocities included) and before actuation, which is
where railmj evaluates state- and time-dependent forces (wheel–rail contact, track
input, the controls that make spring–damper pairs exact).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import mujoco
import numpy as np

from railmj.core.errors import SimulationError

__all__ = ["NetworkControls", "compile_spec", "control_callback", "native_callback"]

_COND = threading.Condition()  # guards the installed mjcb_control and the count below
_NATIVE = {"users": 0, "prev": None}  # native blocks in progress; what they replaced
_COMPILING = {"users": 0}  # compile_spec calls in progress


@contextmanager
def control_callback(fn: Callable[[mujoco.MjModel, mujoco.MjData], None]) -> Iterator[None]:
    """Install ``fn`` as ``mjcb_control`` for the duration of the ``with`` block (once no
    native run is in progress; none starts before the block ends).

    A Python exception raised inside the callback cannot cross MuJoCo's C code, so it is
    stored and re-raised when the block exits (MuJoCo prints it and continues
    otherwise); the wrapper also stops calling ``fn`` after the first failure.
    """
    errors: list[BaseException] = []

    def wrapped(m, d):
        if errors:
            return
        try:
            fn(m, d)
        except BaseException as exc:  # noqa: BLE001 - re-raised on exit
            errors.append(exc)

    with _COND:
        _COND.wait_for(lambda: _NATIVE["users"] == 0 and _COMPILING["users"] == 0)
        prev = mujoco.get_mjcb_control()
        mujoco.set_mjcb_control(wrapped)
        try:
            yield
        finally:
            mujoco.set_mjcb_control(prev)
    if errors:
        exc = errors[0]
        if isinstance(exc, SimulationError):
            raise exc
        raise exc


def compile_spec(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """``spec.compile()`` while no Python callback block (:func:`control_callback`) is in
    progress on another thread: compiling calls ``mj_forward``, which would call that
    run's callback with this model (and fail both). Waits for such a block to end and
    keeps new ones out; native runs and other compilations go on meanwhile."""
    with _COND:  # a Python callback block holds _COND for its whole run
        _COMPILING["users"] += 1
    try:
        return spec.compile()
    finally:
        with _COND:
            _COMPILING["users"] -= 1
            if _COMPILING["users"] == 0:
                _COND.notify_all()


@contextmanager
def _native_installed(plans) -> Iterator[None]:
    """The C callback installed (shared with every other native block) and ``plans``
    registered, for the duration of the ``with`` block (the plans name their callback:
    ``c_callback``, so this layer imports none of the force code above it)."""
    fn = plans[0].c_callback()
    done = []
    with _COND:
        if _NATIVE["users"] == 0:
            _NATIVE["prev"] = mujoco.get_mjcb_control()
            mujoco.set_mjcb_control(fn)
        _NATIVE["users"] += 1
        try:
            for plan in plans:
                plan.register()
                done.append(plan)
        except BaseException:
            _release(done)
            raise
    try:
        yield
    finally:
        with _COND:
            _release(done)


def _release(plans) -> None:
    # under _COND: unregister, and restore the previous callback after the last user
    for plan in plans:
        plan.unregister()
    _NATIVE["users"] -= 1
    if _NATIVE["users"] == 0:
        mujoco.set_mjcb_control(_NATIVE["prev"])
        _NATIVE["prev"] = None
        _COND.notify_all()


def native_callback(plan):
    """The C force callback (:mod:`railmj.sim.native`) with ``plan`` registered for its
    MjData, for the duration of the ``with`` block (unregistered on exit, even on error;
    the callback stays installed while other native runs use it)."""
    return _native_installed([plan])


class NetworkControls:
    """Per-stage controls of realised networks: each spring–damper pair's actuator
    follows its tendon's length (see :mod:`railmj.networks.realise`)."""

    def __init__(self, networks: Sequence) -> None:
        acts = [n.maxwell_actuators for n in networks]
        tens = [n.maxwell_tendons for n in networks]
        self.actuators = np.concatenate(acts) if acts else np.zeros(0, dtype=int)
        self.tendons = np.concatenate(tens) if tens else np.zeros(0, dtype=int)

    def __bool__(self) -> bool:
        return bool(self.actuators.size)

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        d.ctrl[self.actuators] = d.ten_length[self.tendons]
