"""Swing-foot trajectories: the one swing shape the planner, the check and the studio share.

A swing moves a foot-sphere centre from its lift-off point ``p0`` to its touch-down point
``p1`` over time progress ``tau`` in [0, 1]. Horizontal progress is :func:`swing_blend`;
height is :func:`swing_point`'s bump over the straight line. Units: m, world frame, z up.
"""

from __future__ import annotations

import numpy as np


def swing_blend(tau: float) -> float:
    """Horizontal progress of a swing at time progress ``tau``: a quintic smooth step over
    tau in [0.15, 0.85] (0 before, 1 after)."""
    u = float(np.clip((tau - 0.15) / 0.7, 0.0, 1.0))
    return u**3 * (10 - 15 * u + 6 * u * u)


def swing_point(
    p0: np.ndarray, p1: np.ndarray, tau: float, clearance: float, top: float | None = None
) -> np.ndarray:
    """Foot-centre point of a swing from ``p0`` to ``p1`` at progress ``tau`` in [0, 1] [m].

    Horizontal: a smooth (quintic) step ``s`` over tau in [0.15, 0.85]; vertical: the end
    heights blended by ``s`` plus a bump ``16 h tau^2 (1 - tau)^2`` (zero velocity at lift-off
    and touch-down, so the foot lands softly) whose apex (tau = 0.5) lies ``clearance`` above
    the higher end point, or above ``top`` (the highest foot-centre height the path must pass,
    e.g. a block's raised corner beside it: :meth:`MotionReference.swing_top`) if that is
    higher. (A rise-move-descend profile was measured and not kept: docs/check.md, "Measured
    choices".)
    """
    tau = float(np.clip(tau, 0.0, 1.0))
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    s = swing_blend(tau)
    p = p0 + s * (p1 - p0)
    z_line = p0[2] + s * (p1[2] - p0[2])
    z_top = max(p0[2], p1[2], -np.inf if top is None else top)
    h = z_top + clearance - 0.5 * (p0[2] + p1[2])
    p[2] = z_line + 16.0 * h * (tau * (1.0 - tau)) ** 2
    return p
