"""Stage-2 parameters: one documented object (TOWR ``Parameters`` style).

Tuning guide: ``weight_margin`` (c_ε) against ``weight_acceleration`` (c_a) sets how hard the
CoM works for margin — raise c_a for smoother, slower CoM motion. ``weight_angular`` (c_k)
penalises the robust bound s on |k_G|_1; the margin can be bought with angular-momentum rate,
so lowering c_k trades "natural" motion for margin. ``com_ellipsoid`` (thesis §5.3.1: 1.0 ×
1.0 × 0.5 cm) is the robust set B_r around the nominal r*; the CoM is kept inside it in the
final pass, so it also bounds how far the last pass may move the CoM from the first.

Tuning note (measured 2026-12-13 over stage-1 footsteps of the built-in scenes, with the
kinematic family on): c_k = 1 (the former default) planned max |k_G|_1 of 0.25 N m s on
flat-littledog (~13 rad/s of trunk pitch, which the level-trunk tracker cannot realise) and
0.51 on rough-littledog; c_k = 1000 (the default now) gives 0.009 N m s on flat and rough
LittleDog, 0.008 flat hexapod, 0.05 flat go2, with min CWC margins 1.10 (flat LittleDog),
1.50 (flat hexapod), 18.6 (flat go2) and 0.07 on rough μ = 0.5 LittleDog, where the ZMP
baseline over the same footsteps has 85 of 174 knots negative (min −2.84; 12 below −0.05):
the thesis' comparison holds. c_k = 1e4 pushes the flat margin to 0.07. ``weight_reach`` 100 [1/m]:
1e4 drove one rough knot's margin to exactly 0 to shave millimetres of unavoidable reach
excess; 100 keeps it positive and the excess within 0.5 cm of the 1e4 plan. The penalty is
not exact for a heavy robot (the margin it competes with is a force): go2's stepping-stone
plan keeps 6 cm of excess at knots where a reachable trunk existed. Tried 2026-12-14 and
reverted: 100 per newton of weight (go2 15 800, LittleDog 2 700) removed the excess but made
the motions violent (LittleDog stones: max |a_z| 5.6 -> 8.1 m/s^2, |a_xy| 2.9 -> 5.3, min
margin 1.49 -> 0.84), and in MuJoCo, over 4 pushed starts each, LittleDog's stepping-stone
walk went from 3/4 passes to 0/4; go2's fell either way (calves on the stones).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.scenario import MotionSettings

#: CoM-jerk weight per newton of robot weight [s⁶/(m² N)] (go2 1.1e-3, LittleDog 1.9e-4,
#: hexapod 1.3e-4). Why (measured 2026-12-14): with the reach bound (kinematics.reach_bound)
#: go2's stone walk asked for 9 m/s² CoM decelerations in the one-knot four-foot transfers
#: between two swings of the same pair; the robot ran 5 cm ahead of the plan and a foot
#: missed its stone. With 1e-3 (|a_xy| 10 -> p95 |a| 6.6 -> 2.9 m/s²) it passes from every
#: pushed start; the same 1e-3 on LittleDog (6x lighter, so 6x stronger against its margin)
#: slowed its trot until the tilted-block walk failed every pushed start; per newton of weight
#: (1.9e-4) LittleDog's flat, rough and tilted-block walks pass from every pushed start.
JERK_PER_NEWTON = 7e-6


@dataclass(frozen=True)
class MotionParams:
    """Numbers of the motion SOCP (thesis eq. 4.8–4.10), units on every field.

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
        reach_fraction: every stance foot stays within this fraction of its leg's reach
            polygon from the trunk implied by the CoM (:mod:`.kinematics`); None disables
            the reach family (the pre-kinematics formulation, for comparisons).
        com_height: CoM height above the mean foot height [m].
        weight_angular, weight_acceleration, weight_margin: c_k, c_a, c_ε of eq. 4.10.
        weight_worst_margin: weight of the worst knot's margin ε_min per knot (the objective
            gets ``− weight · K · ε_min``), a max-min term beside eq. 4.10's sum; 0 is the
            thesis' objective. Without it the sum may leave one knot at ε_L (measured).
        weight_reach: exact L1 penalty per knot on the reach slack [1/m] (kinematics.py):
            large enough that the slack is 0 whenever the footholds allow it (for LittleDog
            and the hexapod; not for go2, see the module docstring).
        reach_tolerance: the reach slack of a knot is bounded by the least excess its
            footholds force plus this [m] (``kinematics.reach_bound``; None: the penalty
            alone, the former formulation).
        extension_fraction: every foot in reach stays within this fraction of its leg's
            ``max_reach`` from its hip (``kinematics.leg_length``; None: no leg-length
            bound).
        weight_jerk: weight on the CoM jerk ``|(r̈_k+1 − r̈_k)/dt|²`` [s⁶/m²]; 0 is eq. 4.10.
            From settings: :data:`JERK_PER_NEWTON` times the robot's weight (the margin it
            competes with is a force).
    """

    dt: float = 0.1
    swing_duration: float = 0.4
    transfer_duration: float = 0.1
    rest_duration: float = 0.4
    friction_edges: int = 4
    margin_lower_bound: float = 0.0
    com_ellipsoid: tuple[float, float, float] = (0.01, 0.01, 0.005)
    first_pass_radius: float = 0.25
    height_band: float = 0.02
    reach_fraction: float | None = None
    com_height: float = 0.2
    weight_angular: float = 1.0
    weight_acceleration: float = 0.01
    weight_margin: float = 1.0
    weight_worst_margin: float = 0.25
    weight_reach: float = 100.0
    reach_tolerance: float | None = 0.005
    extension_fraction: float | None = 1.0
    weight_jerk: float = 0.0

    @classmethod
    def from_settings(cls, settings: MotionSettings, robot) -> MotionParams:
        """From the scenario's motion settings and the robot (its nominal CoM height)."""
        height = settings.com_height
        if height is None:
            height = float(robot.nominal_height + robot.com_B[2])
        band = settings.height_band
        if band is None:
            band = 0.25 * min(float(leg.reach_radius) for leg in robot.legs)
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
            reach_fraction=settings.reach_fraction,
            weight_angular=settings.weight_angular,
            weight_acceleration=settings.weight_acceleration,
            weight_margin=settings.weight_margin,
            weight_worst_margin=0.25 * settings.weight_margin,
            weight_jerk=JERK_PER_NEWTON * float(robot.mass) * 9.81,
        )

    def knots(self, duration: float) -> int:
        """Whole knot intervals in ``duration`` seconds."""
        return int(np.round(duration / self.dt))
