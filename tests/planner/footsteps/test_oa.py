"""planner/footsteps/oa.py: the outer approximation HiGHS solves (a MILP per iteration).

A toy with a known answer, the tangents' under-estimate (hypothesis), and HiGHS against SCIP
on a whole small walk: the same plan's objective within the two proven gaps, every stage-1
check passing."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import robots
from planner.footsteps import plan_footsteps
from planner.footsteps.oa import GRID, OuterApproximation, TangentSquares, solve
from tests.planner.footsteps.footstep_cases import flat_scenario
from tests.planner.plan_checks import check_plan


def _nearest_point_problem(points: np.ndarray, target: np.ndarray):
    """min ‖z - target‖² + 0.1 Σ b over one point z of ``points`` chosen by binaries b (one
    of them): the nearest point wins, known by enumeration."""
    b = cp.Variable(len(points), boolean=True)
    z = cp.Variable(2)
    rows = [z == points.T @ b, cp.sum(b) == 1]
    sq = TangentSquares()
    milp = sq(z - target) + 0.1 * cp.sum(b)
    exact = cp.sum_squares(z - target) + 0.1 * cp.sum(b)
    return OuterApproximation(cp.Problem(cp.Minimize(milp), rows + sq.constraints), exact, sq), z


def test_the_nearest_point_is_chosen_with_its_exact_cost_and_a_proven_gap():
    points = np.array([[0.0, 0.0], [0.31, 0.4], [0.52, 0.05], [1.3, -0.7]])
    target = np.array([0.43, 0.21])
    oa, z = _nearest_point_problem(points, target)
    out = solve(oa, time_limit_s=30.0, mip_gap=1e-6)
    costs = ((points - target) ** 2).sum(axis=1) + 0.1
    assert out.status == "optimal", out.message
    assert np.allclose(z.value, points[np.argmin(costs)], atol=1e-7)
    assert abs(out.objective - costs.min()) < 1e-9  # the exact (quadratic) cost
    assert out.bound <= costs.min() + 1e-9 and out.gap <= 1e-6
    # the grid alone under-estimates; the tangents at the first MILP's point close the gap
    assert len(oa.iterations) >= 2 and oa.iterations[0]["milp"] < costs.min() - 1e-6


def test_a_residual_that_flips_sign_is_cut_on_both_sides():
    # min x² with x forced to ±0.05 (between two grid points): the MILP may pick either sign,
    # at the same under-estimate; the tangents at ±x close the gap in one more MILP either way
    s = cp.Variable(boolean=True)
    x = cp.Variable()
    sq = TangentSquares()
    prob = cp.Problem(cp.Minimize(sq(x)), [x == 0.05 * (2 * s - 1)] + sq.constraints)
    oa = OuterApproximation(prob, cp.square(x), sq)
    out = solve(oa, time_limit_s=30.0, mip_gap=1e-6)
    assert out.status == "optimal" and abs(out.objective - 2.5e-3) < 1e-9
    assert len(oa.iterations) == 2 and oa.iterations[0]["gap"] > 1e-4


@given(st.floats(-8.0, 8.0, allow_nan=False))
def test_the_grid_under_estimates_a_square_by_at_most_five_percent(x):
    under = np.max(2 * GRID * x - GRID**2)
    assert under <= x * x + 1e-15
    assert x * x - under <= 0.05 * x * x + 1e-8


def test_an_infeasible_milp_is_infeasible():
    b = cp.Variable(boolean=True)
    x = cp.Variable()
    sq = TangentSquares()
    prob = cp.Problem(cp.Minimize(sq(x)), [x == b, x >= 2] + sq.constraints)
    out = solve(OuterApproximation(prob, cp.square(x), sq), time_limit_s=30.0, mip_gap=1e-3)
    assert out.status == "infeasible"


def test_highs_plans_the_walk_scip_plans_within_the_proven_gaps():
    robot = robots.load("littledog")
    res = {}
    for name in ("scip", "highs"):
        sc = flat_scenario("littledog", goal=(0.3, 0.0), steps=16,
                           solver={"name": name, "time_limit_s": 120.0})  # fmt: skip
        regions = sc.region_objects()
        res[name] = plan_footsteps(sc, robot, regions)
        assert res[name].status == "optimal", res[name].message
        assert res[name].solver == name
        assert check_plan(res[name].footsteps, sc, robot, regions) == []
    a, b = res["scip"], res["highs"]
    tol = (a.gap + b.gap + 1e-4) * abs(a.objective)
    assert abs(a.objective - b.objective) <= tol, (a.objective, b.objective)
    for log in b.extras["chunk_log"]:  # the MILPs' trace: bounds rise, the last closes
        its = log["oa"]
        assert its and its[-1]["gap"] <= 1e-3
        assert all(x["bound"] <= y["bound"] + 1e-9 for x, y in zip(its, its[1:]))
