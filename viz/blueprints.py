"""Rerun blueprints for railmj recordings.

The layouts live next to the code that logs the entities they show
(:mod:`railmj.io.recording`); this module re-exports the builder so scripts under
``viz/`` can lay out a recording, or save a blueprint file, without reaching into the
library's internals::

    import rerun as rr
    from viz.blueprints import build_blueprint, run_part

    part = run_part(times, bodies, scalars)
    build_blueprint([part]).save("railmj", "run.rbl")   # then: rerun run.rrd run.rbl
"""

from __future__ import annotations

from railmj.io.recording import RecordingPart, build_blueprint, convergence_part, run_part

__all__ = ["RecordingPart", "build_blueprint", "convergence_part", "run_part"]
