"""Kinematic feasibility of the CoM motion: every stance foot within reach of the trunk.

Dai & Tedrake (2016, "Planning robust walking motion on uneven terrain via convex
optimization") keep the kinematic constraints of the centroidal plan as convex (here linear)
limits on the foot position relative to the body; the thesis' reach model (§3.2.1, eq. 3.3–3.6)
is a polygon around the leg's nominal foothold in the trunk frame. Stage 1 imposes it relative
to the *contact centres*; stage 2 moves the CoM away from them (up to ``first_pass_radius``),
and without this family the plans asked for feet 4–9 cm beyond the legs' reach from the
planned trunk (measured in the MuJoCo check, docs/check.md).

The trunk follows the CoM: base origin ``b_k = r_k − R(ψ_k) com_B`` with the trunk level and
its yaw ψ_k known from stage 1 (the cycle yaws, interpolated in time between touch-downs
exactly as the tracking reference in ``sim/reference.py`` does). For each knot k and each foot
j in contact at its foothold p_j:

    reach (eq. 3.4–3.5 at every knot):   R(ψ_k)ᵀ (p_j − r_k)_xy + (com_B − nominal_foot_B,j)_xy
                                        ∈ fraction · P_j

— linear in r_k, because ψ_k is data. "In contact" includes the feet lifting at k: stage 2's
schedule ends a foot's force at the first knot without it, so the tracking reference (and the
robot) still holds that foot on its foothold at t_k and lifts it after; without these rows the
CoM ran up to 4 cm past the lifting feet's reach at the first swing knot (docs/design-notes.md,
"reach_contacts"). :func:`reach_contacts` lists them.

``P_j`` is the leg's reach polygon, chosen like stage 1's ``reach_model="auto"``: the robot's
``reach_box_B`` (trunk frame) or the regular octagon inscribed in ``reach_radius``, whichever
has the larger mean area over the legs; ``fraction``
(:attr:`MotionParams.reach_fraction`) shrinks it towards the nominal foot.

    height (eq. 3.6's counterpart for the trunk):   |r_z,k − z*_k| ≤ height_band

with ``z*_k`` the nominal CoM height (mean foot height, a swinging foot interpolated, plus
``com_height``; :func:`planner.motion.problem.height_band`). The reach polygons are measured at
the nominal height, so the band keeps the trunk near it; it also stops the CoM from bobbing to
buy margin with vertical load (measured ±2 cm at the former 2 cm band).

Stage 1 checks reach in plan order, one step at a time, not in the phase-wise stances of a
trot (measured: flat-littledog's first trot phase moves RH 17 cm while LH stays, a stance in
which no trunk position has all feet inside the boxes — 1.7 cm short at best). So the reach
rows carry a slack per knot, ``A_k r_k − σ_k ≤ b_k``, σ_k ≥ 0 with an exact L1 penalty
(``weight_reach``): σ = 0 wherever the footholds allow it, and otherwise the CoM takes the
trunk position that minimises the worst foot's excess. The result reports the residual
(``extras["reach_excess_m"]``, and the message names the worst knot).

Exactness. The L1 penalty alone is not exact against the margin terms (forces), so the slack
is also bounded by what the footholds force: :func:`least_excess` (σ*_k, one small SOCP over
all knots) and :func:`reach_bound` (σ_k ≤ σ*_k + ``MotionParams.reach_tolerance``).

Leg length (:func:`leg_length`): the x-y polygons are measured at the nominal height, so every
foot in reach is also kept within a ball of the leg's length about its hip (or the hexapod's
femur pivot), one second-order cone per foot and knot, with the same slack.

Swing feet (:func:`swing_reach`, :func:`swing_leg_length`; Aceituno-Cabezas et al., RA-L
2018, bound every foot at every knot, not only the feet in contact): a swinging foot follows
the shared swing shape (planner/swing.py) between its two footholds, so at every knot it is
in the air its position is data (:func:`swing_feet`, the schedule's :class:`Swing` records)
and the same polygon rows and leg-length cones bound the CoM, with the knot's slack σ_k (and
:func:`least_excess` counts them). Only at the knots: between knots the CoM and the foot move
unconstrained (docs/motion.md measures what that leaves). ``swing_reach`` is off by default
(:data:`planner.motion.params.OFF_BY_DEFAULT`): the x-y polygons are the workspace at the
nominal height, conservative for a raised foot, and on go2's 0.4 s swings they cost margin.

The same constraints are applied to the ZMP baseline (planner/motion/zmp.py: the x-y rows, the
leg-length cones at its CoM height and the bound) so both motions are compared under the same
kinematics. The tests recompute both from first principles (tests/planner/
test_motion_kinematics.py), not from these rows.
"""

from __future__ import annotations

import math

import numpy as np

from planner.swing import swing_blend, swing_point
from robots.frames import rot2, rot_z

#: sides of the polygon inscribed in the reach disc (stage 1's ``disc_sides``)
DISC_SIDES = 8


def reach_polygons(robot) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per leg, the reach polygon as halfspaces ``G d ≤ h`` on the foot offset d [m] from the
    nominal foot, trunk frame (x-y); box or inscribed octagon, as stage 1's ``auto``."""
    lo = np.array([leg.reach_box_B[0] for leg in robot.legs], dtype=float)
    hi = np.array([leg.reach_box_B[1] for leg in robot.legs], dtype=float)
    rad = np.array([leg.reach_radius for leg in robot.legs], dtype=float)
    box = robot.reach_model(DISC_SIDES) == "box"
    out = []
    for j in range(robot.n_legs):
        if box:
            G = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
            h = np.array([hi[j, 0], -lo[j, 0], hi[j, 1], -lo[j, 1]])
        else:
            ang = 2 * np.pi * (np.arange(DISC_SIDES) + 0.5) / DISC_SIDES
            G = np.column_stack([np.cos(ang), np.sin(ang)])
            h = np.full(DISC_SIDES, rad[j] * math.cos(math.pi / DISC_SIDES))
        out.append((G, h))
    return out


def reach_contacts(contacts: list, k: int) -> list:
    """The feet that must be within reach at knot ``k``: those in contact at ``k`` plus those
    in contact at ``k - 1`` and not at ``k`` (lifting at ``t_k``, still on their foothold).

    ``contacts`` is a per-knot list of items with a ``leg`` attribute, or ``(leg, point)``
    pairs."""

    def leg_of(c):
        return c[0] if isinstance(c, tuple) else c.leg

    now = list(contacts[k])
    if k == 0:
        return now
    legs_now = {leg_of(c) for c in now}
    return now + [c for c in contacts[k - 1] if leg_of(c) not in legs_now]


def _polygon_rows(polys, j: int, robot, R: np.ndarray, p_xy, fraction: float):
    """One foot's reach rows ``A r_xy ≤ b`` for leg index ``j`` with its foot at ``p_xy``
    and the trunk at yaw rotation ``R`` (2 × 2)."""
    G, h = polys[j]
    com_B = np.asarray(robot.com_B, dtype=float)[:2]
    off = com_B - np.asarray(robot.legs[j].nominal_foot_B[:2], dtype=float)
    p = np.asarray(p_xy, dtype=float)[:2]
    # G (Rᵀ (p − r) + off) ≤ f h   ⇔   −G Rᵀ r ≤ f h − G (Rᵀ p + off)
    return -G @ R.T, fraction * h - G @ (R.T @ p + off)


def _stack(rows: list) -> tuple[np.ndarray, np.ndarray]:
    if not rows:
        return np.zeros((0, 2)), np.zeros(0)
    return np.vstack([A for A, _ in rows]), np.concatenate([b for _, b in rows])


def reach_rows(schedule, robot, fraction: float):
    """The reach constraints as ``A_r r_xy ≤ b`` per knot: a list over knots of (A (m, 2),
    b (m,)) acting on the CoM's x-y [m]."""
    polys = reach_polygons(robot)
    legs = list(robot.leg_names)
    out = []
    for k in range(schedule.n_knots):
        R = rot2(float(schedule.yaw[k]))
        out.append(_stack([
            _polygon_rows(polys, legs.index(c.leg), robot, R, c.position, fraction)
            for c in reach_contacts(schedule.contacts, k)
        ]))  # fmt: skip
    return out


def swing_feet(schedule, robot, t: float) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The feet in the air at time ``t`` [s] (strictly between lift-off and touch-down), as
    ``(leg, ground point (3,), foot-sphere centre (3,))`` [m] on the shared swing shape
    (planner/swing.py): the ground point moves by :func:`swing_blend` between the two contact
    points (x-y: what the reach polygons bound), the centre is :func:`swing_point` between the
    foot-sphere centres with the robot's ``swing_height`` over the higher end (the tracking
    reference also lifts it over terrain beside the path, which only raises it)."""
    dt = float(schedule.t[1] - schedule.t[0]) if schedule.n_knots > 1 else 1.0
    r = float(robot.foot_radius)
    out = []
    for sw in schedule.swings:
        t0, t1 = sw.k0 * dt, sw.k1 * dt
        if not t0 < t < t1:
            continue
        tau = (t - t0) / (t1 - t0)
        a, b = np.asarray(sw.start.position, float), np.asarray(sw.end.position, float)
        ground = a + swing_blend(tau) * (b - a)
        c0 = a + r * np.asarray(sw.start.normal, float)
        c1 = b + r * np.asarray(sw.end.normal, float)
        out.append((sw.leg, ground, swing_point(c0, c1, tau, float(robot.swing_height))))
    return out


def _yaw_at(schedule, t: float) -> float:
    # the schedule's yaw is linear in time between touch-down knots, so between knots too
    return float(np.interp(t, schedule.t, schedule.yaw))


def swing_reach_rows(schedule, robot, fraction: float, times=None):
    """The reach rows of the swinging feet, ``A r_xy ≤ b`` per time of ``times`` (default: the
    knots), the feet where :func:`swing_feet` puts them (a list of (A (m, 2), b (m,)); m = 0
    where no foot swings)."""
    polys = reach_polygons(robot)
    legs = list(robot.leg_names)
    out = []
    for t in schedule.t if times is None else times:
        R = rot2(_yaw_at(schedule, float(t)))
        out.append(_stack([
            _polygon_rows(polys, legs.index(leg), robot, R, ground, fraction)
            for leg, ground, _ in swing_feet(schedule, robot, float(t))
        ]))  # fmt: skip
    return out


def swing_reach(c, L, schedule, robot, fraction: float) -> None:
    """Reach for the swing feet (Aceituno-Cabezas et al., RA-L 2018, the kinematic constraint
    on every foot at every knot; thesis eq. 3.4–3.5): at each knot k a leg swings, its foot's
    x-y on the swing path ``p_j(t_k)`` (:func:`swing_feet`, known from the footholds and the
    schedule) satisfies the same polygon as a stance foot,

        R(ψ_k)ᵀ (p_j(t_k) − r_k)_xy + (com_B − nominal_foot_B,j)_xy − σ_k ∈ fraction · P_j,

    linear in r_k, with the knot's reach slack σ_k. Without it a swinging foot was bounded only
    at its lift-off and touch-down knots."""
    _add_polygon_rows(c, L, swing_reach_rows(schedule, robot, fraction))


def _add_polygon_rows(c, L, rows) -> None:
    r, sr = L.idx("r"), L.idx("sr")
    for k, (A, b) in enumerate(rows):
        m = A.shape[0]
        if m == 0:
            continue
        rr = np.concatenate([np.repeat(np.arange(m), 2), np.arange(m)])
        cols = np.concatenate([np.tile(r[k, :2], m), np.full(m, sr[k, 0])])
        vals = np.concatenate([A.ravel(), -np.ones(m)])
        c.ineq.add(rr, cols, vals, b, m)


def reach_slack(c, L) -> None:
    """``σ_k ≥ 0`` (always added, so the slack is pinned to 0 when the reach is off)."""
    sr = L.idx("sr")[:, 0]
    c.ineq.add(np.arange(L.K), sr, -np.ones(L.K), np.zeros(L.K), L.K)


def reach(c, L, schedule, robot, fraction: float) -> None:
    """Append the reach rows of every knot: ``A_k r_k,xy − σ_k ≤ b_k`` (see module
    docstring). σ_k is penalised exactly (L1, ``weight_reach``) so it is 0 whenever the
    footholds allow a trunk position within reach."""
    _add_polygon_rows(c, L, reach_rows(schedule, robot, fraction))


def leg_length_rows(schedule, robot, fraction: float):
    """Per knot, the leg-length balls ``|p_j − r_k + o_j,k| ≤ ρ_j`` as a list of
    (centres ``p_j + o_j,k`` (m, 3), radii (m,)) [m], with ``p_j`` the foot-sphere centre
    (contact point + foot radius along the normal), ``o_j,k = R(ψ_k)(com_B − c_j)``
    (``c_j`` the leg's ``reach_centre``: its hip, or the hexapod's femur pivot) and
    ``ρ_j = fraction · max_reach_j``; legs of unknown ``max_reach`` are left out."""
    legs = list(robot.leg_names)
    com_B = np.asarray(robot.com_B, dtype=float)
    out = []
    for k in range(schedule.n_knots):
        R = rot_z(float(schedule.yaw[k]))
        centres, radii = [], []
        for c in reach_contacts(schedule.contacts, k):
            leg = robot.legs[legs.index(c.leg)]
            if leg.max_reach <= 0.0:
                continue
            foot = np.asarray(c.position, dtype=float) + robot.foot_radius * np.asarray(c.normal)
            centres.append(foot + R @ (com_B - leg.reach_centre))
            radii.append(fraction * float(leg.max_reach))
        out.append((np.reshape(centres, (-1, 3)), np.asarray(radii, dtype=float)))
    return out


def leg_length(c, L, schedule, robot, fraction: float) -> None:
    """The vertical half of the reach: every foot in reach at knot k (:func:`reach_contacts`)
    within ``fraction`` of its leg's length from its hip,

        |p_j − h_j,k| ≤ fraction · max_reach_j + σ_k,   h_j,k = r_k + R(ψ_k)(c_j − com_B),

    one second-order cone per foot and knot (the trunk level at the known yaw, as the x-y rows;
    the same slack σ_k). The x-y polygons are measured at the nominal height and say nothing
    of a foot on a lower stone (docs/design-notes.md, "leg_length")."""
    _add_balls(c, L, leg_length_rows(schedule, robot, fraction))


def swing_leg_length_rows(schedule, robot, fraction: float, times=None):
    """The leg-length balls of the swinging feet per time of ``times`` (default: the knots),
    as :func:`leg_length_rows` gives them for stance feet, the foot-sphere centre where
    :func:`swing_feet` puts it."""
    legs = list(robot.leg_names)
    com_B = np.asarray(robot.com_B, dtype=float)
    out = []
    for t in schedule.t if times is None else times:
        R = rot_z(_yaw_at(schedule, float(t)))
        centres, radii = [], []
        for name, _, centre in swing_feet(schedule, robot, float(t)):
            leg = robot.legs[legs.index(name)]
            if leg.max_reach <= 0.0:
                continue
            centres.append(centre + R @ (com_B - leg.reach_centre))
            radii.append(fraction * float(leg.max_reach))
        out.append((np.reshape(centres, (-1, 3)), np.asarray(radii, dtype=float)))
    return out


def swing_leg_length(c, L, schedule, robot, fraction: float) -> None:
    """Leg length for the swing feet (RA-L 2018's kinematic constraint on every foot, as
    :func:`leg_length`): at each knot k a leg swings, its foot-sphere centre on the swing path
    ``p_j(t_k)`` (:func:`swing_feet`) within ``fraction`` of the leg's length of its hip,

        |p_j(t_k) − h_j,k| ≤ fraction · max_reach_j + σ_k,

    one second-order cone per swinging foot and knot."""
    _add_balls(c, L, swing_leg_length_rows(schedule, robot, fraction))


def _add_balls(c, L, balls) -> None:
    r, sr = L.idx("r"), L.idx("sr")
    for k, (P, rho) in enumerate(balls):
        for p, radius in zip(P, rho):
            # z = b − A x ∈ SOC:  z0 = ρ + σ_k,  z1:4 = p + o − r_k
            rows = np.array([0, 1, 2, 3])
            cols = np.array([sr[k, 0], *r[k]])
            vals = np.array([-1.0, 1.0, 1.0, 1.0])
            c.soc.add(rows, cols, vals, np.array([radius, *p]), 4)
            c.soc_dims.append(4)


class _ExcessLayout:
    """The variables of :func:`least_excess`: per knot the CoM (3) and the slack (1)."""

    def __init__(self, K: int) -> None:
        self.K, self.n = K, 4 * K

    def idx(self, name: str) -> np.ndarray:
        if name == "r":
            return np.arange(3 * self.K).reshape(self.K, 3)
        if name == "sr":
            return 3 * self.K + np.arange(self.K).reshape(self.K, 1)
        raise KeyError(name)


def least_excess(schedule, robot, params) -> np.ndarray:
    """Per knot, the smallest reach excess σ*_k ≥ 0 any CoM in the height band has [m]
    (0: some trunk position keeps every foot inside its x-y polygon and its leg length); the
    first and last CoM are the rests' (fixed).

    The knots are independent (every row acts on one knot's CoM), so one SOCP over all of
    them, ``min Σ σ_k`` over the rows of :func:`reach`, :func:`leg_length` (and the swing
    feet's :func:`swing_reach`, :func:`swing_leg_length` when ``params`` has them) and the
    height band, gives every σ*_k (Clarabel, a few ms)."""
    from planner import conic
    from planner.motion import problem as fam

    L = _ExcessLayout(schedule.n_knots)
    c = fam.Conic(L.n)
    r = L.idx("r")
    for k in (0, L.K - 1):  # the rests pin the first and last CoM (problem.rest)
        c.eq.add(np.arange(3), r[k], np.ones(3), schedule.nominal_com[k], 3)
    reach(c, L, schedule, robot, params.reach_fraction)
    fam.height_band(c, L, schedule.nominal_com[:, 2], params.height_band)
    reach_slack(c, L)
    if params.has("leg_length"):
        leg_length(c, L, schedule, robot, params.extension_fraction)
    if params.has("swing_reach"):
        swing_reach(c, L, schedule, robot, params.reach_fraction)
    if params.has("swing_leg_length"):
        swing_leg_length(c, L, schedule, robot, params.extension_fraction)
    A, b = c.matrices()
    q = np.zeros(L.n)
    q[L.idx("sr")[:, 0]] = 1.0
    sol = conic.solve(None, q, A, b, conic.cones(c.eq.n, c.ineq.n, c.soc_dims))
    if sol.x is None:
        raise RuntimeError(f"the least-excess SOCP failed ({sol.solver_status})")
    return np.maximum(sol.x[L.idx("sr")[:, 0]], 0.0)


def reach_bound(c, L, upper: np.ndarray) -> None:
    """``σ_k ≤ upper_k``: the reach slack may not exceed what the footholds force.

    Why: the L1 penalty alone is not exact against the margin terms (forces, so it weakens
    with the robot's weight; docs/design-notes.md, "reach_bound"). Raising the penalty
    instead made the motions violent where the excess is unavoidable (params.py); this bound
    holds the slack to ``σ*_k + tolerance`` (:func:`least_excess`,
    ``MotionParams.reach_tolerance``) whatever the weights."""
    sr = L.idx("sr")[:, 0]
    c.ineq.add(np.arange(L.K), sr, np.ones(L.K), np.asarray(upper, dtype=float), L.K)
