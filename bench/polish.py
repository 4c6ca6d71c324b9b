"""Stage-1 polish (planner/footsteps/polish.py): what the continuous re-solve costs and changes.

Per built-in scenario, stage 1 as the planner runs it (the polish on): the MIQP's solve time
and the polish's (its cvxpy compilation included, once per chunk structure), the largest
foothold move from SCIP's point, and the MIQP objective at SCIP's point and at the polished
one (summed over chunks). ``python -m bench --only polish``; ``BENCH_POLISH`` = comma-separated
scenario names to measure others.
"""

from __future__ import annotations

import os

DEFAULT = ("flat-littledog", "turn_90-littledog", "tilted_blocks-littledog", "flat-go2",
           "turn_90-go2", "rough-littledog")  # fmt: skip


def run() -> str:
    import robots
    from planner.footsteps import plan_footsteps
    from planner.scenario import Scenario
    from terrains import scenarios

    names = [n for n in os.environ.get("BENCH_POLISH", "").split(",") if n] or list(DEFAULT)
    rows = []
    for name in names:
        sc = Scenario.model_validate(scenarios.load(name))
        robot = robots.load(sc.robot)
        r = plan_footsteps(sc, robot, sc.region_objects())
        ch = r.extras["chunk_log"]
        pol = [c["polish"] for c in ch if c.get("polish")]
        ps = sum(p["solve_s"] for p in pol)
        ms = sum(c["solve_s"] for c in ch)
        mo = sum(p["miqp_objective"] or 0.0 for p in pol)
        po = sum(p["objective"] or 0.0 for p in pol)
        lower = sum(
            1 for p in pol
            if p["objective"] is not None and p["miqp_objective"] is not None
            and p["objective"] <= p["miqp_objective"] + 1e-9
        )  # fmt: skip
        shift = max((p["shift_m"] or 0.0 for p in pol), default=0.0)
        rows.append(
            f"| {name} | {len(ch)} | {ms:.1f} | {ps:.1f} | {100 * ps / max(ms + ps, 1e-9):.0f} % "
            f"| {100 * shift:.1f} | {mo:.1f} → {po:.1f} ({lower}/{len(pol)} chunks lower) |"
        )
    head = (
        "## Stage 1 polish (integers fixed, strictly convex re-solve; issue 17)\n\n"
        "Stage 1 as planned (`planner.footsteps.plan_footsteps`, one process). Polish time "
        "includes its cvxpy compilation, once per chunk structure (each chunk of a walk has "
        "its own).\n\n"
        "| scenario | chunks | MIQP [s] | polish [s] | polish share | max foothold move [cm] "
        "| objective: SCIP's point → polished |\n|---|---:|---:|---:|---:|---:|---|\n"
    )
    return head + "\n".join(rows)
