"""ZMP baseline (planner/motion/zmp.py) and the thesis' comparison (§5.3, fig. 5.7–5.10): on flat
ground with μ = 1 the CWC and ZMP plans are close and both keep a positive CWC margin; on
rough μ = 0.5 blocks with a transition gait the ZMP plan has knots with negative CWC margin
while the CWC plan keeps a positive margin at every knot. Quadruped and hexapod."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.motion import plan_motion
from planner.motion.zmp import plan_zmp
from planner.templates import case

G0 = 9.81


def both(rid, kind, cycles):
    robot = robots.load(rid)
    sc, regions, fs = case(robot, kind, cycles=cycles)
    mres = plan_motion(sc, robot, regions, fs)
    assert mres.status == "optimal", mres.message
    zres = plan_zmp(sc, robot, regions, fs)
    assert zres.status == "optimal", zres.message
    return robot, sc, mres.motion, zres.zmp


@pytest.mark.parametrize("rid", ["littledog", "hexapod"])
def test_flat_mu1_crawl_cwc_and_zmp_agree(rid):
    robot, sc, m, z = both(rid, "crawl", 2)
    assert z.t == m.t
    cm, zm = np.array(m.cwc_margin), np.array(z.cwc_margin)
    assert np.all(cm > 0) and np.all(zm > 0)
    d = np.linalg.norm(np.array(m.com)[:, :2] - np.array(z.com)[:, :2], axis=1)
    assert d.max() < 0.04  # similar CoM paths [m]


@pytest.mark.parametrize("rid", ["littledog", "hexapod"])
def test_rough_mu05_zmp_loses_the_cwc_while_cwc_plan_keeps_it(rid):
    robot, sc, m, z = both(rid, "rough", 6)
    cm, zm = np.array(m.cwc_margin), np.array(z.cwc_margin)
    assert np.all(cm > 1e-3)
    assert np.sum(zm < 0) >= 1


def test_zmp_points_follow_the_cart_table_equation_and_stay_in_support():
    """z = r − (h/g) r̈ (the ZMP equation after eq. 2.5), and on a flat crawl the ZMP of the
    swing knots lies inside the support triangle."""
    robot, sc, m, z = both("littledog", "crawl", 2)
    h = robot.nominal_height + robot.com_B[2]
    c, a, zp = np.array(z.com), np.array(z.com_acceleration), np.array(z.zmp)
    assert np.allclose(zp[:, :2], c[:, :2] - h / G0 * a[:, :2], atol=1e-9)
    for k, cs in enumerate(m.contacts):
        if len(cs) != 3:
            continue
        P = np.array([p.position for p in cs])[:, :2]
        # inside the triangle: same sign of all edge cross products
        s = []
        for i in range(3):
            e, q = P[(i + 1) % 3] - P[i], zp[k, :2] - P[i]
            s.append(e[0] * q[1] - e[1] * q[0])
        assert all(x > 0 for x in s) or all(x < 0 for x in s), k


def test_zmp_rests_at_both_ends():
    robot, sc, m, z = both("littledog", "crawl", 1)
    for k in (0, -1):
        assert np.allclose(z.com_acceleration[k], 0, atol=1e-6)
        assert np.allclose(z.com[k], m.com[k], atol=1e-6)
