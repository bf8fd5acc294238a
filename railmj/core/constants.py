"""Default values used across railmj, each defined once.

Every module that needs one of these imports it from here; vehicle data files may
override them per vehicle (the value in the file wins).
"""

from __future__ import annotations

__all__ = [
    "BLAS_THREAD_VARS",
    "DT_MAX",
    "E_STEEL",
    "FLANGE_CLEARANCE",
    "FLANGE_STIFFNESS",
    "FLYWHEEL_RADIUS",
    "GRAVITY",
    "G_STEEL",
    "MU",
    "MU_ASSESSMENT",
    "MU_MAX",
    "NEUTRAL_RATE",
    "NU_STEEL",
    "STANDARD_GRAVITY",
]

GRAVITY = 9.81
"""Gravitational acceleration [m/s²] (the reference vehicles' value)."""

STANDARD_GRAVITY = 9.80665
"""Standard acceleration of gravity [m/s²], the g that accelerations in g are expressed
in (the acceptance checks' peak levels)."""

E_STEEL = 2.0e11
"""Young's modulus of wheel and rail steel [Pa]."""

NU_STEEL = 0.3
"""Poisson's ratio of steel [-]; Kalker's coefficient table is for this value."""

G_STEEL = E_STEEL / (2.0 * (1.0 + NU_STEEL))
"""Shear modulus ``E / (2 (1 + nu))`` ≈ 76.9 GPa [Pa]. (Polach quotes G ≈ 79 GPa; one
value is used for every creep law so that their linear ranges agree.)"""

MU = 0.6
"""Default wheel–rail friction coefficient [-] (clean, dry rail) for saturating creep
laws when a vehicle file gives none."""

MU_ASSESSMENT = 0.32
"""Wheel–rail friction coefficient [-] of an assessment (``railmj assess`` sets it
unless the config gives one), of a profile contact (:class:`ProfileWheelset`) and of
the four-axle vehicle's contact when its file gives none: a rail in service (moist,
contaminated), lower than the clean dry rail of :data:`MU`."""

MU_MAX = 1.5
"""Largest friction coefficient accepted [-]; dry steel on steel is 0.3–0.6."""

FLANGE_CLEARANCE = 9.1e-3
"""Lateral play of a wheelset before its flange touches the rail [m] (the dead band of
the flange spring of a linear contact) when a vehicle file gives none."""

FLANGE_STIFFNESS = 14.6e6
"""Stiffness of the dead-band flange spring of :func:`railmj.contact.flange_force`
[N/m] (a representative value from the hunting literature)."""

NEUTRAL_RATE = 1e-6
"""Eigenvalue magnitude [1/s] at or below which a mode of a linearised vehicle is a
neutral drift mode (free lateral position, yaw of a track-free body): left out when the
least damping ratio (stability, critical speed) is found and when modes are listed."""

FLYWHEEL_RADIUS = 0.1
"""Effective radius of a realised flywheel inerter [m] (``J = b r²``); it changes how
fast the flywheel turns, not the dynamics."""

DT_MAX = 2.0e-3
"""Largest integrator time step railmj chooses [s] (25 steps per period at 20 Hz)."""

BLAS_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""Environment variables that set the BLAS thread count. The command line and worker
processes default them to 1: railmj's matrices are small (tens of states), and spinning
BLAS threads take the cores from the worker processes (measured: study 1 on 2 workers
with 2 BLAS threads each ran 3x slower than one process). A value the user set wins."""
