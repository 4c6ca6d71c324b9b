"""The swing planner in the pipeline: a built-in plan has a planned swing for every step of its
motion, from foothold to foothold, that the check's reference and the studio both play.
(tests/sim/test_sim_scenarios.py checks the planned built-ins in MuJoCo.)"""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.plan import Plan
from planner.swing import planned_swing_point
from planner.swing_plan import MARGIN
from sim.reference import MotionReference
from terrains import scenarios
from tests.builtin_plans import builtin_plan


@pytest.fixture(scope="module")
def flat_plan() -> Plan:
    p = builtin_plan("flat-littledog")
    assert p.status in ("optimal", "feasible"), p.message
    return p


@pytest.mark.slow
def test_every_step_has_a_clear_swing_from_foothold_to_foothold(flat_plan):
    p, robot = flat_plan, robots.load("littledog")
    ref = MotionReference(p, robot)
    n_steps = sum(1 for f in p.footsteps if f.phase > 0)
    assert len(p.swings) == n_steps == sum(len(s) - 1 for s in ref.stances)
    assert p.stats.swing_plan_s > 0 and p.stats.swing_margin_m == MARGIN
    assert p.stats.swings_unclear == 0, p.message
    r = robot.foot_radius
    for s in p.swings:
        a, b = p.footsteps[s.from_footstep], p.footsteps[s.to_footstep]
        assert a.leg == b.leg == s.leg and b.phase > a.phase
        wp = np.asarray(s.waypoints)
        assert wp[0, 0] == pytest.approx(s.t0) and wp[-1, 0] == pytest.approx(s.t1)
        # flat ground: the sphere centre a radius above each foothold
        np.testing.assert_allclose(wp[0, 1:], np.add(a.position, [0, 0, r]), atol=1e-5)
        np.testing.assert_allclose(wp[-1, 1:], np.add(b.position, [0, 0, r]), atol=1e-5)
        assert s.clear and s.clearance_foot >= MARGIN - 1e-4
        assert s.clearance_shank >= MARGIN - 1e-4
        assert len(ref.planned) == len(p.swings)
        l = p.legs.index(s.leg)
        for t in np.linspace(s.t0, s.t1, 7)[1:-1]:
            np.testing.assert_allclose(ref.foot_at(l, t), planned_swing_point(wp, t), atol=1e-9)


@pytest.mark.slow
def test_the_studio_draws_the_planned_swings(flat_plan):
    from app.studio_timeline import Timeline

    doc = flat_plan.model_dump(mode="json")
    tl = Timeline(doc, robots.load("littledog"))
    r = tl.robot.foot_radius
    for sw in tl.swings[:8]:
        leg = flat_plan.legs[sw.leg]
        s = next(x for x in flat_plan.swings if x.leg == leg and abs(x.t0 - sw.t_lift) < 1e-9)
        path = tl.swing_path(sw, samples=9)
        ts = np.linspace(sw.t_lift, sw.t_touch, 9)
        want = np.array([planned_swing_point(s.waypoints, t) - [0, 0, r] for t in ts])
        np.testing.assert_allclose(path[1:-1], want[1:-1], atol=1e-6)


def test_a_plan_without_swings_loads_as_before():
    doc = {
        "status": "infeasible",
        "robot": "littledog",
        "legs": ["LF", "RF", "LH", "RH"],
        "scenario": scenarios.load("flat-littledog"),
    }
    p = Plan.model_validate(doc)
    assert p.swings == [] and p.stats.swings_unclear == 0
