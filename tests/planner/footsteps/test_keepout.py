"""Stance keep-out (planner/footsteps/keepout.py): hand-built terrain with known answers, and
every foothold the trimmed regions leave measured independently -- the leg posed by its IK,
its collision capsules' exact distance to the other regions' solids (planner/swing_plan.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

import robots
from planner.footsteps.keepout import STANCE_SHIFTS, keep_out, leg_regions
from planner.swing_clearance import prisms_of
from planner.swing_plan import LegPoser
from robots.frames import rot_z
from terrains.builders import rectangle
from terrains.region import ConvexRegion

MARGIN = 0.01  # [m]
DOG = robots.load("littledog")


def _regions(block_z: float, gap: float) -> list[ConvexRegion]:
    """A floor ending at x = 0.3 m and a block from 0.3 + gap to 0.6 m at height block_z."""
    floor = rectangle(-0.3, 0.3, -0.2, 0.2, z=0.0)
    block = rectangle(0.3 + gap, 0.6, -0.2, 0.2, z=block_z)
    return [ConvexRegion.from_vertices(r["vertices"], 1.0) for r in (floor, block)]


def _stance_clearance(regions, robot, foot_xy, region, yaws, legs=None) -> float:
    """The least clearance of any leg's shank (of ``legs``, default all) standing on
    ``foot_xy`` of ``region``, at the stance postures and ``yaws``, against the other regions'
    solids (exact capsules)."""
    prisms = prisms_of(regions)
    others = [p for i, p in enumerate(prisms) if i != region]
    poser = LegPoser(robot, others)
    reg = regions[region]
    foot = np.array([*foot_xy, float(reg.height_at(np.asarray(foot_xy)))])
    foot = foot + robot.foot_radius * reg.normal
    worst = np.inf
    for l, leg in enumerate(robot.legs):
        if legs is not None and leg.name not in legs:
            continue
        lo, hi = leg.reach_box_B
        for shift in STANCE_SHIFTS:
            dx = shift * float(hi[0] if shift > 0 else -lo[0])
            f_B = np.asarray(leg.nominal_foot_B, float) + np.array([dx, 0.0, 0.0])
            for psi in yaws:
                base = foot - rot_z(psi) @ f_B
                _, shank, _ = poser.measure(l, foot[None], [(base, psi)], others)
                worst = min(worst, float(shank[0]))
    return worst


def test_a_higher_block_ahead_trims_the_floor_edge_facing_it():
    solids = _regions(block_z=0.08, gap=0.02)
    ko = keep_out(solids, solids, DOG, (0.0, 0.0), MARGIN)
    assert ko.cut == [0] and ko.whole == []
    floor = ko.regions[0]
    assert floor.vertices[:, 0].max() < 0.3 - 0.01  # the edge facing the block moved back
    assert floor.vertices[:, 0].min() == pytest.approx(-0.3)  # the far edge did not
    assert np.allclose(floor.vertices[:, 2], 0.0)  # same plane
    assert ko.regions[1] is solids[1]  # the block has nothing higher near it
    assert "1 region(s) trimmed" in ko.summary()[0]
    # the new edge: a foot there clears, the old one did not
    edge = float(floor.vertices[:, 0].max())
    assert _stance_clearance(solids, DOG, (edge, 0.0), 0, [0.0]) >= MARGIN - 2e-3
    assert _stance_clearance(solids, DOG, (0.29, 0.0), 0, [0.0]) < MARGIN


def test_lower_level_or_far_neighbours_trim_nothing():
    """A block lower than the floor, level with it, or beyond the shank's reach leaves the
    floor whole; the lower block itself is trimmed (the floor is its higher neighbour)."""
    for block_z, gap, cut in ((-0.08, 0.02, [1]), (0.0, 0.02, []), (0.08, 0.15, [])):
        solids = _regions(block_z, gap)
        ko = keep_out(solids, solids, DOG, (0.0, 0.0), MARGIN)
        assert ko.cut == cut, (block_z, gap, ko.cut)
        assert ko.regions[0] is solids[0]


def test_a_wider_yaw_range_trims_at_least_as_much():
    solids = _regions(block_z=0.06, gap=0.01)
    straight = keep_out(solids, solids, DOG, (0.0, 0.0), MARGIN).regions[0]
    turning = keep_out(solids, solids, DOG, (-0.8, 0.8), MARGIN).regions[0]
    assert turning.vertices[:, 0].max() <= straight.vertices[:, 0].max() + 1e-9


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    block_z=hs.floats(0.02, 0.12),
    gap=hs.floats(0.0, 0.06),
    u=hs.floats(0.0, 1.0),
    v=hs.floats(-0.8, 0.8),
)
def test_every_foothold_left_clears_the_block(block_z, gap, u, v):
    """Wherever a foot stands on the trimmed floor, no leg's shank at a stance posture comes
    within the margin of the block (exact capsule distances; the keep-out's spheres are inside
    the capsules, so a few mm of tolerance)."""
    solids = _regions(block_z, gap)
    floor = keep_out(solids, solids, DOG, (0.0, 0.0), MARGIN).regions[0]
    x0, x1 = float(floor.vertices[:, 0].min()), float(floor.vertices[:, 0].max())
    xy = (x0 + u * (x1 - x0), 0.2 * v)
    assert _stance_clearance(solids, DOG, xy, 0, [0.0]) >= MARGIN - 3e-3


def test_a_planned_walk_onto_a_block_keeps_its_standing_shanks_clear():
    """With the keep-out on, stage 1's footholds on the floor below a 4 cm block lie where no
    standing shank comes within the margin of the block (each measured with exact capsules);
    the walk still reaches the block."""
    from planner.footsteps import FootstepParams, plan_footsteps
    from planner.scenario import Scenario

    solids = _regions(block_z=0.04, gap=0.0)
    doc = {
        "robot": "littledog",
        "regions": [{"vertices": r.vertices.tolist()} for r in solids],
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": [0.42, 0.0], "yaw": 0.0},
        "solver": {"time_limit_s": 60.0},
    }
    sc = Scenario.model_validate(doc)
    for per_leg in (False, True):
        params = FootstepParams(stance_keepout=True, keepout_per_leg=per_leg)
        res = plan_footsteps(sc, DOG, sc.region_objects(), params=params)
        assert res.status in ("optimal", "feasible")
        assert "stance keep-out: 1 region(s) trimmed" in res.message
        assert {f.region for f in res.footsteps} == {0, 1}  # the scenario's region indices
        on_floor = [f for f in res.footsteps[DOG.n_legs :] if f.region == 0]
        assert on_floor and any(f.region == 1 for f in res.footsteps)
        for f in on_floor:
            # per leg: the foot's own shank clears; otherwise every leg's would
            legs = [f.leg] if per_leg else None
            clear = _stance_clearance(solids, DOG, f.position[:2], 0, [f.yaw], legs)
            assert clear >= MARGIN - 3e-3, (per_leg, f, clear)


def test_per_leg_cuts_trim_each_leg_for_its_own_shank():
    """A block ahead of the floor: LittleDog's hind knees point forward, its front knees
    back, so the hind legs lose more of the floor's front edge than the front legs; each
    leg's new edge clears that leg's shank and not (all) the others'. ``leg_regions`` lists
    the versions once each, the common one at the region's own index."""
    solids = _regions(block_z=0.08, gap=0.02)
    ko = keep_out(solids, solids, DOG, (0.0, 0.0), MARGIN, per_leg=True)
    assert ko.by_leg is not None and ko.cut == [0]
    edge = {leg.name: float(b[0].vertices[:, 0].max()) for leg, b in zip(DOG.legs, ko.by_leg)}
    assert edge["LH"] == pytest.approx(edge["RH"], abs=1e-6)
    assert edge["LF"] == pytest.approx(edge["RF"], abs=1e-6)
    assert edge["LH"] < edge["LF"] - 0.005  # the forward knee needs more room
    glob = keep_out(solids, solids, DOG, (0.0, 0.0), MARGIN).regions[0]
    assert float(glob.vertices[:, 0].max()) == pytest.approx(min(edge.values()), abs=1e-6)
    for name, x in edge.items():
        assert _stance_clearance(solids, DOG, (x, 0.0), 0, [0.0], [name]) >= MARGIN - 2e-3
    # the block is cut for nobody: one entry; the floor has two versions (front, hind)
    lr = leg_regions(ko.by_leg)
    assert len(lr.regions) == 3 and lr.origin == [0, 1, 0]
    front, hind = lr.of_leg[0][0], lr.of_leg[2][0]
    assert front != hind and {front, hind} == {0, 2}
    assert all(lr.of_leg[l][1] == 1 for l in range(4))
    assert lr.legs[0] == tuple(sorted((front, 1))) and lr.legs[2] == tuple(sorted((hind, 1)))
