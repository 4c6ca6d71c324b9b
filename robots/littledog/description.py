"""LittleDog-like quadruped: the one description its URDF and MJCF come from.

Numbers from the LittleDog URDF in Bernardo Aceituno's LittleDog repository (MIT licence),
``src/LittleDog/LittleDog.urdf``, itself converted from the MIT CSAIL LittleDog simulator
description (``little_dog.sd``); that is the model the thesis planned for (see README.md).
Link masses, CoMs and inertias are that file's; the collision primitives are ours.
"""

from __future__ import annotations

from robots.description import (
    Geometry,
    JointSpec,
    LegSpec,
    LinkSpec,
    RobotDescription,
    segment,
)

# Published (URDF) dimensions [m] and masses [kg].
HIP_X = 0.101  # hip roll joints at x = +-0.101 from the body origin
HIP_Y = 0.03625  # ... and y = +-0.03625
HIP_TO_PITCH_Y = 0.0236  # hip roll -> hip pitch lateral offset
THIGH = 0.0751  # hip pitch -> knee, straight down at q = 0
FOOT_X = 0.0265  # knee -> foot centre: x (backwards on front legs, forwards on hind legs)
FOOT_Z = 0.0985  # ... and z (down)
BODY_MASS = 1.8
BODY_INERTIA = (0.001625, 0.009178, 0.008794, 0.0, 0.0, 0.0)
HIP_MASS, HIP_INERTIA = 0.0623, (0.000004, 0.000015, 0.000015, 0.0, 0.0, 0.0)
UPPER_MASS, UPPER_INERTIA = 0.1279, (0.000082, 0.000089, 0.000015, 0.0, 0.0, 0.0)
LOWER_MASS, LOWER_INERTIA = 0.0464, (0.000038, 0.000035, 0.000004, 0.0, 0.0, 0.0)

# Ours: foot ball radius (the URDF uses point feet), torque limit, nominal posture.
FOOT_RADIUS = 0.01
EFFORT = 2.5  # [N m] (LittleDog's geared DC motors; no published figure, a safe bound)
VELOCITY = 10.0  # [rad/s]
HIP_PITCH_NOMINAL = 0.8  # front legs (thigh swung back); hind legs use the opposite sign
KNEE_NOMINAL = -1.6  # front knees point backwards, hind knees forwards (knees inward)

_LEGS = (  # name, URDF prefix, fore/hind sign sx, side sy
    ("LF", "front_left", +1, +1),
    ("RF", "front_right", +1, -1),
    ("LH", "back_left", -1, +1),
    ("RH", "back_right", -1, -1),
)


def _leg(name: str, prefix: str, sx: int, sy: int) -> LegSpec:
    # Front legs: hip pitch in [-3.5, 2.4], knee in [-3.1, 1.0]; hind legs mirrored (URDF).
    pitch_lim = (-3.5, 2.4) if sx > 0 else (-2.4, 3.5)
    knee_lim = (-3.1, 1.0) if sx > 0 else (-1.0, 3.1)
    foot = (-sx * FOOT_X, 0.0, -FOOT_Z)
    joints = (
        JointSpec(f"{prefix}_hip_roll", (sx * HIP_X, sy * HIP_Y, 0.0), (0, 0, 0), (1, 0, 0),
                  -0.6, 0.6, EFFORT, VELOCITY),
        JointSpec(f"{prefix}_hip_pitch", (0.0, sy * HIP_TO_PITCH_Y, 0.0), (0, 0, 0), (0, 1, 0),
                  *pitch_lim, EFFORT, VELOCITY),
        JointSpec(f"{prefix}_knee", (0.0, 0.0, -THIGH), (0, 0, 0), (0, 1, 0),
                  *knee_lim, EFFORT, VELOCITY),
    )  # fmt: skip
    links = (
        LinkSpec(f"{prefix}_hip", HIP_MASS,
                 Geometry("cylinder", (0.012, HIP_TO_PITCH_Y), (0.0, sy * HIP_TO_PITCH_Y / 2, 0.0),
                          (1.5707963267948966, 0.0, 0.0)),
                 com=(0.0, sy * 0.0029, 0.0), inertia=HIP_INERTIA, rgba=(0.2, 0.2, 0.2, 1)),
        LinkSpec(f"{prefix}_upper_leg", UPPER_MASS,
                 segment((0.0, 0.0, -0.006), (0.0, 0.0, -THIGH + 0.006), 0.009),
                 com=(0.0, 0.0, -0.0166), inertia=UPPER_INERTIA, rgba=(0.25, 0.25, 0.3, 1)),
        LinkSpec(f"{prefix}_lower_leg", LOWER_MASS,
                 segment((0.0, 0.0, 0.0), (foot[0] * 0.85, 0.0, foot[2] * 0.85), 0.006),
                 com=(0.0, 0.0, -0.0202), inertia=LOWER_INERTIA, rgba=(0.3, 0.3, 0.35, 1)),
    )  # fmt: skip
    return LegSpec(name, joints, links, foot)


def _q_nominal() -> dict[str, float]:
    q: dict[str, float] = {}
    for _, prefix, sx, _sy in _LEGS:
        q[f"{prefix}_hip_roll"] = 0.0
        q[f"{prefix}_hip_pitch"] = sx * HIP_PITCH_NOMINAL
        q[f"{prefix}_knee"] = sx * KNEE_NOMINAL
    return q


DESCRIPTION = RobotDescription(
    id="littledog",
    title="LittleDog-like quadruped",
    trunk=LinkSpec(
        "body",
        BODY_MASS,
        Geometry("box", (0.24, 0.08, 0.05)),
        com=(0.0, 0.0, 0.0),
        inertia=BODY_INERTIA,
        rgba=(0.1, 0.1, 0.1, 1.0),
    ),
    legs=tuple(_leg(*spec) for spec in _LEGS),
    foot_radius=FOOT_RADIUS,
    q_nominal=_q_nominal(),
    kp=8.0,
    kv=0.15,
    armature=2e-4,
    damping=0.01,
    provenance="Boston Dynamics LittleDog; masses and joints from the LittleDog URDF "
    "(github.com/baceituno/LittleDog, MIT), derived with pinocchio",
)
