"""Stage 2 on real stage-1 output: the built-in flat-littledog and rough-littledog scenarios
through planner.pipeline.plan (SCIP footsteps, 5-40 s each here), checked like the hand-made
cases, and the thesis' comparison (§5.3) on them."""

from __future__ import annotations

import numpy as np
import pytest

from tests.builtin_plans import builtin_plan

G = np.array([0.0, 0.0, -9.81])


@pytest.fixture(scope="module")
def flat_plan():
    p = builtin_plan("flat-littledog")
    if p.motion is None:
        pytest.fail(f"no motion: {p.status} {p.message}")
    return p


@pytest.mark.slow
def test_flat_stage1_plan_cwc_and_zmp_positive_and_close(flat_plan):
    m, z = flat_plan.motion, flat_plan.zmp
    assert z is not None and z.t == m.t
    assert min(m.cwc_margin) > 0 and min(z.cwc_margin) > 0
    d = np.linalg.norm(np.array(m.com)[:, :2] - np.array(z.com)[:, :2], axis=1)
    assert d.max() < 0.06 and d.mean() < 0.02  # similar CoM paths [m] (fig. 5.7)


@pytest.mark.slow
def test_flat_stage1_plan_newton_euler_and_contacts(flat_plan):
    m = flat_plan.motion
    r, a, kd = np.array(m.com), np.array(m.com_acceleration), np.array(m.angular_momentum_rate)
    steps = {(f.leg, tuple(f.position)) for f in flat_plan.footsteps}
    for k, cs in enumerate(m.contacts):
        assert len(cs) >= 2
        F = sum(np.array(c.force) for c in cs)
        Mo = sum(np.cross(np.array(c.position) - r[k], np.array(c.force)) for c in cs)
        assert np.allclose(F, m.mass * (a[k] - G), atol=1e-4)
        assert np.allclose(Mo, kd[k], atol=1e-4)
        for c in cs:
            assert (c.leg, tuple(c.position)) in steps  # forces only at planned footholds
            f, n = np.array(c.force), np.array(c.normal)
            assert np.linalg.norm(f - (f @ n) * n) <= c.mu * (f @ n) + 1e-6


@pytest.fixture(scope="module")
def rough_plan():
    p = builtin_plan("rough-littledog")
    if p.motion is None or p.zmp is None or len(p.footsteps) <= 8:
        pytest.fail(f"stage 1 gave no usable rough plan: {p.status} {p.message}")
    return p


@pytest.mark.slow
def test_rough_stage1_plan_zmp_loses_the_cwc_while_cwc_plan_keeps_it(rough_plan):
    """Thesis fig. 5.10 on the stage-1 rough μ = 0.5 plan (transition gaits included)."""
    m, z = rough_plan.motion, rough_plan.zmp
    assert min(m.cwc_margin) > 0
    assert sum(e < 0 for e in z.cwc_margin) >= 1
