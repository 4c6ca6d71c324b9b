"""Stage-2 parameters: one documented object (TOWR ``Parameters`` style).

Tuning guide: ``weight_margin`` (c_ε) against ``weight_acceleration`` (c_a) sets how hard the
CoM works for margin — raise c_a for smoother, slower CoM motion. ``weight_angular`` (c_k)
penalises the robust bound s on |k_G|_1; the margin can be bought with angular-momentum rate,
so lowering c_k trades "natural" motion for margin. ``com_ellipsoid`` (thesis §5.3.1: 1.0 ×
1.0 × 0.5 cm) is the robust set B_r around the nominal r*; the CoM is kept inside it in the
final pass, so it also bounds how far the last pass may move the CoM from the first.

Defaults: c_k = 1000 keeps |k_G|_1 small enough for a level trunk to realise (c_k = 1 asked
for ~13 rad/s of trunk pitch on flat ground); ``weight_reach`` = 100 [1/m] zeroes the reach
slack wherever the footholds allow without driving margins to 0 (docs/design-notes.md,
"weight_angular, weight_reach"). The penalty is not exact for a heavy robot (the margin it
competes with is a force), hence ``kinematics.reach_bound``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.scenario import MotionSettings

#: CoM-jerk weight per newton of robot weight [s⁶/(m² N)] (go2 1.1e-3, LittleDog 1.9e-4,
#: hexapod 1.3e-4): per newton, as the margin it competes with is a force; it stops violent
#: one-knot transfers (docs/design-notes.md, "JERK_PER_NEWTON").
JERK_PER_NEWTON = 7e-6


#: stage 2's constraint families in assembly order (TOWR's ``constraints_`` list): each name
#: is a function of :mod:`.problem` or :mod:`.kinematics` appending its rows
#: (``planner.motion._assemble``).
FAMILIES = (
    "integration",  # problem.integration: piecewise-linear r̈ and k̇_O between knots
    "rest",  # problem.rest: at rest over the first and the last stance
    "cwc_margin",  # problem.cwc_margin: eq. 4.8, the wrench in the CWC with margin ε_k
    "height_band",  # problem.height_band: |r_z − z*| ≤ height_band
    "reach",  # kinematics.reach: stance feet in their reach polygons (Dai & Tedrake 2016)
    "leg_length",  # kinematics.leg_length: feet within the legs' length of their hips
    "swing_reach",  # kinematics.swing_reach: swing feet in their reach polygons (RA-L 2018)
    "swing_leg_length",  # kinematics.swing_leg_length: swing feet within the legs' length
    "reach_bound",  # kinematics.reach_bound: σ_k ≤ σ*_k + reach_tolerance
    "reach_slack",  # kinematics.reach_slack: σ_k ≥ 0 (always: σ is in every layout)
    "angular_momentum_bound",  # problem.angular_momentum_bound: eq. 4.9, |k_G|_1 ≤ s_k
    "com_ellipsoid",  # problem.com_ellipsoid: eq. 4.9, the CoM in B_r around r*
    "worst_margin",  # problem.worst_margin: ε_min ≤ ε_k (the max-min term)
    "torque_limits",  # actuation.torque_limits: |J_eᵀ(q_nom) f_e| ≤ τ_max (RA-L 2018)
)
#: known families left out by default (:meth:`MotionParams.with_families` adds them):
#: ``swing_reach`` costs go2 its margin on the built-ins (docs/motion.md, "Swing reach and
#: torque limits")
OFF_BY_DEFAULT = ("swing_reach",)
#: the families of a default scenario's stage 2
DEFAULT_FAMILIES = tuple(f for f in FAMILIES if f not in OFF_BY_DEFAULT)
#: the kinematic families (off when the scenario's ``motion.reach_fraction`` is null)
KINEMATIC_FAMILIES = ("reach", "leg_length", "swing_reach", "swing_leg_length", "reach_bound")

_SETTINGS = MotionSettings()  # the planner's defaults, one place (planner/scenario.py)


@dataclass(frozen=True, kw_only=True)
class MotionParams:
    """Numbers of the motion SOCP (thesis eq. 4.8–4.10), units on every field.

    :meth:`from_settings` makes them from a scenario and a robot; the defaults here are the
    planner's (a scenario's defaults, :class:`MotionSettings`). The three robot-dependent
    numbers (``com_height``, ``height_band``, ``weight_jerk``) have no default.

    Attributes:
        dt: knot spacing [s].
        swing_duration: one gait phase's swing [s] (rounded to whole knots, ≥ 1).
        transfer_duration: all-feet-down transfer after each swing [s] (rounded to whole
            knots, may be 0): the touch-down instant plus the time to shift the load before
            the next lift-off, as in the gait diagram of thesis fig. 4.3 (phases do not overlap).
        rest_duration: all-feet-down time at the start and the end [s].
        friction_edges: n_e edges per linearised friction cone.
        margin_lower_bound: ε_L of eq. 4.8 [N, N m].
        com_ellipsoid: semi-axes of B_r (eq. 4.9) [m], (3,).
        first_pass_radius: radius of the CoM set of the first pass around the footstep-based
            nominal r* [m]; the second pass re-centres B_r on the first pass' CoM.
        height_band: the CoM stays within ± this of the nominal height over the stance [m]
            (:mod:`.kinematics`; from settings: ``MotionSettings.height_band`` or 0.25 × the
            smallest leg ``reach_radius``).
        families: the constraint families of the SOCP, in assembly order (:data:`FAMILIES`;
            by default :data:`DEFAULT_FAMILIES`); without :data:`KINEMATIC_FAMILIES` it is the
            pre-kinematics formulation.
        reach_fraction: every stance foot stays within this fraction of its leg's reach
            polygon from the trunk implied by the CoM (family ``reach``).
        com_height: CoM height above the mean foot height [m].
        weight_angular, weight_acceleration, weight_margin: c_k, c_a, c_ε of eq. 4.10.
        weight_worst_margin: weight of the worst knot's margin ε_min per knot (the objective
            gets ``− weight · K · ε_min``), a max-min term beside eq. 4.10's sum; 0 is the
            thesis' objective. Without it the sum may leave one knot at ε_L (measured).
        weight_reach: exact L1 penalty per knot on the reach slack [1/m] (kinematics.py):
            large enough that the slack is 0 whenever the footholds allow it (for LittleDog
            and the hexapod; not for go2, see the module docstring).
        reach_tolerance: the reach slack of a knot is bounded by the least excess its
            footholds force plus this [m] (family ``reach_bound``).
        extension_fraction: every foot in reach stays within this fraction of its leg's
            ``max_reach`` from its hip (family ``leg_length``).
        torque_fraction: the joint torques the contact forces cost at the nominal Jacobians
            stay within this fraction of the URDF's effort limits (family ``torque_limits``,
            planner/motion/actuation.py) [-].
        weight_jerk: weight on the CoM jerk ``|(r̈_k+1 − r̈_k)/dt|²`` [s⁶/m²]; 0 is eq. 4.10.
            From settings: :data:`JERK_PER_NEWTON` times the robot's weight (the margin it
            competes with is a force).
    """

    dt: float = _SETTINGS.dt
    swing_duration: float = _SETTINGS.swing_duration
    transfer_duration: float = _SETTINGS.dt  # one knot: the touch-down instant
    rest_duration: float = _SETTINGS.swing_duration
    friction_edges: int = _SETTINGS.friction_edges
    margin_lower_bound: float = _SETTINGS.margin_lower_bound
    com_ellipsoid: tuple[float, float, float] = (0.01, 0.01, 0.005)
    first_pass_radius: float = 0.25
    height_band: float
    families: tuple[str, ...] = DEFAULT_FAMILIES
    reach_fraction: float = 1.0
    com_height: float
    weight_angular: float = _SETTINGS.weight_angular
    weight_acceleration: float = _SETTINGS.weight_acceleration
    weight_margin: float = _SETTINGS.weight_margin
    weight_worst_margin: float = 0.25 * _SETTINGS.weight_margin
    weight_reach: float = 100.0
    reach_tolerance: float = 0.005
    extension_fraction: float = 1.0
    torque_fraction: float = 1.0
    weight_jerk: float

    def __post_init__(self) -> None:
        unknown = [f for f in self.families if f not in FAMILIES]
        if unknown:
            raise ValueError(f"MotionParams.families: unknown {unknown} (known: {FAMILIES})")
        if "reach_slack" not in self.families:
            raise ValueError("MotionParams.families: 'reach_slack' is required (σ_k ≥ 0)")

    def has(self, family: str) -> bool:
        """Whether the constraint ``family`` is in the SOCP."""
        return family in self.families

    def without(self, *families: str) -> MotionParams:
        """These parameters with ``families`` left out."""
        return replace(self, families=tuple(f for f in self.families if f not in families))

    def with_families(self, *families: str) -> MotionParams:
        """These parameters with ``families`` added (in :data:`FAMILIES`' order)."""
        have = set(self.families) | set(families)
        return replace(self, families=tuple(f for f in FAMILIES if f in have))

    @classmethod
    def from_settings(cls, settings: MotionSettings, robot) -> MotionParams:
        """From the scenario's motion settings and the robot (its nominal CoM height)."""
        height = settings.com_height
        if height is None:
            height = float(robot.nominal_height + robot.com_B[2])
        band = settings.height_band
        if band is None:
            band = 0.25 * min(float(leg.reach_radius) for leg in robot.legs)
        kinematic = settings.reach_fraction is not None
        return cls(
            dt=settings.dt,
            swing_duration=settings.swing_duration,
            transfer_duration=settings.dt,
            rest_duration=settings.swing_duration,
            friction_edges=settings.friction_edges,
            margin_lower_bound=settings.margin_lower_bound,
            com_ellipsoid=tuple(float(x) for x in settings.com_ellipsoid),
            com_height=float(height),
            height_band=float(band),
            families=DEFAULT_FAMILIES if kinematic else tuple(
                f for f in DEFAULT_FAMILIES if f not in KINEMATIC_FAMILIES),
            reach_fraction=settings.reach_fraction if kinematic else 1.0,
            weight_angular=settings.weight_angular,
            weight_acceleration=settings.weight_acceleration,
            weight_margin=settings.weight_margin,
            weight_worst_margin=0.25 * settings.weight_margin,
            weight_jerk=JERK_PER_NEWTON * float(robot.mass) * 9.81,
        )  # fmt: skip

    @classmethod
    def for_robot(cls, robot, **overrides) -> MotionParams:
        """The planner's defaults for ``robot`` (a default scenario's), with ``overrides``."""
        return replace(cls.from_settings(MotionSettings(), robot), **overrides)

    def knots(self, duration: float) -> int:
        """Whole knot intervals in ``duration`` seconds."""
        return int(np.round(duration / self.dt))
