"""Plan footsteps from a scenario: validate, build, solve (in receding-horizon chunks if
``scenario.solver.chunk_footsteps`` is set), read the solution out as contract footsteps.

Chunks (thesis §5.2: "sets of 4 n_legs footsteps concatenated"): each chunk plans up to
``chunk_footsteps`` steps from the previous chunk's final stance toward the goal and all of
its executed steps are kept; planning stops when a chunk trims steps (it reached what the
goal cost asks for), the feet are at the goal, or ``max_footsteps`` are used.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import shapely

from planner.errors import InfeasibleError, PlanningError
from planner.footsteps.builder import compiled, compiled_polish, set_parameters
from planner.footsteps.first import STALL_PROGRESS as FIRST_STALL
from planner.footsteps.first import FirstAnswer, answer_stalls, first_answer
from planner.footsteps.keepout import clipped_region, keep_out, leg_regions
from planner.footsteps.params import FootstepParams
from planner.footsteps.polish import polish
from planner.footsteps.route import Route, plan_route
from planner.footsteps.scip import SOLVER, precise_params
from planner.footsteps.solver import SolveOutcome, choose_solver
from planner.footsteps.structure import (
    Structure,
    build_structure,
    point_region_distance,
    project_stance,
    region_under,
    steps_lower_bound,
    walk_yaw_range,
)
from planner.plan import Footstep
from planner.results import FootstepResult
from planner.scenario import AUTO_BUDGET_MAX_S, Scenario
from robots.frames import rot2, wrap_angle
from robots.model import RobotModel
from terrains.region import ConvexRegion, clip_xy

Progress = Callable[[float, str], None]

#: hand each chunk's first answer to SCIP as its start solution (:mod:`.scip`)
WARM_START = True

#: pass 2's MIQP start: a chunk pass 1 did not plan gets a first answer of at most this many
#: QPs (the first stride, waiting and not), not the whole search (_Walk.first_answer)
START_TRIES = 2

#: SCIP's fast search (separation off, :func:`.scip.search_params`) gets at least this long,
#: or a quarter of the chunk's time; stopped there with an incumbent, the chunk goes on with
#: SCIP's default separation from that incumbent (:func:`_precise`). Measured 2026-12-17: chunk
#: 10 of tilted_blocks-hexapod branches (6,400 nodes) and stalls at gap 4.2e-3 after 112 s
#: without separation; with SCIP's defaults it closes in 14 s (61 nodes). The built-ins' other
#: chunks close in under 10 s, so 30 s keeps their search (and fingerprints) as it is [s]
FAST_SEARCH_S = 30.0

#: [rad] a chunk that ends farther than this from the goal yaw while still turning toward it
#: (by at least half the yaw-rate bound) does not end the walk (_Walk.run)
GOAL_YAW_CONTINUE = 0.1

#: an MIQP given less than this with a first answer to fall back on is not started [s]
#: (measured: SCIP with 0.05-0.25 s found no incumbent on a hexapod chunk)
MIN_MIQP_S = 1.0

#: pass 1 ("anytime"): a chunk whose first answer moves less than this fraction of its
#: planned way (or has none; first.STALL_PROGRESS, where the first answer's own search tries
#: shorter strides first) is solved by its MIQP instead, within at most :data:`QUICK_S`
#: -- the first plan then crosses the gaps a template gait stalls at (measured 2026-12-18: 5
#: of the 21 built-ins' first plans reached the goal; gaps-littledog's stopped at its first
#: gap, 1.66 m short). A looser gap does not do: the chunk objective is mostly the distance
#: still to go, so the stalled first answer was already within 5 % of the bound [-]
STALL_PROGRESS = FIRST_STALL
#: [s] time limit of such a chunk's MIQP in pass 1
QUICK_S = 5.0

#: a walk whose chunks this many times in a row bring the stance no nearer their target (by
#: less than the goal tolerance, and the yaw by less than half the yaw-rate bound) stops
#: there, said in the message: each chunk's MIQP is optimal for its two cycles, so the next
#: would stall the same way (measured 2026-12-18: gaps-hexapod shuffled at its second gap
#: for 23 chunks, 100 s, with its horizon raised to 342 steps it ended where it stalled)
STALL_CHUNKS = 2

#: the automatic horizon's ceiling [steps]: above the 240 a scenario may ask for, since the
#: chunks plan a long walk piece by piece (a 4.3 m stone field needs ~200 LittleDog steps)
AUTO_MAX_FOOTSTEPS = 1000

#: the automatic horizon over the route's cycles [-]: first answers stride at 0.8 of the
#: reach's stride (first.STRIDES) and slow down on way points; 1.25 left a 4.3 m stone field
#: 0.47 m short
AUTO_HORIZON_FACTOR = 1.6

#: the automatic stage-1 budget (``solver.time_limit_s`` null, :func:`auto_budget`): seconds
#: per chunk of two gait cycles for a quadruped, (n/4)² of it for a robot with n legs (the
#: chunk MIQP grows with the legs' stance triples, planner/footsteps/stance.py). Calibrated on
#: the built-ins' hand-set budgets for their 2 m-scale stone walks: LittleDog 120 s over ~13
#: chunks, go2 180 s over ~15, the hexapod 420 s over ~18 (9, 12 and 23 s a chunk). A 30 s
#: budget, the default before, left a 1.6 m hexapod zigzag over plates 1.06 m short of its
#: goal (its MIQPs reach it in 70 s) [s]
AUTO_BUDGET_CHUNK_S = 10.0
#: the automatic budget's floor [s] (its ceiling: planner.scenario.AUTO_BUDGET_MAX_S)
AUTO_BUDGET_MIN_S = 30.0

#: terrains with more regions than this plan each chunk over the regions its steps may use
#: (a window), not over all of them: every region adds binaries and rows to every step, and
#: a 186-stone field compiled for 33 s per chunk length. A window costs a compile per chunk
#: (~1 s at 25-45 regions, 8 steps, 2 cores; one of all 89 stones of a 4.3 m field took 9 s:
#: its first pass took 10 s whole, 87 s windowed), so only the largest terrains window
WINDOW_REGIONS = 120


def _noop(_f: float, _m: str) -> None:
    pass


def edge_margin(robot: RobotModel) -> float:
    """Default distance of a foothold from its region's edges [m]: the foot radius (a sphere
    centred nearer the edge rolls off it) plus 10 % of the nominal trunk height for the
    tracking error at touch-down (LittleDog 2.5 cm, hexapod 2.1 cm, go2 5.6 cm); without it
    feet slid off edges (docs/design-notes.md, "edge_margin")."""
    return float(robot.foot_radius + 0.1 * robot.nominal_height)


@dataclass
class _Chunk:
    """What one chunk's problem is built from: the stance it starts from, where it aims (the
    goal, or a route way point with trimming off, :mod:`.route`) and its length."""

    robot: RobotModel
    regions: list[ConvexRegion]
    stance: np.ndarray  # (n, 3) [m]
    stance_reg: list[int]
    yaw: float  # [rad]
    goal: np.ndarray  # (n, 3) the stance aimed at [m]
    goal_reg: list[int]
    goal_yaw: float  # [rad]
    scenario: Scenario
    N: int
    yaw_range: tuple[float, float]  # the walk's yaw grid [rad]
    final: bool = True  # aims at the scenario's goal (else a way point: no trimming)
    # the walk goes on turning toward the goal yaw (_Walk.run): the first cycle is not trimmed,
    # since an all-trimmed cycle's yaw is free in the MIQP and would turn the trunk unseen
    turning: bool = False

    def key(self) -> tuple:
        """What makes two chunks the same problem (pass 1's and pass 2's first chunk): the
        stance, its regions and yaw, the target and the length."""
        return (self.stance.tobytes(), tuple(self.stance_reg), self.yaw, self.goal.tobytes(),
                tuple(self.goal_reg), self.goal_yaw, self.N, self.final, self.turning)  # fmt: skip

    def problem(self, params: FootstepParams, miqp: bool = True):
        """The chunk's structure and its compiled MIQP with the parameters set (the first
        solve, the retry with the other region form and the re-solve without trimming share
        it). Every chunk of a walk uses the walk's yaw grid, so chunks of equal length share
        one problem. ``miqp=False``: the structure only (first answers need the polish QP)."""
        regions, stance_reg, goal_reg = self.regions, self.stance_reg, self.goal_reg
        window = None
        if len(regions) > WINDOW_REGIONS:
            # a large terrain: the chunk's problem over the regions its steps may use only
            # (the pruned candidates), indices mapped back at read-out (_read_out)
            wide = build_structure(
                self.robot, regions, self.stance, stance_reg, self.yaw, self.goal, goal_reg,
                self.goal_yaw, self.N, params, self.yaw_range,
            )  # fmt: skip
            window = sorted({r for c in wide.candidates for r in c} | set(stance_reg))
            local = {r: q for q, r in enumerate(window)}
            regions = [regions[r] for r in window]
            stance_reg = [local[r] for r in stance_reg]
            goal_reg = [local.get(r, 0) for r in goal_reg]  # unused by a chunk's problem
        st = build_structure(
            self.robot, regions, self.stance, stance_reg, self.yaw, self.goal, goal_reg,
            self.goal_yaw, self.N, params, self.yaw_range,
        )  # fmt: skip
        if window is not None:
            st.extras["window"] = window
        if not self.final:
            st.trim_from = st.N  # a way point is not where the walk ends
        elif self.turning:
            st.trim_from = max(st.trim_from, min(st.N, st.n))
        if not miqp:
            return st, None
        c = compiled(st, self.scenario.costs)
        set_parameters(c, st, self.scenario.costs)
        return st, c


def _prepare(scenario, robot, regions, params, allow_partial, report):
    """Project start and goal, inset the regions, find the trunk's route (:mod:`.route`),
    size the horizon, bound the steps needed: the walk."""
    params = params or FootstepParams()
    start, start_reg = project_stance(
        robot, regions, scenario.start.xy, scenario.start.yaw, "start"
    )
    goal, goal_reg = project_stance(robot, regions, scenario.goal.xy, scenario.goal.yaw, "goal")
    # footholds keep off the region edges (the start stance is given, so it may lie nearer)
    margin = params.edge_margin if params.edge_margin is not None else edge_margin(robot)
    solids = regions
    regions = [r.inset(margin) for r in regions]
    sy, gy = scenario.start.yaw, scenario.goal.yaw
    notes: list[str] = []
    origin = None  # per region of the plan's list, the scenario region it was cut from
    by_leg = None  # per leg its own regions
    if params.stance_keepout:  # and off where a standing shank would touch another region
        ko = keep_out(regions, solids, robot, walk_yaw_range(sy, gy, params),
                      params.keepout_margin, per_leg=params.keepout_per_leg)  # fmt: skip
        regions = ko.regions
        notes += ko.summary()
        by_leg = ko.by_leg
    if params.leg_cuts:  # the stance repair's cuts (planner/stance_repair.py)
        by_leg, skipped = _apply_leg_cuts(by_leg or [list(regions)] * robot.n_legs,
                                          params.leg_cuts)  # fmt: skip
        notes += skipped
    if by_leg is not None:  # each leg on its own cut of each region
        lr = leg_regions(by_leg)
        if len(lr.regions) > len(regions):
            regions, origin = lr.regions, lr.origin
            params = replace(params, leg_regions=lr.legs)
            start_reg = [lr.of_leg[k][r] for k, r in enumerate(start_reg)]
            goal_reg = [lr.of_leg[k][r] for k, r in enumerate(goal_reg)]
    probe = build_structure(robot, regions, start, start_reg, sy, goal, goal_reg, gy,
                            robot.n_legs, params)  # fmt: skip
    found = plan_route(probe, scenario.start.xy, sy, scenario.goal.xy, gy)
    route = found if isinstance(found, Route) else None
    if route is None:
        notes.append(found.reason + "; the chunks aim straight at the goal")
    cycles = walk_cycles(probe, route, scenario)  # the horizon's and the budget's basis
    yaw_range = walk_yaw_range(sy, gy, params)
    if route is not None:  # the yaws the route turns through, with the walk's margin
        yaw_range = (min(yaw_range[0], float(route.yaw.min()) - params.yaw_margin),
                     max(yaw_range[1], float(route.yaw.max()) + params.yaw_margin))  # fmt: skip
    N_total = scenario.max_footsteps
    auto = N_total is None
    if auto:
        N_total = auto_horizon(robot, cycles)
    full = build_structure(
        robot, regions, start, start_reg, sy, goal, goal_reg, gy, N_total, params, yaw_range,
    )  # fmt: skip
    need, why = steps_lower_bound(full, origin)
    if auto and need > N_total and N_total < AUTO_MAX_FOOTSTEPS:
        n = robot.n_legs
        N_total = min(AUTO_MAX_FOOTSTEPS, -(-need // n) * n + 2 * n)
        full = build_structure(robot, regions, start, start_reg, sy, goal, goal_reg, gy,
                               N_total, params, yaw_range)  # fmt: skip
    if need > N_total and not allow_partial:
        what = "the automatic horizon (the most allowed)" if auto else "max_footsteps"
        raise InfeasibleError(
            "footsteps",
            f"{what} = {N_total} is too small to reach the goal: at least {need} steps "
            f"are needed ({why})",
        )
    walk = _Walk(robot, regions, start, start_reg, goal, goal_reg, scenario, params,
                 _chunk_length(scenario, robot, N_total), report, N_total, route,
                 yaw_range)  # fmt: skip
    walk.notes = notes
    walk.cycles = cycles
    walk.origin = origin
    return walk, need, full


def _apply_leg_cuts(by_leg: list[list[ConvexRegion]], cuts) -> tuple[list[list[ConvexRegion]],
                                                                      list[str]]:  # fmt: skip
    """``by_leg`` with each cut ``(leg, region, n_x, n_y, c)`` applied to that leg's version
    of the region (``n · p_xy <= c``), except where it would leave less than the stance
    repair's minimum area (then the notes say so)."""
    from planner.stance_repair import MIN_AREA_FRACTION

    out = [list(b) for b in by_leg]
    notes = []
    for leg, r, nx, ny, c in cuts:
        reg = out[leg][r]
        xy = clip_xy(reg.vertices[:, :2], np.array([[nx, ny]]), np.array([c]))
        area = float(shapely.Polygon(xy).area) if len(xy) >= 3 else 0.0
        if area < MIN_AREA_FRACTION * reg.area_xy:
            notes.append(f"stance repair: region {r} left whole for leg {leg} (the cut would "
                         f"leave {area / max(reg.area_xy, 1e-12):.0%} of it)")  # fmt: skip
            continue
        out[leg][r] = clipped_region(reg, xy)
    return out, notes


def auto_horizon(robot: RobotModel, cycles: float) -> int:
    """The horizon of a scenario without ``max_footsteps`` (null: automatic) [steps]: the
    route's gait cycles (:mod:`.route`, the lattice's estimate) times
    :data:`AUTO_HORIZON_FACTOR` and two cycles spare, in whole cycles; without a route, the
    straight walk at the reach's stride.
    Planning stops at the goal, so a horizon too long costs nothing but the bound; the
    built-ins' hand-set horizons are 0.4-0.6 of this (measured 2026-12-18)."""
    n = robot.n_legs
    return int(min(AUTO_MAX_FOOTSTEPS, n * (math.ceil(AUTO_HORIZON_FACTOR * cycles) + 2)))


def walk_cycles(probe: Structure, route: Route | None, scenario: Scenario) -> float:
    """The gait cycles the walk needs by estimate: the route's (:mod:`.route`), or without
    one the straight walk at the reach's stride plus the turn at the yaw-rate bound."""
    if route is not None:
        return float(route.cycles)
    d = math.dist(scenario.start.xy, scenario.goal.xy)
    turn = abs(scenario.goal.yaw - scenario.start.yaw) / probe.params.yaw_rate_max
    return d / max(probe.max_stride, 1e-3) + turn


def auto_budget(robot: RobotModel, cycles: float, chunk: int) -> float:
    """Stage 1's wall-time budget of a scenario without ``solver.time_limit_s`` (null) [s]:
    :data:`AUTO_BUDGET_CHUNK_S` × (n/4)² per chunk of ``chunk`` steps the walk's ``cycles``
    (:func:`walk_cycles`) take, between :data:`AUTO_BUDGET_MIN_S` and
    :data:`planner.scenario.AUTO_BUDGET_MAX_S`. A budget is a limit: a walk whose chunks
    close their gaps sooner ends sooner, and the first plan comes as early as ever."""
    n = robot.n_legs
    chunks = math.ceil(max(cycles, 1.0) * n / max(chunk, n))
    per_chunk = AUTO_BUDGET_CHUNK_S * (n / 4) ** 2
    return float(min(AUTO_BUDGET_MAX_S, max(AUTO_BUDGET_MIN_S, per_chunk * chunks)))


def plan_first(
    scenario: Scenario,
    robot: RobotModel,
    regions: list[ConvexRegion],
    *,
    params: FootstepParams | None = None,
    allow_partial: bool = False,
) -> FootstepResult | None:
    """Only the first answers (pass 1 of the "anytime" strategy): the whole walk with every
    chunk's integers chosen without branching and one QP each (:mod:`.first`). None where a
    chunk has no first answer. Same arguments and errors as :func:`plan_footsteps`."""
    t0 = time.perf_counter()
    walk, need, full = _prepare(scenario, robot, regions, params, allow_partial, _noop)
    acc = walk.run(exact=False, deadline=math.inf)
    if not acc.complete:
        return None
    t = time.perf_counter() - t0
    acc.result_extras["first_solution_s"] = t
    inc = [{"t": round(t, 4), "objective": acc.objective, "gap": None}]
    return acc.result(walk, need, full, inc, t)


def precompile(scenario: Scenario, robot: RobotModel, regions: list[ConvexRegion]) -> None:
    """Compile ``scenario``'s stage-1 problems into the builder's caches: the first-answer QPs
    (by running pass 1) and the chunk MIQPs of every chunk length the walk uses. Replans that
    change only start or goal then compile nothing (app/warm.py does this in the job runner's
    fork server)."""
    from planner.footsteps.oa import SOLVER as HIGHS_SOLVER
    from planner.footsteps.solver import CANON_BACKEND

    walk, _, _ = _prepare(scenario, robot, regions, None, True, _noop)
    walk.run(exact=False, deadline=math.inf)
    N_total = walk.N_total
    for N in sorted({walk.chunk, N_total % walk.chunk} - {0}):
        spec = walk.chunk_spec(walk.start, walk.start_reg, scenario.start.yaw, N)
        _st, c = spec.problem(walk.params)
        with warnings.catch_warnings():  # cvxpy's NaN bounds of Parameter products
            warnings.simplefilter("ignore", RuntimeWarning)
            if choose_solver(scenario.solver.name) == "highs":  # its MILP, not the MIQP
                c.outer().problem.get_problem_data(HIGHS_SOLVER, canon_backend=CANON_BACKEND)
            else:
                c.problem.get_problem_data(SOLVER, canon_backend=CANON_BACKEND)  # kept in c.problem


def plan_footsteps(
    scenario: Scenario,
    robot: RobotModel,
    regions: list[ConvexRegion],
    *,
    progress: Progress | None = None,
    params: FootstepParams | None = None,
    allow_partial: bool = False,
    time_limit_s: float | None = None,
    on_first: Callable[[FootstepResult], None] | None = None,
) -> FootstepResult:
    """Plan the footholds, trunk yaw and gait phases of ``scenario`` (stage 1).

    Args:
        scenario: the planning request (start, goal, horizon, costs, solver settings).
        robot: the robot model (legs in contract order, reach, Δz_max).
        regions: ``scenario.region_objects()``.
        progress: optional callback ``(fraction, message)``.
        params: formulation knobs (defaults: :class:`FootstepParams`).
        allow_partial: plan even when ``max_footsteps`` provably cannot reach the goal (the
            plan then ends short of it); otherwise that raises :class:`InfeasibleError`.
        time_limit_s: overall budget of the stage, wall time (default
            ``scenario.solver.time_limit_s``, automatic where that is null:
            :func:`stage_budget`); when it runs out the remaining chunks keep
            their first answers ("anytime") and the plan says it was stopped.
        on_first: called with the first complete plan (strategy "anytime", pass 1) as soon
            as it exists, before the exact MIQPs run.

    Returns:
        A :class:`FootstepResult`: the initial stance first (phase 0), then the planned steps
        ordered by phase (then leg), trimmed steps left out, phases compacted to 1..K.

    Raises:
        ScenarioError: start or goal stance off every region (field ``start`` / ``goal``).
        InfeasibleError: the horizon is too short for the goal, or the MIQP is infeasible.
        SolverUnavailableError: the requested solver is not installed.
    """
    report = progress or _noop
    walk, need, full = _prepare(scenario, robot, regions, params, allow_partial, report)
    budget = stage_budget(scenario, robot, walk, time_limit_s)
    t_start = time.perf_counter()
    deadline = t_start + budget
    strategy = scenario.solver.strategy
    first: _Pass | None = None
    incumbents: list[dict] = []
    if strategy == "anytime":
        # pass 1: the whole walk from first answers (no branching), a plan in a few QPs
        t1 = time.perf_counter()
        first = walk.run(exact=False, deadline=deadline, quick=True)
        if first.complete:
            walk.first_chunks = first.chunks
            walk.first_chunk_s = (time.perf_counter() - t1) / max(first.chunks, 1)
            t = time.perf_counter() - t_start
            first.result_extras["first_solution_s"] = t
            incumbents.append({"t": round(t, 4), "objective": first.objective, "gap": None,
                               "goal_distance_m": round(first.distance, 4)})  # fmt: skip
            if on_first is not None:
                on_first(first.result(walk, need, full, incumbents, t))
    # pass 2: every chunk's MIQP (SCIP), started from the exact plan's own stances; in
    # "anytime" each chunk also has its first answer, kept where the MIQP fails or times out
    final = walk.run(exact=True, deadline=deadline, fallback=strategy == "anytime")
    t_final = time.perf_counter() - t_start
    if first is not None and first.complete and final.late_at_start:
        first.messages = first.messages + ["time limit reached before the MIQP pass: the "
                                           "first-answer plan is the plan"]  # fmt: skip
        first.limits = first.limits + ["timelimit"]
        final = first
    elif (
        first is not None
        and first.complete
        and (final.status is None or not final.complete or (first.reached and not final.reached))
    ):
        # the exact pass stopped short (a chunk failed) or ends off the goal where the first
        # answers reach it: the first plan is the better walk. (Chunk objective sums are not
        # compared: each chunk's goal cost is measured from its own end.)
        why = "ends off the goal" if final.complete else "stops short"
        # the MIQP pass's messages are about the plan not kept: said as such (a stall of that
        # pass read as the returned plan's), after the kept plan's own
        said = f" ({'; '.join(final.messages)})" if final.messages else ""
        first.messages = first.messages + [f"the first-answer plan was kept: the MIQP plan "
                                           f"{why}{said}"]  # fmt: skip
        first.limits = final.limits
        first.solve_t += final.solve_t
        final = first
    if final.status is None:  # no chunk planned (the first MIQP failed)
        raise PlanningError("footsteps", final.fatal or "stage 1 failed", final.problem)
    incumbents.append({"t": round(t_final, 4), "objective": final.objective, "gap": final.gap,
                       "goal_distance_m": round(final.distance, 4)})  # fmt: skip
    res = final.result(walk, need, full, incumbents, t_final)
    res.extras["time_limit_s"] = budget
    if first is not None and first.complete:
        res.extras["first_solution_s"] = first.result_extras["first_solution_s"]
    report(0.7, "footsteps: done")
    return res


def stage_budget(scenario: Scenario, robot: RobotModel, walk: _Walk,
                 time_limit_s: float | None = None) -> float:  # fmt: skip
    """Stage 1's wall-time budget [s]: ``time_limit_s``, else the scenario's
    ``solver.time_limit_s``, else automatic (:func:`auto_budget` over the walk's cycles)."""
    if time_limit_s is not None:
        return float(time_limit_s)
    if scenario.solver.time_limit_s is not None:
        return float(scenario.solver.time_limit_s)
    return auto_budget(robot, walk.cycles, walk.chunk)


def auto_chunk(robot: RobotModel) -> int:
    """The automatic chunk of the anytime strategy [steps]: two gait cycles."""
    return 2 * robot.n_legs


def _chunk_length(scenario: Scenario, robot: RobotModel, N_total: int) -> int:
    """Steps per chunk: ``solver.chunk_footsteps``, or automatic (null): two gait cycles, the
    chunk of the built-in scenarios (thesis §5.2 concatenates sets of 4 n_l footsteps; two
    cycles measured the better trade-off of solve time and plan quality here, BENCHMARKS.md)
    -- except for the "exact" strategy, whose null keeps one MIQP over the whole horizon."""
    n = robot.n_legs
    chunk = scenario.solver.chunk_footsteps
    if chunk is None:
        chunk = auto_chunk(robot) if scenario.solver.strategy == "anytime" else N_total
    return max(n, int(math.ceil(chunk / n)) * n)  # whole cycles, so plan order concatenates


class _Pass:
    """What one pass over the walk accumulates (chunk by chunk)."""

    def __init__(self, walk: _Walk) -> None:
        r = walk.robot
        self.stance = walk.start.copy()
        self.stance_reg = list(walk.start_reg)
        self.yaw = float(walk.scenario.start.yaw)
        self.footsteps = [
            Footstep(leg=r.legs[k].name, position=[float(x) for x in walk.start[k]],
                     yaw=self.yaw, region=int(walk.start_reg[k]), phase=0)
            for k in range(r.n_legs)
        ]  # fmt: skip
        self.used = self.phase_base = self.chunks = self.nint = 0
        self.statuses: list[str] = []
        self.gaps: list[float] = []
        self.build_t = self.solve_t = 0.0
        self.objective = 0.0  # the sum of the chunks' MIQP objectives
        self.solver = ""
        self.messages: list[str] = []
        self.chunk_log: list[dict] = []
        self.limits: list[str] = []
        self.result_extras: dict = {}
        self.late = False  # the stage's time ran out during this pass (first answers since)
        self.fallback = False  # chunks whose MIQP fails keep their first answer (pass 2)
        self.late_at_start = False  # ... before its first chunk (the MIQP pass stopped there)
        self.complete = False  # every chunk planned (the walk ends at the goal or the horizon)
        self.fatal: str | None = None
        self.problem = None
        self.goal_tolerance = walk.params.goal_tolerance
        self.distance = math.inf  # [m] largest foot distance from the goal stance

    @property
    def status(self) -> str | None:
        if not self.statuses:
            return None
        return "optimal" if all(x == "optimal" for x in self.statuses) else "feasible"

    @property
    def gap(self) -> float | None:
        return max(self.gaps) if self.gaps else None

    @property
    def reached(self) -> bool:
        return self.distance <= self.goal_tolerance

    def add(self, chosen, st: Structure, robot: RobotModel) -> tuple[int, bool]:
        """Append chunk ``st``'s steps read from ``chosen``; (executed, last cycle trimmed)."""
        n = robot.n_legs
        t_val = np.round(np.asarray(chosen.v.t.value)).astype(int)
        last_cycle_trimmed = bool(t_val[(st.M - 1) * n :].all())
        steps, new_stance, new_reg, new_yaw, executed, phases = _read_out(
            chosen, st, robot, self.phase_base
        )
        self.footsteps += steps
        self.phase_base += phases
        self.used += st.N
        # the next chunk starts from this one's final stance, quantised (0.1 µm, 1e-9 rad):
        # the solvers' last-bit noise must not reach the next MIQP, whose integer ties it
        # would break differently (measured: a second plan of flat-littledog in one process,
        # cvxpy's cached problems, swapped the trot pair of step 20)
        self.stance = np.round(new_stance, 7)
        self.stance_reg, self.yaw = new_reg, round(float(new_yaw), 9)
        return executed, last_cycle_trimmed

    def result(self, walk: _Walk, need: int, full: Structure, incumbents: list[dict],
               elapsed: float) -> FootstepResult:  # fmt: skip
        dist = self.distance
        msgs = list(walk.notes) + list(self.messages)
        if dist > walk.params.goal_tolerance:
            msgs.append(f"the final stance is {dist:.3f} m from the goal (horizon "
                        f"{walk.N_total} steps)")  # fmt: skip
        centre = float(np.linalg.norm(self.stance[:, :2].mean(axis=0)
                                      - walk.goal[:, :2].mean(axis=0)))  # fmt: skip
        dyaw = wrap_angle(self.yaw - walk.scenario.goal.yaw)
        steps = list(self.footsteps)
        if walk.origin is not None:  # per-leg region versions: the scenario's region indices
            steps = [s.model_copy(update={"region": walk.origin[s.region]}) for s in steps]
        return FootstepResult(
            status=self.status or "error",  # type: ignore[arg-type]
            message="; ".join(msgs),
            footsteps=steps,
            objective=self.objective,
            build_time_s=self.build_t,
            solve_time_s=self.solve_t,
            integer_variables=self.nint,
            solver=self.solver,
            gap=self.gap,
            extras={
                "chunks": self.chunks,
                "chunk_log": self.chunk_log,
                "goal_distance_m": dist,
                "goal_error_m": centre,
                "goal_yaw_error": abs(dyaw),
                "steps_lower_bound": need,
                "reach_model": full.reach_model,
                "final_yaw": self.yaw,
                "stopped_by": _stopped_by(self.limits),
                "strategy": walk.scenario.solver.strategy,
                "footstep_solve_s": elapsed,
                "incumbents": list(incumbents),
                "max_footsteps": walk.N_total,
                "horizon": "scenario" if walk.scenario.max_footsteps is not None else "auto",
                "route": None if walk.route is None else walk.route.summary(),
                **self.result_extras,
            },
        )


class _Walk:
    """The fixed data of one stage-1 run and the chunk loop over it (:meth:`run`)."""

    def __init__(self, robot, regions, start, start_reg, goal, goal_reg, scenario, params,
                 chunk, report, N_total, route, yaw_range) -> None:  # fmt: skip
        self.robot, self.regions = robot, regions
        self.start, self.start_reg, self.goal, self.goal_reg = start, start_reg, goal, goal_reg
        self.scenario, self.params, self.chunk, self.report = scenario, params, chunk, report
        self.N_total: int = N_total  # the horizon: max_footsteps or automatic [steps]
        self.route: Route | None = route
        self.yaw_range: tuple[float, float] = yaw_range
        self.notes: list[str] = []  # said in the plan's message (e.g. why there is no route)
        self.first_chunks = 0  # chunks of pass 1's complete plan (0: none)
        self.first_chunk_s = 0.0  # [s] pass 1's wall time per chunk
        self.cycles = 0.0  # the gait cycles the walk needs by estimate (walk_cycles)
        #: per region of ``regions``, the scenario region it was cut from (the per-leg
        #: keep-out's versions, keepout.leg_regions); None: the scenario's own order
        self.origin: list[int] | None = None
        # the first answers pass 1 found, by chunk (_Chunk.key): pass 2's chunk that starts
        # where pass 1's did (always the first) reuses its answer instead of searching again
        self.answers: dict[tuple, FirstAnswer | None] = {}

    def chunk_spec(self, stance, stance_reg, yaw: float, N: int) -> _Chunk:
        """The chunk of ``N`` steps from ``stance``: aimed at the goal where it is in sight of
        the trunk, else at the farthest route point in sight (:meth:`.route.Route.target`)."""
        sc = self.scenario
        final, goal, goal_reg, goal_yaw = True, self.goal, self.goal_reg, float(sc.goal.yaw)
        if self.route is not None:
            nominal = np.array([leg.nominal_foot_B[:2] for leg in self.robot.legs])
            base = stance[:, :2].mean(axis=0) - rot2(yaw) @ nominal.mean(axis=0)
            xy, t_yaw, final = self.route.target(base, yaw)
            if not final:
                goal, goal_reg = stance_near(self.robot, self.regions, xy, t_yaw)
                goal_yaw = t_yaw
        return _Chunk(self.robot, self.regions, stance, list(stance_reg), yaw, goal,
                      list(goal_reg), goal_yaw, sc, N, self.yaw_range, final)  # fmt: skip

    def first_answer(self, here: _Chunk, st: Structure, pp, *, search: bool):
        """Chunk ``here``'s first answer (:func:`.first.first_answer`; ``pp`` its polish
        problem, parameters set). ``search``: the whole search (shorter strides, the turned
        trunk where the answer stalls), as pass 1 needs it, kept by chunk; otherwise (pass 2's
        MIQP start and fallback) pass 1's answer where the chunk is the same, else the answer
        of at most :data:`START_TRIES` QPs (the first stride, or None): the search's QPs cost
        pass 2 as much time as its MIQPs on gaps-go2 (5.1 s of 12.8 s; 2026-12-25) and did not
        make them faster, and a chunk that falls back on its answer searches then
        (:meth:`searched`)."""
        key = here.key()
        if key in self.answers:
            return self.answers[key]
        thr = self.scenario.costs.roughness_threshold
        if not search:
            return first_answer(st, pp, thr, 0.0, max_tries=START_TRIES)
        fa = self.answers[key] = first_answer(st, pp, thr, STALL_PROGRESS)
        return fa

    def searched(self, here: _Chunk, st: Structure, fa):
        """``fa``, or where it is pass 2's unsearched answer (or None), the searched one (the
        chunk keeps its first answer: the MIQP failed or the time is up)."""
        key = here.key()
        if key in self.answers:
            return self.answers[key]
        return self.first_answer(here, st, compiled_polish(st, self.scenario.costs),
                                 search=True) or fa  # fmt: skip

    def run(self, *, exact: bool, deadline: float, fallback: bool = False,
            quick: bool = False) -> _Pass:  # fmt: skip
        """One pass over the walk: chunks of :attr:`chunk` steps, each from the previous
        chunk's final stance toward the goal. ``exact``: each chunk's MIQP (SCIP), with the
        first answer kept where it fails if ``fallback``; otherwise first answers only (the
        pass stops, incomplete, at a chunk without one) -- with ``quick``, a chunk whose first
        answer stalls (:data:`STALL_PROGRESS`) or is missing takes its MIQP instead
        (:meth:`_quick_chunk`)."""
        robot, sc, params = self.robot, self.scenario, self.params
        N_total = self.N_total
        acc = _Pass(self)
        acc.fallback = exact and fallback
        chunk = self.chunk
        turning = False  # this chunk only finishes a turn the previous one would stop in
        stalls = 0  # chunks in a row without progress toward their target
        while acc.used < N_total:
            Nc = min(chunk, N_total - acc.used)
            k = acc.chunks + 1
            here = self.chunk_spec(acc.stance, acc.stance_reg, acc.yaw, Nc)
            here.turning = turning
            yaw_before = abs(wrap_angle(acc.yaw - sc.goal.yaw))
            to_target = _gap_to(acc.stance, acc.yaw, here)
            st, c = here.problem(params, miqp=exact)
            fa, pp = None, None
            if not exact or fallback:
                pp = compiled_polish(st, sc.costs)
                fa = self.first_answer(here, st, pp, search=not exact)
            target = (
                "goal"
                if here.final
                else [round(float(x), 4) for x in (*here.goal[:, :2].mean(axis=0), here.goal_yaw)]
            )
            log: dict = {"steps": Nc, "target": target, "first": None if fa is None else {
                "objective": fa.objective, "solve_s": round(fa.solve_time_s, 4),
                "stride_m": round(fa.stride_m, 4), "tries": fa.tries}}  # fmt: skip
            # stalled: no first answer, or one that moves under STALL_PROGRESS of a way of
            # more than a few cm (near the goal the way is short and the ratio meaningless)
            stalled = fa is None or answer_stalls(fa.progress, fa.planned_m, STALL_PROGRESS, st)
            if not exact and quick and stalled:
                self.report(0.05 + 0.2 * acc.used / N_total, f"footsteps: chunk {k}'s MIQP "
                            "(its first answer stalls)")  # fmt: skip
                outcome = self._quick_chunk(acc, here, deadline, log, k, fa)
                if outcome is None:
                    return acc
                executed, trimmed = outcome
            elif not exact:
                self.report(0.05 + 0.2 * acc.used / N_total, f"footsteps: first answer, "
                            f"chunk {k}")  # fmt: skip
                if fa is None:
                    acc.fatal = f"chunk {k}: no first answer (the straight line's regions)"
                    return acc
                acc.solve_t += fa.solve_time_s
                acc.statuses.append("feasible")
                acc.objective += fa.objective
                acc.solver = "first answer (Clarabel)"
                log.update(status="feasible", chosen="first")
                acc.chunk_log.append(log)
                acc.chunks += 1
                executed, trimmed = acc.add(fa.point, st, robot)
            else:
                self.report(0.25 + 0.45 * acc.used / N_total, f"footsteps: chunk {k}, "
                            f"{Nc} steps")  # fmt: skip
                outcome = self._exact_chunk(acc, st, c, here, deadline, log, k, fa)
                if outcome is None:
                    return acc
                executed, trimmed = outcome
            acc.distance = _farthest_foot(acc.stance, self.goal)
            # stop at the goal, or when the optimiser gave up a whole cycle (it prefers
            # stopping to walking on: another chunk would face the same trade-off) -- unless
            # the chunk was still turning toward a goal yaw it could not reach: a turn in place
            # puts the feet on the goal's footprint early and then needs more cycles than one
            # chunk holds to turn the trunk (each at most yaw_rate_max), and stopping there
            # ended turns of 1.8 rad 0.35 rad short
            yaw_after = abs(wrap_angle(acc.yaw - sc.goal.yaw))
            still = (executed > 0 and yaw_after > GOAL_YAW_CONTINUE
                     and yaw_before - yaw_after >= 0.5 * params.yaw_rate_max)  # fmt: skip
            stop = acc.distance <= params.goal_tolerance or trimmed or executed == 0
            if stop and not still:
                break
            turning = stop  # the next chunk exists only to finish the turn
            moved, turned = np.subtract(to_target, _gap_to(acc.stance, acc.yaw, here))
            stuck = moved < params.goal_tolerance and turned < 0.5 * params.yaw_rate_max
            stalls = stalls + 1 if stuck and not stop else 0
            if stalls >= STALL_CHUNKS:
                x, y = acc.stance[:, :2].mean(axis=0)
                gx, gy = here.goal[:, :2].mean(axis=0)
                aim = "the goal" if here.final else "its way point"
                # the aim's pose and the trunk's yaw: a route way point the chunks cannot
                # turn to (a hexapod on narrow stones ended 0.25 rad short of 1.57 rad) reads
                # differently from a goal ahead they cannot step toward
                acc.messages.append(f"the walk stalls at ({x:.2f}, {y:.2f}) m, trunk yaw "
                                    f"{acc.yaw:.2f} rad: {stalls} chunks in a row came no "
                                    f"nearer {aim} (feet centred at ({gx:.2f}, {gy:.2f}) m, "
                                    f"yaw {here.goal_yaw:.2f} rad), so planning stops "
                                    "there")  # fmt: skip
                break
        acc.complete = True
        return acc

    def _quick_chunk(self, acc: _Pass, here, deadline, log, k, fa):
        """Pass 1's chunk ``k`` whose first answer stalls: its MIQP within :data:`QUICK_S`
        (started from the first answer, if any), as :meth:`_exact_chunk` solves it."""
        st, c = here.problem(self.params)
        log["quick"] = True
        return self._exact_chunk(acc, st, c, here, deadline, log, k, fa, cap_s=QUICK_S)

    def _ends_walk(self, c, st: Structure, here: _Chunk) -> bool:
        """Whether chunk ``c`` (solved) ends the walk as it stands: it aims at the goal and
        its final stance is within half ``goal_tolerance`` of the goal stance, its yaw within
        half :data:`GOAL_YAW_CONTINUE` of the goal yaw (:meth:`run` then stops after it,
        whatever the horizon left). Such a chunk keeps the legs its MIQP stopped early: no
        chunk follows it, so it need not be whole cycles. Without this test a walk with an
        automatic horizon re-solved its last chunk with trimming off (a hexapod turn in place of
        1.33 rad: the re-solve took 29 s of its 43 s stage 1 and ended at the same objective to
        1e-6; measured 2026-12-25)."""
        if not here.final:
            return False
        _, stance, _, yaw, _, _ = _read_out(c, st, self.robot, 0)
        # half the tolerances: the polish that follows may move the point a little (it must
        # still stop the walk)
        near = _farthest_foot(stance, self.goal) <= 0.5 * self.params.goal_tolerance
        turned = abs(wrap_angle(yaw - self.scenario.goal.yaw)) <= 0.5 * GOAL_YAW_CONTINUE
        return near and turned

    def _exact_chunk(self, acc: _Pass, st, c, here, deadline, log, k, fa, *,
                     cap_s: float | None = None):  # fmt: skip
        """Chunk ``k`` by its MIQP (then polish); the first answer where the MIQP fails.
        ``cap_s``: a time limit [s] below the chunk's share of the stage's."""
        sc, params, robot, n = self.scenario, self.params, self.robot, self.robot.n_legs
        N_total, Nc = self.N_total, st.N
        st0 = st  # the structure the first answer is of (a retry below may rebuild st)
        # share the remaining budget among the remaining chunks (twice a fair share each, so
        # a hard chunk may take longer; a chunk that times out keeps its incumbent). The
        # limit depends on the time spent, but SCIP's search does not depend on its limit
        # until it is reached (then stats.stopped_by says so)
        chunks_left = math.ceil((N_total - acc.used) / self.chunk)
        if self.first_chunks:  # pass 1 walked to the end: as many chunks as it took (an
            # automatic horizon is longer than the walk, so the horizon would over-count)
            chunks_left = min(chunks_left, max(1, self.first_chunks - acc.chunks))
        # the time the chunks after this one need for their first answers if the MIQPs stop
        # here (pass 1's chunk count and time per chunk), kept back so the stage ends near
        # its limit; without it a long walk overran by the tail's first answers (a 204-step
        # hexapod detour: 36.6 s for a 30 s limit)
        reserve = max(0, self.first_chunks - acc.chunks - 1) * self.first_chunk_s
        remaining = deadline - time.perf_counter() - reserve
        share = min(remaining, 2 * remaining / chunks_left)

        def time_up(limit: float) -> bool:  # past the stage's limit, or too little left
            return acc.late or remaining <= 0.5 or limit < MIN_MIQP_S

        if fa is None and acc.fallback and time_up(share):
            # pass 2's short answer found nothing, and the time is (nearly) up: the whole
            # search, whose answer the chunk then keeps (as it would have before the MIQP)
            fa = self.searched(here, st0, fa)
        # with a first answer to fall back on, the deadline is the stage's wall time; without
        # one, a chunk gets at least 2 s (a plan needs every chunk)
        left = max(share, 0.0 if fa else 2.0)
        if cap_s is not None:
            left = min(left, cap_s)
        t0 = time.perf_counter()
        # past the stage's limit (or too little of it left for an MIQP to find anything):
        # this and every later chunk of the pass keep their first answers
        late = fa is not None and time_up(left)
        acc.late = late
        if late and acc.chunks == 0 and self.first_chunks:
            # the MIQP pass has no time for its first chunk: it would be first answers only,
            # without pass 1's MIQP chunks (those of stalled first answers). Pass 1's plan is
            # the answer; the caller keeps it
            acc.late_at_start = True
            return None
        if late:
            out = SolveOutcome("error", "time limit reached before the MIQP",
                               choose_solver(sc.solver.name), None, 0.0,
                               None, limit="timelimit")  # fmt: skip
        else:
            start = fa.point.start_for(c.problem) if fa is not None and WARM_START else None
            fast = min(left, max(FAST_SEARCH_S, 0.25 * left))
            if choose_solver(sc.solver.name) == "highs":  # no second search to hand over to
                fast = left
            out = c.solve(sc.solver, time_limit_s=fast, start=start)
            rest = left - (time.perf_counter() - t0)
            if out.status == "feasible" and out.limit == "timelimit" and rest > 1.0:
                out, log["precise"] = _precise(c, out, rest, sc.solver)
                # where the fast search stops depends on the machine's speed, so the plan
                # does too (the fingerprints skip such plans): said in stats.stopped_by
                acc.limits.append("fast_search")
        if out.status == "error" and "no incumbent" not in out.message and out.limit is None:
            # a numerical failure of the solver: retry once with the other region form
            other = "hull" if params.region_formulation == "bigm" else "bigm"
            alt = FootstepParams(**{**params.__dict__, "region_formulation": other})
            st, c = here.problem(alt)
            out = c.solve(sc.solver, time_limit_s=left)
            if out.status != "error":
                acc.messages.append(f"chunk {k}: solver failed, solved with the "
                                    f"{other} region form")  # fmt: skip
        wall = time.perf_counter() - t0
        if not late and fa is not None and WARM_START:
            log["start"] = SOLVER.start_stored  # the first answer was SCIP's start
        acc.build_t += c.build_time_s if c.solves == 0 else 0.0
        c.solves += 1
        acc.solve_t += wall
        acc.solver = out.solver
        acc.nint = max(acc.nint, c.integer_variables)
        acc.chunks += 1
        if out.limit:
            acc.limits.append(out.limit)
        if out.solver == "highs" and c.outer_iterations is not None:  # its MILPs
            log["oa"] = c.outer_iterations
        log.update(status=out.status, limit=out.limit, solve_s=round(wall, 4),
                   build_s=round(c.build_time_s, 4), gap=out.gap,
                   integer_variables=c.integer_variables)  # fmt: skip
        acc.chunk_log.append(log)
        failed = out.status in ("infeasible", "error")
        if failed and acc.fallback:  # pass 2: the chunk keeps the searched first answer
            fa = self.searched(here, st0, fa)
        use_first = fa is not None and failed
        if use_first:
            # the MIQP failed where a feasible point exists (a time-out without incumbent,
            # a numerical failure; "infeasible" here is the solver's error, the first answer
            # proves feasibility): the first answer is the chunk
            if late:  # this and every later chunk is its first answer
                if not any("first answers from here" in m for m in acc.messages):
                    acc.messages.append(f"time limit reached before chunk {k}: first answers "
                                        "from here")  # fmt: skip
            else:
                acc.messages.append(f"chunk {k}: {out.message}; its first answer kept")
            acc.statuses.append("feasible")
            acc.objective += fa.objective
            log["chosen"] = "first"
            return acc.add(fa.point, st, robot)
        if out.status == "infeasible" and acc.chunks > 1:
            # infeasible from where the chunks before it ended: a dead end of the receding
            # horizon, not of the scenario (a 2.7 rad turn on stones: chunk 1's first answer
            # left no 8-step chunk, and the whole plan was refused). The pass stops there; pass
            # 2's chunks end elsewhere, and a plan that stops short says so
            acc.messages.append(f"chunk {k}: no footholds from where chunk {k - 1} ended "
                                "(a dead end of the receding horizon); the plan stops "
                                "there")  # fmt: skip
            acc.statuses.append("feasible")
            acc.complete = False
            return None
        if out.status == "infeasible":
            raise InfeasibleError(
                "footsteps",
                f"the footstep MIQP is infeasible (chunk {k}, {Nc} steps from "
                f"{_fmt(acc.stance.mean(axis=0))}): no footholds satisfy region, reach, Δz and "
                "side constraints together — check that the regions are within the robot's "
                f"reach (Δz_max = {robot.dz_max:.3f} m, one step moves a foot at most "
                f"{st.step_bound.max():.3f} m)",
                c.problem,
            )
        if out.status == "error":
            if acc.chunks == 1:
                acc.fatal, acc.problem = out.message, c.problem
                return None
            acc.messages.append(f"chunk {k}: {out.message}; plan stops there")
            acc.statuses.append("feasible")
            acc.complete = False
            return None
        acc.statuses.append(out.status)
        if out.gap is not None:
            acc.gaps.append(out.gap)
        if out.objective is not None:
            acc.objective += out.objective
        if out.message:
            acc.messages.append(f"chunk {k}: {out.message}")
        t_val = np.round(np.asarray(c.v.t.value)).astype(int)
        last_cycle_trimmed = bool(t_val[(st.M - 1) * n :].all())
        if (t_val.any() and not last_cycle_trimmed and acc.used + Nc < N_total
                and not self._ends_walk(c, st, here)):  # fmt: skip
            # some legs stopped but the walk goes on in another chunk: chunks must be whole
            # cycles for the plan order to concatenate, so re-solve this one without trimming
            alt = FootstepParams(**{**params.__dict__, "trim_reach_factor": 1e-9})
            # the re-solve shares this chunk's compiled problem (Structure.key), so a failed
            # one leaves its variables without values: keep them to put back (a 2.7 rad turn
            # on stones whose chunk had no trim-free solution crashed the polish here)
            kept = [(x, x.value) for x in c.problem.variables()]
            st2, c2 = here.problem(alt)
            out2 = c2.solve(sc.solver, time_limit_s=left)
            acc.solve_t += out2.solve_time_s
            if out2.status in ("optimal", "feasible"):
                c, st, out = c2, st2, out2
            else:
                for x, val in kept:
                    x.value = val
                set_parameters(c, st, sc.costs)
        chosen = c  # the point read out: the MIQP's, or its polish (integers fixed)
        polish_log = None
        if params.polish_weight > 0:
            pp = compiled_polish(st, sc.costs)
            pol = polish(pp, c.v)
            acc.solve_t += pol.solve_time_s
            shift = None if pol.shift_m is None else round(pol.shift_m, 5)
            polish_log = {"status": pol.status, "solve_s": round(pol.solve_time_s, 4),
                          "miqp_objective": out.objective, "objective": pol.objective,
                          "shift_m": shift}  # fmt: skip
            if pol.status == "optimal":
                chosen = pp
                if out.objective is not None and pol.objective is not None:
                    acc.objective += pol.objective - out.objective
            else:
                acc.messages.append(f"chunk {k}: {pol.message}; the MIQP's footholds kept")
        log["polish"] = polish_log
        log["chosen"] = "miqp"
        return acc.add(chosen, st, robot)


def _precise(c, out: SolveOutcome, rest: float, settings) -> tuple[SolveOutcome, dict]:
    """The fast search stopped at its limit with an incumbent (a chunk that branches): SCIP's
    default separation (:func:`.scip.precise_params`) from that incumbent, for the ``rest`` of
    the chunk's time; the better of the two outcomes, the variables holding its point."""
    variables = c.problem.variables()
    incumbent = {x.id: np.array(x.value) for x in variables if x.value is not None}
    again = c.solve(settings, time_limit_s=rest, scip_params=precise_params(),
                       start=incumbent)  # fmt: skip
    log = {"status": again.status, "solve_s": round(again.solve_time_s, 4), "gap": again.gap}
    # a proven optimum is the answer (within its gap of the incumbent, which it may exceed by
    # SCIP's tolerances); another stalled search only if it found a better point
    better = again.status == "optimal" or (
        again.status == "feasible"
        and again.objective is not None
        and (out.objective is None or again.objective < out.objective)
    )
    if better:
        return again, log
    for x in variables:  # the fast search's incumbent stays the chunk's point
        if x.id in incumbent:
            x.value = incumbent[x.id]
    return out, log


def stance_near(robot: RobotModel, regions: list[ConvexRegion], xy, yaw: float):
    """The nominal stance of the trunk pose ``(xy, yaw)`` with each foot on the region under
    it, or at the height of the nearest region where it is over a gap: a way point's stance,
    which only the goal cost pulls toward (its feet need not stand)."""
    feet = robot.nominal_stance_W(xy, yaw)
    idx = []
    for k in range(robot.n_legs):
        r = region_under(regions, feet[k, :2])
        if r is None:
            r = min(
                range(len(regions)), key=lambda q: point_region_distance(feet[k, :2], regions[q])
            )
        feet[k, 2] = float(regions[r].height_at(feet[k, :2]))
        idx.append(r)
    return feet, idx


def _gap_to(stance: np.ndarray, yaw: float, chunk: _Chunk) -> tuple[float, float]:
    """How far ``stance`` (its largest foot distance [m]) and ``yaw`` [rad] are from the
    stance and yaw ``chunk`` aims at."""
    return _farthest_foot(stance, chunk.goal), abs(wrap_angle(yaw - chunk.goal_yaw))


def _farthest_foot(stance: np.ndarray, goal: np.ndarray) -> float:
    """The largest horizontal distance of a foot of ``stance`` from its place in ``goal``
    (both (n, 3)) [m]."""
    return float(np.max(np.linalg.norm(stance[:, :2] - goal[:, :2], axis=1)))


def _stopped_by(limits: list[str]) -> str | None:
    """The plan's ``stats.stopped_by``: "time_limit" if a chunk hit it, else the first limit
    (``"fast_search"``: a chunk's fast search reached :data:`FAST_SEARCH_S` and SCIP's default
    search finished it; SCIP's own limit names otherwise)."""
    if not limits:
        return None
    return "time_limit" if "timelimit" in limits else limits[0]


def _fmt(p) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in p) + ")"


def _read_out(c, st: Structure, robot: RobotModel, phase_base: int):
    """The executed steps of a solved chunk as contract footsteps, and its final stance."""
    v = c.v
    n, N = st.n, st.N
    f = np.asarray(v.f.value)
    t = np.round(np.asarray(v.t.value)).astype(int)
    T = np.round(np.asarray(v.T.value)).astype(int)
    theta = np.asarray(v.theta.value)
    stance = st.start.copy()
    stance_reg = list(st.start_regions)
    rows = []
    for m in range(st.M):
        i0, i1 = m * n, min((m + 1) * n, N)
        used = sorted({int(np.argmax(T[i])) for i in range(i0, i1) if t[i] == 0})
        remap = {j: phase_base + 1 + q for q, j in enumerate(used)}
        phase_base += len(used)
        for i in range(i0, i1):
            if t[i]:
                continue
            k = i % n
            r = 0 if v.H is None else int(np.argmax(np.asarray(v.H.value)[i]))
            pos = f[i].copy()
            pos[2] = float(st.regions[r].height_at(pos[:2]))  # exact plane (solver tolerance)
            rows.append((remap[int(np.argmax(T[i]))], k, pos, float(theta[m]), r))
            stance[k] = pos
            stance_reg[k] = r
    rows.sort(key=lambda x: (x[0], x[1]))
    steps = [
        Footstep(leg=robot.legs[k].name, position=[float(x) for x in pos], yaw=yaw,
                 region=int(r), phase=int(ph))
        for ph, k, pos, yaw, r in rows
    ]  # fmt: skip
    window = st.extras.get("window")
    if window is not None:  # the chunk's regions were a window of the terrain's
        steps = [s.model_copy(update={"region": int(window[s.region])}) for s in steps]
        stance_reg = [int(window[r]) for r in stance_reg]
    executed = int(N - t.sum())
    phases = len({s.phase for s in steps})
    final_yaw = float(theta[st.M - 1]) if executed else st.start_yaw
    if not math.isfinite(final_yaw):
        final_yaw = st.start_yaw
    return steps, stance, stance_reg, final_yaw, executed, phases
