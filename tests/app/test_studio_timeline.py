"""Plan playback (app/studio_timeline.py)."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from app.studio_timeline import Timeline
from robots.frames import rot_z
from tests.app.studio_fixtures import hand_plan


@pytest.fixture(scope="module")
def robot():
    return robots.load("littledog")


@pytest.fixture(scope="module")
def plan():
    return hand_plan("flat-littledog")


def test_stance_feet_are_at_their_contacts_at_every_knot(plan, robot):
    tl = Timeline(plan, robot)
    for k, tk in enumerate(tl.t):
        feet = tl.feet_at(float(tk))
        for c in plan["motion"]["contacts"][k]:
            np.testing.assert_allclose(feet[tl.leg_index[c["leg"]]], c["position"], atol=1e-9)


def test_one_swing_per_step_lifting_above_both_footholds(plan, robot):
    tl = Timeline(plan, robot)
    n_steps = sum(1 for s in plan["footsteps"] if s["phase"] > 0)
    assert len(tl.swings) == n_steps
    for sw in tl.swings:
        mid = tl.feet_at(0.5 * (sw.t_lift + sw.t_touch))[sw.leg]
        assert mid[2] > max(sw.p0[2], sw.p1[2]) + 0.5 * robot.swing_height
        # the swing lands where the plan's next contact of that leg is
        k = tl.knot(sw.t_touch)
        c = next(c for c in plan["motion"]["contacts"][k] if c["leg"] == tl.legs[sw.leg])
        np.testing.assert_allclose(sw.p1, c["position"])


def test_trunk_puts_the_model_com_on_the_planned_com(plan, robot):
    tl = Timeline(plan, robot)
    for t in np.linspace(0, tl.duration, 7):
        base, yaw = tl.base_at(float(t))
        np.testing.assert_allclose(base + rot_z(yaw) @ robot.com_B, tl.com_at(float(t)), atol=1e-9)
        assert yaw == pytest.approx(0.0)  # the planned yaw of every cycle


def test_stance_intervals_hold_every_contact_of_the_plan(plan, robot):
    """The gait diagram's stances (app/studio_gait.py) cover each knot where the plan has
    the foot in contact, and a leg's stances are one more than its steps."""
    tl = Timeline(plan, robot)
    stances = tl.stance_intervals()
    for k, knot in enumerate(plan["motion"]["contacts"]):
        for c in knot:
            i = tl.leg_index[c["leg"]]
            assert any(a <= tl.t[k] <= b for a, b in stances[i]), (c["leg"], k)
    for i, leg in enumerate(tl.legs):
        steps = sum(1 for s in plan["footsteps"] if s["leg"] == leg and s["phase"] > 0)
        assert len(stances[i]) == steps + 1


def test_footsteps_only_plan_is_timed_by_phases(plan, robot):
    p = dict(plan, motion=None, zmp=None)
    tl = Timeline(p, robot)
    assert not tl.planned_motion
    n_phase = max(s["phase"] for s in p["footsteps"])
    T = p["scenario"].get("motion", {}).get("swing_duration", 0.4)
    assert tl.duration == pytest.approx(n_phase * T)
    last = {s["leg"]: s["position"] for s in p["footsteps"]}
    feet = tl.feet_at(tl.duration)
    for leg, pos in last.items():
        np.testing.assert_allclose(feet[tl.leg_index[leg]], pos, atol=1e-9)
    base, _ = tl.base_at(0.0)
    assert base[2] == pytest.approx(robot.nominal_height)


def test_playback_is_the_checks_reference(plan, robot):
    """The studio plays what the MuJoCo check tracks: the same trunk, CoM and swing times."""
    from planner.plan import Plan
    from sim.reference import MotionReference

    tl = Timeline(plan, robot)
    ref = MotionReference(Plan.model_validate(plan), robot)
    for t in np.linspace(0, tl.duration, 23):
        base, yaw = tl.base_at(float(t))
        ref_base, ref_yaw = ref.base_at(float(t))
        np.testing.assert_array_equal(base, ref_base)
        assert yaw == ref_yaw
        np.testing.assert_array_equal(tl.com_at(float(t)), ref.com_at(float(t))[0])
    lifts = sorted((sw.leg, sw.t_lift, sw.t_touch) for sw in tl.swings)
    want = sorted(
        (l, a.t1, b.t0) for l, sts in enumerate(ref.stances) for a, b in zip(sts[:-1], sts[1:])
    )
    assert lifts == want
    # a foot lifts at the first knot without it, not at its last contact knot
    for sw in tl.swings:
        k = tl.knot(sw.t_lift)
        assert tl.legs[sw.leg] not in {c["leg"] for c in plan["motion"]["contacts"][k]}


def test_reference_poses_are_the_checks_ik_of_the_plan(plan, robot):
    """The drawn robot's pose is what the check's controller aims at, sample for sample."""
    from app.studio_timeline import reference_poses
    from planner.plan import Plan
    from sim.check import _prepare
    from sim.document import CheckSettings

    tl = Timeline(plan, robot)
    poses = reference_poses(tl, robot.joint_names)
    assert poses is not None
    p = Plan.model_validate(plan)
    table = _prepare(p, robot, CheckSettings().resolved(robot.nominal_height), "cwc").table
    assert table.q.shape[1] == poses.q.shape[1]
    for t in np.linspace(0.0, tl.duration, 9):
        k = table.index(float(t))
        base, _, q = poses.at(float(table.t[k]))
        np.testing.assert_allclose(q, table.q[k], atol=1e-9)
        np.testing.assert_allclose(base, table.base[k], atol=1e-9)
    assert reference_poses(Timeline(dict(plan, motion=None, zmp=None), robot), ()) is None
