"""What each of railmj's in-memory caches saves: the cost of its operation with the
cache warm (a hit) and cold (the cache emptied before each call), and whether that
saving matters where the operation repeats.

Two places repeat them: an optimiser's candidates (study 3's candidate evaluates nine
grid points and the stability speeds; its calls per candidate below were counted with
cProfile over a 100-candidate serial run of study 3's searches) and the building of a
vehicle (once per run, per assessment case, per candidate with real profiles). A cache is
``needed`` when its misses would cost at least :data:`NEEDED_FRACTION` of what it
repeats within: a study-3 candidate (:data:`CANDIDATE`) or a vehicle build (measured
here: the compiled vehicle's cold time); below that it is ``not needed``, and railmj
does without it. docs/performance.md gives the table.

Measured in one process, interleaved (warm and cold alternate), medians of ``--repeat``.

Run: ``.venv/bin/python benchmarks/caches.py`` (about 30 s on a loaded 2-core machine,
most of it the contact table's cold tabulation).
"""

from __future__ import annotations

import argparse
import sys
import time

import _bench  # first: one BLAS thread, before NumPy

#: a study-3 candidate's evaluation [s] (benchmarks/frequency_grid.py prints ~0.1-0.2 s)
CANDIDATE = 0.15
#: a cache is needed when its misses cost at least this fraction of what it repeats in
NEEDED_FRACTION = 0.02


def _timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def measure(call, clear, repeat: int) -> tuple[float, float]:
    """``(warm, cold)`` medians [s] of ``call`` with the cache warm and emptied."""
    call()  # warm it
    warm, cold = [], []
    for i in range(repeat):
        order = (0, 1) if i % 2 == 0 else (1, 0)
        for o in order:
            if o:
                clear()
                cold.append(_timed(call))
            else:
                warm.append(_timed(call))
    return _bench.median(warm), _bench.median(cold)


def cases():
    """``(name, where, call, clear, repeats within, calls there)``; "candidate": calls per
    study-3 candidate (counted, see the module docstring), "build": per vehicle build."""
    from railmj import vehicles
    from railmj.analysis import compiled
    from railmj.contact import shipped_profiles, tabulation
    from railmj.track import base as track_base
    from railmj.track import make_track

    params, data_dir = vehicles.load_vehicle(None, None, "four-axle")
    track_cfg = {"kind": "erri-low", "seed": 1, "length": 1500.0}
    wheel = shipped_profiles.shipped_profile("S1002")
    rail = shipped_profiles.shipped_profile("UIC60")

    return [
        ("resolved vehicle tables", "vehicles._TEMPLATES",
         lambda: vehicles.load_vehicle(None, {"suspension": {}}, "four-axle"),
         vehicles._TEMPLATES.clear, "candidate", 1.19),
        ("network signatures", "analysis.compiled._signature_of",
         lambda: compiled._reuse_key(params), compiled._signature_of.cache_clear,
         "candidate", 17.3),
        ("tracks", "track.base._CACHE", lambda: make_track(track_cfg), track_base._CACHE.clear,
         "candidate", 8.8),
        ("compiled vehicles", "analysis.compiled (per thread)",
         lambda: compiled.vehicle_at(params, 33.5, data_dir=data_dir),
         lambda: compiled._cache().clear(), "candidate", 17.3),
        ("shipped profiles", "contact.shipped_profiles._SHIPPED_CACHE",
         lambda: shipped_profiles.shipped_profile("S1002"),
         shipped_profiles._SHIPPED_CACHE.clear, "build", 2),
        ("contact tables", "contact.tabulation._TABLE_CACHE",
         lambda: tabulation.contact_table(wheel, rail), tabulation.clear_table_cache, "build", 1),
    ]  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of each (default 5)")
    args = ap.parse_args(argv)
    print(_bench.machine_line())
    print(f"{'cache':<24} {'where':<40} {'hit':>9} {'miss':>10} {'calls':>12}  verdict")
    build = None
    for name, where, call, clear, within, calls in cases():
        warm, cold = measure(call, clear, 2 if name == "contact tables" else args.repeat)
        if name == "compiled vehicles":
            build = cold
        ref = CANDIDATE if within == "candidate" else build
        share = calls * (cold - warm) / ref
        verdict = "needed" if share >= NEEDED_FRACTION else "not needed"
        print(
            f"{name:<24} {where:<40} {warm * 1e3:>7.3f}ms {cold * 1e3:>8.2f}ms "
            f"{calls:>5} /{within:<6}  {verdict} (misses: {100 * share:.1f} % of a {within})"
        )
    print(f"(a candidate: {CANDIDATE * 1e3:.0f} ms; a vehicle build: {build * 1e3:.0f} ms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
