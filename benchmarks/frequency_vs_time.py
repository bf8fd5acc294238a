"""The frequency-domain ride evaluation against the native time-domain run, one run.

Both evaluate the ride measure (``rms_lateral_accel``: RMS lateral acceleration at the
ride points, averaged) of the same config: the same track realisation and the same
metrics window. Time domain: ``railmj.run.simulate.simulate(config, force="native")`` end
to end (vehicle build, time-step choice, track table, stepping, post-processing).
Frequency domain: ``railmj.analysis.frequency.ride_evaluation(config)`` as the optimiser calls
it (the compiled vehicle reused and updated in place). Each repetition perturbs one
element value by a relative 1e-9 per repetition, so every frequency evaluation is a
fresh candidate to railmj (no value short-cut) while the two RMS stay comparable.
Interleaved repetitions, medians (each repetition's frequency time is the median of 5
such candidates: they are cheap, and load spikes hit a 4 ms measurement hard).

Cases: the two-axle vehicle with each of Ly1-Ly6 (study 1's tuned values) at 31 m/s on
the random track (seed 3, 2600 m, 70 s, window 40-70 s: the long settle lets the
slowest mode's start-up transient die out); the four-axle vehicle (default data,
linear contact, conicity 0.3) at 33.5 m/s on the ERRI low track of
``examples/four_axle_ride.toml`` (all four components; 30 s, window 8-30 s).
Prints both RMS, their relative difference and the speed-up (target >= 100x on
every case).

Run: ``.venv/bin/python benchmarks/frequency_vs_time.py`` (about 60 s; ``--check``
exits 1 if the target is missed).
"""

from __future__ import annotations

import argparse
import copy
import sys
import time

import _bench  # noqa: F401  (one BLAS thread; before NumPy)

from railmj.analysis.frequency import ride_evaluation
from railmj.run.simulate import simulate

TARGET = 100.0
FREQ_PER_REP = 5  # frequency evaluations per repetition (their median is the repetition's)
KY = 2.555e5
# study 1's tuned values (README)
LAYOUTS = {
    "Ly1": {"c": 1.15e4},
    "Ly2": {"c": 1.06e4, "bp": 473.0},
    "Ly3": {"k": 1.0e7, "c": 1.13e4},
    "Ly4": {"k": 3.14e5, "c": 2.88e4, "bp": 930.0},
    "Ly5": {"k": 9.21e4, "c": 2.32e4, "b": 2123.0},
    "Ly6": {"k": 2.04e5, "c": 3.84e4, "b": 4331.0, "bp": 835.0},
}


def cases() -> dict[str, tuple[dict, tuple[str, str]]]:
    """name -> (config, (site, element) perturbed per repetition)."""
    out = {}
    for name, vals in LAYOUTS.items():
        out[f"two-axle {name}"] = (
            {
                "vehicle": {"suspension": {"lateral": {"layout": name, "Ky": KY, **vals}}},
                "track": {"kind": "random", "seed": 3, "length": 2600.0},
                "simulation": {"speed": 31.0, "duration": 70.0, "settle": 40.0},
            },
            ("lateral", "c"),
        )
    out["four-axle"] = (
        {
            "vehicle": {
                "name": "four-axle",
                "contact": {"conicity": 0.3},
                "suspension": {"secondary_lateral": {"c": 20.0e3}},
            },
            "track": {"kind": "erri-low", "seed": 1, "length": 1500.0},
            "simulation": {"speed": 33.5, "duration": 30.0, "settle": 8.0},
        },  # fmt: skip
        ("secondary_lateral", "c"),
    )
    return out


def perturbed(cfg: dict, where: tuple[str, str], rep: int) -> dict:
    c = copy.deepcopy(cfg)
    site, key = where
    sus = c["vehicle"]["suspension"][site]
    sus[key] = float(sus[key]) * (1.0 + 1e-9 * (rep + 1))
    return c


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="repetitions (3)")
    parser.add_argument("--check", action="store_true", help="exit 1 if the target is missed")
    args = parser.parse_args(argv)
    print(_bench.machine_line())
    print(
        "frequency-domain ride_evaluation vs native time-domain simulate, same realisation "
        f"and window; median of {args.repeats} interleaved repetitions"
    )
    print(f"{'case':<14}{'RMS time':>12}{'RMS freq':>12}{'rel diff':>11}{'dt [ms]':>9}"
          f"{'t_time [s]':>12}{'t_freq [ms]':>13}{'speed-up':>10}")  # fmt: skip
    verdicts = []
    first, where0 = next(iter(cases().values()))
    simulate(perturbed(first, where0, -2), force="native")  # imports and caches, not timed
    for name, (cfg, where) in cases().items():
        ride_evaluation(perturbed(cfg, where, -1))  # warm-up: compile, track, plans
        tt, tf, ratios = [], [], []
        for rep in range(args.repeats):
            c = perturbed(cfg, where, rep)
            order = ("time", "freq") if rep % 2 == 0 else ("freq", "time")
            for kind in order:
                t0 = time.perf_counter()
                if kind == "time":
                    r = simulate(c, force="native")
                    rt = r.rms_lateral_accel()
                    tt.append(time.perf_counter() - t0)
                else:
                    # the median of FREQ_PER_REP fresh candidates (cheap; less noise)
                    ts = []
                    for j in range(FREQ_PER_REP):
                        cj = c if j == 0 else perturbed(cfg, where, 1000 * (rep + 1) + j)
                        t0 = time.perf_counter()
                        out = ride_evaluation(cj)["rms_lateral_accel"]
                        ts.append(time.perf_counter() - t0)
                        if j == 0:
                            rf = out
                    tf.append(_bench.median(ts))
            ratios.append(tt[-1] / tf[-1])
        mt, mf = _bench.median(tt), _bench.median(tf)
        ratio = mt / mf
        print(f"{name:<14}{rt:12.6f}{rf:12.6f}{rf / rt - 1:11.2e}{r.timestep * 1e3:9.4g}"
              f"{mt:12.3f}{mf * 1e3:13.2f}{ratio:10.0f}")  # fmt: skip
        verdicts.append((f"{name}: speed-up", ratio, ratios))
    print("rel diff: RMS freq / RMS time - 1 (the time domain's residual start-up transient, "
          "its time step and track interpolation; the frequency method is exact for the "
          "linear model)")  # fmt: skip
    all_met = _bench.print_targets(
        [dict(what=w, value=v, target=TARGET, upper=False, samples=s, fmt="{:.0f}")
         for w, v, s in verdicts]
    )  # fmt: skip
    return 1 if (args.check and not all_met) else 0


if __name__ == "__main__":
    sys.exit(main())
