"""SCIP's settings for the footstep MIQP (planner/footsteps/scip.py): one change at a time.

Per built-in scenario, the whole stage 1 as the planner runs it (anytime: first answers, then
every chunk's MIQP and its polish), in a fresh process per configuration so each pays the same
cvxpy compilation: SCIP with its default search, with the chunk's first answer as its start
solution, with separation off and fast heuristics (``scip.search_params``), and both (the
shipped setting). ``python -m bench --only scip``; ``BENCH_SCIP`` = comma-separated scenario
names to measure others.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

DEFAULT = ("stepping_stones-littledog", "tilted_blocks-littledog", "rough-littledog",
           "flat-hexapod")  # fmt: skip

#: configuration: (search settings, start solution)
CONFIGS = {
    "SCIP defaults": (False, False),
    "+ first answer as start": (False, True),
    "separation off, fast heuristics": (True, False),
    "both (shipped)": (True, True),
}

_CHILD = r"""
import json, sys, time, warnings
warnings.simplefilter("ignore")
import robots
import planner.footsteps.plan as P
import planner.footsteps.scip as S
from planner.scenario import Scenario
from terrains import scenarios
name, fast, start = sys.argv[1], sys.argv[2] == "1", sys.argv[3] == "1"
if not fast:
    S._EMPHASIS = ({}, {})
P.WARM_START = start
sc = Scenario.model_validate(scenarios.load(name))
t0 = time.perf_counter()
r = P.plan_footsteps(sc, robots.load(sc.robot), sc.region_objects())
dt = time.perf_counter() - t0
miqp = sum(c.get("solve_s", 0.0) for c in r.extras["chunk_log"])
print(json.dumps({"total": dt, "miqp": miqp, "objective": r.objective, "status": r.status,
                  "goal": r.extras["goal_error_m"], "gap": r.gap}))
"""


def _one(name: str, fast: bool, start: bool) -> dict:
    out = subprocess.run([sys.executable, "-c", _CHILD, name, str(int(fast)), str(int(start))],
                         capture_output=True, text=True, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def run() -> str:
    names = [n for n in os.environ.get("BENCH_SCIP", "").split(",") if n] or list(DEFAULT)
    rows = []
    for name in names:
        base = None
        for label, (fast, start) in CONFIGS.items():
            r = _one(name, fast, start)
            base = base or r
            rows.append(
                f"| {name} | {label} | {r['total']:.1f} | {r['miqp']:.1f} "
                f"| {base['total'] / r['total']:.2f}x | {r['objective']:.6g} | {r['status']} "
                f"| {r['goal']:.3f} |"
            )
    head = (
        "## SCIP settings for the footstep MIQP (issue 11)\n\n"
        "Whole stage 1 of each built-in as planned (anytime), one fresh process per row. "
        "*MIQP*: SCIP's time summed over the chunks; *speed-up*: total against SCIP's "
        "defaults. Almost every chunk closes at the root node: its time goes into root "
        "cutting planes (and the sub-SCIPs of the `components` presolver) that do not move "
        "the dual bound, so separation is off; the first answer gives SCIP its incumbent "
        "before presolve. Objectives agree to the 1e-3 gap.\n\n"
        "| scenario | SCIP configuration | stage 1 [s] | MIQP [s] | speed-up | objective | "
        "status | goal error [m] |\n|---|---|---:|---:|---:|---:|---|---:|\n"
    )
    return head + "\n".join(rows)
