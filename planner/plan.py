"""The plan document (``legstudio.plan/1``): what the planner returns.

The initial stance comes first (phase 0), then every planned step in plan order; a leg's
phases strictly increase. ``motion`` and ``zmp`` are the stage-2 outputs (``None`` when the
motion stage was not run or failed); ``swings`` the planned swing of every step of the motion
(empty in older plans and without a motion). Units: m, rad, s, kg, N.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from planner.scenario import Scenario

PLAN_FORMAT = "legstudio.plan/1"

Status = Literal["optimal", "feasible", "infeasible", "error"]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Vec4 = Annotated[list[float], Field(min_length=4, max_length=4)]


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


class Swing(Doc):
    """One planned swing (planner/swing_plan.py): the foot-sphere centre from lift-off to
    touch-down. Between the waypoints ``x, y`` follow ``swing_blend`` of the time progress from
    the first waypoint to the last, and ``z`` the unplanned swing's bump through the end points
    and the middle waypoint plus the clamped cubic spline through the other waypoints' heights
    above it (``planner.swing.planned_swing_point``)."""

    leg: str
    from_footstep: int  # index into footsteps of the lift-off foothold (-1: none matches)
    to_footstep: int  # ... of the touch-down foothold
    t0: float  # lift-off [s]
    t1: float  # touch-down [s]
    waypoints: list[Vec4]  # [t, x, y, z] [s, m], the first at t0, the last at t1
    clearance_foot: float | None = None  # [m] least foot-sphere clearance while moving
    clearance_shank: float | None = None  # [m] ... of the leg's other collision shapes
    clear: bool = True  # every sample kept the planner's margin (stats.swing_margin_m)
    raised: float = 0.0  # [m] largest change of a waypoint's height from the unplanned shape
    reach_error: float = 0.0  # [m] largest leg-IK miss of the swing's foot (out of reach)
    note: str = ""  # why it is not clear
    # [m] least shank clearance of this leg standing on the touch-down foothold, until its
    # next lift-off (the swing cannot change it; reported, not planned)
    clearance_stance_shank: float | None = None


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
    # "time_limit" when a stage-1 chunk stopped at its limit; "fast_search" when a chunk's
    # fast search stopped at its limit and SCIP's default search finished it (both: the plan
    # depends on the machine's speed)
    stopped_by: str | None = None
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
    # the swing planner (planner/swing_plan.py): time, margin, swings raised and not clear
    swing_plan_s: float = 0.0
    swing_margin_m: float | None = None
    swings_raised: int = 0
    swings_unclear: int = 0
    # the stance repair (planner/stance_repair.py): footholds moved off a neighbour a standing
    # shank touched, the re-plans run, and the wall time they took [s] (stage 1's time above
    # is the returned plan's own)
    stance_repairs: int = 0
    stance_repair_rounds: int = 0
    stance_repair_s: float = 0.0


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
    # per step of the motion, its planned swing (empty: none planned, the old shape is used)
    swings: list[Swing] = []
