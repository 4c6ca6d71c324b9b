"""Anytime stage 1 (issue 11) against the exact strategy, in one run.

1. Thesis Table 5.1 horizons (8/12/24/36 steps; stepping stones, flat, tilted blocks; the
   quadruped and the hexapod), each one chunk over the whole horizon: the time to the first
   answer (integers chosen without branching, one QP; its cvxpy compilation reported apart,
   it is paid once per walk), the anytime strategy's time to a proven gap of 1e-3 (its MIQP
   started from the first answer) and the exact MIQP's time and gap (SCIP, 20 s limit), each
   against issue 11's target.
2. Every built-in walk, both strategies side by side: the anytime plan's first and final
   times, goal distances and objective, the exact strategy's. ``python -m bench.anytime
   --walks-from DIR [--exact-from DIR]`` builds this table from plan files already written
   (``make fingerprints`` writes the anytime ones to /tmp).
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
from planner.footsteps.plan import auto_chunk, plan_first
from planner.scenario import Scenario
from terrains import scenarios

THESIS = {36: 3.68, 24: 0.44, 12: 0.08, 8: 0.02}  # [s] Gurobi, thesis Table 5.1
#: issue 11's targets on 2 cores [s]: proven gap 1e-3 per horizon, and a whole walk's final plan
GAP_TARGET = {8: 0.01, 12: 0.02, 24: 0.1, 36: 0.5}
WALK_TARGET_S = 5.0
PROVEN_GAP = 1e-3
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


def _proven(sc: Scenario, robot_id: str) -> tuple[float | None, str]:
    """The anytime strategy on one chunk: (time to the first incumbent with a proven gap
    <= 1e-3 [s] or None, the cell's text). Its MIQP is started from the first answer; the
    problems are compiled (``_first_times`` ran first)."""
    t0 = time.perf_counter()
    try:
        res = plan_footsteps(sc, robots.load(robot_id), sc.region_objects(), allow_partial=True)
    except PlanningError as e:
        return None, f"— ({str(e).split(':')[1].strip()[:40]})"
    wall = time.perf_counter() - t0
    for inc in res.extras.get("incumbents") or []:
        if inc.get("gap") is not None and inc["gap"] <= PROVEN_GAP:
            return float(inc["t"]), f"{inc['t']:.2f}"
    gap = "no gap" if res.gap is None else f"gap {res.gap:.1e}"
    return None, f"— ({gap} at {wall:.1f} s)"


def _miss(t: float | None, target: float) -> str:
    """How far a time is from its target: "met", "×k" (k times the target), or "not met"."""
    if t is None:
        return "not met"
    return "met" if t <= target else f"×{t / target:.0f}" if t >= 10 * target else \
        f"×{t / target:.1f}"  # fmt: skip


def horizons() -> str:
    rows = [
        "| scene | robot | steps | first answer, compiled [s] | + compile [s] | first "
        "goal dist [m] | anytime → gap 1e-3 [s] | target [s] (miss) | exact [s] | exact gap "
        "| exact goal dist [m] | thesis Gurobi [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for scene in SCENES:
        for robot_id in ROBOTS:
            for N in HORIZONS:
                name = f"{scene}-{robot_id}"
                cold, warm, fa = _first_times(_scenario(name, N, "anytime"))
                proven = _proven(_scenario(name, N, "anytime"), robot_id)
                miss = _miss(proven[0], GAP_TARGET[N])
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
                    f"| {proven[1]} | {GAP_TARGET[N]} ({miss}) "
                    f"| {t_ex:.2f} | {gap} | {ex_dist} | {THESIS[N]} |"
                )
                print(rows[-1], flush=True)
    return "\n".join(rows)


def _walk_cells(p: dict | None) -> dict[str, str]:
    """The table cells of one plan document (``None``: not planned)."""
    if p is None:
        return {k: "—" for k in ("first", "final", "dist0", "dist", "obj", "gap", "stop")}
    st = p["stats"]
    inc = st.get("incumbents") or []
    first = st.get("first_solution_s")
    d0 = inc[0].get("goal_distance_m") if inc else None
    d1 = inc[-1].get("goal_distance_m") if inc else None
    return {
        "first": "—" if first is None else f"{first:.2f}",
        "final": f"{st['footstep_solve_s']:.1f}",
        "dist0": "—" if d0 is None or first is None else f"{d0:.3f}",
        "dist": "—" if d1 is None else f"{d1:.3f}",
        "obj": "—" if st.get("objective") is None else f"{st['objective']:.6g}",
        "gap": "—" if st.get("gap") is None else f"{st['gap']:.1e}",
        "stop": st.get("stopped_by") or "—",
        "status": p["status"],
        "steps": str(sum(1 for f in p["footsteps"] if f["phase"] > 0)),
    }


def _versus(a: dict, b: dict | None) -> str:
    """The anytime plan's objective against the exact strategy's: their relative difference,
    and whether it is within the anytime plan's reported gap (issue 11: "no loss of quality").
    Footsteps are not compared: equal objectives come with mirrored ties (which trot diagonal
    steps first)."""
    if b is None:
        return "— | —"
    oa, ob = a["stats"].get("objective"), b["stats"].get("objective")
    if oa is None or ob is None:
        return "— | —"
    rel = (oa - ob) / max(abs(ob), 1e-12)
    gap = a["stats"].get("gap")
    ok = rel <= 1e-9 or (gap is not None and rel <= gap)
    return f"{rel:+.1e} | {'yes' if ok else 'no'}"


def walk_rows(plans: list[dict], exact: list[dict] | None = None) -> str:
    """The built-in walks, anytime (``plans``) beside the exact strategy (``exact``, same
    scenarios; omitted columns without it)."""
    by_name = {p["scenario"]["name"]: p for p in exact or []}
    head = (
        "| scenario | status | steps | first plan [s] | first plan's goal dist [m] "
        "| final plan [s] (target 5 s) | final goal dist [m] | objective | gap | stopped by |"
    )
    sep = "|---|---|---:|---:|---:|---:|---:|---:|---:|---|"
    if exact is not None:
        head += (" exact: final plan [s] | exact: goal dist [m] | exact: objective | exact: gap "
                 "| anytime − exact objective (rel) | within the anytime gap |")  # fmt: skip
        sep += "---:|---:|---:|---:|---:|---|"
    rows = [head, sep]
    for p in sorted(plans, key=lambda p: p["scenario"]["name"]):
        a = _walk_cells(p)
        final = float(p["stats"]["footstep_solve_s"])
        miss = _miss(final, WALK_TARGET_S)
        row = (f"| {p['scenario']['name']} | {a['status']} | {a['steps']} | {a['first']} "
               f"| {a['dist0']} | {a['final']} ({miss}) | {a['dist']} | {a['obj']} | {a['gap']} "
               f"| {a['stop']} |")  # fmt: skip
        if exact is not None:
            q = by_name.get(p["scenario"]["name"])
            e = _walk_cells(q)
            row += f" {e['final']} | {e['dist']} | {e['obj']} | {e['gap']} | {_versus(p, q)} |"
        rows.append(row)
    return "\n".join(rows)


def walks() -> str:
    from planner.pipeline import plan

    plans, exact = [], []
    for name in scenarios.names():
        doc = scenarios.load(name)
        plans.append(plan(Scenario.model_validate(doc), motion=False).model_dump(mode="json"))
        # the exact strategy in chunks of two gait cycles, as the anytime one plans (its
        # null chunk would be one MIQP over the whole automatic horizon)
        chunk = auto_chunk(robots.load(doc["robot"]))
        doc = {**doc, "solver": {**doc.get("solver", {}), "strategy": "exact",
                                 "chunk_footsteps": chunk}}  # fmt: skip
        exact.append(plan(Scenario.model_validate(doc), motion=False).model_dump(mode="json"))
    return walk_rows(plans, exact)


def run() -> str:
    return (
        "## Anytime stage 1 (issue 11)\n\n"
        "### Thesis Table 5.1 horizons: first answer vs exact MIQP\n\n"
        "One chunk over the whole horizon. *First answer, compiled*: integers chosen without "
        "branching and one QP (median of 3, the problem compiled); *+ compile*: cvxpy's "
        "one-off compilation of that QP (paid once per walk and horizon length). *Exact*: "
        "SCIP on the thesis' MIQP (20 s limit; compilation included).\n\n"
        + horizons()
        + "\n\n### Built-in walks: anytime (the default) and exact\n\n"
        + walks()
    )


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--walks-from":

        def _docs(folder: str) -> list[dict]:
            return [json.loads(p.read_text()) for p in sorted(Path(folder).glob("*.plan.json"))]

        ex = _docs(sys.argv[4]) if len(sys.argv) > 4 and sys.argv[3] == "--exact-from" else None
        print(walk_rows(_docs(sys.argv[2]), ex))
    else:
        print(run())
