"""Metrics (planner/metrics.py) on hand-made trajectories with known answers."""

from __future__ import annotations

import numpy as np

from planner import metrics

G0 = 9.81
FEET = [
    ([0.1, 0.06, 0.0], [0, 0, 1.0], 0.8),
    ([0.1, -0.06, 0.0], [0, 0, 1.0], 0.8),
    ([-0.1, 0.06, 0.0], [0, 0, 1.0], 0.8),
    ([-0.1, -0.06, 0.0], [0, 0, 1.0], 0.8),
]


def test_static_margin_positive_inside_negative_outside():
    com = np.array([[0.0, 0.0, 0.2], [0.3, 0.0, 0.2]])  # centre; far outside the polygon
    zero = np.zeros((2, 3))
    eps = metrics.cwc_margins(2.0, com, zero, zero, [FEET, FEET], 4)
    assert eps[0] > 0 > eps[1]


def test_margin_falls_with_horizontal_acceleration():
    com = np.tile([0.0, 0.0, 0.2], (3, 1))
    acc = np.array([[0, 0, 0], [1.0, 0, 0], [4.0, 0, 0]], float)
    eps = metrics.cwc_margins(2.0, com, acc, np.zeros((3, 3)), [FEET] * 3, 4)
    assert eps[0] > eps[1] > eps[2]
