"""The scenario document (``legstudio.scenario/1``): what a user asks the planner for.

Pydantic models with strict types: booleans are not numbers, floats are finite, sizes are
bounded, unknown fields are refused. Field errors name the field (``regions.3``) and the
reason. Geometry is validated here (convex, planar, counter-clockwise regions) so that an
invalid scenario is rejected before anything is solved.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

import robots
from terrains.region import ConvexRegion, RegionError

SCENARIO_FORMAT = "legstudio.scenario/1"

MAX_REGIONS = 200
MAX_VERTICES = 64
#: two regions that overlap seen from above may differ in height there by at most this [m]
HIDDEN_STEP_TOL = 0.005
MAX_FOOTSTEPS = 240
COORD_LIMIT = 1000.0  # [m] coordinates beyond this are refused as nonsense

Coord = Annotated[float, Field(ge=-COORD_LIMIT, le=COORD_LIMIT)]
Point3 = Annotated[list[Coord], Field(min_length=3, max_length=3)]
Point2 = Annotated[list[Coord], Field(min_length=2, max_length=2)]
Angle = Annotated[float, Field(ge=-4 * math.pi, le=4 * math.pi)]  # [rad]


class StrictModel(BaseModel):
    model_config = ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, validate_default=True
    )


class RegionSpec(StrictModel):
    """A convex planar footstep region: vertices CCW seen from above, optional own μ."""

    vertices: Annotated[list[Point3], Field(min_length=3, max_length=MAX_VERTICES)]
    mu: Annotated[float, Field(gt=0, le=10)] | None = None

    @model_validator(mode="after")
    def _geometry(self) -> RegionSpec:
        try:
            ConvexRegion.from_vertices(self.vertices, self.mu if self.mu is not None else 1.0)
        except RegionError as e:
            raise ValueError(str(e)) from None
        return self


class Pose2(StrictModel):
    """A planar pose: base position ``xy`` [m] and yaw [rad] (counter-clockwise from +x)."""

    xy: Point2
    yaw: Angle = 0.0


class Costs(StrictModel):
    """Stage-1 objective weights (thesis eq. 3.14–3.16, 4.6–4.7). Tuning guide:

    the goal weight dominates; the trim reward must exceed the marginal displacement and
    duration cost of one extra step or the plan will not shorten; raise ``terrain`` to make
    the gait crawl (more legs in support) earlier on rough ground.
    """

    # Q_goal on final footholds [1/m^2]; 5000 makes a 2 cm miss (2 per foot) outweigh saving
    # a step (trim 1 + duration), so plans reach the goal instead of stopping ~10 cm short
    goal: Annotated[float, Field(ge=0, le=1e6)] = 5000.0
    # weight on the final yaw error [1/rad^2]; ~ goal x 4 feet x (0.12 m lever)^2, so a yaw
    # miss costs what the same miss of the feet would
    goal_yaw: Annotated[float, Field(ge=0, le=1e6)] = 300.0
    trim: Annotated[float, Field(ge=0, le=1e6)] = 1.0  # reward per trimmed footstep (q_t = -trim)
    displacement: Annotated[float, Field(ge=0, le=1e6)] = 1.0  # Q_r on contact-centre steps
    duration: Annotated[float, Field(ge=0, le=1e6)] = 0.05  # c_t per phase index
    terrain: Annotated[float, Field(ge=0, le=1e6)] = 1.0  # Q_u on the roughness products u
    roughness_threshold: Annotated[float, Field(gt=0, le=1.0)] = 0.02  # γ_z [m]


class MotionSettings(StrictModel):
    """Stage-2 settings (thesis eq. 4.8–4.10, §5.3.1)."""

    dt: Annotated[float, Field(ge=0.02, le=0.5)] = 0.1  # knot spacing [s]
    # one phase's swing [s]; when not given, the robot's (RobotModel.swing_duration, filled in
    # by Scenario's validator: LittleDog / hexapod 0.2 s, go2 0.4 s)
    swing_duration: Annotated[float, Field(ge=0.1, le=3.0)] = 0.4
    friction_edges: Annotated[int, Field(ge=3, le=16)] = 4  # n_e edges per cone
    margin_lower_bound: Annotated[float, Field(ge=0, le=1e3)] = 0.0  # ε_L [N, N m]
    com_ellipsoid: Annotated[
        list[Annotated[float, Field(gt=0, le=1.0)]], Field(min_length=3, max_length=3)
    ] = [0.01, 0.01, 0.005]  # semi-axes [m]
    weight_angular: Annotated[float, Field(ge=0, le=1e6)] = 1000.0  # c_k (tuning: params.py)
    weight_acceleration: Annotated[float, Field(ge=0, le=1e6)] = 0.01  # c_a
    weight_margin: Annotated[float, Field(ge=0, le=1e6)] = 1.0  # c_ε
    com_height: Annotated[float, Field(gt=0, le=5.0)] | None = (
        None  # [m] above feet; None = robot's
    )
    # stance feet within this fraction of their reach polygon from the planned trunk
    # (planner/motion/kinematics.py); None = no kinematic constraint in stage 2
    reach_fraction: Annotated[float, Field(gt=0, le=1.0)] | None = 1.0
    # |CoM height - nominal| bound [m]; None = 0.25 x the robot's smallest reach radius
    height_band: Annotated[float, Field(gt=0, le=1.0)] | None = None
    enabled: bool = True


#: the automatic stage-1 budget's ceiling (``SolverSettings.time_limit_s`` null) [s]: the
#: planner sizes the budget from the walk (planner/footsteps/plan.py auto_budget); here, so
#: that the job runner can bound a job without importing the solvers
AUTO_BUDGET_MAX_S = 900.0


class SolverSettings(StrictModel):
    """Solver choice and limits. ``name='auto'`` picks Gurobi, then MOSEK, then SCIP."""

    name: Literal["auto", "scip", "gurobi", "mosek", "highs"] = "scip"
    # wall time of the whole stage 1 [s]; null (the default): automatic, from the robot and the
    # trunk's route (planner/footsteps/plan.py auto_budget; plan stats.solver_settings says
    # what was used)
    time_limit_s: Annotated[float, Field(gt=0, le=3600)] | None = None
    mip_gap: Annotated[float, Field(ge=0, le=1.0)] = 1e-3  # relative optimality gap
    threads: Annotated[int, Field(ge=1, le=64)] = 2
    # receding horizon: steps per chunk; null: automatic (two gait cycles) with "anytime",
    # one MIQP over the whole horizon with "exact"
    chunk_footsteps: Annotated[int, Field(ge=1, le=MAX_FOOTSTEPS)] | None = None
    # "anytime": a complete plan from first answers (integers chosen without branching, one
    # QP per chunk), then each chunk's MIQP improving it, the first answer kept where the MIQP
    # fails or the time runs out; "exact": the MIQPs only (the thesis' path)
    strategy: Literal["anytime", "exact"] = "anytime"


def known_robot(robot_id: str) -> str:
    """``robot_id`` if it names a built-in robot, else ValueError listing them (the one check of
    every document's ``robot`` field)."""
    if robot_id not in robots.available():
        raise ValueError(
            f"unknown robot {robot_id!r}; built-in robots are {', '.join(robots.available())}"
        )
    return robot_id


class TerrainRef(StrictModel):
    """The surface a scenario's regions were segmented from (``legstudio terrain``,
    docs/terrain.md), so a plan can be checked on the real surface rather than on its
    regions. Optional: a scenario of hand-drawn regions has none."""

    # the terrain file, relative to the scenario file's folder (or absolute)
    file: Annotated[str, Field(min_length=1, max_length=1000)]
    kind: Literal["heightmap", "mesh"]
    resolution: Annotated[float, Field(gt=0, le=10.0)]  # cell size of the heightmap [m]
    origin: Point2  # world (x, y) of the centre of cell H[0, 0] [m]
    z_scale: Annotated[float, Field(gt=0, le=1.0)] = 0.001  # 16-bit PNG: [m] per count
    z_offset: Coord = 0.0  # 16-bit PNG: height of count 0 [m]
    # SHA-256 of the file's bytes (hex): the surface segmented, or not
    sha256: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")] | None = None


class Scenario(StrictModel):
    """A planning request: robot, terrain, start, goal, horizon, costs and settings."""

    format: Literal["legstudio.scenario/1"] = SCENARIO_FORMAT
    name: Annotated[str, Field(max_length=200)] = "untitled"
    description: Annotated[str, Field(max_length=4000)] = ""
    robot: str
    regions: Annotated[list[RegionSpec], Field(min_length=1, max_length=MAX_REGIONS)]
    friction: Annotated[float, Field(gt=0, le=10)] = 1.0
    start: Pose2
    goal: Pose2
    # the horizon [steps]; null (the default): automatic, from the trunk's route over the
    # regions (planner/footsteps/route.py; plan stats.max_footsteps says what was used)
    max_footsteps: Annotated[int, Field(ge=1, le=MAX_FOOTSTEPS)] | None = None
    costs: Costs = Costs()
    motion: MotionSettings = MotionSettings()
    solver: SolverSettings = SolverSettings()
    # the source surface of segmented regions; left out of the document when there is none
    terrain: TerrainRef | None = Field(default=None, exclude_if=lambda v: v is None)

    @field_validator("regions")
    @classmethod
    def _no_hidden_surfaces(cls, v: list[RegionSpec]) -> list[RegionSpec]:
        from terrains.region import hidden_step

        geo = [ConvexRegion.from_vertices(r.vertices, 1.0) for r in v]
        for j in range(len(geo)):
            for i in range(j):
                dz = hidden_step(geo[i], geo[j])
                if dz > HIDDEN_STEP_TOL:
                    raise ValueError(
                        f"regions.{j} overlaps regions.{i} (seen from above) with surfaces up to "
                        f"{100 * dz:.1f} cm apart: the lower one is covered there and a foot "
                        "planned on it would land on the higher one; cut the lower region back "
                        "to the higher one's edge (split it into convex pieces around it)"
                    )
        return v

    @field_validator("robot")
    @classmethod
    def _known_robot(cls, v: str) -> str:
        return known_robot(v)

    @model_validator(mode="after")
    def _robot_swing_duration(self) -> Scenario:
        if "swing_duration" not in self.motion.model_fields_set:
            self.motion = self.motion.model_copy(
                update={"swing_duration": robots.load(self.robot).swing_duration}
            )
            self.motion.model_fields_set.add("swing_duration")
        return self

    def region_objects(self) -> list[ConvexRegion]:
        """The regions as geometry, each with its own μ or the scenario's friction."""
        return [
            ConvexRegion.from_vertices(r.vertices, r.mu if r.mu is not None else self.friction)
            for r in self.regions
        ]
