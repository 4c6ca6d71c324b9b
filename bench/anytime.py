"""Anytime stage 1 (issue 11) against the exact strategy, in one run.

1. Thesis Table 5.1 horizons (8/12/24/36 steps; stepping stones, flat, tilted blocks; the
   quadruped and the hexapod), each one chunk over the whole horizon: the time to the first
   answer (integers chosen without branching, one QP; its cvxpy compilation reported apart,
   it is paid once per walk) and the exact MIQP's time and gap (SCIP, 20 s limit).
2. Every built-in walk as planned by default (anytime): time to the first complete plan, to
   the final plan, goal error of both. ``python -m bench.anytime --walks-from DIR`` builds
   this table from plan files already written (``make fingerprints`` writes them to /tmp).
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import robots
from planner.errors import PlanningError
from planner.footsteps import builder as _builder
from planner.footsteps import plan_footsteps
from planner.footsteps.plan import plan_first
from planner.scenario import Scenario
from terrains import scenarios

THESIS = {36: 3.68, 24: 0.44, 12: 0.08, 8: 0.02}  # [s] Gurobi, thesis Table 5.1
HORIZONS = (8, 12, 24, 36)
SCENES = ("stepping_stones", "flat", "tilted_blocks")
ROBOTS = ("littledog", "hexapod")
TIME_LIMIT = 20.0  # [s] per exact solve


def _scenario(name: str, steps: int, strategy: str) -> Scenario:
    doc = scenarios.load(name)
    doc["max_footsteps"] = steps
    doc["solver"] = {"time_limit_s": TIME_LIMIT, "chunk_footsteps": steps, "strategy": strategy}
    return Scenario.model_validate(doc)


def _first_times(sc: Scenario, repeats: int = 3):
    """(compile + first answer [s], first answer with the problem compiled [s], result)."""
    robot = robots.load(sc.robot)
    _builder._POLISH.clear()
    t0 = time.perf_counter()
    res = plan_first(sc, robot, sc.region_objects(), allow_partial=True)
    cold = time.perf_counter() - t0
    warm = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = plan_first(sc, robot, sc.region_objects(), allow_partial=True)
        warm.append(time.perf_counter() - t0)
    return cold, statistics.median(warm), res


def horizons() -> str:
    rows = [
        "| scene | robot | steps | first answer, compiled [s] | + compile [s] | first "
        "goal dist [m] | exact [s] | exact gap | exact goal dist [m] | thesis Gurobi [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for scene in SCENES:
        for robot_id in ROBOTS:
            for N in HORIZONS:
                name = f"{scene}-{robot_id}"
                cold, warm, fa = _first_times(_scenario(name, N, "anytime"))
                sc = _scenario(name, N, "exact")
                _builder._CACHE.clear()
                t0 = time.perf_counter()
                try:
                    ex = plan_footsteps(sc, robots.load(robot_id), sc.region_objects(),
                                        allow_partial=True)  # fmt: skip
                except PlanningError as e:  # e.g. SCIP stopped with no incumbent
                    ex, why = None, str(e).split(":")[1].strip()[:40]
                t_ex = time.perf_counter() - t0
                if ex is None:
                    gap, ex_dist = f"— ({why})", "—"
                else:
                    gap = "—" if ex.gap is None else f"{ex.gap:.1e}"
                    if ex.status != "optimal":
                        gap += f" ({ex.status}, {ex.extras.get('stopped_by')})"
                    ex_dist = f"{ex.extras['goal_distance_m']:.3f}"
                fd = "none" if fa is None else f"{fa.extras['goal_distance_m']:.3f}"
                rows.append(
                    f"| {scene} | {robot_id} | {N} | {warm:.3f} | {cold - warm:.2f} | {fd} "
                    f"| {t_ex:.2f} | {gap} | {ex_dist} | {THESIS[N]} |"
                )
                print(rows[-1], flush=True)
    return "\n".join(rows)


def walk_rows(plans: list[dict]) -> str:
    rows = [
        "| scenario | status | steps | first plan [s] | final plan [s] | first→final objective "
        "| first→final goal distance [m] | goal error [m] | stopped by |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for p in sorted(plans, key=lambda p: p["scenario"]["name"]):
        st = p["stats"]
        inc = st.get("incumbents") or []
        obj = " → ".join(f"{i['objective']:.5g}" for i in inc) if inc else "—"
        dist = " → ".join("—" if i.get("goal_distance_m") is None else
                          f"{i['goal_distance_m']:.3f}" for i in inc) if inc else "—"  # fmt: skip
        first = st.get("first_solution_s")
        n = sum(1 for f in p["footsteps"] if f["phase"] > 0)
        goal = st.get("goal_error_m")
        rows.append(
            f"| {p['scenario']['name']} | {p['status']} | {n} "
            f"| {'—' if first is None else f'{first:.2f}'} | {st['footstep_solve_s']:.1f} "
            f"| {obj} | {dist} | {'—' if goal is None else f'{goal:.3f}'} "
            f"| {st.get('stopped_by') or '—'} |"
        )
    return "\n".join(rows)


def walks() -> str:
    from planner.pipeline import plan

    plans = []
    for name in scenarios.names():
        sc = Scenario.model_validate(scenarios.load(name))
        plans.append(plan(sc, motion=False).model_dump(mode="json"))
    return walk_rows(plans)


def run() -> str:
    return (
        "## Anytime stage 1 (issue 11)\n\n"
        "### Thesis Table 5.1 horizons: first answer vs exact MIQP\n\n"
        "One chunk over the whole horizon. *First answer, compiled*: integers chosen without "
        "branching and one QP (median of 3, the problem compiled); *+ compile*: cvxpy's "
        "one-off compilation of that QP (paid once per walk and horizon length). *Exact*: "
        "SCIP on the thesis' MIQP (20 s limit; compilation included).\n\n"
        + horizons()
        + "\n\n### Built-in walks as planned by default (anytime)\n\n"
        + walks()
    )


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--walks-from":
        docs = [json.loads(p.read_text()) for p in sorted(Path(sys.argv[2]).glob("*.plan.json"))]
        print(walk_rows(docs))
    else:
        print(run())
