"""Trunk yaw (planner/footsteps/yaw.py, thesis eq. 3.9–3.12, and the yaw rate): known answers
on one cycle of LittleDog turning on the spot.

With the goal cost on the feet off (``costs.goal = 0``) every step is trimmed (reward 1 each)
and the feet stay where they are, so the yaw alone is decided by its three costs: the goal yaw
(300 /rad²), the reference yaw (1e4 /rad², the start yaw turning toward the goal at the rate
bound: the goal yaw itself within one cycle) and the yaw change (10 /rad², from 0):
``θ = (300 + 1e4) γ / (300 + 1e4 + 10)``. The grid of segments is π/8 wide with θ = 0 a
breakpoint, so the yaw the goal needs picks one segment, on which sin and cos are chords.
"""

from __future__ import annotations

import math

import pytest

from planner.footsteps import FootstepParams
from terrains import builders
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk

W_GOAL, W_REF, W_CHANGE = 300.0, 1e4, 10.0  # Costs.goal_yaw, FootstepParams' yaw weights


def _turn(goal_yaw: float):
    return regions_scenario("littledog", builders.flat(), yaw=goal_yaw, costs={"goal": 0.0})


@pytest.mark.parametrize("form", ["shared", "separate"])
@pytest.mark.parametrize(("goal_yaw", "segment"), [(0.3, (0.0, math.pi / 8)),
                                                   (-0.3, (-math.pi / 8, 0.0))])  # fmt: skip
def test_goal_yaw_picks_its_segment_and_sin_cos_are_its_chords(goal_yaw, segment, form):
    c = solve_chunk(_turn(goal_yaw), FootstepParams(yaw_formulation=form))
    assert c.value("t").tolist() == [1, 1, 1, 1]  # nothing to walk: every step trimmed
    theta = float(c.value("theta")[0])
    assert theta == pytest.approx((W_GOAL + W_REF) * goal_yaw / (W_GOAL + W_REF + W_CHANGE),
                                  abs=1e-3)  # fmt: skip
    picked = [(g.lo, g.hi) for g, s in zip(c.st.segments, c.value("seg")[0]) if s == 1]
    assert picked == [pytest.approx(segment)]
    if form == "separate":  # the thesis' own cos selectors pick the same segment
        assert c.value("seg_cos")[0].tolist() == c.value("seg")[0].tolist()
    lo, hi = segment
    sin_chord = math.sin(lo) + (math.sin(hi) - math.sin(lo)) / (hi - lo) * (theta - lo)
    cos_chord = math.cos(lo) + (math.cos(hi) - math.cos(lo)) / (hi - lo) * (theta - lo)
    assert float(c.value("sin")[0]) == pytest.approx(sin_chord, abs=1e-6)
    assert float(c.value("cos")[0]) == pytest.approx(cos_chord, abs=1e-6)
    assert abs(sin_chord - math.sin(theta)) > 2e-3  # (a chord, not the sine: 3 mm per m)


@pytest.mark.parametrize("form", ["shared", "separate"])
def test_yaw_rate_bounds_the_turn_of_one_cycle(form):
    """A 0.2 rad rate bound and the reference cost off: the goal yaw 0.3 alone would give
    θ = 300·0.3/310 = 0.29; the cycle turns 0.2 rad, the bound."""
    params = FootstepParams(yaw_formulation=form, yaw_rate_max=0.2, yaw_reference_weight=0.0)
    c = solve_chunk(_turn(0.3), params)
    assert float(c.value("theta")[0]) == pytest.approx(0.2, abs=1e-6)
