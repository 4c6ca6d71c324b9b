"""Plan against simulation: the per-leg foothold errors of a check (pure), the recorded robot's
offset, and a stand-in browser's Simulation choice and foothold error plot."""

from __future__ import annotations

import numpy as np
import pytest

from app.studio.compare import (
    OFFSET_WIDTHS,
    error_steps,
    foothold_errors,
    sim_offset,
    stance_width,
)
from tests.app.studio_fixtures import hand_plan
from tests.app.test_studio import studio, two_views, wait_for  # noqa: F401 (fixtures)


def td(leg: str, t: float, err: float, actual=True) -> dict:
    return {
        "leg": leg,
        "footstep": 0,
        "t_planned": t,
        "t_actual": t + 0.01 if actual else None,
        "planned": [0.0, 0.0, 0.0],
        "actual": [err, 0.0, 0.0],
        "error_m": err,
    }


def test_foothold_errors_are_per_leg_in_time_order_in_mm():
    check = {
        "touchdowns": [
            td("RF", 1.2, 0.004),
            td("LF", 0.9, 0.010),
            td("LF", 0.3, 0.002, actual=False),  # a missed one is kept
            td("XX", 0.5, 0.5),  # a leg the robot does not have
        ],
        "relandings": [td("RF", 1.5, 0.05)],  # not a planned touch-down
    }
    s = foothold_errors(check, ["LF", "RF", "LH"])
    assert list(s) == ["LF", "RF", "LH"]
    np.testing.assert_allclose(s["LF"][0], [0.3, 0.9])
    np.testing.assert_allclose(s["LF"][1], [2.0, 10.0])
    np.testing.assert_allclose(s["RF"][1], [4.0])
    assert len(s["LH"][0]) == 0
    assert foothold_errors({}, ["LF"])["LF"][0].size == 0  # a check without touch-downs


def test_error_steps_hold_each_legs_last_touchdown():
    s = {
        "LF": (np.array([0.3, 0.9]), np.array([2.0, 10.0])),
        "RF": (np.array([0.9]), np.array([4.0])),
    }
    x, (lf, rf) = error_steps(s, 2.0)
    np.testing.assert_allclose(x, [0.0, 0.3, 0.3, 0.9, 0.9, 2.0])
    np.testing.assert_allclose(lf, [0.0, 0.0, 2.0, 2.0, 10.0, 10.0])
    np.testing.assert_allclose(rf, [0.0, 0.0, 0.0, 0.0, 4.0, 4.0])
    x, rows = error_steps({"LF": (np.zeros(0), np.zeros(0))}, 1.5)
    np.testing.assert_allclose(x, [0.0, 1.5])
    np.testing.assert_allclose(rows[0], [0.0, 0.0])


def test_offset_is_to_the_trunks_left_and_zero_over_the_plan():
    w = stance_width(np.array([[0.1, 0.08, -0.15], [0.1, -0.08, -0.15]]), 0.01)
    assert w == pytest.approx(0.18)
    np.testing.assert_allclose(sim_offset("offset", (1, 0, 0, 0), w), [0, OFFSET_WIDTHS * w, 0])
    yaw = np.pi / 2  # heading +y: its left is -x
    wxyz = (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))
    np.testing.assert_allclose(
        sim_offset("offset", wxyz, w), [-OFFSET_WIDTHS * w, 0, 0], atol=1e-12
    )
    assert not sim_offset("overlay", wxyz, w).any() and not sim_offset("hidden", wxyz, w).any()


def test_a_browser_chooses_where_the_check_robot_goes_and_plots_its_errors(studio, two_views):  # noqa: F811
    a, b = two_views
    studio.show_plan(hand_plan("flat-littledog", cycles=2))
    handled = studio.jobs_handled
    assert studio.request_check() is not None
    assert wait_for(lambda: studio.jobs_handled > handled)
    t = 0.5 * studio.timeline.duration
    for v in (a, b):
        v.playhead.set_time(t)
    sim_a = a.client.scene.get_handle_by_name("/sim")
    sim_b = b.client.scene.get_handle_by_name("/sim")
    k = int(np.searchsorted(studio.check["recording"]["t"], t))
    rec_base = np.asarray(studio.check["recording"]["base_position"][k])
    width = a.playhead.drawn._sim_width
    assert width > 0.1  # LittleDog's stance, feet included
    # offset (the default): beside the recorded trunk, to its left (it walks along +x)
    np.testing.assert_allclose(sim_a.position, rec_base + [0, OFFSET_WIDTHS * width, 0], atol=1e-9)
    a.gui_sim.value = "overlay"  # the dropdown (its handler runs at once)
    np.testing.assert_allclose(sim_a.position, rec_base, atol=1e-9)
    assert sim_a.visible and a.layers["MuJoCo check"]
    np.testing.assert_allclose(sim_b.position[1], rec_base[1] + OFFSET_WIDTHS * width)  # b's own
    a.set_sim_mode("hidden")
    assert not a.layers["MuJoCo check"] and not a.gui_layers["MuJoCo check"].value
    assert not a.client.scene.get_handle_by_name("/sim").visible and sim_b.visible
    a.gui_layers["MuJoCo check"].value = True  # the layer back: the mode last shown
    assert a.sim_mode == "overlay" and a.gui_sim.value == "overlay"
    assert a.client.scene.get_handle_by_name("/sim").visible
    with pytest.raises(ValueError, match="simulation mode"):
        a.set_sim_mode("ghost")
    # the foothold error plot: one step line per leg in its colour, and the tolerance
    h = a.playhead.plots.foothold
    assert h.visible
    labels = [s["label"] for s in h.series]
    assert labels[1:] == ["LF", "RF", "LH", "RH", "tolerance", "now"]
    data = [np.asarray(d) for d in h.data]
    for i in range(4):  # the hand check lands leg i 2 (i + 1) mm off at every touch-down
        assert set(np.round(np.unique(data[1 + i]), 6)) <= {0.0, 2.0 * (i + 1)}
        assert np.max(data[1 + i]) == pytest.approx(2.0 * (i + 1))
    assert np.all(data[5] == pytest.approx(30.0))  # the check's 3 cm tolerance
    # a new plan drops the check: no error plot
    studio.show_plan(hand_plan("flat-littledog", cycles=1))
    assert not h.visible and "foothold" not in a.playhead.plots._data
