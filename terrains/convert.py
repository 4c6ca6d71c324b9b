"""A terrain file as a scenario document: read, segment, assemble (``legstudio terrain``).

Produces a plain ``legstudio.scenario/1`` dict (the pydantic ``Scenario`` model in planner/
validates it, as for the built-in scenarios) whose regions are the convex pieces of
:func:`terrains.segment.segment` and whose ``terrain`` field refers to the source surface.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import robots
from terrains.heightmap import MESH_SUFFIXES, PNG_Z_SCALE, HeightMap, load_heightmap
from terrains.segment import Segmentation, SegmentParams, require_regions, segment

#: the scenario's horizon limit (planner.scenario.MAX_FOOTSTEPS)
MAX_FOOTSTEPS = 240


@dataclass
class Converted:
    """The scenario document, the heightmap it was cut from and what the segmentation found."""

    document: dict
    heightmap: HeightMap
    segmentation: Segmentation
    params: SegmentParams


def default_footsteps(robot, start_xy, goal_xy) -> int:
    """A horizon for a walk from ``start_xy`` to ``goal_xy`` [m]: one gait cycle (every leg
    once) per 0.6 x the robot's reach-box length of distance, plus two, times the legs,
    in [2 n_legs, 240] (the built-in stepping stones: LittleDog 84 for 2 m, this gives 108)."""
    box = min(float(leg.reach_box_B[1][0] - leg.reach_box_B[0][0]) for leg in robot.legs)
    d = math.dist(start_xy, goal_xy)
    cycles = math.ceil(d / (0.6 * max(box, 1e-3))) + 2
    return int(min(MAX_FOOTSTEPS, max(2 * robot.n_legs, cycles * robot.n_legs)))


def terrain_reference(path: Path, hm: HeightMap, relative_to: Path | None, z_scale: float,
                      z_offset: float) -> dict:  # fmt: skip
    """The scenario's ``terrain`` entry: the file (relative to ``relative_to`` when given and
    possible), its kind, the grid (``resolution`` [m], ``origin`` [m]), the PNG height scale
    and the file's SHA-256 (the same surface, or not)."""
    name = str(path)
    if relative_to is not None:
        try:
            name = os.path.relpath(path.resolve(), relative_to.resolve())
        except ValueError:  # another drive
            name = str(path.resolve())
    ref = {
        "file": name,
        "kind": "mesh" if path.suffix.lower() in MESH_SUFFIXES else "heightmap",
        "resolution": hm.resolution,
        "origin": [hm.origin[0], hm.origin[1]],
        "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
    }
    if path.suffix.lower() == ".png":
        ref["z_scale"], ref["z_offset"] = z_scale, z_offset
    return ref


def scenario_from_surface(
    path: str | Path,
    *,
    robot: str,
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    resolution: float | None = None,
    origin: tuple[float, float] | None = None,
    z_scale: float = PNG_Z_SCALE,
    z_offset: float = 0.0,
    friction: float = 1.0,
    max_footsteps: int | None = None,
    name: str | None = None,
    relative_to: str | Path | None = None,
    **params,
) -> Converted:
    """Read the terrain file ``path`` (:func:`terrains.heightmap.load_heightmap`), segment it
    with the robot's limits (:meth:`SegmentParams.for_robot`, ``params`` overriding fields)
    and assemble the scenario: ``start`` and ``goal`` as ``(x [m], y [m], yaw [rad])``.

    Raises :class:`terrains.heightmap.TerrainError` naming the problem (unreadable file, bad
    resolution, no steppable area); the start and goal stances are checked by the planner
    (``app.jobs.preflight_plan``)."""
    p = Path(path)
    model = robots.load(robot)
    hm = load_heightmap(p, resolution, origin, z_scale=z_scale, z_offset=z_offset)
    sp = SegmentParams.for_robot(model, friction, **params)
    seg = segment(hm, sp, mu=friction)
    require_regions(seg, sp)
    doc = {
        "format": "legstudio.scenario/1",
        "name": name or f"{p.stem}-{robot}",
        "description": (
            f"Regions segmented from {p.name} by legstudio terrain: {len(seg.regions)} convex "
            f"pieces of {len(seg.patches)} planar patches, inset by {1000 * sp.foot_radius:.0f} mm."
        ),
        "robot": robot,
        "regions": seg.region_dicts(),
        "friction": float(friction),
        "start": {"xy": [float(start[0]), float(start[1])], "yaw": float(start[2])},
        "goal": {"xy": [float(goal[0]), float(goal[1])], "yaw": float(goal[2])},
        "max_footsteps": max_footsteps or default_footsteps(model, start[:2], goal[:2]),
        "terrain": terrain_reference(
            p, hm, Path(relative_to) if relative_to is not None else None, z_scale, z_offset
        ),
    }
    return Converted(document=doc, heightmap=hm, segmentation=seg, params=sp)
