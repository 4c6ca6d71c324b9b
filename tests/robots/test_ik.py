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
