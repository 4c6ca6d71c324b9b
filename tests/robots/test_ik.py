"""The one leg IK (robots/ik.py): the check's reference and the studio's drawn robot."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from robots.frames import rot_z
from robots.ik import KNEE_MARGIN, LegIK


@pytest.mark.parametrize("robot_id", robots.ROBOT_IDS)
def test_ik_reaches_the_nominal_and_a_displaced_stance(robot_id):
    robot = robots.load(robot_id)
    ik = LegIK(robot)
    assert ik.joint_names == robot.joint_names
    base = np.array([0.3, -0.1, robot.nominal_height])
    yaw = 0.4
    feet = robot.nominal_stance_W(base[:2], yaw)
    feet[0] += [0.02, 0.01, 0.02]  # a foot lifted and moved: still within reach
    feet_B = (feet - base) @ rot_z(yaw)
    q, worst = ik.solve(feet_B)
    assert worst < 1e-3
    assert q.shape == (len(robot.joint_names),)
    np.testing.assert_allclose(ik.foot_positions_B() @ rot_z(yaw).T + base, feet, atol=1e-3)
    # the knees stay on their nominal side
    for leg in robot.legs:
        knee = q[robot.joint_names.index(leg.joint_names[-1])]
        nominal = robot.q_nominal[leg.joint_names[-1]]
        if abs(nominal) > KNEE_MARGIN:
            assert np.sign(knee) == np.sign(nominal)
    # an unreachable foot is reported, not hidden
    far = feet_B.copy()
    far[1] += [0.5, 0, 0]
    _, worst = ik.solve(far)
    assert worst > 0.1


def test_joint_order_is_the_callers():
    robot = robots.load("littledog")
    names = tuple(reversed(robot.joint_names))
    a, b = LegIK(robot), LegIK(robot, names)
    feet_B = np.array([leg.nominal_foot_B for leg in robot.legs])
    qa, _ = a.solve(feet_B)
    qb, _ = b.solve(feet_B)
    np.testing.assert_array_equal(qa[::-1], qb)
    with pytest.raises(ValueError, match="no 1-dof joint"):
        LegIK(robot, ("no_such_joint",))


def _nearest_reachable(ik: LegIK, l: int, target: np.ndarray) -> float:
    """The distance [m] from ``target`` (trunk frame) to the nearest foot position leg ``l``
    reaches within the IK's limits: a bounded quasi-Newton optimiser from several starts."""
    import pinocchio as pin
    from scipy.optimize import minimize

    m, d = ik.model, ik.model.createData()
    qi = ik.q_idx[l]
    where = {int(q): i for i, q in enumerate(ik.all_q)}
    rows = [where[int(q)] for q in qi]
    bounds = list(zip(ik.lower[rows], ik.upper[rows]))

    def f(x):
        q = ik.q_nominal.copy()
        q[qi] = x
        pin.framesForwardKinematics(m, d, q)
        e = d.oMf[ik.frames[l]].translation - target
        return float(e @ e)

    rng = np.random.default_rng(0)
    starts = [ik.q_nominal[qi]] + [rng.uniform(*np.transpose(bounds)) for _ in range(6)]
    opts = {"ftol": 1e-15, "gtol": 1e-12}
    return min(
        np.sqrt(minimize(f, x0, bounds=bounds, method="L-BFGS-B", options=opts).fun)
        for x0 in starts
    )


@pytest.mark.parametrize("robot_id", robots.ROBOT_IDS)
def test_a_foot_out_of_reach_ends_at_the_nearest_reachable_point(robot_id):
    # a target 2-10 mm beyond the leg's length, beside and below the nominal foot (where a
    # stage-2 trunk a few mm too far puts it): the IK's residual is the true distance to the
    # workspace, not a stall (the constant damping and per-joint clipping stalled 3x further)
    robot = robots.load(robot_id)
    ik = LegIK(robot)
    rng = np.random.default_rng(3)
    for l in (0, robot.n_legs - 1):
        leg = robot.legs[l]
        c = np.asarray(leg.reach_centre)
        nominal = np.asarray(leg.nominal_foot_B) + [0.0, 0.0, robot.foot_radius]
        for _ in range(3):
            side = np.array([rng.uniform(-1, 1), leg.side * rng.uniform(0.3, 1), -0.3])
            u = nominal + 0.5 * robot.legs[l].reach_radius * side - c
            u /= np.linalg.norm(u)
            target = c + (leg.max_reach + rng.uniform(0.002, 0.01)) * u
            feet = np.array([g.nominal_foot_B + [0.0, 0.0, robot.foot_radius]
                             for g in robot.legs])  # fmt: skip
            feet[l] = target
            ik.solve(np.array([g.nominal_foot_B for g in robot.legs]))  # warm start: nominal
            _, worst = ik.solve(feet)
            best = _nearest_reachable(ik, l, target)
            assert best > 1e-3  # out of reach indeed
            assert worst == pytest.approx(best, abs=5e-4), (leg.name, worst, best)
