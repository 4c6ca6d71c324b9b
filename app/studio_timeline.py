"""The plan as a function of time, for playback in the studio (pure; unit-tested).

A :class:`Timeline` is built from a plan document (dict, ``legstudio.plan/1``) and the robot's
planner model. It answers, for any time ``t`` [s]: where each foot is (its contact point: the
foothold in stance, the swing trajectory in the air), which feet are in contact with which
force, where the CoM is, and the trunk pose.

A plan with a motion is read by the MuJoCo check's own reference,
:class:`sim.reference.MotionReference` (no MuJoCo import), so the studio plays what the check
tracks: its contact schedule (lift-off at the first knot without the foot), swing trajectories
(the plan's planned swings, ``plan.swings``, cleared against the terrain by foot and shank;
in older plans without them the unplanned shape, apex clearing the terrain under the path),
cubic-Hermite CoM, the trunk level at stage 1's cycle yaw interpolated through the
touch-downs, its position putting the robot's CoM on the planned CoM. What is planned and what
is only drawn, honestly: contacts, forces, CoM and the gait come from the plan (stage 2), the
swings from the swing planner (raised where the terrain needs it, not optimised); the level
trunk is the tracking reference's.

When the plan has no motion (stage 1 only), the timing is synthesised from the phases (one
``motion.swing_duration`` per phase), the feet swing on the same curve (without the terrain
clearance), the yaw is interpolated through the touch-downs the same way (or, if the footsteps
do not match the contacts, the best rigid fit of the nominal stance to the current feet) and
the trunk sits ``nominal_height`` above the feet; the studio says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.studio_gait import phase_stances
from app.studio_scene import fit_yaw, swing_arc, swing_point
from planner.plan import Plan
from robots.frames import interp_yaw, rot2, rot_z
from sim.reference import MotionReference


@dataclass(frozen=True)
class Swing:
    leg: int
    t_lift: float  # [s]
    t_touch: float  # [s]
    p0: np.ndarray  # lift-off foothold [m]
    p1: np.ndarray  # touch-down foothold [m]


class Timeline:
    """Playback of a plan. ``legs`` in contract order; ``t`` the knot times [s]."""

    def __init__(self, plan: dict, robot) -> None:
        self.robot = robot
        self.legs: list[str] = list(plan.get("legs") or robot.leg_names)
        self.leg_index = {name: i for i, name in enumerate(self.legs)}
        self.feet_B = np.array([robot.leg(n).nominal_foot_B for n in self.legs], dtype=float)
        self.com_B = np.asarray(robot.com_B, dtype=float)
        self.apex = float(robot.swing_height)
        motion = plan.get("motion")
        self.planned_motion = motion is not None
        #: the check's reference of a plan with a motion (None: stage 1 only)
        self.ref: MotionReference | None = None
        if motion is not None:
            self._from_motion(plan, motion)
            self.ref = MotionReference(Plan.model_validate(plan), robot)
        else:
            self._from_phases(plan)
        self.swings = self._swings()
        self._yaw_t, self._yaw = (None, None)
        if self.ref is None:
            self._yaw_t, self._yaw = self._planned_yaw(plan.get("footsteps") or [])

    # ----------------------------------------------------------------- construction
    def _from_motion(self, plan: dict, motion: dict) -> None:
        self.t = np.asarray(motion["t"], dtype=float)
        self._phase_of_knot = motion.get("phase_of_knot")  # stage 1's phase at each knot
        self.com = np.asarray(motion["com"], dtype=float)
        self.contacts: list[list[dict]] = [list(c) for c in motion["contacts"]]
        self.margin = np.asarray(motion.get("cwc_margin") or [np.nan] * len(self.t), float)
        k = np.asarray(motion.get("angular_momentum") or np.zeros((len(self.t), 3)), float)
        self.k_l1 = np.abs(k).sum(axis=1)
        bound = motion.get("angular_momentum_bound")
        self.k_bound = np.asarray(bound, float) if bound else None
        zmp = plan.get("zmp")
        self.zmp_com = np.asarray(zmp["com"], float) if zmp else None
        self.zmp_path = np.asarray(zmp["zmp"], float) if zmp else None
        self.zmp_margin = np.asarray(zmp["cwc_margin"], float) if zmp else None
        self.zmp_t = np.asarray(zmp["t"], float) if zmp else None

    def _from_phases(self, plan: dict) -> None:
        scenario = plan.get("scenario") or {}
        T = float((scenario.get("motion") or {}).get("swing_duration", 0.4))
        dt = float((scenario.get("motion") or {}).get("dt", 0.1))
        steps = plan.get("footsteps") or []
        self._steps, self._phase_s = list(steps), T  # the phases, for the gait diagram
        n_phase = max((s["phase"] for s in steps), default=0)
        end = max(n_phase * T, dt)
        self.t = np.arange(0.0, end + 1e-9, dt)
        current = {}
        moves: dict[int, list[dict]] = {}
        for s in steps:
            if s["phase"] == 0:
                current[s["leg"]] = s
            else:
                moves.setdefault(s["phase"], []).append(s)
        mu_default = float(scenario.get("friction", 1.0))
        self.contacts = []
        for tk in self.t:
            # the phase whose swing contains tk (phase p swings over ((p-1)T, pT))
            p_now = int(np.floor(tk / T + 1e-9)) + 1
            done = {}
            for p in range(1, min(p_now, n_phase + 1)):
                for s in moves.get(p, []):
                    done[s["leg"]] = s
            swinging = {s["leg"] for s in moves.get(p_now, [])} if tk > 1e-9 else set()
            knot = []
            for leg in self.legs:
                if leg in swinging:
                    continue
                s = done.get(leg, current.get(leg))
                if s is None:
                    continue
                knot.append(
                    {
                        "leg": leg,
                        "position": s["position"],
                        "normal": [0.0, 0.0, 1.0],
                        "mu": mu_default,
                        "force": None,
                    }
                )
            self.contacts.append(knot)
        self.com = None
        self.margin = None
        self.k_l1 = None
        self.k_bound = None
        self.zmp_com = self.zmp_path = self.zmp_margin = self.zmp_t = None

    def _swings(self) -> list[Swing]:
        if self.ref is not None:
            L, K = len(self.legs), len(self.t)
            self._pos = np.full((K, L, 3), np.nan)
            for k, knot in enumerate(self.contacts):
                for c in knot:
                    if (i := self.leg_index.get(c["leg"])) is not None:
                        self._pos[k, i] = c["position"]
            self._in_contact = ~np.isnan(self._pos[:, :, 0])
            return [
                Swing(l, a.t1, b.t0, a.point, b.point)
                for l, sts in enumerate(self.ref.stances)
                for a, b in zip(sts[:-1], sts[1:])
            ]
        L, K = len(self.legs), len(self.t)
        pos = np.full((K, L, 3), np.nan)
        for k, knot in enumerate(self.contacts):
            for c in knot:
                i = self.leg_index.get(c["leg"])
                if i is not None:
                    pos[k, i] = c["position"]
        self._pos = pos
        self._in_contact = ~np.isnan(pos[:, :, 0])
        swings = []
        for i in range(L):
            c = self._in_contact[:, i]
            k = 0
            while k < K:
                if c[k]:
                    k += 1
                    continue
                j = k
                while j < K and not c[j]:
                    j += 1
                lo, hi = k - 1, j  # last knot in contact before, first after
                if lo >= 0 and hi < K:
                    swings.append(
                        Swing(i, float(self.t[lo]), float(self.t[hi]), pos[lo, i], pos[hi, i])
                    )
                k = j
        return swings

    def _planned_yaw(self, steps: list[dict]) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Trunk yaw samples from stage 1: each swing lands on that leg's next footstep, whose
        ``yaw`` is the planned trunk yaw of its cycle; (None, None) if they do not match."""
        per_leg: dict[int, list[dict]] = {}
        for s in steps:
            if s["leg"] in self.leg_index:
                per_leg.setdefault(self.leg_index[s["leg"]], []).append(s)
        if not steps:
            return None, None
        samples = [(0.0, float(steps[0]["yaw"]))]
        count: dict[int, int] = {}
        for sw in sorted(self.swings, key=lambda s: s.t_touch):
            k = count.get(sw.leg, 0) + 1
            count[sw.leg] = k
            seq = per_leg.get(sw.leg, [])
            if k >= len(seq) or np.linalg.norm(np.asarray(seq[k]["position"]) - sw.p1) > 1e-3:
                return None, None
            samples.append((sw.t_touch, float(seq[k]["yaw"])))
        return np.array([s[0] for s in samples]), np.array([s[1] for s in samples])

    # ----------------------------------------------------------------- queries
    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    def knot(self, t: float) -> int:
        """Index of the last knot at or before ``t``."""
        return int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 1))

    def contacts_at(self, t: float) -> list[dict]:
        return self.contacts[self.knot(t)]

    def _normal(self, l: int, t: float) -> np.ndarray:
        """The contact normal of leg ``l`` at ``t``: its stance's, in the air the coming one's
        (the check's controller reads the same)."""
        ref = self.ref
        assert ref is not None
        sw = ref.swing_of(l, t)
        st = ref.stance_of(l, t) or (sw[1] if sw is not None else ref.stances[l][-1])
        return st.normal

    def _foot_at(self, l: int, t: float) -> np.ndarray:
        """The reference's contact point of leg ``l`` at ``t`` [m] (NaN for a leg never down)."""
        ref = self.ref
        assert ref is not None
        if not ref.stances[l]:
            return np.full(3, np.nan)
        return ref.foot_at(l, t) - float(self.robot.foot_radius) * self._normal(l, t)

    def feet_at(self, t: float) -> np.ndarray:
        """Foot contact points (n_legs, 3) [m] at time ``t`` (in the air: the sphere centre's
        trajectory less the foot radius along the coming contact's normal)."""
        if self.ref is not None:
            return np.array([self._foot_at(l, t) for l in range(len(self.legs))])
        k = self.knot(t)
        feet = np.empty((len(self.legs), 3))
        for i in range(len(self.legs)):
            sw = next((s for s in self.swings if s.leg == i and s.t_lift <= t <= s.t_touch), None)
            if sw is not None:
                feet[i] = swing_point(
                    sw.p0, sw.p1, (t - sw.t_lift) / (sw.t_touch - sw.t_lift), self.apex
                )
                continue
            col = self._in_contact[:, i]
            before = np.nonzero(col[: k + 1])[0]
            idx = before[-1] if len(before) else np.nonzero(col)[0][0] if col.any() else None
            feet[i] = self._pos[idx, i] if idx is not None else np.nan
        return feet

    def swing_path(self, sw: Swing, samples: int = 12) -> np.ndarray:
        """Contact-point path of a swing [m], (samples, 3): what :meth:`feet_at` plays (the
        plan's planned swing when it has one, :meth:`MotionReference.foot_at`)."""
        if self.ref is None:
            return swing_arc(sw.p0, sw.p1, self.apex, samples)
        ts = np.linspace(sw.t_lift, sw.t_touch, samples)
        return np.array([self._foot_at(sw.leg, float(t)) for t in ts])

    def com_at(self, t: float) -> np.ndarray | None:
        """The planned CoM at ``t`` [m] (the check's cubic Hermite), None without a motion."""
        if self.ref is not None:
            return self.ref.com_at(t)[0]
        if self.com is None:
            return None
        return np.array([np.interp(t, self.t, self.com[:, j]) for j in range(3)])

    def base_at(self, t: float, feet: np.ndarray | None = None) -> tuple[np.ndarray, float]:
        """Trunk position [m] and yaw [rad] at ``t`` (level trunk; see the module docstring)."""
        if self.ref is not None:
            return self.ref.base_at(t)
        feet = self.feet_at(t) if feet is None else feet
        ok = ~np.isnan(feet[:, 0])
        yaw, txy = fit_yaw(feet[ok], self.feet_B[ok])
        if self._yaw_t is not None:
            yaw = float(interp_yaw(t, self._yaw_t, self._yaw))
            R = rot2(yaw)
            txy = feet[ok, :2].mean(axis=0) - R @ self.feet_B[ok, :2].mean(axis=0)
        z = float(np.mean(feet[ok, 2])) + float(self.robot.nominal_height)
        return np.array([txy[0], txy[1], z]), yaw

    # ----------------------------------------------------------------- plots
    def stance_intervals(self) -> list[list[tuple[float, float]]]:
        """Per leg, its stances as (touch-down, lift-off) [s], for the gait phase diagram
        (:mod:`app.studio_gait`): with a motion the check's contact schedule (lift-off at the
        first knot without the foot), without one the phases (one swing duration each)."""
        if self.ref is not None:
            return [[(s.t0, s.t1) for s in sts] for sts in self.ref.stances]
        return phase_stances(self._steps, self.legs, self._phase_s)

    def phase_starts(self) -> list[tuple[int, float]]:
        """(phase, start [s]) of every gait phase from 1 on, for the diagram's phase axis:
        with a motion the first knot of each phase (``motion.phase_of_knot``; none in older
        plans), without one ``(p - 1)`` swing durations."""
        if self.ref is not None:
            pok = self._phase_of_knot
            if not pok or len(pok) != len(self.t):
                return []
            return [
                (int(p), float(self.t[k]))
                for k, p in enumerate(pok)
                if p >= 1 and (k == 0 or pok[k - 1] != p)
            ]
        n = max((s["phase"] for s in self._steps), default=0)
        return [(p, (p - 1) * self._phase_s) for p in range(1, n + 1)]


@dataclass(frozen=True)
class ReferencePoses:
    """The MuJoCo check's reference pose of the robot along a plan, sampled at the check's IK
    rate: trunk position [m] (N, 3) and orientation ``wxyz`` (N, 4), joints [rad] (N, n) in
    ``joint_names`` order, at times ``t`` [s] (N,); ``ik_error`` the largest foot error of the
    IK over the plan [m] (the check's ``max_ik_error_m``)."""

    t: np.ndarray
    base: np.ndarray
    wxyz: np.ndarray
    q: np.ndarray
    joint_names: tuple[str, ...]
    ik_error: float = 0.0

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(trunk position, trunk ``wxyz``, joints) of the sample at or just before ``t``."""
        k = int(np.clip(np.searchsorted(self.t, t + 1e-9, side="right") - 1, 0, len(self.t) - 1))
        return self.base[k], self.wxyz[k], self.q[k]


def reference_poses(timeline: Timeline, joint_names) -> ReferencePoses | None:
    """What the check's controller aims the robot at (:func:`sim.controller.control_table`:
    :class:`robots.ik.LegIK` of the same reference from the nominal stance, stance feet rolling,
    the trunk tilted with the feet's plane and against the swing legs' momentum), so the drawn
    robot is the check's reference pose. None for a footsteps-only plan. About 1 s per 5 s of
    LittleDog walk: the studio computes it in the background."""
    if timeline.ref is None:
        return None
    import pinocchio as pin

    from robots.ik import LegIK
    from sim.controller import IK_RATE, control_table

    ref = timeline.ref
    ik = LegIK(timeline.robot, tuple(joint_names))
    n = int(np.ceil((ref.t_end - ref.t_start) * IK_RATE)) + 1
    ticks = ref.t_start + np.arange(n) / IK_RATE
    tb = control_table(ref, ik, ticks)
    tilt = np.zeros((n, 3)) if tb.tilt is None else tb.tilt
    wxyz = np.zeros((n, 4))
    for i in range(n):
        quat = pin.Quaternion(pin.exp3(tilt[i]) @ rot_z(float(tb.yaw[i])))
        wxyz[i] = quat.w, quat.x, quat.y, quat.z
    return ReferencePoses(ticks, tb.base, wxyz, tb.q, ik.joint_names, float(tb.ik_error))
