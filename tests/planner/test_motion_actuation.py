"""Stage 2's torque limits (planner/motion/actuation.py) and swing-foot reach
(planner/motion/kinematics.py ``swing_reach`` / ``swing_leg_length``).

The Jacobians are checked against a straight leg's known lever arms and against pinocchio with
the trunk turned; the plans of built-ins are checked from the plan document alone: the joint
torques its forces cost (pinocchio at the nominal stance, the trunk at the tracking
reference's yaw) and the reach of every swinging foot where the tracking reference puts it
(sim/reference.py), not from the planner's rows."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

import robots
from planner.motion import actuation, kinematics, solve_motion
from planner.motion.params import MotionParams
from planner.motion.schedule import build_schedule
from planner.plan import Plan
from planner.swing import swing_blend
from planner.templates import case
from robots.derive import load_pinocchio
from sim.reference import MotionReference


def test_straight_leg_lever_arms():
    """go2 at zero joints: each leg hangs straight down (thigh and calf 0.213 m each in its
    URDF, the thigh 0.0955 m outboard of the hip-roll axis). A vertical force costs no thigh or
    calf torque and f · 0.0955 at the hip roll; a forward force costs f · 0.426 at the thigh
    and f · 0.213 at the calf (the levers from each pitch axis to the foot)."""
    robot = robots.load("go2")
    zero = {n: 0.0 for n in robot.joint_names}
    for leg, J in zip(robot.legs, actuation.leg_jacobians(robot, zero)):
        up = J.T @ np.array([0.0, 0.0, 10.0])
        assert up[1:] == pytest.approx([0.0, 0.0], abs=1e-9)
        assert abs(up[0]) == pytest.approx(10.0 * 0.0955, abs=1e-4)
        fwd = J.T @ np.array([10.0, 0.0, 0.0])
        assert np.abs(fwd) == pytest.approx([0.0, 4.26, 2.13], abs=1e-4), leg.name
        side = J.T @ np.array([0.0, 10.0, 0.0])  # the whole leg's length from the roll axis
        assert abs(side[0]) == pytest.approx(4.26, abs=1e-4)
        assert side[1:] == pytest.approx([0.0, 0.0], abs=1e-9)


@pytest.mark.parametrize("robot_id", robots.ROBOT_IDS)
def test_effort_limits_are_the_urdf_ones(robot_id):
    robot = robots.load(robot_id)
    expected = {"littledog": [2.5] * 3, "hexapod": [0.9] * 3, "go2": [23.7, 23.7, 45.43]}
    for tau in actuation.effort_limits(robot):
        assert tau == pytest.approx(expected[robot_id])


def _pin_torques(robot, yaw: float, legs_forces) -> dict[str, np.ndarray]:
    """Joint torques ``Jᵀ f`` per (leg, force): pinocchio with the free-flyer base turned by
    ``yaw``, the joints at the nominal stance, the foot frame's world-aligned Jacobian."""
    model = load_pinocchio(str(robot.urdf_path))
    data = model.createData()
    q = pin.neutral(model)
    q[3:7] = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]  # x y z w
    for n, v in robot.q_nominal.items():
        q[model.joints[model.getJointId(n)].idx_q] = v
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    out = {}
    for leg_name, f in legs_forces:
        leg = robot.leg(leg_name)
        J = pin.getFrameJacobian(model, data, model.getFrameId(leg.foot_frame),
                                 pin.LOCAL_WORLD_ALIGNED)  # fmt: skip
        v = [model.joints[model.getJointId(n)].idx_v for n in leg.joint_names]
        out[leg_name] = J[:3, v].T @ np.asarray(f, dtype=float)
    return out


def test_torque_maps_match_pinocchio_with_the_trunk_turned():
    """``torque_maps`` (J_Bᵀ R(ψ)ᵀ per foot) give pinocchio's ``Jᵀ f`` of the turned robot."""
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=1)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    sched.yaw = np.full(sched.n_knots, 0.7)
    f = np.array([3.0, -2.0, 9.0])
    k = 0
    maps = actuation.torque_maps(sched, robot)[k]
    ref = _pin_torques(robot, 0.7, [(c.leg, f) for c in sched.contacts[k]])
    for c, T in zip(sched.contacts[k], maps):
        assert T @ f == pytest.approx(ref[c.leg], abs=1e-9)


def _check_torques(plan, robot, slack: float = 1e-6) -> np.ndarray:
    """Per knot the largest |τ| / τ_max of the plan's forces, recomputed with pinocchio."""
    ref = MotionReference(plan, robot)
    tau_max = {leg.name: t for leg, t in zip(robot.legs, actuation.effort_limits(robot))}
    m = plan.motion
    worst = np.zeros(len(m.t))
    for k, (t, cs) in enumerate(zip(m.t, m.contacts)):
        tau = _pin_torques(robot, ref.yaw_at(t), [(c.leg, c.force) for c in cs])
        worst[k] = max(np.max(np.abs(tau[c.leg]) / tau_max[c.leg]) for c in cs)
    return worst


def _plan_doc(sc, fs, robot, res) -> Plan:
    assert res.motion is not None, res.message
    return Plan(status="optimal", robot=robot.id, legs=list(robot.leg_names), scenario=sc,
                footsteps=fs, motion=res.motion)  # fmt: skip


def test_torque_limits_bind_where_asked_and_hold():
    """LittleDog's crawl at 12 % of its effort limits (it asks for 22 % unlimited): the plan's
    forces, recomputed with pinocchio, stay within them, at some knots on the limit; the
    SOCP's own force rows were needed (no force distribution realises the free optimum's
    wrenches) and cost margin (measured 1.145 -> 0.894); the same plan without the family
    asks for more."""
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "crawl", cycles=2)
    p = replace(MotionParams.from_settings(sc.motion, robot), torque_fraction=0.12)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    on = solve_motion(sched, robot, p)
    off = solve_motion(sched, robot, p.without("torque_limits"))
    assert on.status == "optimal", on.message
    assert on.extras["torque_rows"] is True
    worst_on = _check_torques(_plan_doc(sc, fs, robot, on), robot)
    worst_off = _check_torques(_plan_doc(sc, fs, robot, off), robot)
    assert worst_on.max() <= 0.12 + 1e-6
    assert on.extras["torque_active_knots"] > 0
    assert worst_off.max() > 0.2
    assert on.motion is not None and off.motion is not None
    assert min(on.motion.cwc_margin) < min(off.motion.cwc_margin) - 0.1


def test_torque_limits_out_of_reach_leave_the_optimum_alone():
    """At the URDF's limits LittleDog's trot never reaches them: the free optimum's forces
    are recovered within them, the SOCP is not re-solved with force rows, and the plan is
    the one without the family."""
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=2)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    on = solve_motion(sched, robot, p)
    off = solve_motion(sched, robot, p.without("torque_limits"))
    assert on.extras["torque_rows"] is False and on.extras["torque_active_knots"] == 0
    assert on.motion is not None and off.motion is not None
    assert np.asarray(on.motion.com) == pytest.approx(np.asarray(off.motion.com), abs=1e-12)
    assert _check_torques(_plan_doc(sc, fs, robot, on), robot).max() < 0.5


def test_torque_rows_in_the_socp_equal_the_lazy_answer():
    """The family's rows in the SOCP (forced) give the same plan as the lazy path when the
    limits are out of reach: the force variables change nothing but the solve time."""
    from planner.motion import _solve_motion

    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=1)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    rows = _solve_motion(sched, robot, p, actuation.force_limits(sched, robot, 1.0))
    lazy = solve_motion(sched, robot, p)
    assert rows.motion is not None and lazy.motion is not None
    assert rows.extras["variables"] > lazy.extras["variables"]
    com_rows, com_lazy = np.asarray(rows.motion.com), np.asarray(lazy.motion.com)
    assert com_rows == pytest.approx(com_lazy, abs=1e-6)


def test_too_weak_joints_are_infeasible_naming_the_limits():
    """At 5 % of LittleDog's effort limits no forces hold it up: infeasible, and the message
    says it is the torque limits (without them the motion plans)."""
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=1)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    res = solve_motion(sched, robot, replace(p, torque_fraction=0.05))
    assert res.status == "infeasible"
    assert "effort limits" in res.message and "torque_fraction=0.05" in res.message


@pytest.fixture(scope="module", params=["flat-littledog", "stepping_stones-littledog"])
def built_in(request):
    from tests.builtin_plans import builtin_plan

    p = builtin_plan(request.param)
    assert p.status in ("optimal", "feasible") and p.motion is not None, p.message
    return p


def _reach_excess(robot, com, yaw, foot_xy, leg_name) -> float:
    """The foot's excess [m] outside its leg's reach box or octagon with the trunk at ``com``
    and ``yaw`` (level), from first principles (the box or octagon of the larger area)."""
    leg = robot.leg(leg_name)
    lo = np.array([lg.reach_box_B[0] for lg in robot.legs])
    hi = np.array([lg.reach_box_B[1] for lg in robot.legs])
    rad = np.array([lg.reach_radius for lg in robot.legs])
    use_box = np.mean(np.prod(hi - lo, axis=1)) >= np.mean(2 * math.sqrt(2) * rad**2)
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    base = np.asarray(com) - R @ robot.com_B
    d = (R.T @ (np.array([*foot_xy, 0.0]) - base))[:2] - leg.nominal_foot_B[:2]
    if use_box:
        return float(max(*(d - leg.reach_box_B[1]), *(leg.reach_box_B[0] - d)))
    ang = 2 * np.pi * (np.arange(8) + 0.5) / 8
    return float(np.max(np.column_stack([np.cos(ang), np.sin(ang)]) @ d)) - (
        leg.reach_radius * math.cos(math.pi / 8)
    )


def _swing_excess(plan, robot) -> tuple[np.ndarray, np.ndarray]:
    """Per knot the worst x-y reach excess and leg-length excess [m] of the feet in the air,
    the feet where the tracking reference puts them (-inf: no foot swings)."""
    ref = MotionReference(plan, robot)
    m = plan.motion
    xy = np.full(len(m.t), -np.inf)
    ball = np.full(len(m.t), -np.inf)
    for k, t in enumerate(m.t):
        yaw = ref.yaw_at(t)
        c, s = math.cos(yaw), math.sin(yaw)
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        base = np.asarray(m.com[k]) - R @ robot.com_B
        for li, leg in enumerate(robot.legs):
            if ref.swing_of(li, t) is None:
                continue
            foot = ref.foot_at(li, t)
            xy[k] = max(xy[k], _reach_excess(robot, m.com[k], yaw, foot[:2], leg.name))
            hip = base + R @ leg.reach_centre
            ball[k] = max(ball[k], float(np.linalg.norm(foot - hip)) - leg.max_reach)
    return xy, ball


def _with_swing_reach(plan):
    """The built-in's stage 2 again over its footsteps with ``swing_reach`` on (off by
    default), as a plan document; both documents without the swing planner's swings, so the
    tracking reference moves the feet on the shape stage 2 plans with (planner/swing.py)."""
    from planner.motion import motion_schedule

    robot = robots.load(plan.robot)
    sc = plan.scenario
    params, sched = motion_schedule(sc, robot, sc.region_objects(), plan.footsteps)
    res = solve_motion(sched, robot, params.with_families("swing_reach"))
    assert res.status == "optimal" and res.motion is not None, res.message
    return plan.model_copy(update={"motion": res.motion, "swings": []})


def test_built_in_plans_satisfy_torque_limits_and_swing_reach(built_in):
    """Every knot of a built-in's plan: the forces within the effort limits at the nominal
    Jacobians and every swinging foot within its leg's length; with ``swing_reach`` on, every
    swinging foot also within its reach polygon (to the reach tolerance the CoM may use). All
    recomputed from the plan documents."""
    robot = robots.load(built_in.robot)
    tol = MotionParams.for_robot(robot).reach_tolerance
    default = built_in.model_copy(update={"swings": []})
    assert _check_torques(default, robot).max() <= 1.0 + 1e-6
    _, ball = _swing_excess(default, robot)
    assert np.isfinite(ball).sum() >= 10  # knots with a foot in the air (one per swing)
    assert ball.max() <= tol + 1e-4
    on = _with_swing_reach(built_in)
    assert _check_torques(on, robot).max() <= 1.0 + 1e-6
    xy, ball = _swing_excess(on, robot)
    assert xy.max() <= tol + 1e-4
    assert ball.max() <= tol + 1e-4


def test_swing_feet_and_rows_at_a_known_point():
    """A trot's mid-swing knot: the swinging foot is halfway (``swing_blend(0.5) = 0.5``)
    between its footholds, at the swing apex above them; a CoM that puts the leg's nominal
    foot exactly there gives row values ``A r − b = −h`` (the polygon's own offsets), and
    moving it 1 m forward puts the foot behind the polygon."""
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=1, step=0.08)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    sw = sched.swings[0]
    assert sw.k1 - sw.k0 == 2  # 0.2 s swing at dt = 0.1 s: one knot in the air
    k = sw.k0 + 1
    feet = kinematics.swing_feet(sched, robot, float(sched.t[k]))
    legs = [leg for leg, _, _ in feet]
    assert sw.leg in legs
    _, ground, centre = feet[legs.index(sw.leg)]
    a, b = np.asarray(sw.start.position), np.asarray(sw.end.position)
    assert swing_blend(0.5) == pytest.approx(0.5)
    assert ground == pytest.approx(0.5 * (a + b))
    top = max(a[2], b[2]) + robot.foot_radius + robot.swing_height
    assert centre == pytest.approx([*(0.5 * (a + b))[:2], top])
    A, bb = kinematics.swing_reach_rows(sched, robot, 1.0)[k]
    leg = robot.leg(sw.leg)
    G, h = kinematics.reach_polygons(robot)[list(robot.leg_names).index(sw.leg)]
    rows = slice(legs.index(sw.leg) * len(h), (legs.index(sw.leg) + 1) * len(h))
    assert sched.yaw is not None
    yaw = float(sched.yaw[k])
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    r_xy = ground[:2] - R @ (leg.nominal_foot_B[:2] - robot.com_B[:2])
    assert A[rows] @ r_xy - bb[rows] == pytest.approx(-h, abs=1e-12)
    assert np.max(A[rows] @ (r_xy + R @ [1.0, 0.0]) - bb[rows]) > 0.5
    # no foot in the air at a rest knot
    assert kinematics.swing_reach_rows(sched, robot, 1.0)[0][0].shape == (0, 2)


def test_swing_reach_binds_on_go2s_long_swings():
    """go2's trot with 20 cm steps (0.4 s swings: three knots in the air, the first and last
    with the foot near its footholds while the trunk moves): without the swing family the CoM
    leaves a swinging foot 2.9 cm outside its reach polygon (measured), with it within the
    reach tolerance; the price is margin (measured 24.3 -> 18.1 N at the worst knot)."""
    robot = robots.load("go2")
    sc, regions, fs = case(robot, "trot", cycles=3, step=0.2)
    p = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, p)
    rows = kinematics.swing_reach_rows(sched, robot, 1.0)

    def worst(params):
        res = solve_motion(sched, robot, params)
        assert res.status == "optimal" and res.motion is not None, res.message
        com = np.asarray(res.motion.com)
        return max(np.max(A @ com[k, :2] - b) for k, (A, b) in enumerate(rows) if len(b))

    on = worst(p.with_families("swing_reach"))
    off = worst(p.without("swing_reach", "swing_leg_length"))
    assert off > 0.02
    assert on <= p.reach_tolerance + 1e-4
