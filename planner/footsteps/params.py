"""Stage-1 parameters: one dataclass holding every knob of the footstep and gait MIQP.

Tuning guide (units on every field):

* ``yaw_segment`` sets the piecewise-linear sin/cos resolution (thesis §3.2.3). Smaller
  segments mean more binaries but a smaller chord error (the reach limits are shrunk by it).
* ``yaw_rate_max`` bounds the trunk-yaw change between consecutive cycles; it also prunes the
  yaw segments each cycle can use (fewer binaries on long straight walks).
* ``region_formulation``: ``"bigm"`` (thesis eq. 3.8, big-M derived from the step's bounds;
  the default: measured 1.3-2x faster with SCIP here) or ``"hull"`` (convex-hull /
  disaggregated, tighter relaxation, more continuous variables).
* ``yaw_formulation``: ``"shared"`` (one segment selector per cycle for sin AND cos,
  convex-combination form) or ``"separate"`` (thesis eq. 3.9–3.12: own S and C binaries).
* ``reach_model``: ``"box"`` (the robot's ``reach_box_B`` in the trunk frame, gated by the yaw
  segment), ``"disc"`` (regular polygon inscribed in ``reach_radius``, world frame, as the
  thesis) or ``"auto"`` (the larger of the two per robot).
* ``trim_reach_factor`` (a heuristic): a step may be trimmed (eq. 3.13) only from the cycle
  at which the goal could be reached walking straight at this factor times the largest
  stride the reach allows (``Structure.max_stride``); before it, trimming would only stop a
  leg short of the goal, and fractional trims make the LP relaxation very weak (measured: an
  8-step chunk 13 s → 1.5 s). ``None`` allows trimming everywhere (the thesis).
* ``min_stance`` / neighbour rule: the support constraint of the gait (see :mod:`.gait`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class FootstepParams:
    """Knobs of the stage-1 MIQP (see module docstring for a tuning guide)."""

    yaw_segment: float = math.pi / 8  # [rad] width of one piecewise-linear sin/cos segment
    yaw_rate_max: float = math.pi / 8  # [rad] max trunk-yaw change per cycle of n_l steps
    yaw_margin: float = math.pi / 8  # [rad] yaw range beyond [start, goal] the plan may use
    region_formulation: Literal["hull", "bigm"] = "bigm"  # measured faster here (BENCHMARKS)
    yaw_formulation: Literal["shared", "separate"] = "shared"
    reach_model: Literal["auto", "box", "disc"] = "auto"
    reach_gating: Literal["hull", "bigm"] = "hull"  # box reach over yaw segments (reach.py)
    tangent_cuts: bool = False  # a-priori tangents on squared costs; measured slower (BENCHMARKS)
    disc_sides: int = 8  # polygon inscribed in the reach disc (thesis: a square, 4)
    side_margin_frac: float = 0.3  # left-right pair lateral gap >= this x nominal gap [-]
    min_stance: int | None = None  # legs on the ground in every phase; None: 2 (n=4) / 3 (n=6)
    phases_per_cycle: int | None = None  # gait block length; None: n_l (a full crawl fits)
    prune_regions: bool = True  # drop regions a step cannot reach from the start
    trim_reach_factor: float | None = 1.5  # [-] see the tuning guide
    yaw_change_weight: float = 10.0  # [1/rad^2] cost on the yaw change per cycle (objective)
    yaw_reference_weight: float = 1e4  # [1/rad^2] cost on the yaw off its reference (objective)
    stance_compatibility: bool = True  # a common trunk position for every stance (stance.py)
    # reach at the plan-order stances c_i+1, c_i+n (reach.py); off by default: with the stance
    # family it only cut the stride (flat-littledog 20 -> 24 steps, tilted_blocks 17.6 cm
    # short of the goal), the stance family is the exact condition
    plan_order_reach: bool = False
    # [-] stance-family reach polygons scaled toward nominal. The box/disc over-estimate the
    # legs' IK workspace (flat-hexapod in MuJoCo: IK error 3.2 cm at 1.0, check fails narrowly;
    # 1.4 cm at 0.85, check passes), but at 0.85 turn_90-hexapod and stepping_stones-littledog
    # no longer reach the goal within their max_footsteps, so 1.0 until the budgets are raised
    stance_fraction: float = 1.0
    # [m] footholds this far inside their region's edges (horizontally; at most 80 % of a
    # region's inradius); None: plan.edge_margin(robot), the foot radius + 10 % of its height
    edge_margin: float | None = None
    goal_tolerance: float = 0.02  # [m] final feet within this of the goal stance = "at goal"
    # [1/m²] weight of the polish term (polish.py): after the MIQP, its binaries fixed, the
    # continuous part is re-solved with this pull of every foothold toward its nominal place in
    # its stance; small against the goal weight (5000); 0 = no polish. Chosen by the MuJoCo
    # check (docs/design-notes.md, "polish_weight")
    polish_weight: float = 0.3
    # the crowding family (terrain.py): legs swinging with a rough swing cost ``costs.terrain``
    # each, so rough steps are taken alone (a crawl where the height changes). Off: the check's
    # controller falls on those crawls (docs/design-notes.md, "crowding"; issue 14)
    crowding: bool = False
    # stance keep-out (keepout.py): the parts of each region where a standing leg's shank
    # would come within ``keepout_margin`` [m] of another region are cut off before planning
    # (issue 14: shanks in stance touching a neighbouring plate were 12 of the 15 CWC failures
    # of the LittleDog plates study). 2.5 cm, not 1 cm: the check's trunk deviates from the
    # planned posture by ~2 cm, and at 1 cm a shank with 2 cm planned clearance still touched.
    # Off by default: measured on 22 of those terrains it cut the CWC falls from 12 to 7 but
    # passed 36 of 50 instead of 35 (the walks that no longer fall land 3.1-4.7 cm off their
    # footholds instead; docs/design-notes.md, "stance keep-out")
    stance_keepout: bool = False
    keepout_margin: float = 0.025
    # with the keep-out on: each leg's regions cut for its own shank only (keepout.py,
    # ``per_leg``), not every region for every leg's shank
    keepout_per_leg: bool = True
    # set by the planner, not by hand: per leg the indices of the regions it may stand on
    # (the per-leg keep-out's region versions, keepout.leg_regions); None: every region
    leg_regions: tuple[tuple[int, ...], ...] | None = None
    # per-leg cuts of regions, (leg, region, n_x, n_y, c): that leg's foot on that region
    # keeps n · p_xy <= c [m] (planner/stance_repair.py sets them from a plan's own stance
    # clearances); () none
    leg_cuts: tuple[tuple[int, int, float, float, float], ...] = ()

    @property
    def families(self) -> tuple[str, ...]:
        """The MIQP's constraint families in assembly order (TOWR's ``constraints_`` list;
        builder.py maps each name to its module's function): the switches above decide the
        reach families here and nowhere else."""
        reach = (
            ("plan_order_reach",) if self.plan_order_reach or not self.stance_compatibility else ()
        )
        stance = ("stance",) if self.stance_compatibility else ()
        crowding = ("crowding",) if self.crowding else ()
        return ("regions", "yaw", *reach, "step_height", "side", *stance, "trim", "gait",
                "terrain", *crowding)  # fmt: skip
