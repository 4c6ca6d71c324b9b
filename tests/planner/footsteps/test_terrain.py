"""Terrain roughness (planner/footsteps/terrain.py, thesis eq. 4.3–4.5, 4.7): known answers
for one cycle of LittleDog onto (or off) a 3 cm block.

The start region (z = 0, x ≤ 0.14 m) meets a block (x ≥ 0.14 m) 3 cm higher or lower; the
goal puts the front feet on the block (x = 0.179) and the hind feet on the start region. A
front step changes height by 3 cm relative to the start stance's centre, more than
γ_z = 2 cm: its δ⁺ (up) or δ⁻ (down) is 1; the hind steps stay level: 0. With γ_z above the
block's height no step is rough.
"""

from __future__ import annotations

import pytest

from planner.footsteps import FootstepParams
from planner.footsteps.terrain import flat_steps
from terrains.builders import rectangle
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk


def _block(dz: float, threshold: float = 0.02):
    regions = [rectangle(-0.3, 0.14, -0.3, 0.3, z=max(-dz, 0.0)),
               rectangle(0.14, 0.5, -0.3, 0.3, z=max(dz, 0.0))]  # fmt: skip
    return regions_scenario("littledog", regions, goal=(0.08, 0.0),
                            costs={"roughness_threshold": threshold})  # fmt: skip


@pytest.mark.parametrize(("dz", "up", "down"), [(0.03, [1, 1, 0, 0], [0, 0, 0, 0]),
                                                (-0.03, [0, 0, 0, 0], [1, 1, 0, 0])])  # fmt: skip
def test_a_step_onto_a_block_is_rough(dz, up, down):
    c = solve_chunk(_block(dz))
    assert c.value("dz_up").tolist() == up
    assert c.value("dz_down").tolist() == down
    for k in (0, 1):  # the front feet on the block
        assert c.final(k)[2] == pytest.approx(max(dz, 0.0), abs=1e-6)
    assert flat_steps(c.st, 0.02) == []  # every step may reach the block: δ free


def test_below_the_threshold_no_step_is_rough():
    c = solve_chunk(_block(0.03, threshold=0.04))
    assert flat_steps(c.st, 0.04) == [0, 1, 2, 3]  # δ fixed to 0 by the mask
    assert c.value("dz_up").tolist() == [0, 0, 0, 0]
    assert c.value("dz_down").tolist() == [0, 0, 0, 0]


def test_rough_swings_go_alone():
    """The crowding family (terrain.py's docstring, ``FootstepParams.crowding``): each leg
    swinging with a rough swing costs ``costs.terrain`` (1). A trot puts each rough front swing
    with a hind one: u² = 2, crowding 2, duration 0.3 → 4.3; one leg per phase (the hind legs
    are neighbours, so four phases): 2 + 0 + 0.5 = 2.5, the optimum. Without the family (the
    default) the same chunk trots: eq. 4.7 alone sees one rough swing per phase either way."""
    c = solve_chunk(_block(0.03), FootstepParams(crowding=True))
    assert sorted(map(sorted, c.phases())) == [[0], [1], [2], [3]]
    assert c.value("crowd").sum() == pytest.approx(0.0, abs=1e-6)
    trot = solve_chunk(_block(0.03))
    assert sorted(map(sorted, trot.phases())) == [[0, 3], [1, 2]]
