"""The fixed structure of one footstep MIQP, computed before any variable exists (pure numpy).

From the scenario, the robot and the regions it derives: the start and goal stances projected
on the terrain, the horizon's step/leg/cycle indexing, the regions each step may use (pruned
by reachability from the start), the yaw segments each cycle may use, the reach geometry and
the big-M bounds. Two problems with equal :meth:`Structure.key` share one compiled cvxpy
problem: the key holds only what is baked in as a constant (robot, regions, horizon length,
the walk's yaw-segment grid, the knobs); what one chunk of a walk changes -- start and goal,
which regions each step may use (:meth:`Structure.allowed`), which yaw segments each cycle may
use (:meth:`Structure.segment_mask`), where trimming may start, which steps are flat, the
big-M bounds of the regions -- is set through Parameters (builder.py). So the chunks of a
walk and the replans of an edited start or goal compile once (docs/design-notes.md,
"compile once").

Indexing (plan order): step ``i`` (0-based) moves leg ``i % n_l`` in cycle ``i // n_l``;
``F[j]`` for ``j = i + n_l`` is step ``i``'s foothold and ``F[0:n_l]`` the initial stance;
the stance *before* step ``i`` is ``F[i : i + n_l]`` and its contact centre is ``c_i``
(thesis eq. 3.2); ``c_N`` is the final stance's centre.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
import shapely.ops

from planner.errors import InfeasibleError, ScenarioError
from planner.footsteps.params import FootstepParams
from robots.model import RobotModel
from terrains.region import ConvexRegion


def region_under(regions: list[ConvexRegion], xy, tol: float = 1e-7) -> int | None:
    """Index of the region under ``xy`` (the highest one if several overlap), or None."""
    best, best_z = None, -math.inf
    for r, reg in enumerate(regions):
        if reg.contains_xy(xy, tol):
            z = float(reg.height_at(np.asarray(xy, float)))
            if z > best_z:
                best, best_z = r, z
    return best


def project_stance(
    robot: RobotModel, regions: list[ConvexRegion], xy, yaw: float, field_name: str
) -> tuple[np.ndarray, list[int]]:
    """Nominal stance of the base pose, each foot put on the region under it.

    Raises :class:`ScenarioError` naming ``field_name`` if a foot is off every region.
    """
    feet = robot.nominal_stance_W(xy, yaw)
    idx = []
    for k, leg in enumerate(robot.legs):
        r = region_under(regions, feet[k, :2])
        if r is None:
            raise ScenarioError(
                field_name,
                f"the {leg.name} foot of the nominal stance at {field_name} "
                f"(x={feet[k, 0]:.3f}, y={feet[k, 1]:.3f}) is off every region",
            )
        feet[k, 2] = float(regions[r].height_at(feet[k, :2]))
        idx.append(r)
    return feet, idx


def polygon_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Horizontal distance between two convex polygons given as (n, 2) CCW vertices [m]
    (0 where they touch or overlap; shapely)."""
    return float(shapely.distance(shapely.Polygon(a), shapely.Polygon(b)))


def point_region_distance(p, reg: ConvexRegion) -> float:
    """Horizontal distance of the point ``p`` (x, y) from the region's polygon [m] (0 inside,
    as :meth:`ConvexRegion.contains_xy` says): the nearest of its edges. In plain floats over
    the region's cached edges (:attr:`ConvexRegion.edges_xy`): pass 1 asks thousands of times
    (:func:`.first.choose`), and numpy's per-call overhead was 0.5 s of a 1 s first plan."""
    x, y = float(p[0]), float(p[1])
    rows, edges = reg.edges_xy
    if all(a0 * x + a1 * y <= b for a0, a1, b in rows):
        return 0.0
    best = math.inf
    for x0, y0, dx, dy, dd in edges:
        wx, wy = x - x0, y - y0
        t = min(max((wx * dx + wy * dy) / dd, 0.0), 1.0)
        rx, ry = wx - t * dx, wy - t * dy
        best = min(best, rx * rx + ry * ry)
    return math.sqrt(best)


def neighbour_pairs(robot: RobotModel) -> list[tuple[int, int]]:
    """Pairs of legs adjacent around the trunk (angular order of the nominal feet).

    The gait rule "no two neighbouring legs swing in the same phase" uses these: for a
    quadruped LF-LH, LH-RH, RH-RF, RF-LF (so only diagonal pairs may swing together, a trot);
    for a hexapod the six adjacent pairs around the body (so at most a tripod swings).
    """
    ang = [math.atan2(leg.nominal_foot_B[1], leg.nominal_foot_B[0]) for leg in robot.legs]
    order = sorted(range(robot.n_legs), key=lambda k: ang[k])
    pairs = set()
    for a, b in zip(order, order[1:] + order[:1]):
        pairs.add((min(a, b), max(a, b)))
    return sorted(pairs)


def lateral_pairs(robot: RobotModel) -> list[tuple[int, int]]:
    """(left, right) leg pairs that mirror each other (the left foot must stay left)."""
    out = []
    for k, leg in enumerate(robot.legs):
        if leg.side < 0:
            continue
        mirror = leg.nominal_foot_B[:2] * np.array([1.0, -1.0])
        rights = [j for j, o in enumerate(robot.legs) if o.side < 0]
        j = min(rights, key=lambda j: np.linalg.norm(robot.legs[j].nominal_foot_B[:2] - mirror))
        out.append((k, j))
    return out


@dataclass(frozen=True)
class YawSegment:
    lo: float  # [rad]
    hi: float  # [rad]

    @property
    def sin_line(self) -> tuple[float, float]:
        """(slope, intercept) of the chord of sin over the segment."""
        m = (math.sin(self.hi) - math.sin(self.lo)) / (self.hi - self.lo)
        return m, math.sin(self.lo) - m * self.lo

    @property
    def cos_line(self) -> tuple[float, float]:
        m = (math.cos(self.hi) - math.cos(self.lo)) / (self.hi - self.lo)
        return m, math.cos(self.lo) - m * self.lo


@dataclass
class Structure:
    """Everything fixed about one MIQP instance (see module docstring)."""

    n: int  # legs
    N: int  # planned steps
    M: int  # cycles (the last may be partial)
    params: FootstepParams
    regions: list[ConvexRegion]
    start: np.ndarray  # (n, 3) initial stance [m]
    start_regions: list[int]
    start_yaw: float
    goal: np.ndarray  # (n, 3) goal stance [m]
    goal_regions: list[int]
    goal_yaw: float
    candidates: list[list[int]]  # per step: the regions it may use (pruned; a mask)
    yaw_segments: list[list[YawSegment]]  # per cycle: the segments it may use (a mask)
    segments: list[YawSegment]  # the walk's yaw grid: every cycle's selector ranges over it
    nominal_xy: np.ndarray  # (n, 2) nominal foot offsets in the base frame [m]
    reach_model: str  # "box" or "disc"
    box_lo: np.ndarray  # (n, 2) trunk-frame reach box around the nominal foot [m]
    box_hi: np.ndarray
    disc_radius: np.ndarray  # (n,) [m]
    reach_shrink: float  # [m] margin for the sin/cos chord error
    step_bound: np.ndarray  # (n,) largest |f_i - f_{i-n}| any feasible plan has [m]
    dz_max: float  # [m]
    neighbours: list[tuple[int, int]]
    pairs: list[tuple[int, int]]
    pair_gap: np.ndarray  # per pair, min lateral gap [m]
    min_stance: int
    phases: int  # phases per cycle block
    bbox: np.ndarray  # per step (4,) [xmin, xmax, ymin, ymax] of its candidate regions
    zrange: np.ndarray  # per step (2,) [zmin, zmax]
    max_stride: float = 0.0  # [m] per cycle, straight walk along the trunk x axis
    trim_from: int = 0  # steps before this index are never trimmed (params.trim_reach_factor)
    extras: dict = field(default_factory=dict)

    def leg(self, i: int) -> int:
        return i % self.n

    def cycle(self, i: int) -> int:
        return min(i // self.n, self.M - 1)

    def stance_cycle(self, e: int) -> int:
        """Cycle whose yaw the stance before step ``e`` (``c_e``) is held with."""
        return min(e // self.n, self.M - 1)

    def final_index(self, k: int) -> int:
        """Row of ``F`` holding leg ``k``'s final foothold."""
        last = [i for i in range(self.N) if i % self.n == k]
        return (last[-1] + self.n) if last else k

    def allowed(self) -> np.ndarray:
        """(N, R) 1 where step ``i`` may use region ``r`` (its pruned candidates), else 0."""
        A = np.zeros((self.N, len(self.regions)))
        for i, cand in enumerate(self.candidates):
            A[i, cand] = 1.0
        return A

    def segment_mask(self) -> np.ndarray:
        """(M, S) 1 where cycle ``m`` may use segment ``s`` of :attr:`segments`, else 0."""
        pos = {(g.lo, g.hi): q for q, g in enumerate(self.segments)}
        out = np.zeros((self.M, len(self.segments)))
        for m, segs in enumerate(self.yaw_segments):
            out[m, [pos[(g.lo, g.hi)] for g in segs]] = 1.0
        return out

    def free_integers(self, flat: int = 0) -> int:
        """Binaries this chunk leaves free (the masked ones are fixed by presolve); ``flat``
        steps have their two roughness indicators fixed to 0."""
        h = sum(len(c) for c in self.candidates if len(c) > 1)
        mult = 2 if self.params.yaw_formulation == "separate" else 1
        y = mult * sum(len(s) for s in self.yaw_segments if len(s) > 1)
        return h + y + (self.N - self.trim_from) + self.N * self.phases + 2 * (self.N - flat)

    def key(self) -> tuple:
        """Hashable identity of the compiled problem (module doc: what is a Parameter).

        Everything baked into the problem as a constant is in it, by content: the regions'
        vertices and friction, the reach geometry and bounds, the yaw grid. (It keyed on
        ``id(region)`` before: regions are rebuilt on every call, and a freed region's id can
        be reused by a new one, so a cache hit could carry another terrain's constraints.)"""
        h = hashlib.sha1()
        for r in self.regions:
            h.update(np.ascontiguousarray(r.vertices, dtype=float).tobytes())
            h.update(np.float64(r.mu).tobytes())
        for a in (self.box_lo, self.box_hi, self.disc_radius, self.step_bound, self.pair_gap,
                  self.nominal_xy):  # fmt: skip
            h.update(np.ascontiguousarray(a, dtype=float).tobytes())
        h.update(np.array([self.dz_max, self.reach_shrink], dtype=float).tobytes())
        return (
            self.n,
            self.N,
            # trim_reach_factor only sets trim_from, which reaches the problem as a Parameter
            # (trim_free): the re-solve without trimming shares the chunk's compiled problem
            replace(self.params, trim_reach_factor=None),
            h.hexdigest(),
            tuple((s.lo, s.hi) for s in self.segments),
            self.reach_model,
            self.min_stance,
            self.phases,
            tuple(self.neighbours),
            tuple(self.pairs),
        )


def yaw_reference(st: Structure) -> np.ndarray:
    """Reference trunk yaw per cycle [rad]: from the start yaw toward the goal yaw at
    the largest yaw rate per cycle, then the goal yaw (a straight walk: the start yaw)."""
    rate = st.params.yaw_rate_max
    d = st.goal_yaw - st.start_yaw
    m = np.arange(1, st.M + 1, dtype=float)
    return st.start_yaw + np.sign(d) * np.minimum(abs(d), rate * m)


_DISTANCES: dict[str, np.ndarray] = {}


def region_distances(regions: list[ConvexRegion]) -> np.ndarray:
    """(R, R) horizontal distances between the regions [m], kept per terrain (by content):
    every chunk of a walk and every replan of an unchanged terrain uses the same matrix."""
    h = hashlib.sha1()
    for r in regions:
        h.update(np.ascontiguousarray(r.vertices[:, :2], dtype=float).tobytes())
        h.update(b"|")
    key = h.hexdigest()
    hit = _DISTANCES.get(key)
    if hit is None:
        P = np.array([shapely.Polygon(r.vertices[:, :2]) for r in regions], dtype=object)
        hit = np.asarray(shapely.distance(P[:, None], P[None, :]), dtype=float)
        np.fill_diagonal(hit, 0.0)
        if len(_DISTANCES) > 32:
            _DISTANCES.clear()
        _DISTANCES[key] = hit
    return hit.copy()


def walk_yaw_range(start_yaw: float, goal_yaw: float, params: FootstepParams):
    """The yaw interval a walk from ``start_yaw`` to ``goal_yaw`` may use [rad]."""
    return (min(start_yaw, goal_yaw) - params.yaw_margin,
            max(start_yaw, goal_yaw) + params.yaw_margin)  # fmt: skip


def _yaw_grid(lo: float, hi: float, width: float) -> list[YawSegment]:
    a = math.floor(lo / width + 1e-9)
    b = math.ceil(hi / width - 1e-9)
    b = max(b, a + 1)
    return [YawSegment(j * width, (j + 1) * width) for j in range(a, b)]


def build_structure(
    robot: RobotModel,
    regions: list[ConvexRegion],
    start: np.ndarray,
    start_regions: list[int],
    start_yaw: float,
    goal: np.ndarray,
    goal_regions: list[int],
    goal_yaw: float,
    N: int,
    params: FootstepParams,
    yaw_range: tuple[float, float] | None = None,
) -> Structure:
    """Derive the structure of an ``N``-step problem from a start stance (see module doc).

    ``yaw_range`` [rad]: the yaw interval of the whole walk (default: start and goal yaw of
    this call, widened by ``params.yaw_margin``); the chunks of one walk pass the same one, so
    they share one yaw grid and one compiled problem."""
    n = robot.n_legs
    M = max(1, math.ceil(N / n))
    nominal = np.array([leg.nominal_foot_B[:2] for leg in robot.legs])
    box_lo = np.array([leg.reach_box_B[0] for leg in robot.legs], dtype=float)
    box_hi = np.array([leg.reach_box_B[1] for leg in robot.legs], dtype=float)
    radius = np.array([leg.reach_radius for leg in robot.legs], dtype=float)
    sides = params.disc_sides
    model = params.reach_model
    if model == "auto":
        model = robot.reach_model(sides)
    # chord error of the piecewise-linear sin/cos and of rotating by a segment end instead of
    # the true yaw: |v| (1 - cos(w/2)) for the vectors involved (see reach.py)
    half = params.yaw_segment / 2
    nom_norm = float(np.max(np.linalg.norm(nominal, axis=1)))
    corner = (
        float(np.max(np.linalg.norm(np.maximum(abs(box_lo), abs(box_hi)), axis=1)))
        if model == "box"
        else float(radius.max())
    )
    shrink = (nom_norm + corner) * (1 - math.cos(half)) + 1e-4
    w_max = corner if model == "box" else float(radius.max())
    step_bound = np.full(
        n,
        (2 * w_max + 2 * math.sin(params.yaw_rate_max / 2) * nom_norm + 2 * shrink) / (1 - 1 / n),
    )
    if "plan_order_reach" not in params.families:
        # only the stance family bounds a step: leg k's footholds of cycles c-1 and c both
        # stand with leg j's foothold of cycle c-1 (stance.py), so the step is at most the
        # pair set's width twice plus the turn of R (p_k - p_j) between the two yaws
        turn = 2 * math.sin(params.yaw_rate_max / 2)
        sb = np.full(n, math.inf)
        for k in range(n):
            for j in range(n):
                if j == k:
                    continue
                dp = float(np.linalg.norm(nominal[k] - nominal[j]))
                if model == "box":
                    width = float(np.linalg.norm(box_hi[k] - box_lo[k] + box_hi[j] - box_lo[j]))
                else:
                    width = 2 * float(radius[k] + radius[j])
                sb[k] = min(sb[k], width + turn * dp)
        step_bound = sb

    # yaw segments per cycle: within [min(start, goal) - margin, max + margin] and within
    # (m + 1) * yaw_rate_max of the start yaw
    if yaw_range is None:
        yaw_range = walk_yaw_range(start_yaw, goal_yaw, params)
    ylo, yhi = yaw_range
    yaw_segments = []
    for m in range(M):
        lo = max(ylo, start_yaw - (m + 1) * params.yaw_rate_max)
        hi = min(yhi, start_yaw + (m + 1) * params.yaw_rate_max)
        yaw_segments.append(_yaw_grid(lo, hi, params.yaw_segment))
    segments = _yaw_grid(ylo, yhi, params.yaw_segment)
    have = {(g.lo, g.hi) for g in segments}
    for segs in yaw_segments:  # a chunk starting outside the walk's range (cannot happen
        # when the previous chunk planned inside it) would need cells the grid lacks
        for g in segs:
            if (g.lo, g.hi) not in have:
                segments = sorted({*segments, g}, key=lambda x: x.lo)
                have.add((g.lo, g.hi))

    # region pruning (forward reachability: a leg's j-th own step is within j step bounds of
    # its start foothold, hop by hop over the region graph)
    R = len(regions)
    dist = region_distances(regions)
    zlo = np.array([r.vertices[:, 2].min() for r in regions])
    zhi = np.array([r.vertices[:, 2].max() for r in regions])
    dz = robot.dz_max
    candidates: list[list[int]] = []
    reach_sets: list[set[int]] = [{start_regions[k]} for k in range(n)]
    hop_by_leg: list[list[set[int]]] = [[{start_regions[k]}] for k in range(n)]
    z_ok = (zlo[None, :] <= zhi[:, None] + dz) & (zhi[None, :] >= zlo[:, None] - dz)
    polys = np.array([shapely.Polygon(r.vertices[:, :2]) for r in regions], dtype=object)
    for k in range(n):
        adj = (dist <= step_bound[k]) & z_ok  # one step from region a to region b
        d0 = np.asarray(shapely.distance(shapely.Point(start[k, :2]), polys), dtype=float)
        cur = np.zeros(R, dtype=bool)
        cur[start_regions[k]] = True
        for j in range(1, M + 1):
            nxt = cur | adj[cur].any(axis=0)
            cur = nxt & (d0 <= step_bound[k] * j + 1e-9)
            hop_by_leg[k].append({int(b) for b in np.flatnonzero(cur)})
        reach_sets[k] = hop_by_leg[k][-1]
    legs_ok = params.leg_regions  # the per-leg keep-out: each leg on its own region versions
    for i in range(N):
        k, j = i % n, i // n + 1
        cand = sorted(hop_by_leg[k][j]) if params.prune_regions else list(range(R))
        if legs_ok is not None:
            cand = [r for r in cand if r in legs_ok[k]] or cand
        candidates.append(cand)
    bbox = np.zeros((N, 4))
    zrange = np.zeros((N, 2))
    for i, cand in enumerate(candidates):
        V = np.vstack([regions[r].vertices for r in cand])
        bbox[i] = [V[:, 0].min(), V[:, 0].max(), V[:, 1].min(), V[:, 1].max()]
        zrange[i] = [V[:, 2].min(), V[:, 2].max()]
    pairs = lateral_pairs(robot)
    pair_gap = np.array(
        [params.side_margin_frac * abs(nominal[a, 1] - nominal[b, 1]) for a, b in pairs]
    )
    # the steady-state straight stride: the k-th leg of a cycle spans [-s k/n, s (1-(k+1)/n)]
    # of its reach along x (reach.py), so s <= min(hi_x, -lo_x) n / (n - 1)
    if model == "box":
        half_x = float(np.min(np.minimum(box_hi[:, 0], -box_lo[:, 0])))
    else:
        half_x = float(radius.min() * math.cos(math.pi / sides))
    max_stride = max(half_x - shrink, 1e-4) * n / (n - 1)
    centre_gap = float(np.linalg.norm(goal[:, :2].mean(axis=0) - start[:, :2].mean(axis=0)))
    if params.trim_reach_factor is None:
        trim_from = 0
    else:
        cycles = (centre_gap - params.goal_tolerance) / (params.trim_reach_factor * max_stride)
        trim_from = min(N, max(0, math.floor(cycles)) * n)
    min_stance = params.min_stance if params.min_stance is not None else (2 if n <= 4 else 3)
    phases = params.phases_per_cycle or n
    return Structure(
        n=n, N=N, M=M, params=params, regions=regions, start=start,
        start_regions=list(start_regions), start_yaw=start_yaw, goal=goal,
        goal_regions=list(goal_regions), goal_yaw=goal_yaw, candidates=candidates,
        yaw_segments=yaw_segments, segments=segments, nominal_xy=nominal, reach_model=model,
        box_lo=box_lo, box_hi=box_hi, disc_radius=radius, reach_shrink=shrink,
        step_bound=step_bound, dz_max=dz, neighbours=neighbour_pairs(robot), pairs=pairs,
        pair_gap=pair_gap, min_stance=min_stance, phases=phases, bbox=bbox, zrange=zrange,
        max_stride=max_stride, trim_from=trim_from,
        extras={"region_distance": dist, "reach_sets": reach_sets},
    )  # fmt: skip


def steps_lower_bound(struct: Structure, origin: list[int] | None = None) -> tuple[int, str]:
    """A lower bound on the steps any plan needs to put every foot on its goal foothold.

    Each own step of leg k moves its foot at most ``step_bound[k]`` (implied by the reach
    constraints, see :func:`build_structure`); leg ``k``'s ``j``-th step is plan step
    ``k + (j-1) n``. Also hop counts over the region graph. Returns (steps, explanation).
    ``origin``: the scenario region of each of ``struct.regions`` (the per-leg keep-out's
    versions), so an error names the scenario's regions.
    """
    name = (lambda r: origin[r]) if origin is not None else (lambda r: r)
    n = struct.n
    need = 0
    worst = ""
    dist = struct.extras["region_distance"]
    zlo = np.array([r.vertices[:, 2].min() for r in struct.regions])
    zhi = np.array([r.vertices[:, 2].max() for r in struct.regions])
    dz = struct.dz_max
    for k in range(n):
        d = float(np.linalg.norm(struct.goal[k, :2] - struct.start[k, :2]))
        own = math.ceil(max(d - struct.params.goal_tolerance, 0.0) / struct.step_bound[k] - 1e-9)
        # hops over the region graph
        a, b = struct.start_regions[k], struct.goal_regions[k]
        hops, frontier, seen = 0, {a}, {a}
        while b not in seen and frontier:
            hops += 1
            frontier = {
                r for r in range(len(struct.regions)) if r not in seen
                and any(dist[q, r] <= struct.step_bound[k] and zlo[r] <= zhi[q] + dz
                        and zhi[r] >= zlo[q] - dz for q in frontier)
            }  # fmt: skip
            seen |= frontier
        if b not in seen:
            # the reachable region nearest the goal region: where the walk is blocked
            last = min(seen, key=lambda r: (dist[r, b], r))
            # where the walk is blocked: region last's point nearest the leg's goal foothold,
            # and the goal region's point nearest that one
            here = shapely.Polygon(struct.regions[last].vertices[:, :2])
            there = shapely.Polygon(struct.regions[b].vertices[:, :2])
            near = shapely.ops.nearest_points(here, shapely.Point(struct.goal[k, :2]))[0]
            far = shapely.ops.nearest_points(there, near)[0]
            raise InfeasibleError(
                "footsteps",
                f"the goal region {name(b)} of leg {k} cannot be reached from its start region "
                f"{name(a)}: no region within a step ({struct.step_bound[k]:.3f} m, height "
                f"change ≤ Δz_max = {dz:.3f} m) of region {name(last)} toward the goal; region "
                f"{name(last)} "
                f"(its edge at x = {near.x + 0.0:.2f} m, y = {near.y + 0.0:.2f} m) is "
                f"{dist[last, b]:.3f} m from the goal region (at x = {far.x + 0.0:.2f} m, "
                f"y = {far.y + 0.0:.2f} m), measured between the regions as the footholds "
                "use them (inset by the edge margin)",
            )
        own = max(own, hops)
        steps = 0 if own == 0 else k + (own - 1) * n + 1
        if steps > need:
            need = steps
            worst = (
                f"leg {k} must move {d:.3f} m and one step moves a foot at most "
                f"{struct.step_bound[k]:.3f} m (reach), so it needs >= {own} own steps"
            )
    return need, worst
