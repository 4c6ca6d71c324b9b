"""Hand-built crawl plans: a plan document made without the optimisers, for testing the check.

A one-leg-at-a-time crawl straight ahead on a scenario's terrain: every leg steps ``step``
metres along the start heading once per cycle (hind before fore, left side first). The knot
timeline is stage 2's (:func:`planner.motion.schedule.build_schedule`); the CoM stands over the
centroid of the support polygon of every swing (the support triangle of a quadruped) and moves
between those centroids by smooth steps (at rest at each) while all feet are down, at the
robot's nominal CoM height over the mean foot height. Contact forces are the minimum-norm
forces whose resultant is the gravito-inertial force ``m (c̈ - g)`` with zero moment about
the CoM (:func:`sim.reference.min_norm_forces`, the ZMP baseline's). The goal of the
returned plan's scenario is its final stance centre, so a perfect tracker reaches it.

These plans are statically stable by construction (CoM over the support polygon, slow), which
is what makes them a fair test of the controller before the planners exist.
"""

from __future__ import annotations

import numpy as np

from planner.motion.params import MotionParams
from planner.motion.schedule import build_schedule
from planner.plan import ContactForce, Footstep, Motion, Plan
from planner.scenario import Scenario
from robots.model import RobotModel
from sim.reference import min_norm_forces


def crawl_order(legs: tuple[str, ...]) -> list[str]:
    """Leg order of a crawl/wave gait: hind to fore on the left, then on the right."""
    left = [leg for leg in legs if leg.startswith("L")]
    right = [leg for leg in legs if leg.startswith("R")]
    return list(reversed(left)) + list(reversed(right))


def pair_order(legs: tuple[str, ...]) -> list[list[str]]:
    """Leg groups of a trot (quadruped: LF+RH, RF+LH) or tripod gait (L1 R2 L3, R1 L2 R3)."""
    if len(legs) == 4:
        return [["LF", "RH"], ["RF", "LH"]]
    if len(legs) == 6:
        return [["L1", "R2", "L3"], ["R1", "L2", "R3"]]
    raise ValueError(f"no pair gait for legs {legs}")


def crawl_plan(
    scenario: Scenario,
    robot: RobotModel,
    *,
    step: float = 0.04,
    cycles: int = 2,
    swing_duration: float = 0.4,
    transfer_duration: float = 0.3,
    dt: float = 0.1,
    edge_margin: float = 0.015,
    gait: str = "crawl",
) -> Plan:
    """A crawl of ``cycles`` x n_legs steps of ``step`` metres (see the module docstring).

    ``gait="trot"`` moves diagonal pairs instead (a quadruped's trot, a hexapod's tripod): the
    CoM then stands on the support diagonal's midpoint (or over the tripod's centroid) during
    each swing and shifts while all feet are down -- a quasi-static trot.

    A foothold that would fall in a gap (or within ``edge_margin`` m of a region's edge) is
    moved along the heading to the nearest point on a region, by at most one step.
    """
    regions = scenario.region_objects()
    yaw = scenario.start.yaw
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    stance = robot.nominal_stance_W(scenario.start.xy, yaw)

    def region_at(p: np.ndarray) -> tuple[int, float]:
        best, best_z = -1, -np.inf
        for i, r in enumerate(regions):
            if np.all(r.A_xy @ p[:2] <= r.b_xy - edge_margin):
                z = float(r.height_at(p[:2]))
                if z > best_z:
                    best, best_z = i, z
        return best, best_z

    def on_terrain(p: np.ndarray) -> tuple[np.ndarray, int]:
        # the nearest point along the heading that is on a region, at least edge_margin
        # inside it (the nearer of forwards and backwards, up to one step)
        for d in sorted(np.arange(-step, step + 1e-9, 0.005), key=abs):
            q = p + d * heading
            best, z = region_at(q)
            if best >= 0:
                return np.array([q[0], q[1], z]), best
        raise ValueError(f"crawl foothold {p[:2]} is over a gap")

    legs = robot.leg_names
    footsteps: list[Footstep] = []
    current = {}
    for l, leg in enumerate(legs):
        p, reg = on_terrain(stance[l])
        current[leg] = p
        footsteps.append(Footstep(leg=leg, position=p.tolist(), yaw=yaw, region=reg, phase=0))
    phase = 0
    groups = [[leg] for leg in crawl_order(legs)] if gait == "crawl" else pair_order(legs)
    for c in range(cycles):
        for group in groups:
            phase += 1
            for leg in group:
                # a trot's first pair takes half a step so the stance stays a parallelogram
                d = step / 2 if gait != "crawl" and c == 0 and group is groups[0] else step
                p, reg = on_terrain(current[leg] + d * heading)
                current[leg] = p
                footsteps.append(
                    Footstep(leg=leg, position=p.tolist(), yaw=yaw, region=reg, phase=phase)
                )

    params = MotionParams.for_robot(robot, dt=dt, swing_duration=swing_duration,
                                    transfer_duration=transfer_duration,
                                    rest_duration=swing_duration)  # fmt: skip
    sched = build_schedule(footsteps, legs, regions, params)
    K = sched.n_knots
    t = sched.t
    key = np.full((K, 2), np.nan)
    for k in range(K):
        if sched.kind_of_knot[k] == "swing":
            key[k] = sched.positions(k)[:, :2].mean(axis=0)
    key[0] = sched.positions(0)[:, :2].mean(axis=0)
    key[-1] = sched.positions(K - 1)[:, :2].mean(axis=0)
    ok = np.flatnonzero(~np.isnan(key[:, 0]))
    com = np.zeros((K, 3))
    for k in range(K):  # smooth steps between the key knots: at rest at every key knot
        j = int(np.clip(np.searchsorted(ok, k, side="right") - 1, 0, len(ok) - 2))
        a, b = ok[j], ok[j + 1]
        u = (t[k] - t[a]) / (t[b] - t[a]) if b > a else 1.0
        w = 3 * u**2 - 2 * u**3
        com[k, :2] = (1 - w) * key[a] + w * key[b]
    com[:, 2] = sched.support_height + params.com_height
    vel = np.gradient(com, t, axis=0)
    vel[0] = vel[-1] = 0.0
    acc = np.gradient(vel, t, axis=0)
    contacts = []
    for k in range(K):
        cs = sched.contacts[k]
        f = min_norm_forces(sched.positions(k), com[k], robot.mass, acc[k])
        contacts.append([
            ContactForce(leg=c.leg, position=list(c.position), normal=list(c.normal), mu=c.mu,
                         force=f[j].tolist())
            for j, c in enumerate(cs)
        ])  # fmt: skip
    motion = Motion(
        mass=robot.mass, t=t.tolist(), com=com.tolist(), com_velocity=vel.tolist(),
        com_acceleration=acc.tolist(), angular_momentum=np.zeros((K, 3)).tolist(),
        cwc_margin=[0.0] * K, contacts=contacts, phase_of_knot=sched.phase_of_knot.tolist(),
        margin_definition="hand-built crawl (not computed)",
    )  # fmt: skip
    final = np.array([current[leg] for leg in legs]).mean(axis=0)
    goal_xy = (final[:2] - (robot.nominal_stance_W((0.0, 0.0), yaw)[:, :2].mean(axis=0))).tolist()
    sc = scenario.model_copy(
        update={"goal": scenario.goal.model_copy(update={"xy": goal_xy, "yaw": yaw})}
    )
    return Plan(
        status="feasible", message="hand-built crawl", robot=robot.id, legs=list(legs),
        scenario=sc, footsteps=footsteps, motion=motion,
    )  # fmt: skip
