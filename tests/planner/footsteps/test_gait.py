"""Gait matrix (planner/footsteps/gait.py, thesis eq. 4.1–4.2, and the support rule): known
answers for one cycle of a 5 cm walk (LittleDog) / 3 cm (hexapod).

Each of the cycle's steps is executed (the goal needs every foot to move) and costs the index
of its phase (``costs.duration`` 0.05 per index, eq. 4.6), so the optimum uses as few phases
as the support rule allows: no two neighbouring legs in one phase, at least ``min_stance``
legs on the ground. A quadruped's only pairs without neighbours are its diagonals (a trot), a
hexapod's largest such sets its alternating tripods.
"""

from __future__ import annotations

import pytest

from planner.footsteps import FootstepParams
from terrains import builders
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk

LF, RF, LH, RH = range(4)
TROT = [{LF, RH}, {RF, LH}]


def _walk(robot: str = "littledog", dx: float = 0.05, steps: int = 4):
    return regions_scenario(robot, builders.flat(), goal=(dx, 0.0), steps=steps)


@pytest.mark.parametrize("min_stance", [None, 1])
def test_a_quadruped_cycle_is_a_trot(min_stance):
    """Two phases of a diagonal pair, also when one leg on the ground would be allowed
    (``min_stance = 1``: three legs could swing at once, but any three of four legs around the
    trunk hold two neighbours)."""
    c = solve_chunk(_walk(), FootstepParams(min_stance=min_stance))
    assert c.value("t").tolist() == [0, 0, 0, 0]
    phases = c.phases()
    assert len(phases) == 2 and all(p in TROT for p in phases), phases
    assert c.value("T").sum(axis=1).tolist() == [1, 1, 1, 1]  # eq. 4.1: one phase per step


def test_three_legs_in_support_is_a_crawl():
    """``min_stance = 3``: one leg per phase, four phases (indices 1..4)."""
    c = solve_chunk(_walk(), FootstepParams(min_stance=3))
    phases = c.phases()
    assert sorted(map(sorted, phases)) == [[LF], [RF], [LH], [RH]], phases
    used = c.value("T").sum(axis=0).tolist()
    assert used == [1, 1, 1, 1]  # phase j + 1 only after phase j (symmetry breaking)


def test_a_hexapod_cycle_is_two_tripods():
    """(The box reach model: the hexapod's default disc model adds ~300 trunk points of
    stance triples, a 10 s solve instead of 2 s; the gait rule does not depend on it.)"""
    L1, R1, L2, R2, L3, R3 = range(6)
    c = solve_chunk(_walk("hexapod", dx=0.03, steps=6), FootstepParams(reach_model="box"))
    phases = c.phases()
    assert sorted(map(sorted, phases)) == sorted([sorted({L1, R2, L3}), sorted({R1, L2, R3})])
