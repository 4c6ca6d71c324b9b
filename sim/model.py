"""The robot as a MuJoCo model: ``robots.mjcf.build_spec`` plus what the check needs.

``robots.mjcf`` converts the planner's own URDF (spherical feet ``<leg>_foot_geom`` with sites
``<leg>_foot_site``, free joint ``root``, a position actuator ``<joint>_act`` per leg joint with
the URDF effort limit as ``forcerange``, robot geoms ``contype=2, conaffinity=1``). The check
changes one thing: actuator inputs are unlimited, so the feed-forward torque can ride on the
set-point (``ctrl = q_ref + tau_ff / kp``, :mod:`sim.controller`) while ``forcerange`` still
clips the total torque to the joint's effort limit.

Frames: MuJoCo world = legstudio world (z up). Quaternions are ``wxyz`` (MuJoCo order).
"""

from __future__ import annotations

import mujoco

from robots.mjcf import ROBOT_CONAFFINITY, ROBOT_CONTYPE, MjcfNames, build_spec, names
from robots.model import RobotModel

#: terrain geoms collide with the robot (its conaffinity) and not with each other
TERRAIN_CONTYPE, TERRAIN_CONAFFINITY = ROBOT_CONAFFINITY, ROBOT_CONTYPE


def robot_spec(
    robot: RobotModel, kp: float | None = None, kd: float | None = None
) -> tuple[mujoco.MjSpec, MjcfNames]:
    """A MuJoCo spec of ``robot`` (no floor, trunk at the origin) and the names of its parts.

    ``kp`` [N m/rad] / ``kd`` [N m s/rad] replace the position actuators' gains when given.
    """
    spec = build_spec(robot, actuator="position")
    for a in spec.actuators:
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        if kp is not None and kd is not None:
            a.gainprm[0] = kp
            a.biasprm[1], a.biasprm[2] = -kp, -kd
    return spec, names(robot)
