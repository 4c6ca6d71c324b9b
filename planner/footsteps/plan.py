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
from collections.abc import Callable

import numpy as np

from planner.errors import InfeasibleError, PlanningError
from planner.footsteps.builder import compiled, compiled_polish, set_parameters
from planner.footsteps.params import FootstepParams
from planner.footsteps.polish import polish
from planner.footsteps.solver import solve
from planner.footsteps.structure import (
    Structure,
    build_structure,
    project_stance,
    steps_lower_bound,
    walk_yaw_range,
)
from planner.plan import Footstep
from planner.results import FootstepResult
from planner.scenario import Scenario
from robots.model import RobotModel
from terrains.region import ConvexRegion

Progress = Callable[[float, str], None]


def _noop(_f: float, _m: str) -> None:
    pass


def edge_margin(robot: RobotModel) -> float:
    """Default distance of a foothold from its region's edges [m]: the foot radius (a sphere
    centred nearer the edge rolls off it) plus 10 % of the nominal trunk height for the
    tracking error at touch-down (LittleDog 2.5 cm, hexapod 2.1 cm, go2 5.6 cm). Measured
    before it (2026-12-14, MuJoCo check): LittleDog on tilted blocks and go2 on stepping
    stones planned footholds within 3 mm of a block's edge; the foot slid off and the shin
    hit the block."""
    return float(robot.foot_radius + 0.1 * robot.nominal_height)


def _chunk_problem(robot, regions, stance, stance_reg, yaw, goal, goal_reg, scenario, N, params):
    """One chunk's structure and its compiled MIQP with the parameters set (the first solve,
    the retry with the other region form and the re-solve without trimming share it). Every
    chunk of a walk uses the walk's yaw grid, so chunks of equal length share one problem."""
    yaw_range = walk_yaw_range(scenario.start.yaw, scenario.goal.yaw, params)
    st = build_structure(
        robot, regions, stance, stance_reg, yaw, goal, goal_reg, scenario.goal.yaw, N, params,
        yaw_range,
    )  # fmt: skip
    c = compiled(st, scenario.costs)
    set_parameters(c, st, scenario.costs)
    return st, c


def plan_footsteps(
    scenario: Scenario,
    robot: RobotModel,
    regions: list[ConvexRegion],
    *,
    progress: Progress | None = None,
    params: FootstepParams | None = None,
    allow_partial: bool = False,
    time_limit_s: float | None = None,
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
        time_limit_s: overall solver budget (default ``scenario.solver.time_limit_s``).

    Returns:
        A :class:`FootstepResult`: the initial stance first (phase 0), then the planned steps
        ordered by phase (then leg), trimmed steps left out, phases compacted to 1..K.

    Raises:
        ScenarioError: start or goal stance off every region (field ``start`` / ``goal``).
        InfeasibleError: the horizon is too short for the goal, or the MIQP is infeasible.
        SolverUnavailableError: the requested solver is not installed.
    """
    report = progress or _noop
    params = params or FootstepParams()
    start, start_reg = project_stance(
        robot, regions, scenario.start.xy, scenario.start.yaw, "start"
    )
    goal, goal_reg = project_stance(robot, regions, scenario.goal.xy, scenario.goal.yaw, "goal")
    # footholds keep off the region edges (the start stance is given, so it may lie nearer)
    margin = params.edge_margin if params.edge_margin is not None else edge_margin(robot)
    regions = [r.inset(margin) for r in regions]
    N_total = scenario.max_footsteps
    full = build_structure(
        robot, regions, start, start_reg, scenario.start.yaw, goal, goal_reg,
        scenario.goal.yaw, N_total, params,
    )  # fmt: skip
    need, why = steps_lower_bound(full)
    if need > N_total and not allow_partial:
        raise InfeasibleError(
            "footsteps",
            f"max_footsteps = {N_total} is too small to reach the goal: at least {need} steps "
            f"are needed ({why})",
        )
    n = robot.n_legs
    chunk = scenario.solver.chunk_footsteps or N_total
    chunk = max(n, int(math.ceil(chunk / n)) * n)  # whole cycles, so plan order concatenates
    budget = float(time_limit_s if time_limit_s is not None else scenario.solver.time_limit_s)
    deadline = time.perf_counter() + budget

    stance, stance_reg, yaw = start.copy(), list(start_reg), float(scenario.start.yaw)
    footsteps = [
        Footstep(leg=robot.legs[k].name, position=[float(x) for x in start[k]],
                 yaw=float(yaw), region=int(start_reg[k]), phase=0)
        for k in range(robot.n_legs)
    ]  # fmt: skip
    used, phase_base = 0, 0
    statuses, gaps, build_t, solve_t, objective, nint, solver_name = [], [], 0.0, 0.0, 0.0, 0, ""
    messages: list[str] = []
    chunks = 0
    chunk_log: list[dict] = []
    limits: list[str] = []  # what stopped chunks short of a proven gap (solver limits)
    while used < N_total:
        Nc = min(chunk, N_total - used)
        report(0.05 + 0.6 * used / N_total, f"footsteps: chunk {chunks + 1}, {Nc} steps")
        here = (robot, regions, stance, stance_reg, yaw, goal, goal_reg, scenario, Nc)
        st, c = _chunk_problem(*here, params)
        # share the remaining budget among the remaining chunks (twice a fair share each, so
        # a hard chunk may take longer; a chunk that times out keeps its incumbent). The limit
        # depends on the time spent, but SCIP's search does not depend on its limit until it
        # is reached (then stats.stopped_by says so)
        chunks_left = math.ceil((N_total - used) / chunk)
        remaining = deadline - time.perf_counter()
        left = max(min(remaining, 2 * remaining / chunks_left), 2.0)
        t0 = time.perf_counter()
        out = solve(c.problem, scenario.solver, time_limit_s=left)
        if out.status == "error" and "no incumbent" not in out.message:
            # a numerical failure of the solver: retry once with the other region form
            other = "hull" if params.region_formulation == "bigm" else "bigm"
            alt = FootstepParams(**{**params.__dict__, "region_formulation": other})
            st, c = _chunk_problem(*here, alt)
            out = solve(c.problem, scenario.solver, time_limit_s=left)
            if out.status != "error":
                messages.append(f"chunk {chunks + 1}: solver failed, solved with the "
                                f"{other} region form")  # fmt: skip
        wall = time.perf_counter() - t0
        build_t += c.build_time_s if c.solves == 0 else 0.0
        c.solves += 1
        solve_t += wall
        solver_name = out.solver
        nint = max(nint, c.integer_variables)
        chunks += 1
        if out.limit:
            limits.append(out.limit)
        chunk_log.append(
            {"steps": Nc, "status": out.status, "limit": out.limit, "solve_s": round(wall, 4),
             "build_s": round(c.build_time_s, 4), "gap": out.gap,
             "integer_variables": c.integer_variables}
        )  # fmt: skip
        if out.status == "infeasible":
            raise InfeasibleError(
                "footsteps",
                f"the footstep MIQP is infeasible (chunk {chunks}, {Nc} steps from "
                f"{_fmt(stance.mean(axis=0))}): no footholds satisfy region, reach, Δz and "
                "side constraints together — check that the regions are within the robot's "
                f"reach (Δz_max = {robot.dz_max:.3f} m, one step moves a foot at most "
                f"{st.step_bound.max():.3f} m)",
                c.problem,
            )
        if out.status == "error":
            if chunks == 1:
                raise PlanningError("footsteps", out.message, c.problem)
            messages.append(f"chunk {chunks}: {out.message}; plan stops there")
            statuses.append("feasible")
            break
        statuses.append(out.status)
        if out.gap is not None:
            gaps.append(out.gap)
        if out.objective is not None:
            objective += out.objective
        if out.message:
            messages.append(out.message)
        t_val = np.round(np.asarray(c.v.t.value)).astype(int)
        last_cycle_trimmed = bool(t_val[(st.M - 1) * n :].all())
        if t_val.any() and not last_cycle_trimmed and used + Nc < N_total:
            # some legs stopped but the walk goes on in another chunk: chunks must be whole
            # cycles for the plan order to concatenate, so re-solve this one without trimming
            alt = FootstepParams(**{**params.__dict__, "trim_reach_factor": 1e-9})
            st2, c2 = _chunk_problem(*here, alt)
            out2 = solve(c2.problem, scenario.solver, time_limit_s=left)
            solve_t += out2.solve_time_s
            if out2.status in ("optimal", "feasible"):
                c, st, out = c2, st2, out2
                t_val = np.zeros(Nc, dtype=int)
        chosen = c  # the point read out: the MIQP's, or its polish (integers fixed)
        polish_log = None
        if params.polish_weight > 0:
            pp = compiled_polish(st, scenario.costs)
            pol = polish(pp, c.v)
            solve_t += pol.solve_time_s
            shift = None if pol.shift_m is None else round(pol.shift_m, 5)
            polish_log = {"status": pol.status, "solve_s": round(pol.solve_time_s, 4),
                          "miqp_objective": out.objective, "objective": pol.objective,
                          "shift_m": shift}  # fmt: skip
            if pol.status == "optimal":
                chosen = pp
                if out.objective is not None and pol.objective is not None:
                    objective += pol.objective - out.objective
            else:
                messages.append(f"chunk {chunks}: {pol.message}; the MIQP's footholds kept")
        chunk_log[-1]["polish"] = polish_log
        steps, new_stance, new_reg, new_yaw, executed, phases = _read_out(
            chosen, st, robot, phase_base
        )
        footsteps += steps
        phase_base += phases
        used += Nc
        # the next chunk starts from this one's final stance, quantised (0.1 µm, 1e-9 rad):
        # the solvers' last-bit noise must not reach the next MIQP, whose integer ties it
        # would break differently (measured: a second plan of flat-littledog in one process,
        # cvxpy's cached problems, swapped the trot pair of step 20)
        stance = np.round(new_stance, 7)
        stance_reg, yaw = new_reg, round(float(new_yaw), 9)
        at_goal = float(np.max(np.linalg.norm(stance[:, :2] - goal[:, :2], axis=1)))
        # stop at the goal, or when the optimiser gave up a whole cycle (it prefers stopping
        # to walking on: another chunk would face the same trade-off)
        if at_goal <= params.goal_tolerance or last_cycle_trimmed or executed == 0:
            break
    dist = float(np.max(np.linalg.norm(stance[:, :2] - goal[:, :2], axis=1)))
    status = "optimal" if all(s == "optimal" for s in statuses) else "feasible"
    if dist > params.goal_tolerance:
        messages.append(f"the final stance is {dist:.3f} m from the goal (horizon "
                        f"{N_total} steps)")  # fmt: skip
    report(0.7, "footsteps: done")
    return FootstepResult(
        status=status,  # type: ignore[arg-type]
        message="; ".join(messages),
        footsteps=footsteps,
        objective=objective,
        build_time_s=build_t,
        solve_time_s=solve_t,
        integer_variables=nint,
        solver=solver_name,
        gap=max(gaps) if gaps else None,
        extras={
            "chunks": chunks,
            "chunk_log": chunk_log,
            "goal_distance_m": dist,
            "steps_lower_bound": need,
            "reach_model": full.reach_model,
            "final_yaw": yaw,
            "stopped_by": _stopped_by(limits),
        },
    )


def _stopped_by(limits: list[str]) -> str | None:
    """The plan's ``stats.stopped_by``: "time_limit" if a chunk hit it, else the first limit."""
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
    executed = int(N - t.sum())
    phases = len({s.phase for s in steps})
    final_yaw = float(theta[st.M - 1]) if executed else st.start_yaw
    if not math.isfinite(final_yaw):
        final_yaw = st.start_yaw
    return steps, stance, stance_reg, final_yaw, executed, phases
