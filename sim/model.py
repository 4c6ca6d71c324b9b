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

from dataclasses import dataclass

import mujoco

from robots.mjcf import ROBOT_CONAFFINITY, ROBOT_CONTYPE, build_spec, names
from robots.model import RobotModel

#: terrain geoms collide with the robot (its conaffinity) and not with each other
TERRAIN_CONTYPE, TERRAIN_CONAFFINITY = ROBOT_CONAFFINITY, ROBOT_CONTYPE


@dataclass(frozen=True)
class RobotNames:
    """Names of the robot's parts in the MuJoCo model.

    Attributes:
        trunk: the base body (free joint).
        joints: every actuated joint, legs in contract order, hip to foot.
        actuators: one per joint, same order.
        feet: foot body per leg (contract order).
        foot_geoms: foot sphere per leg.
        foot_sites: foot-centre site per leg.
    """

    trunk: str
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    feet: tuple[str, ...]
    foot_geoms: tuple[str, ...]
    foot_sites: tuple[str, ...]


def robot_spec(
    robot: RobotModel, kp: float | None = None, kd: float | None = None
) -> tuple[mujoco.MjSpec, RobotNames]:
    """A MuJoCo spec of ``robot`` (no floor, trunk at the origin) and the names of its parts.

    ``kp`` [N m/rad] / ``kd`` [N m s/rad] replace the position actuators' gains when given.
    """
    spec = build_spec(robot.id, actuator="position")
    for a in spec.actuators:
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        if kp is not None and kd is not None:
            a.gainprm[0] = kp
            a.biasprm[1], a.biasprm[2] = -kp, -kd
    n = names(robot.id)
    return spec, RobotNames(
        trunk=n.trunk, joints=n.joints, actuators=n.actuators, feet=n.feet,
        foot_geoms=n.foot_geoms, foot_sites=n.foot_sites,
    )  # fmt: skip
