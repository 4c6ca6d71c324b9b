"""The anytime stage 1 (planner/footsteps/first.py and the two passes of plan.py): the first
answers are real plans (every stage-1 check the MIQP's plans pass), the default strategy plans
a scenario without solver settings as well as the built-in, the time limit stops the exact
pass with the first plan kept and said so."""

from __future__ import annotations

import copy
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

import robots
from planner.footsteps import FootstepParams, plan_footsteps
from planner.footsteps.builder import compiled_polish
from planner.footsteps.first import choose, first_answer, gait_groups
from planner.footsteps.plan import AUTO_BUDGET_MIN_S, auto_budget, edge_margin, plan_first
from planner.footsteps.structure import build_structure, neighbour_pairs, project_stance
from planner.scenario import AUTO_BUDGET_MAX_S, Scenario
from terrains import builders, scenarios
from tests.planner.footsteps.footstep_cases import builtin, flat_scenario
from tests.planner.plan_checks import check_plan

SCENES = ("flat", "turn_90", "stepping_stones", "tilted_blocks", "rough", "stairs", "gaps")


@pytest.mark.parametrize(
    "name",
    [f"{s}-littledog" for s in SCENES]
    + ["flat-hexapod", "stepping_stones-hexapod", "turn_90-go2", "stepping_stones-go2"],
)
def test_first_answer_passes_the_stage1_checks(name):
    robot_id = name.split("-")[-1]
    steps = {"littledog": 16, "go2": 16, "hexapod": 24}[robot_id]
    sc = builtin(name, steps=steps)
    robot = robots.load(robot_id)
    regions = sc.region_objects()
    res = plan_first(sc, robot, regions, allow_partial=True)
    assert res is not None, f"{name}: no first answer"
    assert res.status == "feasible" and res.gap is None  # nothing is proven about it
    assert len(res.footsteps) > robot.n_legs
    assert check_plan(res.footsteps, sc, robot, regions) == []
    assert all(c["chosen"] == "first" for c in res.extras["chunk_log"])


def test_gait_template_is_a_trot_and_a_tripod():
    for robot_id, size in (("littledog", 2), ("hexapod", 3)):
        robot = robots.load(robot_id)
        sc = flat_scenario(robot_id, goal=(0.3, 0.0))
        regions = sc.region_objects()
        start, sr = project_stance(robot, regions, (0.0, 0.0), 0.0, "start")
        goal, gr = project_stance(robot, regions, (0.3, 0.0), 0.0, "goal")
        st = build_structure(robot, regions, start, sr, 0.0, goal, gr, 0.0, robot.n_legs,
                             FootstepParams())  # fmt: skip
        groups = gait_groups(st)
        assert sorted(k for g in groups for k in g) == list(range(robot.n_legs))
        assert [len(g) for g in groups] == [size, size]
        pairs = set(neighbour_pairs(robot))
        for g in groups:  # no two neighbours swing together
            assert not any((min(a, b), max(a, b)) in pairs for a in g for b in g if a != b)


def test_rough_cycles_are_crawled():
    """The thesis' terrain rule: a cycle with a step up a stair lifts one leg at a time."""
    sc = builtin("stairs-littledog", steps=16)
    robot = robots.load("littledog")
    regions = [r.inset(edge_margin(robot)) for r in sc.region_objects()]
    start, sr = project_stance(robot, regions, sc.start.xy, 0.0, "start")
    goal, gr = project_stance(robot, regions, sc.goal.xy, 0.0, "goal")
    st = build_structure(robot, regions, start, sr, 0.0, goal, gr, 0.0, 40, FootstepParams())
    vals = choose(st, 0.8 * st.max_stride, sc.costs.roughness_threshold)
    n = robot.n_legs
    rough = [m for m in range(st.M) if (vals["dz_up"][m * n : (m + 1) * n]).any()]
    assert rough, "the stairs have rough steps"
    for m in rough:
        blk = vals["T"][m * n : (m + 1) * n]
        assert blk.sum(axis=0).max() <= 1  # one leg per phase
    flat_cycles = [m for m in range(st.M) if m not in rough and not vals["t"][m * n :].any()]
    assert any(vals["T"][m * n : (m + 1) * n].sum(axis=0).max() == 2 for m in flat_cycles)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=hs.integers(0, 10_000))
def test_first_answer_on_random_stepping_stones(seed):
    """Randomised stone heights (the builder's seed): the first answer exists and passes the
    checks."""
    doc = copy.deepcopy(scenarios.load("stepping_stones-littledog"))
    doc["regions"] = builders.stepping_stones(seed=seed)
    doc["max_footsteps"] = 16
    sc = Scenario.model_validate(doc)
    robot = robots.load("littledog")
    regions = sc.region_objects()
    res = plan_first(sc, robot, regions, allow_partial=True)
    assert res is not None
    assert check_plan(res.footsteps, sc, robot, regions) == []


def test_a_turn_in_place_has_first_answers():
    """A turn in place is at the goal's position from its first cycle; the first answer
    trims only after the reference yaw is the goal's, so every chunk has one (before, the
    first two chunks of a 1.86 rad turn had none and pass 1 waited for their MIQPs) and the
    walk ends at the goal yaw, within the checks."""
    robot_id = "littledog"
    sc = flat_scenario(robot_id, yaw=1.8645, steps=None)
    sc = sc.model_copy(update={"solver": sc.solver.model_copy(update={"chunk_footsteps": 8})})
    robot = robots.load(robot_id)
    regions = sc.region_objects()
    res = plan_first(sc, robot, regions)
    assert res is not None, "a chunk of the turn has no first answer"
    assert all(c["chosen"] == "first" for c in res.extras["chunk_log"])
    assert res.extras["goal_yaw_error"] < 0.02
    assert check_plan(res.footsteps, sc, robot, regions) == []


def _stone_field(seed: int) -> Scenario:
    """A LittleDog field of 9 cm stones 13 cm apart (4 cm gaps, raised 0-3 cm, jittered 1 cm)
    between two slabs, the goal diagonally across it and turned 0.4 rad."""

    def rect(x0, x1, y0, y1, z=0.0):
        return {"vertices": [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]]}

    rng = np.random.default_rng(seed)
    regions = [rect(-0.35, 0.25, -0.3, 0.3)]
    for i in range(6):
        for j in range(-3, 5):
            dx, dy, z = rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(0, 0.03)
            x, y = 0.32 + 0.13 * i + dx, 0.13 * j + dy
            regions.append(rect(x, x + 0.09, y, y + 0.09, z))
    regions.append(rect(1.12, 1.7, -0.2, 0.8))
    return Scenario.model_validate({
        "robot": "littledog", "friction": 0.6, "regions": regions,
        "start": {"xy": [0.0, 0.0], "yaw": 0.0}, "goal": {"xy": [1.35, 0.35], "yaw": 0.4},
    })  # fmt: skip


@pytest.mark.parametrize("seed", [3, 5])
def test_a_stalling_first_answer_searches_on(seed, monkeypatch):
    """On stones as wide as the gaps, the template's 0.8 stride puts the feet's nominal places
    in gaps, so each foot waits on its stone and the chunk hardly moves. The first answer then
    tries the shorter strides and the turned trunk (first.STALL_PROGRESS, YAW_OFFSET): on
    every chunk of pass 1 it is at least as good as the search that stops at the first stride
    with an answer (``stall=0``), and on some chunk that search stalls where this one walks."""
    import planner.footsteps.first as first_mod
    import planner.footsteps.plan as plan_mod

    budget = first_mod.EXTRA_ROWS
    sc = _stone_field(seed)
    robot = robots.load("littledog")
    regions = sc.region_objects()
    chunks = []
    real = plan_mod.first_answer

    def spy(st, pp, threshold, stall):
        chunks.append(st)
        return real(st, pp, threshold, stall)

    monkeypatch.setattr(plan_mod, "first_answer", spy)
    res = plan_first(sc, robot, regions)
    assert res is not None, "a chunk has no first answer"
    assert check_plan(res.footsteps, sc, robot, regions) == []
    rescued = 0
    for st in chunks:
        pp = compiled_polish(st, sc.costs)
        plain = first_answer(st, pp, sc.costs.roughness_threshold, stall=0.0)
        searched = first_answer(st, pp, sc.costs.roughness_threshold)
        assert plain is not None and searched is not None
        assert searched.objective <= plain.objective + 1e-9
        if plain.progress < 0.5 and searched.progress >= 0.5:
            assert searched.objective < plain.objective
            rescued += 1
            # the search past the first feasible answer (or, with none at the reference yaw,
            # the turned trunk's) is bounded by its work budget: with none, it stops there
            monkeypatch.setattr(first_mod, "EXTRA_ROWS", 0)
            capped = first_answer(st, pp, sc.costs.roughness_threshold)
            monkeypatch.setattr(first_mod, "EXTRA_ROWS", budget)
            if capped is not None:
                assert capped.tries < searched.tries
                assert capped.objective >= searched.objective - 1e-9
    assert rescued, "no chunk of this field stalls at the template's stride: no known answer"


def test_first_answer_is_a_feasible_point_of_the_miqp():
    """Its objective is what the MIQP's objective says at that point, and it is no better
    than the MIQP's optimum (the MIQP is exact)."""
    sc = flat_scenario("littledog", goal=(0.4, 0.0), steps=8)
    robot = robots.load("littledog")
    regions = [r.inset(edge_margin(robot)) for r in sc.region_objects()]
    start, sr = project_stance(robot, regions, (0.0, 0.0), 0.0, "start")
    goal, gr = project_stance(robot, regions, (0.4, 0.0), 0.0, "goal")
    st = build_structure(robot, regions, start, sr, 0.0, goal, gr, 0.0, 8, FootstepParams())
    pp = compiled_polish(st, sc.costs)
    fa = first_answer(st, pp, sc.costs.roughness_threshold)
    assert fa is not None
    assert fa.objective == pytest.approx(float(pp.objective.value))
    exact = plan_footsteps(
        sc.model_copy(update={"solver": sc.solver.model_copy(update={"strategy": "exact"})}),
        robot, sc.region_objects(),
    )  # fmt: skip
    assert exact.objective is not None
    assert exact.objective <= fa.objective * (1 + 1e-3)


def test_scenario_without_solver_settings_plans_like_the_builtin():
    """flat-littledog with its solver block removed: automatic chunks, anytime, at the goal."""
    doc = copy.deepcopy(scenarios.load("flat-littledog"))
    del doc["solver"]
    sc = Scenario.model_validate(doc)
    robot = robots.load("littledog")
    regions = sc.region_objects()
    firsts = []
    res = plan_footsteps(sc, robot, regions, on_first=firsts.append)
    assert res.status == "optimal"
    assert res.extras["goal_distance_m"] <= FootstepParams().goal_tolerance
    assert res.extras["chunks"] >= 2  # chunked automatically, not one 24-step MIQP
    assert len(firsts) == 1 and firsts[0].extras["first_solution_s"] is not None
    assert check_plan(firsts[0].footsteps, sc, robot, regions) == []
    inc = res.extras["incumbents"]
    assert [i["gap"] is None for i in inc] == [True, False]
    assert inc[0]["t"] <= inc[1]["t"]
    assert res.extras["strategy"] == "anytime"
    assert np.isfinite(res.extras["goal_error_m"]) and res.extras["goal_yaw_error"] < 1e-6
    assert check_plan(res.footsteps, sc, robot, regions) == []
    # the budget was the automatic one (time_limit_s null), sized from the route
    assert sc.solver.time_limit_s is None
    route = res.extras["route"]
    assert route is not None
    expect = auto_budget(robot, route["cycles"], 2 * robot.n_legs)
    assert res.extras["time_limit_s"] == pytest.approx(expect)


def test_automatic_budget_grows_with_the_walk_and_the_legs():
    """Known answers: 10 s a two-cycle chunk for four legs, (6/4)² of it for six, between the
    30 s floor and the ceiling; a hexapod's 36-cycle walk gets about the built-in's 420 s."""
    dog, hexapod = robots.load("littledog"), robots.load("hexapod")
    assert auto_budget(dog, 2.0, 8) == AUTO_BUDGET_MIN_S  # one chunk: the floor
    assert auto_budget(dog, 26.0, 8) == pytest.approx(130.0)  # 13 chunks x 10 s
    assert auto_budget(hexapod, 36.0, 12) == pytest.approx(18 * 22.5)
    assert auto_budget(hexapod, 1e4, 12) == AUTO_BUDGET_MAX_S
    assert auto_budget(dog, 27.0, 8) > auto_budget(dog, 26.0, 8)


@pytest.mark.slow
def test_first_plan_crosses_the_gaps_its_first_answers_stall_at():
    """gaps-littledog: the template's first answers stop at the first gap (1.66 m short);
    pass 1 hands such chunks to their MIQP, so the first plan already ends at the goal and
    passes every stage-1 check, and the chunks it took from the first answers stay theirs."""
    sc = Scenario.model_validate(scenarios.load("gaps-littledog"))
    robot = robots.load("littledog")
    regions = sc.region_objects()
    only_first = plan_first(sc, robot, regions, allow_partial=True)
    assert only_first is None or only_first.extras["goal_distance_m"] > 0.5  # the stall
    firsts = []
    res = plan_footsteps(sc, robot, regions, on_first=firsts.append)
    (first,) = firsts
    assert first.extras["goal_distance_m"] <= FootstepParams().goal_tolerance
    assert check_plan(first.footsteps, sc, robot, regions) == []
    log = first.extras["chunk_log"]
    quick = [c for c in log if c.get("quick")]
    assert quick and all(c["chosen"] in ("miqp", "first") for c in quick)
    assert any(c["chosen"] == "first" and not c.get("quick") for c in log)
    assert res.extras["goal_distance_m"] <= FootstepParams().goal_tolerance


def test_time_limit_keeps_the_first_plan_and_says_so():
    """A 0.1 s budget on the 84-step stone walk: the MIQP pass has no time for its first
    chunk, so pass 1's plan (first answers) is returned as it was drawn, complete, marked
    feasible and stopped by the time limit (said once in the message)."""
    sc = builtin("stepping_stones-littledog")
    robot = robots.load("littledog")
    regions = sc.region_objects()
    firsts = []
    res = plan_footsteps(sc, robot, regions, time_limit_s=0.1, on_first=firsts.append)
    assert res.status == "feasible"
    assert res.extras["stopped_by"] == "time_limit"
    assert res.message.count("time limit reached before the MIQP pass") == 1
    assert all(c["chosen"] == "first" for c in res.extras["chunk_log"])
    assert check_plan(res.footsteps, sc, robot, regions) == []
    (first,) = firsts  # the plan returned is the one drawn first
    assert [f.position for f in res.footsteps] == [f.position for f in first.footsteps]


def test_a_late_miqp_pass_keeps_pass_1s_miqp_chunks(monkeypatch):
    """gaps-littledog's first answers stall at its first gap, so pass 1 solves that chunk by
    its MIQP. Made to use up the stage's time there (the quick chunk then waits for the
    deadline), pass 1 ends on first answers and the MIQP pass has no time for its first chunk:
    pass 1's plan is returned with its MIQP chunk (a pass 2 of first answers alone would
    redo that chunk as its stalled first answer)."""
    from planner.footsteps import plan as P

    quick = P._Walk._quick_chunk

    def slow_quick(self, acc, here, deadline, log, k, fa):
        out = quick(self, acc, here, deadline, log, k, fa)
        time.sleep(max(0.0, deadline - time.perf_counter()))
        return out

    monkeypatch.setattr(P._Walk, "_quick_chunk", slow_quick)
    sc = builtin("gaps-littledog")
    robot = robots.load("littledog")
    regions = sc.region_objects()
    firsts = []
    res = plan_footsteps(sc, robot, regions, time_limit_s=12.0, on_first=firsts.append)
    log = res.extras["chunk_log"]
    assert any(c.get("quick") and c["chosen"] == "miqp" for c in log), log
    assert "time limit reached before the MIQP pass" in res.message
    (first,) = firsts
    assert [f.position for f in res.footsteps] == [f.position for f in first.footsteps]
    assert check_plan(res.footsteps, sc, robot, regions) == []


def test_exact_strategy_without_chunks_is_one_miqp():
    sc = flat_scenario("littledog", goal=(0.3, 0.0), steps=8)
    sc = sc.model_copy(update={"solver": sc.solver.model_copy(update={"strategy": "exact"})})
    res = plan_footsteps(sc, robots.load("littledog"), sc.region_objects())
    assert res.extras["chunks"] == 1 and res.extras["strategy"] == "exact"
    assert "first_solution_s" not in res.extras
