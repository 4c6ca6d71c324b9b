"""Stance compatibility (planner/footsteps/stance.py): LittleDog's box model, known answers.

Every two footholds of different legs that can stand together need a common trunk position,
pairwise per axis: ``f_a - R p_k - (f_b - R p_j) ∈ fraction · [lo_k - hi_j, hi_k - lo_j]``,
shrunk by the sin/cos chord margin ``(|w|_max + |p_k - p_j| √2)(1 - cos(π/16)) + 0.1 mm``.
LF steps alone (one step) toward a goal beyond reach; the other feet stay on the start
stance, so LF stops where its tightest pair (with the diagonal RH, the largest margin) ends:
``fraction · 2 · 0.0669 m`` minus that margin ahead of its nominal place. The walk's yaw range
is one segment (``yaw_margin = 0``), so the yaw stays 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.footsteps import FootstepParams
from terrains import builders
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk

BOX_X = 0.06690082  # [m] LittleDog's reach box, x half-width (every leg)
BOX_Y = (0.041725, 0.06355578)  # [m] inward / outward y extent
LF, RH = np.array([0.0993234, 0.05985]), np.array([-0.0993234, -0.05985])
CHORD = 1 - math.cos(math.pi / 16)


@pytest.mark.parametrize("fraction", [1.0, 0.5])
def test_a_lone_step_stops_where_its_diagonal_pair_ends(fraction):
    sc = regions_scenario("littledog", builders.flat(), goal=(0.2, 0.0), steps=1,
                          solver={"time_limit_s": 60.0, "mip_gap": 1e-7})  # fmt: skip
    c = solve_chunk(sc, FootstepParams(stance_fraction=fraction, yaw_margin=0.0))
    hi = fraction * np.array([2 * BOX_X, 2 * BOX_Y[1]])  # LF - RH: x and y upper bounds
    wmax = float(np.linalg.norm(hi))  # (the x and y bounds are the larger side of each)
    shrink = (wmax + float(np.linalg.norm(LF - RH)) * math.sqrt(2)) * CHORD + 1e-4
    step = fraction * 2 * BOX_X - shrink
    assert c.final(0)[:2] == pytest.approx([LF[0] + step, LF[1]], abs=1e-5)
    assert float(c.value("theta")[0]) == pytest.approx(0.0, abs=1e-6)


def test_the_disc_family_is_the_per_triple_rows_row_for_row():
    """The hexapod's disc model is one matrix constraint over every (triple, foot, side);
    it holds the same rows in the same order as one ``P (X_q - centre) <= ρ_k - shrink`` per
    foot of each triple (the form it replaced), at random values of every variable."""
    import cvxpy as cp

    import robots
    from planner.footsteps import stance
    from planner.footsteps.builder import _set
    from planner.footsteps.reach import nominal_offset
    from planner.footsteps.structure import build_structure, project_stance
    from planner.footsteps.variables import make_variables

    robot = robots.load("hexapod")
    sc = regions_scenario("hexapod", builders.flat(), goal=(0.3, 0.0), yaw=0.4, steps=12)
    regions = sc.region_objects()
    start, sr = project_stance(robot, regions, (0.0, 0.0), 0.0, "start")
    goal, gr = project_stance(robot, regions, (0.3, 0.0), 0.4, "goal")
    st = build_structure(robot, regions, start, sr, 0.0, goal, gr, 0.4, 12, FootstepParams())
    assert st.reach_model == "disc"
    v = make_variables(st, relaxed=True)
    _set(v, st, sc.costs)
    chord = 1 - math.cos(st.params.yaw_segment / 2)
    (con,) = stance._disc_constraints(v, st, chord)
    (X,) = [x for x in con.variables() if x.name() == "trunk_xy"]
    rng = np.random.default_rng(3)
    for x in [*v.__dict__.values(), X]:
        if isinstance(x, cp.Variable):
            x.value = rng.uniform(0.0, 1.0, size=x.shape)
    S = stance.STANCE_SIDES
    ang = 2 * np.pi * np.arange(S) / S
    P = np.column_stack([np.cos(ang), np.sin(ang)])
    rho = st.disc_radius * math.cos(math.pi / stance.STAGE2_SIDES) * math.cos(math.pi / S)
    nom = float(np.max(np.linalg.norm(st.nominal_xy, axis=1)))
    shrink = nom * chord * math.sqrt(2) + 1e-4
    expected = []
    for q, (*feet, (m, _)) in enumerate(stance.compatible_triples(st)):
        m = min(m, st.M - 1)
        for a, k in feet:
            centre = v.F[a, :2] - nominal_offset(v, st, k, m)
            expected.append((P @ (X[q] - centre)).value - (float(rho[k]) - shrink))
    got = (con.args[0].value - con.args[1].value).flatten(order="F")
    assert got.shape == (len(expected) * S,)
    np.testing.assert_allclose(got, np.concatenate(expected), rtol=1e-12, atol=1e-12)
