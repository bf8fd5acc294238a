"""Helpers shared by the benchmark scripts (not a benchmark itself).

Importing this module sets one BLAS thread per process (``OPENBLAS_NUM_THREADS`` and
the others of :data:`railmj.core.constants.BLAS_THREAD_VARS`, unless the user set them), as
the ``railmj`` command line and the optimiser's worker processes do; it must be
imported before NumPy. Every script prints a header with the machine's cores and load,
so a reader can judge how loaded it was, and one verdict line per target: ``met``,
``met (marginal: ...)`` or ``NOT met``.
"""

from __future__ import annotations

import os
import statistics
import sys

from railmj.core.constants import BLAS_THREAD_VARS  # no NumPy import (railmj is lazy)

for _var in BLAS_THREAD_VARS:
    os.environ.setdefault(_var, "1")

#: a target counts as met only marginally when the median is within this fraction of it
MARGIN = 0.10


def machine_line() -> str:
    """Cores, load average and BLAS threads: the conditions of the measurement."""
    try:
        load = "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:  # pragma: no cover
        load = "load average unknown"
    blas = os.environ.get("OPENBLAS_NUM_THREADS", "?")
    return (
        f"machine: {os.cpu_count()} cores, {load} (1, 5, 15 min) at start; "
        f"BLAS threads per process: {blas}; Python {sys.version.split()[0]}"
    )


def median(xs) -> float:
    return statistics.median(list(xs))


def verdict(value: float, target: float, upper: bool = True, samples=None) -> tuple[bool, str]:
    """``(met, text)`` for ``value <= target`` (``upper``) or ``value >= target``.

    Marginal: the median meets the target but lies within :data:`MARGIN` of it, or
    some of the paired repetitions ``samples`` (the per-repetition values) miss it.
    """
    met = value <= target if upper else value >= target
    if not met:
        return False, "NOT met"
    notes = []
    if (upper and value > target * (1 - MARGIN)) or (not upper and value < target * (1 + MARGIN)):
        notes.append(f"within {MARGIN:.0%} of the target")
    if samples is not None:
        xs = list(samples)
        miss = sum(1 for x in xs if (x > target if upper else x < target))
        if miss:
            notes.append(f"{miss} of {len(xs)} repetitions miss it")
    if notes:
        return True, "met (marginal: " + "; ".join(notes) + ")"
    return True, "met"


def target_line(
    what: str, value: float, target: float, upper: bool = True, samples=None, fmt: str = "{:.3g}"
) -> tuple[bool, str]:
    """One printed verdict line: ``target: WHAT <= T: measured V -> met``."""
    ok, text = verdict(value, target, upper, samples)
    op = "<=" if upper else ">="
    return ok, f"target: {what} {op} {fmt.format(target)}: measured {fmt.format(value)} -> {text}"


def print_targets(verdicts) -> bool:
    """Print one :func:`target_line` per verdict (a dict of its arguments) and return
    whether every target was met; a target whose name says ``[info`` is printed only."""
    all_met = True
    for v in verdicts:
        ok, line = target_line(**v)
        if "[info" not in v["what"]:
            all_met &= ok
        print(line)
    return all_met


def bare_data(m):
    """A fresh MjData of ``m`` at its keyframe (or rest), every dof moving at 1 mm/s (so
    a constraint solver iterates as in a run), for stepping with no callback."""
    import mujoco

    if mujoco.get_mjcb_control() is not None:
        raise RuntimeError("an mjcb_control callback is installed; the bare model needs none")
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0) if m.nkey else mujoco.mj_resetData(m, d)
    d.qvel[:] = 1e-3  # moving: the constraint solver iterates as in a run
    return d


def rollout_seconds(m, nstep: int) -> float:
    """Wall time [s] of one ``mujoco.rollout`` of ``m`` for ``nstep`` steps from
    :func:`bare_data` (states and sensors recorded into preallocated arrays, as a run
    does)."""
    import time

    import mujoco
    import mujoco.rollout
    import numpy as np

    d = bare_data(m)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, x0, spec)
    state = np.empty((1, nstep, x0.size))
    sens = np.empty((1, nstep, m.nsensordata))
    t0 = time.perf_counter()
    mujoco.rollout.rollout(m, d, x0[None], nstep=nstep, state=state, sensordata=sens)
    return time.perf_counter() - t0
