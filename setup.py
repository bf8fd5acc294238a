"""Build hook for the optional C extension ``railmj.sim._native`` (the wheel-rail force
callback in C). Everything else is configured in pyproject.toml. The extension is
optional: if it cannot be compiled (no C compiler), railmj installs without it and runs
its Python force path (``railmj.sim.native.available()`` says which; ``RAILMJ_NATIVE=0``
switches it off where it is built).

Before compiling, the C header ``railmj/sim/_native_plan.h`` is written from the table
of ``railmj/core/native_plan.py`` (the plan's slots, the tables' widths, the iteration counts),
so the C code and the Python code read one definition."""

import runpy
from pathlib import Path

from setuptools import Extension, setup

HERE = Path(__file__).resolve().parent


def write_plan_header() -> None:
    """``railmj/sim/_native_plan.h`` from ``railmj/core/native_plan.py`` (run on its own: it
    imports nothing from railmj), rewritten only if it changed."""
    text = runpy.run_path(str(HERE / "railmj" / "core" / "native_plan.py"))["header"]()
    out = HERE / "railmj" / "sim" / "_native_plan.h"
    if not out.exists() or out.read_text() != text:
        out.write_text(text)


write_plan_header()
setup(
    ext_modules=[
        Extension(
            "railmj.sim._native",
            ["railmj/sim/_native.c"],
            depends=["railmj/sim/_native_plan.h"],
            optional=True,
            # IEEE arithmetic exactly as written (no fused multiply-add, no reordering),
            # so the C path gives the same bits as the Python reference path
            extra_compile_args=["-O3", "-ffp-contract=off", "-fno-fast-math"],
        )
    ]
)
