"""Click read-outs (app/studio/readout.py): pure texts, and a click on a foothold or region."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from app.studio.readout import foothold_readout, nearest_to_ray, region_readout
from app.studio_timeline import Timeline
from tests.app.studio_fixtures import hand_plan


def test_nearest_to_ray_picks_the_point_the_ray_passes_closest():
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    k, d = nearest_to_ray(pts, origin=(1.02, 0.0, 1.0), direction=(0.0, 0.0, -2.0))
    assert k == 1 and d == pytest.approx(0.02)
    k, _ = nearest_to_ray(pts, origin=(0.0, 0.0, 1.0), direction=(2.0, 0.0, -1.0))  # slanted
    assert k == 2


def test_a_footholds_readout_names_step_leg_region_time_and_force():
    plan = hand_plan("flat-littledog")
    tl = Timeline(plan, robots.load(plan["robot"]))
    steps = plan["footsteps"]
    first = next(i for i, s in enumerate(steps) if s["phase"] == 1)
    leg = steps[first]["leg"]
    sw = next(s for s in tl.swings if tl.legs[s.leg] == leg)
    t = sw.t_touch + 0.05  # in its stance
    text = foothold_readout(plan, tl, first, t)
    assert text.startswith(f"step **1** (phase 1), leg **{leg}**, region 0")
    assert f"down at t = {sw.t_touch:.2f} s" in text
    assert f"force at t = {t:.2f} s: " in text and " N (normal " in text
    assert "not in contact" in foothold_readout(plan, tl, first, tl.duration)  # stepped on
    # before its touch-down the foot is not on it yet
    assert "not in contact at t = 0.00 s" in foothold_readout(plan, tl, first, 0.0)
    assert foothold_readout(plan, tl, 0, 0.0).startswith("start stance, leg ")


def test_a_regions_readout_names_mu_height_tilt_and_area():
    square = {"vertices": [[0, 0, 0.1], [0.2, 0, 0.1], [0.2, 0.2, 0.1], [0, 0.2, 0.1]], "mu": None}
    text = region_readout(3, square, 0.7)
    assert text.startswith("region **3**: μ 0.7 (the scenario's), height 0.100 m")
    assert "tilt 0.0° about y, 0.0° about x, 4 corners, 0.040 m²" in text
    assert region_readout(3, dict(square, mu=0.4), 0.7).startswith("region **3**: μ 0.4,")
