"""A terrain file as a validated scenario, for the command line, REST and the studio
(docs/terrain.md).

:func:`terrain_scenario` runs :func:`terrains.convert.scenario_from_surface` (read, segment,
assemble), validates the document (:class:`planner.scenario.Scenario`) and checks that the
start and goal stances stand on the regions (the planner's own check,
:func:`app.jobs.preflight_plan`); every failure is a :class:`ScenarioError` naming the field.
The studio asks it to replace a start or goal off the new regions by :func:`default_poses`
(``fallback_poses``): the command line and REST refuse it instead.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from planner.errors import ScenarioError
from planner.scenario import Scenario

#: a default stance keeps every foot this far inside its region [m]
POSE_MARGIN = 0.015
#: the spacing of the candidate trunk positions of :func:`default_poses` [m]
POSE_STEP = 0.02
#: a default start or goal sits this much further in than the first stance that fits, when
#: the stance fits there too (not on the very edge of a landing) [m]
POSE_INSET = 0.06


def default_poses(robot, regions, bounds) -> tuple[tuple[float, float, float], ...]:
    """A start and a goal ``(x [m], y [m], yaw [rad])`` at the two ends of the area
    ``bounds = (x_min, y_min, x_max, y_max)`` [m], along its longer side: the first trunk
    position from either end (on a :data:`POSE_STEP` grid, nearest the middle line first)
    whose nominal stance (``robot``, a :class:`robots.model.RobotModel`) has every foot at
    least :data:`POSE_MARGIN` inside a region, moved up to :data:`POSE_INSET` further in
    while the stance still fits, heading along that side. Raises
    :class:`ScenarioError` (``start``) when no position holds the stance."""
    x0, y0, x1, y1 = (float(v) for v in bounds)
    along_x = x1 - x0 >= y1 - y0
    yaw = 0.0 if along_x else 0.5 * math.pi
    lo, hi, c0, c1 = (x0, x1, y0, y1) if along_x else (y0, y1, x0, x1)
    along = np.arange(lo, hi + 1e-9, POSE_STEP)
    mid = 0.5 * (c0 + c1)
    across = np.arange(c0, c1 + 1e-9, POSE_STEP)
    across = across[np.argsort(np.abs(across - mid), kind="stable")]
    A, C = np.meshgrid(along, across, indexing="ij")  # (n_along, n_across)
    trunk = np.stack([A, C], axis=-1) if along_x else np.stack([C, A], axis=-1)
    feet = robot.nominal_stance_W((0.0, 0.0), yaw)[:, :2]
    ok = np.ones(A.shape, dtype=bool)
    for f in feet:
        p = trunk + f
        on = np.zeros(A.shape, dtype=bool)
        for r in regions:
            on |= np.all(p @ r.A_xy.T <= r.b_xy - POSE_MARGIN, axis=-1)
        ok &= on
    rows = np.flatnonzero(ok.any(axis=1))
    if not len(rows):
        raise ScenarioError(
            "start",
            f"no place on the {len(regions)} regions holds {robot.id}'s nominal stance "
            f"(every foot {1000 * POSE_MARGIN:.0f} mm inside a region); place start and goal "
            "by hand or grow larger regions",
        )

    fits = np.asarray(ok.any(axis=1), dtype=bool)
    inset = int(round(POSE_INSET / POSE_STEP))
    first, last = int(rows[0]), int(rows[-1])
    for _ in range(inset):  # further in, while the stance fits and the ends stay apart
        if first + 1 < last and fits[first + 1]:
            first += 1
        if last - 1 > first and fits[last - 1]:
            last -= 1

    def pose(i: int) -> tuple[float, float, float]:
        j = int(np.argmax(ok[i]))  # nearest the middle line
        x, y = trunk[i, j]
        return (round(float(x), 4), round(float(y), 4), yaw)

    return pose(first), pose(last)


def _stands(robot, regions, pose: dict) -> bool:
    """Does the nominal stance at ``pose`` (a scenario's start or goal) stand on ``regions``
    (the planner's check, :func:`planner.footsteps.structure.project_stance`)?"""
    from planner.footsteps.structure import project_stance

    try:
        project_stance(robot, regions, pose["xy"], pose["yaw"], "pose")
    except ScenarioError:
        return False
    return True


def replace_off_poses(doc: dict, regions, bounds, *, keep_horizon: bool = False) -> list[str]:
    """Replace the start and goal of the scenario document ``doc`` by :func:`default_poses`
    over ``bounds`` when either stance is off ``regions`` (both: a start kept from another
    terrain with a goal placed on this one would be a walk nobody asked for); the horizon
    follows (:func:`terrains.convert.default_footsteps`) unless ``keep_horizon``. Returns the
    names of the poses that were off (``[]``, ``["goal"]``, ...)."""
    import robots
    from terrains.convert import default_footsteps

    robot = robots.load(doc["robot"])
    off = [w for w in ("start", "goal") if not _stands(robot, regions, doc[w])]
    if not off:
        return []
    for which, (x, y, yaw) in zip(("start", "goal"), default_poses(robot, regions, bounds)):
        doc[which] = {"xy": [x, y], "yaw": yaw}
    if not keep_horizon:
        doc["max_footsteps"] = default_footsteps(robot, doc["start"]["xy"], doc["goal"]["xy"])
    return off


def terrain_scenario(
    path: str | os.PathLike, *, field_prefix: str = "", fallback_poses: bool = False, **kw: Any
):
    """``(scenario, converted)`` for the terrain file ``path``; ``kw`` as
    :func:`terrains.convert.scenario_from_surface` takes them. A :class:`TerrainError` becomes
    a :class:`ScenarioError` on its field (``file``, ``resolution``, ``origin``, ``surface``)
    with ``field_prefix`` before it, as do the start / goal checks. ``fallback_poses``: a
    start or goal off the regions is replaced (:func:`replace_off_poses`) instead of refused."""
    from app.io import parse_scenario
    from app.jobs import preflight_plan
    from terrains.convert import scenario_from_surface
    from terrains.heightmap import TerrainError

    try:
        conv = scenario_from_surface(Path(path), **kw)
    except TerrainError as e:
        raise ScenarioError(field_prefix + e.field, e.reason) from None
    if fallback_poses:
        try:
            replace_off_poses(
                conv.document,
                conv.segmentation.regions,
                conv.heightmap.bounds_xy(),
                keep_horizon=kw.get("max_footsteps") is not None,
            )
        except ScenarioError as e:
            raise ScenarioError(field_prefix + e.field, e.reason) from None
    scenario: Scenario = parse_scenario(conv.document)
    try:
        preflight_plan(scenario)
    except ScenarioError as e:
        raise ScenarioError(field_prefix + e.field, e.reason) from None
    return scenario, conv
