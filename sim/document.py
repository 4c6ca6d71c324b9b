"""The check document (``legstudio.check/1``) and the check's settings.

Contract fields (docs/contract.md): ``ok``, ``reached_goal``, ``fell``, ``max_foothold_error_m``,
``max_slip_m``, ``sim_time_s``, ``wall_time_s``, ``recording``. The rest are additions: why it
failed, the thresholds used, per-touchdown errors, the tracked motion and the base error at the
end. The recording format is documented in :mod:`sim.check`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

CHECK_FORMAT = "legstudio.check/1"
GOAL_FRACTION = 0.6  # default goal tolerance / nominal trunk height
FOOTHOLD_FRACTION = 0.2  # default foothold tolerance / nominal trunk height
SLIP_FRACTION = 0.15  # default slip tolerance / nominal trunk height


class CheckSettings(BaseModel):
    """Verdict thresholds and run rates, with documented defaults.

    The three distance thresholds default (``None``) to fractions of the robot's nominal
    trunk height ``h`` (the built-in scenes are scaled with the robot: go2's are twice
    LittleDog's): goal ``0.6 h``, foothold ``0.2 h``, slip ``0.15 h`` -- for LittleDog
    (h = 0.15 m) 9 cm, 3 cm and 2.2 cm; hexapod (0.108 m) 6.5, 2.2 and 1.6 cm; go2 (0.335 m)
    20, 6.7 and 5 cm. :meth:`resolved` fills them in; the check document echoes the numbers
    used.

    Attributes:
        goal_tolerance_m: the final trunk x-y must lie within this of the scenario goal [m].
        goal_yaw_tolerance: the final trunk yaw within this of the goal yaw [rad].
        fall_height_fraction: a fall is the trunk origin dropping below this fraction of the
            robot's nominal height above the local terrain (the mean height of the planned
            stance feet), at any time; any robot geom other than a foot touching the terrain,
            or the trunk tilting beyond ``fall_tilt``, is a fall too.
        fall_tilt: largest trunk tilt (angle of its z axis from vertical) [rad].
        foothold_tolerance_m: largest accepted distance between a planned foothold and the
            foot's actual touch-down point [m].
        slip_tolerance_m: largest accepted sliding of a foot while in planned stance [m].
        settle_s: time standing at the plan's first reference before the plan clock starts [s].
        hold_s: time holding the final reference after the plan ends [s].
        control_hz: controller rate [Hz] (MuJoCo steps at the scene's 1 ms in between).
        record_hz: recording (display) rate [Hz].
        push_seed: ``None`` (default) runs the plan as it is; an integer starts the trunk with
            a random horizontal velocity of ``push_velocity`` [m/s] in a direction drawn from
            this seed -- a small, reproducible disturbance, so repeated checks with different
            seeds measure how robust a verdict is (:func:`sim.check.check_robustness`).
        push_velocity: speed of that push [m/s].
        push_kind: ``"start"`` the trunk starts with that velocity (before the settle, every
            foot standing: the stance absorbs it, docs/check.md); ``"walk"`` a horizontal force
            on the trunk for :data:`sim.check.WALK_PUSH_S` at a time drawn from the seed in the
            middle 60 % of the plan, of the size that gives the whole robot ``push_velocity``
            (``m v / WALK_PUSH_S``) -- a shove mid-walk, often during a two-foot support.
        stance_control: how stance forces are commanded: ``"qp"`` the stance QP (friction
            cones with the regions' μ, torque limits, tracking the plan's centroidal wrench;
            :mod:`sim.stance_qp`), ``"jt"`` the planned forces plus a least-squares
            correction projected into the cones (the check's law before 2026-12-18).
        early_touch: a swinging foot that touches the terrain in the second half of its swing:
            ``"drive"`` (default) it follows the rest of its swing regardless; ``"hold"`` its
            joint target is raised to where it touches, so the leg is not driven on into the
            ground (:meth:`sim.controller.TrackingController._early_touch`). Measured in
            docs/check.md, "Early touch-downs": LittleDog passes more often with "hold", go2's
            ZMP walks far less often, so the default stays the one the studies used.
        trunk_attitude: the trunk's attitude reference: ``"level"`` (default) the planned
            trunk, level at the cycle yaw; ``"full"`` turned against the swing legs' angular
            momentum (:func:`sim.controller.trunk_attitude`) and tilted onto the plane of the
            feet (:func:`sim.controller.terrain_attitude`), the default before 2026-12-24;
            ``"momentum"`` or ``"terrain"`` one of them. Measured in docs/check.md, "Trunk
            attitude".
        swing_inertia: the swinging legs' joint torques carry their inertial feed-forward
            ``M_ll qdd_ref`` on top of gravity and Coriolis (computed torque;
            :meth:`sim.controller.TrackingController._swing_inertia`); False: the check's law
            before 2026-12-25, the PD alone accelerating the leg. Measured in docs/check.md,
            "Swing tracking".
        swing_tracking: where a swinging foot's joint target puts it: ``"trunk"`` (default)
            at its reference relative to the planned trunk pose, so it carries the trunk's
            tracking error; ``"height"`` its world height taken from the reference at the
            measured trunk pose; ``"world"`` all of its world position
            (:meth:`sim.controller.TrackingController._swing_track`).
    """

    model_config = ConfigDict(extra="forbid")

    goal_tolerance_m: Annotated[float, Field(gt=0)] | None = None
    goal_yaw_tolerance: Annotated[float, Field(gt=0)] = 0.25
    fall_height_fraction: Annotated[float, Field(gt=0, lt=1)] = 0.5
    fall_tilt: Annotated[float, Field(gt=0, le=3.2)] = 0.8
    foothold_tolerance_m: Annotated[float, Field(gt=0)] | None = None
    slip_tolerance_m: Annotated[float, Field(gt=0)] | None = None
    settle_s: Annotated[float, Field(ge=0, le=10)] = 0.3
    hold_s: Annotated[float, Field(ge=0, le=10)] = 0.5
    control_hz: Annotated[float, Field(ge=50, le=2000)] = 250.0
    record_hz: Annotated[float, Field(ge=1, le=500)] = 30.0
    push_seed: Annotated[int, Field(ge=0)] | None = None
    push_velocity: Annotated[float, Field(ge=0, le=1.0)] = 0.02
    push_kind: Literal["start", "walk"] = "start"
    stance_control: Literal["qp", "jt"] = "jt"
    early_touch: Literal["hold", "drive"] = "drive"
    trunk_attitude: Literal["full", "momentum", "terrain", "level"] = "level"
    swing_inertia: bool = True
    swing_tracking: Literal["trunk", "height", "world"] = "trunk"

    def resolved(self, nominal_height: float) -> CheckSettings:
        """A copy with every ``None`` threshold set from the robot's nominal height [m]."""
        h = float(nominal_height)
        return self.model_copy(
            update={
                "goal_tolerance_m": self.goal_tolerance_m or GOAL_FRACTION * h,
                "foothold_tolerance_m": self.foothold_tolerance_m or FOOTHOLD_FRACTION * h,
                "slip_tolerance_m": self.slip_tolerance_m or SLIP_FRACTION * h,
            }
        )


class Touchdown(BaseModel):
    """One planned touch-down and what physics did."""

    leg: str
    footstep: int  # index into plan.footsteps (-1 if the stance matched none)
    t_planned: float  # [s] plan time
    t_actual: float | None  # [s] first foot contact in the touch-down window; None = missed
    planned: list[float]  # contact point [m]
    actual: list[float]  # contact point at touch-down (or the foot's lowest point if missed)
    error_m: float  # |actual - planned| [m]


class Threshold(BaseModel):
    """One threshold of the verdict, with how far the measurement is from it (issue 17: a
    verdict that passes by 1 mm is reported as such, so tests and people can ask for margin)."""

    name: str  # "goal_error_m" | "goal_yaw_error" | "foothold_error_m" | "slip_m"
    measured: float  # [m] or [rad]
    limit: float  # the tolerance it is compared with (pass: measured <= limit)
    margin: float  # limit - measured (negative: failed by that much)
    fraction: float  # measured / limit (1.0 = on the threshold)


class Recording(BaseModel):
    """States at display rate (see :mod:`sim.check` for the format)."""

    rate_hz: float
    joint_names: list[str]
    legs: list[str]
    t: list[float]  # plan time [s] (negative while settling)
    base_position: list[list[float]]  # [m] trunk origin, world
    base_quaternion: list[list[float]]  # wxyz
    joint_positions: list[list[float]]  # [rad], joint_names order
    feet: list[list[list[float]]]  # [m] foot-sphere centres, legs order
    contacts: list[list[bool]]  # foot touches terrain, legs order
    planned_base_position: list[list[float]]  # the ghost: planned trunk origin [m]
    planned_base_yaw: list[float]  # [rad]
    planned_com: list[list[float]]  # [m]
    planned_feet: list[list[list[float]]]  # [m] reference foot-sphere centres


class CheckResult(BaseModel):
    """The verdict of a MuJoCo check of a plan."""

    format: Literal["legstudio.check/1"] = CHECK_FORMAT
    ok: bool
    reached_goal: bool
    fell: bool
    max_foothold_error_m: float
    max_slip_m: float
    sim_time_s: float
    wall_time_s: float
    recording: Recording | None = None
    # additions
    motion: Literal["cwc", "zmp"] = "cwc"
    robot: str = ""
    reason: str = ""  # what failed (empty when ok)
    fall_reason: str = ""
    fall_time_s: float | None = None
    final_base_xy: list[float] = []
    final_base_yaw: float = 0.0
    goal_error_m: float = 0.0
    goal_yaw_error: float = 0.0
    plan_end_base_error_m: float = 0.0  # final trunk x-y vs the plan's final base x-y [m]
    max_com_error_m: float = 0.0  # largest CoM tracking error while the plan runs [m]
    max_ik_error_m: float = 0.0  # largest foot error of the reference IK (reach) [m]
    touchdowns: list[Touchdown] = []
    #: stance feet that left the ground and landed again within their stance, measured like
    #: touch-downs (``t_actual`` the landing; sim/check.py, "re-landings")
    relandings: list[Touchdown] = []
    #: what the terrain was: "regions" (the regions' prisms), "heightmap FILE" / "mesh FILE"
    #: (the scenario's source surface as a height field), or "regions: WHY" when the
    #: scenario refers to a surface that was not found
    surface: str = "regions"
    slip_per_leg_m: dict[str, float] = {}
    min_cwc_margin_planned: float | None = None
    tracked_plan: bool = False  # completed, no fall, trunk ends at the plan's end, feet in bounds
    plan_notes: list[str] = []  # what in the plan makes it hard to walk (reach, k_G, flight)
    thresholds: list[Threshold] = []  # every distance threshold: measured, limit, margin
    # the stance law run (settings.stance_control) and, for "qp", how many control ticks ended
    # how: "qp" (friction and torque rows held), "qp_no_torque" (torque rows dropped to stay
    # feasible), "infeasible" (the projected feed-forward used instead)
    stance_ticks: dict[str, int] = {}
    #: control ticks at which a swinging foot touched the terrain before its planned
    #: touch-down and was held where it touched (``settings.early_touch = "hold"``)
    early_touch_ticks: int = 0

    def threshold(self, name: str) -> Threshold:
        """The :class:`Threshold` called ``name`` (KeyError if the check did not measure it)."""
        for t in self.thresholds:
            if t.name == name:
                return t
        raise KeyError(name)

    settings: CheckSettings = CheckSettings()
