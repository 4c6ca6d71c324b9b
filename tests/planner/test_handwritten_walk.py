"""A scenario written by hand, as a user would, planned with the defaults (no ``solver`` block,
no ``max_footsteps``: the anytime strategy, the automatic horizon and budget), and every claim
of the plan checked independently: the stage-1 checks of plan_checks.py, Newton-Euler with the
reported forces, exact friction cones with each region's own mu, forces only at planned
footholds, the swing plan; then the MuJoCo check.

The terrain is nothing like a built-in: seven irregular slabs (trapezoids, some tilted up to
0.14 rad, raised 0-3 cm, one with mu 0.45) with 4-5 cm gaps along a left-hand curve, a goal
turned 0.7 rad. Written out in ``_scenario`` so a reader sees exactly what was planned.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robots
from planner.pipeline import plan
from planner.scenario import Scenario
from tests.planner.plan_checks import check_plan

G = np.array([0.0, 0.0, -9.81])


def _slab(cx, cy, yaw, length, width, z, tilt_x=0.0, tilt_y=0.0, skew=0.0, mu=None):
    """A trapezoid centred at (cx, cy) [m], ``length`` along its yaw, ``width`` across (the far
    edge ``skew`` shorter), on the plane z + tilt_x·u + tilt_y·v (u, v its local axes)."""
    c, s = math.cos(yaw), math.sin(yaw)
    half_l, half_w = length / 2, width / 2
    local = [(-half_l, -half_w), (half_l, -half_w + skew), (half_l, half_w - skew),
             (-half_l, half_w)]  # fmt: skip
    verts = [
        [round(cx + c * u - s * v, 6), round(cy + s * u + c * v, 6),
         round(z + math.tan(tilt_x) * u + math.tan(tilt_y) * v, 6)]
        for u, v in local
    ]  # fmt: skip
    out: dict = {"vertices": verts}
    if mu is not None:
        out["mu"] = mu
    return out


def _scenario() -> dict:
    regions = [_slab(0.0, 0.0, 0.0, 0.55, 0.5, 0.0)]  # the start pad
    # slabs along a left-hand arc of radius 1.4 m about (0, 1.4): centre, heading, height, tilt
    arc = [
        (0.34, 0.010, 0.0, 0.06, 0.0),
        (0.55, 0.025, 0.03, 0.0, 0.14),
        (0.75, 0.015, 0.02, -0.10, 0.0),
        (0.95, 0.0, 0.01, 0.0, -0.08),
        (1.15, 0.03, 0.025, 0.08, 0.05),
        (1.34, 0.0, 0.0, 0.0, 0.0),
    ]
    for i, (s_m, skew, z, tx, ty) in enumerate(arc):
        phi = s_m / 1.4
        cx, cy = 1.4 * math.sin(phi), 1.4 - 1.4 * math.cos(phi)
        regions.append(_slab(cx, cy, phi, 0.16, 0.42, z, tx, ty, skew,
                             mu=0.45 if i == 2 else None))  # fmt: skip
    phi = 1.68 / 1.4
    gx, gy = 1.4 * math.sin(phi), 1.4 - 1.4 * math.cos(phi)
    regions.append(_slab(gx, gy, phi, 0.5, 0.5, 0.0))  # the goal pad
    return {
        "format": "legstudio.scenario/1",
        "name": "handwritten-curve",
        "description": "hand-written: irregular tilted slabs along a left-hand curve",
        "robot": "littledog",
        "regions": regions,
        "friction": 0.7,
        "start": {"xy": [0.0, 0.0], "yaw": 0.0},
        "goal": {"xy": [round(gx, 4), round(gy, 4)], "yaw": round(phi, 4)},
    }


@pytest.fixture(scope="module")
def planned():
    sc = Scenario.model_validate(_scenario())
    assert sc.solver.strategy == "anytime" and sc.max_footsteps is None
    p = plan(sc)
    if p.motion is None:
        pytest.fail(f"no motion: {p.status} {p.message}")
    return sc, robots.load(sc.robot), sc.region_objects(), p


@pytest.mark.slow
def test_a_handwritten_walk_reaches_its_goal_and_passes_the_stage1_checks(planned):
    sc, robot, regions, p = planned
    assert p.status in ("optimal", "feasible"), p.message
    assert p.stats.goal_error_m is not None and p.stats.goal_error_m < 0.03
    assert p.stats.first_solution_s is not None
    # every slab is used: the walk does not jump any
    assert {f.region for f in p.footsteps} == set(range(len(regions)))
    bad = check_plan(p.footsteps, sc, robot, regions, at_goal=0.05)
    assert not bad, bad[:5]


@pytest.mark.slow
def test_a_handwritten_walk_motion_is_physical(planned):
    _, robot, regions, p = planned
    m = p.motion
    r, a, kd = np.array(m.com), np.array(m.com_acceleration), np.array(m.angular_momentum_rate)
    steps = {(f.leg, tuple(f.position)): f.region for f in p.footsteps}
    for k, cs in enumerate(m.contacts):
        F = sum(np.array(c.force) for c in cs)
        Mo = sum(np.cross(np.array(c.position) - r[k], np.array(c.force)) for c in cs)
        assert np.allclose(F, m.mass * (a[k] - G), atol=1e-4)
        assert np.allclose(Mo, kd[k], atol=1e-4)
        for c in cs:
            reg = regions[steps[(c.leg, tuple(c.position))]]  # only at planned footholds
            assert c.mu == pytest.approx(reg.mu)  # the slab's own mu where it has one
            f, n = np.array(c.force), np.array(reg.normal)
            assert np.linalg.norm(f - (f @ n) * n) <= reg.mu * (f @ n) + 1e-6
    assert min(m.cwc_margin) > 0
    assert any(reg.mu == pytest.approx(0.45) for reg in regions)
    # a swing for every step, each clear of the slabs by the planner's own measure
    assert p.swings is not None and len(p.swings) == len(p.footsteps) - robot.n_legs
    assert all(w.clear for w in p.swings), [w.note for w in p.swings if not w.clear][:3]


@pytest.mark.slow
def test_a_handwritten_walk_stands_in_physics(planned):
    from sim.check import check_plan as sim_check

    *_, p = planned
    res = sim_check(p)
    assert not res.fell, res.reason
    assert res.reached_goal, res.reason
