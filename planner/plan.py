"""The plan document (``legstudio.plan/1``): what the planner returns.

The initial stance comes first (phase 0), then every planned step in plan order; a leg's
phases strictly increase. ``motion`` and ``zmp`` are the stage-2 outputs (``None`` when the
motion stage was not run or failed). Units: m, rad, s, kg, N.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from planner.scenario import Scenario

PLAN_FORMAT = "legstudio.plan/1"

Status = Literal["optimal", "feasible", "infeasible", "error"]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]


class Doc(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Footstep(Doc):
    leg: str
    position: Vec3  # [m] world
    yaw: float  # trunk yaw of the cycle this step belongs to [rad]
    region: int  # index into scenario.regions
    phase: int  # 0 for the initial stance; >= 1 for planned steps


class ContactForce(Doc):
    leg: str
    position: Vec3  # [m]
    normal: Vec3  # unit
    mu: float
    force: Vec3  # [N] world, exerted by the ground on the foot


class Motion(Doc):
    mass: float  # [kg]
    t: list[float]  # [s]
    com: list[Vec3]  # [m]
    com_velocity: list[Vec3]  # [m/s]
    com_acceleration: list[Vec3]  # [m/s^2]
    angular_momentum: list[Vec3]  # centroidal k_G, about the CoM, world axes [N m s]
    angular_momentum_rate: list[Vec3] | None = None  # d k_G/dt [N m]
    angular_momentum_bound: list[float] | None = None  # s, the robust bound on |k_G|_1 [N m s]
    cwc_margin: list[float]  # [N, N m] per knot
    contacts: list[list[ContactForce]]  # per knot, the feet in contact
    phase_of_knot: list[int] | None = None  # gait phase index active at each knot
    margin_definition: str = ""  # how the margin is normalised (see planner/cwc.py)


class Zmp(Doc):
    t: list[float]
    com: list[Vec3]
    com_acceleration: list[Vec3]
    zmp: list[Vec3]
    cwc_margin: list[float]


class Stats(Doc):
    footstep_solve_s: float = 0.0
    footstep_build_s: float = 0.0
    motion_solve_s: float = 0.0
    motion_build_s: float = 0.0
    integer_variables: int = 0
    solver: str = ""
    gap: float | None = None
    objective: float | None = None
    # reproducibility (issue 17): what ran, and what stopped it
    solver_settings: dict[str, Any] = {}  # MIQP solver name, version, limits, seed, params
    numerics: dict[str, Any] = {}  # the floating-point environment (numerics.report())
    stopped_by: str | None = None  # "time_limit" when a stage-1 chunk stopped at its limit
    chunks: list[dict[str, Any]] = []  # stage 1 per chunk: steps, status, gap, times, polish
    # anytime stage 1 (issue 11): footstep_solve_s is the wall time from the start of stage 1
    # to the returned plan; first_solution_s to the first complete plan (first answers)
    strategy: str = "exact"  # scenario.solver.strategy as run
    first_solution_s: float | None = None  # [s]
    incumbents: list[dict[str, Any]] = []  # {t [s], objective, gap} per plan found, in order
    goal_error_m: float | None = None  # [m] final stance centre to the goal stance centre
    goal_yaw_error: float | None = None  # [rad] |final yaw - goal yaw|
    # the horizon used [steps]: scenario.max_footsteps, or the automatic one where it is null
    max_footsteps: int | None = None
    # the trunk's route over the regions (planner/footsteps/route.py): length_m, cycles,
    # straight (goal in sight from the start), waypoints, resolution_m, build_s; null: none
    route: dict[str, Any] | None = None


class Plan(Doc):
    format: Literal["legstudio.plan/1"] = PLAN_FORMAT
    status: Status
    message: str = ""
    robot: str
    legs: list[str]
    scenario: Scenario
    footsteps: list[Footstep] = []
    motion: Motion | None = None
    zmp: Zmp | None = None
    stats: Stats = Stats()
