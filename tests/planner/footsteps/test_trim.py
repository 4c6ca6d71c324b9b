"""Trimming (planner/footsteps/trim.py, thesis eq. 3.13): known answers for LittleDog.

A goal one trot cycle ahead (5 cm) with a horizon of two cycles: the first cycle walks there,
the four steps after the goal are trimmed (a reward of 1 each), and a trimmed step repeats its
leg's previous foothold. A goal at the start trims every step.
"""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.footsteps.params import FootstepParams
from terrains import builders
from tests.planner.footsteps.footstep_cases import regions_scenario, solve_chunk


def test_the_steps_after_the_goal_are_trimmed_and_stay_put():
    sc = regions_scenario("littledog", builders.flat(), goal=(0.05, 0.0), steps=8)
    c = solve_chunk(sc)
    assert c.value("t").tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    f = np.asarray(c.v.f.value)
    assert f[4:] == pytest.approx(f[:4], abs=1e-6)  # t_i ⇒ f_i = f_i-n
    goal = np.asarray(c.st.goal)
    assert np.asarray(c.v.F.value)[-4:] == pytest.approx(goal, abs=1e-3)
    assert c.value("T")[4:].sum() == 0  # a trimmed step has no phase (eq. 4.1)
    assert len(c.phases()) == 2


def test_a_goal_at_the_start_trims_every_step():
    sc = regions_scenario("littledog", builders.flat(), goal=(0.0, 0.0), steps=8)
    c = solve_chunk(sc)
    assert c.value("t").tolist() == [1] * 8
    assert np.asarray(c.v.f.value) == pytest.approx(np.vstack([c.st.start] * 2), abs=1e-6)
    # the objective is the trim reward alone: -1 per step
    assert c.outcome.objective == pytest.approx(-8.0, abs=1e-4)


@pytest.mark.slow
def test_a_turn_in_place_reaches_its_goal_yaw():
    # 1.86 rad in place: the feet reach the goal's footprint a cycle before the trunk's yaw does
    # (each cycle turns at most yaw_rate_max); the walk goes on until the trunk has turned.
    # Before 2026-12-18 it stopped 0.35 rad short: the chunk's MIQP turned the trunk in an
    # all-trimmed cycle, where the yaw is free and the plan's footsteps do not show it
    from planner.footsteps.plan import plan_footsteps

    sc = regions_scenario("littledog", builders.flat(), goal=(0.0, 0.0), yaw=1.8645, steps=None)
    robot = robots.load("littledog")
    res = plan_footsteps(sc, robot, sc.region_objects())
    assert res.status in ("optimal", "feasible"), res.message
    final = max(res.footsteps, key=lambda f: f.phase)
    assert final.yaw == pytest.approx(1.8645, abs=0.01)


def test_a_failed_resolve_without_trimming_keeps_the_chunks_own_solution(monkeypatch):
    """A chunk that trims some legs while the walk goes on is solved again without trimming,
    in the same compiled problem (Structure.key). Where that re-solve fails, the chunk keeps
    its own solution: before, the failed solve had wiped its variables and the polish
    crashed ("cannot reshape array of size 1", a 2.7 rad turn on stones in the issue-14
    study). Here every re-solve is made to fail the same way."""
    from planner.footsteps import plan as footplan
    from planner.footsteps.plan import plan_footsteps
    from planner.footsteps.solver import SolveOutcome
    from tests.planner.plan_checks import check_plan

    real = footplan._Chunk.problem
    retried = []

    class Failing:
        def __init__(self, c):
            self.c = c

        def __getattr__(self, name):
            return getattr(self.c, name)

        def solve(self, *args, **kwargs):
            retried.append(1)
            for x in self.c.problem.variables():
                x.value = None  # what a failed solve leaves behind
            return SolveOutcome("infeasible", "made to fail", "scip", None, 0.0, None)

    def problem(self, params, miqp=True):
        st, c = real(self, params, miqp)
        return (st, Failing(c)) if params.trim_reach_factor == 1e-9 and c is not None else (st, c)

    monkeypatch.setattr(footplan._Chunk, "problem", problem)
    sc = regions_scenario("littledog", builders.flat(), goal=(0.0, 0.0), yaw=1.8645, steps=None)
    robot = robots.load("littledog")
    res = plan_footsteps(sc, robot, sc.region_objects())
    assert retried, "no chunk was re-solved without trimming"
    assert res.status in ("optimal", "feasible"), res.message
    assert check_plan(res.footsteps, sc, robot, sc.region_objects()) == []


@pytest.mark.slow
def test_a_last_chunk_that_ends_at_the_goal_keeps_its_trimmed_steps(monkeypatch):
    """The re-solve without trimming is only for a chunk another chunk follows. The default
    scenario's last chunk stops one leg early at the goal while the automatic horizon has steps
    left: it ends the walk, so it is kept as its MIQP chose it (no re-solve), and the plan still
    reaches the goal and passes the stage-1 checks."""
    from planner.footsteps import plan as footplan
    from planner.scenario import Scenario
    from terrains import scenarios
    from tests.planner.plan_checks import check_plan

    events: list[str] = []
    ends, problem = footplan._Walk._ends_walk, footplan._Chunk.problem

    def spy_ends(self, c, st, here):
        out = ends(self, c, st, here)
        events.append(f"ends={out}")
        return out

    def spy_problem(self, params, miqp=True):
        if params.trim_reach_factor == 1e-9:
            events.append("resolve")
        return problem(self, params, miqp)

    monkeypatch.setattr(footplan._Walk, "_ends_walk", spy_ends)
    monkeypatch.setattr(footplan._Chunk, "problem", spy_problem)
    sc = Scenario.model_validate(scenarios.load("stepping_stones-littledog"))
    robot = robots.load(sc.robot)
    res = footplan.plan_footsteps(sc, robot, sc.region_objects())
    assert "ends=True" in events, events
    assert "resolve" not in events[events.index("ends=True") :], events
    assert res.status == "optimal", res.message
    assert res.extras["goal_error_m"] <= FootstepParams().goal_tolerance
    assert len(res.footsteps) % robot.n_legs != 0  # a leg stopped in the last cycle
    assert check_plan(res.footsteps, sc, robot, sc.region_objects()) == []
