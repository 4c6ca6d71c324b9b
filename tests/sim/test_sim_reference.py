"""The tracking reference's vectorised sampling gives what its per-instant queries give."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.scenario import Scenario
from planner.swing_plan import plan_swings
from sim.reference import MotionReference
from terrains import scenarios
from tests.sim.handmade import crawl_plan


@pytest.mark.parametrize("planned", [False, True], ids=["unplanned-swings", "planned-swings"])
def test_sample_is_the_per_instant_queries(planned):
    robot = robots.load("littledog")
    plan = crawl_plan(Scenario.model_validate(scenarios.load("flat-littledog")), robot, step=0.04)
    if planned:
        plan = plan.model_copy(update={"swings": plan_swings(plan, robot).swings})
    ref = MotionReference(plan, robot)
    assert bool(ref.planned) == planned
    # the IK grid, the knots themselves (stance ends) and instants before and after the plan
    ts = np.concatenate([
        np.linspace(ref.t_start - 0.3, ref.t_end + 0.3, 701), ref.t, [ref.t_start, ref.t_end]
    ])  # fmt: skip
    s = ref.sample(ts)
    for i, t in enumerate(map(float, ts)):
        c, v = ref.com_at(t)
        np.testing.assert_allclose(s.com[i], c, atol=1e-12)
        np.testing.assert_allclose(s.com_vel[i], v, atol=1e-12)
        assert s.yaw[i] == pytest.approx(ref.yaw_at(t), abs=1e-12)
        assert s.ground[i] == pytest.approx(ref.ground_height_at(t), abs=1e-12)
        for l in range(len(ref.legs)):
            st, sw = ref.stance_of(l, t), ref.swing_of(l, t)
            assert s.stance[i, l] == (st is not None)
            np.testing.assert_allclose(s.feet[i, l], ref.foot_at(l, t), atol=1e-12)
            np.testing.assert_allclose(s.force[i, l], ref.force_at(l, t), atol=1e-9)
            nxt = st or (sw[1] if sw is not None else ref.stances[l][-1])
            np.testing.assert_allclose(s.normal[i, l], nxt.normal, atol=0)
            assert s.mu[i, l] == nxt.mu
            if sw is not None:
                assert s.land_region[i, l] == sw[1].region
                np.testing.assert_allclose(s.land_xy[i, l], sw[1].point[:2], atol=0)
            else:
                assert s.land_region[i, l] == -1 and s.blend[i, l] == 1.0
    # the grid crosses swings and stances of every leg
    assert s.stance.any(axis=0).all() and (~s.stance).any(axis=0).all()
