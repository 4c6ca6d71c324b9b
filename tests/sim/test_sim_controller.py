"""The tracking controller's stance QP in a walk: every commanded force in its cone, every tick."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

import robots
from planner.scenario import Scenario
from sim.check import check_plan
from sim.document import CheckSettings
from sim.stance_qp import CONE_SAFETY, in_cone
from terrains import scenarios
from tests.sim.handmade import crawl_plan


def _scenario(name: str) -> Scenario:
    return Scenario.model_validate(scenarios.load(name))


@pytest.mark.parametrize(("robot_id", "step", "gait"), [("littledog", 0.04, "trot"),
                                                        ("hexapod", 0.02, "crawl")])  # fmt: skip
def test_qp_forces_stay_in_their_cones_at_every_tick(robot_id, step, gait):
    sc = _scenario(f"flat-{robot_id}")
    mu = 0.5
    sc = sc.model_copy(update={"regions": [r.model_copy(update={"mu": mu}) for r in sc.regions]})
    plan = crawl_plan(sc, robots.load(robot_id), step=step, cycles=2, gait=gait)
    log: list = []
    r = check_plan(plan, CheckSettings(stance_control="qp"), controller_log=log)
    assert r.ok, r.reason
    loaded = [entry for entry in log if len(entry[1])]
    assert len(loaded) > 0.9 * len(log)  # the robot stands on some foot nearly all the time
    for _k, _legs, forces, normals, mus in loaded:
        np.testing.assert_allclose(mus, mu)
        for f, n in zip(forces, normals):
            assert in_cone(f, n, CONE_SAFETY * mu, tol=1e-6), (f, n)
    # the forces hold the robot up: their mean vertical sum is its weight
    robot = robots.load(robot_id)
    fz = np.array([forces[:, 2].sum() for _, _, forces, _, _ in loaded])
    assert np.mean(fz) == pytest.approx(robot.mass * 9.81, rel=0.1)


def test_the_stance_law_is_named_in_the_check_settings():
    with pytest.raises(ValueError, match="stance_control"):
        CheckSettings(stance_control="pd")  # type: ignore[arg-type]


def _swing_state(phase: str) -> SimpleNamespace:
    """A trot's controller, MuJoCo data at the reference of a tick where one leg swings (its
    reference descending, ``phase="down"``, or rising, ``"up"``) with that leg's joints where
    the reference had them 5 ticks earlier (the foot above, or below, its reference).

    Returns ``ctrl(mode)`` (that leg's actuator commands and the controller's hold count, the
    foot touching the ground), ``raise_m()`` (the hold's own rule, whatever the swing's
    progress), the swing's ``blend``, the foot Jacobian ``J`` and the leg's ``q_ref``, ``q``."""
    import mujoco

    from robots.frames import yaw_quat_wxyz
    from sim.check import _prepare
    from sim.controller import TrackingController

    robot = robots.load("littledog")
    plan = crawl_plan(_scenario("flat-littledog"), robot, step=0.04, cycles=2, gait="trot")
    prep = _prepare(plan, robot, CheckSettings().resolved(robot.nominal_height), "cwc")
    tb, scene = prep.table, prep.scene

    def controller(mode: str = "drive") -> TrackingController:
        return TrackingController(scene, tb, robot, prep.gains, stance="jt", early_touch=mode)

    z = tb.feet[:, :, 2]
    sign = -1.0 if phase == "down" else 1.0
    k, l = next((k, l) for k in range(5, len(tb.t)) for l in range(4)
                if not tb.stance[k - 5 : k + 1, l].any()
                and sign * (z[k, l] - z[k - 5, l]) > 0.004)  # fmt: skip
    cols = controller().leg_cols[l]
    data = mujoco.MjData(scene.model)
    data.qpos[:] = scene.start_qpos
    data.qpos[0:3] = tb.base[k]
    data.qpos[3:7] = yaw_quat_wxyz(float(tb.yaw[k]))
    data.qpos[scene.joint_qpos] = tb.q[k]
    data.qpos[scene.joint_qpos[cols]] = tb.q[k - 5][cols]
    mujoco.mj_forward(scene.model, data)
    jac = np.zeros((3, scene.model.nv))
    mujoco.mj_jacSite(scene.model, data, jac, None, scene.foot_sites[l])
    J = jac[:, scene.joint_dof[cols]]
    touching = np.zeros(4, dtype=bool)
    touching[l] = True

    def ctrl(mode: str) -> tuple[np.ndarray, int]:
        ctl = controller(mode)
        ctl.control(data, k, touching)
        return np.array(data.ctrl[scene.actuators][cols]), ctl.early_holds

    return SimpleNamespace(
        ctrl=ctrl, raise_m=lambda: controller()._early_touch(data, k, l, J),
        blend=float(tb.blend[k, l]), J=J, q_ref=tb.q[k][cols],
        q=data.qpos[scene.joint_qpos[cols]].copy(),
    )  # fmt: skip


def test_a_swinging_foot_that_touches_early_is_held_where_it_touches():
    sw = _swing_state("down")
    ctrl, J, q_ref, q = sw.ctrl, sw.J, sw.q_ref, sw.q
    # driven on, the target would put the foot > 4 mm below where it touches
    assert J[2] @ (q_ref - q) < -0.004
    held, n_held = ctrl("hold")
    driven, n_driven = ctrl("drive")
    assert (n_held, n_driven) == (1, 0)
    # the hold moves the target by exactly the missing height, straight up (first order)
    target = q_ref + (held - driven)
    assert J[2] @ (target - q) == pytest.approx(0.0, abs=2e-4)
    np.testing.assert_allclose(J[:2] @ (held - driven), 0.0, atol=2e-4)


def test_a_rising_foot_touching_the_ground_is_not_held():
    sw = _swing_state("up")
    ctrl, J, q_ref, q = sw.ctrl, sw.J, sw.q_ref, sw.q
    assert J[2] @ (q_ref - q) > 0.004  # its target is above it: nothing drives it down
    held, n_held = ctrl("hold")
    driven, _ = ctrl("drive")
    assert n_held == 0
    np.testing.assert_array_equal(held, driven)
    assert sw.raise_m() == 0.0  # not for its progress alone: nothing to raise


def test_the_hold_acts_in_the_touch_down_half_of_a_swing_only():
    from sim.controller import EARLY_TOUCH_BLEND

    down, up = _swing_state("down"), _swing_state("up")
    assert down.blend >= EARLY_TOUCH_BLEND > up.blend
    assert down.raise_m() > 0.004


def test_the_trunk_attitude_reference_is_the_settings_choice():
    from sim.check import _prepare

    robot = robots.load("littledog")
    plan = crawl_plan(_scenario("flat-littledog"), robot, step=0.04, cycles=1, gait="trot")
    tilts = {}
    for att in ("level", "momentum", "full"):
        s = CheckSettings(trunk_attitude=att).resolved(robot.nominal_height)
        tilts[att] = np.abs(_prepare(plan, robot, s, "cwc").table.tilt).max()
    assert tilts["level"] == 0.0  # the planned trunk: level at the cycle yaw
    assert tilts["momentum"] > 1e-3  # turned against the swinging legs
    assert tilts["full"] > 1e-3
    with pytest.raises(ValueError, match="trunk_attitude"):
        CheckSettings(trunk_attitude="tilted")  # type: ignore[arg-type]


def test_swinging_legs_get_their_inertial_feed_forward_and_stance_legs_none():
    """``_swing_inertia`` is the leg block of MuJoCo's mass matrix times the reference joint
    accelerations, on the swinging legs only; the table's accelerations are the central
    second differences of its targets; ``swing_inertia=False`` leaves the law as it was."""
    import mujoco

    from sim.check import _prepare
    from sim.controller import TrackingController

    robot = robots.load("littledog")
    plan = crawl_plan(_scenario("flat-littledog"), robot, step=0.04, cycles=1, gait="trot")
    s = CheckSettings().resolved(robot.nominal_height)
    prep = _prepare(plan, robot, s, "cwc")
    tb, sc = prep.table, prep.scene
    k = next(i for i in range(len(tb.t)) if (~tb.stance[i]).sum() == 2 and abs(tb.qdd[i]).max())
    ctl = TrackingController(sc, tb, robot, prep.gains)
    data = mujoco.MjData(sc.model)
    data.qpos[:] = sc.start_qpos
    data.qpos[sc.joint_qpos] = tb.q[k]
    mujoco.mj_forward(sc.model, data)
    M = np.zeros((sc.model.nv, sc.model.nv))
    mujoco.mj_fullM(sc.model, data, M)
    out = ctl._swing_inertia(data, k, tb.stance[k])
    for l, cols in enumerate(ctl.leg_cols):
        dofs = np.asarray(sc.joint_dof)[cols]
        want = M[np.ix_(dofs, dofs)] @ tb.qdd[k][cols] if not tb.stance[k, l] else 0.0
        np.testing.assert_allclose(out[cols], want, atol=1e-12)
    assert np.abs(out).max() > 0
    # the accelerations are the differences of the rates: at a tick on an IK sample (100 Hz
    # samples, 250 Hz ticks) qdd = (qd of the sample - qd of the one before) x 100 Hz
    from sim.controller import IK_RATE

    pos = (tb.t - tb.t[0]) * IK_RATE
    on = [i for i in range(1, len(tb.t)) if abs(pos[i] - round(pos[i])) < 1e-6
          and prep.ref.t_start < tb.t[i] < prep.ref.t_end]  # fmt: skip
    assert on
    for i in on:
        np.testing.assert_allclose(tb.qdd[i], (tb.qd[i] - tb.qd[i - 1]) * IK_RATE, atol=1e-6)
    assert not TrackingController(sc, tb, robot, prep.gains, swing_inertia=False).swing_inertia


@pytest.mark.parametrize("mode", ["trunk", "height", "world"])
def test_a_swinging_foot_follows_its_reference_in_the_frame_the_settings_name(mode):
    """The trunk 2 cm ahead, 1 cm aside and 1 cm low of its plan at a tick where a leg swings:
    with ``swing_tracking="world"`` the joint target puts that foot (at the measured trunk
    pose) on its world reference; ``"height"`` at its reference height, carrying the trunk's
    horizontal error; ``"trunk"`` (the default) where the planned trunk would have it, the
    whole error carried (the capture-point step turned off). The foot is posed by the
    commanded joint targets (MuJoCo forward kinematics), so the answer does not lean on the
    controller's own first-order model."""
    import mujoco

    from robots.frames import yaw_quat_wxyz
    from sim.check import _prepare
    from sim.controller import TrackingController

    robot = robots.load("littledog")
    plan = crawl_plan(_scenario("flat-littledog"), robot, step=0.04, cycles=1, gait="trot")
    prep = _prepare(plan, robot, CheckSettings().resolved(robot.nominal_height), "cwc")
    tb, sc = prep.table, prep.scene
    g = dataclasses.replace(prep.gains, step_gain=0.0)  # no capture-point step on top
    k = next(i for i in range(len(tb.t))
             if (~tb.stance[i]).sum() == 2 and 0.3 < tb.blend[i].min() < 0.7)  # fmt: skip
    l = int(np.flatnonzero(~tb.stance[k])[0])
    shift = np.array([0.02, 0.01, -0.01])  # [m] the trunk's error, world
    data = mujoco.MjData(sc.model)
    data.qpos[:] = sc.start_qpos
    data.qpos[0:3] = tb.base[k] + shift
    data.qpos[3:7] = yaw_quat_wxyz(float(tb.yaw[k]))
    data.qpos[sc.joint_qpos] = tb.q[k]
    mujoco.mj_forward(sc.model, data)
    ctl = TrackingController(sc, tb, robot, g, stance="jt", swing_tracking=mode)
    ctl.control(data, k, np.zeros(len(robot.legs), dtype=bool))
    # the joint targets: ctrl = q_target + (kd qd_ref + tau_ff) / kp
    q_target = data.ctrl[sc.actuators] - (g.kd * tb.qd[k] + ctl.tau_ff) / g.kp
    data.qpos[sc.joint_qpos] = q_target
    mujoco.mj_forward(sc.model, data)
    foot = data.site_xpos[sc.foot_sites[l]]
    carried = {"trunk": shift, "height": shift * [1, 1, 0], "world": np.zeros(3)}[mode]
    # the correction is first order (J+ of the leg at the measured pose): of a 2.4 cm move on
    # LittleDog's 10 cm leg it leaves ~15 %
    tol = 1.5e-3 if mode == "trunk" else 0.2 * np.linalg.norm(shift)
    assert np.linalg.norm(foot - tb.feet[k, l] - carried) < tol, (foot - tb.feet[k, l], carried)
    with pytest.raises(ValueError, match="swing_tracking"):
        TrackingController(sc, tb, robot, g, swing_tracking="joint")
