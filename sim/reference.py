"""What the robot should do at every instant, read from a plan: the tracking reference.

From the stage-2 motion (or the ZMP baseline over the same footsteps and knots):

* **contact schedule** -- a leg is in stance at a knot when it is listed in that knot's
  ``contacts``. A stance run of knots ``i..j`` holds the foot on that run's contact point
  from ``t_i``; following stage 2's convention (planner/motion/schedule.py) the foot lifts at
  the first knot without it (``t_{j+1}``, where its force has ramped to zero) and lands at the
  first knot of its next run, so a swing over ``n`` knots without contact lasts ``n * dt``;
* **swing-foot trajectory** -- the plan's own swing (``plan.swings``, planner/swing_plan.py:
  waypoints cleared against the terrain by the foot and the shank) where it has one for that
  leg and those lift-off and touch-down times; else (older plans) between the two footholds
  (foot-sphere centres, contact point + ``foot_radius`` along the surface normal): horizontal
  motion by a smooth step over the middle 70 % of the swing (the foot rises before moving and
  descends vertically onto the next foothold), height a smooth bump (zero vertical speed at
  both ends) whose apex clears by ``RobotModel.swing_height`` the higher foothold or the
  highest terrain under the path (:meth:`MotionReference.swing_top`). The horizontal progress
  is the same :func:`swing_blend` in both;
* **CoM** -- cubic Hermite through the knots' CoM and CoM velocity (stage-2 integrates with
  the same piecewise-polynomial model), **base** -- CoM minus the rotated nominal CoM offset,
  trunk level, yaw interpolated in time through the footsteps' cycle yaws at their touchdowns;
* **contact forces** -- the knots' planned forces, linearly interpolated, zero during swing.

Units: m, s, N, rad; world frame, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.plan import Plan
from planner.swing import planned_swing_point, swing_blend, swing_point  # noqa: F401
from robots.frames import interp_yaw, rot_z
from robots.model import RobotModel


@dataclass(frozen=True)
class Stance:
    """One stance of one leg.

    Attributes:
        t0, t1: stance start (touchdown) and end (lift-off) [s].
        point: contact point on the surface [m], (3,).
        normal: surface normal (unit), (3,).
        centre: foot-sphere centre while standing there [m], (3,).
        footstep: index into ``plan.footsteps`` of this foothold (-1 if none matches).
        mu: friction coefficient of the contact [-].
        region: index into the scenario's regions of this foothold's region (-1 if unknown).
    """

    t0: float
    t1: float
    point: np.ndarray
    normal: np.ndarray
    centre: np.ndarray
    footstep: int
    mu: float = 1.0
    region: int = -1


class MotionReference:
    """The reference of a plan's motion (see the module docstring).

    Args:
        plan: a plan with footsteps and a motion.
        robot: the robot the plan is for.
        motion: ``"cwc"`` (stage 2) or ``"zmp"`` (the baseline's CoM over the same knots; its
            contact forces are recovered by :func:`zmp_forces`).
    """

    def __init__(self, plan: Plan, robot: RobotModel, motion: str = "cwc") -> None:
        if plan.motion is None:
            raise ValueError("the plan has no motion (stage 2 did not run or failed)")
        m = plan.motion
        self.robot = robot
        self.legs = list(plan.legs)
        self.t = np.asarray(m.t, dtype=float)
        if len(self.t) < 2 or np.any(np.diff(self.t) <= 0):
            raise ValueError("motion.t must hold at least two increasing knot times")
        K, L = len(self.t), len(self.legs)
        self.mass = float(m.mass)
        self.in_contact = np.zeros((K, L), dtype=bool)
        self.points = np.full((K, L, 3), np.nan)
        self.normals = np.zeros((K, L, 3))
        self.mus = np.ones((K, L))
        self.forces = np.zeros((K, L, 3))
        for k, cs in enumerate(m.contacts):
            for c in cs:
                l = self.legs.index(c.leg)
                self.in_contact[k, l] = True
                self.points[k, l] = c.position
                self.normals[k, l] = c.normal
                self.mus[k, l] = c.mu
                self.forces[k, l] = c.force
        if motion == "cwc":
            self.com = np.asarray(m.com, float)
            self.com_vel = np.asarray(m.com_velocity, float)
            self.com_acc = np.asarray(m.com_acceleration, float)
        elif motion == "zmp":
            if plan.zmp is None:
                raise ValueError("the plan has no ZMP baseline")
            z = plan.zmp
            if len(z.t) != K or not np.allclose(z.t, self.t):
                raise ValueError("the ZMP baseline does not use the motion's knots")
            self.com = np.asarray(z.com, float)
            self.com_acc = np.asarray(z.com_acceleration, float)
            self.com_vel = _velocity_from(
                self.t, self.com, self.com_acc, np.asarray(m.com_velocity[0])
            )
            self.forces = zmp_forces(self)
        else:
            raise ValueError(f"motion must be 'cwc' or 'zmp', got {motion!r}")
        self.stances = [self._stances(l, plan) for l in range(L)]
        self.t_start, self.t_end = float(self.t[0]), float(self.t[-1])
        self._yaw_t, self._yaw = self._yaw_samples(plan)
        self.regions = plan.scenario.region_objects()
        self._tops: dict[tuple[int, int], float] = {}
        #: the plan's swings by (leg index, lift-off time in us): waypoints (n, 4)
        self.planned: dict[tuple[int, int], np.ndarray] = {}
        for sw in plan.swings:
            if sw.leg in self.legs and len(sw.waypoints) >= 2:
                key = (self.legs.index(sw.leg), round(sw.t0 * 1e6))
                self.planned[key] = np.asarray(sw.waypoints, dtype=float)

    # --- schedule ---------------------------------------------------------------------
    def _stances(self, l: int, plan: Plan) -> list[Stance]:
        t, c = self.t, self.in_contact[:, l]
        runs, k = [], 0
        while k < len(t):
            if not c[k]:
                k += 1
                continue
            j = k
            while j + 1 < len(t) and c[j + 1]:
                j += 1
            runs.append((k, j))
            k = j + 1
        out = []
        leg = self.legs[l]
        steps = [(i, f) for i, f in enumerate(plan.footsteps) if f.leg == leg]
        for k0, k1 in runs:
            t0 = t[k0]  # touch-down knot: the landed foot carries force
            t1 = t[-1] if k1 == len(t) - 1 else t[k1 + 1]  # lift-off knot: no force
            p = self.points[k0, l].copy()
            n = self.normals[k0, l] / max(np.linalg.norm(self.normals[k0, l]), 1e-12)
            best = -1
            if steps:
                d = [np.linalg.norm(np.asarray(f.position) - p) for _, f in steps]
                if min(d) < 1e-3:
                    best = steps[int(np.argmin(d))][0]
            centre = p + self.robot.foot_radius * n
            mu = float(self.mus[k0, l])
            region = plan.footsteps[best].region if best >= 0 else -1
            out.append(Stance(float(t0), float(t1), p, n, centre, best, mu, region))
        return out

    def _yaw_samples(self, plan: Plan) -> tuple[np.ndarray, np.ndarray]:
        """The start yaw, then each footstep's (cycle) yaw at its touch-down [s], [rad]."""
        ts, ys = [self.t_start], [plan.scenario.start.yaw]
        for st in (s for leg in self.stances for s in leg):
            if st.footstep >= 0 and plan.footsteps[st.footstep].phase > 0:
                ts.append(st.t0)
                ys.append(plan.footsteps[st.footstep].yaw)
        return np.asarray(ts, dtype=float), np.asarray(ys, dtype=float)

    # --- queries ----------------------------------------------------------------------
    def com_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Planned CoM position and velocity at ``t`` (cubic Hermite) [m], [m/s]."""
        tc = min(max(t, self.t_start), self.t_end)
        k = int(np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2))
        h = self.t[k + 1] - self.t[k]
        s = (tc - self.t[k]) / h
        p0, p1 = self.com[k], self.com[k + 1]
        v0, v1 = self.com_vel[k] * h, self.com_vel[k + 1] * h
        h00, h10, h01, h11 = (
            2 * s**3 - 3 * s**2 + 1,
            s**3 - 2 * s**2 + s,
            -2 * s**3 + 3 * s**2,
            s**3 - s**2,
        )
        d00, d10, d01, d11 = (
            6 * s**2 - 6 * s,
            3 * s**2 - 4 * s + 1,
            -6 * s**2 + 6 * s,
            3 * s**2 - 2 * s,
        )
        pos = h00 * p0 + h10 * v0 + h01 * p1 + h11 * v1
        vel = (d00 * p0 + d10 * v0 + d01 * p1 + d11 * v1) / h
        if t != tc:
            vel = np.zeros(3)
        return pos, vel

    def yaw_at(self, t: float) -> float:
        """Trunk yaw reference at ``t`` [rad]."""
        return float(interp_yaw(t, self._yaw_t, self._yaw))

    def base_at(self, t: float) -> tuple[np.ndarray, float]:
        """Base (trunk origin) position [m] and yaw [rad] at ``t``: CoM minus the CoM offset."""
        com, _ = self.com_at(t)
        yaw = self.yaw_at(t)
        return com - rot_z(yaw) @ self.robot.com_B, yaw

    def stance_of(self, l: int, t: float) -> Stance | None:
        """The stance leg ``l`` is in at ``t``, or None while it swings."""
        for st in self.stances[l]:
            if st.t0 <= t <= st.t1:
                return st
        return None

    def swing_of(self, l: int, t: float) -> tuple[Stance, Stance, float] | None:
        """(previous stance, next stance, progress in [0, 1]) if leg ``l`` swings at ``t``."""
        sts = self.stances[l]
        for a, b in zip(sts[:-1], sts[1:]):
            if a.t1 < t < b.t0:
                return a, b, (t - a.t1) / (b.t0 - a.t1)
        return None

    def swing_top(self, a: Stance, b: Stance) -> float:
        """Highest foot-sphere centre the swing from stance ``a`` to ``b`` must pass over [m]:
        the terrain height at :data:`SWING_SAMPLES` points along the straight path, on every
        region within a foot radius + 1 cm of it (so an edge beside the path counts), plus
        the foot radius."""
        key = (id(a), id(b))  # the stances live as long as the reference
        if key not in self._tops:
            r = self.robot.foot_radius
            top = -np.inf
            for u in np.linspace(0.0, 1.0, SWING_SAMPLES):
                xy = (1 - u) * a.point[:2] + u * b.point[:2]
                for reg in self.regions:
                    if reg.signed_distance_xy(xy) <= r + 0.01:
                        top = max(top, float(reg.height_at(xy)))
            self._tops[key] = top + r
        return self._tops[key]

    def foot_at(self, l: int, t: float) -> np.ndarray:
        """Reference foot-sphere centre of leg ``l`` at ``t`` [m], (3,)."""
        sw = self.swing_of(l, t)
        if sw is None:
            st = self.stance_of(l, t)
            if st is None:  # before the first or after the last stance
                sts = self.stances[l]
                st = sts[0] if t < sts[0].t0 else sts[-1]
            return st.centre.copy()
        a, b, tau = sw
        wp = self.planned_swing(l, a, b)
        if wp is not None:
            return planned_swing_point(wp, t)
        return swing_point(a.centre, b.centre, tau, self.robot.swing_height, self.swing_top(a, b))

    def planned_swing(self, l: int, a: Stance, b: Stance) -> np.ndarray | None:
        """The plan's waypoints (n, 4) of leg ``l``'s swing from stance ``a`` to ``b``, or
        None when the plan has none with those times (1 us) and end points (1 mm)."""
        wp = self.planned.get((l, round(a.t1 * 1e6)))
        if wp is None or abs(wp[-1, 0] - b.t0) > 1e-6:
            return None
        if (
            np.linalg.norm(wp[0, 1:] - a.centre) > 1e-3
            or np.linalg.norm(wp[-1, 1:] - b.centre) > 1e-3
        ):
            return None
        return wp

    def force_at(self, l: int, t: float) -> np.ndarray:
        """Planned ground force on foot ``l`` at ``t`` [N] (zero while swinging)."""
        if self.stance_of(l, t) is None:
            return np.zeros(3)
        tc = min(max(t, self.t_start), self.t_end)
        k = int(np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2))
        s = (tc - self.t[k]) / (self.t[k + 1] - self.t[k])
        return (1 - s) * self.forces[k, l] + s * self.forces[k + 1, l]

    def ground_height_at(self, t: float) -> float:
        """Mean height of the stance contact points at ``t`` (the local terrain) [m]."""
        zs = [st.point[2] for l in range(len(self.legs)) if (st := self.stance_of(l, t))]
        if not zs:
            zs = [self.foot_at(l, t)[2] - self.robot.foot_radius for l in range(len(self.legs))]
        return float(np.mean(zs))

    # --- the same queries at many instants at once ------------------------------------
    def sample(self, ts: np.ndarray) -> ReferenceSamples:
        """The reference at the times ``ts`` (n,) [s], vectorised: per instant and leg what
        :meth:`stance_of`, :meth:`swing_of`, :meth:`foot_at`, :meth:`force_at`,
        :meth:`com_at`, :meth:`yaw_at` and :meth:`ground_height_at` give one at a time (the
        same numbers, tests/sim/test_sim_reference.py), about 20x faster than those calls on a
        control table's IK grid."""
        ts = np.asarray(ts, dtype=float)
        n, L = len(ts), len(self.legs)
        stance = np.zeros((n, L), dtype=bool)
        blend = np.ones((n, L))
        normal, mu = np.zeros((n, L, 3)), np.ones((n, L))
        force, feet = np.zeros((n, L, 3)), np.zeros((n, L, 3))
        land_xy, land_region = np.zeros((n, L, 2)), np.full((n, L), -1, dtype=int)
        ground_z = np.zeros((n, L))  # stance contact height (where in stance)
        tc = np.clip(ts, self.t_start, self.t_end)
        k = np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2)
        w = ((tc - self.t[k]) / (self.t[k + 1] - self.t[k]))[:, None]
        for l in range(L):
            sts = self.stances[l]
            # before the first stance: its centre; otherwise the last one's until overwritten
            feet[:, l] = np.where((ts < sts[0].t0)[:, None], sts[0].centre, sts[-1].centre)
            normal[:, l], mu[:, l] = sts[-1].normal, sts[-1].mu
            for st in reversed(sts):  # the first stance containing t wins, as stance_of
                m = (st.t0 <= ts) & (ts <= st.t1)
                stance[m, l] = True
                feet[m, l], normal[m, l], mu[m, l] = st.centre, st.normal, st.mu
                ground_z[m, l] = st.point[2]
            fl = (1 - w) * self.forces[k, l] + w * self.forces[k + 1, l]
            force[:, l] = np.where(stance[:, l, None], fl, 0.0)
            for a, b in zip(sts[:-1], sts[1:]):
                m = (a.t1 < ts) & (ts < b.t0)
                if not m.any():
                    continue
                tau = (ts[m] - a.t1) / (b.t0 - a.t1)
                stance[m, l] = False  # swing_of comes first in foot_at
                blend[m, l] = swing_blend(tau)
                land_xy[m, l], land_region[m, l] = b.point[:2], b.region
                normal[m, l], mu[m, l] = b.normal, b.mu
                force[m, l] = 0.0
                wp = self.planned_swing(l, a, b)
                feet[m, l] = (
                    planned_swing_point(wp, ts[m]) if wp is not None else swing_point(
                        a.centre, b.centre, tau, self.robot.swing_height, self.swing_top(a, b))
                )  # fmt: skip
        n_st = stance.sum(axis=1)
        r = self.robot.foot_radius
        ground = np.where(
            n_st > 0,
            (ground_z * stance).sum(axis=1) / np.maximum(n_st, 1),
            (feet[:, :, 2] - r).mean(axis=1),
        )
        com, com_vel = self._com_many(ts)
        yaw = np.asarray(interp_yaw(ts, self._yaw_t, self._yaw), dtype=float)
        return ReferenceSamples(ts, stance, blend, normal, mu, force, feet, land_xy,
                                land_region, com, com_vel, yaw, ground)  # fmt: skip

    def _com_many(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`com_at` at every time of ``ts`` (n,): (n, 3), (n, 3)."""
        tc = np.clip(ts, self.t_start, self.t_end)
        k = np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2)
        h = (self.t[k + 1] - self.t[k])[:, None]
        s = (tc - self.t[k])[:, None] / h
        p0, p1 = self.com[k], self.com[k + 1]
        v0, v1 = self.com_vel[k] * h, self.com_vel[k + 1] * h
        pos = ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * v0
               + (-2 * s**3 + 3 * s**2) * p1 + (s**3 - s**2) * v1)  # fmt: skip
        vel = ((6 * s**2 - 6 * s) * p0 + (3 * s**2 - 4 * s + 1) * v0
               + (-6 * s**2 + 6 * s) * p1 + (3 * s**2 - 2 * s) * v1) / h  # fmt: skip
        vel[ts != tc] = 0.0
        return pos, vel


@dataclass
class ReferenceSamples:
    """:meth:`MotionReference.sample`: the reference at times ``t`` (n,) [s].

    Attributes:
        stance: leg in planned stance, (n, L).
        blend: horizontal swing progress (:func:`swing_blend`; 1 outside swings), (n, L).
        normal, mu: contact normal (n, L, 3) and friction (n, L) of the current stance, the
            next one while swinging, the last one otherwise.
        force: planned ground force [N] (zero in swing), (n, L, 3).
        feet: reference foot-sphere centres [m], (n, L, 3).
        land_xy, land_region: while swinging, the touch-down point (x-y) [m] (n, L, 2) and its
            region index (n, L) (-1 otherwise).
        com, com_vel: planned CoM [m] and its velocity [m/s], (n, 3).
        yaw: trunk yaw [rad], (n,).
        ground: mean height of the stance contact points [m], (n,).
    """

    t: np.ndarray
    stance: np.ndarray
    blend: np.ndarray
    normal: np.ndarray
    mu: np.ndarray
    force: np.ndarray
    feet: np.ndarray
    land_xy: np.ndarray
    land_region: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    yaw: np.ndarray
    ground: np.ndarray


SWING_SAMPLES = 25  # points along a swing's path at which the terrain height is read


def _velocity_from(t: np.ndarray, com: np.ndarray, acc: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """CoM velocity at the knots consistent with positions (central differences) [m/s]."""
    v = np.gradient(com, t, axis=0)
    v[0] = v0
    return v


GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s^2]


def min_norm_forces(
    points: np.ndarray, com: np.ndarray, mass: float, com_acc: np.ndarray
) -> np.ndarray:
    """The minimum-norm contact forces on feet at ``points`` (n, 3) [m] whose resultant is the
    gravito-inertial force ``m (c̈ - g)`` and whose moment about the CoM ``com`` is zero [N],
    (n, 3). Friction is not imposed."""
    n = len(points)
    A = np.zeros((6, 3 * n))
    for j in range(n):
        r = np.asarray(points[j], dtype=float) - com
        A[:3, 3 * j : 3 * j + 3] = np.eye(3)
        A[3:, 3 * j : 3 * j + 3] = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    b = np.r_[mass * (com_acc - GRAVITY), np.zeros(3)]
    return np.linalg.lstsq(A, b, rcond=None)[0].reshape(-1, 3)


def zmp_forces(ref: MotionReference) -> np.ndarray:
    """Contact forces that realise the ZMP baseline's CoM motion, per knot [N], (K, L, 3).

    :func:`min_norm_forces` on the knot's stance contacts (the ZMP planner assumes no angular
    momentum change). Friction is NOT imposed: the baseline does not know it, and whether the
    feet then slip is what the physics check measures.
    """
    out = np.zeros_like(ref.forces)
    for k in range(len(ref.t)):
        ls = np.flatnonzero(ref.in_contact[k])
        if len(ls) == 0:
            continue
        out[k, ls] = min_norm_forces(ref.points[k, ls], ref.com[k], ref.mass, ref.com_acc[k])
    return out
