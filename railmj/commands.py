"""Sub-commands of ``railmj`` beyond the basics (demo, run, ...)."""

from __future__ import annotations

import json
import time

__all__ = ["register"]


def _cmd_demo(args) -> int:
    from railmj.validate import model_a_checks

    t0 = time.perf_counter()
    checks = model_a_checks()
    wall = time.perf_counter() - t0
    if args.json:
        print(
            json.dumps(
                {
                    "demo": "two-mass model A",
                    "wall_time": wall,
                    "checks": [c.as_dict() for c in checks],
                },
                indent=2,
            )
        )
    else:
        print(
            "railmj demo: validation model A (vehicles.md §A) — a flywheel inerter in "
            "MuJoCo against the ideal inerter"
        )
        for c in checks:
            print("  " + c.line())
        print(f"({wall:.1f} s)")
    return 0 if all(c.passed for c in checks) else 1


def register(sub) -> None:
    d = sub.add_parser("demo", help="run the main demonstration on the embedded default")
    d.add_argument("--json", action="store_true", help="print JSON")
    d.set_defaults(func=_cmd_demo)
