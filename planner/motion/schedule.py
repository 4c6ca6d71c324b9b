"""The knot schedule: from stage-1 footsteps to knots, contacts per knot and the nominal CoM.

Timeline (thesis §4.2.1–4.2.2, fig. 4.3): an all-feet-down rest, then for every gait phase
(in increasing phase index) the swing of the legs of that phase followed by an all-feet-down
transfer, then a final rest. Knots every ``dt``; a knot at lift-off belongs to the swing (its
legs carry no force from that instant), a knot at touch-down belongs to the transfer (the
landed foot carries force). Feet in contact stand at their latest foothold.

Degenerate support sets are refused here, before anything is solved: a swing that leaves fewer
than two feet on the ground cannot balance a robot on point feet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.motion.params import MotionParams
from planner.plan import Footstep
from robots.frames import interp_yaw


class ScheduleError(ValueError):
    """The footsteps cannot be scheduled; ``kind`` is ``"infeasible"`` or ``"error"``."""

    def __init__(self, kind: str, message: str):
        self.kind = kind
        super().__init__(message)


@dataclass(frozen=True)
class Contact:
    """A foot in contact: leg, foothold [m], surface normal (unit, up), μ, region index."""

    leg: str
    position: tuple[float, float, float]
    normal: tuple[float, float, float]
    mu: float
    region: int


@dataclass(frozen=True)
class Swing:
    """One leg's swing: from its foothold ``start`` (lift-off at knot ``k0``, the first knot
    without it) to ``end`` (touch-down at knot ``k1``, the first knot with it again), so the
    swing lasts ``(k1 − k0) dt`` and its time progress at knot k is ``(k − k0) / (k1 − k0)``
    (the tracking reference's, sim/reference.py)."""

    leg: str
    start: Contact
    end: Contact
    k0: int
    k1: int


@dataclass
class Schedule:
    """Knots of the motion and what touches the ground at each.

    Attributes:
        t: (K,) knot times [s].
        phase_of_knot: (K,) gait phase (0 for the initial rest; a transfer or the final
            rest carries the phase that precedes it).
        kind_of_knot: ("rest" | "swing" | "transfer") per knot.
        contacts: per knot, the feet in contact.
        nominal_com: (K, 3) r*: mean of the feet (a swinging foot interpolated from lift-off
            to touch-down) at ``com_height`` over their mean height [m].
        support_height: (K,) mean height of the feet in contact [m].
        legs: the robot's legs in contract order.
        yaw: (K,) trunk yaw [rad]: the initial stance's yaw, then each phase's footstep yaw
            (stage 1's cycle yaw) from its touch-down knot, linearly interpolated in time
            between touch-downs (unwrapped) — the same reference ``sim/reference.py`` tracks.
        swings: every leg's swings in time order (:class:`Swing`).
    """

    t: np.ndarray
    phase_of_knot: np.ndarray
    kind_of_knot: list[str]
    contacts: list[list[Contact]]
    nominal_com: np.ndarray
    support_height: np.ndarray
    legs: tuple[str, ...]
    yaw: np.ndarray | None = None
    swings: tuple[Swing, ...] = ()

    @property
    def n_knots(self) -> int:
        return len(self.t)

    def positions(self, k: int) -> np.ndarray:
        return np.array([c.position for c in self.contacts[k]], dtype=float).reshape(-1, 3)

    def normals(self, k: int) -> np.ndarray:
        return np.array([c.normal for c in self.contacts[k]], dtype=float).reshape(-1, 3)

    def mus(self, k: int) -> list[float]:
        return [c.mu for c in self.contacts[k]]


def _contact(fs: Footstep, regions) -> Contact:
    if not 0 <= fs.region < len(regions):
        raise ScheduleError(
            "error",
            f"footstep of {fs.leg} (phase {fs.phase}) names region {fs.region}, "
            f"but there are {len(regions)} regions",
        )
    reg = regions[fs.region]
    return Contact(
        fs.leg,
        tuple(float(x) for x in fs.position),
        tuple(float(x) for x in reg.normal),
        float(reg.mu),
        int(fs.region),
    )


def build_schedule(
    footsteps: list[Footstep], legs: tuple[str, ...], regions, params: MotionParams
) -> Schedule:
    """Knots, contacts and nominal CoM for ``footsteps`` (initial stance first, phase 0).

    Raises:
        ScheduleError: malformed footsteps (``kind="error"``) or a swing leaving fewer than
            two feet in support (``kind="infeasible"``), naming the phase and time.
    """
    initial = [f for f in footsteps if f.phase == 0]
    got = sorted(f.leg for f in initial)
    if got != sorted(legs):
        raise ScheduleError(
            "error",
            f"the initial stance (phase 0) must place each of {', '.join(legs)} once; "
            f"got {', '.join(got) or 'none'}",
        )
    steps = [f for f in footsteps if f.phase > 0]
    for f in steps:
        if f.leg not in legs:
            raise ScheduleError("error", f"footstep names unknown leg {f.leg!r}")
    if any(f.phase < 0 for f in footsteps):
        raise ScheduleError("error", "footstep phases must be >= 0")
    phases = sorted({f.phase for f in steps})
    n_sw = max(1, params.knots(params.swing_duration))
    n_tr = max(0, params.knots(params.transfer_duration))
    n_rest = max(1, params.knots(params.rest_duration))

    current = {f.leg: _contact(f, regions) for f in initial}
    knots_contacts: list[list[Contact]] = []
    kinds: list[str] = []
    phase_of: list[int] = []
    swings: list[Swing] = []
    feet_xyz: list[np.ndarray] = []  # mean-foot nominal per knot

    def stance_mean() -> np.ndarray:
        return np.array([current[leg].position for leg in legs]).mean(axis=0)

    def add_full(kind: str, phase: int, count: int) -> None:
        for _ in range(count):
            knots_contacts.append([current[leg] for leg in legs])
            kinds.append(kind)
            phase_of.append(phase)
            feet_xyz.append(stance_mean())

    add_full("rest", 0, n_rest)
    t_cursor = n_rest
    yaw_k = [0]  # knot indices and yaws of the touch-downs (the start first)
    yaw_v = [float(np.mean(np.unwrap([f.yaw for f in initial])))]
    for ph in phases:
        moving = [f for f in steps if f.phase == ph]
        swing_legs = [f.leg for f in moving]
        if len(set(swing_legs)) != len(swing_legs):
            raise ScheduleError("error", f"phase {ph} moves the same leg twice")
        support = [leg for leg in legs if leg not in swing_legs]
        if len(support) < 2:
            t0 = t_cursor * params.dt
            which = f"only {support[0]}" if support else "no foot"
            raise ScheduleError(
                "infeasible",
                f"phase {ph} (t={t0:.2f} s) leaves {which} in support: "
                + (
                    "a single point foot cannot balance the robot"
                    if support
                    else "the robot would be in flight"
                ),
            )
        start = {f.leg: np.array(current[f.leg].position) for f in moving}
        target = {f.leg: _contact(f, regions) for f in moving}
        for j in range(n_sw):
            knots_contacts.append([current[leg] for leg in support])
            kinds.append("swing")
            phase_of.append(ph)
            s = j / n_sw
            pts = []
            for leg in legs:
                if leg in target:
                    pts.append((1 - s) * start[leg] + s * np.array(target[leg].position))
                else:
                    pts.append(np.array(current[leg].position))
            feet_xyz.append(np.mean(pts, axis=0))
        swings += [Swing(f.leg, current[f.leg], target[f.leg], t_cursor, t_cursor + n_sw)
                   for f in moving]  # fmt: skip
        current.update(target)
        t_cursor += n_sw
        yaw_k.append(t_cursor)
        yaw_v.append(float(np.mean(np.unwrap([f.yaw for f in moving]))))
        add_full("transfer", ph, n_tr)
        t_cursor += n_tr
    add_full("rest", phases[-1] if phases else 0, n_rest + 1)  # +1: the final knot

    K = len(knots_contacts)
    t = np.arange(K) * params.dt
    feet = np.array(feet_xyz)
    support_h = np.array([np.mean([c.position[2] for c in cs]) for cs in knots_contacts])
    nominal = feet.copy()
    nominal[:, 2] = feet[:, 2] + params.com_height
    yaw = interp_yaw(np.arange(K), yaw_k, yaw_v)
    return Schedule(
        t=t,
        phase_of_knot=np.array(phase_of, dtype=int),
        kind_of_knot=kinds,
        contacts=knots_contacts,
        nominal_com=nominal,
        support_height=support_h,
        legs=tuple(legs),
        yaw=yaw,
        swings=tuple(swings),
    )
