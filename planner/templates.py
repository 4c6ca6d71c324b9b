"""Template walks: straight footstep sequences with a fixed gait, the inputs of the thesis'
stage-2 experiments (§5.3.1: a crawl and a trot of 16 footsteps on flat ground, μ = 1; §5.3.2:
blocks of different heights and tilts with μ = 0.5 and a transition gait, fig. 5.8).

Stage 2, the ZMP baseline and their benchmark (bench/motion.py), figures (docs/motion_plots.py)
and tests plan over these when the footsteps must be known in advance rather than chosen by
stage 1. Footholds are on the regions' planes; every leg steps once per cycle.
"""

from __future__ import annotations

import numpy as np

from planner.plan import Footstep
from planner.scenario import Scenario
from terrains import builders
from terrains.region import ConvexRegion

CRAWL = {4: [["LH"], ["LF"], ["RH"], ["RF"]], 6: [["L3"], ["L2"], ["L1"], ["R3"], ["R2"], ["R1"]]}
TROT = {4: [["LF", "RH"], ["RF", "LH"]], 6: [["L1", "R2", "L3"], ["R1", "L2", "R3"]]}
#: a transition gait (thesis fig. 5.8): single-leg (crawl) phases, then a trot/tripod phase;
#: every leg moves once per cycle
MIXED = {4: [["LH"], ["RF"], ["LF", "RH"]], 6: [["L3"], ["R2"], ["L1"], ["R1", "L2", "R3"]]}


def flat_regions(mu: float = 1.0) -> list[dict]:
    return (
        builders.flat(length=3.0, width=1.2)
        if mu == 1.0
        else [dict(r, mu=mu) for r in builders.flat(length=3.0, width=1.2)]
    )


def rough_regions(mu: float = 0.5, tilt: float = 0.4, dz: float = 0.05) -> list[dict]:
    """Adjacent blocks along x (no gaps): flat start, four blocks at different heights with
    pitch and roll up to ``tilt`` rad, flat end; all with friction ``mu``."""
    R = builders.rectangle
    blocks = [R(-0.5, 0.25, -0.4, 0.4, 0.0, mu=mu)]
    spec = [
        (0.25, 0.45, dz, tilt, 0.5 * tilt),
        (0.45, 0.65, 0.4 * dz, -tilt, -0.6 * tilt),
        (0.65, 0.85, 1.4 * dz, 0.8 * tilt, -0.4 * tilt),
        (0.85, 1.05, 0.6 * dz, -tilt, 0.0),
    ]
    for x0, x1, z, pitch, roll in spec:
        blocks.append(R(x0, x1, -0.4, 0.4, z, pitch=pitch, roll=roll, mu=mu))
    blocks.append(R(1.05, 2.5, -0.4, 0.4, 0.0, mu=mu))
    return blocks


def _region_at(regions: list[ConvexRegion], xy) -> int:
    for i, r in enumerate(regions):
        if r.contains_xy(xy, tol=1e-9):
            return i
    raise ValueError(f"no region under {xy}")


def walk(
    robot, regions: list[ConvexRegion], order, cycles: int, step: float, start_xy=(0.0, 0.0)
) -> list[Footstep]:
    """Footsteps: the nominal stance at ``start_xy``, then ``cycles`` gait cycles moving every
    leg ``step`` m forward once per cycle (phases numbered 1, 2, ...)."""
    stance = robot.nominal_stance_W(start_xy, 0.0)
    pos = {}
    out = []
    for leg, p in zip(robot.leg_names, stance):
        i = _region_at(regions, p[:2])
        z = float(regions[i].height_at(p[:2]))
        pos[leg] = np.array([p[0], p[1], z])
        out.append(Footstep(leg=leg, position=pos[leg].tolist(), yaw=0.0, region=i, phase=0))
    phase = 0
    for _ in range(cycles):
        for group in order:
            phase += 1
            for leg in group:
                xy = pos[leg][:2] + np.array([step, 0.0])
                i = _region_at(regions, xy)
                pos[leg] = np.array([xy[0], xy[1], float(regions[i].height_at(xy))])
                out.append(
                    Footstep(leg=leg, position=pos[leg].tolist(), yaw=0.0, region=i, phase=phase)
                )
    return out


def scenario(robot_id: str, regions: list[dict], friction: float = 1.0, **motion) -> Scenario:
    return Scenario.model_validate(
        {
            "robot": robot_id,
            "regions": regions,
            "friction": friction,
            "start": {"xy": [0.0, 0.0]},
            "goal": {"xy": [1.0, 0.0]},
            "motion": motion,
        }
    )


def case(robot, kind: str, cycles: int = 2, step: float | None = None, **motion):
    """(scenario, regions, footsteps) for kind in {"crawl", "trot", "rough", "rough_crawl"}:
    flat μ = 1 crawl or trot (0.08 m steps); rough μ = 0.5 blocks (:func:`rough_regions`)
    with a crawl, or with the transition gait (quadruped, 0.08 m steps) / the tripod gait
    (hexapod, 0.12 m steps) for "rough"."""
    if kind.startswith("rough"):
        sc = scenario(robot.id, rough_regions(0.5), friction=0.5, **motion)
        if kind == "rough_crawl":
            order, default = CRAWL[robot.n_legs], 0.08
        elif robot.n_legs == 4:
            order, default = MIXED[4], 0.08
        else:
            order, default = TROT[robot.n_legs], 0.12
    else:
        sc = scenario(robot.id, flat_regions(1.0), **motion)
        order = CRAWL[robot.n_legs] if kind == "crawl" else TROT[robot.n_legs]
        default = 0.08
    regions = sc.region_objects()
    return sc, regions, walk(robot, regions, order, cycles, default if step is None else step)
