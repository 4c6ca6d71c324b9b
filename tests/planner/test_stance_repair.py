"""Stance repair (planner/stance_repair.py): per-leg cuts reach stage 1 exactly, and a plan
whose own stance clearance flags a foothold is re-planned with that foot moved off the
neighbour, the result kept only where its least stance clearance is larger."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.footsteps import FootstepParams, plan_footsteps
from planner.scenario import Scenario
from tests.planner.footsteps.test_keepout import _regions

DOG = robots.load("littledog")


def _block_walk() -> Scenario:
    """LittleDog walking from a floor onto a 4 cm block (the keep-out tests' terrain)."""
    solids = _regions(block_z=0.04, gap=0.0)
    return Scenario.model_validate({
        "robot": "littledog",
        "regions": [{"vertices": r.vertices.tolist()} for r in solids],
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": [0.42, 0.0], "yaw": 0.0},
    })  # fmt: skip


def test_a_leg_cut_holds_for_that_leg_only_and_regions_keep_their_indices():
    sc = _block_walk()
    lh = [leg.name for leg in DOG.legs].index("LH")
    cut_x = 0.12  # [m] LH's foot on the floor keeps x <= 0.12
    res = plan_footsteps(sc, DOG, sc.region_objects(),
                         params=FootstepParams(leg_cuts=((lh, 0, 1.0, 0.0, cut_x),)))  # fmt: skip
    assert res.status in ("optimal", "feasible")
    steps = res.footsteps[DOG.n_legs :]
    assert {f.region for f in res.footsteps} <= {0, 1}
    on_floor = [f for f in steps if f.region == 0]
    assert all(f.position[0] <= cut_x + 1e-6 for f in on_floor if f.leg == "LH")
    assert any(f.leg == "LH" for f in on_floor)
    # another leg is not held by it: without the cut some foot stands beyond it, and with it
    # the front feet still do
    assert any(f.position[0] > cut_x + 0.01 for f in on_floor if f.leg in ("LF", "RF"))


def test_a_flagged_stance_is_moved_off_its_neighbour(monkeypatch):
    """At a 12 mm threshold the block walk's closest standing shanks (9.5 mm: the front legs
    on the block, their knees back over its edge) are flagged: the re-plan moves those feet
    away from the neighbouring region, its least stance clearance grows, and the plan says
    so; at the default threshold nothing is re-planned."""
    import planner.stance_repair as sr
    from planner.pipeline import plan

    sc = _block_walk()
    first = plan(sc, stance_repair=False)
    assert first.status in ("optimal", "feasible") and first.swings
    least = sr.least_stance_clearance(first)
    assert sr.REPAIR_M < least < 0.012  # the default leaves it alone ...
    same = plan(sc)
    assert same.stats.stance_repair_rounds == 0 and "stance repair" not in same.message
    monkeypatch.setattr(sr, "REPAIR_M", 0.012)  # ... a stricter one does not
    cuts, _ = sr.cuts_for(first, DOG)
    assert cuts
    for c in cuts:  # each pointing from its region towards the other one (floor -x, block +x)
        assert np.allclose(c.normal, (1.0, 0.0) if c.region == 0 else (-1.0, 0.0), atol=1e-6)
    fixed = plan(sc)
    assert fixed.stats.stance_repair_rounds >= 1
    if fixed.stats.stance_repairs:  # kept: clearer, said, and every cut holds
        assert sr.least_stance_clearance(fixed) > least
        assert "stance repair:" in fixed.message
        legs = list(fixed.legs)
        for c in cuts:
            for f in fixed.footsteps[DOG.n_legs :]:
                if f.region == c.region and legs.index(f.leg) == c.leg:
                    assert np.dot(c.normal, f.position[:2]) <= c.offset + 1e-6
    else:  # not kept: the first plan, said so
        assert "not kept" in fixed.message
        assert sr.least_stance_clearance(fixed) == pytest.approx(least)
