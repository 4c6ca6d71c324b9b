"""A terrain file as a validated scenario, for the command line and REST (docs/terrain.md).

:func:`terrain_scenario` runs :func:`terrains.convert.scenario_from_surface` (read, segment,
assemble), validates the document (:class:`planner.scenario.Scenario`) and checks that the
start and goal stances stand on the regions (the planner's own check,
:func:`app.jobs.preflight_plan`); every failure is a :class:`ScenarioError` naming the field.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from planner.errors import ScenarioError
from planner.scenario import Scenario


def terrain_scenario(path: str | os.PathLike, *, field_prefix: str = "", **kw: Any):
    """``(scenario, converted)`` for the terrain file ``path``; ``kw`` as
    :func:`terrains.convert.scenario_from_surface` takes them. A :class:`TerrainError` becomes
    a :class:`ScenarioError` on its field (``file``, ``resolution``, ``origin``, ``surface``)
    with ``field_prefix`` before it, as do the start / goal checks."""
    from app.io import parse_scenario
    from app.jobs import preflight_plan
    from terrains.convert import scenario_from_surface
    from terrains.heightmap import TerrainError

    try:
        conv = scenario_from_surface(Path(path), **kw)
    except TerrainError as e:
        raise ScenarioError(field_prefix + e.field, e.reason) from None
    scenario: Scenario = parse_scenario(conv.document)
    try:
        preflight_plan(scenario)
    except ScenarioError as e:
        raise ScenarioError(field_prefix + e.field, e.reason) from None
    return scenario, conv
