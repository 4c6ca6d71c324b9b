"""Independent checks of a stage-1 plan (no planner code: only the robot, the regions and
the contract footsteps). Reusable by any test that has a plan.

:func:`check_plan` returns a list of human-readable violations (empty = the plan holds):

* the initial stance comes first, phase 0, at the nominal stance of ``scenario.start``
  projected on the terrain;
* every foothold lies inside its region and on its plane;
* each leg's phases strictly increase and phases are numbered 1..K without gaps;
* every phase leaves a support the robot can stand on: no two legs adjacent around the
  trunk swing together and at least 2 (quadruped) / 3 (hexapod) legs stay down;
* ``|Δz| ≤ Δz_max`` between a leg's consecutive footholds (plan order: leg k's j-th step is
  step ``k + (j-1) n``); with ``plan_order_reach=True`` also the plan-order reach (each
  foothold within reach of ``c + R(yaw) p_k`` at the first and last plan-order stance it
  belongs to, ``c`` the mean of the stance — stage 1's former proxy, off by default);
* the mirrored left/right feet never cross (trunk-frame lateral order in every stance);
* stance compatibility, phase by phase (the stances the gait really produces, not the
  plan-order ones): for the stance during each phase's swing and the full stance after its
  touchdowns, one trunk position has every stance foot inside its leg's reach polygon (trunk
  frame, the phase's yaw): the box ``reach_box_B`` or the octagon inscribed in
  ``reach_radius``, whichever has the larger mean area (the rule stage 2 uses) — a small LP
  (:func:`stance_excess`);
* optionally, the final stance is at the goal.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog

from planner.footsteps.plan import edge_margin


def _rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def nominal_stance(robot, regions, xy, yaw) -> np.ndarray:
    feet = []
    for leg in robot.legs:
        p = np.asarray(xy, float) + _rot(yaw) @ leg.nominal_foot_B[:2]
        zs = [float(r.height_at(p)) for r in regions if r.contains_xy(p, 1e-7)]
        feet.append([p[0], p[1], max(zs) if zs else math.nan])
    return np.array(feet)


def neighbours(robot) -> set[frozenset[int]]:
    ang = [math.atan2(leg.nominal_foot_B[1], leg.nominal_foot_B[0]) for leg in robot.legs]
    order = sorted(range(robot.n_legs), key=lambda k: ang[k])
    return {frozenset((a, b)) for a, b in zip(order, order[1:] + order[:1])}


def min_stance(robot) -> int:
    return 2 if robot.n_legs <= 4 else 3


def plan_order(footsteps, robot):
    """Rebuild the plan-order foothold array ``F`` ((n + N) x 3) and per-row yaw/leg."""
    n = robot.n_legs
    names = list(robot.leg_names)
    init = footsteps[:n]
    per_leg: list[list] = [[] for _ in range(n)]
    for f in footsteps[n:]:
        per_leg[names.index(f.leg)].append(f)
    J = max((len(s) for s in per_leg), default=0)
    N = n * J
    F = np.zeros((n + N, 3))
    cyc_yaw: list[float | None] = [None] * max(J, 1)
    for k in range(n):
        F[k] = init[k].position
        last = np.asarray(init[k].position)
        for j in range(J):
            if j < len(per_leg[k]):
                last = np.asarray(per_leg[k][j].position)
                cyc_yaw[j] = per_leg[k][j].yaw
            F[n + k + j * n] = last
    y = init[0].yaw
    for j in range(len(cyc_yaw)):
        if cyc_yaw[j] is None:
            cyc_yaw[j] = y
        y = cyc_yaw[j]
    return F, N, [float(c) for c in cyc_yaw], per_leg  # type: ignore[arg-type]


def check_plan(footsteps, scenario, robot, regions, *, at_goal: float | None = None,
               tol: float = 2e-4, plan_order_reach: bool = False) -> list[str]:  # fmt: skip
    n = robot.n_legs
    names = list(robot.leg_names)
    bad: list[str] = []
    # --- initial stance
    start = nominal_stance(robot, regions, scenario.start.xy, scenario.start.yaw)
    if len(footsteps) < n:
        return ["fewer footsteps than legs"]
    for k in range(n):
        f = footsteps[k]
        if f.phase != 0 or f.leg != names[k]:
            bad.append(f"initial stance: entry {k} is {f.leg} phase {f.phase}")
        elif np.linalg.norm(np.asarray(f.position) - start[k]) > 1e-6:
            bad.append(f"initial stance: {f.leg} at {f.position}, nominal {start[k].tolist()}")
    if any(f.phase == 0 for f in footsteps[n:]):
        bad.append("a planned step has phase 0")
    # --- regions
    for q, f in enumerate(footsteps):
        if not 0 <= f.region < len(regions):
            bad.append(f"step {q}: region {f.region} does not exist")
        elif not regions[f.region].contains(f.position, tol):
            bad.append(f"step {q} ({f.leg}): {f.position} not in/on region {f.region}")
        elif q >= n:
            # planned footholds keep off the edges (planner.footsteps.plan.edge_margin, at
            # most 80 % of the region's inradius), measured from the original polygon
            reg = regions[f.region]
            want = min(edge_margin(robot), 0.8 * reg.inradius_xy())
            depth = -reg.signed_distance_xy(f.position)
            if depth < want - tol:
                bad.append(f"step {q} ({f.leg}): {depth:.4f} m from the edge of region "
                           f"{f.region}, want >= {want:.4f} m")  # fmt: skip
    # --- phases
    for name in names:
        ph = [f.phase for f in footsteps if f.leg == name]
        if any(b <= a for a, b in zip(ph, ph[1:])):
            bad.append(f"leg {name}: phases not strictly increasing {ph}")
    used = sorted({f.phase for f in footsteps[n:]})
    if used and used != list(range(1, len(used) + 1)):
        bad.append(f"phases not compact 1..K: {used}")
    nb = neighbours(robot)
    for p in used:
        swing = {names.index(f.leg) for f in footsteps if f.phase == p}
        if n - len(swing) < min_stance(robot):
            bad.append(f"phase {p}: only {n - len(swing)} legs in stance")
        for pair in nb:
            if pair <= swing:
                bad.append(f"phase {p}: neighbours {[names[i] for i in pair]} swing together")
    # --- reach, Δz, side (plan order)
    F, N, cyc_yaw, _ = plan_order(footsteps, robot)
    C = np.array([F[i : i + n].mean(axis=0) for i in range(N + 1)])

    def yaw_of_stance(e: int) -> float:
        return cyc_yaw[min(e // n, len(cyc_yaw) - 1)] if N else footsteps[0].yaw

    def reach_ok(k: int, f, e: int) -> tuple[bool, float]:
        leg = robot.legs[k]
        R = _rot(yaw_of_stance(e))
        nom = C[e, :2] + R @ leg.nominal_foot_B[:2]
        d = np.asarray(f[:2]) - nom
        in_disc = float(np.linalg.norm(d)) <= leg.reach_radius + tol
        u = R.T @ d
        lo, hi = leg.reach_box_B
        in_box = bool(np.all(u >= np.asarray(lo) - tol) and np.all(u <= np.asarray(hi) + tol))
        return in_disc or in_box, float(np.linalg.norm(d))

    for i in range(N):
        k = i % n
        f = F[n + i]
        for e in sorted({i + 1, min(i + n, N)}) if plan_order_reach else ():
            ok, d = reach_ok(k, f, e)
            if not ok:
                bad.append(f"step {i} ({names[k]}): {d:.3f} m from nominal at stance {e}, "
                           "outside reach")  # fmt: skip
        dz = abs(F[n + i, 2] - F[i, 2])
        if dz > robot.dz_max + tol:
            bad.append(f"step {i} ({names[k]}): Δz {dz:.3f} > {robot.dz_max:.3f}")
    for k in range(min(n, N + 1)) if plan_order_reach else ():
        ok, d = reach_ok(k, F[k], k)
        if not ok:
            bad.append(f"initial {names[k]}: {d:.3f} m from nominal at stance {k}")
    if plan_order_reach and not all(reach_ok(k, F[k], 0)[0] for k in range(n)):
        bad.append("initial stance: outside reach with the first cycle's yaw")
    pairs = []
    for a, leg in enumerate(robot.legs):
        if leg.side > 0:
            mirror = leg.nominal_foot_B[:2] * np.array([1, -1])
            rights = [j for j, o in enumerate(robot.legs) if o.side < 0]
            b = min(rights, key=lambda j: np.linalg.norm(robot.legs[j].nominal_foot_B[:2] - mirror))
            pairs.append((a, b))
    for e in range(N + 1):
        th = yaw_of_stance(e)
        lat = np.array([-math.sin(th), math.cos(th)])
        S = np.zeros((n, 3))
        for r in range(e, e + n):
            S[r % n] = F[r]  # row r of F holds leg r % n
        for a, b in pairs:
            if lat @ (S[a, :2] - S[b, :2]) <= 0:
                bad.append(f"stance {e}: {names[a]} is not left of {names[b]} (feet cross)")
    # --- stance compatibility, phase by phase
    for p, label, excess in phase_stance_excess(footsteps, robot):
        if excess > tol:
            bad.append(f"phase {p} ({label}): no trunk position has every stance foot within "
                       f"reach (excess {excess:.4f} m)")  # fmt: skip
    # --- goal
    if at_goal is not None:
        goal = nominal_stance(robot, regions, scenario.goal.xy, scenario.goal.yaw)
        final = F[N : N + n] if N else F[:n]
        d = float(np.max(np.linalg.norm(final[:, :2] - goal[:, :2], axis=1)))
        if d > at_goal:
            bad.append(f"final stance {d:.3f} m from the goal (> {at_goal})")
    return bad


def reach_polygon(robot, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Leg ``k``'s reach polygon ``G d <= h`` on the trunk-frame foot offset ``d`` from the
    nominal foot [m]: the box, or the regular octagon inscribed in the reach disc, whichever
    has the larger mean area over the legs."""
    lo = np.array([leg.reach_box_B[0] for leg in robot.legs], dtype=float)
    hi = np.array([leg.reach_box_B[1] for leg in robot.legs], dtype=float)
    rad = np.array([leg.reach_radius for leg in robot.legs], dtype=float)
    box_area = float(np.mean(np.prod(hi - lo, axis=1)))
    oct_area = float(np.mean(4 * rad**2 * math.sin(math.pi / 4)))
    if box_area >= oct_area:
        G = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
        return G, np.array([hi[k, 0], -lo[k, 0], hi[k, 1], -lo[k, 1]])
    ang = 2 * np.pi * (np.arange(8) + 0.5) / 8
    return np.column_stack([np.cos(ang), np.sin(ang)]), np.full(8, rad[k] * math.cos(math.pi / 8))


def stance_excess(robot, feet: dict[int, np.ndarray], yaw: float) -> float:
    """Smallest over trunk positions x of the worst reach violation [m] of the stance
    ``feet`` (leg -> foothold), with the trunk at ``yaw`` (≤ 0: a trunk position reaches every
    foot). LP: min t s.t. G_k (R^T (f_k - x) - p_k) - h_k <= t."""
    R = _rot(yaw)
    A, b = [], []
    for k, f in feet.items():
        G, h = reach_polygon(robot, k)
        GR = G @ R.T
        # G R^T f - G R^T x - G p - h <= t  ->  -GR x - t <= h + G p - GR f
        A.append(np.column_stack([-GR, -np.ones(len(h))]))
        b.append(h + G @ robot.legs[k].nominal_foot_B[:2] - GR @ np.asarray(f[:2], float))
    res = linprog([0.0, 0.0, 1.0], A_ub=np.vstack(A), b_ub=np.concatenate(b),
                  bounds=[(None, None)] * 3, method="highs")  # fmt: skip
    assert res.status == 0, res.message
    return float(res.x[2])


def phase_stance_excess(footsteps, robot) -> list[tuple[int, str, float]]:
    """Per phase (in order): the stance excess during the swing and after the touchdowns,
    the trunk at the yaw of the phase's footsteps."""
    n = robot.n_legs
    names = list(robot.leg_names)
    stance = {k: np.asarray(footsteps[k].position, float) for k in range(n)}
    out = []
    for p in sorted({f.phase for f in footsteps[n:]}):
        steps = [f for f in footsteps[n:] if f.phase == p]
        yaw = float(steps[0].yaw)
        swing = {names.index(f.leg) for f in steps}
        during = {k: x for k, x in stance.items() if k not in swing}
        out.append((p, "during the swing", stance_excess(robot, during, yaw)))
        for f in steps:
            stance[names.index(f.leg)] = np.asarray(f.position, float)
        out.append((p, "after touchdown", stance_excess(robot, stance, yaw)))
    return out


def swing_counts(footsteps, robot) -> dict[int, int]:
    """Number of legs swinging in each phase."""
    out: dict[int, int] = {}
    for f in footsteps[robot.n_legs :]:
        out[f.phase] = out.get(f.phase, 0) + 1
    return out
