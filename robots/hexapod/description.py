"""BH3R-like circular hexapod: the one description its URDF and MJCF come from.

The Lynxmotion BH3-R has no public kinematic model; these are estimates from the kit's
published parts (round body plates, HS-645MG servos at every joint) -- see README.md. Legs sit
on a circle at 60 degree spacing, front pair at +-30 degrees, so every leg is on one side.

Leg frame: x radially outwards, z up. Coxa yaws about z; femur and tibia pitch about the leg's
y axis, positive angles turn the link tip downwards.
"""

from __future__ import annotations

import math

from robots.description import (
    Geometry,
    JointSpec,
    LegSpec,
    LinkSpec,
    RobotDescription,
    segment,
)

HIP_RADIUS = 0.085  # [m] coxa axes on a circle of this radius around the body centre
BODY_RADIUS = 0.105  # [m] body plates (about 0.21 m diameter)
BODY_HEIGHT = 0.05  # [m] two plates and the servo deck
COXA, FEMUR, TIBIA = 0.030, 0.060, 0.120  # [m] joint-to-joint / joint-to-foot lengths
SERVO_MASS = 0.055  # [kg] Hitec HS-645MG
BODY_MASS = 0.45 + 6 * SERVO_MASS  # plates, electronics, battery + the six coxa servos
COXA_MASS = 0.020 + SERVO_MASS  # bracket + femur servo
FEMUR_MASS = 0.030 + SERVO_MASS  # brackets + tibia servo
TIBIA_MASS = 0.030
FOOT_RADIUS = 0.01
EFFORT = 0.9  # [N m] HS-645MG stall torque ~0.94 N m at 6 V
VELOCITY = 5.0  # [rad/s] ~0.20 s / 60 deg at 6 V
FEMUR_NOMINAL = -0.3  # femur 17 degrees above horizontal
TIBIA_NOMINAL = 1.6  # tibia 75 degrees below horizontal

_LEGS = (("L1", 30.0), ("R1", -30.0), ("L2", 90.0), ("R2", -90.0), ("L3", 150.0), ("R3", -150.0))


def _leg(name: str, angle_deg: float) -> LegSpec:
    a = math.radians(angle_deg)
    p = name.lower()
    joints = (
        JointSpec(f"{p}_coxa", (HIP_RADIUS * math.cos(a), HIP_RADIUS * math.sin(a), 0.0),
                  (0.0, 0.0, a), (0, 0, 1), -0.8, 0.8, EFFORT, VELOCITY),
        JointSpec(f"{p}_femur", (COXA, 0.0, 0.0), (0, 0, 0), (0, 1, 0), -1.6, 1.6, EFFORT,
                  VELOCITY),
        JointSpec(f"{p}_tibia", (FEMUR, 0.0, 0.0), (0, 0, 0), (0, 1, 0), -0.5, 2.6, EFFORT,
                  VELOCITY),
    )  # fmt: skip
    links = (
        LinkSpec(f"{p}_coxa_link", COXA_MASS, Geometry("box", (COXA, 0.03, 0.03), (COXA / 2, 0, 0)),
                 rgba=(0.15, 0.15, 0.15, 1)),
        LinkSpec(f"{p}_femur_link", FEMUR_MASS,
                 segment((0.008, 0, 0), (FEMUR - 0.008, 0, 0), 0.014), rgba=(0.75, 0.75, 0.8, 1)),
        LinkSpec(f"{p}_tibia_link", TIBIA_MASS,
                 segment((0.006, 0, 0), (TIBIA - 0.008, 0, 0), 0.006), rgba=(0.75, 0.75, 0.8, 1)),
    )  # fmt: skip
    return LegSpec(name, joints, links, (TIBIA, 0.0, 0.0))


def _q_nominal() -> dict[str, float]:
    q: dict[str, float] = {}
    for name, _ in _LEGS:
        p = name.lower()
        q[f"{p}_coxa"], q[f"{p}_femur"], q[f"{p}_tibia"] = 0.0, FEMUR_NOMINAL, TIBIA_NOMINAL
    return q


DESCRIPTION = RobotDescription(
    id="hexapod",
    title="BH3R-like circular hexapod",
    trunk=LinkSpec(
        "body",
        BODY_MASS,
        Geometry("cylinder", (BODY_RADIUS, BODY_HEIGHT)),
        rgba=(0.1, 0.1, 0.1, 1.0),
    ),
    legs=tuple(_leg(*spec) for spec in _LEGS),
    foot_radius=FOOT_RADIUS,
    q_nominal=_q_nominal(),
    kp=6.0,
    kv=0.1,
    armature=2e-4,
    damping=0.01,
    provenance="Lynxmotion BH3-R (estimated dimensions, HS-645MG servo masses), derived with "
    "pinocchio",
)
