"""The trunk's route over the regions: where the walk goes when the straight line to the goal is
blocked, and how many steps it takes (issue 11, "automatic horizon"; pure numpy / shapely).

Why. Stage 1 plans in chunks (plan.py), each an MIQP whose goal cost pulls the last stance
toward the goal. A chunk sees only its own few steps, so a walk whose straight line to the goal
crosses a hole wider than a step walks to the hole's edge and stops there (measured: a 2 m walk
with a 0.8 m hole across the straight line and a 55 cm bridge beside it ended 1.46 m short with
any horizon). The exact problem over the whole walk would find the bridge, but it is far too
large to solve; a route found first keeps each chunk's MIQP small and still heads it the right
way (the "global region sequence" of issue 11).

The free space of the trunk. A trunk pose ``(x, θ)`` can stand when every leg ``k`` reaches a
region: ``x ∈ ⋃_r (P_r ⊕ -R(θ)(p_k + B_k))`` for each ``k``, with ``P_r`` the (inset)
region polygons, ``p_k`` the nominal foot offset and ``B_k`` the leg's reach polygon in the
trunk frame -- the box of the stance family (stance.py: a common trunk position for every
stance), or the disc's inscribed polygon. Each Minkowski sum of two convex polygons is the
convex hull of the pairwise vertex sums (the configuration-space obstacles of Lozano-Pérez,
1983, here the free space itself). Regions the feet cannot reach from the start over the
region graph (a step bound apart, within Δz_max) are left out.

The route. A lattice over ``(x, y, θ)``: cells of ``resolution`` [m], yaws ``yaw_step`` apart
from the start yaw; moves to the 8 neighbour cells and ±1 yaw step, between free nodes only.
Costs are gait cycles: a translation ``d`` costs ``|(d_x / s_x, d_y / s_y)|`` in the trunk frame
(``s`` the stride per cycle the reach allows forward and sideways), a turn ``Δθ / yaw_rate_max``.
The shortest path (Dijkstra, scipy.sparse.csgraph) from the start pose to the goal pose is the
route; its cost estimates the cycles the walk needs (the automatic horizon).

How chunks use it (:meth:`Route.target`). A chunk aims at the goal when the straight segment
from its start to the goal lies in the free space (the yaw interpolated): the thesis'
formulation, unchanged on walks the straight line serves. Otherwise at the farthest route
point that is in sight, with the route's yaw there; the chunk's trimming is then off (it must
not stop at a way point).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.ndimage import binary_closing
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from planner.footsteps.structure import Structure
from robots.frames import rot2

#: lattice nodes at most (the resolution grows on large terrains to keep under it)
MAX_NODES = 300_000
#: gaps in the free space up to this fraction of a cycle's stride, twice, are crossed: the
#: trunk moves between the poses of consecutive stances while legs swing, it need not stand
#: between them (gaps-go2: 4-7 cm of the straight line has no stance, its stride is 14 cm)
JUMP = 0.5
#: sides of the polygon standing for a reach disc (stance.py's STANCE_SIDES)
DISC_SIDES = 16


@dataclass
class FreeSpace:
    """The trunk's free space sampled on a lattice: ``free[j, iy, ix]`` for the trunk at
    ``origin + (ix, iy) * resolution`` [m] with yaw ``yaws[j]`` [rad]."""

    origin: np.ndarray  # (2,) world xy of cell (0, 0) [m]
    resolution: float  # [m]
    yaws: np.ndarray  # (J,) [rad], ascending, ``yaw_step`` apart
    free: np.ndarray  # (J, ny, nx) bool

    def cells(self, xy) -> np.ndarray:
        """Lattice cells ``(ix, iy)`` of the points ``xy`` [m], (..., 2) ints (may lie outside)."""
        return np.rint((np.asarray(xy, float) - self.origin) / self.resolution).astype(int)

    def yaw_index(self, yaw):
        """Index of the lattice yaw nearest ``yaw`` [rad] (clamped), for a number or array."""
        J = len(self.yaws)
        step = self.yaws[1] - self.yaws[0] if J > 1 else 1.0
        j = np.clip(np.rint((np.asarray(yaw, float) - self.yaws[0]) / step), 0, J - 1)
        return j.astype(int) if j.ndim else int(j)

    def segment_free(self, a, yaw_a: float, b, yaw_b: float) -> bool:
        """Every pose on the straight segment ``a → b`` (yaw linear from ``yaw_a`` to
        ``yaw_b``) is free, sampled every half cell."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        n = max(2, int(math.ceil(float(np.linalg.norm(b - a)) / (0.5 * self.resolution))) + 1)
        s = np.linspace(0.0, 1.0, n)
        q = self.cells(a + s[:, None] * (b - a))
        _, ny, nx = self.free.shape
        if q.min() < 0 or (q[:, 0] >= nx).any() or (q[:, 1] >= ny).any():
            return False
        j = self.yaw_index(yaw_a + s * (yaw_b - yaw_a))
        return bool(self.free[j, q[:, 1], q[:, 0]].all())


@dataclass
class Route:
    """The trunk route from the start pose to the goal pose (module docstring)."""

    xy: np.ndarray  # (P, 2) trunk positions along the route [m]
    yaw: np.ndarray  # (P,) trunk yaws [rad]
    cycles: float  # the route's cost: estimated gait cycles [-]
    space: FreeSpace
    build_time_s: float = 0.0

    @property
    def length_m(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.xy, axis=0), axis=1)))

    def summary(self) -> dict:
        """The plan's ``stats.route``: length [m], cycles, whether the goal is in sight from
        the start, the lattice's resolution [m] and yaw step [rad], build time [s]."""
        return {"length_m": round(self.length_m, 4), "cycles": round(self.cycles, 2),
                "straight": self.straight(), "waypoints": len(self.xy),
                "resolution_m": round(self.space.resolution, 4),
                "build_s": round(self.build_time_s, 4), "path": self.path()}  # fmt: skip

    def path(self) -> list[list[float]]:
        """The route as a short polyline ``[[x, y, yaw], ...]`` [m, rad]: the lattice path
        with the points dropped that lie within a cell of the line through their neighbours
        (shapely's Douglas-Peucker), each kept point with the route's yaw there."""
        if len(self.xy) < 3:  # the goal at the start (one lattice node), or one move
            idx = list(range(len(self.xy)))
        else:
            line = shapely.LineString(self.xy)
            keep = shapely.simplify(line, self.space.resolution, preserve_topology=False)
            idx = [int(np.argmin(np.linalg.norm(self.xy - p, axis=1))) for p in keep.coords]
        return [[round(float(self.xy[i, 0]), 4), round(float(self.xy[i, 1]), 4),
                 round(float(self.yaw[i]), 4)] for i in idx]  # fmt: skip

    def straight(self) -> bool:
        """The goal is in sight from the start (every chunk then aims at the goal)."""
        return self.space.segment_free(self.xy[0], self.yaw[0], self.xy[-1], self.yaw[-1])

    def target(self, xy, yaw: float) -> tuple[np.ndarray, float, bool]:
        """Where a chunk starting at trunk pose ``(xy, yaw)`` aims: ``(xy, yaw, is_goal)``.

        The goal if it is in sight; otherwise the farthest route point in sight beyond the
        route point nearest ``xy``; if none is, the route point a few cells past the nearest
        (the chunk then follows the lattice path)."""
        xy = np.asarray(xy, float)
        goal_xy, goal_yaw = self.xy[-1], float(self.yaw[-1])
        if self.space.segment_free(xy, yaw, goal_xy, goal_yaw):
            return goal_xy.copy(), goal_yaw, True
        near = int(np.argmin(np.linalg.norm(self.xy - xy, axis=1)))
        for i in range(len(self.xy) - 1, near, -1):
            if self.space.segment_free(xy, yaw, self.xy[i], float(self.yaw[i])):
                return self.xy[i].copy(), float(self.yaw[i]), i == len(self.xy) - 1
        i = min(near + 3, len(self.xy) - 1)
        return self.xy[i].copy(), float(self.yaw[i]), i == len(self.xy) - 1


@dataclass
class NoRoute:
    """Why :func:`plan_route` found no route (for the plan's message), and where the free
    space reachable from the start comes nearest the goal [m] (None: start or goal)."""

    reason: str
    closest_xy: np.ndarray | None


def reachable_regions(st: Structure) -> list[int]:
    """Regions some foot can reach from the start stance over the region graph (a step bound
    apart, heights within Δz_max), as :func:`.structure.steps_lower_bound` walks it."""
    dist = st.extras["region_distance"]
    R = len(st.regions)
    zlo = np.array([r.vertices[:, 2].min() for r in st.regions])
    zhi = np.array([r.vertices[:, 2].max() for r in st.regions])
    bound = float(np.max(st.step_bound))
    seen = set(st.start_regions)
    frontier = set(seen)
    while frontier:
        nxt = {
            b for b in range(R) if b not in seen
            and any(dist[a, b] <= bound and zlo[b] <= zhi[a] + st.dz_max
                    and zhi[b] >= zlo[a] - st.dz_max for a in frontier)
        }  # fmt: skip
        seen |= nxt
        frontier = nxt
    return sorted(seen)


def reach_polygons(st: Structure) -> list[np.ndarray]:
    """Per leg, the reach polygon around the nominal foot in the trunk frame [m], (V, 2):
    the stance family's box (scaled by ``stance_fraction``) or its disc polygon."""
    f = st.params.stance_fraction
    out = []
    for k in range(st.n):
        if st.reach_model == "disc":
            ang = 2 * np.pi * np.arange(DISC_SIDES) / DISC_SIDES
            rho = f * st.disc_radius[k] * math.cos(math.pi / 8) * math.cos(math.pi / DISC_SIDES)
            out.append(rho * np.column_stack([np.cos(ang), np.sin(ang)]))
        else:
            lo, hi = f * st.box_lo[k], f * st.box_hi[k]
            out.append(np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]]))
    return out


def strides(st: Structure) -> tuple[float, float]:
    """Trunk travel per gait cycle the reach allows, forward and sideways [m] (the steady-walk
    bound of :func:`.structure.build_structure`'s ``max_stride``, per axis)."""
    n = st.n
    half_y = min(min(float(P[:, 1].max()), float(-P[:, 1].min())) for P in reach_polygons(st))
    sx = max(st.max_stride, 1e-3)
    sy = max((half_y - st.reach_shrink) * n / (n - 1), 1e-3)
    return sx, sy


_LAYERS: dict[tuple, np.ndarray] = {}


def free_space(
    st: Structure,
    yaws: np.ndarray,
    resolution: float,
    lo: np.ndarray,
    hi: np.ndarray,
    jump: float = 0.0,
) -> FreeSpace:
    """The free space of the trunk (module docstring) on the lattice over ``[lo, hi]``, its
    gaps narrower than ``2 jump`` [m] closed (a morphological closing per yaw). Each yaw's
    layer is kept per terrain, reach and grid (by content), so replans of an edited start or
    goal only search."""
    keep = reachable_regions(st)
    polys = reach_polygons(st)
    nx = int(math.ceil((hi[0] - lo[0]) / resolution)) + 1
    ny = int(math.ceil((hi[1] - lo[1]) / resolution)) + 1
    gx = lo[0] + resolution * np.arange(nx)
    gy = lo[1] + resolution * np.arange(ny)
    X, Y = np.meshgrid(gx, gy)
    region_xy = [st.regions[r].vertices[:, :2] for r in keep]
    h = hashlib.sha1()
    for a in (*region_xy, *polys, st.nominal_xy, np.array([resolution, jump, *lo, nx, ny])):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
        h.update(b"|")
    base = h.hexdigest()
    free = np.ones((len(yaws), ny, nx), dtype=bool)
    rad = int(math.floor(jump / resolution))
    for j, th in enumerate(yaws):
        key = (base, round(float(th), 9))
        hit = _LAYERS.get(key)
        if hit is not None:
            free[j] = hit
            continue
        R = rot2(float(th))
        for k in range(st.n):
            # trunk positions x with x + R (p_k + b) in region P_r for some b in B_k
            arm = (st.nominal_xy[k] + polys[k]) @ R.T  # (V, 2) world offsets of the polygon
            hulls = [
                shapely.convex_hull(shapely.multipoints(
                    (P[:, None, :] - arm[None, :, :]).reshape(-1, 2)))
                for P in region_xy
            ]  # fmt: skip
            union = shapely.union_all(hulls)
            shapely.prepare(union)
            m = free[j]
            m[m] = shapely.intersects_xy(union, X[m], Y[m])  # only where still free
            if not m.any():
                break
        if rad >= 1:
            d = np.arange(-rad, rad + 1)
            disc = (d[:, None] ** 2 + d[None, :] ** 2) <= rad * rad
            free[j] = binary_closing(np.pad(free[j], rad), structure=disc)[rad:-rad, rad:-rad]
        if len(_LAYERS) > 256:
            _LAYERS.clear()
        _LAYERS[key] = free[j].copy()
    return FreeSpace(origin=np.array([gx[0], gy[0]]), resolution=resolution,
                     yaws=np.asarray(yaws, float), free=free)  # fmt: skip


def plan_route(st: Structure, start_xy, start_yaw: float, goal_xy, goal_yaw: float) -> Route | None:
    """The route from the trunk pose ``(start_xy, start_yaw)`` to ``(goal_xy, goal_yaw)``
    over the lattice of the free space (module docstring); None where the lattice has none
    (the start or goal cannot stand on it, or no free path joins them)."""
    import time

    t0 = time.perf_counter()
    step = st.params.yaw_segment
    # yaws: multiples of the yaw segment (one grid per terrain, whatever the start) over the
    # walk's span and a quarter turn beyond on either side
    j_lo = int(math.floor((min(start_yaw, goal_yaw) - math.pi / 2) / step))
    j_hi = int(math.ceil((max(start_yaw, goal_yaw) + math.pi / 2) / step))
    yaws = step * np.arange(j_lo, j_hi + 1)
    # the lattice's extent: every region and the legs' arms around them (one grid per
    # terrain; start and goal stand on regions)
    arm = float(np.max(np.linalg.norm(st.nominal_xy, axis=1)))
    V = np.vstack([r.vertices[:, :2] for r in st.regions])
    lo, hi = V.min(axis=0) - arm, V.max(axis=0) + arm
    sx, sy = strides(st)
    res = float(np.clip(min(sx, sy) / 5, 0.01, 0.05))
    cells = (hi[0] - lo[0]) * (hi[1] - lo[1]) / res**2
    if cells * len(yaws) > MAX_NODES:
        res *= math.sqrt(cells * len(yaws) / MAX_NODES)
    space = free_space(st, yaws, res, lo, hi, jump=JUMP * min(sx, sy))
    J, ny, nx = space.free.shape
    s_node = _snap(space, start_xy, space.yaw_index(start_yaw))
    g_node = _snap(space, goal_xy, space.yaw_index(goal_yaw))
    if s_node is None:
        return NoRoute(f"the trunk has no free pose at the start on the lattice "
                       f"({res * 100:.1f} cm cells)", None)  # fmt: skip
    graph = _lattice(space, sx, sy, st.params.yaw_rate_max)
    dist, pred = dijkstra(graph, directed=False, indices=_index(space, *s_node),
                          return_predecessors=True)  # fmt: skip
    g = None if g_node is None else _index(space, *g_node)
    if g is None or not math.isfinite(dist[g]):
        # where the free space reachable from the start comes nearest the goal
        seen = np.flatnonzero(np.isfinite(dist))
        _, rem = np.divmod(seen, ny * nx)
        qy, qx = np.divmod(rem, nx)
        pts = space.origin + space.resolution * np.column_stack([qx, qy])
        near = pts[int(np.argmin(np.linalg.norm(pts - np.asarray(goal_xy), axis=1)))]
        gap = float(np.linalg.norm(near - np.asarray(goal_xy)))
        return NoRoute(
            f"no route for the trunk over the regions: the poses it can reach from the start "
            f"(every leg on a region) come nearest the goal at x = {near[0]:.2f} m, y = "
            f"{near[1]:.2f} m, {gap:.2f} m from it", near)  # fmt: skip
    path = [g]
    while path[-1] != _index(space, *s_node):
        path.append(int(pred[path[-1]]))
    path.reverse()
    jj, rem = np.divmod(np.asarray(path), ny * nx)
    iy, ix = np.divmod(rem, nx)
    xy = space.origin + space.resolution * np.column_stack([ix, iy])
    yaw = space.yaws[jj].copy()
    # the true start and goal poses at the ends (the lattice nodes are within a cell of them)
    xy[0], yaw[0] = start_xy, start_yaw
    xy[-1], yaw[-1] = goal_xy, goal_yaw
    return Route(xy=xy, yaw=yaw, cycles=float(dist[g]), space=space,
                 build_time_s=time.perf_counter() - t0)  # fmt: skip


def _index(space: FreeSpace, j: int, iy: int, ix: int) -> int:
    _, ny, nx = space.free.shape
    return (j * ny + iy) * nx + ix


def _snap(space: FreeSpace, xy, j: int, cells: int = 3) -> tuple[int, int, int] | None:
    """The free node nearest ``xy`` at yaw index ``j`` (within ``cells``), or None."""
    ix, iy = (int(c) for c in space.cells(xy))
    J, ny, nx = space.free.shape
    best = None
    for dy in range(-cells, cells + 1):
        for dx in range(-cells, cells + 1):
            x, y = ix + dx, iy + dy
            if 0 <= x < nx and 0 <= y < ny and space.free[j, y, x]:
                d = dx * dx + dy * dy
                if best is None or d < best[0]:
                    best = (d, (j, y, x))
    return None if best is None else best[1]


def _lattice(space: FreeSpace, sx: float, sy: float, yaw_rate: float):
    """The lattice graph (sparse, symmetric costs in gait cycles) between free nodes."""
    free = space.free
    J, ny, nx = free.shape
    idx = np.arange(J * ny * nx).reshape(J, ny, nx)
    rows, cols, costs = [], [], []
    h = space.resolution
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        ys = slice(max(0, -dy), ny - max(0, dy))
        ys2 = slice(max(0, dy), ny - max(0, -dy))
        a = free[:, ys, : nx - dx] & free[:, ys2, dx:]
        for j in range(J):
            c, s = math.cos(space.yaws[j]), math.sin(space.yaws[j])
            bx, by = (c * dx + s * dy) * h, (-s * dx + c * dy) * h  # trunk-frame move
            cost = math.hypot(bx / sx, by / sy)
            sel = a[j]
            rows.append(idx[j, ys, : nx - dx][sel])
            cols.append(idx[j, ys2, dx:][sel])
            costs.append(np.full(int(sel.sum()), cost))
    if J > 1:
        turn = float(space.yaws[1] - space.yaws[0]) / yaw_rate
        a = free[:-1] & free[1:]
        rows.append(idx[:-1][a])
        cols.append(idx[1:][a])
        costs.append(np.full(int(a.sum()), turn))
    r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(costs)
    n = J * ny * nx
    return coo_matrix((w, (r, c)), shape=(n, n)).tocsr()
