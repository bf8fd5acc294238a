"""Linear analysis of any railmj vehicle, taken from the MuJoCo model itself: the public
entry point, re-exporting the names of the modules that hold each part.

- :mod:`railmj.analysis.linearisation`: :func:`linearise`, the continuous-time
  Jacobians of the compiled model about straight running (the method is in that
  module's docstring);
- :mod:`railmj.analysis.statespace`: :class:`VehicleStateSpace` (``x' = A x + B0 u +
  B1 u'``, ``y = C x + D0 u + D1 u'``), its labelled :class:`Mode` s, its frequency
  responses (the modal sum ``_modal_response``) and the input components
  :data:`COMPONENTS`;
- :mod:`railmj.analysis.compiled`: :func:`vehicle_at`, the compiled vehicle at a speed,
  reused and updated in place across calls;
- :mod:`railmj.analysis.stability`: :func:`least_damped` and :func:`critical_speed`
  (:class:`CriticalSpeed`).
"""

from __future__ import annotations

from railmj.analysis.compiled import vehicle_at
from railmj.analysis.linearisation import linearise
from railmj.analysis.stability import CriticalSpeed, critical_speed, least_damped
from railmj.analysis.statespace import COMPONENTS, Mode, VehicleStateSpace

__all__ = [
    "COMPONENTS",
    "CriticalSpeed",
    "Mode",
    "VehicleStateSpace",
    "critical_speed",
    "least_damped",
    "linearise",
    "vehicle_at",
]
