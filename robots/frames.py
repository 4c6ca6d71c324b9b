"""Rotations about world z and angle wrapping: the one implementation every layer uses
(docs/conventions.md, "Frames": yaw is the rotation of ``B`` about world +z, counter-clockwise
positive, in radians).

Only numpy, in the lowest layer (robots/), so terrains/, planner/, sim/ and app/ all import
it (tests/test_layout.py: dependencies point down).
"""

from __future__ import annotations

import math

import numpy as np


def rot2(yaw: float) -> np.ndarray:
    """``R_world_base`` in the x-y plane for a trunk at ``yaw`` [rad], (2, 2)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def rot_z(yaw: float) -> np.ndarray:
    """``R_world_base`` for a trunk at ``yaw`` [rad] with no roll or pitch, (3, 3)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def yaw_quat_wxyz(yaw: float) -> np.ndarray:
    """The unit quaternion ``wxyz`` of a rotation by ``yaw`` [rad] about world z (MuJoCo, viser)."""
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def wrap_angle(a):
    """``a`` [rad] wrapped to [-π, π); a float for a float, an array for an array."""
    w = (np.asarray(a, dtype=float) + math.pi) % (2 * math.pi) - math.pi
    return float(w) if np.ndim(w) == 0 else w


def interp_yaw(t, t_samples, yaws):
    """Yaw [rad] at ``t`` (a float or an array), linear in time through the samples: the trunk
    yaw through its touch-downs (stage 2's schedule, the check's reference, the studio).

    The samples are taken in time order (a stable sort: equal times keep their order) and
    unwrapped, so no interval turns by more than π; the result is not wrapped.
    """
    order = np.argsort(np.asarray(t_samples, dtype=float), kind="stable")
    ts = np.asarray(t_samples, dtype=float)[order]
    return np.interp(t, ts, np.unwrap(np.asarray(yaws, dtype=float)[order]))
