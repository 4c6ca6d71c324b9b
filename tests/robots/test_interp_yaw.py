"""robots.frames.interp_yaw: the one yaw through the touch-downs (schedule, reference, studio)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.frames import interp_yaw


def test_linear_in_time_between_samples():
    ts, ys = [0.0, 1.0, 3.0], [0.0, 0.4, 0.0]
    assert interp_yaw(0.5, ts, ys) == pytest.approx(0.2)
    assert interp_yaw(2.0, ts, ys) == pytest.approx(0.2)
    assert interp_yaw(-1.0, ts, ys) == pytest.approx(0.0)  # held before and after
    assert interp_yaw(9.0, ts, ys) == pytest.approx(0.0)
    np.testing.assert_allclose(interp_yaw(np.array([0.5, 2.0]), ts, ys), [0.2, 0.2])


def test_turns_the_short_way_through_pi():
    """3.0 rad then -3.0 rad is a 0.28 rad turn through π, not 6 rad back through 0."""
    y = interp_yaw(0.5, [0.0, 1.0], [3.0, -3.0])
    assert y == pytest.approx(math.pi, abs=1e-12)


def test_samples_taken_in_time_order():
    assert interp_yaw(0.5, [1.0, 0.0], [0.4, 0.0]) == pytest.approx(0.2)
