"""The swing planner: for every step of a plan, a swing that clears the terrain with the foot
AND the rest of the leg (issue 14).

A swing is the foot-sphere centre from its lift-off point to its touch-down point (stage 2's
contact schedule: it lifts at the first knot without the foot and lands at the first knot of
its next stance). Its horizontal progress is :func:`planner.swing.swing_blend` (unchanged:
stage 2 plans with it); its height is a profile through :data:`WAYPOINTS` + 1 waypoints evenly
spaced in time (:func:`planner.swing.planned_swing_point`), first the shape every swing had
before (:func:`planner.swing.swing_point`: apex ``RobotModel.swing_height`` above the higher
foothold or the terrain under the straight path).

At :data:`SAMPLES` instants the leg is posed by the robot's leg IK (robots/ik.py) with the
trunk from the plan's motion (CoM minus the rotated nominal CoM offset, trunk level, yaw
interpolated through the footsteps' cycle yaws at their touch-downs, as sim/reference.py
does), once for stage 2's CoM and once for the ZMP baseline's (one swing serves both checks;
its clearance is the worse of the two). The foot sphere and the shank capsules
(planner/swing_clearance.py) are measured against the regions' prisms. While the foot moves
horizontally (swing progress in [0.15, 0.85]) every sample must clear by ``margin``; while it
only rises or descends over its footholds, nothing may penetrate (the first and last instant,
the stances' own postures, are not required: :func:`stance_clearance` reports the stance
after each swing). Where a sample falls short, the waypoints around it are raised by the
shortfall (plus :data:`RAISE_EXTRA`) and the swing is measured again, at most
:data:`MAX_ROUNDS` times; where a raise does not reduce the largest shortfall the same change
downwards is tried (a lower foot straightens the leg, which lifts a
knee hovering over a block), and where neither does, or the raise takes the foot out of the
leg's reach (IK residual above :data:`REACH_TOL`), the swing keeps its best shape and is
reported as not clear (``Swing.clear`` false, its ``note``, the plan's message).

What it does not do: move the foot sideways or change the timing, footholds or trunk (a knee
hanging over a block next to the foothold stays there); clear the stance legs' shanks (it
reports them); know the controller's trunk tilt (sim/controller.py) or a height-field surface
(the check's ``--surface``): it measures against the regions' prisms.

Units: m, s, rad; world frame, z up.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planner.plan import Plan, Swing
from planner.swing import planned_swing_point, swing_point
from planner.swing_clearance import LegShapes, Prism, leg_shapes, prisms_of, segment_distance
from robots.frames import rot_z
from robots.ik import IK_ITERATIONS, IK_RESEED, IK_RESEED_ITERATIONS, IK_TOL, LegIK, ik_step
from robots.model import RobotModel

MARGIN = 0.01  # [m] clearance every sample of a moving foot keeps, foot and shank
WAYPOINTS = 12  # intervals of the height profile (13 waypoints per swing)
SAMPLES = 31  # instants at which a swing is measured (both ends included)
MAX_ROUNDS = 8  # raise-and-measure rounds per swing
RAISE_EXTRA = 0.002  # [m] added to each raise (the posture moves with the foot)
REACH_TOL = 0.002  # [m] IK residual beyond which the foot is out of the leg's reach
MOVING = (0.15, 0.85)  # swing progress over which the foot moves horizontally (swing_blend)
STANCE_MARGIN = 0.01  # [m] a stance shank nearer the terrain than this is reported
NEAR = 0.15  # [m] prisms farther than this from a swing's bounding box are not measured

#: a trunk: time [s] -> (base position [m] (3,), yaw [rad])
Trunk = Callable[[float], tuple[np.ndarray, float]]


@dataclass
class SwingResult:
    """One planned swing: ``waypoints`` (n, 4) ``[t, x, y, z]``; the smallest clearance of
    the foot and of the shank over the moving part [m] (``inf``: nothing near); ``clear``:
    every sample met its requirement; ``reach``: a sample was out of reach; ``raised`` [m]: the
    largest change of a waypoint's height from the first shape; ``note``: why not clear;
    ``reach_error`` [m]: the largest IK miss of the planned foot."""

    waypoints: np.ndarray
    clearance_foot: float
    clearance_shank: float
    clear: bool
    reach: bool
    raised: float
    note: str = ""
    reach_error: float = 0.0


class _OneLeg:
    """:class:`robots.ik.LegIK`'s iteration for one leg alone (the same model, limits, knee
    branch, step (:func:`robots.ik.ik_step`) and reseed; the legs are independent chains),
    ten times cheaper than solving every leg per sample."""

    def __init__(self, ik: LegIK, l: int) -> None:
        self.model, self.data = ik.model, ik.model.createData()
        self.frame, self.qi, self.vi = ik.frames[l], ik.q_idx[l], ik.v_idx[l]
        where = {int(q): i for i, q in enumerate(ik.all_q)}
        rows = [where[int(q)] for q in self.qi]
        self.lower, self.upper = ik.lower[rows], ik.upper[rows]
        self.q_nominal = ik.q_nominal.copy()
        self.q = ik.q_nominal.copy()

    def _iterate(self, q: np.ndarray, target: np.ndarray, iterations: int) -> float:
        m, d = self.model, self.data
        for it in range(iterations + 1):
            J = pin.computeFrameJacobian(m, d, q, self.frame, pin.LOCAL_WORLD_ALIGNED)
            pin.updateFramePlacement(m, d, self.frame)
            e = target - d.oMf[self.frame].translation
            err = float(np.sqrt(e @ e))
            if err < IK_TOL or it == iterations:
                return err
            qa = q[self.qi]
            dq = ik_step(J[None, :3, self.vi], e[None], qa[None], self.lower[None],
                         self.upper[None])[0]  # fmt: skip
            q[self.qi] = np.minimum(np.maximum(qa + dq, self.lower), self.upper)
        raise AssertionError("unreachable")

    def solve(self, target: np.ndarray, iterations: int) -> float:
        """Warm-started solve for the foot frame at ``target`` (trunk frame); the residual [m]."""
        err = self._iterate(self.q, target, iterations)
        if err > IK_RESEED:
            q2 = self.q_nominal.copy()
            err2 = self._iterate(q2, target, IK_RESEED_ITERATIONS)
            if err2 < err:
                self.q, err = q2, err2
        return err


class LegPoser:
    """Poses one robot's legs by its leg IK under a given trunk and measures their clearance.

    Args:
        robot: the robot.
        prisms: the terrain's solids.
    """

    def __init__(self, robot: RobotModel, prisms: list[Prism]) -> None:
        self.robot = robot
        ik = LegIK(robot)
        self.model = ik.model
        self.data = self.model.createData()
        self.legs = [_OneLeg(ik, l) for l in range(robot.n_legs)]
        self.shapes: list[LegShapes] = leg_shapes(robot, self.model)
        self.prisms = prisms

    def measure(self, l: int, feet: np.ndarray, trunk: list[tuple[np.ndarray, float]],
                prisms: list[Prism]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """Leg ``l``'s foot at ``feet`` (S, 3) [m] under the trunk poses ``trunk`` (per
        sample (base, yaw)): per sample the foot's and the shank's clearance against
        ``prisms`` and the IK residual [m], each (S,)."""
        S = len(feet)
        sh = self.shapes[l]
        foot_W = np.zeros((S, 3))
        caps_a = np.zeros((S, len(sh.shank), 3))
        caps_b = np.zeros((S, len(sh.shank), 3))
        hull_W = [np.zeros((S, len(pts), 3)) for _, pts in sh.hulls]
        resid = np.zeros(S)
        for i in range(S):
            base, yaw = trunk[i]
            posed = self.pose(l, feet[i], base, yaw, IK_ITERATIONS if i else IK_RESEED_ITERATIONS)
            foot_W[i], caps_a[i], caps_b[i], resid[i] = posed.foot, posed.a, posed.b, posed.resid
            for j, H in enumerate(posed.hulls):
                hull_W[j][i] = H
        cf = np.full(S, np.inf)
        cs = np.full(S, np.inf)
        radii = np.array([c.radius for c in sh.shank])
        for pr in prisms:
            cf = np.minimum(cf, pr.signed_distance(foot_W) - sh.foot_radius)
            if len(sh.shank):
                d = segment_distance(pr, caps_a.reshape(-1, 3), caps_b.reshape(-1, 3))
                cs = np.minimum(cs, (d.reshape(S, -1) - radii).min(axis=1))
            for H in hull_W:
                cs = np.minimum(cs, pr.min_distance(H))
        return cf, cs, resid

    def pose(self, l: int, foot: np.ndarray, base: np.ndarray, yaw: float,
             iterations: int = IK_ITERATIONS) -> Posed:  # fmt: skip
        """Leg ``l`` posed by its IK with the foot at ``foot`` under the level trunk at
        ``base`` (world [m]) and ``yaw`` [rad]: its shapes in the world frame."""
        sh = self.shapes[l]
        R = rot_z(yaw)
        leg = self.legs[l]
        resid = leg.solve((np.asarray(foot, float) - base) @ R, iterations)
        pin.forwardKinematics(self.model, self.data, leg.q)
        oMi = self.data.oMi
        Mf = oMi[sh.foot_joint]
        a, b = np.zeros((len(sh.shank), 3)), np.zeros((len(sh.shank), 3))
        for j, c in enumerate(sh.shank):
            M = oMi[c.joint]
            a[j] = base + R @ (M.rotation @ c.a + M.translation)
            b[j] = base + R @ (M.rotation @ c.b + M.translation)
        hulls = [base + (pts @ oMi[jid].rotation.T + oMi[jid].translation) @ R.T
                 for jid, pts in sh.hulls]  # fmt: skip
        foot_W = base + R @ (Mf.rotation @ sh.foot_point + Mf.translation)
        radii = np.array([c.radius for c in sh.shank])
        return Posed(foot_W, a, b, radii, hulls, float(resid))


@dataclass
class Posed:
    """One leg's shapes as posed (:meth:`LegPoser.pose`), world frame [m]: the foot-sphere
    centre, the shank capsules' segments ``a -> b`` (C, 3) and radii (C,), the meshes' hull
    vertices (one (k, 3) array each), and the IK residual."""

    foot: np.ndarray
    a: np.ndarray
    b: np.ndarray
    radii: np.ndarray
    hulls: list[np.ndarray]
    resid: float


def _near(prisms: list[Prism], pts: np.ndarray, pad: float) -> list[Prism]:
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    return [p for p in prisms if np.all(p.lo <= hi) and np.all(p.hi >= lo)]


def default_waypoints(p0: np.ndarray, p1: np.ndarray, t0: float, t1: float, apex: float,
                      top: float | None) -> np.ndarray:  # fmt: skip
    """The waypoints of the unplanned shape (:func:`swing_point`) [s, m], (WAYPOINTS + 1, 4)."""
    taus = np.linspace(0.0, 1.0, WAYPOINTS + 1)
    return np.array([[t0 + u * (t1 - t0), *swing_point(p0, p1, u, apex, top)] for u in taus])


def plan_swing(poser: LegPoser, l: int, p0: np.ndarray, p1: np.ndarray, t0: float, t1: float,
               trunks: list[Trunk], *, top: float | None = None,
               margin: float = MARGIN) -> SwingResult:  # fmt: skip
    """Plan leg ``l``'s swing from foot centre ``p0`` (lift-off at ``t0``) to ``p1``
    (touch-down at ``t1``) under each trunk of ``trunks`` (module docstring)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    wp = default_waypoints(p0, p1, t0, t1, poser.robot.swing_height, top)
    first = wp[:, 3].copy()
    taus = np.unique(np.r_[np.linspace(0.0, 1.0, SAMPLES), MOVING])  # the window's ends too
    ts = t0 + taus * (t1 - t0)
    moving = (taus >= MOVING[0] - 1e-12) & (taus <= MOVING[1] + 1e-12)
    need = np.where(moving, margin, 0.0)
    need[[0, -1]] = -np.inf  # lift-off and touch-down are the stances' (out of a swing's hands)
    poses = [[tr(float(t)) for t in ts] for tr in trunks]
    hip = np.array([b for pose in poses for b, _ in pose])

    def evaluate(w):
        feet = np.array([planned_swing_point(w, float(t)) for t in ts])
        near = _near(poser.prisms, np.vstack([feet, hip]), NEAR)
        cf, cs, rs = np.full(len(ts), np.inf), np.full(len(ts), np.inf), np.zeros(len(ts))
        for pose in poses:
            f, s, r = poser.measure(l, feet, pose, near)
            cf, cs, rs = np.minimum(cf, f), np.minimum(cs, s), np.maximum(rs, r)
        return cf, cs, rs

    cf, cs, rs = evaluate(wp)
    short = np.maximum(need - cf, need - cs)
    note = ""
    for _ in range(MAX_ROUNDS):
        if short.max() <= 1e-4:
            break
        raise_by = np.zeros(WAYPOINTS + 1)
        knots = np.linspace(0.0, 1.0, WAYPOINTS + 1)
        for s in np.flatnonzero(short > 1e-4):
            w = np.clip(1.0 - np.abs(knots - taus[s]) * WAYPOINTS / 1.5, 0.0, 1.0)
            raise_by = np.maximum(raise_by, w * (short[s] + RAISE_EXTRA))
        raise_by[0] = raise_by[-1] = 0.0
        moved = False
        for sign in (1.0, -1.0):  # up first; down straightens the leg, which lifts a knee
            trial = wp.copy()
            trial[:, 3] += sign * raise_by
            cf2, cs2, rs2 = evaluate(trial)
            short2 = np.maximum(need - cf2, need - cs2)
            if rs2.max() > REACH_TOL and rs2.max() > rs.max() + 1e-4:
                note = f"{'raising' if sign > 0 else 'lowering'} it takes the foot out of reach"
                continue
            if short2.max() < short.max() - 1e-4:
                wp, cf, cs, rs, short = trial, cf2, cs2, rs2, short2
                moved = True
                break
        if not moved:
            note = note or "neither raising nor lowering it helps"
            break
    clear = bool(short.max() <= 1e-4)
    if not clear:
        i = int(np.argmax(short))
        part = (
            "both"
            if cf[i] < need[i] and cs[i] < need[i]
            else "foot"
            if cf[i] < need[i]
            else "shank"
        )
        where = "moving" if moving[i] else "rising" if taus[i] < 0.5 else "descending"
        note = (note or f"still short after {MAX_ROUNDS} rounds") + (
            f"; worst: {part} {short[i] * 1000:.1f} mm short at {taus[i]:.0%} of the swing "
            f"({where})"
        )
    mv = moving if moving.any() else np.ones(len(ts), bool)
    return SwingResult(
        waypoints=wp,
        clearance_foot=float(cf[mv].min()),
        clearance_shank=float(cs[mv].min()),
        clear=clear,
        reach=bool(rs.max() > REACH_TOL),
        raised=float(np.max(np.abs(wp[:, 3] - first))),
        note=note,
        reach_error=float(rs.max()),
    )


# ------------------------------------------------------------------ a plan's swings
@dataclass(frozen=True)
class SwingTask:
    """One swing of a plan: leg index, lift-off / touch-down times [s] and foot centres [m],
    the footstep indices it leaves and reaches (-1: not found), the contact points [m]."""

    leg: int
    t0: float
    t1: float
    p0: np.ndarray
    p1: np.ndarray
    from_footstep: int
    to_footstep: int
    c0: np.ndarray
    c1: np.ndarray


def swing_tasks(plan: Plan, robot: RobotModel) -> list[SwingTask]:
    """The swings of ``plan.motion``'s contact schedule (sim/reference.py's convention: a
    stance run of knots ``i..j`` lifts at ``t_{j+1}``; the next run lands at its first knot),
    in time order of lift-off."""
    m = plan.motion
    assert m is not None
    t = np.asarray(m.t, float)
    legs = list(plan.legs)
    K = len(t)
    tasks = []
    for l, leg in enumerate(legs):
        c = [next((x for x in cs if x.leg == leg), None) for cs in m.contacts]
        runs, k = [], 0
        while k < K:
            if c[k] is None:
                k += 1
                continue
            j = k
            while j + 1 < K and c[j + 1] is not None:
                j += 1
            runs.append((k, j))
            k = j + 1
        steps = [(i, f) for i, f in enumerate(plan.footsteps) if f.leg == leg]

        def centre(k0: int, c=c, steps=steps) -> tuple[np.ndarray, int, np.ndarray]:
            x = c[k0]
            assert x is not None
            p, n = np.asarray(x.position, float), np.asarray(x.normal, float)
            best = -1
            if steps:
                d = [np.linalg.norm(np.asarray(f.position) - p) for _, f in steps]
                if min(d) < 1e-3:
                    best = steps[int(np.argmin(d))][0]
            return p + robot.foot_radius * (n / max(np.linalg.norm(n), 1e-12)), best, p

        for (a0, a1), (b0, _) in zip(runs[:-1], runs[1:]):
            pa, ia, ca = centre(a0)
            pb, ib, cb = centre(b0)
            tasks.append(SwingTask(l, float(t[a1 + 1]), float(t[b0]), pa, pb, ia, ib, ca, cb))
    return sorted(tasks, key=lambda s: (s.t0, s.leg))


def hermite(t: np.ndarray, x: np.ndarray, v: np.ndarray, tq: float) -> np.ndarray:
    """Cubic Hermite through knots ``t`` with values ``x`` and slopes ``v`` at ``tq``
    (clamped to the knots), as sim/reference.py's ``com_at``."""
    tc = min(max(tq, t[0]), t[-1])
    k = int(np.clip(np.searchsorted(t, tc, side="right") - 1, 0, len(t) - 2))
    h = t[k + 1] - t[k]
    s = (tc - t[k]) / h
    return ((2 * s**3 - 3 * s**2 + 1) * x[k] + (s**3 - 2 * s**2 + s) * h * v[k]
            + (-2 * s**3 + 3 * s**2) * x[k + 1] + (s**3 - s**2) * h * v[k + 1])  # fmt: skip


def trunks_of(plan: Plan, robot: RobotModel, tasks: list[SwingTask]) -> dict[str, Trunk]:
    """The level trunk of stage 2's motion (``"cwc"``) and of the ZMP baseline (``"zmp"``,
    when the plan has it on the same knots) as functions of time (module docstring)."""
    m = plan.motion
    assert m is not None
    t = np.asarray(m.t, float)
    yt, yv = [t[0]], [plan.scenario.start.yaw]
    for s in tasks:
        if s.to_footstep >= 0 and plan.footsteps[s.to_footstep].phase > 0:
            yt.append(s.t1)
            yv.append(plan.footsteps[s.to_footstep].yaw)
    order = np.argsort(np.asarray(yt), kind="stable")  # robots.frames.interp_yaw, once
    yt_a, yv_a = np.asarray(yt)[order], np.unwrap(np.asarray(yv)[order])
    com_B = np.asarray(robot.com_B, float)
    coms = {"cwc": (np.asarray(m.com, float), np.asarray(m.com_velocity, float))}
    z = plan.zmp
    if z is not None and len(z.t) == len(t) and np.allclose(z.t, t):
        c = np.asarray(z.com, float)
        v = np.gradient(c, t, axis=0)
        v[0] = m.com_velocity[0]
        coms["zmp"] = (c, v)

    def make(c: np.ndarray, v: np.ndarray) -> Trunk:
        def trunk(tq: float) -> tuple[np.ndarray, float]:
            yaw = float(np.interp(tq, yt_a, yv_a))
            return hermite(t, c, v, tq) - rot_z(yaw) @ com_B, yaw

        return trunk

    return {k: make(c, v) for k, (c, v) in coms.items()}


def stance_clearance(poser: LegPoser, l: int, p: np.ndarray, t0: float, t1: float,
                     trunks: list[Trunk], rate: float = 10.0) -> float:  # fmt: skip
    """Least shank clearance of leg ``l`` standing on foot centre ``p`` from ``t0`` to ``t1``
    under each trunk, sampled at ``rate`` Hz [m] (``inf``: nothing near). Swings cannot
    change it: a foothold whose shank touches the terrain in stance is stage 1's to avoid."""
    ts = np.linspace(t0, t1, max(3, int(np.ceil((t1 - t0) * rate)) + 1))
    feet = np.repeat(np.asarray(p, float)[None], len(ts), axis=0)
    out = np.inf
    for tr in trunks:
        pose = [tr(float(t)) for t in ts]
        near = _near(poser.prisms, np.vstack([feet, [b for b, _ in pose]]), NEAR)
        out = min(out, float(poser.measure(l, feet, pose, near)[1].min()))
    return out


def terrain_top(prisms_regions, p0: np.ndarray, p1: np.ndarray, r: float) -> float | None:
    """The highest terrain under the straight path between the contact points ``p0, p1``
    plus the foot radius, as sim/reference.py's ``swing_top`` reads it for the unplanned
    shape [m]."""
    top = -np.inf
    for u in np.linspace(0.0, 1.0, 25):
        xy = (1 - u) * p0[:2] + u * p1[:2]
        for reg in prisms_regions:
            if reg.signed_distance_xy(xy) <= r + 0.01:
                top = max(top, float(reg.height_at(xy)))
    return None if not np.isfinite(top) else top + r


@dataclass
class SwingPlan:
    """All swings of a plan: the documents, the results, the time it took [s]."""

    swings: list[Swing]
    results: list[SwingResult]
    seconds: float
    message: str


def plan_swings(plan: Plan, robot: RobotModel, *, margin: float = MARGIN) -> SwingPlan:
    """Plan every swing of ``plan`` (which has a motion; see the module docstring)."""
    start = time.perf_counter()
    regions = plan.scenario.region_objects()
    prisms = prisms_of(regions)
    tasks = swing_tasks(plan, robot)
    trunks = list(trunks_of(plan, robot, tasks).values())
    poser = LegPoser(robot, prisms)
    swings, results = [], []
    t_end = float(plan.motion.t[-1]) if plan.motion is not None else 0.0
    for n, s in enumerate(tasks):
        nxt = next((u for u in tasks[n + 1 :] if u.leg == s.leg), None)
        stance = stance_clearance(poser, s.leg, s.p1, s.t1, nxt.t0 if nxt else t_end, trunks)
        top = terrain_top(regions, s.c0, s.c1, robot.foot_radius)
        res = plan_swing(poser, s.leg, s.p0, s.p1, s.t0, s.t1, trunks, top=top, margin=margin)
        results.append(res)
        swings.append(
            Swing(
                leg=plan.legs[s.leg],
                from_footstep=s.from_footstep,
                to_footstep=s.to_footstep,
                t0=s.t0,
                t1=s.t1,
                waypoints=res.waypoints.tolist(),  # unrounded: the unplanned shape exactly
                clearance_foot=_finite(res.clearance_foot),
                clearance_shank=_finite(res.clearance_shank),
                clear=res.clear,
                raised=round(res.raised, 6),
                note=res.note,
                clearance_stance_shank=_finite(stance),
                reach_error=round(res.reach_error, 6),
            )
        )
    bad = [i for i, r in enumerate(results) if not r.clear]
    message = ""
    if bad:
        worst = min(bad, key=lambda i: min(results[i].clearance_foot, results[i].clearance_shank))
        w = swings[worst]
        message = (
            f"swings: {len(bad)} of {len(swings)} do not clear the terrain by "
            f"{margin * 1000:.0f} mm (worst: {w.leg} at t = {w.t0:.2f} s, foot "
            f"{_mm(w.clearance_foot)}, shank {_mm(w.clearance_shank)}; {w.note})"
        )
    low = [w for w in swings if w.clearance_stance_shank is not None
           and w.clearance_stance_shank < STANCE_MARGIN]  # fmt: skip
    if low:
        w = min(low, key=lambda w: w.clearance_stance_shank or 0.0)
        message += "; " if message else ""
        message += (
            f"stance: {len(low)} footholds leave a shank within {STANCE_MARGIN * 1000:.0f} mm "
            f"of the terrain while standing (worst: {w.leg} from t = {w.t1:.2f} s, "
            f"{_mm(w.clearance_stance_shank)}; the swing cannot change that)"
        )
    far = [w for w in swings if w.reach_error > REACH_TOL]
    if far:
        w = max(far, key=lambda w: w.reach_error)
        message += "; " if message else ""
        message += (
            f"reach: {len(far)} swings ask for the foot out of the leg's reach (worst: {w.leg} "
            f"at t = {w.t0:.2f} s, {w.reach_error * 1000:.0f} mm; measured where the leg IK "
            f"puts it)"
        )
    return SwingPlan(swings, results, time.perf_counter() - start, message)


def _finite(x: float) -> float | None:
    return round(float(x), 6) if np.isfinite(x) else None


def _mm(x: float | None) -> str:
    return "nothing near" if x is None else f"{x * 1000:.0f} mm"
