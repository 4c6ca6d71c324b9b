"""Stance compatibility (planner/footsteps/stance.py): LittleDog's box model, known answers.

Every two footholds of different legs that can stand together need a common trunk position,
pairwise per axis: ``f_a - R p_k - (f_b - R p_j) ∈ fraction · [lo_k - hi_j, hi_k - lo_j]``,
shrunk by the sin/cos chord margin ``(|w|_max + |p_k - p_j| √2)(1 - cos(π/16)) + 0.1 mm``.
LF steps alone (one step) toward a goal beyond reach; the other feet stay on the start
stance, so LF stops where its tightest pair (with the diagonal RH, the largest margin) ends:
``fraction · 2 · 0.0669 m`` minus that margin ahead of its nominal place. The walk's yaw range
is one segment (``yaw_margin = 0``), so the yaw stays 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.footsteps import FootstepParams
from terrains import builders
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk

BOX_X = 0.06690082  # [m] LittleDog's reach box, x half-width (every leg)
BOX_Y = (0.041725, 0.06355578)  # [m] inward / outward y extent
LF, RH = np.array([0.0993234, 0.05985]), np.array([-0.0993234, -0.05985])
CHORD = 1 - math.cos(math.pi / 16)


@pytest.mark.parametrize("fraction", [1.0, 0.5])
def test_a_lone_step_stops_where_its_diagonal_pair_ends(fraction):
    sc = regions_scenario("littledog", builders.flat(), goal=(0.2, 0.0), steps=1,
                          solver={"time_limit_s": 60.0, "mip_gap": 1e-7})  # fmt: skip
    c = solve_chunk(sc, FootstepParams(stance_fraction=fraction, yaw_margin=0.0))
    hi = fraction * np.array([2 * BOX_X, 2 * BOX_Y[1]])  # LF - RH: x and y upper bounds
    wmax = float(np.linalg.norm(hi))  # (the x and y bounds are the larger side of each)
    shrink = (wmax + float(np.linalg.norm(LF - RH)) * math.sqrt(2)) * CHORD + 1e-4
    step = fraction * 2 * BOX_X - shrink
    assert c.final(0)[:2] == pytest.approx([LF[0] + step, LF[1]], abs=1e-5)
    assert float(c.value("theta")[0]) == pytest.approx(0.0, abs=1e-6)
