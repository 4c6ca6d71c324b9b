"""MuJoCo models of the built-in robots, converted from the same URDF the planner used.

``build_spec(robot)`` returns an editable ``mujoco.MjSpec`` of a :class:`RobotModel` (no
floor: the caller adds the terrain); ``build_mjcf(robot)`` its MJCF text. The conversion, the
same for every robot:

* the URDF text gets ``package://`` URIs resolved against ``RobotModel.package_dirs`` and its
  ``<visual>`` blocks dropped (MuJoCo cannot read the ``.dae`` visuals; collision primitives
  and meshes remain), plus a ``<mujoco><compiler .../></mujoco>`` block keeping static bodies
  (``fusestatic="false"``), so every foot frame stays a body;
* every foot body's collision is ONE sphere of ``RobotModel.foot_radius`` at the foot frame
  (``<leg>_foot_geom``, the contact the planner assumed) with a site ``<leg>_foot_site``;
* the trunk gets a free joint ``root``; every leg joint an actuator ``<joint>_act``: a position
  servo (``kp``, ``kv``; ``ctrlrange`` = the joint range) or a motor (``ctrlrange`` = the effort
  limit), both with ``forcerange`` = the URDF effort limit; joints get the robot's armature and
  damping (:func:`actuator_gains`);
* collision filtering: robot geoms ``contype=2, conaffinity=1`` -- they touch any geom whose
  ``contype`` has bit 1 (MuJoCo's default terrain), never each other;
* options: ``timestep`` 1 ms, ``implicitfast`` integrator (stiff position servos are stable).

Names: trunk body = the URDF root link; joints = the URDF's; see :func:`names`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np

from robots.derive import load_pinocchio
from robots.model import RobotModel, UnknownRobotError

ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
FOOT_FRICTION = (1.0, 0.005, 0.0001)  # sliding, torsional, rolling (terrain may override)
TIMESTEP = 0.001  # [s]


@dataclass(frozen=True)
class ActuatorGains:
    """Actuator numbers of one robot.

    Attributes:
        kp: position-servo stiffness [N m/rad].
        kv: position-servo damping [N m s/rad].
        armature: reflected rotor inertia per joint [kg m^2].
        damping: passive joint damping [N m s/rad].
    """

    kp: float
    kv: float
    armature: float
    damping: float


#: Go2: the usual simulation gains for the Go2 (Unitree's examples stand it with kp 20-60).
GO2_GAINS = ActuatorGains(kp=60.0, kv=2.0, armature=0.01, damping=0.1)


def actuator_gains(robot: RobotModel) -> ActuatorGains:
    """The actuator gains of a built-in robot (generated ones: from their description)."""
    from robots.generate import GENERATED_IDS, description

    robot_id = robot.id
    if robot_id in GENERATED_IDS:
        d = description(robot_id)
        return ActuatorGains(kp=d.kp, kv=d.kv, armature=d.armature, damping=d.damping)
    if robot_id == "go2":
        return GO2_GAINS
    raise UnknownRobotError(f"no actuator gains for robot {robot_id!r}")


@dataclass(frozen=True)
class MjcfNames:
    """Names of the robot's parts in the MuJoCo model.

    Attributes:
        trunk: the base body (carries the free joint ``root``).
        joints: actuated joints, legs in contract order, hip to foot.
        actuators: one per joint, same order (``<joint>_act``).
        feet: foot body per leg (contract order).
        foot_geoms: the foot sphere per leg.
        foot_sites: the foot-centre site per leg.
    """

    trunk: str
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    feet: tuple[str, ...]
    foot_geoms: tuple[str, ...]
    foot_sites: tuple[str, ...]


def names(robot: RobotModel) -> MjcfNames:
    """Names of the parts of ``build_spec(robot)``."""
    joints = robot.joint_names
    return MjcfNames(
        trunk=_root_link(robot),
        joints=joints,
        actuators=tuple(f"{j}_act" for j in joints),
        feet=tuple(leg.foot_frame for leg in robot.legs),
        foot_geoms=tuple(f"{leg.name}_foot_geom" for leg in robot.legs),
        foot_sites=tuple(f"{leg.name}_foot_site" for leg in robot.legs),
    )


def _root_link(robot: RobotModel) -> str:
    """The URDF's root link (the trunk)."""
    text = Path(str(robot.urdf_path)).read_text()
    children = set(re.findall(r'<child\s+link="([^"]+)"', text))
    links = re.findall(r'<link\s+name="([^"]+)"', text)
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise ValueError(f"robot {robot.id!r}: URDF has {len(roots)} root links")
    return roots[0]


def mujoco_urdf_text(robot: RobotModel) -> str:
    """The robot's URDF prepared for MuJoCo's parser (see the module docstring)."""
    if robot.urdf_path is None:
        raise ValueError(f"robot {robot.id!r} has no URDF")
    text = Path(robot.urdf_path).read_text()
    text = re.sub(r"<visual\b.*?</visual>", "", text, flags=re.S)

    def resolve(m: re.Match[str]) -> str:
        rel = m.group(1)
        for base in robot.package_dirs:
            path = Path(base) / rel
            if path.exists():
                return f'filename="{path}"'
        raise FileNotFoundError(f"robot {robot.id!r}: cannot resolve package://{rel}")

    text = re.sub(r'filename="package://([^"]+)"', resolve, text)
    block = (
        '\n  <mujoco><compiler fusestatic="false" discardvisual="true" strippath="false"'
        ' balanceinertia="true"/></mujoco>'
    )
    return re.sub(r"(<robot\b[^>]*>)", lambda m: m.group(1) + block, text, count=1)


def build_spec(
    robot: RobotModel, *, actuator: Literal["position", "motor"] = "position"
) -> mujoco.MjSpec:
    """An editable MuJoCo spec of a built-in robot: free trunk at the origin, no floor.

    Args:
        robot: a built-in robot (``robots.load``).
        actuator: ``position`` (PD servo to ``ctrl`` [rad]) or ``motor`` (``ctrl`` = torque
            [N m]).

    Returns:
        The spec; compile it (after adding a floor or terrain) with ``spec.compile()``.
    """
    robot_id = robot.id
    gains = actuator_gains(robot)
    spec = mujoco.MjSpec.from_string(mujoco_urdf_text(robot))
    spec.modelname = robot_id
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST

    trunk = spec.body(_root_link(robot))
    trunk.add_freejoint(name="root")

    for leg in robot.legs:
        body = spec.body(leg.foot_frame)
        if body is None:
            raise ValueError(f"robot {robot_id!r}: no body {leg.foot_frame!r} (leg {leg.name})")
        for g in list(body.geoms):
            spec.delete(g)
        body.add_geom(
            name=f"{leg.name}_foot_geom",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[robot.foot_radius, 0, 0],
            rgba=[0.1, 0.1, 0.1, 1],
            condim=3,
            friction=list(FOOT_FRICTION),
            density=0.0,  # the foot's mass is the URDF's (none for the generated robots)
        )
        body.add_site(name=f"{leg.name}_foot_site", size=[0.005, 0, 0])

    for g in spec.geoms:
        g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY

    pmodel = load_pinocchio(str(robot.urdf_path))
    for leg in robot.legs:
        for name in leg.joint_names:
            joint = spec.joint(name)
            if joint is None:
                raise ValueError(f"robot {robot_id!r}: joint {name!r} not in the MuJoCo model")
            jid = pmodel.getJointId(name)
            iq, iv = pmodel.joints[jid].idx_q, pmodel.joints[jid].idx_v
            lo, hi = pmodel.lowerPositionLimit[iq], pmodel.upperPositionLimit[iq]
            effort = float(pmodel.effortLimit[iv])
            joint.armature = gains.armature
            joint.damping = [gains.damping, 0.0, 0.0] if np.ndim(joint.damping) else gains.damping
            joint.range = [lo, hi]
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            act = spec.add_actuator(name=f"{name}_act", target=name)
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            if actuator == "position":
                act.set_to_position(kp=gains.kp, kv=gains.kv)
                act.ctrlrange = [lo, hi]
            elif actuator == "motor":
                act.set_to_motor()
                act.ctrlrange = [-effort, effort]
            else:
                raise ValueError(f"actuator must be 'position' or 'motor', not {actuator!r}")
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-effort, effort]
    return spec


def build_mjcf(robot: RobotModel, *, actuator: Literal["position", "motor"] = "position") -> str:
    """The MJCF text of :func:`build_spec` (compiled once to check it)."""
    spec = build_spec(robot, actuator=actuator)
    spec.compile()
    return spec.to_xml()


def initial_state(
    robot: RobotModel, model: mujoco.MjModel, data: mujoco.MjData, lift: float = 0.0
) -> None:
    """Put the robot in its nominal stance: trunk at nominal height (+ ``lift``), q_nominal.

    Also sets position-actuator targets to q_nominal. ``model``/``data`` come from a spec built
    by :func:`build_spec` (possibly with terrain added).
    """
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "root")
    adr = model.jnt_qposadr[jid]
    data.qpos[adr : adr + 7] = [0, 0, robot.nominal_height + lift, 1, 0, 0, 0]
    for name, value in robot.q_nominal.items():
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j >= 0:
            data.qpos[model.jnt_qposadr[j]] = value
        a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{name}_act")
        if a >= 0 and model.actuator_biastype[a] != mujoco.mjtBias.mjBIAS_NONE:
            data.ctrl[a] = value
    mujoco.mj_forward(model, data)
