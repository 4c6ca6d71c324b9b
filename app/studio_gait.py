"""The gait phase diagram of a plan and its footstep times, as data (pure; unit-tested).

A :class:`GaitDiagram` is what the thesis draws as the gait (its phase diagrams, fig. 1.3,
4.3, 5.6 and 5.8): one row per leg, stance as a filled bar, swing as a gap, over time [s],
with stage 1's phase index above. It comes from the plan document:

- a plan with a motion: the contact schedule the MuJoCo check tracks
  (:attr:`sim.reference.MotionReference.stances`, read through
  :meth:`app.studio_timeline.Timeline.stance_intervals`): a stance from the knot where the
  foot lands to the first knot without it;
- a plan of footsteps only: the phases, each ``motion.swing_duration`` long; a step of phase
  ``p`` swings over ``((p - 1) T, p T)``.

:func:`bar_rows` turns it into uPlot series (piecewise constant, two samples at every edge so
the bars have vertical sides); :func:`step_time` is the previous / next touch-down, what the
playback's step buttons jump to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: half the height of a leg's bar, in rows (rows are 1 apart)
BAR_HALF = 0.35
#: two times closer than this are one edge [s]
EDGE_TOL_S = 1e-6


@dataclass(frozen=True)
class GaitDiagram:
    """Stance intervals per leg.

    Attributes:
        legs: leg names in contract order (the first is drawn on top).
        stances_s: per leg, its stances as (touch-down, lift-off) [s], in time order.
        duration_s: the plan's duration [s].
        phase_starts_s: (phase, start [s]) of stage 1's gait phases (the thesis' phase
            index), for a phase axis over the time axis; empty when the plan has none.
    """

    legs: tuple[str, ...]
    stances_s: tuple[tuple[tuple[float, float], ...], ...]
    duration_s: float
    phase_starts_s: tuple[tuple[int, float], ...] = ()

    def in_stance(self, leg: int, t_s: float) -> bool:
        """Whether leg index ``leg`` is in stance at ``t_s`` [s] (at an edge: the later
        state; at the end: the last)."""
        end = self.duration_s
        return any(a <= t_s < b or (b >= end and a <= t_s <= b) for a, b in self.stances_s[leg])

    def touchdowns_s(self) -> np.ndarray:
        """Every footstep's touch-down after the start [s], sorted, one per distinct time."""
        ts = sorted(a for leg in self.stances_s for a, _ in leg if a > EDGE_TOL_S)
        return _unique(ts)

    def edges_s(self) -> np.ndarray:
        """0, every touch-down and lift-off, and the end [s], sorted and distinct."""
        ts = [0.0, self.duration_s]
        ts += [
            min(max(x, 0.0), self.duration_s) for leg in self.stances_s for ab in leg for x in ab
        ]
        return _unique(sorted(ts))


def _unique(ts: list[float]) -> np.ndarray:
    out: list[float] = []
    for t in ts:
        if not out or t - out[-1] > EDGE_TOL_S:
            out.append(float(t))
    return np.array(out, dtype=float)


def row_base(n_legs: int, leg: int) -> float:
    """The y of the bottom of leg index ``leg``'s bar (first leg on top; rows 1 apart)."""
    return n_legs - leg - BAR_HALF


def gait_diagram(timeline) -> GaitDiagram:
    """The gait diagram of ``timeline`` (:class:`app.studio_timeline.Timeline`)."""
    stances = tuple(
        tuple((float(a), float(b)) for a, b in leg) for leg in timeline.stance_intervals()
    )
    phases = tuple((int(p), float(t)) for p, t in timeline.phase_starts())
    return GaitDiagram(tuple(timeline.legs), stances, float(timeline.duration), phases)


def phase_ticks(
    diagram: GaitDiagram, max_labels: int = 12
) -> tuple[tuple[float, ...], tuple[str, ...]]:
    """Ticks of the phase axis: the start [s] and number of every ``k``-th phase, ``k`` the
    smallest of 1, 2, 5, 10, 20, … that leaves at most ``max_labels`` labels."""
    phases = diagram.phase_starts_s
    k = 1
    steps = (1, 2, 5)
    i = 0
    while len(phases) > max_labels * k:
        i += 1
        k = steps[i % 3] * 10 ** (i // 3)
    kept = [(p, t) for p, t in phases if (p - 1) % k == 0]
    return tuple(t for _, t in kept), tuple(str(p) for p, _ in kept)


def phase_stances(steps: list[dict], legs: list[str], swing_s: float) -> list[list[tuple]]:
    """Stance intervals [s] of a plan of footsteps only: phase ``p`` swings over
    ``((p - 1) swing_s, p swing_s)`` (the thesis' phase index, one swing duration each).

    Args:
        steps: the plan's footsteps (``leg``, ``phase``; phase 0 is the initial stance).
        legs: leg names in contract order.
        swing_s: the duration of one phase [s].
    """
    end = max((s["phase"] for s in steps), default=0) * swing_s
    out = []
    for leg in legs:
        phases = sorted(s["phase"] for s in steps if s["leg"] == leg and s["phase"] > 0)
        starts = [0.0] + [p * swing_s for p in phases]
        ends = [(p - 1) * swing_s for p in phases] + [end]
        out.append([(a, b) for a, b in zip(starts, ends) if b - a > EDGE_TOL_S or b >= end])
    return out


def bar_rows(diagram: GaitDiagram) -> tuple[np.ndarray, list[np.ndarray]]:
    """uPlot data of the diagram: times [s] and, per leg, its bar's top edge.

    A leg's series is ``row_base + 2 BAR_HALF`` in stance and ``row_base`` in swing; filled
    down to ``row_base`` (uPlot ``fillTo``) it draws the stance bars and leaves the swings
    empty. Every edge gets two samples at the same time (the state before, then after), so
    the straight lines between samples are the bars' vertical sides.
    """
    L, T = len(diagram.legs), diagram.duration_s
    edges = diagram.edges_s()
    x: list[float] = []
    sides: list[float] = []  # where to read the state: just before / just after the edge
    for e in edges:
        if e > EDGE_TOL_S:
            x.append(e)
            sides.append(e - 10 * EDGE_TOL_S)
        if e < T - EDGE_TOL_S or len(edges) == 1:
            x.append(e)
            sides.append(e + 10 * EDGE_TOL_S if e < T - EDGE_TOL_S else e)
    top = 2 * BAR_HALF
    rows = [
        np.array([row_base(L, i) + (top if diagram.in_stance(i, t) else 0.0) for t in sides])
        for i in range(L)
    ]
    return np.array(x, dtype=float), rows


def step_time(times_s: np.ndarray, t_s: float, direction: int, duration_s: float) -> float:
    """The next (``direction`` > 0) or previous (< 0) time of ``times_s`` from ``t_s`` [s];
    past the last one the end (``duration_s``), before the first one the start (0)."""
    times_s = np.asarray(times_s, float)
    if direction > 0:
        later = times_s[times_s > t_s + EDGE_TOL_S]
        return float(later[0]) if len(later) else float(duration_s)
    earlier = times_s[times_s < t_s - EDGE_TOL_S]
    return float(earlier[-1]) if len(earlier) else 0.0
