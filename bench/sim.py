"""Benchmark of the MuJoCo check: simulated seconds per wall second, per robot and scene.

The plans are the planner's own (``planner.pipeline.plan``) of built-in scenarios, made before
the clock starts, so the number measures the check itself -- scene build, reference IK, the
1 kHz physics with the 250 Hz controller and the verdict -- not the planners. "warm" runs
reuse the loaded robot model (as a long-running server does); "cold" is the first check of a
robot in the process (its MuJoCo model and IK built for the first time). Target: >= 10x real
time warm. A plan that falls ends its run sooner; the verdict column says so.
"""

from __future__ import annotations

import statistics
import time

REPEATS = 3
#: the stance laws timed (sim.document.CheckSettings.stance_control; "jt" the default)
STANCE = ("jt", "qp")
#: built-in scenarios whose stage 1 takes seconds to a minute (the hexapod's stone walk takes
#: minutes of stage 1 and is left out)
CASES = (
    "flat-littledog",
    "stepping_stones-littledog",
    "flat-hexapod",
    "flat-go2",
    "stepping_stones-go2",
)


def run() -> str:
    t0 = time.perf_counter()
    from planner.pipeline import plan
    from planner.scenario import Scenario
    from sim.check import check_plan
    from sim.document import CheckSettings
    from terrains import scenarios

    plans, rows = {}, []
    for name in CASES:  # planned outside the timed part
        p = plan(Scenario.model_validate(scenarios.load(name)))
        if p.motion is None:
            rows.append(f"| {name} | - | - | - | - | - | - | - | skipped: {p.status} {p.message} |")
        else:
            plans[name] = p
    t_planned = time.perf_counter() - t0
    cold_done: set[str] = set()
    for name, p in plans.items():
        for stance in STANCE:
            settings = CheckSettings(stance_control=stance)
            tc = time.perf_counter()
            first = check_plan(p, settings)
            cold = time.perf_counter() - tc if p.robot not in cold_done else None
            cold_done.add(p.robot)
            walls, cpus = [first.wall_time_s], []
            for _ in range(REPEATS - 1):
                c0 = time.process_time()
                walls.append(check_plan(p, settings).wall_time_s)
                cpus.append(time.process_time() - c0)
            wall = statistics.median(walls)
            cpu = statistics.median(cpus)
            n_regions = len(p.scenario.regions)
            rows.append(
                f"| {name} | {stance} | {n_regions} | {first.sim_time_s:.1f} | {wall:.2f} | "
                f"{first.sim_time_s / wall:.1f}x | {first.sim_time_s / cpu:.1f}x | "
                + (f"{first.sim_time_s / cold:.1f}x ({cold:.1f} s)" if cold else "-")
                + f" | ok={first.ok} |"
            )
    head = (
        "## MuJoCo check (`sim`)\n\n"
        "Speed of `sim.check.check_plan` on the planner's plans (`planner.pipeline.plan`) of "
        "built-in scenarios, planned before timing: MuJoCo at 1 ms, controller 250 Hz, "
        "recording 30 Hz. Real-time factor = simulated s / wall s (median of "
        f"{REPEATS}, warm: robot model already loaded; cold: first check of the robot in the "
        "process). Target >= 10x warm. `stance`: the stance law (`jt` the default, `qp` the "
        "stance force QP, docs/check.md).\n\n"
        "The machine is shared (other jobs run beside the bench), so the CPU-time factor "
        "(simulated s / process CPU s) is given too: it is what the check costs.\n\n"
        "| scenario | stance | regions | simulated [s] | wall [s] | real-time factor (warm, "
        "wall) | (warm, CPU) | cold | verdict |\n|---|---|---|---|---|---|---|---|---|\n"
    )
    return (
        head + "\n".join(rows) + f"\n\nTotal bench time {time.perf_counter() - t0:.0f} s "
        f"(planning {t_planned:.0f} s of it, not timed).\n"
    )
