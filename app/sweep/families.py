"""Terrain families of a sweep: each draws its parameters and builds a scenario for a robot.

A family names a builder of :mod:`terrains.builders`, the built-in scene whose goal,
friction, horizon and solver settings it starts from (:mod:`terrains.scenarios`), its
parameters (default and allowed range; a sweep document gives each a number or a range
``[lo, hi]`` drawn uniformly per case) and the parameter that measures its difficulty (the
x axis of the report's success-rate plots). Lengths at scale 1 (LittleDog's size); the
robot's scale (``terrains.scenarios.ROBOT_SCALE``) multiplies them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import robots
from terrains import builders
from terrains import scenarios as builtin


@dataclass(frozen=True)
class Param:
    """One family parameter: its default, allowed range and meaning (units in ``doc``)."""

    default: float
    lo: float
    hi: float
    doc: str
    integer: bool = False


#: where a family's case ends: the goal's x at scale 1 (on the x axis, yaw the family's
#: ``goal_yaw``), or its ``(x, y, yaw)`` (x and y at scale 1, yaw [rad])
Goal = float | tuple[float, float, float]


@dataclass(frozen=True)
class Family:
    """A terrain family; ``build(params, scale, seed, robot)`` gives the (scaled) regions and
    the :data:`Goal` (most families ignore the robot: the terrain is the same for every robot
    at its scale; ``turn`` puts stones under the robot's own start and goal feet)."""

    scene: str  # the built-in scene whose goal, friction, costs and solver it starts from
    params: dict[str, Param]
    difficulty: str  # the parameter that measures how hard a case is
    build: Callable[[dict[str, float], float, int, str], tuple[list[dict], Goal]]
    doc: str = ""
    goal_yaw: float = 0.0


def _flat(p: dict[str, float], s: float, _seed: int, _robot: str) -> tuple[list[dict], Goal]:
    # the ground reaches half a metre past the goal whatever ``length`` says
    return builders.flat(max(p["length"], p["goal_x"] + 0.5), scale=s), p["goal_x"]


def _stones(p: dict[str, float], s: float, seed: int, _robot: str) -> tuple[list[dict], Goal]:
    kw = dict(stone_size=p["stone_size"], gap=p["gap"], length=p["length"])
    regions = builders.stone_field(
        density=p["density"], height=p["height"], scale=s, seed=seed, **kw
    )
    return regions, builders.stone_field_end(**kw) + 0.25


def _gaps(p: dict[str, float], s: float, _seed: int, _robot: str) -> tuple[list[dict], Goal]:
    pads = 5
    regions = builders.gaps(gap=p["gap"], pads=pads, pad=p["pad"], scale=s)
    last_x0 = -0.5 + 0.9 + (pads - 2) * p["pad"] + (pads - 1) * p["gap"]
    return regions, last_x0 + 0.4


def _rough(p: dict[str, float], s: float, seed: int, _robot: str) -> tuple[list[dict], Goal]:
    regions = builders.rough(scale=s, mu=1.0, seed=seed, height=p["height"], tilt=p["tilt"])
    rng = np.random.default_rng([seed, 1])
    for r in regions:  # each region's μ drawn from [mu_lo, mu_hi]
        r["mu"] = round(float(rng.uniform(p["mu_lo"], max(p["mu_lo"], p["mu_hi"]))), 6)
    return regions, 2.2


def _stairs(p: dict[str, float], s: float, _seed: int, _robot: str) -> tuple[list[dict], Goal]:
    steps = int(round(p["steps"]))
    regions = builders.stairs(steps=steps, rise=p["rise"], run=p["run"], scale=s)
    return regions, 0.4 + steps * p["run"] + 0.6


def _side(seed: int) -> float:
    """Left (+1) or right (-1), drawn from the case's seed: a turn's, a detour's bridge."""
    return -1.0 if np.random.default_rng([seed, 2]).random() < 0.5 else 1.0


def _detour(p: dict[str, float], s: float, seed: int, _robot: str) -> tuple[list[dict], Goal]:
    regions = builders.detour(hole=p["hole"], bridge=p["bridge"], side=_side(seed), scale=s)
    return regions, 0.6 + p["hole"] + 0.5


def _tilted(p: dict[str, float], s: float, _seed: int, _robot: str) -> tuple[list[dict], Goal]:
    return builders.tilted_blocks(scale=s, angle=p["angle"]), 2.0


def _plates(p: dict[str, float], s: float, seed: int, _robot: str) -> tuple[list[dict], Goal]:
    kw = dict(length=p["length"], plate=p["plate"], gap=p["gap"])
    regions = builders.plates(step=p["step"], tilt=p["tilt"], mu_lo=p["mu_lo"],
                              mu_hi=p["mu_hi"], scale=s, seed=seed, **kw)  # fmt: skip
    return regions, builders.plates_end(**kw) + 0.3


def _zigzag(p: dict[str, float], s: float, seed: int, _robot: str) -> tuple[list[dict], Goal]:
    kw = dict(legs=int(round(p["legs"])), leg=p["leg"], angle=p["angle"],
              stone_size=p["stone_size"], gap=p["gap"], side=_side(seed))  # fmt: skip
    regions = builders.zigzag(width=p["width"], height=p["height"], scale=s, seed=seed, **kw)
    x, y = builders.zigzag_end(**kw)
    return regions, (x, y, p["goal_yaw"])


def _turn(p: dict[str, float], s: float, seed: int, robot: str) -> tuple[list[dict], Goal]:
    yaw = _side(seed) * p["angle"]
    model = robots.load(robot)
    # the start and goal stances' feet (at scale 1), each on a stone of its own
    feet = np.vstack(
        [model.nominal_stance_W((0.0, 0.0), 0.0), model.nominal_stance_W((0.0, 0.0), yaw)]
    )
    anchors = [(float(x) / s, float(y) / s) for x, y in feet[:, :2]]
    regions = builders.turn_ground(anchors=anchors, stones=p["stones"] >= 0.5,
                                   stone_size=p["stone_size"], gap=p["gap"],
                                   radius=p["radius"], height=p["height"], scale=s,
                                   seed=seed)  # fmt: skip
    return regions, (0.0, 0.0, yaw)


FAMILIES: dict[str, Family] = {
    "flat": Family(
        scene="flat",
        params={
            "goal_x": Param(0.6, 0.05, 3.0, "goal distance ahead [m]"),
            "length": Param(3.0, 1.0, 6.0, "length of the ground [m]"),
        },
        difficulty="goal_x",
        build=_flat,
        doc="flat ground, the goal straight ahead",
    ),
    "stepping_stones": Family(
        scene="stepping_stones",
        params={
            "density": Param(0.8, 0.05, 1.0, "fraction of the grid's stones kept"),
            # at least 0.12 m: the smallest stones, gaps and longest field make 128 regions
            # (0.08 made 272, beyond the scenario's 200)
            "stone_size": Param(0.26, 0.12, 0.5, "side of a square stone [m]"),
            "gap": Param(0.04, 0.02, 0.3, "gap between neighbouring stones [m]"),
            "height": Param(0.03, 0.0, 0.1, "stones raised by up to this [m]"),
            "length": Param(1.4, 0.3, 3.0, "length of the stone field [m]"),
        },
        difficulty="gap",
        build=_stones,
        doc="a random grid of stones (terrains.builders.stone_field) between two pads",
    ),
    "gaps": Family(
        scene="gaps",
        params={
            "gap": Param(0.08, 0.0, 0.4, "width of each gap [m]"),
            "pad": Param(0.3, 0.1, 1.0, "length of the inner pads [m]"),
        },
        difficulty="gap",
        build=_gaps,
        doc="five flat pads separated by gaps (terrains.builders.gaps)",
    ),
    "rough": Family(
        scene="rough",
        params={
            "height": Param(1.0, 0.0, 2.0, "scale of the block heights (LittleDog's scene 0.5)"),
            "tilt": Param(0.12, 0.0, 0.4, "blocks pitched by up to this [rad]"),
            "mu_lo": Param(0.5, 0.05, 2.0, "each region's μ is drawn from [mu_lo, mu_hi]"),
            "mu_hi": Param(0.5, 0.05, 2.0, "(mu_hi below mu_lo counts as mu_lo)"),
        },
        difficulty="height",
        build=_rough,
        doc="rough blocks and flat stretches (terrains.builders.rough), μ per region",
    ),
    "stairs": Family(
        scene="stairs",
        params={
            "rise": Param(0.04, 0.0, 0.15, "riser height [m]"),
            "run": Param(0.3, 0.1, 0.6, "tread length [m]"),
            "steps": Param(4, 1, 8, "number of stairs", integer=True),
        },
        difficulty="rise",
        build=_stairs,
        doc="stairs up to a landing (terrains.builders.stairs)",
    ),
    "tilted_blocks": Family(
        scene="tilted_blocks",
        params={"angle": Param(0.15, 0.0, 0.5, "tilt of the two blocks [rad]")},
        difficulty="angle",
        build=_tilted,
        doc="two tilted blocks between flat ground (terrains.builders.tilted_blocks)",
    ),
    "detour": Family(
        scene="flat",
        params={
            "hole": Param(0.8, 0.3, 1.5, "length of the hole across the straight walk [m]"),
            "bridge": Param(0.55, 0.3, 1.0, "width of the bridge beside it [m]"),
        },
        difficulty="hole",
        build=_detour,
        doc="a hole across the straight walk, a bridge beside it on a random side "
        "(terrains.builders.detour)",
    ),
    "plates": Family(
        scene="rough",
        params={
            "tilt": Param(0.2, 0.0, 0.5, "each plate tilted by up to this, any direction [rad]"),
            "step": Param(0.02, 0.0, 0.08, "plate centres raised by up to this [m]"),
            "mu_lo": Param(0.35, 0.05, 2.0, "each region's μ is drawn from [mu_lo, mu_hi]"),
            "mu_hi": Param(0.6, 0.05, 2.0, "(mu_hi below mu_lo counts as mu_lo)"),
            "plate": Param(0.22, 0.1, 0.5, "side of a square plate [m]"),
            "gap": Param(0.02, 0.005, 0.15, "gap between neighbouring plates [m]"),
            "length": Param(1.4, 0.5, 2.5, "length of the plate field [m]"),
        },
        difficulty="tilt",
        build=_plates,
        doc="rough tilted plates (terrains.builders.plates), three rows, μ per plate",
    ),
    "zigzag": Family(
        scene="stepping_stones",
        params={
            "angle": Param(0.5, 0.0, 0.9, "the zigzag's legs head ±this from +x [rad]"),
            "legs": Param(3, 1, 5, "legs of the zigzag", integer=True),
            "leg": Param(0.6, 0.3, 1.0, "length of a leg along x [m]"),
            "stone_size": Param(0.22, 0.1, 0.4, "length of a stone along x [m]"),
            "gap": Param(0.04, 0.01, 0.15, "gap between consecutive stones [m]"),
            "width": Param(0.5, 0.3, 0.8, "width of a stone across the walk [m]"),
            "height": Param(0.02, 0.0, 0.06, "stones raised by up to this [m]"),
            "goal_yaw": Param(0.0, -1.6, 1.6, "the goal's yaw [rad]"),
        },
        difficulty="angle",
        build=_zigzag,
        doc="stepping stones along a zigzag turning left and right, the first turn's side "
        "drawn per case (terrains.builders.zigzag)",
    ),
    "turn": Family(
        scene="turn_90",
        params={
            "angle": Param(1.57, 0.3, 3.1416, "turn in place by this, left or right [rad]"),
            "stones": Param(1, 0, 1, "0: flat ground, 1: stepping stones", integer=True),
            # the smallest stones and gaps over the widest ground make at most 133 regions
            # (the scenario allows 200)
            "stone_size": Param(0.2, 0.12, 0.4, "side of a square stone [m]"),
            "gap": Param(0.03, 0.02, 0.12, "gap between stones [m]"),
            "height": Param(0.02, 0.0, 0.05, "stones raised by up to this [m]"),
            "radius": Param(0.5, 0.35, 0.7, "the ground reaches this far around the start [m]"),
        },
        difficulty="angle",
        build=_turn,
        doc="a turn in place on flat ground or stones, the goal at the start rotated left or "
        "right (terrains.builders.turn_ground)",
    ),
}

#: every family parameter name (the results table has one column per name, ``p_<name>``)
PARAM_NAMES: list[str] = sorted({n for f in FAMILIES.values() for n in f.params})


def default_params(family: str, robot: str) -> dict[str, float]:
    """The family's parameter defaults for ``robot`` (a built-in scene's per-robot builder
    settings, e.g. LittleDog's rough blocks at half height, are the defaults there)."""
    fam = FAMILIES[family]
    out = {k: float(p.default) for k, p in fam.params.items()}
    scene_kw = builtin.SCENES[fam.scene].get("builder_kwargs", {}).get(robot, {})
    out.update({k: float(v) for k, v in scene_kw.items() if k in out})
    return out


def scenario_for(
    family: str, params: dict[str, float], robot: str, seed: int, *, name: str
) -> dict:
    """The scenario document (a plain dict) of one case of ``family`` for ``robot``:
    ``params`` (every parameter given; :func:`default_params` fills the rest) at the robot's
    scale, the builder's random draws from ``seed``; goal, friction, costs and solver from
    the family's built-in scene, the horizon automatic (the planner sizes it from the trunk's
    route, as for the built-ins; the sweep's ``max_footsteps`` can set one)."""
    fam = FAMILIES[family]
    p = default_params(family, robot) | {k: float(v) for k, v in params.items()}
    base = builtin.build(fam.scene, robot)
    s = builtin.ROBOT_SCALE[robot]
    regions, goal = fam.build(p, s, seed, robot)
    gx, gy, gyaw = goal if isinstance(goal, tuple) else (goal, 0.0, fam.goal_yaw)
    base.update(
        name=name,
        description=f"sweep case: {fam.doc}; "
        + ", ".join(f"{k}={v:g}" for k, v in sorted(p.items())),
        regions=regions,
        goal={"xy": [gx * s, gy * s], "yaw": gyaw},
        max_footsteps=None,
    )
    return base
