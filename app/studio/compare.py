"""Pure: the plan against its MuJoCo check, as the studio shows them side by side.

* :func:`foothold_errors`: the check document's touch-downs (``touchdowns``: each planned
  touch-down, where the foot really landed and ``error_m``, docs/contract.md) as one series
  per leg against plan time, in millimetres.
* :func:`error_steps`: those series as step lines on one time axis (uPlot's data has no gaps:
  each leg holds the error of its last touch-down, two samples at every touch-down).
* :func:`sim_offset`: where the check's recorded robot is drawn in the *offset* mode: beside
  the plan's robot, to the recorded trunk's left, so the two do not overlap.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: how the check's recorded robot is drawn (a browser's choice): beside the plan's robot,
#: over it, or not at all
SIM_MODES = ("offset", "overlay", "hidden")
#: the offset robot is this many nominal stance widths to the left of the recorded trunk
OFFSET_WIDTHS = 1.6


def foothold_errors(check: dict, legs: Sequence[str]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per leg (in ``legs`` order): (planned touch-down times [s], foothold errors [mm]) of
    the check's ``touchdowns``, in time order; a leg without touch-downs has empty arrays.
    A missed touch-down (``t_actual`` None) is kept: its error is the foot's lowest point's
    distance from the foothold, as the check reports it. Re-landings are not touch-downs of
    the plan and are left out."""
    out: dict[str, tuple[list[float], list[float]]] = {leg: ([], []) for leg in legs}
    for td in check.get("touchdowns") or []:
        leg = td.get("leg")
        if leg not in out:
            continue
        out[leg][0].append(float(td["t_planned"]))
        out[leg][1].append(1000.0 * float(td["error_m"]))
    series = {}
    for leg, (t, e) in out.items():
        order = np.argsort(t, kind="stable")
        series[leg] = (np.asarray(t, float)[order], np.asarray(e, float)[order])
    return series


def error_steps(
    series: dict[str, tuple[np.ndarray, np.ndarray]], duration_s: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """The per-leg errors as step lines on one time axis from 0 to ``duration_s`` [s]: at
    every touch-down time two samples (the value before, the value after), so a series
    holds the error of its leg's last touch-down (0 before its first: the leg stands where
    the plan starts it). Returns (x [s], one row per leg in ``series`` order)."""
    events = sorted({float(t) for t, _ in series.values() for t in t})
    x = [0.0]
    for t in events:
        x += [t, t]
    x.append(max(float(duration_s), events[-1] if events else 0.0))
    rows = []
    for t_leg, e_leg in series.values():
        row = np.zeros(len(x))
        for i in range(1, len(x)):
            before = i % 2 == 1 and i < len(x) - 1  # the first sample of a touch-down pair
            k = np.searchsorted(t_leg, x[i], side="left" if before else "right")
            row[i] = e_leg[k - 1] if k > 0 else 0.0
        rows.append(row)
    return np.asarray(x, float), rows


def stance_width(nominal_feet_B: np.ndarray, foot_radius: float) -> float:
    """The nominal stance's width [m]: its feet's spread across the trunk (body y), feet
    included."""
    y = np.asarray(nominal_feet_B, float)[:, 1]
    return float(np.ptp(y) + 2.0 * foot_radius)


def sim_offset(mode: str, wxyz: Sequence[float], width_m: float) -> np.ndarray:
    """The world offset [m] of the recorded robot drawn in ``mode``: in ``"offset"``,
    :data:`OFFSET_WIDTHS` stance widths ``width_m`` to the left of the trunk whose
    orientation is ``wxyz`` (its heading: the offset follows the robot through a turn);
    zero otherwise."""
    if mode != "offset":
        return np.zeros(3)
    w, x, y, z = (float(v) for v in wxyz)
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    d = OFFSET_WIDTHS * width_m
    return np.array([-np.sin(yaw) * d, np.cos(yaw) * d, 0.0])
