"""Built-in robots: ``robots.load(robot_id)`` gives the planner's :class:`RobotModel`.

Each robot lives in ``robots/<id>/`` with its description and a README with provenance; its
``build()`` derives the planner-facing numbers from the kinematic model.
"""

from __future__ import annotations

import importlib
from functools import cache

import numerics  # noqa: F401  (first: pins the floating-point kernels before numpy loads)
from robots.model import LegGeometry, RobotModel, UnknownRobotError

ROBOT_IDS: tuple[str, ...] = ("littledog", "hexapod", "go2")

__all__ = ["ROBOT_IDS", "LegGeometry", "RobotModel", "UnknownRobotError", "available", "load"]


def available() -> tuple[str, ...]:
    """The ids of the built-in robots."""
    return ROBOT_IDS


@cache
def load(robot_id: str) -> RobotModel:
    """Load a built-in robot by id (cached: models are immutable)."""
    if robot_id not in ROBOT_IDS:
        raise UnknownRobotError(
            f"unknown robot {robot_id!r}; built-in robots are {', '.join(ROBOT_IDS)}"
        )
    module = importlib.import_module(f"robots.{robot_id}")
    return module.build()
