"""Stage 1 (footstep and gait MIQP): known answers, gait behaviour, bad input, and every plan
checked independently of the planner by :mod:`tests.planner.plan_checks`."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.errors import InfeasibleError, ScenarioError
from planner.footsteps import FootstepParams, plan_footsteps
from planner.pipeline import plan
from tests.planner.footsteps.footstep_cases import builtin, flat_scenario
from tests.planner.plan_checks import check_plan, plan_order, swing_counts


def run(sc, **kw):
    robot = robots.load(sc.robot)
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions, **kw)
    return res, robot, regions


@pytest.mark.parametrize("robot_id", ["littledog", "hexapod"])
def test_goal_at_start_trims_every_step(robot_id):
    sc = flat_scenario(robot_id, goal=(0.0, 0.0), steps=8)
    res, robot, regions = run(sc)
    assert res.status == "optimal"
    assert len(res.footsteps) == robot.n_legs  # the initial stance only
    assert all(f.phase == 0 for f in res.footsteps)
    assert check_plan(res.footsteps, sc, robot, regions, at_goal=0.005) == []


def test_goal_one_stride_ahead_each_leg_steps_once():
    sc = flat_scenario("littledog", goal=(0.05, 0.0), steps=8)
    res, robot, regions = run(sc)
    assert res.status == "optimal"
    legs = [f.leg for f in res.footsteps[robot.n_legs :]]
    assert sorted(legs) == sorted(robot.leg_names)  # every leg once, no more
    assert check_plan(res.footsteps, sc, robot, regions, at_goal=0.02) == []
    # a diagonal pair swings together: two phases of two legs
    assert sorted(swing_counts(res.footsteps, robot).values()) == [2, 2]


def test_flat_quadruped_trots():
    sc = flat_scenario("littledog", goal=(0.3, 0.0), steps=16)
    res, robot, regions = run(sc, params=FootstepParams())
    assert res.status in ("optimal", "feasible")
    assert check_plan(res.footsteps, sc, robot, regions) == []
    diag = [{"LF", "RH"}, {"RF", "LH"}]
    phases = {}
    for f in res.footsteps[4:]:
        phases.setdefault(f.phase, set()).add(f.leg)
    # periodic: every phase but the last cycle's (which may finish leg by leg) is a pair
    body = [phases[p] for p in sorted(phases)[:-2]]
    assert len(body) >= 4 and all(legs in diag for legs in body), phases


def test_flat_hexapod_tripod():
    sc = flat_scenario("hexapod", goal=(0.15, 0.0), steps=18)
    res, robot, regions = run(sc)
    assert res.status in ("optimal", "feasible")
    assert check_plan(res.footsteps, sc, robot, regions) == []
    tripods = [{"L1", "R2", "L3"}, {"R1", "L2", "R3"}]
    phases = {}
    for f in res.footsteps[6:]:
        phases.setdefault(f.phase, set()).add(f.leg)
    body = [phases[p] for p in sorted(phases)[:-2]]
    assert len(body) >= 2 and all(legs in tripods for legs in body), phases


def test_turning_keeps_feet_uncrossed_and_reaches_yaw():
    sc = flat_scenario("littledog", goal=(0.0, 0.0), yaw=0.6, steps=24)
    res, robot, regions = run(sc)
    assert check_plan(res.footsteps, sc, robot, regions, at_goal=0.03) == []
    assert abs(res.footsteps[-1].yaw - 0.6) < 0.05


def test_formulations_agree_on_a_small_stones_problem():
    """Hull vs big-M regions and shared vs separate yaw binaries: same optimum."""
    sc = builtin("stepping_stones-littledog", steps=8)
    values = []
    for p in (
        FootstepParams(),
        FootstepParams(region_formulation="bigm"),
        FootstepParams(yaw_formulation="separate"),
    ):
        res, robot, regions = run(sc, params=p, allow_partial=True)
        assert res.status == "optimal"
        assert check_plan(res.footsteps, sc, robot, regions) == []
        values.append(res.objective)
    assert np.allclose(values, values[0], rtol=2e-3), values


def test_rough_terrain_keeps_more_legs_in_support_where_height_changes():
    """§5.3.2: swing legs per phase are fewer in phases with a height change (> γ_z)."""
    sc = builtin("rough-littledog", steps=40)
    sc.start.xy = [0.25, 0.0]
    res, robot, regions = run(sc, allow_partial=True)
    assert check_plan(res.footsteps, sc, robot, regions) == []
    rough, flat = _swings_by_roughness(res.footsteps, robot, sc.costs.roughness_threshold)
    assert rough and flat
    assert np.mean(rough) < np.mean(flat), (rough, flat)


def _swings_by_roughness(footsteps, robot, gamma):
    """Per phase, the number of swinging legs, split by whether a swing changes height by
    more than γ_z relative to the contact centre of its leg's previous stance (thesis
    §4.2.1: Δz_i = f_i,z - p_i-n,z), computed here from the footsteps alone."""
    n = robot.n_legs
    names = list(robot.leg_names)
    F, N, _, _ = plan_order(footsteps, robot)
    C = np.array([F[i : i + n].mean(axis=0) for i in range(N + 1)])
    count = {k: 0 for k in range(n)}
    rough_of = {}
    for f in footsteps[n:]:  # per leg, the j-th step in phase order is plan step k + j n
        k = names.index(f.leg)
        i = k + count[k] * n
        count[k] += 1
        rough_of[id(f)] = abs(F[n + i, 2] - C[max(i - n, 0), 2]) > gamma
    phases: dict[int, list] = {}
    for f in footsteps[n:]:
        phases.setdefault(f.phase, []).append(rough_of[id(f)])
    rough = [len(v) for v in phases.values() if any(v)]
    flat = [len(v) for v in phases.values() if not any(v)]
    return rough, flat


# --- bad input ---------------------------------------------------------------------------
def test_start_off_every_region_names_start():
    sc = flat_scenario("littledog", steps=4)
    sc.start.xy = [10.0, 0.0]
    with pytest.raises(ScenarioError) as e:
        run(sc)
    assert e.value.field == "start"


def test_goal_off_every_region_names_goal():
    sc = flat_scenario("littledog", goal=(20.0, 0.0), steps=4)
    with pytest.raises(ScenarioError) as e:
        run(sc)
    assert e.value.field == "goal"


def test_horizon_too_short_is_infeasible_with_reason():
    sc = flat_scenario("littledog", goal=(2.0, 0.0), steps=8)
    with pytest.raises(InfeasibleError) as e:
        run(sc)
    assert "max_footsteps = 8 is too small" in e.value.reason
    doc = plan(sc, motion=False)
    assert doc.status == "infeasible" and "max_footsteps" in doc.message


def test_unreachable_goal_region_is_infeasible():
    sc = flat_scenario(
        "littledog", goal=(2.0, 0.0), steps=200,
        regions=[
            {"vertices": [[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]]},
            {"vertices": [[1.5, -0.5, 0], [2.5, -0.5, 0], [2.5, 0.5, 0], [1.5, 0.5, 0]]},
        ],
    )  # fmt: skip
    with pytest.raises(InfeasibleError) as e:
        run(sc)
    assert "cannot be reached" in e.value.reason
    # the blocking region is named, with where the gap is (LF's side of the walk, y = 6 cm;
    # both regions inset by 2.5 cm)
    assert "of region 0 toward the goal" in e.value.reason
    assert "region 0 (its edge at x = 0.48 m, y = 0.06 m)" in e.value.reason, e.value.reason
    assert "1.050 m from the goal region (at x = 1.52 m, y = 0.06 m)" in e.value.reason


# --- structure: geometry used for pruning ------------------------------------------------
def _sq(x0, x1, y0, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


@pytest.mark.parametrize(
    ("a", "b", "d"),
    [
        (_sq(-0.5, 0.5, -0.5, 0.5), _sq(1.5, 2.5, -0.5, 0.5), 1.0),  # collinear edges, apart
        (_sq(0, 1, 0, 1), _sq(0.5, 2, 0.5, 2), 0.0),  # overlapping
        (_sq(0, 1, 0, 1), _sq(1, 2, 0, 1), 0.0),  # touching along an edge
        (_sq(0, 1, 0, 1), _sq(1.1, 2, 2, 3), float(np.hypot(0.1, 1.0))),  # corner to corner
    ],
)
def test_polygon_distance(a, b, d):
    from planner.footsteps.structure import polygon_distance

    assert polygon_distance(a, b) == pytest.approx(d, abs=1e-9)
    assert polygon_distance(b, a) == pytest.approx(d, abs=1e-9)


def test_pruning_keeps_first_steps_near_the_start():
    from planner.footsteps.structure import build_structure, project_stance

    sc = builtin("stepping_stones-littledog")
    robot = robots.load(sc.robot)
    regions = sc.region_objects()
    start, sr = project_stance(robot, regions, sc.start.xy, sc.start.yaw, "start")
    goal, gr = project_stance(robot, regions, sc.goal.xy, sc.goal.yaw, "goal")
    st = build_structure(robot, regions, start, sr, 0.0, goal, gr, sc.goal.yaw, 24,
                         FootstepParams())  # fmt: skip
    goal_pad = len(regions) - 1
    assert all(goal_pad not in st.candidates[i] for i in range(robot.n_legs))  # 1st cycle
    # every candidate of a step lies within its own-step count of step bounds of the start
    for i, cand in enumerate(st.candidates):
        j = i // robot.n_legs + 1
        for r in cand:
            V = regions[r].vertices[:, :2]
            assert np.min(np.linalg.norm(V - start[i % 4, :2], axis=1)) <= (
                j * st.step_bound[0] + np.ptp(V, axis=0).sum()
            )


def test_trot_stances_have_a_trunk_position_only_with_the_stance_family():
    """The defect the stance family fixes: with reach in plan order only, the trot's
    phase-wise stances of flat-littledog leave no trunk position reaching every foot (the
    independent LP check catches it); with the family, every phase's stance has one."""
    sc = builtin("flat-littledog", steps=16)
    old = FootstepParams(stance_compatibility=False, plan_order_reach=True)
    res, robot, regions = run(sc, params=old, allow_partial=True)
    bad = check_plan(res.footsteps, sc, robot, regions)
    assert any("no trunk position" in b for b in bad), bad
    res, robot, regions = run(sc, allow_partial=True)
    assert check_plan(res.footsteps, sc, robot, regions) == []
    assert max(abs(f.yaw) for f in res.footsteps) < 0.05  # a straight walk stays straight


@pytest.mark.slow
def test_a_walk_that_stalls_stops_and_says_where():
    """gaps-hexapod: the hexapod cannot get past the second pad in two-cycle chunks (each
    chunk's MIQP is optimal standing still there). The walk stops after two such chunks with
    the place named, instead of spending its whole horizon (23 chunks, ~100 s) on the spot."""
    from planner.footsteps.plan import STALL_CHUNKS
    from planner.scenario import Scenario
    from terrains import scenarios

    sc = Scenario.model_validate(scenarios.load("gaps-hexapod"))
    robot = robots.load("hexapod")
    regions = sc.region_objects()
    res = plan_footsteps(sc, robot, regions)
    assert "the walk stalls at (" in res.message and "planning stops there" in res.message
    # it names what it was aiming at, and the trunk's yaw where it stopped
    assert "no nearer the goal (feet centred at (2.00, 0.00) m, yaw 0.00 rad)" in res.message
    assert ", trunk yaw " in res.message
    log = res.extras["chunk_log"]
    assert len(log) * res.extras["chunk_log"][0]["steps"] < res.extras["max_footsteps"]
    # the last STALL_CHUNKS chunks brought the final stance no nearer: the plan ends there
    assert len(log) >= STALL_CHUNKS + 1
    assert check_plan(res.footsteps, sc, robot, regions) == []


def test_a_dead_end_after_the_first_chunk_stops_the_plan_short_not_refuses_it(monkeypatch):
    """A chunk after the first that has no solution from where the chunks before it ended is a
    dead end of the receding horizon, not a proof that the scenario is infeasible: the plan
    stops there, says so, and what it planned is a valid plan (before, the whole plan was
    refused as infeasible: a 2.7 rad turn on stones in the issue-14 study). The first chunk's
    infeasibility is still the scenario's."""
    from planner.footsteps import builder
    from planner.footsteps.solver import SolveOutcome

    real = builder.Compiled.solve
    calls = []

    def solve(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            return real(self, *args, **kwargs)
        for x in self.problem.variables():
            x.value = None
        return SolveOutcome("infeasible", "made infeasible", "scip", None, 0.0, None)

    monkeypatch.setattr(builder.Compiled, "solve", solve)
    sc = flat_scenario("littledog", goal=(0.6, 0.0), steps=None)
    sc = sc.model_copy(update={"solver": sc.solver.model_copy(
        update={"strategy": "exact", "chunk_footsteps": 8})})  # fmt: skip
    robot = robots.load("littledog")
    res = plan_footsteps(sc, robot, sc.region_objects())
    assert "chunk 2: no footholds from where chunk 1 ended" in res.message
    assert res.status == "feasible" and res.extras["chunks"] == 2
    assert 0 < len(res.footsteps) - robot.n_legs <= 8
    assert check_plan(res.footsteps, sc, robot, sc.region_objects()) == []
    calls.clear()
    calls.append(1)  # now the first chunk is infeasible too: the scenario's problem
    with pytest.raises(InfeasibleError, match="chunk 1"):
        plan_footsteps(sc, robot, sc.region_objects())


def test_a_chunk_whose_miqp_fails_keeps_the_searched_first_answer(monkeypatch):
    """Pass 2 starts each MIQP from a first answer of at most START_TRIES QPs, not the whole
    search of pass 1 (or pass 1's own answer where the chunk is pass 1's: chunk 1); a chunk
    whose MIQP then fails runs the search and keeps that answer, and the plan is valid."""
    from planner.footsteps import builder
    from planner.footsteps import plan as footplan
    from planner.footsteps.solver import SolveOutcome

    calls = []  # (max_tries, tries of the answer)
    real_first, real_solve = footplan.first_answer, builder.Compiled.solve

    def first_answer(st, pp, thr, stall=0.5, max_tries=None):
        fa = real_first(st, pp, thr, stall, max_tries=max_tries)
        calls.append((max_tries, None if fa is None else fa.tries))
        return fa

    solves = []

    def solve(self, *args, **kwargs):
        solves.append(1)
        if len(solves) == 1:  # chunk 1's MIQP: pass 2 now walks apart from pass 1
            return real_solve(self, *args, **kwargs)
        for x in self.problem.variables():
            x.value = None
        return SolveOutcome("error", "no incumbent (made up)", "scip", None, 0.0, None,
                            limit="timelimit")  # fmt: skip

    real_run = footplan._Walk.run

    def run(self, *, exact, **kw):
        if exact:  # pass 2's chunks as if pass 1 had planned none of them (on flat ground the
            # MIQP's integers are the first answer's, so its chunks are pass 1's)
            self.answers.clear()
        return real_run(self, exact=exact, **kw)

    sc = flat_scenario("littledog", goal=(0.6, 0.0), steps=None)
    robot = robots.load("littledog")
    regions = sc.region_objects()
    monkeypatch.setattr(footplan, "first_answer", first_answer)
    monkeypatch.setattr(builder.Compiled, "solve", solve)
    monkeypatch.setattr(footplan._Walk, "run", run)
    res = plan_footsteps(sc, robot, regions)
    assert len(solves) >= 2 and "chunk 2: no incumbent (made up); its first answer kept" in (
        res.message
    )
    starts = [i for i, (m, _) in enumerate(calls) if m is not None]
    assert starts, "pass 2 searched instead of taking a short first answer"
    assert all(calls[i][1] is None or calls[i][1] <= footplan.START_TRIES for i in starts)
    # chunk 1's MIQP solved; every later one failed: its short answer is followed by the
    # search's (max_tries None)
    assert len(starts) >= 2
    assert all(i + 1 < len(calls) and calls[i + 1][0] is None for i in starts[1:])
    assert res.extras["chunk_log"][1]["chosen"] == "first"
    assert check_plan(res.footsteps, sc, robot, regions) == []
