"""The first answer of a chunk: its integers chosen without branching, the rest one convex QP
(issue 11, "anytime" strategy).

The exact problem stays the thesis' MIQP (builder.py). This module finds a complete, feasible
point of it in milliseconds, so a plan exists before the branch-and-bound starts and whatever
stops SCIP (a time limit, a failure) still leaves a walkable plan:

1. **Trunk path.** The contact centre moves from the chunk's start toward the goal along the
   straight line, ``stride`` [m] per cycle (a fraction of :attr:`Structure.max_stride`, the
   stride the reach allows), stopping at the goal; the yaw of cycle ``m`` is the reference yaw
   (:func:`.structure.yaw_reference`, the yaw the objective pulls to), so its sin/cos segment
   is fixed -- or, where every stride stalls there, turned by :data:`YAW_OFFSET` of a segment
   either way (a trunk crossing a gap diagonally).
2. **Regions.** Each step's foothold goes to an allowed region holding its nominal place
   (eq. 3.3: trunk position + R(θ) p_k) among those within one step bound of the leg's
   previous region (ties: the lower height change); where the place is in a gap, the foot
   stays on its region (the trunk crosses first); where that walks less than 90 % of the planned
   way, the nearest region is tried too and the lower objective kept (a second QP).
3. **Gait.** The robot's template: the legs 2-coloured around the trunk (neighbour pairs of
   :mod:`.gait`), one phase per colour (a trot for a quadruped, a tripod for a hexapod), and
   the thesis' terrain rule -- a cycle with a step that rises or drops more than the roughness
   threshold ``γ_z`` is a crawl (one leg at a time: left side hind to front, then the right).
4. **Trimming.** Cycles after the one whose trunk target is the goal, and whose reference
   yaw is the goal's, are trimmed where the trim window allows it (eq. 3.13): a turn in place
   is at the goal's position from the first cycle, and trimming there left the yaw nothing
   to turn with (no first answer, so pass 1 waited for the chunk's MIQP).
5. **Roughness indicators** from the regions' heights at the nominal places (eq. 4.3–4.4).

With these fixed, the polish QP of the structure (:mod:`.polish`: every constraint family,
the objective plus the pull toward the nominal stance, compiled once per walk) gives the
footholds and yaws. If it is infeasible (the straight line crosses a hole wider than a step,
or the stride is too long for a region sequence), shorter strides are tried -- as they are where
the answer stalls (:data:`STALL_PROGRESS`), the lowest objective kept. With none feasible the
first answer is None and the exact MIQP is the only source of the chunk.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from planner.footsteps.polish import PolishProblem, integer_variables
from planner.footsteps.structure import Structure, point_region_distance, yaw_reference
from robots.frames import rot2

#: stride per cycle tried in turn, as fractions of ``Structure.max_stride`` [-]
STRIDES = (0.8, 0.55, 0.35)

#: an answer that moves under this fraction of its planned way (of more than a few cm)
#: stalls: :func:`first_answer` then tries the shorter strides too, and pass 1 of the walk
#: (planner/footsteps/plan.py) solves a chunk whose first answer still stalls by its MIQP.
#: Measured 2026-12-25 on a hand-made LittleDog field of 9 cm stones with 4 cm gaps: at 0.8
#: of the stride every foot waited on its stone (the chunk moved 1.9 cm), at 0.35 one foot
#: per side crossed (12.3 cm, objective 23332 against 28186); the longer stride's answer had
#: been kept, and 8 of the 10 chunks of pass 1 went to their MIQPs (27 s to the first plan) [-]
STALL_PROGRESS = 0.5

#: where every stride stalls with the trunk at the reference yaw, the search turns it by this
#: fraction of a yaw segment (``FootstepParams.yaw_segment``) either way [-]. Measured
#: 2026-12-25 on tilted_blocks-go2's third chunk (the front feet to cross a 0.212 m gap, go2's
#: stance discs allow 0.225 m): at the reference yaw every stride stalled (objective 208093,
#: 20 % of the way); turned 0.1 rad, 184902 and 2.2 times the way, the trunk then yawing to
#: 0.39 rad as the chunk's MIQP does
YAW_OFFSET = 0.25

#: the search past a chunk's first feasible answer (shorter strides, the turned trunk), or,
#: with none at the reference yaw, the turned trunk's search, solves at most this many
#: constraint rows in all, counted in the reduced QPs Clarabel sees (a work budget that does
#: not depend on the machine's speed, so neither does the plan): ~30 more QPs for LittleDog
#: (~1200 rows each), two for the hexapod, whose disc stance triples keep ~15000 rows and
#: 0.15-1 s a QP (a chunk's MIQP in pass 1 takes up to 5 s, :data:`.plan.QUICK_S`) [-]
EXTRA_ROWS = 30_000


@dataclass
class FirstAnswer:
    """A feasible point of the chunk MIQP: its integers and the QP's solution in ``pp.v``."""

    objective: float  # the MIQP objective at this point (without the polish term)
    solve_time_s: float  # wall time of the choice and the QP(s) [s]
    stride_m: float  # trunk stride per cycle used [m]
    tries: int  # QPs solved (one per stride tried)
    point: Point  # the solution, detached from the QP (which later solves overwrite)
    # how far the final stance centre moved toward the chunk's goal, as a fraction of the
    # trunk path's planned length [-] (1: all the way; a stall at a gap reads near 0)
    progress: float = 1.0
    planned_m: float = 0.0  # that planned length [m] (the stride times the cycles, at most
    # the distance to the goal)


class Point:
    """A solved point as the plan read-out sees a problem (``point.v.f.value`` ...), copied
    out of the polish QP's variables: f, theta and the fixed binaries; :attr:`values` holds
    every variable of the QP in creation order (the MIQP's start solution)."""

    def __init__(self, pp: PolishProblem) -> None:
        v = pp.v
        names = ("f", "theta", "t", "T", "H", "seg", "seg_cos", "dz_up", "dz_down")
        self.v = SimpleNamespace(**{k: _copy(getattr(v, k)) for k in names})
        self.values = [(x.name(), x.shape, None if x.value is None else np.array(x.value))
                       for x in _created(pp.problem)]  # fmt: skip

    def start_for(self, problem) -> dict[int, np.ndarray]:
        """This point as a start of ``problem`` (the chunk's MIQP, built by the same families
        in the same order as the QP it was solved in): ``{variable id: value}``, binaries
        rounded. Both problems create their variables in the same order (builder._families),
        so they are matched by creation order, then checked by shape and (where named) name;
        a mismatch stops the matching and SCIP completes the rest."""
        out: dict[int, np.ndarray] = {}
        for x, (name, shape, val) in zip(_created(problem), self.values):
            named = not name.startswith("var")
            if x.shape != shape or (named and x.name() != name):
                break
            if val is None:
                continue
            out[x.id] = np.round(val) if x.attributes.get("boolean") else val
        return out


def _created(problem) -> list:
    """``problem``'s variables in creation order (cvxpy ids increase with creation)."""
    return sorted(problem.variables(), key=lambda x: x.id)


def _copy(x):
    return None if x is None else SimpleNamespace(value=np.array(x.value, copy=True))


def gait_groups(st: Structure) -> list[list[int]]:
    """The legs 2-coloured around the trunk (no neighbours share a colour), each colour split
    so that ``min_stance`` legs stay down: the phases of the template gait, in order."""
    n = st.n
    ang = [math.atan2(p[1], p[0]) for p in st.nominal_xy]
    order = sorted(range(n), key=lambda k: ang[k])
    colour = {k: q % 2 for q, k in enumerate(order)}
    if n % 2:  # an odd ring cannot be 2-coloured: one leg at a time
        return [[k] for k in crawl_order(st)]
    cap = max(1, n - st.min_stance)
    groups: list[list[int]] = []
    for c in (colour[0], 1 - colour[0]):  # the colour of leg 0 first (deterministic)
        legs = sorted(k for k in range(n) if colour[k] == c)
        groups += [legs[q : q + cap] for q in range(0, len(legs), cap)]
    return groups


def crawl_order(st: Structure) -> list[int]:
    """One leg at a time: the left legs hind to front, then the right legs hind to front."""
    P = st.nominal_xy
    return sorted(range(st.n), key=lambda k: (P[k, 1] < 0, P[k, 0]))


def choose(st: Structure, stride: float, threshold: float, wait: bool = True,
           yaw_offset: float = 0.0) -> dict[str, np.ndarray]:  # fmt: skip
    """The integer values of the first answer at trunk stride ``stride`` [m] (module doc),
    keyed like :func:`.polish.integer_variables` (``seg``, ``H``, ``t``, ``T``, ``dz_up``,
    ``dz_down``), plus ``targets`` (N, 2): the nominal places used [m]. ``yaw_offset``
    [rad] turns the trunk of every cycle from the reference yaw (the nominal places and the
    yaw segments follow; the goal cycle and trimming still go by the reference yaw)."""
    n, N, M = st.n, st.N, st.M
    R = len(st.regions)
    dist = st.extras["region_distance"]
    c0 = st.start[:, :2].mean(axis=0)
    g = st.goal[:, :2].mean(axis=0)
    L = float(np.linalg.norm(g - c0))
    d = (g - c0) / L if L > 1e-9 else np.zeros(2)
    yaw = yaw_reference(st)
    # the first cycle whose reference yaw is the goal's: a walk is at its goal only once it
    # has turned too (a turn in place is at the goal's position from the first cycle on)
    turned = np.flatnonzero(np.abs(yaw - st.goal_yaw) <= 1e-9)
    yaw_cycle = int(turned[0]) if turned.size else M
    yaw = yaw + yaw_offset
    # yaw segments: the one holding the reference yaw among those the cycle may use
    mask = st.segment_mask()
    seg = np.zeros((M, len(st.segments)))
    for m in range(M):
        ok = [q for q in range(len(st.segments)) if mask[m, q] > 0]
        q = min(ok, key=lambda q: _seg_distance(st.segments[q], yaw[m]))
        seg[m, q] = 1.0
        g_ = st.segments[q]
        yaw[m] = min(max(yaw[m], g_.lo), g_.hi)
    # trunk path and regions
    H = np.zeros((N, R))
    targets = np.zeros((N, 2))
    z = np.zeros(N + n)  # heights of F rows (start stance, then the planned footholds)
    z[:n] = st.start[:, 2]
    prev = list(st.start_regions)
    goal_cycle = M
    for m in range(M):
        s = min(L, (m + 1) * stride)
        if s >= L - 1e-9 and m >= yaw_cycle and goal_cycle == M:
            goal_cycle = m
        x = c0 + s * d
        Rm = rot2(float(yaw[m]))
        for i in range(m * n, min((m + 1) * n, N)):
            k = i % n
            p = x + Rm @ st.nominal_xy[k]
            targets[i] = p
            cand = [r for r in st.candidates[i] if dist[prev[k], r] <= st.step_bound[k] + 1e-9]
            cand = cand or list(st.candidates[i])
            zp = z[i]  # the leg's previous foothold (row i of F)

            def score(r, p=p, zp=zp, here=prev[k]):
                # a region holding the nominal place; else the foot waits on its own region
                # (the trunk has not crossed the gap yet); else the nearest
                reg = st.regions[r]
                d = round(point_region_distance(p, reg), 4)
                return (d > 0, wait and r != here, d, abs(float(reg.height_at(p)) - zp))

            r = min(cand, key=score)
            H[i, r] = 1.0
            prev[k] = r
            z[i + n] = float(st.regions[r].height_at(p))
    # roughness indicators from the heights (eq. 4.3-4.4): Δz_i = z_i - C_{i-n},z
    up, down = np.zeros(N), np.zeros(N)
    for i in range(N):
        j = max(i - n, 0)
        dz = z[i + n] - z[j : j + n].mean()
        up[i] = float(dz > threshold)
        down[i] = float(dz < -threshold)
    # gait: the template, a crawl where a cycle has a rough step
    groups, crawl = gait_groups(st), [[k] for k in crawl_order(st)]
    t = np.zeros(N)
    T = np.zeros((N, st.phases))
    for m in range(M):
        i0, i1 = m * n, min((m + 1) * n, N)
        if m > goal_cycle:  # at the goal: stop (where the trim window allows it)
            t[i0:i1] = 1.0
        rough = bool(up[i0:i1].any() or down[i0:i1].any())
        phases = crawl if rough else groups
        if len(phases) > st.phases:
            phases = groups
        for b, legs in enumerate(phases):
            for k in legs:
                i = i0 + k
                if i < i1:
                    T[i, b] = 1.0
    free = np.ones(N)
    free[: st.trim_from] = 0.0
    t = np.minimum(t, free)
    for i in range(N - n - 1, -1, -1):  # symmetry: a leg that stops stays stopped
        t[i] = min(t[i], t[i + n])
    T[t > 0] = 0.0
    # keep the gait's phases contiguous in every cycle after trimming (gait.py)
    for m in range(M):
        i0, i1 = m * n, min((m + 1) * n, N)
        used = [b for b in range(st.phases) if T[i0:i1, b].any()]
        blk = T[i0:i1].copy()
        T[i0:i1] = 0.0
        for q, b in enumerate(used):
            T[i0:i1, q] = blk[:, b]
    up, down = up * (1 - t), down * (1 - t)
    return {"seg": seg, "H": H, "t": t, "T": T, "dz_up": up, "dz_down": down,
            "targets": targets}  # fmt: skip


def _seg_distance(g, yaw: float) -> float:
    return max(g.lo - yaw, yaw - g.hi, 0.0)


def first_answer(st: Structure, pp: PolishProblem, threshold: float,
                 stall: float = STALL_PROGRESS, max_tries: int | None = None,
                 ) -> FirstAnswer | None:  # fmt: skip
    """Choose the integers (module doc) and solve the chunk's polish QP with them fixed.

    ``pp`` must be the polish problem of ``st`` with its Parameters set
    (:func:`.builder.compiled_polish`); the answer's point is a copy (:class:`Point`).
    The strides of :data:`STRIDES` are tried in turn: a shorter one where the longer found
    nothing, or where its best answer stalls (moves under ``stall`` of its planned way, a way
    longer than twice the goal tolerance), the lowest objective kept. ``max_tries``: at most
    that many QPs (None: as many as the search takes, within :data:`EXTRA_ROWS`)."""
    t0 = time.perf_counter()
    names = _names(pp)
    best: tuple[float, dict, float, Point, float] | None = None  # ..., progress
    tries = 0
    yaw_step = YAW_OFFSET * st.params.yaw_segment
    extra = None  # the rows solved when the search went past its first answer (or, with
    # no answer at the reference yaw, began turning the trunk)
    offsets = (0.0, -yaw_step, yaw_step) if yaw_step > 0 else (0.0,)

    def settled() -> bool:  # an answer that walks: no further stride or turn
        return best is not None and not answer_stalls(best[4], _planned(st, best[2]), stall, st)

    for offset in offsets:  # the turned trunk only where the straight one stalls
        for frac in STRIDES:
            stride = frac * st.max_stride
            for wait in (True, False):
                vals = choose(st, stride, threshold, wait, offset)
                if best is not None and all(np.array_equal(vals[k], best[1][k]) for k in names):
                    continue
                if extra is None and (best is not None or offset != 0.0):
                    extra = _solved_rows(pp)  # past the first answer, or turning the trunk
                if extra is not None and _solved_rows(pp) - extra >= EXTRA_ROWS:
                    return _answer(st, best, t0, tries)  # the work budget is spent
                if max_tries is not None and tries >= max_tries:
                    return _answer(st, best, t0, tries)
                tries += 1
                obj = _solve_fixed(pp, names, vals)
                if obj is not None and (best is None or obj < best[0] - 1e-9):
                    done = _progress(st, pp.v, stride)
                    best = (obj, vals, stride, Point(pp), done)
                    if wait and done >= 0.9:
                        break  # walked (nearly) the planned way: no second QP
            if settled():
                return _answer(st, best, t0, tries)
    return _answer(st, best, t0, tries)


def _answer(st: Structure, best, t0: float, tries: int) -> FirstAnswer | None:
    """The search's best ``(objective, integers, stride, point, progress)`` as an answer."""
    if best is None:
        return None
    return FirstAnswer(best[0], time.perf_counter() - t0, best[2], tries, best[3], best[4],
                       _planned(st, best[2]))  # fmt: skip


def _solved_rows(pp: PolishProblem) -> int:
    """Rows of the reduced QPs solved so far for ``pp`` (:class:`.fixedqp.ReduceStats`)."""
    return 0 if pp.reducer is None else pp.reducer.stats.solved_rows


def answer_stalls(progress: float, planned: float, stall: float, st: Structure) -> bool:
    """Does an answer that moved ``progress`` of its planned way of ``planned`` [m] stall: move
    under ``stall`` of a way of more than twice the goal tolerance (nearer the goal the ratio
    says nothing)? The rule of :func:`first_answer`'s search and of pass 1's MIQP hand-over."""
    return planned > 2 * st.params.goal_tolerance and progress < stall


def _planned(st: Structure, stride: float) -> float:
    """The trunk path's planned length of a chunk at ``stride`` [m]."""
    c0 = st.start[:, :2].mean(axis=0)
    g = st.goal[:, :2].mean(axis=0)
    return min(float(np.linalg.norm(g - c0)), st.M * stride)


def _progress(st: Structure, v, stride: float) -> float:
    """How far the solved chunk's final stance centre moved toward the goal, as a fraction
    of the trunk path's length [-] (1: all the way; 1 where there is no way to go)."""
    c0 = st.start[:, :2].mean(axis=0)
    g = st.goal[:, :2].mean(axis=0)
    L = float(np.linalg.norm(g - c0))
    planned = _planned(st, stride)
    if planned < 1e-6:
        return 1.0
    f = np.asarray(v.f.value)
    end = f[-st.n :, :2].mean(axis=0) if st.N >= st.n else c0
    return float(np.dot(end - c0, (g - c0) / L)) / planned


def _solve_fixed(pp: PolishProblem, names: list[str], vals: dict) -> float | None:
    """The polish QP with the integers ``vals``: the MIQP objective, or None if infeasible."""
    for (x, p), name in zip(pp.fixed, names):
        p.value = vals[name].reshape(x.shape) if name in vals else np.zeros(x.shape)
    return None if pp.solve() else float(pp.objective.value)


def _names(pp: PolishProblem) -> list[str]:
    """The key of :func:`choose` for each fixed variable of ``pp`` (polish order): the
    variable's name, the separate form's cosine selectors taking the sine ones'."""
    v = pp.v
    return ["seg" if x is v.seg_cos else x.name() for x in integer_variables(v)]
