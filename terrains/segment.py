"""Footstep regions from a surface: heightmap → steppable planar patches → convex regions.

The method (docs/terrain.md has the parameters, their units and what is weak):

1. **Local planes.** Over a square window around every cell a least-squares plane is fitted
   (box-filtered moments, :func:`local_planes`): its gradient gives the cell's normal and
   slope, the RMS of the window's residuals its roughness, the plane at the cell centre a
   smoothed height.
2. **Steppable mask.** A cell is steppable where its whole window is on the surface, the
   slope is at most ``max_slope`` and the roughness at most ``max_roughness``
   (:class:`SegmentParams`, limits from the robot where robots/ has them). A window that
   straddles a riser or the edge of a gap is rough, so these cells are not.
3. **Planar patches.** Neighbouring steppable cells are joined when their smoothed heights
   and normals agree; each connected component gets a least-squares plane and is split
   until the smoothed surface is within ``plane_tol`` of it: by its local gradients (2-means,
   a majority filter, then each cell to the nearest plane: the cut follows a crease) or, on a
   curved surface, along its longest axis. A patch then grows back over the cells near its
   border that no other piece holds and whose own height lies within ``plane_tol`` of its
   plane: the band the windows excluded, up to the true edge of the surface.
4. **Convex pieces.** Each patch's cells (opened: no one-cell spur) become a polygon (the
   union of their squares, shapely), inset by the foot radius (the foot centre stays that far
   from every edge) except along a crease, where the neighbouring patch's plane meets this
   one's and the surface goes on (:func:`crease_cells`); a polygon whose hull lies within
   ``convex_tol`` of it is taken as its hull, any other is triangulated (constrained
   Delaunay, shapely) and the triangles merged greedily while the merge's hull stays within
   ``convex_tol`` (Hertel–Mehlhorn style). Slivers (narrower than ``min_width``, smaller than
   ``min_area``) are dropped.
5. **Regions.** Every piece becomes a :class:`terrains.region.ConvexRegion` on its patch's
   plane. Pieces of patches across a riser never overlap (patches are disjoint and each piece
   lies inside its own patch inset); across a crease they may touch where the two planes meet,
   so the scenario validator's hidden-surface rule (5 mm) holds.

Pure: arrays in, regions out; lengths in metres, angles in radians.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import cast

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from terrains.heightmap import HeightMap, TerrainError
from terrains.region import ConvexRegion, RegionError

#: a region may have at most this many vertices (the scenario's limit is 64)
MAX_REGION_VERTICES = 32
#: half-side of the square a patch's cells are opened with before they become a polygon
#: [cells] (a square keeps the corners of an axis-aligned stone)
OPEN_RADIUS_CELLS = 1


def _square(half: int) -> np.ndarray:
    """A square of ``2 half + 1`` cells a side as a boolean structuring element."""
    return np.ones((2 * half + 1, 2 * half + 1), dtype=bool)


@dataclass(frozen=True)
class SegmentParams:
    """Segmentation settings. Tuning guide: ``max_roughness`` must stay above the height
    noise of the surface (RMS) or nothing is steppable; ``plane_tol`` is how far a region's
    plane may lie from the (smoothed) surface under it, and the height step that separates
    two surfaces; ``foot_radius`` is the inset from every edge.

    Attributes:
        max_slope: steepest steppable surface [rad].
        max_roughness: largest RMS residual of the local plane in a window [m].
        window: side of the local-plane window [m] (at least 3 cells, odd cells).
        plane_tol: largest distance of the smoothed surface from its patch's plane, and of a
            cell's height from the plane for the patch to grow over it [m].
        normal_tol: largest angle between the normals of two joined neighbours [rad].
        foot_radius: inset of the regions from every edge of their patch [m].
        min_width: pieces whose largest inscribed disc is narrower than this are dropped [m].
        min_area: pieces smaller than this (seen from above) are dropped [m^2].
        convex_tol: a polygon counts as convex when its hull lies within this distance of it
            [m] (None: one cell, the notches of a slanted edge's cell staircase).
        max_regions: at most this many regions, the largest kept.
        min_height: surfaces lower than this are not steppable (the floor under a course,
            the bottom of a gap) [m]; None: no limit.
    """

    max_slope: float = math.atan(0.5)  # tan(slope) <= mu / 2 for mu = 1
    max_roughness: float = 0.005
    window: float = 0.05
    plane_tol: float = 0.01
    normal_tol: float = 0.2
    foot_radius: float = 0.01
    min_width: float = 0.02
    min_area: float = 0.0016
    convex_tol: float | None = None
    max_regions: int = 200
    min_height: float | None = None

    @classmethod
    def for_robot(cls, robot, friction: float = 1.0, **overrides) -> SegmentParams:
        """Limits for ``robot`` (a :class:`robots.model.RobotModel`): the foot radius from its
        description; roughness at most half the foot radius (a spherical foot bridges bumps
        smaller than that) and at most half ``plane_tol`` (a wider window straddling a riser
        must stay rough: go2's 9 cm window let cells 1-4 cells off a 4 cm riser through at
        its 11.5 mm, and their thin patches ate the treads' edges); the slope with half the
        friction cone's tangent (``tan(slope) <= mu / 2``; robots/ has no slope limit); pieces
        at least a foot diameter wide and four wide in area. ``overrides`` replace any
        field."""
        r = float(robot.foot_radius)
        plane_tol = float(overrides.get("plane_tol", 0.01))
        base = dict(
            max_slope=math.atan(0.5 * friction),
            max_roughness=max(0.003, min(0.5 * r, 0.5 * plane_tol)),
            window=max(0.05, 4 * r),
            plane_tol=plane_tol,
            foot_radius=r,
            min_width=2 * r,
            min_area=(4 * r) ** 2,
        )
        base.update(overrides)
        return cls(**base)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Patch:
    """A planar patch: its cells and plane ``z = a x + b y + c``.

    Attributes:
        mask: (ny, nx) its cells.
        plane: ``(a, b, c)`` [-, -, m].
        rms: RMS of the cells' heights about the plane [m].
        max_dev: largest distance of the smoothed surface from the plane over its cells [m].
    """

    mask: np.ndarray
    plane: tuple[float, float, float]
    rms: float
    max_dev: float

    @property
    def slope(self) -> float:
        """Slope of the plane [rad]."""
        return math.atan(math.hypot(self.plane[0], self.plane[1]))


@dataclass
class Segmentation:
    """What :func:`segment` found.

    Attributes:
        regions: the convex footstep regions (counter-clockwise, on their patch's plane).
        region_patch: index into ``patches`` of every region.
        patches: the planar patches.
        steppable: (ny, nx) cells within the slope and roughness limits.
        slope: (ny, nx) local slope [rad] (NaN off the surface).
        roughness: (ny, nx) local RMS residual [m] (NaN off the surface).
        labels: (ny, nx) patch index per cell, -1 for none.
        dropped: pieces dropped, by reason (``sliver``, ``invalid``, ``limit``).
        timings: seconds per step.
    """

    regions: list[ConvexRegion]
    region_patch: list[int]
    patches: list[Patch]
    steppable: np.ndarray
    slope: np.ndarray
    roughness: np.ndarray
    labels: np.ndarray
    dropped: dict[str, int] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    def region_dicts(self, mu: float | None = None) -> list[dict]:
        """The regions as scenario region entries ``{"vertices": [[x, y, z], ...]}`` (with
        ``"mu"`` when given), rounded to 0.1 µm -- recomputed on the plane, so they stay
        coplanar."""
        out = []
        for r in self.regions:
            xy = np.round(r.vertices[:, :2], 7)
            z = np.round(np.asarray(r.height_at(xy)), 9)
            d: dict = {"vertices": np.column_stack([xy, z]).tolist()}
            if mu is not None:
                d["mu"] = float(mu)
            out.append(d)
        return out


# --- 1. local planes -------------------------------------------------------------------------
def _window_cells(hm: HeightMap, window: float) -> int:
    """Odd number of cells of a window of side ``window`` [m], at least 3."""
    k = max(3, int(round(window / hm.resolution)))
    return k if k % 2 == 1 else k + 1


def local_planes(hm: HeightMap, window: float) -> dict[str, np.ndarray]:
    """Least-squares plane over the ``window`` [m] square around every cell.

    Box-filtered moments of x, y, z over the window give per cell the 2 x 2 covariance of the
    positions and their covariance with z; the gradient ``g = C_xx^-1 C_xz`` and the residual
    variance ``C_zz - g · C_xz`` follow in closed form. Returns ``slope`` [rad], ``roughness``
    [m] (RMS residual), ``z_hat`` (the plane at the cell centre) [m], ``gx``, ``gy`` (dz/dx,
    dz/dy) and ``full`` (the whole window on the surface); NaN where not ``full``."""
    k = _window_cells(hm, window)
    H = hm.heights
    ny, nx = H.shape
    valid = np.isfinite(H)
    # heights about their median (a terrain at 300 m altitude keeps its mm in the moments)
    z0 = float(np.median(H[valid])) if valid.any() else 0.0
    Z = np.where(valid, H - z0, 0.0)
    # local coordinates in cells (exact small integers: no cancellation in the moments)
    iy, ix = np.mgrid[0:ny, 0:nx].astype(float)
    ix -= 0.5 * nx
    iy -= 0.5 * ny
    w = valid.astype(float)

    def box(a: np.ndarray) -> np.ndarray:
        return ndimage.uniform_filter(a, size=k, mode="constant", cval=0.0)

    n = box(w)
    full = n > 1.0 - 1e-9
    # the whole window valid: means over the window, k*k cells
    nz = np.where(full, n, 1.0)
    mx, my, mz = box(w * ix) / nz, box(w * iy) / nz, box(Z) / nz
    cxx = box(w * ix * ix) / nz - mx * mx
    cyy = box(w * iy * iy) / nz - my * my
    cxy = box(w * ix * iy) / nz - mx * my
    cxz = box(ix * Z) / nz - mx * mz
    cyz = box(iy * Z) / nz - my * mz
    czz = box(Z * Z) / nz - mz * mz
    det = cxx * cyy - cxy * cxy
    det = np.where(np.abs(det) > 1e-12, det, 1.0)
    gx = (cyy * cxz - cxy * cyz) / det  # dz per cell
    gy = (cxx * cyz - cxy * cxz) / det
    res_var = np.maximum(czz - gx * cxz - gy * cyz, 0.0)
    z_hat = mz + gx * (ix - mx) + gy * (iy - my)
    gx_m, gy_m = gx / hm.resolution, gy / hm.resolution
    out = {
        "slope": np.arctan(np.hypot(gx_m, gy_m)),
        "roughness": np.sqrt(res_var),
        "z_hat": z_hat + z0,
        "gx": gx_m,
        "gy": gy_m,
    }
    for key in out:
        out[key] = np.where(full, out[key], np.nan)
    out["full"] = full
    return out


# --- 3. patches ------------------------------------------------------------------------------
def _components(steppable: np.ndarray, lp: dict[str, np.ndarray], hm: HeightMap,
                params: SegmentParams) -> np.ndarray:  # fmt: skip
    """Label the steppable cells joined to a 4-neighbour whose smoothed height is within
    ``plane_tol / 2`` of the one predicted by the cell's own plane and whose normal is within
    ``normal_tol``; -1 elsewhere."""
    ny, nx = steppable.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    z, gx, gy = lp["z_hat"], lp["gx"], lp["gy"]
    nrm = np.stack([-np.nan_to_num(gx), -np.nan_to_num(gy), np.ones_like(gx)])
    nrm /= np.linalg.norm(nrm, axis=0)
    rows, cols = [], []
    for dy, dx in ((0, 1), (1, 0)):
        a = (slice(0, ny - dy), slice(0, nx - dx))
        b = (slice(dy, ny), slice(dx, nx))
        both = steppable[a] & steppable[b]
        pred = z[a] + 0.5 * hm.resolution * (dx * (gx[a] + gx[b]) + dy * (gy[a] + gy[b]))
        close = np.abs(np.nan_to_num(z[b] - pred, nan=np.inf)) <= 0.5 * params.plane_tol
        cosang = np.einsum("kij,kij->ij", nrm[(slice(None), *a)], nrm[(slice(None), *b)])
        ok = both & close & (cosang >= math.cos(params.normal_tol))
        rows.append(idx[a][ok])
        cols.append(idx[b][ok])
    r, c = np.concatenate(rows), np.concatenate(cols)
    g = coo_matrix((np.ones(len(r)), (r, c)), shape=(ny * nx, ny * nx))
    _, lab = connected_components(g, directed=False)
    lab = lab.reshape(ny, nx)
    lab = np.where(steppable, lab, -1)
    # renumber 0..m-1
    uniq, inv = np.unique(lab[steppable], return_inverse=True)
    out = np.full((ny, nx), -1, dtype=int)
    out[steppable] = inv
    del uniq
    return out


def fit_plane(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> tuple[float, float, float]:
    """Least-squares plane ``z = a x + b y + c`` through the points (centred for accuracy)."""
    mx, my = float(x.mean()), float(y.mean())
    A = np.column_stack([x - mx, y - my, np.ones_like(x)])
    (a, b, c), *_ = np.linalg.lstsq(A, z, rcond=None)
    return float(a), float(b), float(c - a * mx - b * my)


def _split_to_planes(
    cells: np.ndarray, shape: tuple[int, int], X, Y, Z, z_hat, gx, gy, params, min_cells: int
) -> list[tuple[np.ndarray, tuple[float, float, float]]]:
    """Cells (flat indices) of one component as planar pieces: fit a plane to the cells'
    heights; where the smoothed heights stray more than ``plane_tol`` from it, split the cells
    in two by their local gradients when they spread (2-means: a ramp off a landing, two
    faces of a ridge; a majority over a small window, then each cell to the nearest plane of
    the parts), else at the median along their longest axis (a curved surface); each side's
    connected parts recursed on."""
    out = []
    stack = [cells]
    while stack:
        c = stack.pop()
        if len(c) < min_cells:
            continue
        plane = fit_plane(X[c], Y[c], Z[c])
        dev = np.abs(z_hat[c] - (plane[0] * X[c] + plane[1] * Y[c] + plane[2]))
        if float(dev.max()) <= params.plane_tol:
            out.append((c, plane))
            continue
        G = np.column_stack([gx[c], gy[c]])
        halves = None
        by_gradient = False
        if float(np.linalg.norm(G.std(axis=0))) > 0.25 * math.tan(params.normal_tol):
            halves = _two_means(G)
            if halves is not None:
                # majority over a window: the cut follows the crease, not the gradient noise
                m = np.zeros(shape, dtype=float)
                m.ravel()[c] = 1.0
                h = np.zeros(shape, dtype=float)
                h.ravel()[c[halves]] = 1.0
                k = 2 * OPEN_RADIUS_CELLS + 3
                frac = ndimage.uniform_filter(h, k) / np.maximum(ndimage.uniform_filter(m, k), 1e-9)
                halves = frac.ravel()[c] > 0.5
                if halves.all() or not halves.any():
                    halves = None
                by_gradient = halves is not None
        if halves is None:
            P = np.column_stack([X[c], Y[c]])
            P = P - P.mean(axis=0)
            _, _, vt = np.linalg.svd(P, full_matrices=False)
            t = P @ vt[0]
            halves = t > float(np.median(t))
        parts = []
        for side in (halves, ~halves):
            parts += _connected_parts(c[side], shape)
        if by_gradient:
            parts = _nearest_planes(c, parts, shape, X, Y, Z, z_hat)
        stack += parts
    return out


def _label(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """``scipy.ndimage.label`` of a boolean array: labels (0 outside) and their count."""
    lab, n = cast(tuple[np.ndarray, int], ndimage.label(mask))
    return lab, int(n)


def _connected_parts(cells: np.ndarray, shape: tuple[int, int]) -> list[np.ndarray]:
    """The 4-connected parts of a set of cells (flat indices)."""
    m = np.zeros(shape, dtype=bool)
    m.ravel()[cells] = True
    lab, n = _label(m)
    flat = lab.ravel()[cells]
    return [cells[flat == k] for k in range(1, n + 1)]


def _nearest_planes(c, parts, shape, X, Y, Z, z_hat, reach: int = 3) -> list[np.ndarray]:
    """Cells ``c`` given back to the part whose plane is nearest their smoothed height, among
    the parts within ``reach`` cells (k-planes, one pass): a crease between two planes is cut
    where they meet, not where the gradients' noise put it."""
    big = [q for q in parts if len(q) >= 3]
    if len(big) < 2:
        return parts
    dist = np.full((len(big), len(c)), np.inf)
    for j, q in enumerate(big):
        a, b, cc = fit_plane(X[q], Y[q], Z[q])
        m = np.zeros(shape, dtype=bool)
        m.ravel()[q] = True
        near = ndimage.binary_dilation(m, structure=np.ones((3, 3), dtype=bool), iterations=reach)
        ok = np.asarray(near, dtype=bool).ravel()[c]
        dist[j, ok] = np.abs(z_hat[c[ok]] - (a * X[c[ok]] + b * Y[c[ok]] + cc))
    best = np.argmin(dist, axis=0)
    out = []
    for j in range(len(big)):
        out += _connected_parts(c[best == j], shape)
    return out


def _two_means(G: np.ndarray, iterations: int = 20) -> np.ndarray | None:
    """Two clusters of the rows of ``G`` (Lloyd's k-means started at the extremes along the
    principal direction); the boolean membership of the second, None when one is empty."""
    d = G - G.mean(axis=0)
    _, _, vt = np.linalg.svd(d, full_matrices=False)
    t = d @ vt[0]
    centres = np.vstack([G[np.argmin(t)], G[np.argmax(t)]])
    member = np.zeros(len(G), dtype=bool)
    for _ in range(iterations):
        dist = ((G[:, None, :] - centres[None]) ** 2).sum(axis=2)
        new = dist[:, 1] < dist[:, 0]
        if not new.any() or new.all():
            return None
        if np.array_equal(new, member):
            break
        member = new
        centres = np.vstack([G[~member].mean(axis=0), G[member].mean(axis=0)])
    return member


def planar_patches(hm: HeightMap, lp: dict[str, np.ndarray], steppable: np.ndarray,
                   params: SegmentParams) -> list[Patch]:  # fmt: skip
    """Step 3: components of joined steppable cells, split into planes within ``plane_tol``,
    each grown over the neighbouring cells (within a window and a cell of it) whose height
    lies within ``plane_tol`` of its plane; largest first, a cell to one patch only."""
    X, Y = hm.cell_xy()
    H = hm.heights
    Xf, Yf, Zf, zh = (
        X.ravel(),
        Y.ravel(),
        np.nan_to_num(H).ravel(),
        np.nan_to_num(lp["z_hat"]).ravel(),
    )
    gxf, gyf = np.nan_to_num(lp["gx"]).ravel(), np.nan_to_num(lp["gy"]).ravel()
    lab = _components(steppable, lp, hm, params)
    res = hm.resolution
    min_cells = max(1, int(params.min_area / (res * res) * 0.25))
    pieces = []
    n_lab = int(lab.max()) + 1
    if n_lab > 0:
        order = np.argsort(lab.ravel(), kind="stable")
        counts = np.bincount(lab.ravel()[lab.ravel() >= 0], minlength=n_lab)
        start = int(np.sum(lab.ravel() < 0))
        for m in range(n_lab):
            cells = order[start : start + counts[m]]
            start += counts[m]
            pieces += _split_to_planes(cells, H.shape, Xf, Yf, Zf, zh, gxf, gyf, params, min_cells)
    pieces.sort(key=lambda p: -len(p[0]))
    taken = np.zeros(H.shape, dtype=bool)
    # a patch grows over the band the windows left out, not over another piece's cells
    for cells, _ in pieces:
        taken.ravel()[cells] = True
    valid = np.isfinite(H)
    grow_steps = _window_cells(hm, params.window) // 2 + 1
    patches = []
    for cells, plane in pieces:
        seed = np.zeros(H.shape, dtype=bool)
        seed.ravel()[cells] = True
        near = np.abs(np.where(valid, H, np.inf) - (plane[0] * X + plane[1] * Y + plane[2]))
        cand = (near <= params.plane_tol) & ~taken
        if params.min_height is not None:
            cand &= np.nan_to_num(H, nan=-np.inf) >= params.min_height
        mask = np.asarray(
            ndimage.binary_dilation(
                seed, structure=np.ones((3, 3), dtype=bool), iterations=grow_steps, mask=cand | seed
            ),
            dtype=bool,
        )
        # fill holes smaller than a foot (an outlier cell) when they lie on the plane
        holes = np.asarray(ndimage.binary_fill_holes(mask), dtype=bool) & ~mask & ~taken
        if holes.any():
            hl, nh = _label(holes)
            sizes = ndimage.sum_labels(holes, hl, index=np.arange(1, nh + 1))
            small = np.isin(
                hl, 1 + np.flatnonzero(sizes * res * res <= math.pi * params.foot_radius**2)
            )
            mask |= small
        sel = mask & valid
        plane = fit_plane(X[sel], Y[sel], H[sel])
        fitted = plane[0] * X[sel] + plane[1] * Y[sel] + plane[2]
        rms = float(np.sqrt(np.mean((H[sel] - fitted) ** 2)))
        smooth = lp["z_hat"][sel]
        ok = np.isfinite(smooth)
        max_dev = float(np.max(np.abs(smooth[ok] - fitted[ok]))) if ok.any() else rms
        taken |= mask
        patches.append(Patch(mask=mask, plane=plane, rms=rms, max_dev=max_dev))
    return patches


# --- 4. convex pieces ------------------------------------------------------------------------
def mask_polygon(hm: HeightMap, mask: np.ndarray):
    """The union of the squares of the ``mask`` cells as a shapely geometry [m] (row runs
    merged into rectangles first, then one union)."""
    import shapely

    res, (x0, y0) = hm.resolution, hm.origin
    boxes = []
    m = np.pad(mask.astype(np.int8), ((0, 0), (1, 1)))
    d = np.diff(m, axis=1)
    for iy in np.flatnonzero(mask.any(axis=1)):
        starts = np.flatnonzero(d[iy] == 1)
        ends = np.flatnonzero(d[iy] == -1)
        for s, e in zip(starts, ends):
            boxes.append(
                shapely.box(
                    x0 + (s - 0.5) * res,
                    y0 + (iy - 0.5) * res,
                    x0 + (e - 0.5) * res,
                    y0 + (iy + 0.5) * res,
                )  # fmt: skip
            )
    return shapely.union_all(boxes, grid_size=res * 1e-3)


def crease_cells(
    hm: HeightMap, patches: list[Patch], labels: np.ndarray, k: int, params: SegmentParams
) -> np.ndarray:
    """Cells of other patches next to patch ``k`` across a crease: neighbours (8-connected)
    where the two planes agree within ``plane_tol / 2``, so the surface goes on (a ramp off a
    landing), unlike a riser. A foot may stand up to such an edge: no inset there."""
    pa = patches[k]
    ring = np.asarray(ndimage.binary_dilation(pa.mask, structure=_square(1)), dtype=bool)
    ring &= ~pa.mask & (labels >= 0)
    out = np.zeros(pa.mask.shape, dtype=bool)
    if not ring.any():
        return out
    X, Y = hm.cell_xy()
    for j in np.unique(labels[ring]):
        cells = ring & (labels == j)
        a, b, c = pa.plane
        aj, bj, cj = patches[int(j)].plane
        dz = np.abs((a - aj) * X[cells] + (b - bj) * Y[cells] + (c - cj))
        hit = np.zeros_like(out)
        hit[cells] = dz <= 0.5 * params.plane_tol
        out |= hit
    return out


def patch_polygon(hm: HeightMap, patch: Patch, params: SegmentParams, creases=None):
    """Where a foot centre may stand on ``patch``, seen from above (a shapely geometry [m],
    None when nothing is left): its cells opened with a square of ``2 OPEN_RADIUS_CELLS + 1``
    (no one-cell spur or ragged border cell; only removes cells), as a polygon, inset by the
    foot radius and a quarter cell (mitre joins: a rectangle stays a rectangle) from every
    edge but those along ``creases`` (cells of :func:`crease_cells`). A convex piece's hull
    may then cross the notches of a slanted edge's cell staircase by up to ``convex_tol`` (a
    cell) beyond that."""
    cells = ndimage.binary_opening(patch.mask, structure=_square(OPEN_RADIUS_CELLS))
    if not cells.any():
        return None
    poly = mask_polygon(hm, np.asarray(cells, dtype=bool))
    r = params.foot_radius + 0.25 * hm.resolution
    if creases is None or not np.any(creases):
        inset = poly.buffer(-r, join_style="mitre")
    else:
        soft = mask_polygon(hm, creases).buffer(0.5 * hm.resolution, join_style="mitre")
        hard = poly.boundary.difference(soft)
        inset = poly.difference(hard.buffer(r, join_style="mitre", cap_style="square"))
    return None if inset.is_empty else inset


def convex_pieces(poly, tol: float) -> list:
    """Convex polygons covering most of the shapely polygon ``poly``, each within ``tol`` [m]
    of it: ``poly``'s hull when the hull lies within ``tol`` of it, else the triangles of its
    constrained Delaunay triangulation merged greedily (largest area first) while the hull of
    a merge stays within ``tol`` of ``poly`` (Hertel–Mehlhorn style; at most a few times the
    fewest pieces)."""
    import shapely

    if poly.is_empty or poly.area <= 0:
        return []
    grown = poly.buffer(1.001 * tol, quad_segs=4)

    def fits(g) -> bool:
        """The hull of ``g`` lies within ``tol`` of ``poly`` (inside ``poly`` grown by ``tol``:
        no notch deeper than ``tol``, no hole of ``poly`` under it)."""
        return bool(grown.contains(g.convex_hull))

    if fits(poly):
        return [poly.convex_hull]
    tris = list(shapely.get_parts(shapely.constrained_delaunay_triangles(poly)))
    pieces = [t for t in tris if t.area > 0]
    merged = True
    while merged:
        merged = False
        pieces.sort(key=lambda g: -g.area)
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                a, b = pieces[i], pieces[j]
                if a.intersection(b).length <= tol * 1e-3:  # not sharing an edge
                    continue
                u = shapely.union(a, b)
                if fits(u):
                    pieces[i] = u.convex_hull
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return [p.convex_hull for p in pieces]


def _region_of(piece, plane: tuple[float, float, float], mu: float) -> ConvexRegion:
    """A shapely convex polygon on the plane ``z = a x + b y + c`` as a region (CCW, at most
    :data:`MAX_REGION_VERTICES` vertices, no collinear vertex)."""
    from shapely.geometry.polygon import orient

    g = orient(piece, 1.0)
    tol = 1e-6
    xy = np.asarray(g.exterior.coords)[:-1]
    while len(xy) > MAX_REGION_VERTICES:
        tol *= 4
        g = orient(piece.simplify(tol, preserve_topology=True).convex_hull, 1.0)
        xy = np.asarray(g.exterior.coords)[:-1]
    # drop vertices where the boundary hardly turns (a tolerance the region's test passes)
    keep = []
    for i in range(len(xy)):
        p, q, r = xy[i - 1], xy[i], xy[(i + 1) % len(xy)]
        e1, e2 = q - p, r - q
        cross = e1[0] * e2[1] - e1[1] * e2[0]
        if cross > 1e-9 * np.linalg.norm(e1) * np.linalg.norm(e2) and np.linalg.norm(e1) > 1e-7:
            keep.append(q)
    xy = np.array(keep)
    a, b, c = plane
    V = np.column_stack([xy, a * xy[:, 0] + b * xy[:, 1] + c])
    return ConvexRegion.from_vertices(V, mu)


def segment(hm: HeightMap, params: SegmentParams | None = None, *, mu: float = 1.0) -> Segmentation:
    """Steps 1-5 of the module docstring on ``hm``: the convex footstep regions of its
    steppable planar surfaces, each inset by ``params.foot_radius``, with friction ``mu``."""
    import shapely

    p = params or SegmentParams()
    t0 = time.perf_counter()
    lp = local_planes(hm, p.window)
    slope, rough = lp["slope"], lp["roughness"]
    steppable = lp["full"] & (slope <= p.max_slope) & (rough <= p.max_roughness)
    if p.min_height is not None:
        steppable &= np.nan_to_num(hm.heights, nan=-np.inf) >= p.min_height
    t1 = time.perf_counter()
    patches = planar_patches(hm, lp, steppable, p)
    t2 = time.perf_counter()
    labels = np.full(hm.shape, -1, dtype=int)
    for k, pa in enumerate(patches):
        labels[pa.mask] = k
    tol = hm.resolution if p.convex_tol is None else p.convex_tol
    regions: list[tuple[float, ConvexRegion, int]] = []
    dropped = {"sliver": 0, "invalid": 0, "limit": 0}
    for k, pa in enumerate(patches):
        if pa.slope > p.max_slope:
            continue
        inset = patch_polygon(hm, pa, p, crease_cells(hm, patches, labels, k, p))
        if inset is None:
            continue
        for part in shapely.get_parts(inset):
            for piece in convex_pieces(part, tol):
                if piece.area < p.min_area:
                    dropped["sliver"] += 1
                    continue
                try:
                    reg = _region_of(piece, pa.plane, mu)
                except RegionError:
                    dropped["invalid"] += 1
                    continue
                if 2 * reg.inradius_xy() < p.min_width:
                    dropped["sliver"] += 1
                    continue
                regions.append((reg.area_xy, reg, k))
    if len(regions) > p.max_regions:
        regions.sort(key=lambda t: -t[0])
        dropped["limit"] = len(regions) - p.max_regions
        regions = regions[: p.max_regions]
    t3 = time.perf_counter()
    return Segmentation(
        regions=[r for _, r, _ in regions],
        region_patch=[k for _, _, k in regions],
        patches=patches,
        steppable=steppable,
        slope=slope,
        roughness=rough,
        labels=labels,
        dropped=dropped,
        timings={"local_planes_s": t1 - t0, "patches_s": t2 - t1, "polygons_s": t3 - t2},
    )


def require_regions(seg: Segmentation, params: SegmentParams) -> None:
    """Raise :class:`TerrainError` (field ``surface``) when ``seg`` found no region, saying
    what the surface lacked."""
    if seg.regions:
        return
    if not seg.steppable.any():
        finite = np.isfinite(seg.slope)
        if not finite.any():
            why = "no cell has a whole window of surface around it (too small or all NaN)"
        else:
            why = (
                f"no cell is within the limits (slope <= {math.degrees(params.max_slope):.1f} deg, "
                f"roughness <= {1000 * params.max_roughness:.1f} mm); flattest "
                f"{math.degrees(float(np.nanmin(seg.slope))):.1f} deg, smoothest "
                f"{1000 * float(np.nanmin(seg.roughness)):.1f} mm"
            )
    else:
        why = (
            f"the steppable patches are too small once inset by the foot radius "
            f"({1000 * params.foot_radius:.0f} mm; pieces under {params.min_area * 1e4:.0f} cm^2 "
            "or a foot wide are dropped)"
        )
    raise TerrainError("surface", f"no steppable area: {why}")
