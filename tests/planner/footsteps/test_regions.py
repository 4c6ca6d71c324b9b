"""Region assignment (planner/footsteps/regions.py, thesis eq. 3.7–3.8): known answers on
one cycle of LittleDog (4 steps) walking from the origin.

LittleDog's nominal feet are at x = ±0.0993 m, y = ±0.0598 m around the trunk. Every region
is inset by the edge margin (foot radius 1 cm + 10 % of the 0.15 m trunk height = 2.5 cm)
before planning, so a goal foothold inside that strip lies on the terrain (the goal stance is
valid) but off the region the foot may use: the foot must stop on the inset edge, the point of
its region nearest the goal (the goal cost, 5000 /m², outweighs every other term). Where two
regions are candidates, the one whose inset edge is nearer the goal foothold is the optimum.
"""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.footsteps import FootstepParams, plan_footsteps
from planner.footsteps.plan import edge_margin
from terrains.builders import rectangle
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk

NOMINAL_X, NOMINAL_Y = 0.0993, 0.0598  # [m] LittleDog's nominal foot offsets
MARGIN = edge_margin(robots.load("littledog"))  # [m] 0.025
FRONT, HIND = (0, 1), (2, 3)  # LF, RF / LH, RH: steps 0..3 move legs 0..3


@pytest.mark.parametrize("pitch", [0.0, 0.2])
def test_one_region_the_foot_stops_on_its_inset_edge(pitch):
    """One region ending at x = 0.16 m, the goal 5.6 cm ahead: the front goal footholds
    (x = 0.155) are in the edge strip, so the front feet stop at x = 0.16 - 0.025 = 0.135, on
    the region's plane (pitched 0.2 rad: z = tan(0.2) (x + 0.07), 4 mm below the goal's z);
    the hind feet reach their goal footholds."""
    region = rectangle(-0.3, 0.16, -0.3, 0.3, pitch=pitch)
    sc = regions_scenario("littledog", [region], goal=(0.056, 0.0),
                          costs={"roughness_threshold": 1.0})  # fmt: skip
    c = solve_chunk(sc)
    assert c.v.H is None  # one region: no selector
    plane = np.tan(pitch)
    for k in FRONT:
        x, _, z = c.final(k)
        assert x == pytest.approx(0.16 - MARGIN, abs=1e-5)
        assert z == pytest.approx(plane * (x + 0.07), abs=1e-6)
    for k in HIND:
        x, y, z = c.final(k)
        assert [x, abs(y)] == pytest.approx([0.056 - NOMINAL_X, NOMINAL_Y], abs=1e-3)
        assert z == pytest.approx(plane * (x + 0.07), abs=1e-6)


TWO = [rectangle(-0.3, 0.16, -0.3, 0.3), rectangle(0.17, 0.6, -0.3, 0.3)]  # a 1 cm gap


@pytest.mark.parametrize("form", ["bigm", "hull"])
@pytest.mark.parametrize(
    ("goal_x", "region", "front_x"),
    [
        # front goal footholds at x = 0.158 (on region 0's strip): region 0's inset edge
        # (0.135) is 2.3 cm away, region 1's (0.17 + 0.025 = 0.195) 3.7 cm
        (0.059, 0, 0.16 - MARGIN),
        # at x = 0.172 (on region 1's strip): region 1's edge 2.3 cm away, region 0's 3.7 cm
        (0.073, 1, 0.17 + MARGIN),
    ],
)
def test_two_regions_the_nearer_inset_edge_wins(goal_x, region, front_x, form):
    sc = regions_scenario("littledog", TWO, goal=(goal_x, 0.0))
    c = solve_chunk(sc, FootstepParams(region_formulation=form))
    H = c.value("H")
    assert H.sum(axis=1).tolist() == [1, 1, 1, 1]  # eq. 3.7: one region per foothold
    for k in FRONT:
        assert H[k, region] == 1
        assert c.final(k)[0] == pytest.approx(front_x, abs=1e-5)
    for k in HIND:
        assert H[k, 0] == 1
        assert c.final(k)[0] == pytest.approx(goal_x - NOMINAL_X, abs=1e-3)


def test_plan_footsteps_reports_the_region_of_each_foothold():
    """The same answer through the public entry point: the steps name their region."""
    sc = regions_scenario("littledog", TWO, goal=(0.073, 0.0))
    robot = robots.load("littledog")
    res = plan_footsteps(sc, robot, sc.region_objects())
    assert res.status == "optimal"
    steps = {f.leg: f for f in res.footsteps[robot.n_legs :]}
    assert sorted(steps) == ["LF", "LH", "RF", "RH"]
    assert {leg: steps[leg].region for leg in steps} == {"LF": 1, "RF": 1, "LH": 0, "RH": 0}
    for leg in ("LF", "RF"):
        assert steps[leg].position[0] == pytest.approx(0.17 + MARGIN, abs=1e-5)
