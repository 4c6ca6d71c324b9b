"""The whole planner: scenario in, plan document out (stage 1, then stage 2 and the ZMP
baseline, then every step's swing). Pure: no I/O, no UI. Invalid input raises
:class:`ScenarioError` before solving; infeasible or failed stages become a plan with that
status and a message saying why.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

import numerics
import robots
from planner.errors import InfeasibleError, PlanningError, ScenarioError
from planner.plan import Plan, Stats
from planner.scenario import Scenario

#: progress callback: (fraction in [0, 1], what is happening)
Progress = Callable[[float, str], None]


def _noop(_f: float, _msg: str) -> None:
    pass


def _json_safe(x):
    """``x`` with non-finite floats as None (plan documents refuse inf / NaN)."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _plan_swings(result: Plan, robot) -> str:
    """Plan every step's swing (planner/swing_plan.py) into ``result``, after stage 2 and the
    ZMP baseline: one swing per step cleared under both trunks, so the check of either
    motion tracks it. Returns the message of the swings that do not clear ("" if all do)."""
    from planner.swing_plan import MARGIN, plan_swings

    try:
        sp = plan_swings(result, robot)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as e:  # the plan stays valid
        return f"swings: not planned ({e}); the check uses the unplanned shape"
    result.swings = sp.swings
    st = result.stats
    st.swing_plan_s = sp.seconds
    st.swing_margin_m = MARGIN
    st.swings_raised = sum(1 for s in sp.swings if s.raised > 1e-4)
    st.swings_unclear = sum(1 for s in sp.swings if not s.clear)
    return sp.message


def plan(scenario: Scenario, *, progress: Progress | None = None, motion: bool = True,
         on_first: Callable[[Plan], None] | None = None,
         stance_repair: bool = True) -> Plan:  # fmt: skip
    """Plan footsteps, gait and (if ``motion`` and ``scenario.motion.enabled``) the CoM motion.

    ``on_first`` (strategy "anytime"): called with the first complete footstep plan (status
    "feasible", no motion) as soon as it exists, while the exact MIQPs still run.
    ``stance_repair``: where the plan's own stance clearance says a standing shank touches a
    neighbouring region, move those footholds off it and plan again
    (:mod:`planner.stance_repair`)."""
    result = _plan(scenario, progress, motion, on_first, None)
    if stance_repair and result.swings and result.status in ("optimal", "feasible"):
        result = _repair(scenario, progress, result)
    return result


def _repair(scenario: Scenario, progress: Progress | None, result: Plan) -> Plan:
    """The stance repair's rounds (planner/stance_repair.py): cut, re-plan, keep the better."""
    import time

    from planner.footsteps import FootstepParams
    from planner.stance_repair import ROUNDS, cuts_for, describe, least_stance_clearance

    t0 = time.perf_counter()
    robot = robots.load(scenario.robot)
    cuts: list = []
    best, rounds, note, kept = result, 0, "", 0
    report = progress or _noop

    def again(f: float, msg: str) -> None:  # the re-plan's progress, said as such
        report(f, f"stance repair: {msg}")

    for _ in range(ROUNDS):
        new, _notes = cuts_for(best, robot)
        have = {(c.leg, c.region) for c in cuts}
        new = [c for c in new if (c.leg, c.region) not in have]
        if not new:
            break
        cuts += new
        rounds += 1
        params = FootstepParams(
            leg_cuts=tuple((c.leg, c.region, *c.normal, c.offset) for c in cuts)
        )
        cand = _plan(scenario, again, True, None, params)
        if (cand.status in ("optimal", "feasible") and cand.swings
                and least_stance_clearance(cand) > least_stance_clearance(best)):  # fmt: skip
            best, kept = cand, len(cuts)
            note = describe(cuts, robot)
        else:
            note = (f"stance repair: re-planned with {len(cuts)} foothold(s) moved, not kept "
                    f"({cand.status}; least stance clearance "
                    f"{least_stance_clearance(cand) * 1000:.0f} mm against "
                    f"{least_stance_clearance(best) * 1000:.0f} mm)")  # fmt: skip
            break
    if rounds:
        best.stats.stance_repairs = kept
        best.stats.stance_repair_rounds = rounds
        best.stats.stance_repair_s = time.perf_counter() - t0
        best.message = "; ".join(m for m in (best.message, note) if m)
    return best


def _plan(scenario: Scenario, progress: Progress | None, motion: bool,
          on_first: Callable[[Plan], None] | None, params) -> Plan:  # fmt: skip
    """One pass of the planner (stage 1 with ``params``, then the motion and the swings)."""

    from planner import footsteps as stage1  # local: heavy solver imports
    from planner.footsteps.solver import solver_identity

    report = progress or _noop
    robot = robots.load(scenario.robot)
    regions = scenario.region_objects()

    def doc(status: str, message: str, **kw) -> Plan:
        return Plan(
            status=status,  # type: ignore[arg-type]
            message=message,
            robot=robot.id,
            legs=list(robot.leg_names),
            scenario=scenario,
            **kw,
        )

    def stats_of(fs) -> Stats:
        x = fs.extras
        return Stats(
            footstep_solve_s=x.get("footstep_solve_s", fs.solve_time_s),
            footstep_build_s=fs.build_time_s,
            integer_variables=fs.integer_variables,
            solver=fs.solver,
            gap=fs.gap,
            objective=fs.objective,
            solver_settings=solver_identity(fs.solver, _budgeted(scenario, x),
                                            auto_limit=scenario.solver.time_limit_s is None)
            if fs.solver and "Clarabel" not in fs.solver else {},
            numerics=numerics.report(),
            stopped_by=x.get("stopped_by"),
            chunks=_json_safe(x.get("chunk_log", [])),
            strategy=x.get("strategy", "exact"),
            first_solution_s=x.get("first_solution_s"),
            incumbents=_json_safe(x.get("incumbents", [])),
            goal_error_m=x.get("goal_error_m"),
            goal_yaw_error=x.get("goal_yaw_error"),
            max_footsteps=x.get("max_footsteps"),
            route=_json_safe(x.get("route")),
        )  # fmt: skip

    def first(fs) -> None:
        if on_first is not None:
            on_first(doc("feasible", fs.message, footsteps=fs.footsteps, stats=stats_of(fs)))

    report(0.0, "footsteps: building the MIQP")
    try:
        fs = stage1.plan_footsteps(
            scenario, robot, regions, progress=report, on_first=first, params=params
        )
    except ScenarioError:
        raise
    except InfeasibleError as e:
        return doc("infeasible", str(e))
    except PlanningError as e:
        return doc("error", str(e))
    stats = stats_of(fs)
    result = doc(fs.status, fs.message, footsteps=fs.footsteps, stats=stats)
    if fs.status not in ("optimal", "feasible"):
        return result
    if not (motion and scenario.motion.enabled):
        report(1.0, "done")
        return result
    from planner import motion as stage2
    from planner.motion import zmp as baseline

    try:  # one schedule: stage 2 and the ZMP baseline plan on the same knots
        params, schedule = stage2.motion_schedule(scenario, robot, regions, fs.footsteps)
    except stage2.ScheduleError as e:
        result.status = "infeasible" if e.kind == "infeasible" else "error"
        result.message = f"motion: {e}"
        return result
    report(0.7, "motion: solving the CWC-margin SOCP")
    mres = stage2.solve_motion(schedule, robot, params)
    stats.motion_solve_s = mres.solve_time_s
    stats.motion_build_s = mres.build_time_s
    if mres.motion is None:
        result.status = "infeasible" if mres.status == "infeasible" else "error"
        result.message = f"motion: {mres.message}"
        return result
    result.motion = mres.motion
    report(0.9, "zmp: baseline")
    zres = baseline.solve_zmp(schedule, robot, params)
    result.zmp = zres.zmp
    if mres.status == "feasible" and result.status == "optimal":
        result.status = "feasible"
    report(0.95, "swings: clearing the terrain")
    swing_msg = _plan_swings(result, robot)
    msgs = [m for m in (fs.message, mres.message, swing_msg) if m]
    result.message = "; ".join(msgs)
    report(1.0, "done")
    return result


def _budgeted(scenario: Scenario, extras: dict):
    """The scenario's solver settings with the stage-1 budget as used (``time_limit_s`` null:
    the automatic one)."""
    budget = extras.get("time_limit_s", scenario.solver.time_limit_s)
    return scenario.solver.model_copy(update={"time_limit_s": budget})
