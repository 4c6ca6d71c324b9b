"""The robot as a MuJoCo model: the planner's own URDF, converted with ``mujoco.MjSpec``.

The same URDF the planner derived its numbers from (``RobotModel.urdf_path``) is loaded by
MuJoCo's URDF parser, then edited in the spec:

* ``package://`` mesh URIs are resolved against ``RobotModel.package_dirs`` and visual meshes
  are dropped (MuJoCo cannot read ``.dae``; the studio draws the URDF itself);
* static bodies are kept (``fusestatic`` off) so every leg's foot frame is a body; each foot
  body's collision geometry is replaced by ONE sphere of ``RobotModel.foot_radius`` centred
  at the foot frame -- the contact model the planner assumed (point contact at the sphere's
  lowest point) -- and a site ``<leg>_foot_site`` is put there;
* the trunk gets a free joint; every leg joint a position actuator (see :mod:`sim.gains`)
  with ``ctrl`` unlimited, so a feed-forward torque rides on the set-point
  (``ctrl = q_ref + tau_ff / kp``) and the actuator's ``forcerange`` (the joint's effort
  limit) clips the total torque;
* collision filtering: robot geoms are ``contype=2, conaffinity=1``, terrain geoms
  ``contype=1, conaffinity=2``: the robot collides with the terrain, never with itself.

Frames: MuJoCo world = legstudio world (z up). Quaternions are ``wxyz`` (MuJoCo order).
"""

from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from robots.model import RobotModel
from sim.gains import Gains, gains_for

ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
TERRAIN_CONTYPE, TERRAIN_CONAFFINITY = 1, 2


@dataclass(frozen=True)
class RobotNames:
    """Names of the robot's parts in the MuJoCo model.

    Attributes:
        trunk: the base body (free joint).
        joints: every actuated joint, legs in contract order, hip to foot.
        feet: foot body per leg (contract order).
        foot_sites: foot-centre site per leg.
    """

    trunk: str
    joints: tuple[str, ...]
    feet: tuple[str, ...]
    foot_sites: tuple[str, ...]


def _resolved_urdf_text(robot: RobotModel) -> str:
    """The URDF text with ``package://`` URIs made absolute and visual blocks removed."""
    if robot.urdf_path is None:
        raise ValueError(f"robot {robot.id!r} has no URDF to build a MuJoCo model from")
    text = Path(robot.urdf_path).read_text()
    text = re.sub(r"<visual\b.*?</visual>", "", text, flags=re.S)

    def resolve(m: re.Match[str]) -> str:
        rel = m.group(1)
        for base in robot.package_dirs:
            for cand in (Path(base) / rel, Path(base) / rel.split("/", 1)[-1]):
                if cand.exists():
                    return f'filename="{cand}"'
        return m.group(0)

    return re.sub(r'filename="package://([^"]+)"', resolve, text)


def robot_spec(robot: RobotModel, gains: Gains | None = None) -> tuple[mujoco.MjSpec, RobotNames]:
    """A MuJoCo spec of ``robot`` (no floor, trunk at the origin) and the names of its parts."""
    gains = gains or gains_for(robot.id)
    text = _resolved_urdf_text(robot)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{robot.id}.urdf"
        path.write_text(text)
        spec = mujoco.MjSpec.from_file(str(path))
        spec.compiler.fusestatic = False
        spec.compiler.discardvisual = True
        # compile once here so mesh files are read while the directory exists
        spec.compile()
    trunk = spec.worldbody.first_body()
    trunk.add_freejoint(name="root")

    feet, sites = [], []
    for leg in robot.legs:
        body = spec.body(leg.foot_frame)
        if body is None:
            raise ValueError(f"robot {robot.id!r}: no body {leg.foot_frame!r} for leg {leg.name}")
        for g in list(body.geoms):
            spec.delete(g)
        body.add_geom(
            name=f"{leg.name}_foot_geom",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[robot.foot_radius, 0, 0],
            pos=[0, 0, 0],
            rgba=[0.1, 0.1, 0.1, 1],
            condim=3,
        )
        body.add_site(name=f"{leg.name}_foot_site", pos=[0, 0, 0], size=[0.005, 0, 0])
        feet.append(leg.foot_frame)
        sites.append(f"{leg.name}_foot_site")

    for g in spec.geoms:
        g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
        g.friction = [0.1, 0.005, 0.0001]  # terrain geoms have priority: theirs is used

    joints = tuple(j for leg in robot.legs for j in leg.joint_names)
    m_tmp = spec.compile()
    for name in joints:
        jid = mujoco.mj_name2id(m_tmp, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise ValueError(f"robot {robot.id!r}: joint {name!r} not in the MuJoCo model")
        j = spec.joint(name)
        j.armature = gains.armature
        j.damping = [gains.damping, 0.0, 0.0]
        effort = gains.effort_limit(name, m_tmp, jid)
        a = spec.add_actuator(name=f"{name}_act", target=name)
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        a.gainprm = np.r_[gains.kp, np.zeros(9)]
        a.biasprm = np.r_[0.0, -gains.kp, -gains.kd, np.zeros(7)]
        a.ctrllimited = False
        a.forcelimited = True
        a.forcerange = [-effort, effort]
    names = RobotNames(trunk=trunk.name, joints=joints, feet=tuple(feet), foot_sites=tuple(sites))
    return spec, names
