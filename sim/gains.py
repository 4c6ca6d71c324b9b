"""Controller gains: ONE set per robot, never per scenario.

The joint PD is the robot's own actuator (``robots.mjcf.actuator_gains``: ``kp`` [N m/rad],
``kv`` [N m s/rad]; from ``robots/<id>/description.py`` for the generated robots, the usual
Go2 simulation gains for go2), integrated implicitly by MuJoCo. This module adds the
controller's own numbers.

Tuning guide. The planned contact forces enter as feed-forward torques, so the joint PD only
rejects tracking errors. ``base_kp``/``base_kd`` are a virtual spring-damper on the CoM error
whose force is shared by the stance feet: raise them if the trunk lags the planned CoM, lower
them if the stance legs chatter. They scale with the robot's mass (natural frequency
``sqrt(base_kp / mass)`` about 10 rad/s, damping ratio about 0.7).

Units: kp [N m/rad], kd [N m s/rad], base_kp [N/m], base_kd [N s/m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.mjcf import actuator_gains
from robots.model import RobotModel


@dataclass(frozen=True)
class Gains:
    """The gains of one robot (see the module docstring for tuning).

    Attributes:
        kp: joint stiffness of the position actuators [N m/rad].
        kd: their damping [N m s/rad].
        base_kp: stiffness of the CoM-error correction force [N/m].
        base_kd: its damping [N s/m].
        rot_kp: stiffness of the trunk-orientation correction moment [N m/rad].
        rot_kd: its damping [N m s/rad].
        step_gain: foot-placement gain on the capture-point (DCM) error [-]: a swinging foot
            lands ``step_gain * ((c - c_ref) + (v - v_ref) / omega)`` from its planned
            foothold (omega = sqrt(g / CoM height)); 1 is the capture point itself. 0.3
            measured best (docs/check.md, "Measured choices").
        step_max: largest such correction [m].
        f_min: smallest normal force commanded on a stance foot [N].
    """

    kp: float
    kd: float
    base_kp: float
    base_kd: float
    rot_kp: float = 0.0
    rot_kd: float = 0.0
    step_gain: float = 0.3
    step_max: float = 0.05
    f_min: float = 0.0


#: closed-loop natural frequencies [rad/s] and damping ratio of the CoM and trunk corrections;
#: the gains follow from each robot's mass and composite inertia (same dynamics for all)
CORRECTION_HZ = {"com": 10.0, "rot": 15.0}
DAMPING_RATIO = 0.8

#: joint PD (kp [N m/rad], kd [N m s/rad]) where the check uses its own instead of the robot
#: description's actuator gains. LittleDog's damping 0.6 (was 0.3, 2026-12-17): a landing
#: foot hits harder at 0.3 and throws the standing diagonal off the ground; LittleDog's
#: stones walk passes from 8/8 pushed starts at 0.6 against 4/8 at 0.3 (docs/check.md)
JOINT_GAINS: dict[str, tuple[float, float]] = {"littledog": (20.0, 0.6), "go2": (60.0, 4.0)}

#: foot-placement cap per robot [m] (about 3/4 of the reach box half-width)
STEP_MAX = {"littledog": 0.05, "hexapod": 0.03, "go2": 0.09}


def gains_for(robot: RobotModel) -> Gains:
    """The one set of gains of a built-in robot."""
    robot_id = robot.id
    a = actuator_gains(robot)
    kp, kd = JOINT_GAINS.get(robot_id, (a.kp, a.kv))
    wc, wr, z = CORRECTION_HZ["com"], CORRECTION_HZ["rot"], DAMPING_RATIO
    inertia = float(np.max(np.diag(np.asarray(robot.inertia_B))))
    return Gains(
        kp=kp,
        kd=kd,
        base_kp=robot.mass * wc**2,
        base_kd=2 * z * robot.mass * wc,
        rot_kp=inertia * wr**2,
        rot_kd=2 * z * inertia * wr,
        step_max=STEP_MAX.get(robot_id, 0.05),
        f_min=0.02 * robot.mass * 9.81,
    )
