"""app/warm.py: a scenario's stage-1 problems compiled ahead, so a replan after moving the
goal compiles nothing (what the studio's fork server inherits)."""

from __future__ import annotations

import copy

import robots
from app.warm import warm
from planner.footsteps import builder
from planner.footsteps.plan import plan_first
from planner.scenario import Scenario
from terrains import scenarios

NAME = "flat-littledog"


def test_warm_compiles_what_a_moved_goal_replan_uses():
    builder._CACHE.clear()
    builder._POLISH.clear()
    warm(NAME)
    polish_keys, miqp_keys = set(builder._POLISH), set(builder._CACHE)
    assert polish_keys and miqp_keys
    # the MIQPs hold their compiled (parametrised) cone programs
    assert all(c.problem._cache.param_prog is not None for c in builder._CACHE.values())
    doc = copy.deepcopy(scenarios.load(NAME))
    doc["goal"]["xy"][0] -= 0.05  # the user drags the goal back 5 cm
    sc = Scenario.model_validate(doc)
    res = plan_first(sc, robots.load(sc.robot), sc.region_objects(), allow_partial=True)
    assert res is not None
    assert set(builder._POLISH) == polish_keys  # nothing new compiled


def test_warm_ignores_what_is_not_a_builtin():
    assert warm("no-such-scenario.json") == 0.0
