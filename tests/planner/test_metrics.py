"""Metrics (planner/metrics.py) on hand-made trajectories with known answers."""

from __future__ import annotations

import numpy as np
import pytest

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


def test_angular_momentum_l1():
    assert metrics.angular_momentum_l1([[1, -2, 3], [0, 0, -0.5]]).tolist() == [6, 0.5]


def test_force_feasibility_accepts_statics_and_catches_errors():
    m = 2.0
    com = [[0.0, 0.0, 0.2]]
    acc = [[0.0, 0.0, 0.0]]
    kd = [[0.0, 0.0, 0.0]]
    f = m * G0 / 4
    good = [[(p, n, mu, [0.0, 0.0, f]) for p, n, mu in FEET]]
    assert metrics.force_feasibility(m, com, acc, kd, good).ok
    # slipping force: tangential beyond μ f_n on one foot (same total wrench otherwise)
    slip = [[(p, n, mu, [0.0, 0.0, f]) for p, n, mu in FEET]]
    slip[0][0] = (FEET[0][0], FEET[0][1], 0.8, [0.9 * f, 0.0, f])
    slip[0][1] = (FEET[1][0], FEET[1][1], 0.8, [-0.9 * f, 0.0, f])
    chk = metrics.force_feasibility(m, com, acc, kd, slip)
    assert not chk.ok and chk.cone_violation == pytest.approx(0.1 * f)
    # wrong total: the robot would fall
    short = [[(p, n, mu, [0.0, 0.0, 0.5 * f]) for p, n, mu in FEET]]
    chk = metrics.force_feasibility(m, com, acc, kd, short)
    assert not chk.ok and chk.force_residual == pytest.approx(2 * f)
    # moment residual: shifted CoM claims zero k̇_G
    chk = metrics.force_feasibility(m, [[0.05, 0.0, 0.2]], acc, kd, good)
    assert not chk.ok and chk.moment_residual == pytest.approx(0.05 * m * G0)
