"""Stage results as data (qpsolvers' ``Solution`` style): status, objective, times, extras."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from planner.plan import Footstep, Motion, Zmp

Status = Literal["optimal", "feasible", "infeasible", "error"]


@dataclass
class FootstepResult:
    """Stage 1 (footstep and gait MIQP) outcome.

    ``footsteps`` holds the initial stance first (phase 0), then every planned step in plan
    order, trimmed steps left out. ``status`` is ``feasible`` when the solver stopped at its
    time limit with an incumbent (``gap`` then says how far from optimal it may be).
    """

    status: Status
    message: str
    footsteps: list[Footstep]
    objective: float | None = None
    build_time_s: float = 0.0
    solve_time_s: float = 0.0
    integer_variables: int = 0
    solver: str = ""
    gap: float | None = None
    extras: dict[str, Any] = field(default_factory=dict)


@dataclass
class MotionResult:
    """Stage 2 (CWC-margin SOCP) outcome; ``motion`` is None unless status is optimal/feasible."""

    status: Status
    message: str
    motion: Motion | None
    objective: float | None = None
    build_time_s: float = 0.0
    solve_time_s: float = 0.0
    extras: dict[str, Any] = field(default_factory=dict)


@dataclass
class ZmpResult:
    status: Status
    message: str
    zmp: Zmp | None
    solve_time_s: float = 0.0
