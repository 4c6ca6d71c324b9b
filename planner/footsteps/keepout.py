"""Stance keep-out: the parts of each region where a standing leg's shank would touch another
region (issue 14), cut off before stage 1 plans.

Why. Stage 1 puts a foot anywhere on its region (eq. 3.8) and keeps it ``edge_margin`` off the
region's edges; the thesis models the leg as its foot only. A LittleDog hind foot planned 4 cm
in front of nothing but 4 cm behind a plate 7 cm higher stands with its forward-leaning shank
in that plate's edge: in the randomised plates study (docs/studies/issue14), 6 of the CWC
motion's 8 failures on the first 26 LittleDog terrains were shanks touching a neighbouring
plate, each of a leg in stance (the swing planner clears swinging legs, planner/swing_plan.py,
and can only report stance ones).

What. For every leg the robot's collision shapes (planner/swing_clearance.py, from the URDF)
are posed by the leg IK at the stance postures (:data:`STANCE_SHIFTS`: the foot under the hip,
and half the reach box in front of it and behind it, level trunk at the nominal height) and kept as
a shape relative to the foot-sphere centre. A foothold ``p`` on region ``r`` is *blocked* when,
for some leg, posture and trunk yaw of the walk's yaw range (every :data:`YAW_STEP`), a shank
shape placed at ``p`` (the foot on ``r``'s plane) comes nearer than ``margin`` to another
region's prism (the solid the MuJoCo check builds). Each region ``r`` is sampled on a grid
(:data:`GRID`, and along its edges every half cell) where other prisms are near; the blocked
samples caused by one neighbour ``q`` are cut off with one half-plane whose normal points from
``r`` toward ``q``, at the nearest blocked sample less half a grid cell, so the region stays
convex.
Where a cut would leave less than :data:`MIN_AREA_FRACTION` of the region, the region is
kept whole and the note says so (a stone every foothold of which blocks a shank is the
terrain's problem, and dropping it could leave no way to the goal).

Off by default (``FootstepParams.stance_keepout``): measured on the plates study it cut the CWC
falls from 12 to 7 on 22 terrains but passed one walk more in 50, the others now landing a foot
3-5 cm off its foothold (docs/design-notes.md, "stance keep-out").

Per leg (``FootstepParams.keepout_per_leg``, on whenever the keep-out is): each leg's regions
are cut for that leg's shank alone (LittleDog's hind knees point forward, its front knees
back, so a block ahead takes more of a floor from the hind feet). Stage 1 plans over one list
holding every version of each region once (:func:`leg_regions`: a region cut alike for every
leg keeps its index, the other versions are appended), each step allowed only its leg's
versions (``FootstepParams.leg_regions``, structure.py's candidates); the footsteps are read
out with the scenario's region indices.

Assumptions, said as such: the trunk level (the check's reference is, sim/controller.py),
footholds checked on the region's plane. Cached per terrain, robot, yaw range, margin and
mode.

Units: m, rad; world frame, z up.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field

import numpy as np
import shapely
import shapely.geometry
import shapely.ops

from planner.swing_clearance import Prism, prisms_of
from robots.frames import rot_z
from robots.model import RobotModel
from terrains.region import ConvexRegion, clip_xy

#: stance postures: the foot this fraction of the reach box's length in front of (behind) its
#: nominal place in the trunk frame (the trunk passes over a standing foot from behind it to
#: in front of it) [-]
STANCE_SHIFTS = (-0.5, 0.0, 0.5)
#: [rad] trunk yaws sampled over the walk's yaw range
YAW_STEP = 0.1
#: [m] grid spacing of the footholds tested on a region
GRID = 0.01
#: a cut leaving less than this fraction of a region's area is not made [-]
MIN_AREA_FRACTION = 0.3


@dataclass(frozen=True)
class LegCloud:
    """One leg's shapes relative to its foot-sphere centre, level trunk at yaw 0, at every
    stance posture, as spheres: ``points`` (K, 3) [m] with ``radii`` (K,) [m] -- each capsule
    as spheres of its radius along its segment at most a radius apart (inside the capsule,
    short of it by at most an eighth of the radius between two spheres), each mesh hull vertex
    as a point."""

    points: np.ndarray
    radii: np.ndarray


@dataclass
class KeepOut:
    """The regions with their blocked parts cut off (same order and count as given), the
    regions cut, and those a cut would have taken most of (left whole)."""

    regions: list[ConvexRegion]
    cut: list[int]
    whole: list[int] = field(default_factory=list)
    #: per leg its own regions (``keep_out(per_leg=True)``), else None
    by_leg: list[list[ConvexRegion]] | None = None

    def summary(self) -> list[str]:
        """What the plan's message says of it (nothing when nothing was cut)."""
        out = []
        if self.cut:
            out.append(f"stance keep-out: {len(self.cut)} region(s) trimmed where a standing "
                       f"shank would touch a neighbouring region ({_ids(self.cut)})")  # fmt: skip
        if self.whole:
            out.append(f"stance keep-out: region(s) {_ids(self.whole)} left whole, though a "
                       "standing shank would touch a neighbour from most of each")  # fmt: skip
        return out


def _ids(ids: list[int]) -> str:
    return ", ".join(str(i) for i in ids[:8]) + (" ..." if len(ids) > 8 else "")


_CLOUDS: dict[str, list[LegCloud]] = {}
_CACHE: dict[str, KeepOut] = {}


def leg_clouds(robot: RobotModel) -> list[LegCloud]:
    """Per leg its :class:`LegCloud` (kept per robot)."""
    hit = _CLOUDS.get(robot.id)
    if hit is not None:
        return hit
    from planner.swing_plan import LegPoser  # pinocchio and the URDF's geometry

    poser = LegPoser(robot, [])
    out = []
    for l, leg in enumerate(robot.legs):
        lo, hi = leg.reach_box_B
        pts, rad = [], []
        for shift in STANCE_SHIFTS:
            dx = shift * float(hi[0] if shift > 0 else -lo[0])
            foot_B = np.asarray(leg.nominal_foot_B, float) + np.array([dx, 0.0, 0.0])
            posed = poser.pose(l, foot_B, np.zeros(3), 0.0, 200)
            for a, b, r in zip(posed.a, posed.b, posed.radii):
                k = int(math.ceil(float(np.linalg.norm(b - a)) / max(float(r), 1e-3))) + 1
                u = np.linspace(0.0, 1.0, k)[:, None]
                pts.append((1 - u) * a + u * b - posed.foot)
                rad.append(np.full(k, float(r)))
            for H in posed.hulls:
                pts.append(H - posed.foot)
                rad.append(np.zeros(len(H)))
        out.append(LegCloud(np.vstack(pts) if pts else np.zeros((0, 3)),
                            np.concatenate(rad) if rad else np.zeros(0)))  # fmt: skip
    _CLOUDS[robot.id] = out
    return out


def keep_out(regions: list[ConvexRegion], solids: list[ConvexRegion], robot: RobotModel,
             yaw_range: tuple[float, float], margin: float,
             per_leg: bool = False) -> KeepOut:  # fmt: skip
    """``regions`` (the footholds' regions, already inset from their edges) with every part cut
    off where a standing shank would come within ``margin`` [m] of another of ``solids`` (the
    same regions whole: the terrain the check builds; module docstring).

    ``per_leg``: each leg's regions are cut for that leg's own shank only
    (:attr:`KeepOut.by_leg`; :func:`leg_regions` turns them into one region list and each
    leg's allowed part of it); ``regions`` then holds the cut common to every leg."""
    key = _key(regions + solids, robot, yaw_range, margin) + ("L" if per_leg else "")
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    clouds = leg_clouds(robot)
    lo, hi = yaw_range
    yaws = np.linspace(lo, hi, max(2, int(math.ceil((hi - lo) / YAW_STEP)) + 1))
    ctx = _Terrain(regions, solids)
    if per_leg:
        cuts = [_cut(ctx, [c], yaws, robot.foot_radius, margin) for c in clouds]
        by_leg = [c[0] for c in cuts]
        cut = sorted({i for c in cuts for i in c[1]})
        whole = sorted({i for c in cuts for i in c[2]})
        # regions cut alike for every leg are cut in ``regions`` too
        common = [
            by_leg[0][i] if all(b[i] is by_leg[0][i] for b in by_leg) else regions[i]
            for i in range(len(regions))
        ]
        res = KeepOut(common, cut, whole, by_leg)
    else:
        out, cut, whole = _cut(ctx, clouds, yaws, robot.foot_radius, margin)
        res = KeepOut(out, cut, whole)
    if len(_CACHE) > 16:
        _CACHE.clear()
    _CACHE[key] = res
    return res


@dataclass
class _Terrain:
    """The shapes :func:`_cut` measures with, built once per call."""

    regions: list[ConvexRegion]
    solids: list[ConvexRegion]

    def __post_init__(self) -> None:
        self.prisms = prisms_of(self.solids)
        self.polys = [shapely.Polygon(r.vertices[:, :2]) for r in self.regions]
        self.solid_xy = [shapely.Polygon(r.vertices[:, :2]) for r in self.solids]


def _cut(ctx: _Terrain, clouds: list[LegCloud], yaws: np.ndarray, foot_radius: float,
         margin: float) -> tuple[list[ConvexRegion], list[int], list[int]]:  # fmt: skip
    """The regions cut where a standing shape of ``clouds`` (one leg's or every leg's) would
    come within ``margin`` of another solid: (regions, indices cut, indices left whole)."""
    regions, solids, prisms = ctx.regions, ctx.solids, ctx.prisms
    polys, solid_xy = ctx.polys, ctx.solid_xy
    # a shape of the standing leg reaches this far from the foot centre horizontally
    reach = max(float((np.hypot(*c.points[:, :2].T) + c.radii).max()) for c in clouds) + margin
    # every leg's spheres at every sampled yaw, world offsets from the foot centre (Y, K, 3)
    offsets = np.stack([np.vstack([c.points for c in clouds]) @ rot_z(float(p)).T for p in yaws])
    radii = np.concatenate([c.radii for c in clouds])
    low = float(offsets[..., 2].min() - radii.max())  # the lowest shape above the foot centre
    out = list(regions)
    cut, whole = [], []
    for i, reg in enumerate(regions):
        cuts = []
        for q, solid in enumerate(solids):
            if q == i or polys[i].distance(solid_xy[q]) > reach:
                continue
            # a solid whose top lies below every shape of a leg standing anywhere on the
            # region blocks nothing
            if solid.vertices[:, 2].max() + margin < reg.vertices[:, 2].min() + low:
                continue
            blocked = _blocked(reg, polys[i], prisms[q], solid_xy[q], offsets, radii,
                               foot_radius, margin, reach)  # fmt: skip
            if len(blocked):
                cuts.append(_half_plane(polys[i], solid_xy[q], blocked))
        if not cuts:
            continue
        A, b = np.array([c[0] for c in cuts]), np.array([c[1] for c in cuts])
        xy = clip_xy(reg.vertices[:, :2], A, b)
        area = float(shapely.Polygon(xy).area) if len(xy) >= 3 else 0.0
        if area < MIN_AREA_FRACTION * reg.area_xy:
            whole.append(i)
            continue
        out[i] = clipped_region(reg, xy)
        cut.append(i)
    return out, cut, whole


@dataclass(frozen=True)
class LegRegions:
    """Per-leg regions as one list (what stage 1 plans over): ``regions`` holds every
    distinct version of each region (its cut for some legs, whole or cut otherwise for the
    others), ``origin[e]`` the index of the region version ``e`` was made from, ``legs[l]``
    the versions leg ``l`` may stand on (one per region), ``of_leg[l][r]`` the version of
    region ``r`` for leg ``l``."""

    regions: list[ConvexRegion]
    origin: list[int]
    legs: tuple[tuple[int, ...], ...]
    of_leg: tuple[tuple[int, ...], ...]


def leg_regions(by_leg: list[list[ConvexRegion]]) -> LegRegions:
    """One list of the legs' region versions (:class:`LegRegions`): a region every leg has
    alike stays one entry at its own index; a region cut differently for some legs gets an
    entry per distinct version, appended after the terrain's regions."""
    R = len(by_leg[0])
    regions = [by_leg[0][r] for r in range(R)]
    origin = list(range(R))
    of_leg = [[r for r in range(R)] for _ in by_leg]
    for r in range(R):
        versions: list[ConvexRegion] = [by_leg[0][r]]
        idx = [r]
        for l, b in enumerate(by_leg):
            v = b[r]
            q = next((j for j, w in enumerate(versions) if _same(w, v)), None)
            if q is None:
                versions.append(v)
                regions.append(v)
                origin.append(r)
                idx.append(len(regions) - 1)
                q = len(versions) - 1
            of_leg[l][r] = idx[q]
    legs = tuple(tuple(sorted(o)) for o in of_leg)
    return LegRegions(regions, origin, legs, tuple(tuple(o) for o in of_leg))


def _same(a: ConvexRegion, b: ConvexRegion) -> bool:
    return a is b or (a.vertices.shape == b.vertices.shape
                      and bool(np.array_equal(a.vertices, b.vertices)))  # fmt: skip


def _blocked(reg: ConvexRegion, poly, prism: Prism, other_poly, offsets: np.ndarray,
             radii: np.ndarray, foot_radius: float, margin: float,
             reach: float) -> np.ndarray:  # fmt: skip
    """The grid footholds of ``reg`` (x-y, (M, 2)) from which a standing shank comes within
    ``margin`` of ``prism`` (whose x-y is ``other_poly``): ``offsets`` (Y, K, 3) the legs'
    spheres from the foot centre per sampled yaw, ``radii`` (K,), reaching ``reach`` [m] from
    the foot horizontally. A sphere counts as near where its centre lies within its radius
    plus ``margin`` of every face plane of the prism: the polyhedron grown by that much,
    which holds the true neighbourhood (and a little more at the prism's edges)."""
    band = poly.intersection(other_poly.buffer(reach))
    if band.is_empty:
        return np.zeros((0, 2))
    x0, y0, x1, y1 = band.bounds
    gx = np.arange(x0 + 0.5 * GRID, x1, GRID)
    gy = np.arange(y0 + 0.5 * GRID, y1, GRID)
    if not len(gx) or not len(gy):
        gx, gy = np.array([0.5 * (x0 + x1)]), np.array([0.5 * (y0 + y1)])
    P = np.array(np.meshgrid(gx, gy)).reshape(2, -1).T
    P = P[shapely.contains_xy(poly, P[:, 0], P[:, 1])]
    # and the region's edges within the band, every half cell: an optimal foothold often lies
    # on an edge, between the grid and the region's boundary
    ring = poly.exterior
    edge = np.array([ring.interpolate(d).coords[0]
                     for d in np.arange(0.0, ring.length, 0.5 * GRID)])  # fmt: skip
    near = shapely.intersects_xy(band.buffer(1e-9), edge[:, 0], edge[:, 1])
    P = np.vstack([P.reshape(-1, 2), edge[near]])
    if not len(P):
        return np.zeros((0, 2))
    # foot-sphere centres on the region's plane
    feet = np.column_stack([P, reg.height_at(P)]) + foot_radius * reg.normal
    grow = radii + margin  # (K,)
    # spheres higher above the lowest foot than the solid's top reaches cannot touch it
    low = offsets[0, :, 2] - grow <= prism.hi[2] - feet[:, 2].min()
    if not low.any():
        return np.zeros((0, 2))
    offsets, grow = offsets[:, low], grow[low]
    hit = np.zeros(len(P), dtype=bool)
    for off in offsets:  # one yaw: (K, 3)
        todo = np.flatnonzero(~hit)
        if not len(todo):
            break
        X = feet[todo, None, :] + off[None]  # (G, K, 3)
        S = X @ prism.A.T - prism.b  # (G, K, F)
        hit[todo[(S.max(axis=2) < grow[None]).any(axis=1)]] = True
    return P[hit]


def _half_plane(poly, other_poly, blocked: np.ndarray) -> tuple[np.ndarray, float]:
    """``(n, c)``: the half-plane ``n · p <= c`` keeping the part of ``poly`` away from
    ``other_poly``, bounded at the nearest ``blocked`` foothold less half a grid cell."""
    a, b = shapely.ops.nearest_points(poly, other_poly)
    d = np.array([b.x - a.x, b.y - a.y])
    if np.linalg.norm(d) < 1e-6:  # touching or overlapping: centre to centre
        ca, cb = poly.centroid, other_poly.centroid
        d = np.array([cb.x - ca.x, cb.y - ca.y])
    n = d / max(float(np.linalg.norm(d)), 1e-12)
    return n, float((blocked @ n).min()) - 0.5 * GRID


def clipped_region(reg: ConvexRegion, xy: np.ndarray) -> ConvexRegion:
    """``reg`` cut to its clipped polygon ``xy`` (x-y), without the collinear or repeated
    vertices a clip can leave, on the region's plane."""
    poly = shapely.Polygon(xy).simplify(1e-7)
    xy = np.asarray(shapely.geometry.polygon.orient(poly, 1.0).exterior.coords)[:-1]
    return ConvexRegion.from_vertices(np.column_stack([xy, reg.height_at(xy)]), reg.mu)


def _key(regions: list[ConvexRegion], robot: RobotModel, yaw_range, margin: float) -> str:
    h = hashlib.sha1(robot.id.encode())
    for r in regions:
        h.update(np.ascontiguousarray(r.vertices, dtype=float).tobytes())
        h.update(b"|")
    h.update(np.asarray([*yaw_range, margin], dtype=float).tobytes())
    return h.hexdigest()
