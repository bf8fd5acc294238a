"""The objects a job file is read into (:func:`railmj.optimise.job.load_job`): a searched
parameter with its bounds and scale, a search, the job."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Job", "Parameter", "Search"]


@dataclass(frozen=True)
class Parameter:
    """A searched vehicle value: dotted path under ``vehicle``, bounds, unit, scale."""

    path: str
    min: float
    max: float
    unit: str
    log: bool
    initial: float | None = None
    limits: bool = False  # the ends of the range stand for 0 and inf (generic networks)

    #: with ``limits``: normalised values below LIMIT_BAND mean 0, above 1 - LIMIT_BAND inf
    LIMIT_BAND = 0.05

    def to_physical(self, u: float) -> float:
        u = min(max(float(u), 0.0), 1.0)
        if self.limits:
            b = self.LIMIT_BAND
            if u < b:
                return 0.0
            if u > 1.0 - b:
                return math.inf
            u = (u - b) / (1.0 - 2.0 * b)
        if self.log:
            return float(
                math.exp(math.log(self.min) + u * (math.log(self.max) - math.log(self.min)))
            )
        return float(self.min + u * (self.max - self.min))

    def to_unit(self, x: float) -> float:
        if self.log:
            u = (math.log(x) - math.log(self.min)) / (math.log(self.max) - math.log(self.min))
        else:
            u = (x - self.min) / (self.max - self.min)
        if self.limits:
            # within [b, 1 - b], ends included: round-off must not carry max to inf
            b = self.LIMIT_BAND
            return min(max(b + u * (1.0 - 2.0 * b), b), 1.0 - b)
        return u


@dataclass
class Search:
    name: str
    overrides: dict  # vehicle overrides that define the design (layout, fixed values)
    parameters: list[Parameter]
    static: str | None = None  # static spring set aside when naming a collapsed GN layout
    group: str = ""  # the [[search]] it was expanded from (its name without a sweep)
    sweep: dict = field(default_factory=dict)  # swept vehicle value -> value here
    seed: int | None = None  # this search's CMA-ES seed (default: the job's cma.seed)
    restarts: int | None = None  # this search's restarts (default: the job's cma.restarts)


@dataclass
class Job:
    """A validated job (see the module docstring)."""

    name: str
    method: str
    objective: dict
    base: dict
    searches: list[Search]
    constraints: dict
    cma: dict
    source: dict = field(default_factory=dict)
    sweep: dict = field(default_factory=dict)  # path -> {"values", "unit", "label"}
    assess: dict = field(default_factory=dict)  # name -> validated assessment spec
    #: the validated [recheck] table (optimise.specs._recheck_spec)
    recheck: dict = field(default_factory=dict)
    #: the validated [nonlinear] table (optimise.nonlinear.nonlinear_spec)
    nonlinear: dict = field(default_factory=dict)

    def resolved(self) -> dict:
        """The job as run (defaults filled in), for ``job.toml`` in the output folder."""
        return self.source
