"""One exception tree for legstudio (pink's ``exceptions.py`` style).

Every failure the planner raises derives from :class:`LegstudioError`. Input errors name the
offending field (``field``, a dotted path such as ``regions[3].vertices``); solver failures carry
the problem they failed on so it can be inspected.
"""

from __future__ import annotations

from typing import Any


class LegstudioError(Exception):
    """Base of every legstudio error."""


class ScenarioError(LegstudioError, ValueError):
    """The scenario is invalid; raised before anything is solved.

    Attributes:
        field: dotted path of the offending field, e.g. ``"start"`` or ``"regions[2].mu"``.
        reason: what is wrong with it, in words a user can act on.
    """

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


class PlanningError(LegstudioError):
    """A stage could not produce a plan.

    Attributes:
        stage: ``"footsteps"`` or ``"motion"``.
        reason: why, e.g. which constraint family or knot made it infeasible.
        problem: the solver-level problem object (cvxpy Problem or similar), for inspection.
    """

    def __init__(self, stage: str, reason: str, problem: Any = None):
        self.stage = stage
        self.reason = reason
        self.problem = problem
        super().__init__(f"{stage}: {reason}")


class InfeasibleError(PlanningError):
    """The problem has no solution; ``reason`` says which requirement cannot be met."""


class SolverUnavailableError(LegstudioError):
    """The requested solver is not installed or not licensed."""
