"""Swing-foot trajectories: the one swing shape the planner, the check and the studio share.

A swing moves a foot-sphere centre from its lift-off point ``p0`` to its touch-down point
``p1`` over time progress ``tau`` in [0, 1]. Horizontal progress is :func:`swing_blend`;
height is :func:`swing_point`'s bump over the straight line (the unplanned shape) or, for a
planned swing (``Plan.swings``, planner/swing_plan.py), :func:`profile_z` through its
waypoints (:func:`planned_swing_point`). Units: m, world frame, z up.
"""

from __future__ import annotations

import numpy as np


def swing_blend(tau):
    """Horizontal progress of a swing at time progress ``tau``: a quintic smooth step over
    tau in [0.15, 0.85] (0 before, 1 after); a float for a float, an array for an array."""
    if np.ndim(tau) == 0:
        u = min(max((float(tau) - 0.15) / 0.7, 0.0), 1.0)  # np.clip: ~5 us a call
    else:
        u = np.clip((np.asarray(tau, float) - 0.15) / 0.7, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u)


def swing_point(
    p0: np.ndarray, p1: np.ndarray, tau, clearance: float, top: float | None = None
) -> np.ndarray:
    """Foot-centre point of a swing from ``p0`` to ``p1`` at progress ``tau`` in [0, 1] [m],
    (3,); (n, 3) for an array ``tau`` (n,).

    Horizontal: a smooth (quintic) step ``s`` over tau in [0.15, 0.85]; vertical: the end
    heights blended by ``s`` plus a bump ``16 h tau^2 (1 - tau)^2`` (zero velocity at lift-off
    and touch-down, so the foot lands softly) whose apex (tau = 0.5) lies ``clearance`` above
    the higher end point, or above ``top`` (the highest foot-centre height the path must pass,
    e.g. a block's raised corner beside it: :meth:`MotionReference.swing_top`) if that is
    higher. (A rise-move-descend profile was measured and not kept: docs/check.md, "Measured
    choices".)
    """
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    z_top = max(p0[2], p1[2], -np.inf if top is None else top)
    h = z_top + clearance - 0.5 * (p0[2] + p1[2])
    if np.ndim(tau) == 0:
        tau = min(max(float(tau), 0.0), 1.0)
        s = swing_blend(tau)
        p = p0 + s * (p1 - p0)
        p[2] = p0[2] + s * (p1[2] - p0[2]) + 16.0 * h * (tau * (1.0 - tau)) ** 2
        return p
    tau = np.clip(np.asarray(tau, float), 0.0, 1.0)
    s = swing_blend(tau)[:, None]
    p = p0 + s * (p1 - p0)
    p[:, 2] = p0[2] + s[:, 0] * (p1[2] - p0[2]) + 16.0 * h * (tau * (1.0 - tau)) ** 2
    return p


def profile_z(ts: np.ndarray, zs: np.ndarray, t) -> np.ndarray | float:
    """Height of a planned swing at time(s) ``t`` [m]: the clamped cubic spline through the
    waypoint heights ``zs`` at times ``ts`` (zero slope at the first and last waypoint, so the
    foot lifts and lands without vertical speed; twice continuously differentiable, and
    through the unplanned shape's samples within 0.1 mm of it)."""
    ts, zs = np.asarray(ts, float), np.asarray(zs, float)
    n = len(ts) - 1
    h = np.diff(ts)
    slope = np.diff(zs) / h
    A = np.zeros((n + 1, n + 1))
    rhs = np.zeros(n + 1)
    A[0, :2] = 2 * h[0], h[0]
    rhs[0] = 6 * slope[0]
    A[n, n - 1 :] = h[n - 1], 2 * h[n - 1]
    rhs[n] = -6 * slope[n - 1]
    for k in range(1, n):
        A[k, k - 1 : k + 2] = h[k - 1], 2 * (h[k - 1] + h[k]), h[k]
        rhs[k] = 6 * (slope[k] - slope[k - 1])
    M = np.linalg.solve(A, rhs)  # second derivatives at the waypoints
    tq = np.clip(np.asarray(t, float), ts[0], ts[-1])
    k = np.clip(np.searchsorted(ts, tq, side="right") - 1, 0, n - 1)
    a, b, hk = ts[k + 1] - tq, tq - ts[k], h[k]
    z = (M[k] * a**3 + M[k + 1] * b**3) / (6 * hk) + (zs[k] / hk - M[k] * hk / 6) * a
    z = z + (zs[k + 1] / hk - M[k + 1] * hk / 6) * b
    return float(z) if np.ndim(z) == 0 else z


def _bump(tau):
    """The unplanned swing's height shape over its line: ``16 tau^2 (1 - tau)^2`` (1 at 0.5)."""
    tau = np.asarray(tau, float)
    return 16.0 * (tau * (1.0 - tau)) ** 2


def planned_swing_point(waypoints: np.ndarray, t) -> np.ndarray:
    """Foot-centre point of a planned swing (``Plan.swings``) at time ``t`` [m], (3,); (n, 3)
    for an array ``t`` (n,).

    ``waypoints`` (n, 4) are ``[t, x, y, z]`` from lift-off (the first) to touch-down (the
    last). Horizontal: :func:`swing_blend` of the time progress between the first and last
    waypoint's ``x, y``, as :func:`swing_point`. Height: :func:`swing_point`'s bump (the
    line between the end heights blended by :func:`swing_blend`, plus ``h 16 tau^2
    (1 - tau)^2``) with ``h`` putting it through the waypoint nearest the middle, plus the
    clamped cubic spline (:func:`profile_z`) through the other waypoints' heights above that
    bump. Waypoints sampled from the unplanned shape give it back exactly."""
    wp = np.asarray(waypoints, float)
    t0, t1 = wp[0, 0], wp[-1, 0]
    p0, p1 = wp[0, 1:], wp[-1, 1:]
    u = (wp[:, 0] - t0) / (t1 - t0)
    line = p0[2] + swing_blend(u) * (p1[2] - p0[2])
    m = int(np.argmin(np.abs(u - 0.5)))
    h = (wp[m, 3] - line[m]) / _bump(u[m])
    rest = wp[:, 3] - (line + h * _bump(u))
    scalar = np.ndim(t) == 0
    tau = np.atleast_1d((np.asarray(t, float) - t0) / (t1 - t0))
    s = swing_blend(tau)
    p = p0 + s[:, None] * (p1 - p0)
    p[:, 2] = p0[2] + s * (p1[2] - p0[2]) + h * _bump(np.clip(tau, 0.0, 1.0))
    if np.abs(rest).max() > 1e-12:
        p[:, 2] += profile_z(wp[:, 0], rest, np.atleast_1d(np.asarray(t, float)))
    return p[0] if scalar else p
