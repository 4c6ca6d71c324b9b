"""The MuJoCo check on hand-built crawl plans: passes when it should, fails when it should."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robots
from planner.plan import Plan
from planner.scenario import Scenario
from sim.check import check_plan
from sim.document import CheckResult
from sim.reference import MotionReference, swing_point
from terrains import scenarios
from tests.sim.handmade import crawl_plan


def _scenario(name: str) -> Scenario:
    return Scenario.model_validate(scenarios.load(name))


@pytest.fixture(scope="module")
def littledog_crawl() -> Plan:
    return crawl_plan(_scenario("flat-littledog"), robots.load("littledog"), step=0.04)


@pytest.fixture(scope="module")
def littledog_result(littledog_crawl) -> CheckResult:
    return check_plan(littledog_crawl)


def test_swing_point_ends_apex_and_vertical_lift():
    p0, p1 = np.array([0.0, 0.0, 0.01]), np.array([0.1, 0.0, 0.05])
    np.testing.assert_allclose(swing_point(p0, p1, 0.0, 0.03), p0)
    np.testing.assert_allclose(swing_point(p0, p1, 1.0, 0.03), p1)
    assert swing_point(p0, p1, 0.5, 0.03)[2] == pytest.approx(0.05 + 0.03)
    early = swing_point(p0, p1, 0.1, 0.03)
    assert early[0] == 0.0 and early[2] > p0[2]  # rises before it moves


def test_reference_follows_stage2_contact_convention(littledog_crawl):
    ref = MotionReference(littledog_crawl, robots.load("littledog"))
    m = littledog_crawl.motion
    for l, leg in enumerate(ref.legs):
        for st in ref.stances[l]:
            k0 = int(np.argmin(np.abs(np.asarray(m.t) - st.t0)))
            assert leg in {c.leg for c in m.contacts[k0]}, "touch-down knot carries the foot"
            if st.t1 < m.t[-1]:
                k1 = int(np.argmin(np.abs(np.asarray(m.t) - st.t1)))
                assert leg not in {c.leg for c in m.contacts[k1]}, "lift-off knot has no force"
            assert st.footstep >= 0
    # every planned step is one stance after the initial one
    n_steps = sum(1 for f in littledog_crawl.footsteps if f.phase > 0)
    assert sum(len(s) - 1 for s in ref.stances) == n_steps


def test_handmade_crawl_passes_for_littledog(littledog_result, littledog_crawl):
    r = littledog_result
    assert r.ok, r.reason
    assert not r.fell and r.reached_goal and r.reason == ""
    n_steps = sum(1 for f in littledog_crawl.footsteps if f.phase > 0)
    assert len(r.touchdowns) == n_steps
    assert all(td.t_actual is not None for td in r.touchdowns)
    assert r.max_foothold_error_m < r.settings.foothold_tolerance_m
    assert r.max_slip_m < r.settings.slip_tolerance_m
    assert r.max_ik_error_m < 1e-4
    assert r.sim_time_s >= littledog_crawl.motion.t[-1]


def test_recording_is_consistent(littledog_result, littledog_crawl):
    rec = littledog_result.recording
    assert rec is not None
    n = len(rec.t)
    assert rec.rate_hz == pytest.approx(30.0, rel=0.05)
    assert n == pytest.approx(littledog_result.sim_time_s * rec.rate_hz, abs=2)
    keys = ("base_position", "base_quaternion", "joint_positions", "feet", "contacts",
            "planned_base_position", "planned_base_yaw", "planned_com", "planned_feet")  # fmt: skip
    for key in keys:
        assert len(getattr(rec, key)) == n, key
    q = np.array(rec.base_quaternion)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-3)
    assert len(rec.joint_positions[0]) == len(rec.joint_names) == 12
    assert rec.legs == littledog_crawl.legs
    # the simulated trunk follows the ghost within a couple of centimetres
    err = np.linalg.norm(np.array(rec.base_position) - np.array(rec.planned_base_position), axis=1)
    assert err.max() < 0.03
    # contacts: every leg is off the ground at some recorded instant, and on it at most
    c = np.array(rec.contacts)
    assert (~c).any(axis=0).all() and c.mean() > 0.8


def test_check_reports_goal_not_reached(littledog_crawl):
    far = littledog_crawl.scenario.model_copy(
        update={"goal": littledog_crawl.scenario.goal.model_copy(update={"xy": [1.0, 0.0]})}
    )
    r = check_plan(littledog_crawl.model_copy(update={"scenario": far}))
    assert not r.ok and not r.reached_goal and not r.fell
    assert "goal not reached" in r.reason and r.goal_error_m > 0.8


def test_steps_into_a_gap_fail(littledog_crawl):
    """Take the terrain away under the stepping feet: the check must see it."""
    sc = littledog_crawl.scenario
    start_only = [{"vertices": [[-0.2, -0.2, 0.0], [0.11, -0.2, 0.0], [0.11, 0.2, 0.0],
                                [-0.2, 0.2, 0.0]]}]  # fmt: skip
    gap = Scenario.model_validate({**sc.model_dump(), "regions": start_only})
    r = check_plan(littledog_crawl.model_copy(update={"scenario": gap}))
    assert not r.ok
    assert r.fell or r.max_foothold_error_m > r.settings.foothold_tolerance_m
    assert r.reason


def test_a_plan_without_motion_is_not_simulated(littledog_crawl):
    r = check_plan(littledog_crawl.model_copy(update={"motion": None}))
    assert not r.ok and r.sim_time_s == 0.0 and "no motion" in r.reason
    r = check_plan(littledog_crawl.model_copy(update={"status": "infeasible", "message": "x"}))
    assert not r.ok and "infeasible" in r.reason


@pytest.mark.slow
def test_handmade_crawl_passes_for_hexapod():
    plan = crawl_plan(_scenario("flat-hexapod"), robots.load("hexapod"), step=0.02)
    r = check_plan(plan)
    assert r.ok, r.reason
    assert len(r.touchdowns) == 12 and all(td.t_actual is not None for td in r.touchdowns)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("robot_id", "step", "gait"),
    [("littledog", 0.04, "trot"), ("go2", 0.08, "trot"), ("go2", 0.06, "crawl"),
     ("hexapod", 0.03, "trot")],
)  # fmt: skip
def test_handmade_gaits_pass(robot_id, step, gait):
    """Quasi-static trots (two feet in support: the capture-point stepping is what keeps them
    up), the go2 crawl and the hexapod tripod, with the one set of gains per robot."""
    sc = _scenario(f"flat-{robot_id}")
    plan = crawl_plan(sc, robots.load(robot_id), step=step, cycles=3, gait=gait)
    r = check_plan(plan)
    assert r.ok, r.reason
    assert r.tracked_plan and r.plan_end_base_error_m < r.settings.goal_tolerance_m


def test_stance_foot_reference_rolls_on_its_sphere():
    """A stance foot's sphere centre moves by r (dphi x n) as the lower leg turns (rolling
    without slip); held fixed, it pushed the trunk ahead by r dphi every stance (~8 mm at
    LittleDog's 12 cm strides). At touch-down the centre is the planned one again."""
    from robots.ik import LegIK
    from sim.controller import control_table
    from sim.gains import gains_for
    from sim.scene import build_scene

    robot = robots.load("littledog")
    plan = crawl_plan(_scenario("flat-littledog"), robot, step=0.08, cycles=1, gait="trot")
    scene = build_scene(plan.scenario, robot, gains_for(robot))
    ref = MotionReference(plan, robot)
    ticks = np.arange(ref.t_start, ref.t_end, 0.01)
    rolled = control_table(ref, LegIK(robot, scene.names.joints), ticks, rolling=True)
    fixed = control_table(ref, LegIK(robot, scene.names.joints), ticks, rolling=False)
    shift = rolled.feet - fixed.feet
    stance = rolled.stance
    assert np.abs(shift[..., 2]).max() < 1e-9  # flat ground: rolling moves the centre level
    # the hips pass over the stance feet: the centres roll forward, by a few millimetres
    moving = stance & (np.abs(shift[..., 0]) > 1e-4)
    assert moving.any()
    assert shift[..., 0][moving].min() > -1e-3 and shift[..., 0].max() > 2e-3
    assert 1e-3 < np.abs(shift).max() < robot.foot_radius * np.pi / 2
    # touch-downs: the first stance sample of every later stance has no shift
    first = stance[1:] & ~stance[:-1]
    assert first.any() and np.abs(shift[1:][first]).max() < 1e-9


def test_pushed_start_is_reproducible_and_robustness_counts_it(littledog_crawl):
    from sim.check import check_robustness
    from sim.document import CheckSettings

    s = CheckSettings(push_seed=3, push_velocity=0.1, hold_s=0.0)
    a, b = check_plan(littledog_crawl, settings=s), check_plan(littledog_crawl, settings=s)
    assert a.recording.base_position == b.recording.base_position  # same seed, same run
    plain = check_plan(littledog_crawl, settings=CheckSettings(hold_s=0.0))
    # the push moves the trunk during the settling time (it is damped by the stance)
    moved = np.abs(np.subtract(a.recording.base_position[3], plain.recording.base_position[3]))
    assert moved[:2].max() > 1e-4
    rob = check_robustness(littledog_crawl, trials=2, push_velocity=0.05)
    assert rob.seeds == [0, 1] and len(rob.ok) == len(rob.reasons) == 2
    assert rob.passed == sum(rob.ok) and all(o == (r == "") for o, r in zip(rob.ok, rob.reasons))
    assert "pushed starts pass" in rob.summary()
    # each trial's margin: its threshold nearest the limit, as the same pushed check reports it
    assert len(rob.worst) == 2 and "nearest a threshold" in rob.summary()
    again = check_plan(littledog_crawl, settings=CheckSettings(push_seed=0, push_velocity=0.05))
    t = max(again.thresholds, key=lambda t: t.fraction)
    assert rob.worst[0] == (t.name, pytest.approx(t.fraction))
    assert rob.worst_fraction == max(f for _, f in rob.worst)
    for ok, fell, (_, frac) in zip(rob.ok, rob.fell, rob.worst):
        assert ok == (frac <= 1.0 and not fell) or fell  # a pass is within every threshold


def test_swing_apex_clears_a_raised_point_between_the_footholds():
    p0, p1 = np.array([0.0, 0.0, 0.01]), np.array([0.1, 0.0, 0.01])
    assert swing_point(p0, p1, 0.5, 0.03)[2] == pytest.approx(0.04)
    assert swing_point(p0, p1, 0.5, 0.03, top=0.08)[2] == pytest.approx(0.11)
    np.testing.assert_allclose(swing_point(p0, p1, 1.0, 0.03, top=0.08), p1)


def test_terrain_attitude_is_the_plane_of_the_feet():
    from sim.controller import terrain_attitude

    xy = np.array([[0.1, 0.06], [0.1, -0.06], [-0.1, 0.06], [-0.1, -0.06]])
    feet = np.array([np.column_stack([xy, 0.1 * xy[:, 0] + 0.05])] * 5)  # z = 0.1 x + 0.05
    phi, omega = terrain_attitude(feet, rate=100.0)
    np.testing.assert_allclose(phi[-1], [0.0, -np.arctan(0.1), 0.0], atol=1e-12)
    np.testing.assert_allclose(omega, 0.0, atol=1e-9)
    R = pin.exp3(phi[-1])
    n = R @ [0.0, 0.0, 1.0]
    np.testing.assert_allclose(n, np.array([-0.1, 0.0, 1.0]) / np.hypot(0.1, 1.0), atol=1e-12)


def test_slip_is_sliding_in_contact_and_a_flight_in_stance_is_a_relanding():
    """A foot that moves through the air during its stance does not slide (slip 0); landing
    again is measured against its planned foothold. A foot that slides on the ground slips."""
    from types import SimpleNamespace

    import mujoco

    from sim.check import _Monitor, _slip_checks

    m = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body name='foot'><freejoint/>"
        "<geom type='sphere' size='0.01'/></body></worldbody></mujoco>"
    )
    d = mujoco.MjData(m)
    stance = SimpleNamespace(normal=np.array([0.0, 0.0, 1.0]), point=np.zeros(3), footstep=3,
                             t0=0.0)  # fmt: skip
    ref = SimpleNamespace(legs=["LF"], stances=[[stance]])
    mon = _Monitor(1)
    mon.model = m
    dt, body = 0.01, [1]

    def run(touching: bool, vx: float, n: int, t0: float) -> None:
        d.qvel[:] = 0.0
        d.qvel[0] = vx  # free joint: linear velocity first (world)
        for i in range(n):
            t = t0 + i * dt
            d.qpos[0] += vx * dt
            mujoco.mj_forward(m, d)
            feet = np.array([[d.qpos[0], 0.0, 0.01]])
            _slip_checks(mon, ref, np.array([0]), dt, d, body, 0.01, np.array([touching]), t,
                         feet)  # fmt: skip

    run(True, 0.0, 3, 0.0)  # standing
    run(False, 1.0, 2, 0.03)  # 2 cm through the air in 20 ms
    assert mon.slip[0] == pytest.approx(0.0)
    run(True, 0.0, 2, 0.05)  # lands again
    assert len(mon.relandings) == 1
    assert mon.relandings[0].error_m == pytest.approx(0.02, abs=1e-6)
    assert mon.relandings[0].footstep == 3
    run(True, 0.5, 3, 0.07)  # slides 1.5 cm on the ground
    assert mon.slip[0] == pytest.approx(0.015, abs=1e-6)
    assert len(mon.relandings) == 1


def test_reference_tracks_the_plans_swings_and_old_plans_keep_the_old_shape(littledog_crawl):
    """A plan with swings (planner/swing_plan.py): the check's reference follows their
    waypoints; a swing whose times do not match the schedule, or a plan without swings (an
    older document), keeps the unplanned shape."""
    from planner.swing import planned_swing_point
    from planner.swing_plan import plan_swings

    robot = robots.load("littledog")
    sp = plan_swings(littledog_crawl, robot)
    old = MotionReference(littledog_crawl, robot)
    n_swings = sum(len(s) - 1 for s in old.stances)
    assert len(sp.swings) == n_swings and all(s.clear for s in sp.swings), sp.message
    # lift the planned waypoints by 1 cm so the two shapes differ
    lifted = []
    for s in sp.swings:
        wp = np.asarray(s.waypoints)
        wp[1:-1, 3] += 0.01
        lifted.append(s.model_copy(update={"waypoints": wp.tolist()}))
    plan = littledog_crawl.model_copy(update={"swings": lifted})
    ref = MotionReference(Plan.model_validate_json(plan.model_dump_json()), robot)
    for s in lifted:
        l = ref.legs.index(s.leg)
        for t in np.linspace(s.t0, s.t1, 9):
            np.testing.assert_allclose(
                ref.foot_at(l, t), planned_swing_point(s.waypoints, t), atol=1e-5
            )
        mid = 0.5 * (s.t0 + s.t1)
        assert ref.foot_at(l, mid)[2] > old.foot_at(l, mid)[2] + 0.009
    shifted = [s.model_copy(update={"t0": s.t0 + 0.05}) for s in lifted]
    ref2 = MotionReference(littledog_crawl.model_copy(update={"swings": shifted}), robot)
    s = lifted[0]
    l = ref2.legs.index(s.leg)
    mid = 0.5 * (s.t0 + s.t1)
    np.testing.assert_allclose(ref2.foot_at(l, mid), old.foot_at(l, mid))
    assert Plan.model_validate(littledog_crawl.model_dump(exclude={"swings"})).swings == []


def test_crawl_with_planned_swings_passes(littledog_crawl):
    """The hand-made crawl with its planned swings still walks in physics."""
    from planner.swing_plan import plan_swings

    sp = plan_swings(littledog_crawl, robots.load("littledog"))
    r = check_plan(littledog_crawl.model_copy(update={"swings": sp.swings}))
    assert r.ok, r.reason


def test_a_pushed_walk_is_shoved_mid_walk_and_reproducibly(littledog_crawl):
    from sim.document import CheckSettings

    s = CheckSettings(push_seed=2, push_velocity=0.1, push_kind="walk", hold_s=0.0)
    a, b = check_plan(littledog_crawl, settings=s), check_plan(littledog_crawl, settings=s)
    assert a.recording.base_position == b.recording.base_position  # same seed, same run
    plain = check_plan(littledog_crawl, settings=CheckSettings(hold_s=0.0))
    pa, pp = np.array(a.recording.base_position), np.array(plain.recording.base_position)
    gap = np.abs(pa[:, :2] - pp[:, :2]).max(axis=1)
    first = int(np.argmax(gap > 1e-6))
    t = np.array(a.recording.t)
    motion_t = littledog_crawl.motion.t
    span = motion_t[-1] - motion_t[0]
    # nothing differs before the shove, which comes in the middle 60 % of the plan ...
    assert motion_t[0] + 0.2 * span - 0.05 <= t[first] <= motion_t[0] + 0.8 * span + 0.05
    # ... and moves the trunk (a pushed start's 0.1 m/s moved it 0.6 mm at 0.1 s; this crawl
    # stands on three feet, so the shove moves it little more)
    assert gap.max() > 1e-3


def test_a_touching_leg_is_named_with_its_phase(littledog_crawl):
    """A fall by a leg geom says which leg, and whether the plan had it standing or swinging
    (from the reference's stances), so a study can tell a stance posture from a swing."""
    from sim.check import _leg_phase
    from sim.gains import gains_for
    from sim.scene import build_scene

    robot = robots.load("littledog")
    scene = build_scene(littledog_crawl.scenario, robot, gains_for(robot))
    ref = MotionReference(littledog_crawl, robot)
    m = scene.model
    l = ref.legs.index("LH")
    lower = int(m.body_parentid[m.geom_bodyid[scene.foot_geoms[l]]])  # the foot's parent link
    geom = next(g for g in range(m.ngeom) if m.geom_bodyid[g] == lower)
    a, b, _ = next((a, b, 0) for a, b in zip(ref.stances[l][:-1], ref.stances[l][1:]))
    t_stand, t_swing = 0.5 * (a.t0 + a.t1), a.t1 + 0.25 * (b.t0 - a.t1)
    assert _leg_phase(m, ref, scene, geom, t_stand) == (
        f" (LH standing, {t_stand - a.t0:.2f} s after its touch-down)"
    )
    assert _leg_phase(m, ref, scene, geom, t_swing) == " (LH swinging, 25 % into its swing)"
    trunk_geom = next(g for g in range(m.ngeom) if m.geom_bodyid[g] == scene.trunk_body)
    assert _leg_phase(m, ref, scene, trunk_geom, t_stand) == ""
