"""The trunk's route (planner/footsteps/route.py) and what stage 1 does with it: the free space
is exactly the poses whose legs all reach a region (checked against shapely directly), the
route takes the bridge where the straight line crosses a hole, a walk that needs the detour
reaches its goal without a horizon in the scenario, and walks the straight line serves keep
aiming at the goal."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

import robots
from planner.errors import InfeasibleError
from planner.footsteps import FootstepParams, plan_footsteps
from planner.footsteps.plan import _noop, _prepare
from planner.footsteps.route import NoRoute, free_space, plan_route, reach_polygons
from planner.footsteps.structure import build_structure, project_stance
from planner.scenario import Scenario
from robots.frames import rot2
from terrains import scenarios
from tests.planner.plan_checks import check_plan

#: random detours planned in the suite (seeds 1-12 all reached the goal, 2026-12-17)
SEEDS = [1, 2]


def rect(x0, x1, y0, y1, z=0.0):
    return {"vertices": [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]}


def detour(**extra) -> Scenario:
    """A 2 m walk whose straight line crosses a 0.8 m hole; a 55 cm bridge runs beside it."""
    return Scenario.model_validate({
        "name": "detour", "robot": "littledog",
        "regions": [rect(-0.4, 0.6, -1.0, 0.5), rect(0.6, 1.4, -1.0, -0.45),
                    rect(1.4, 2.4, -1.0, 0.5)],
        "start": {"xy": [0.0, 0.0], "yaw": 0.0}, "goal": {"xy": [2.0, 0.0], "yaw": 0.0},
        **extra,
    })  # fmt: skip


def walk_of(sc: Scenario):
    robot = robots.load(sc.robot)
    walk, _need, full = _prepare(sc, robot, sc.region_objects(), None, True, _noop)
    return robot, walk, full


def test_route_takes_the_bridge():
    sc = detour()
    _robot, walk, full = walk_of(sc)
    route = walk.route
    assert route is not None and not route.straight()
    over_hole = route.xy[(route.xy[:, 0] > 0.7) & (route.xy[:, 0] < 1.3)]
    assert len(over_hole) > 0
    # over the hole the trunk is beside the bridge's edge (y = -0.45), not on the line y = 0
    assert over_hole[:, 1].max() < -0.2
    assert route.length_m > 2.2  # longer than the straight 2 m
    path = np.array(route.path())  # the polyline the plan's stats carry
    assert np.allclose(path[0, :2], sc.start.xy) and np.allclose(path[-1, :2], sc.goal.xy)
    assert 3 <= len(path) < len(route.xy) and path[:, 1].min() < -0.2
    # a chunk starting at the start aims at a way point, not at the goal
    xy, _yaw, final = route.target(np.array(sc.start.xy), sc.start.yaw)
    assert not final and xy[1] < -0.1


def test_straight_walks_aim_at_the_goal():
    sc = Scenario.model_validate(scenarios.load("stepping_stones-littledog"))
    _robot, walk, _full = walk_of(sc)
    assert walk.route is not None and walk.route.straight()
    _xy, _yaw, final = walk.route.target(np.array(sc.start.xy), sc.start.yaw)
    assert final


def test_no_route_across_a_wide_hole():
    """A 1 m hole and nothing beside it: no route on the lattice, and stage 1 says which
    region blocks the walk before any MIQP (structure.steps_lower_bound)."""
    sc = Scenario.model_validate({
        "name": "hole", "robot": "littledog",
        "regions": [rect(-0.4, 0.5, -0.5, 0.5), rect(1.5, 2.4, -0.5, 0.5)],
        "start": {"xy": [0.0, 0.0], "yaw": 0.0}, "goal": {"xy": [2.0, 0.0], "yaw": 0.0},
    })  # fmt: skip
    robot = robots.load("littledog")
    regions = sc.region_objects()
    start, start_reg = project_stance(robot, regions, sc.start.xy, 0.0, "start")
    goal, goal_reg = project_stance(robot, regions, sc.goal.xy, 0.0, "goal")
    st = build_structure(robot, regions, start, start_reg, 0.0, goal, goal_reg, 0.0, 8,
                         FootstepParams())  # fmt: skip
    found = plan_route(st, sc.start.xy, 0.0, sc.goal.xy, 0.0)
    assert isinstance(found, NoRoute) and "no route for the trunk" in found.reason
    assert found.closest_xy is not None and found.closest_xy[0] < 0.7  # the first slab's end
    with pytest.raises(InfeasibleError, match=r"no region within a step .* of region 0"):
        plan_footsteps(sc, robot, regions)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=hs.integers(0, 10_000))
def test_free_space_is_where_every_leg_reaches_a_region(seed):
    """Lattice nodes (no gap closing) against shapely: a pose is free iff each leg's reach
    polygon, placed in the world at that pose, meets a region."""
    sc = Scenario.model_validate(scenarios.load("stepping_stones-littledog"))
    _robot, _walk, full = walk_of(sc)
    rng = np.random.default_rng(seed)
    yaws = np.array([rng.uniform(-math.pi, math.pi)])
    lo = rng.uniform([0.0, -0.4], [1.5, 0.2])
    space = free_space(full, yaws, 0.05, lo, lo + 0.25)
    polys = reach_polygons(full)
    regions = shapely.union_all([shapely.Polygon(r.vertices[:, :2]) for r in full.regions])
    R = rot2(float(yaws[0]))
    _, ny, nx = space.free.shape
    for iy in range(ny):
        for ix in range(nx):
            x = space.origin + space.resolution * np.array([ix, iy])
            stands = all(
                shapely.Polygon(x + (full.nominal_xy[k] + polys[k]) @ R.T).intersects(regions)
                for k in range(full.n)
            )
            assert bool(space.free[0, iy, ix]) == stands, (x, yaws[0])


def test_detour_reaches_the_goal_without_a_horizon():
    """The detour with no ``max_footsteps`` and no solver settings: the horizon comes from
    the route, the chunks follow it over the bridge, the walk ends at the goal and passes
    the stage-1 checks."""
    sc = detour()
    assert sc.max_footsteps is None
    robot = robots.load("littledog")
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions)
    assert res.status in ("optimal", "feasible")
    assert res.extras["goal_distance_m"] <= FootstepParams().goal_tolerance
    assert res.extras["horizon"] == "auto"
    assert res.extras["route"]["straight"] is False
    targets = [c["target"] for c in res.extras["chunk_log"]]
    assert targets[0] != "goal" and targets[-1] == "goal"
    assert any(abs(f.position[1]) > 0.45 for f in res.footsteps if 0.7 < f.position[0] < 1.3)
    assert check_plan(res.footsteps, sc, robot, regions) == []


@pytest.mark.parametrize("name", ["flat-littledog", "gaps-littledog", "turn_90-go2"])
def test_builtin_terrain_without_settings_reaches_the_goal(name):
    """A built-in with its horizon and solver settings removed (a scenario written by hand):
    the automatic horizon is at least the steps the built-in's plan needs, and the walk ends
    at the goal as the built-in's does."""
    doc = copy.deepcopy(scenarios.load(name))
    del doc["max_footsteps"], doc["solver"]
    sc = Scenario.model_validate(doc)
    robot = robots.load(sc.robot)
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions)
    assert res.extras["horizon"] == "auto" and res.extras["route"]["straight"] is True
    fixed = scenarios.load(name)["max_footsteps"]  # None: the built-in is automatic too
    if fixed is not None:
        assert res.extras["max_footsteps"] >= fixed * 0.9
    assert res.extras["goal_distance_m"] <= FootstepParams().goal_tolerance
    assert check_plan(res.footsteps, sc, robot, regions) == []


@pytest.mark.parametrize("seed", SEEDS)
def test_random_detours_reach_the_goal(seed):
    """Detours drawn at random (hole length, bridge width and side, goal yaw), no horizon or
    solver settings: every walk ends at the goal and passes the stage-1 checks."""
    rng = np.random.default_rng(seed)
    hole = rng.uniform(0.6, 0.9)  # [m] along x
    width = rng.uniform(0.45, 0.6)  # [m] the bridge
    side = rng.choice([-1.0, 1.0])
    x1 = 0.6 + hole
    bridge = (-1.0, -1.0 + width) if side < 0 else (1.0 - width, 1.0)
    sc = Scenario.model_validate({
        "name": f"detour-{seed}", "robot": "littledog",
        "regions": [rect(-0.4, 0.6, -1.0, 1.0), rect(0.6, x1, *bridge),
                    rect(x1, x1 + 1.0, -1.0, 1.0)],
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": [x1 + 0.5, 0.0], "yaw": float(rng.uniform(-0.5, 0.5))},
    })  # fmt: skip
    robot = robots.load("littledog")
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions)
    assert res.extras["goal_distance_m"] <= FootstepParams().goal_tolerance, res.message
    assert res.extras["route"]["straight"] is False
    assert check_plan(res.footsteps, sc, robot, regions) == []
