"""HiGHS (outer approximation, planner/footsteps/oa.py) against SCIP (the MIQP), issue 11.

Two tables, each row solved by both backends in the same process, one after the other:

* thesis Table 5.1 horizons: one problem per horizon (``strategy: "exact"``, no chunks),
  stepping stones and flat ground, LittleDog and the hexapod, gap 1e-3, time limit
  :data:`TIME_LIMIT`: solve time (compilation excluded: each structure is compiled once by a
  first solve that is not timed), status, proven gap, objective;
* whole built-in walks (``strategy: "exact"``, the planner's chunks): stage-1 wall time and
  the final objective.

``python -m bench --only highs``.
"""

from __future__ import annotations

import time

import robots
from planner.errors import PlanningError
from planner.footsteps import plan_footsteps
from planner.footsteps.plan import auto_chunk
from planner.scenario import Scenario
from terrains import scenarios

TIME_LIMIT = 20.0  # [s]
HORIZONS = (8, 12, 24, 36)
SCENES = ("stepping_stones-littledog", "flat-littledog", "stepping_stones-hexapod",
          "flat-hexapod")  # fmt: skip
WALKS = ("flat-littledog", "stepping_stones-littledog", "rough-littledog", "flat-hexapod",
         "stepping_stones-go2")  # fmt: skip
SOLVERS = ("scip", "highs")


def _scenario(name: str, solver: str, steps: int | None, limit: float) -> Scenario:
    doc = scenarios.load(name)
    if steps is not None:  # one chunk over the horizon
        doc["max_footsteps"] = steps
        doc["solver"] = {"chunk_footsteps": steps}
    else:  # a whole walk in the anytime strategy's chunks (the exact one's null is one MIQP)
        doc.setdefault("solver", {})["chunk_footsteps"] = auto_chunk(robots.load(doc["robot"]))
    doc["solver"].update(name=solver, strategy="exact", time_limit_s=limit)
    return Scenario.model_validate(doc)


class _NoPlan:
    """A row's result where the backend returned no plan (the reason in ``message``)."""

    objective = None
    gap = None
    extras: dict = {}

    def __init__(self, message: str) -> None:
        self.status = "no plan"
        self.message = message


def _plan(sc: Scenario):
    robot = robots.load(sc.robot)
    t0 = time.perf_counter()
    try:
        res = plan_footsteps(sc, robot, sc.region_objects(), allow_partial=True)
    except PlanningError as e:
        res = _NoPlan(str(e))
    wall = time.perf_counter() - t0
    print(f"  {sc.solver.name} {sc.max_footsteps} steps: {res.status} {wall:.2f} s", flush=True)
    return res, wall


def _both(name: str, steps: int | None, limit: float, *, warm: bool):
    """``name`` planned by SCIP, then by HiGHS: (SCIP result, its wall time [s], HiGHS result,
    its wall time [s], HiGHS's MILPs over all chunks). ``warm``: each backend plans once
    untimed first, so the timed run compiles nothing."""
    row = {}
    for solver in SOLVERS:
        if warm:
            _plan(_scenario(name, solver, steps, limit))
        res, wall = _plan(_scenario(name, solver, steps, limit))
        row[solver] = (res, wall)
    (a, ta), (b, tb) = row["scip"], row["highs"]
    its = sum(len(c.get("oa") or []) for c in b.extras.get("chunk_log", []))
    return a, ta, b, tb, its


def _obj(a, b) -> str:
    fa = "—" if a.objective is None else f"{a.objective:.1f}"
    fb = "—" if b.objective is None else f"{b.objective:.1f}"
    return f"{fa} / {fb}"


def _gap(g) -> str:
    return "—" if g is None else f"{g:.1e}"


def horizons() -> str:
    out = [
        f"### One problem per horizon (Table 5.1 horizons; gap 1e-3, limit {TIME_LIMIT:g} s)",
        "",
        "| scenario | steps | SCIP [s] | SCIP status / gap | HiGHS [s] | HiGHS status / gap | "
        "MILPs | objective SCIP / HiGHS | HiGHS / SCIP time |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in SCENES:
        print(name, flush=True)
        for N in HORIZONS:
            a, ta, b, tb, its = _both(name, N, TIME_LIMIT, warm=True)
            out.append(
                f"| {name} | {N} | {ta:.2f} | {a.status} / {_gap(a.gap)} | {tb:.2f} | "
                f"{b.status} / {_gap(b.gap)} | {its} | {_obj(a, b)} | {tb / ta:.2f} |"
            )
    return "\n".join(out)


def walks() -> str:
    out = [
        "### Whole built-in walks (exact strategy: every chunk by its MIQP / MILPs; limit 60 s)",
        "",
        "| scenario | SCIP [s] | SCIP status | HiGHS [s] | HiGHS status | MILPs | objective SCIP "
        "/ HiGHS | HiGHS / SCIP time |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in WALKS:
        a, ta, b, tb, its = _both(name, None, 60.0, warm=False)
        out.append(
            f"| {name} | {ta:.2f} | {a.status} | {tb:.2f} | {b.status} | {its} | "
            f"{_obj(a, b)} | {tb / ta:.2f} |"
        )
    out += [
        "",
        "Wall time of stage 1 including each chunk structure's first compilation (both "
        "backends compile their own problem once per structure).",
    ]
    return "\n".join(out)


def run() -> str:
    return "\n\n".join(["## Stage 1: HiGHS (outer approximation) against SCIP (MIQP)",
                        horizons(), walks()])  # fmt: skip
