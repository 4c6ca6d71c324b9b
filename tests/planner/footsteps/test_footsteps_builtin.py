"""Every built-in scenario, for the quadruped and the hexapod, planned by stage 1 and checked
independently (tests/planner/plan_checks.py).

CI runs each on a reduced horizon (two receding-horizon chunks from the scenario's start:
16 steps for LittleDog, 24 for the hexapod — the full walks take 5-100 s each, see
BENCHMARKS.md); the ``slow`` tests run a few full built-in walks to the goal.
"""

from __future__ import annotations

import pytest

import robots
from planner.footsteps import plan_footsteps
from terrains import scenarios
from tests.planner.footsteps.footstep_cases import builtin
from tests.planner.plan_checks import check_plan

SCENES = ("flat", "turn_90", "stepping_stones", "tilted_blocks", "rough", "stairs", "gaps")
REDUCED = {"littledog": 16, "hexapod": 24}


@pytest.mark.parametrize("robot_id", ["littledog", "hexapod"])
@pytest.mark.parametrize("scene", SCENES)
def test_builtin_reduced_horizon(scene, robot_id):
    name = f"{scene}-{robot_id}"
    assert name in scenarios.names()
    sc = builtin(name, steps=REDUCED[robot_id])
    robot = robots.load(robot_id)
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions, allow_partial=True)
    assert res.status in ("optimal", "feasible"), res.message
    assert len(res.footsteps) > robot.n_legs  # it walked
    assert res.integer_variables > 0 and res.solver == "scip"
    assert check_plan(res.footsteps, sc, robot, regions) == []


@pytest.mark.slow
@pytest.mark.parametrize("name", ["flat-littledog", "turn_90-hexapod", "tilted_blocks-littledog"])
def test_builtin_full_walk_reaches_goal(name):
    sc = builtin(name)
    robot = robots.load(sc.robot)
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions)
    assert res.status in ("optimal", "feasible"), res.message
    assert check_plan(res.footsteps, sc, robot, regions, at_goal=0.03) == []
