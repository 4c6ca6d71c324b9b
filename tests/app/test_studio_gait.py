"""The gait phase diagram and the step times (app/studio_gait.py), on known small plans."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from app.studio_gait import (
    BAR_HALF,
    GaitDiagram,
    bar_rows,
    gait_diagram,
    phase_ticks,
    step_time,
)
from app.studio_timeline import Timeline
from tests.app.studio_fixtures import hand_plan


@pytest.fixture(scope="module")
def robot():
    return robots.load("littledog")


@pytest.fixture(scope="module")
def crawl():
    """One crawl cycle on flat ground (LH, LF, RH, RF at phases 1-4; swing 0.2 s, knots
    0.1 s apart): 0.8 s."""
    return hand_plan("flat-littledog", cycles=1)


def test_a_footsteps_only_plan_swings_each_phase_in_its_own_slot(crawl, robot):
    tl = Timeline(dict(crawl, motion=None, zmp=None), robot)
    d = gait_diagram(tl)
    assert d.legs == ("LF", "RF", "LH", "RH")
    assert d.duration_s == pytest.approx(0.8)
    # phase p swings over ((p - 1) 0.2, p 0.2): LH 1, LF 2, RH 3, RF 4
    expected = {
        "LF": [(0.0, 0.2), (0.4, 0.8)],
        "RF": [(0.0, 0.6), (0.8, 0.8)],  # lands at the very end
        "LH": [(0.2, 0.8)],  # swings first: no stance before
        "RH": [(0.0, 0.4), (0.6, 0.8)],
    }
    for i, leg in enumerate(d.legs):
        assert np.array(d.stances_s[i]) == pytest.approx(np.array(expected[leg]))
    np.testing.assert_allclose(d.touchdowns_s(), [0.2, 0.4, 0.6, 0.8])
    np.testing.assert_allclose(d.edges_s(), [0.0, 0.2, 0.4, 0.6, 0.8])


def test_bars_are_filled_in_stance_and_empty_in_swing_with_vertical_sides(crawl, robot):
    d = gait_diagram(Timeline(dict(crawl, motion=None, zmp=None), robot))
    x, rows = bar_rows(d)
    # one sample at each end, two at each inner edge (before, after)
    np.testing.assert_allclose(x, [0.0, 0.2, 0.2, 0.4, 0.4, 0.6, 0.6, 0.8])
    hi, lo = 2 * BAR_HALF, 0.0  # above the row's base
    expected = {  # per sample: stance (hi) or swing (lo); rows: LF on top (y = 4)
        "LF": [hi, hi, lo, lo, hi, hi, hi, hi],
        "RF": [hi, hi, hi, hi, hi, hi, lo, lo],
        "LH": [lo, lo, hi, hi, hi, hi, hi, hi],
        "RH": [hi, hi, hi, hi, lo, lo, hi, hi],
    }
    for i, leg in enumerate(d.legs):
        base = 4 - i - BAR_HALF
        np.testing.assert_allclose(rows[i], base + np.array(expected[leg]), err_msg=leg)


def test_a_motion_plans_bars_are_the_checks_contact_schedule(crawl, robot):
    """With a motion the bars are the reference's stances: a foot in contact at a knot is in
    a bar there; it lifts at the first knot without it."""
    tl = Timeline(crawl, robot)
    d = gait_diagram(tl)
    assert tl.ref is not None
    for i in range(len(d.legs)):
        assert d.stances_s[i] == tuple((s.t0, s.t1) for s in tl.ref.stances[i])
    for k, knot in enumerate(crawl["motion"]["contacts"]):
        down = {c["leg"] for c in knot}
        for i, leg in enumerate(d.legs):
            if leg in down:
                assert d.in_stance(i, float(tl.t[k])), (leg, k)
    # LH swings in phase 1: in contact at knot 0 only, so its first stance ends at 0.1 s
    assert d.stances_s[2][0] == pytest.approx((0.0, 0.1))
    np.testing.assert_allclose(d.touchdowns_s(), [0.2, 0.4, 0.6, 0.8])


def test_step_time_goes_to_the_next_or_previous_touch_down_then_the_ends():
    td = np.array([0.2, 0.4, 0.6])
    assert step_time(td, 0.0, +1, 1.0) == 0.2
    assert step_time(td, 0.2, +1, 1.0) == 0.4  # from a touch-down: the next one
    assert step_time(td, 0.3, +1, 1.0) == 0.4
    assert step_time(td, 0.6, +1, 1.0) == 1.0  # past the last: the end
    assert step_time(td, 0.45, -1, 1.0) == 0.4
    assert step_time(td, 0.4, -1, 1.0) == 0.2
    assert step_time(td, 0.2, -1, 1.0) == 0.0  # before the first: the start
    assert step_time(np.array([]), 0.5, +1, 1.0) == 1.0


def test_in_stance_takes_the_later_state_at_an_edge():
    d = GaitDiagram(("A",), (((0.0, 0.5), (0.7, 1.0)),), 1.0)
    assert d.in_stance(0, 0.0) and not d.in_stance(0, 0.5) and d.in_stance(0, 0.7)
    assert d.in_stance(0, 1.0)  # the end belongs to the last stance
    assert not d.in_stance(0, 0.6)


def test_the_phase_axis_marks_each_phase_start_of_the_plan(crawl, robot):
    # with a motion: the first knot of each phase (motion.phase_of_knot); without: (p - 1) T
    for plan in (crawl, dict(crawl, motion=None, zmp=None)):
        d = gait_diagram(Timeline(plan, robot))
        assert [p for p, _ in d.phase_starts_s] == [1, 2, 3, 4]
        np.testing.assert_allclose([t for _, t in d.phase_starts_s], [0.0, 0.2, 0.4, 0.6])
        splits, labels = phase_ticks(d)
        assert labels == ("1", "2", "3", "4")
    # a long walk: every k-th phase labelled, k in 1, 2, 5, 10, ...
    many = GaitDiagram(("A",), ((),), 10.0, tuple((p, 0.1 * p) for p in range(1, 85)))
    splits, labels = phase_ticks(many)
    assert labels == tuple(str(p) for p in range(1, 85, 10))
    np.testing.assert_allclose(splits, [0.1 * p for p in range(1, 85, 10)])
    assert phase_ticks(GaitDiagram(("A",), ((),), 1.0)) == ((), ())  # an older plan: none
