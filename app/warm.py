"""Compile one scenario's stage-1 problems in the job runner's fork server (issue 11).

Every plan job runs in a fresh worker process, forked from the runner's fork server
(app/jobs.py), so each job compiled its cvxpy problems anew: 1-2 s for LittleDog's chunks,
~7 s for the hexapod's, before the first answer could exist. The compiled problems live in
:mod:`planner.footsteps.builder`'s caches, keyed by what is baked in (robot, regions, chunk
length, costs, the walk's yaw grid) and not by start or goal; a child forked from a process
that holds them inherits them. ``legstudio studio`` sets :data:`WARM_ENV` to its scenario
before the fork server starts, and the fork server imports this module (``jobs.PRELOAD``):
then a replan after moving the start or the goal compiles nothing, only editing the regions,
the robot or the costs does.

Nothing here may stop the fork server: a failure is logged and ignored.
"""

from __future__ import annotations

import gc
import logging
import os
import time

WARM_ENV = "LEGSTUDIO_WARM_SCENARIO"  # a built-in scenario name
log = logging.getLogger(__name__)


def warm(name: str) -> float:
    """Compile the first-answer QPs and the chunk MIQPs of built-in scenario ``name`` (the
    caches of planner/footsteps/builder.py); the seconds it took (0 for any other name)."""
    import robots
    from planner.footsteps.plan import precompile
    from planner.scenario import Scenario
    from terrains import scenarios

    t0 = time.perf_counter()
    if name not in scenarios.names():  # a scenario file: its problems compile in the job
        return 0.0
    sc = Scenario.model_validate(scenarios.load(name))
    precompile(sc, robots.load(sc.robot), sc.region_objects())
    return time.perf_counter() - t0


if os.environ.get(WARM_ENV):  # imported by the fork server of a studio's job runner
    try:
        warm(os.environ[WARM_ENV])
    except Exception:  # never take the fork server down
        log.exception("warming the stage-1 problems of %s failed", os.environ.get(WARM_ENV))
    # the compiled problems are large object graphs: out of the collector's sight, so the
    # children neither scan them on every full collection nor copy their pages by touching
    # them (the fork pattern of the gc.freeze documentation)
    gc.freeze()
