"""Kinematic reach (planner/footsteps/reach.py, thesis eq. 3.2–3.6) and the left/right side
rule: known answers for LittleDog.

By default the family imposes only the height change of a step (eq. 3.6, ``Δz_max`` =
4.9 cm; the reach itself is the stance family's, test_stance.py); the plan-order reach box
(eq. 3.4–3.5) is the ``plan_order_reach`` switch. The one-step problems move LF alone (the
other feet stay on the start stance), the walk's yaw range held to one segment
(``yaw_margin = 0``: θ ∈ [0, π/8]) so the yaw has no freedom to buy reach.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robots
from planner.footsteps import FootstepParams
from terrains import builders
from terrains.builders import rectangle
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk

ROBOT = robots.load("littledog")
NOMINAL = np.array([0.0993234, 0.05985])  # [m] LF's nominal foot offset
BOX_HI_X = 0.06690082  # [m] LittleDog's reach box, x half-width
CHORD = 1 - math.cos(math.pi / 16)  # chord error of a π/8 yaw segment [-]
EXACT = {"time_limit_s": 60.0, "mip_gap": 1e-7}  # one-step problems: their optimum exactly


def test_a_step_up_a_ramp_stops_at_dz_max():
    """The front feet step onto a 45° ramp rising from x = 0.15 m toward goal footholds 7 cm
    up it: each stops where its height change is Δz_max (x = 0.15 + Δz_max), the hind feet
    reach their goal footholds on the flat start region."""
    ramp = [rectangle(-0.3, 0.15, -0.3, 0.3), rectangle(0.15, 0.5, -0.3, 0.3, z=0.175,
                                                        pitch=math.pi / 4)]  # fmt: skip
    sc = regions_scenario("littledog", ramp, goal=(0.12, 0.0), costs={"roughness_threshold": 1.0})
    c = solve_chunk(sc)
    dz = ROBOT.dz_max
    for k in (0, 1):  # LF, RF
        x, _, z = c.final(k)
        assert z == pytest.approx(dz, abs=1e-5)
        assert x == pytest.approx(0.15 + dz, abs=1e-5)
        assert c.value("H")[k].tolist() == [0, 1]
    for k in (2, 3):  # LH, RH
        assert c.final(k)[[0, 2]] == pytest.approx([0.12 - NOMINAL[0], 0.0], abs=1e-3)


def test_plan_order_box_stops_a_lone_step_on_its_edge():
    """``plan_order_reach`` (stance family off): LF's step must lie in its box around the
    nominal place in the stance after it, whose centre moves by a quarter of the step, so the
    step is ``(box_hi - shrink) / (1 - 1/4)``, with ``shrink`` the sin/cos chord margin
    ``(|p_LF| + |box corner|)(1 - cos(π/16)) + 0.1 mm``."""
    sc = regions_scenario("littledog", builders.flat(), goal=(0.2, 0.0), steps=1, solver=EXACT)
    params = FootstepParams(stance_compatibility=False, plan_order_reach=True, yaw_margin=0.0)
    c = solve_chunk(sc, params)
    corner = float(np.linalg.norm([BOX_HI_X, 0.06355578]))
    shrink = (float(np.linalg.norm(NOMINAL)) + corner) * CHORD + 1e-4
    step = (BOX_HI_X - shrink) / 0.75
    assert c.final(0)[:2] == pytest.approx([NOMINAL[0] + step, NOMINAL[1]], abs=1e-5)
    assert float(c.value("theta")[0]) == pytest.approx(0.0, abs=1e-6)


def test_left_foot_stays_left_of_its_right_foot():
    """The side rule with a 60 % gap (0.6 × 0.1197 m between LF and RF): a goal 6 cm to the
    right pulls LF to y ≈ 0 while RF stays. The rule holds at both ends of the yaw segment
    [0, π/8]; at π/8 it is the half-plane ``n · (LF - RF) ≥ gap`` with
    ``n = (-sin π/8, cos π/8)``, and LF stops on it at the point nearest its goal (to SCIP's
    accuracy on the quadratic cost along the line, 0.2 mm)."""
    sc = regions_scenario("littledog", builders.flat(), goal=(0.0, -0.06), steps=1, solver=EXACT)
    c = solve_chunk(sc, FootstepParams(side_margin_frac=0.6, yaw_margin=0.0))
    gap = 0.6 * 2 * NOMINAL[1]
    rf = np.array([NOMINAL[0], -NOMINAL[1]])
    want = np.array([NOMINAL[0], NOMINAL[1] - 0.06]) - rf  # LF - RF at LF's goal
    n = np.array([-math.sin(math.pi / 8), math.cos(math.pi / 8)])
    expected = rf + want + (gap - n @ want) * n
    lf = c.final(0)[:2]
    assert float(n @ (lf - rf)) == pytest.approx(gap, abs=1e-6)  # on the half-plane's edge
    assert lf[1] - rf[1] > gap  # (the other end, ψ = 0, holds with room)
    assert lf == pytest.approx(expected, abs=3e-4)
    assert c.final(1)[:2] == pytest.approx(rf, abs=1e-6)
