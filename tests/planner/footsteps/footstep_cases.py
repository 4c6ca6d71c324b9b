"""Small stage-1 scenarios with answers known by hand, shared by the footstep tests."""

from __future__ import annotations

import copy

from planner.scenario import Scenario
from terrains import builders, scenarios


def flat_scenario(robot: str, goal=(0.0, 0.0), yaw=0.0, steps=8, **extra) -> Scenario:
    doc = {
        "robot": robot,
        "regions": builders.flat(),
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": list(goal), "yaw": yaw},
        "max_footsteps": steps,
        "solver": {"time_limit_s": 120.0},
    }
    doc.update(extra)
    return Scenario.model_validate(doc)


def builtin(name: str, *, steps: int | None = None, chunk: int | None = None) -> Scenario:
    """A built-in scenario, optionally with a reduced horizon / chunk size for CI."""
    doc = copy.deepcopy(scenarios.load(name))
    if steps is not None:
        doc["max_footsteps"] = steps
    if chunk is not None:
        doc.setdefault("solver", {})["chunk_footsteps"] = chunk
    return Scenario.model_validate(doc)
