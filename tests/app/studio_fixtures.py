"""Hand-built plan documents and a fake job runner for the studio tests.

The plan is a statically plausible crawl on flat ground: one leg moves per phase (LH, LF, RH,
RF), each swing lasting ``swing_duration``; the CoM sits over the centroid of the support feet
at the robot's nominal height and the weight is shared equally by the feet in contact. It is
valid per :class:`planner.plan.Plan` — that is all the display needs; it is not a planner.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import robots
from app.io import parse_scenario
from planner.plan import Plan
from terrains import scenarios as builtin

CRAWL = ("LH", "LF", "RH", "RF")


def hand_plan(scenario: str | dict = "flat-littledog", step: float = 0.06, cycles: int = 2) -> dict:
    doc = builtin.load(scenario) if isinstance(scenario, str) else scenario
    sc = parse_scenario(doc)
    robot = robots.load(sc.robot)
    legs = list(robot.leg_names)
    feet = robot.nominal_stance_W(sc.start.xy, sc.start.yaw)
    steps = [
        {"leg": leg, "position": feet[i].tolist(), "yaw": 0.0, "region": 0, "phase": 0}
        for i, leg in enumerate(legs)
    ]
    order = [leg for leg in CRAWL if leg in legs] or legs
    phase = 0
    for _ in range(cycles):
        for leg in order:
            phase += 1
            i = legs.index(leg)
            feet[i, 0] += step
            steps.append(
                {"leg": leg, "position": feet[i].tolist(), "yaw": 0.0, "region": 0, "phase": phase}
            )
    T, dt = sc.motion.swing_duration, sc.motion.dt
    t = np.arange(0.0, phase * T + 1e-9, dt)
    mass = robot.mass
    com, contacts, margin, kk, pok = [], [], [], [], []
    cur = robot.nominal_stance_W(sc.start.xy, sc.start.yaw)
    moves = [s for s in steps if s["phase"] > 0]
    for tk in t:
        p_now = min(int(np.floor(tk / T + 1e-9)) + 1, phase)
        done = [
            s
            for s in moves
            if s["phase"] < p_now or (s["phase"] == phase and tk >= phase * T - 1e-9)
        ]
        pos = cur.copy()
        for s in done:
            pos[legs.index(s["leg"])] = s["position"]
        swinging = (
            {s["leg"] for s in moves if s["phase"] == p_now} if 0 < tk < phase * T - 1e-9 else set()
        )
        knot = [
            {
                "leg": leg,
                "position": pos[i].tolist(),
                "normal": [0.0, 0.0, 1.0],
                "mu": sc.friction,
                "force": [0.0, 0.0, 9.81 * mass / (len(legs) - len(swinging))],
            }
            for i, leg in enumerate(legs)
            if leg not in swinging
        ]
        support = np.array([c["position"] for c in knot])
        c = support.mean(axis=0) + [0, 0, robot.nominal_height]
        com.append(c.tolist())
        contacts.append(knot)
        margin.append(0.5 + 0.1 * np.cos(tk))
        kk.append([0.0, 0.001 * np.sin(tk), 0.0])
        pok.append(p_now)
    K = len(t)
    zeros = [[0.0, 0.0, 0.0]] * K
    plan = {
        "status": "optimal",
        "message": "hand-built test plan",
        "robot": robot.id,
        "legs": legs,
        "scenario": doc,
        "footsteps": steps,
        "motion": {
            "mass": mass,
            "t": t.tolist(),
            "com": com,
            "com_velocity": zeros,
            "com_acceleration": zeros,
            "angular_momentum": kk,
            "cwc_margin": margin,
            "contacts": contacts,
            "phase_of_knot": pok,
        },
        "zmp": {
            "t": t.tolist(),
            "com": com,
            "com_acceleration": zeros,
            "zmp": [[x, y, 0.0] for x, y, _ in com],
            "cwc_margin": [m - 0.3 for m in margin],
        },
        "stats": {"footstep_solve_s": 0.01, "motion_solve_s": 0.02, "solver": "hand"},
    }
    return Plan.model_validate(plan).model_dump(mode="json")


def hand_check(plan: dict) -> dict:
    """A check document whose recording replays the plan's own trunk (nominal joints); its
    touch-downs land 2 mm x (leg index + 1) ahead of their footholds (the gait diagram's
    touch-downs after the first stance)."""
    from app.studio_gait import gait_diagram
    from app.studio_timeline import Timeline
    from robots.frames import yaw_quat_wxyz

    robot = robots.load(plan["robot"])
    tl = Timeline(plan, robot)
    names = list(robot.q_nominal)
    base, quat, feet = [], [], []
    for t in tl.t:
        b, yaw = tl.base_at(float(t))
        base.append(b.tolist())
        quat.append(yaw_quat_wxyz(yaw).tolist())
        feet.append(tl.feet_at(float(t)).tolist())
    n = len(tl.t)
    touchdowns = []
    for leg_i, stances in enumerate(gait_diagram(tl).stances_s):
        for t_td, _ in stances:
            if t_td <= 0.0:
                continue  # the initial stance is not a touch-down
            planned = tl.feet_at(float(t_td) + 1e-6)[leg_i]
            err = 0.002 * (leg_i + 1)
            touchdowns.append(
                {
                    "leg": tl.legs[leg_i],
                    "footstep": -1,
                    "t_planned": float(t_td),
                    "t_actual": float(t_td),
                    "planned": planned.tolist(),
                    "actual": (planned + [err, 0.0, 0.0]).tolist(),
                    "error_m": err,
                }
            )
    worst = max((td["error_m"] for td in touchdowns), default=0.0)
    rec = {
        "rate_hz": 10.0,
        "joint_names": names,
        "legs": tl.legs,
        "t": tl.t.tolist(),
        "base_position": base,
        "base_quaternion": quat,
        "joint_positions": [[robot.q_nominal[j] for j in names]] * n,
        "feet": feet,
        "contacts": [[True] * len(tl.legs)] * n,
        "planned_base_position": base,
        "planned_base_yaw": [0.0] * n,
        "planned_com": base,
        "planned_feet": feet,
    }
    return {
        "format": "legstudio.check/1",
        "ok": True,
        "reached_goal": True,
        "fell": False,
        "max_foothold_error_m": worst,
        "max_slip_m": 0.001,
        "sim_time_s": tl.duration,
        "wall_time_s": 1.0,
        "recording": rec,
        "touchdowns": touchdowns,
        "thresholds": [
            {
                "name": "foothold_error_m",
                "measured": worst,
                "limit": 0.03,
                "margin": 0.03 - worst,
                "fraction": worst / 0.03,
            }
        ],
    }


@dataclass
class FakeInfo:
    id: str
    kind: str = "plan"
    state: str = "queued"
    progress: float = 0.0
    message: str = ""
    result: dict | None = None
    error: str | None = None

    @property
    def final(self) -> bool:
        return self.state in ("done", "failed", "cancelled")


#: the longest a gated job waits for its gate [s]: longer than any test's wait for a page, so a
#: held job cannot finish on its own while a loaded machine is still clicking the second Plan
#: (it did at 30 s: the second click then started a job instead of being refused)
GATE_S = 600.0


@dataclass
class FakeRunner:
    """The JobRunner API (submit/get/cancel/wait) answering ``hand_plan`` of the payload.

    ``gate`` (an Event) holds each job in ``running`` until set (at most ``GATE_S``), to test
    a second Plan;
    ``edit_plan`` (plan -> plan), if set, changes each answered plan (a missed goal, ...).
    """

    gate: threading.Event | None = None
    edit_plan: Callable[[dict], dict] | None = None
    delay_s: float = 0.05
    jobs: dict = field(default_factory=dict)
    payloads: list = field(default_factory=list)
    callbacks: dict = field(default_factory=dict)

    def submit(self, kind, payload, *, time_limit_s=None, on_update=None):
        jid = f"job{len(self.jobs) + 1}"
        info = FakeInfo(jid)
        self.jobs[jid] = info
        self.callbacks[jid] = on_update
        self.payloads.append(payload)

        def work():
            info.state, info.progress, info.message = "running", 0.3, "footsteps"
            if on_update:
                on_update(info)
            if self.gate is not None:
                self.gate.wait(GATE_S)
            time.sleep(self.delay_s)
            if info.state == "cancelled":
                return
            if kind == "check":
                info.result = hand_check(getattr(payload, "plan", payload))  # a CheckRequest
            else:
                plan = hand_plan(payload)
                info.result = self.edit_plan(plan) if self.edit_plan else plan
            info.state, info.progress, info.message = "done", 1.0, "done"
            if on_update:
                on_update(info)

        threading.Thread(target=work, daemon=True).start()
        return jid

    def get(self, jid):
        return self.jobs[jid]

    def cancel(self, jid):
        info = self.jobs[jid]
        if not info.final:
            info.state, info.error = "cancelled", "cancelled by the user"
            if self.callbacks.get(jid):
                self.callbacks[jid](info)
        return info

    def wait(self, jid, timeout=None):
        end = time.monotonic() + (timeout or 30)
        while not self.jobs[jid].final and time.monotonic() < end:
            time.sleep(0.01)
        return self.jobs[jid]
