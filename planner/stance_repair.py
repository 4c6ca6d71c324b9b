"""Stance repair (issue 14): footholds whose standing shank the plan itself puts on a
neighbouring region are moved off it, and the plan is made again.

Why. Stage 1 models a leg by its foot (thesis §3.2). After stage 2 the swing planner
(planner/swing_plan.py) poses every standing leg under the planned trunk and measures its
collision shapes against the regions' solids (``Swing.clearance_stance_shank``: the stance a
swing lands in). On LittleDog's 50 plates terrains (docs/studies/issue14, 2026-12-25) that
number decides the walk: of the 5 walks with a stance clearance under 5 mm none passed the
MuJoCo check, 4 falling by that standing shank; of the 18 between 5 and 10 mm, 14 passed.
The stance keep-out (planner/footsteps/keepout.py) cuts regions from stance postures guessed
before planning and cost more walks than it saved; this cuts only where the plan's own
posture touches.

What. For each landing whose stance clearance is under :data:`REPAIR_M`, the neighbour its
shank comes nearest (each region near the foothold measured alone) and the half-plane that
keeps leg ``l``'s foot :data:`CUT_FRACTION` of the trunk height further from that neighbour
than the flagged foothold (normal from the foothold's region towards the neighbour, as the
keep-out's cuts): a
:class:`LegCut`. Stage 1 then plans with those cuts on that leg's version of the region
(``FootstepParams.leg_cuts``, keepout.leg_regions), and stage 2, the baseline and the swings
follow; at most :data:`ROUNDS` rounds, cuts accumulating. A cut that would leave less than
:data:`MIN_AREA_FRACTION` of the region is not made (the plan says so). The repaired plan is
kept when its least stance clearance is larger; otherwise the first plan is, with a note.

Units: m; world frame, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.ops

from planner.plan import Plan
from robots.model import RobotModel

#: [m] a landing whose standing shank the plan measures nearer the terrain than this is moved
REPAIR_M = 0.005
#: how much further from the neighbour than the flagged foothold the cut keeps the foot, as a
#: fraction of the robot's nominal trunk height (LittleDog 2 cm, go2 4.4 cm, hexapod 1.4 cm) [-]
CUT_FRACTION = 0.13
#: re-plans at most
ROUNDS = 2
#: a cut leaving less than this fraction of the region (for that leg) is not made [-]
MIN_AREA_FRACTION = 0.3
#: [m] regions farther than this from a flagged foothold are not its suspects
NEAR_M = 0.25


@dataclass(frozen=True)
class LegCut:
    """Leg ``leg`` (index) keeps its foot on region ``region`` where ``normal · p_xy <=
    offset`` (``normal`` a unit 2-vector) [m]."""

    leg: int
    region: int
    normal: tuple[float, float]
    offset: float


def flagged(plan: Plan, threshold: float | None = None) -> list[int]:
    """Indices into ``plan.swings`` of the landings whose stance clearance is under
    ``threshold`` [m] (default :data:`REPAIR_M`)."""
    threshold = REPAIR_M if threshold is None else threshold
    return [
        i
        for i, w in enumerate(plan.swings or [])
        if w.clearance_stance_shank is not None and w.clearance_stance_shank < threshold
        and w.to_footstep >= 0
    ]  # fmt: skip


def least_stance_clearance(plan: Plan) -> float:
    """The plan's least stance clearance over its landings [m] (inf: none measured)."""
    vals = [w.clearance_stance_shank for w in plan.swings or []
            if w.clearance_stance_shank is not None]  # fmt: skip
    return float(min(vals)) if vals else float("inf")


def cuts_for(
    plan: Plan, robot: RobotModel, threshold: float | None = None
) -> tuple[list[LegCut], list[str]]:
    """The cuts that move each flagged landing (:func:`flagged`) off the neighbour its standing
    shank comes nearest, and notes on the ones not made."""
    from planner.swing_clearance import prisms_of
    from planner.swing_plan import LegPoser, stance_clearance, swing_tasks, trunks_of

    idx = flagged(plan, threshold)
    if not idx or plan.motion is None:
        return [], []
    regions = plan.scenario.region_objects()
    prisms = prisms_of(regions)
    polys = [shapely.Polygon(r.vertices[:, :2]) for r in regions]
    tasks = swing_tasks(plan, robot)
    trunks = list(trunks_of(plan, robot, tasks).values())
    by_landing = {t.to_footstep: (n, t) for n, t in enumerate(tasks)}
    t_end = float(plan.motion.t[-1])
    legs = list(plan.legs)
    cuts: list[LegCut] = []
    notes: list[str] = []  # nothing is skipped here yet; stage 1 notes a cut it cannot make
    seen: set[tuple[int, int, int]] = set()
    for i in idx:
        w = plan.swings[i]  # type: ignore[index]
        fs = plan.footsteps[w.to_footstep]
        l, r = legs.index(fs.leg), fs.region
        found = by_landing.get(w.to_footstep)
        if found is None:
            continue
        n, task = found
        nxt = next((u for u in tasks[n + 1 :] if u.leg == task.leg), None)
        t1 = nxt.t0 if nxt else t_end
        p = shapely.Point(fs.position[:2])
        # each nearby region alone: the one the standing shank comes nearest
        best, worst = -1, np.inf
        for q, poly in enumerate(polys):
            if q == r or poly.distance(p) > NEAR_M:
                continue
            c = stance_clearance(LegPoser(robot, [prisms[q]]), l, task.p1, task.t1, t1, trunks)
            if c < worst:
                best, worst = q, c
        if best < 0 or (l, r, best) in seen:
            continue
        seen.add((l, r, best))
        a, b = shapely.ops.nearest_points(polys[r], polys[best])
        d = np.array([b.x - a.x, b.y - a.y])
        if np.linalg.norm(d) < 1e-6:  # touching: centre to centre
            ca, cb = polys[r].centroid, polys[best].centroid
            d = np.array([cb.x - ca.x, cb.y - ca.y])
        nrm = d / max(float(np.linalg.norm(d)), 1e-12)
        offset = float(nrm @ np.asarray(fs.position[:2], float)) - cut_distance(robot)
        cuts.append(LegCut(l, r, (float(nrm[0]), float(nrm[1])), offset))
    return cuts, notes


def cut_distance(robot: RobotModel) -> float:
    """[m] how much further from the neighbour a cut keeps the foot (:data:`CUT_FRACTION`)."""
    return CUT_FRACTION * float(robot.nominal_height)


def describe(cuts: list[LegCut], robot: RobotModel) -> str:
    """The plan message's words for the cuts made."""
    legs = list(robot.leg_names)
    what = ", ".join(f"{legs[c.leg]} on region {c.region}" for c in cuts[:6])
    more = " ..." if len(cuts) > 6 else ""
    return (f"stance repair: {len(cuts)} foothold(s) moved {cut_distance(robot) * 100:.1f} cm "
            f"off the neighbour a standing shank came within {REPAIR_M * 1000:.0f} mm of "
            f"({what}{more})")  # fmt: skip
