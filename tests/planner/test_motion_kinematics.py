"""Stage 2's kinematic family (planner/motion/kinematics.py), checked from the plan document:
the trunk implied by the CoM keeps every stance foot within its leg's reach, and the CoM height
stays in its band. The checks recompute the trunk and the reach boxes from the robot model,
not from the planner's rows."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import robots
from planner.motion import plan_motion, solve_motion
from planner.motion.kinematics import least_excess, reach_polygons
from planner.motion.params import MotionParams
from planner.motion.schedule import build_schedule
from planner.motion.zmp import plan_zmp
from planner.templates import case


def _excess_box(robot, com, yaw, contacts) -> np.ndarray:
    """Per knot the worst excess [m] of a stance foot outside its reach box or octagon,
    from first principles: trunk b = r − R com_B, nominal foot b + R nominal_foot_B."""
    legs = {leg.name: leg for leg in robot.legs}
    lo = np.array([leg.reach_box_B[0] for leg in robot.legs])
    hi = np.array([leg.reach_box_B[1] for leg in robot.legs])
    rad = np.array([leg.reach_radius for leg in robot.legs])
    use_box = np.mean(np.prod(hi - lo, axis=1)) >= np.mean(2 * math.sqrt(2) * rad**2)
    out = np.zeros(len(com))
    for k in range(len(contacts)):
        # the feet lifting at knot k still stand on their footholds at t_k
        now = {cf.leg for cf in contacts[k]}
        cs = list(contacts[k]) + ([cf for cf in contacts[k - 1] if cf.leg not in now] if k else [])
        c, s = math.cos(yaw[k]), math.sin(yaw[k])
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        base = np.asarray(com[k]) - R @ robot.com_B
        worst = -np.inf
        for cf in cs:
            leg = legs[cf.leg]
            d = (R.T @ (np.asarray(cf.position) - base) - leg.nominal_foot_B)[:2]
            if use_box:
                e = max(*(d - leg.reach_box_B[1]), *(leg.reach_box_B[0] - d))
            else:
                ang = 2 * np.pi * (np.arange(8) + 0.5) / 8
                e = float(np.max(np.column_stack([np.cos(ang), np.sin(ang)]) @ d)) - (
                    leg.reach_radius * math.cos(math.pi / 8)
                )
            worst = max(worst, e)
        out[k] = worst
    return out


@pytest.mark.parametrize("robot_id", ["littledog", "hexapod"])
def test_reach_polygons_match_the_robot_boxes(robot_id):
    robot = robots.load(robot_id)
    for leg, (G, h) in zip(robot.legs, reach_polygons(robot)):
        # the nominal foot (offset 0) is strictly inside; a point beyond the reach radius
        # along any axis is outside
        assert np.all(h > 0)
        for ax in ([1, 0], [-1, 0], [0, 1], [0, -1]):
            far = np.array(ax, float) * 2 * max(leg.reach_radius, np.abs(leg.reach_box_B).max())
            assert np.max(G @ far - h) > 0


@pytest.mark.parametrize("robot_id,step", [("littledog", 0.10), ("hexapod", 0.08), ("go2", 0.16)])
def test_cwc_and_zmp_keep_stance_feet_in_reach(robot_id, step):
    """Long trot steps (within the box, so a reachable trunk exists at every knot, the
    lift-off knots included -- at 12 cm LittleDog's lifting pair is 1.4 cm short there): the
    planned trunk keeps every stance foot inside its reach; without the family it does not."""
    robot = robots.load(robot_id)
    sc, regions, fs = case(robot, "trot", cycles=3, step=step)
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "optimal", res.message
    m = res.motion
    yaw = np.zeros(len(m.t))  # the case walks straight at yaw 0
    exc = _excess_box(robot, m.com, yaw, m.contacts)
    assert exc.max() <= 1e-5, exc.max()
    assert res.extras["reach_excess_m"] <= 1e-5
    z = plan_zmp(sc, robot, regions, fs)
    assert z.status == "optimal"
    # the ZMP QP's reach slack is bounded like stage 2's (what the footholds force, 0 here, +
    # reach_tolerance); before the bound its soft penalty left 6 mm on LittleDog's 12 cm trot
    tol = MotionParams.from_settings(sc.motion, robot).reach_tolerance
    assert _excess_box(robot, z.zmp.com, yaw, m.contacts).max() <= tol + 1e-4
    # the height band, recomputed from the schedule's nominal (feet mean + com_height)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    band = 0.25 * min(leg.reach_radius for leg in robot.legs)
    assert np.max(np.abs(np.asarray(m.com)[:, 2] - sched.nominal_com[:, 2])) <= band + 1e-6


def _half(robot):
    """``robot`` with reach boxes and discs of half size (what ``reach_fraction=0.5`` imposes)."""
    return replace(robot, legs=tuple(
        replace(leg, reach_box_B=(0.5 * leg.reach_box_B[0], 0.5 * leg.reach_box_B[1]),
                reach_radius=0.5 * leg.reach_radius) for leg in robot.legs))  # fmt: skip


def test_reach_is_active_on_a_case_that_violates_it_without():
    """With the family off, stage 2 moves the CoM where a foot leaves its (half-size) reach by
    more than the footholds force (the reason the family exists); with it on, the excess
    recomputed from first principles is the forced one and the result reports it."""
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=3, step=0.12, reach_fraction=0.5)
    on = plan_motion(sc, robot, regions, fs)
    sc_off, _, _ = case(robot, "trot", cycles=3, step=0.12, reach_fraction=None)
    off = plan_motion(sc_off, robot, regions, fs)
    p = MotionParams.from_settings(sc.motion, robot)
    forced = least_excess(build_schedule(fs, robot.leg_names, regions, p), robot, p)
    yaw = np.zeros(len(on.motion.t))
    ex_on = _excess_box(_half(robot), on.motion.com, yaw, on.motion.contacts)
    ex_off = _excess_box(_half(robot), off.motion.com, yaw, off.motion.contacts)
    assert np.max(ex_off - forced) > 0.005  # free: the CoM leaves feet out of reach
    assert np.all(ex_on <= forced + p.reach_tolerance + 1e-5)
    assert on.extras["reach_excess_m"] == pytest.approx(max(ex_on.max(), 0.0), abs=1e-4)


def test_schedule_yaw_follows_the_footstep_yaws():
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=2)
    turned = [f.model_copy(update={"yaw": 0.1 * f.phase}) for f in fs]
    p = MotionParams.from_settings(sc.motion, robot)
    s = build_schedule(turned, robot.leg_names, regions, p)
    assert s.yaw[0] == 0.0
    # at each swing's touch-down knot the yaw is that phase's footstep yaw
    for k in range(1, s.n_knots):
        if s.kind_of_knot[k] == "transfer" and s.kind_of_knot[k - 1] == "swing":
            assert s.yaw[k] == pytest.approx(0.1 * s.phase_of_knot[k])


def _hip_excess(robot, com, yaw, contacts) -> np.ndarray:
    """Per knot the worst |foot centre − hip| − max_reach [m] of the feet in reach (the
    lifting ones included), from first principles: hip = r + R (hip_B − com_B), the foot
    centre one foot radius above the contact point (flat ground)."""
    legs = {leg.name: leg for leg in robot.legs}
    out = np.full(len(com), -np.inf)
    for k in range(len(contacts)):
        now = {cf.leg for cf in contacts[k]}
        cs = list(contacts[k]) + ([cf for cf in contacts[k - 1] if cf.leg not in now] if k else [])
        c, s = math.cos(yaw[k]), math.sin(yaw[k])
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        for cf in cs:
            leg = legs[cf.leg]
            hip = np.asarray(com[k]) + R @ (leg.hip_B - robot.com_B)
            foot = np.asarray(cf.position) + robot.foot_radius * np.asarray(cf.normal)
            out[k] = max(out[k], float(np.linalg.norm(foot - hip)) - leg.max_reach)
    return out


def test_least_excess_is_the_smallest_excess_a_trunk_can_have():
    """Known answer by brute force: at every knot of a trot whose half-size polygons cannot
    all be met, σ* (one SOCP over all knots) equals the smallest worst-foot excess over a
    1 mm grid of trunk positions, and it is positive somewhere (so the bound below bites)."""

    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=2, step=0.12, reach_fraction=0.5)
    p = MotionParams.from_settings(sc.motion, robot).without("leg_length")
    sched = build_schedule(fs, robot.leg_names, regions, p)
    sigma = least_excess(sched, robot, p)
    polys = reach_polygons(robot)
    assert sigma.max() > 0.005
    g = np.arange(-0.06, 0.06, 0.001)
    X, Y = np.meshgrid(g, g)
    for k in np.flatnonzero(sigma > 0)[:6]:
        c0 = sched.positions(k)[:, :2].mean(axis=0)
        worst = np.full(X.shape, -np.inf)
        for d in (0, 1):
            if k - d < 0:
                continue
            for cf in sched.contacts[k - d]:
                if d == 1 and cf.leg in {c.leg for c in sched.contacts[k]}:
                    continue
                j = robot.leg_names.index(cf.leg)
                G, hh = polys[j]
                off = np.asarray(cf.position[:2]) - (c0 + np.stack([X, Y], -1)) + robot.com_B[:2]
                off = off - robot.legs[j].nominal_foot_B[:2]
                e = np.max(off @ G.T - 0.5 * hh, axis=-1)
                worst = np.maximum(worst, e)
        assert sigma[k] == pytest.approx(max(worst.min(), 0.0), abs=1.5e-3)


def test_stage2_excess_is_only_what_the_footholds_force():
    """The reach slack is bounded by σ* + reach_tolerance (kinematics.reach_bound): the plan's
    excess, recomputed from first principles, never exceeds the forced one by more."""

    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=3, step=0.12, reach_fraction=0.5)
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "optimal", res.message
    p = MotionParams.from_settings(sc.motion, robot)
    sigma = least_excess(build_schedule(fs, robot.leg_names, regions, p), robot, p)
    m = res.motion
    ex = _excess_box(robot, m.com, np.zeros(len(m.t)), m.contacts)
    # _excess_box measures the full polygons; the case's are half-size: rescale the check
    half = replace(robot, legs=tuple(
        replace(leg, reach_box_B=(0.5 * leg.reach_box_B[0], 0.5 * leg.reach_box_B[1]),
                reach_radius=0.5 * leg.reach_radius) for leg in robot.legs))  # fmt: skip
    ex = _excess_box(half, m.com, np.zeros(len(m.t)), m.contacts)
    assert np.all(ex <= sigma + p.reach_tolerance + 1e-5), (ex - sigma).max()
    assert res.extras["reach_forced_m"] == pytest.approx(sigma.max())


@pytest.mark.parametrize("robot_id,raise_", [("littledog", 0.15), ("go2", 0.2)])
def test_legs_stay_within_their_length(robot_id, raise_):
    """The leg-length family: with the CoM asked 15-20 % of a leg above nominal (the polygons alone
    would let the hips rise beyond the legs' length), every hip stays within max_reach of its
    feet; without the family the same case stretches a leg beyond it."""
    robot = robots.load(robot_id)
    h = float(robot.nominal_height + robot.com_B[2]) + raise_ * robot.legs[0].max_reach
    sc, regions, fs = case(robot, "trot", cycles=2, step=0.1, com_height=h)
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "optimal", res.message
    m = res.motion
    yaw = np.zeros(len(m.t))
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    # what the height band forces (the x-y polygons and the leg lengths together)
    sigma = least_excess(sched, robot, p)
    bound = sigma + p.reach_tolerance + 1e-5
    assert np.all(_hip_excess(robot, m.com, yaw, m.contacts) <= bound)
    free = solve_motion(sched, robot, p.without("leg_length"))
    assert np.max(_hip_excess(robot, free.motion.com, yaw, free.motion.contacts) - sigma) > 0.005
