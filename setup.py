"""Build hook for the optional C extension ``railmj.sim._native`` (the wheel-rail force
callback in C). Everything else is configured in pyproject.toml. The extension is
optional: if it cannot be compiled (no C compiler), railmj installs without it and runs
its Python force path (``railmj.sim.native.available()`` says which)."""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "railmj.sim._native",
            ["railmj/sim/_native.c"],
            optional=True,
            # IEEE arithmetic exactly as written (no fused multiply-add, no reordering),
            # so the C path gives the same bits as the Python reference path
            extra_compile_args=["-O3", "-ffp-contract=off", "-fno-fast-math"],
        )
    ]
)
