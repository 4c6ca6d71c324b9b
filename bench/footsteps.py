"""Stage-1 benchmark: thesis Table 5.1 (horizons 8/12/24/36 on stepping stones, flat ground
and tilted blocks, LittleDog-like quadruped and BH3R-like hexapod), plus what each
formulation choice changed, chunking, and build (compile) vs solve time.

Every row is one monolithic MIQP (no chunks) with the built-in scenario's regions, start
and goal; horizons shorter than the walk end short of the goal (``allow_partial``), the
distance of the final stance to the goal is reported. Times are wall clock of the solve
(cvxpy compilation included for the first solve of a structure), median of 3 runs; a run
that hits the time limit is not repeated.
"""

from __future__ import annotations

import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import robots
from planner.footsteps import FootstepParams, plan_footsteps
from planner.footsteps import builder as _builder
from planner.scenario import Scenario
from terrains import scenarios

THESIS = {36: (828, 3.68), 24: (552, 0.44), 12: (312, 0.08), 8: (154, 0.02)}
HORIZONS = (8, 12, 24, 36)
SCENES = ("stepping_stones", "flat", "tilted_blocks")
ROBOTS = ("littledog", "hexapod")
TIME_LIMIT = 20.0  # [s] per solve


def _scenario(name: str, steps: int, chunk: int | None = None, limit: float = TIME_LIMIT):
    doc = scenarios.load(name)
    doc["max_footsteps"] = steps
    doc["solver"] = {"time_limit_s": limit, "chunk_footsteps": chunk, "strategy": "exact"}
    return Scenario.model_validate(doc)


def _solve(sc: Scenario, params: FootstepParams | None = None, *, fresh: bool = True):
    if fresh:
        _builder._CACHE.clear()
    robot = robots.load(sc.robot)
    t0 = time.perf_counter()
    res = plan_footsteps(sc, robot, sc.region_objects(), params=params, allow_partial=True)
    return res, time.perf_counter() - t0


def _runs_here(sc, params=None, n=3):
    times, res = [], None
    for _ in range(n):
        res, wall = _solve(sc, params)
        times.append(wall)
        if res.status != "optimal":
            break
    return res, statistics.median(times), len(times)


class _Crashed:
    """Stands in for a result when SCIP crashed the worker process (seen rarely here:
    ``free(): invalid pointer`` inside the native library)."""

    status = "crashed"
    integer_variables = 0
    gap = None
    objective = None
    extras = {"goal_distance_m": float("nan")}


_POOL: list[ProcessPoolExecutor] = []


def _runs(sc, params=None, n=3):
    """`_runs_here` in a worker process, so a native crash costs one row, not the bench."""
    if not _POOL:
        _POOL.append(ProcessPoolExecutor(max_workers=1))
    try:
        return _POOL[0].submit(_runs_here, sc, params, n).result()
    except BrokenProcessPool:
        _POOL.clear()
        return _Crashed(), float("nan"), 0


def _gap(g) -> str:
    return "—" if g is None else f"{g:.1e}"


def table_5_1() -> str:
    out = [
        "### Thesis Table 5.1 — one MIQP per horizon (SCIP, time limit "
        f"{TIME_LIMIT:g} s, gap 1e-3)",
        "",
        "| robot | scene | steps | integer vars | median solve [s] | runs | status | gap | "
        "final stance to goal [m] | thesis: int vars / time [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for robot in ROBOTS:
        for scene in SCENES:
            for N in HORIZONS:
                sc = _scenario(f"{scene}-{robot}", N)
                res, t, runs = _runs(sc)
                ti, tt = THESIS[N]
                out.append(
                    f"| {robot} | {scene} | {N} | {res.integer_variables} | {t:.2f} | {runs} | "
                    f"{res.status} | {_gap(res.gap)} | {res.extras['goal_distance_m']:.3f} | "
                    f"{ti} / {tt} |"
                )
    out += [
        "",
        "Thesis: Gurobi 2017 on an Intel Core 2 Quad 2.4 GHz, LittleDog stepping stones (its "
        "integer counts include N² gait binaries and N·N_r region binaries; ours prune "
        "regions per step and give each cycle a block of n_l phases).",
    ]
    return "\n".join(out)


VARIANTS = [
    (
        "defaults (big-M regions, pruning, shared yaw selectors, hull reach, trim window)",
        FootstepParams(),
    ),
    ("convex-hull regions instead of big-M", FootstepParams(region_formulation="hull")),
    ("no region pruning", FootstepParams(prune_regions=False)),
    ("separate sin/cos binaries (thesis)", FootstepParams(yaw_formulation="separate")),
    ("big-M box reach over yaw segments", FootstepParams(reach_gating="bigm")),
    ("a-priori tangent cuts on the squared costs", FootstepParams(tangent_cuts=True)),
    ("trimming allowed everywhere (thesis)", FootstepParams(trim_reach_factor=None)),
]


def what_helped() -> str:
    cases = [("stepping_stones-littledog", 12), ("flat-littledog", 24), ("flat-hexapod", 24)]
    out = [
        "### What helped — one formulation choice changed at a time (median of up to 3 runs, "
        f"time limit {TIME_LIMIT:g} s)",
        "",
        "| variant | " + " | ".join(f"{n} ({N} steps)" for n, N in cases) + " |",
        "|---|" + "---|" * len(cases),
    ]
    for label, p in VARIANTS:
        cells = []
        for name, N in cases:
            res, t, _ = _runs(_scenario(name, N), p)
            mark = "" if res.status == "optimal" else f" ({res.status}, gap {_gap(res.gap)})"
            cells.append(f"{t:.2f} s, {res.integer_variables} int{mark}")
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def chunking() -> str:
    out = [
        "### Receding-horizon chunks vs one MIQP (cost of chunking in optimality)",
        "",
        "| scenario | steps | chunk | solve [s] | status | objective | final stance to goal [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, N, chunks in (("flat-littledog", 32, (None, 16, 8)),
                            ("stepping_stones-littledog", 24, (None, 12, 8)),
                            ("flat-hexapod", 36, (None, 12))):  # fmt: skip
        for ch in chunks:
            sc = _scenario(name, N, chunk=ch, limit=60.0)
            res, t, _ = _runs(sc, None, 1)
            obj = "—" if res.objective is None else f"{res.objective:.2f}"
            out.append(
                f"| {name} | {N} | {ch or 'none'} | {t:.2f} | {res.status} | {obj} | "
                f"{res.extras['goal_distance_m']:.3f} |"
            )
    out += [
        "",
        "Objectives of chunked plans are sums over chunks of each chunk's objective (each with "
        "its own goal term), so they are comparable only roughly; the distance to the goal and "
        "the time are the honest comparison.",
    ]
    return "\n".join(out)


def build_vs_solve() -> str:
    sc = _scenario("flat-littledog", 16)
    _builder._CACHE.clear()
    first, t1 = _solve(sc, fresh=False)
    second, t2 = _solve(sc, fresh=False)
    return "\n".join([
        "### Build vs solve, and replanning the same structure",
        "",
        "| | expression build [s] | solve incl. cvxpy compile [s] |",
        "|---|---|---|",
        f"| first plan (flat-littledog, 16 steps) | {first.build_time_s:.3f} | {t1:.2f} |",
        f"| same structure again (cached problem, Parameters) | {second.build_time_s:.3f} | "
        f"{t2:.2f} |",
    ])  # fmt: skip


NOTES = """### Reading these numbers

* The machine's 2 cores are shared with other jobs while this runs (the 2026-12-14 run shared
  them with the studio benchmark and the test suite): times vary by up to ~2× between runs.
* Since the stance-compatibility family (a common trunk position for every stance a gait can
  produce; planner/footsteps/stance.py) stage 1 is slower than before it: measured on 2026-12-13
  without it, flat LittleDog took 0.26 / 0.47 / 1.5 / 2.5 s and the flat hexapod
  0.2 / 0.4 / 0.7 / 1.5 s at 8 / 12 / 24 / 36 steps; the table above is with it (the hexapod's
  disc model pays most: one auxiliary trunk point per triple of feet). Without it the plans
  were not walkable (feet 5–12 cm out of reach in trot stances), so it stays on.
* Short horizons (8–12 steps) solve in 0.7–6 s with SCIP against the thesis' 0.02–0.08 s with
  Gurobi 2017 — not at the thesis' times. Stepping stones at 24–36 steps do not close the gap
  within 20 s (an incumbent is returned, status `feasible`).
* What makes the shipped scenarios plan in usable time is the receding horizon: chunks of two
  gait cycles (8 steps for LittleDog, 12 for the hexapod); e.g. the studio's default
  stepping_stones-littledog (80 steps, 2 m, at the goal) plans in ~20 s (studio section).
* The cvxpy problem is built once per structure (start/goal are Parameters); SCIP's solve is
  the cost, so caching gains little.
"""


def run() -> str:
    parts = ["## Stage 1 — footstep and gait MIQP", "", table_5_1(), "", what_helped(), "",
             chunking(), "", build_vs_solve(), "", NOTES]  # fmt: skip
    return "\n".join(parts)


if __name__ == "__main__":
    print(run())
