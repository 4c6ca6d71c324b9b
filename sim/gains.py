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

from robots.mjcf import actuator_gains


@dataclass(frozen=True)
class Gains:
    """The gains of one robot (see the module docstring for tuning).

    Attributes:
        kp: joint stiffness of the position actuators [N m/rad].
        kd: their damping [N m s/rad].
        base_kp: stiffness of the CoM-error correction force [N/m].
        base_kd: its damping [N s/m].
        step_gain: foot-placement gain on the capture-point (DCM) error [-]: a swinging foot
            lands ``step_gain * ((c - c_ref) + (v - v_ref) / omega)`` from its planned
            foothold (omega = sqrt(g / CoM height)); 1 is the capture point itself.
        step_max: largest such correction [m].
    """

    kp: float
    kd: float
    base_kp: float
    base_kd: float
    step_gain: float = 1.0
    step_max: float = 0.05


#: (base_kp [N/m], base_kd [N s/m]) per robot
BASE_GAINS = {
    "littledog": (300.0, 20.0),  # 2.7 kg
    "hexapod": (200.0, 15.0),  # 1.9 kg
    "go2": (1500.0, 100.0),  # 15 kg
}


def gains_for(robot_id: str) -> Gains:
    """The one set of gains of a built-in robot."""
    if robot_id not in BASE_GAINS:
        raise KeyError(f"no controller gains for robot {robot_id!r}")
    a = actuator_gains(robot_id)
    base_kp, base_kd = BASE_GAINS[robot_id]
    return Gains(kp=a.kp, kd=a.kv, base_kp=base_kp, base_kd=base_kd)
