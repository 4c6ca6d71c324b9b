"""Benchmark of the MuJoCo check: simulated seconds per wall second, per robot and scene.

The plans are the hand-built crawls of :mod:`sim.handmade` (two cycles, one leg at a time),
so the number measures the check itself -- scene build, reference IK, the 1 kHz physics with
the 250 Hz controller and the verdict -- not the planners, and a plan that falls early (which
would end the run sooner) cannot flatter it. "warm" runs reuse the loaded robot model (as a
long-running server does); "cold" is the first check in a fresh process, robot loading
(pinocchio derivation of the planner model) included. Target: >= 10x real time warm.
"""

from __future__ import annotations

import statistics
import time

REPEATS = 3
CASES = (
    ("littledog", "flat", 0.04),
    ("littledog", "stepping_stones", 0.04),
    ("hexapod", "flat", 0.02),
    ("hexapod", "stepping_stones", 0.02),
    ("go2", "flat", 0.06),
    ("go2", "stepping_stones", 0.06),
)


def run() -> str:
    t0 = time.perf_counter()
    import robots
    from planner.scenario import Scenario
    from sim.check import check_plan
    from sim.handmade import crawl_plan
    from terrains import scenarios

    rows = []
    cold_done: set[str] = set()
    for robot_id, scene, step in CASES:
        name = f"{scene}-{robot_id}"
        tc = time.perf_counter()
        try:
            robot = robots.load(robot_id)
            plan = crawl_plan(Scenario.model_validate(scenarios.load(name)), robot, step=step)
        except Exception as e:  # a robot not built yet, a crawl over a gap
            rows.append(f"| {name} | - | - | - | - | - | - | skipped: {e} |")
            continue
        first = check_plan(plan)
        cold = time.perf_counter() - tc if robot_id not in cold_done else None
        cold_done.add(robot_id)
        walls, cpus = [first.wall_time_s], []
        for _ in range(REPEATS - 1):
            c0 = time.process_time()
            walls.append(check_plan(plan).wall_time_s)
            cpus.append(time.process_time() - c0)
        wall = statistics.median(walls)
        cpu = statistics.median(cpus)
        n_regions = len(plan.scenario.regions)
        rows.append(
            f"| {name} | {n_regions} | {first.sim_time_s:.1f} | {wall:.2f} | "
            f"{first.sim_time_s / wall:.1f}x | {first.sim_time_s / cpu:.1f}x | "
            + (f"{first.sim_time_s / cold:.1f}x ({cold:.1f} s)" if cold else "-")
            + f" | ok={first.ok} |"
        )
    head = (
        "## MuJoCo check (`sim`)\n\n"
        "Speed of `sim.check.check_plan` on hand-built crawl plans (two cycles of one-leg "
        "steps; `sim/handmade.py`): MuJoCo at 1 ms, controller 250 Hz, recording 30 Hz. "
        "Real-time factor = simulated s / wall s (median of "
        f"{REPEATS}, warm: robot model already loaded; cold: first check in the process, "
        "robot loading included). Target >= 10x warm.\n\n"
        "The machine is shared (other jobs run beside the bench), so the CPU-time factor "
        "(simulated s / process CPU s) is given too: it is what the check costs.\n\n"
        "| scenario | regions | simulated [s] | wall [s] | real-time factor (warm, wall) | "
        "(warm, CPU) | cold | verdict |\n|---|---|---|---|---|---|---|---|\n"
    )
    return head + "\n".join(rows) + f"\n\nTotal bench time {time.perf_counter() - t0:.0f} s.\n"
