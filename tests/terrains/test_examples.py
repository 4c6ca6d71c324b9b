"""The bundled terrain examples (terrains/data/): the committed files are what the seeded
script makes, each converts to a valid scenario for its robot (LittleDog, or go2; go2 on a
LittleDog course where its stance fits) whose start and goal stand on its regions, and stage 1
plans footsteps on the stairs."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from app.io import parse_scenario
from planner.footsteps.structure import project_stance
from terrains.convert import scenario_from_surface
from terrains.data import EXAMPLES, path
from terrains.data.__main__ import build


def convert(name: str, tmp_path=None, robot: str | None = None):
    ex = EXAMPLES[name]
    robot = robot or ex.get("robot", "littledog")
    poses = ex if robot == ex.get("robot", "littledog") else ex[robot]
    extra = {} if ex["min_height"] is None else {"min_height": ex["min_height"]}
    return scenario_from_surface(
        path(name),
        robot=robot,
        start=poses["start"],
        goal=poses["goal"],
        resolution=ex["resolution"],
        origin=ex["origin"],
        max_footsteps=ex.get("max_footsteps"),
        relative_to=tmp_path,
        **extra,
    )


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_files_are_generated(name):
    H = np.load(path(name))
    assert H.dtype == np.float32 and path(name).stat().st_size < 200_000
    assert np.array_equal(H, build(name).heightmap.heights.astype(np.float32), equal_nan=True)


CASES = [(n, EXAMPLES[n].get("robot", "littledog")) for n in sorted(EXAMPLES)]
CASES += [(n, "go2") for n in sorted(EXAMPLES) if "go2" in EXAMPLES[n]]


@pytest.mark.parametrize("name, robot_id", CASES)
def test_example_converts_to_a_scenario(name, robot_id, tmp_path):
    conv = convert(name, tmp_path, robot_id)
    scenario = parse_scenario(conv.document)
    assert scenario.terrain is not None and scenario.terrain.kind == "heightmap"
    assert len(scenario.regions) >= 4
    robot = robots.load(robot_id)
    regions = scenario.region_objects()
    for field in ("start", "goal"):
        pose = getattr(scenario, field)
        project_stance(robot, regions, pose.xy, pose.yaw, field)


def test_stage_one_plans_the_stairs():
    from planner.pipeline import plan

    doc = convert("stairs_landing").document
    doc["solver"] = {"time_limit_s": 10.0}
    result = plan(parse_scenario(doc), motion=False)
    assert result.status in ("optimal", "feasible"), result.message
    steps = [f for f in result.footsteps if f.phase > 0]
    assert len(steps) >= 8
    # the feet climb: some footstep on the top landing (4 rises of 3 cm up)
    assert max(f.position[2] for f in steps) == pytest.approx(0.12, abs=0.01)
