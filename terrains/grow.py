"""One convex footstep region grown from a seed point (a click), IRIS-style.

IRIS (Deits & Tedrake 2015, "Computing large convex regions of obstacle-free space through
semidefinite programming"), in the plane of one patch: the obstacles are the segments of the
border of where a foot centre may stand on the patch under the seed
(:func:`terrains.segment.patch_polygon`: the patch inset by the foot radius; its cell staircase
simplified by ``convex_tol``). From a small disc at the seed, alternate

1. **separating lines**: the segment nearest the ellipse ``E = {C u + d : |u| <= 1}`` in its
   own metric gets the line tangent to the grown ellipse at its nearest point ``x``,
   ``a = (C C^T)^-1 (x - d)``, ``a · p <= a · x``; the segments beyond it are dropped; repeat
   until none is left;
2. **largest inscribed ellipse** of the polygon ``A p <= b`` (``max log det C`` s.t.
   ``|C a_i| + a_i · d <= b_i``: a convex program, Clarabel through cvxpy),

until the ellipse's area grows by less than ``tol``. The polygon, or the piece of the
decomposition (:func:`terrains.segment.convex_pieces`) under the seed when that is larger (IRIS
maximises the ellipse, not the polygon: a turned stone's simplified cell staircase can give a
square turned against the stone's), is the region, on the patch's plane. Lengths in metres.
"""

from __future__ import annotations

import numpy as np

from terrains.heightmap import HeightMap, TerrainError
from terrains.region import ConvexRegion, clip_xy
from terrains.segment import (
    Segmentation,
    SegmentParams,
    _region_of,
    convex_pieces,
    crease_cells,
    patch_polygon,
    segment,
)


def _separating_lines(segments: np.ndarray, C: np.ndarray, d: np.ndarray, slack: float = 0.0):
    """IRIS step 1 for segment obstacles (k, 2, 2): lines ``A p <= b`` separating the ellipse
    ``(C, d)`` from every segment. The segment nearest in the ellipse's metric gets the line
    tangent to the grown ellipse at its nearest point; it and every segment beyond that line
    (less than ``slack`` [m] inside counts as beyond: a border's wiggle does not cut corners)
    are dropped; repeat until none is left."""
    Cinv = np.linalg.inv(C)
    M = Cinv.T @ Cinv  # (C C^T)^-1 for a symmetric C
    left = segments
    A, b = [], []
    while len(left):
        u0 = (left[:, 0] - d) @ Cinv.T
        u1 = (left[:, 1] - d) @ Cinv.T
        e = u1 - u0
        t = np.clip(
            -np.einsum("ij,ij->i", u0, e) / np.maximum(np.einsum("ij,ij->i", e, e), 1e-300), 0, 1
        )
        near = u0 + t[:, None] * e
        k = int(np.argmin(np.einsum("ij,ij->i", near, near)))
        x = left[k, 0] + t[k] * (left[k, 1] - left[k, 0])
        a = M @ (x - d)
        n = float(np.linalg.norm(a))
        if n < 1e-12:  # an obstacle at the centre: nothing can separate it
            raise TerrainError("seed", "the seed lies on the border of the steppable area")
        a /= n
        A.append(a)
        b.append(float(a @ x))
        beyond = np.all(left @ a >= b[-1] - max(slack, 1e-12), axis=1)
        beyond[k] = True
        left = left[~beyond]
    return np.array(A), np.array(b)


def _inscribed_ellipse(A: np.ndarray, b: np.ndarray):
    """IRIS step 2: the largest-area ellipse ``{C u + d}`` inside ``A p <= b`` (cvxpy)."""
    import cvxpy as cp

    C = cp.Variable((2, 2), PSD=True)
    d = cp.Variable(2)
    cons = [cp.norm(C @ A[i]) + A[i] @ d <= b[i] for i in range(len(b))]
    prob = cp.Problem(cp.Maximize(cp.log_det(C)), cons)
    prob.solve(solver=cp.CLARABEL)
    if C.value is None or d.value is None:
        raise TerrainError("seed", f"the inscribed ellipse failed ({prob.status})")
    Cv = 0.5 * (C.value + C.value.T)
    return Cv, np.asarray(d.value, dtype=float)


def grow_region(
    hm: HeightMap,
    seed_xy,
    params: SegmentParams | None = None,
    *,
    segmentation: Segmentation | None = None,
    mu: float = 1.0,
    iterations: int = 8,
    tol: float = 0.02,
) -> ConvexRegion:
    """The convex region grown from ``seed_xy`` [m] inside the steppable patch under it (the
    module docstring), on that patch's plane, with friction ``mu``; ``segmentation`` of
    ``hm`` with ``params`` when given (else segmented now). Raises :class:`TerrainError`
    (field ``seed``) when the seed is off every patch or within the foot radius of its edge."""
    p = params or SegmentParams()
    seg = segmentation or segment(hm, p, mu=mu)
    seed = np.asarray(seed_xy, dtype=float)[:2]
    res = hm.resolution
    ix = int(round((seed[0] - hm.origin[0]) / res))
    iy = int(round((seed[1] - hm.origin[1]) / res))
    ny, nx = hm.shape
    if not (0 <= ix < nx and 0 <= iy < ny) or seg.labels[iy, ix] < 0:
        raise TerrainError("seed", f"({seed[0]:.3f}, {seed[1]:.3f}) is not on a steppable patch")
    patch = seg.patches[int(seg.labels[iy, ix])]
    k = int(seg.labels[iy, ix])
    area = patch_polygon(hm, patch, p, crease_cells(hm, seg.patches, seg.labels, k, p))
    import shapely

    if area is None or not area.buffer(1e-9).contains(shapely.Point(seed)):
        raise TerrainError(
            "seed",
            f"({seed[0]:.3f}, {seed[1]:.3f}) is within the foot radius "
            f"({1000 * p.foot_radius:.0f} mm) of its patch's edge",
        )
    # obstacles: the segments of the border, its cell staircase simplified (within
    # ``convex_tol``, as the pieces of :func:`terrains.segment.segment`)
    slack = res if p.convex_tol is None else p.convex_tol
    step = 0.25 * res
    simple = area.simplify(slack)
    segs = []
    for ring in shapely.get_parts(simple.boundary):
        xy = shapely.get_coordinates(ring)
        segs.append(np.stack([xy[:-1], xy[1:]], axis=1))
    obstacles = np.concatenate(segs)
    x0, y0, x1, y1 = area.bounds
    box_A = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    box_b = np.array([x1, -x0, y1, -y0])
    C, d = 0.5 * res * np.eye(2), seed.copy()
    A, b = box_A, box_b
    last = 0.0
    for _ in range(iterations):
        A_sep, b_sep = _separating_lines(obstacles, C, d, 0.5 * slack)
        A, b = np.vstack([A_sep, box_A]), np.concatenate([b_sep, box_b])
        C, d = _inscribed_ellipse(A, b)
        det = float(np.linalg.det(C))
        if last > 0 and det <= (1.0 + tol) * last:
            break
        last = det
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    xy = clip_xy(corners, A, b)
    if len(xy) < 3:
        raise TerrainError("seed", "no region could be grown there")
    poly = shapely.Polygon(xy).convex_hull
    # the lines pass through border samples a quarter cell apart; the polygon stays within
    # ``slack`` of where a foot may stand, or is shrunk until it does
    grown = area.buffer(1.001 * slack, quad_segs=4)
    for _ in range(8):
        if grown.contains(poly):
            break
        poly = poly.buffer(-step, join_style="mitre")
    else:
        raise TerrainError("seed", "no region could be grown there")
    # IRIS maximises the ellipse, not the polygon: on a slanted edge's simplified staircase a
    # square stone may come out turned and smaller than its own hull. Take the larger of the
    # IRIS polygon and the decomposition's piece under the seed
    pt = shapely.Point(seed)
    candidates = [poly]
    for part in shapely.get_parts(area):
        candidates += convex_pieces(part, slack)
    # the seed inside by half a cell at least (not on the cut between two pieces)
    candidates = [g for g in candidates if g.contains(pt) and g.boundary.distance(pt) >= 0.5 * res]
    if not candidates:
        raise TerrainError("seed", "no region holds the seed; click nearer the middle")
    return _region_of(max(candidates, key=lambda g: g.area), patch.plane, mu)
