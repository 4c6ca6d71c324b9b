"""Pure geometry and colour helpers of the studio (no viser, no I/O; unit-tested).

Everything the studio draws or edits is computed here from plain data (scenario and plan
documents as dicts, numpy arrays), so the viser glue in :mod:`app.studio` only moves numbers
into scene nodes. World frame: z up, metres, radians; yaw counter-clockwise from +x.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Sequence

import numpy as np

from robots.frames import rot2, rot_z
from terrains.region import ConvexRegion, RegionError

# ------------------------------------------------------------------------------ colours

#: μ range of the terrain colour scale (μ ≤ MU_LOW red-orange ... μ ≥ MU_HIGH blue-green)
MU_LOW, MU_HIGH = 0.2, 1.2

#: leg colours by position in the contract order (quadruped LF RF LH RH, hexapod L1 R1 ...)
LEG_COLORS: tuple[tuple[int, int, int], ...] = (
    (230, 57, 70),  # red
    (29, 120, 220),  # blue
    (255, 159, 28),  # orange
    (46, 170, 90),  # green
    (155, 89, 182),  # purple
    (0, 170, 170),  # teal
)


def mu_color(mu: float) -> tuple[int, int, int]:
    """Terrain colour of a friction coefficient: slippery red-orange → grippy blue-green."""
    s = (float(mu) - MU_LOW) / (MU_HIGH - MU_LOW)
    s = min(1.0, max(0.0, s))
    hue = (0.03 + 0.47 * s) % 1.0  # 0.03 (red-orange) .. 0.5 (cyan-green)
    r, g, b = colorsys.hls_to_rgb(hue, 0.52, 0.5)
    return (round(r * 255), round(g * 255), round(b * 255))


def leg_color(index: int) -> tuple[int, int, int]:
    return LEG_COLORS[index % len(LEG_COLORS)]


# ------------------------------------------------------------------------------ rotations


def wxyz_yaw(wxyz: Sequence[float]) -> float:
    """Yaw [rad] of a quaternion (w, x, y, z): the heading of its rotated +x axis."""
    w, x, y, z = (float(v) for v in wxyz)
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


# ------------------------------------------------------------------------------ rays


def ray_plane(origin, direction, normal, offset: float) -> float | None:
    """Ray parameter ``s ≥ 0`` where ``origin + s·direction`` meets ``normal·x = offset``."""
    o, d, n = (np.asarray(v, dtype=float) for v in (origin, direction, normal))
    den = float(n @ d)
    if abs(den) < 1e-12:
        return None
    s = (offset - float(n @ o)) / den
    return s if s >= 0 else None


def pick_ground(
    origin,
    direction,
    regions: Sequence[ConvexRegion],
    plane: tuple[np.ndarray, float] | None = None,
) -> tuple[np.ndarray, int | None] | None:
    """Project a click ray onto the terrain (not the camera plane).

    With ``plane = (normal, offset)`` the ray is intersected with that plane only (used while
    drawing, so every vertex of a new region lies in the plane of its first vertex). Otherwise
    the nearest region surface whose polygon contains the hit wins, else the ground z = 0.

    Returns:
        (point (3,), index of the region hit or None) or None if the ray misses.
    """
    if plane is not None:
        s = ray_plane(origin, direction, plane[0], plane[1])
        if s is None:
            return None
        return np.asarray(origin, float) + s * np.asarray(direction, float), None
    best: tuple[float, int | None] | None = None
    for i, r in enumerate(regions):
        s = ray_plane(origin, direction, r.normal, r.offset)
        if s is None:
            continue
        p = np.asarray(origin, float) + s * np.asarray(direction, float)
        if r.contains_xy(p[:2], tol=1e-9) and (best is None or s < best[0]):
            best = (s, i)
    if best is None:
        s = ray_plane(origin, direction, (0.0, 0.0, 1.0), 0.0)
        if s is None:
            return None
        best = (s, None)
    return np.asarray(origin, float) + best[0] * np.asarray(direction, float), best[1]


# ------------------------------------------------------------------------------ regions


def make_region(vertices, mu: float = 1.0) -> list[list[float]]:
    """Validate a drawn polygon and return its vertices counter-clockwise from above.

    Clockwise input is reversed (the order of clicks is the user's choice); everything else
    (fewer than 3 points, collinear, non-convex, self-intersecting, not planar, too steep) is
    refused with :class:`terrains.region.RegionError` naming the reason.
    """
    V = np.asarray(vertices, dtype=float)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) < 3:
        raise RegionError(f"a region needs at least 3 vertices, got {len(V) if V.ndim else 0}")
    xy = V[:, :2]
    area2 = float(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))
    if abs(area2) < 2e-6:
        raise RegionError("polygon is self-intersecting or degenerate (zero enclosed area)")
    if area2 < 0:
        V = V[::-1]
    ConvexRegion.from_vertices(V, mu)
    return V.round(6).tolist()


def region_plane(vertices) -> tuple[float, float, float]:
    """``(a, b, c)`` with ``z = a x + b y + c`` through the region's vertices (least squares)."""
    V = np.asarray(vertices, dtype=float)
    A = np.column_stack([V[:, 0], V[:, 1], np.ones(len(V))])
    coef, *_ = np.linalg.lstsq(A, V[:, 2], rcond=None)
    return float(coef[0]), float(coef[1]), float(coef[2])


def region_pose(vertices) -> dict[str, float]:
    """Height of the centroid [m] and tilts [rad]: slope angles along +x and +y."""
    V = np.asarray(vertices, dtype=float)
    a, b, _ = region_plane(V)
    c = V.mean(axis=0)
    return {"height": float(c[2]), "tilt_x": math.atan(a), "tilt_y": math.atan(b)}


def set_region_pose(
    vertices,
    *,
    height: float | None = None,
    tilt_x: float | None = None,
    tilt_y: float | None = None,
) -> list[list[float]]:
    """New vertices with the same horizontal outline and the given centroid height/tilts.

    ``z = height + tan(tilt_x) (x - x̄) + tan(tilt_y) (y - ȳ)``: the projection on the ground
    (hence convexity and orientation) is unchanged; unspecified values keep their current ones.
    """
    V = np.asarray(vertices, dtype=float).copy()
    cur = region_pose(V)
    h = cur["height"] if height is None else float(height)
    tx = cur["tilt_x"] if tilt_x is None else float(tilt_x)
    ty = cur["tilt_y"] if tilt_y is None else float(tilt_y)
    c = V.mean(axis=0)
    V[:, 2] = h + math.tan(tx) * (V[:, 0] - c[0]) + math.tan(ty) * (V[:, 1] - c[1])
    return V.round(6).tolist()


def move_region(vertices, delta_xyz, yaw: float = 0.0) -> list[list[float]]:
    """Rotate the region by ``yaw`` about the vertical through its centroid, then translate."""
    V = np.asarray(vertices, dtype=float)
    c = V.mean(axis=0)
    out = (V - c) @ rot_z(yaw).T + c + np.asarray(delta_xyz, dtype=float)
    return out.round(6).tolist()


def move_vertex(vertices, index: int, xy) -> list[list[float]]:
    """Move one vertex horizontally; its z follows the region's plane (so it stays planar)."""
    V = np.asarray(vertices, dtype=float).copy()
    a, b, c = region_plane(V)
    x, y = float(xy[0]), float(xy[1])
    V[index] = (x, y, a * x + b * y + c)
    return V.round(6).tolist()


def region_mesh(vertices, depth: float = 0.03) -> tuple[np.ndarray, np.ndarray]:
    """A solid slab for a region: the top polygon, walls down to ``depth`` below its lowest point.

    Returns:
        vertices (2n, 3) and triangle faces (m, 3), counter-clockwise seen from outside.
    """
    V = np.asarray(vertices, dtype=float)
    n = len(V)
    bottom = V.copy()
    bottom[:, 2] = V[:, 2].min() - depth
    verts = np.vstack([V, bottom])
    faces = [(0, i, i + 1) for i in range(1, n - 1)]  # top (CCW from above)
    faces += [(n, n + i + 1, n + i) for i in range(1, n - 1)]  # bottom
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, n + i, n + j), (i, n + j, j)]  # wall (outward)
    return verts, np.asarray(faces, dtype=np.int32)


def polygon_segments(vertices, lift: float = 0.001) -> np.ndarray:
    """Closed outline as line segments (n, 2, 3), lifted slightly to draw over the surface."""
    V = np.asarray(vertices, dtype=float) + np.array([0, 0, lift])
    return np.stack([V, np.roll(V, -1, axis=0)], axis=1)


def polyline_segments(points) -> np.ndarray:
    P = np.asarray(points, dtype=float)
    return np.stack([P[:-1], P[1:]], axis=1)


def disc_mesh(radius: float, height: float, segments: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """A flat closed cylinder (a foothold marker) centred at the origin, axis +z."""
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.column_stack([radius * np.cos(ang), radius * np.sin(ang), np.zeros(segments)])
    top, bot = ring + [0, 0, height / 2], ring - [0, 0, height / 2]
    verts = np.vstack([top, bot, [[0, 0, height / 2], [0, 0, -height / 2]]])
    ct, cb = 2 * segments, 2 * segments + 1
    faces = []
    for i in range(segments):
        j = (i + 1) % segments
        faces += [(ct, i, j), (cb, segments + j, segments + i)]
        faces += [(i, segments + i, segments + j), (i, segments + j, j)]
    return verts, np.asarray(faces, dtype=np.int32)


# ------------------------------------------------------------------------------ friction cones


def cone_mesh(
    apex, normal, mu: float, height: float = 0.05, edges: int = 16
) -> tuple[np.ndarray, np.ndarray]:
    """Open cone mesh of the Coulomb cone ``|f_t| ≤ μ f_n`` at a contact (thesis eq. 2.6).

    Apex at the contact point, axis along the surface normal, half-angle ``atan(μ)``.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    t1 = np.cross(n, [1.0, 0, 0]) if abs(n[0]) < 0.9 else np.cross(n, [0, 1.0, 0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    ang = np.linspace(0, 2 * np.pi, edges, endpoint=False)
    r = height * mu
    rim = (
        np.asarray(apex, float)
        + height * n
        + r * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)
    )
    verts = np.vstack([np.asarray(apex, float)[None], rim])
    faces = [(0, 1 + (i + 1) % edges, 1 + i) for i in range(edges)]
    return verts, np.asarray(faces, dtype=np.int32)


def cones_mesh(contacts: Sequence[dict], height: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """All the cones of a set of contacts (dicts with position, normal, mu) in one mesh."""
    vs, fs, off = [], [], 0
    for c in contacts:
        v, f = cone_mesh(c["position"], c["normal"], c["mu"], height)
        vs.append(v)
        fs.append(f + off)
        off += len(v)
    if not vs:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32)
    return np.vstack(vs), np.vstack(fs)


def force_arrows(contacts: Sequence[dict], scale: float) -> np.ndarray:
    """Arrows (n, 2, 3) from each contact point along its force, ``scale`` metres per newton."""
    if not contacts:
        return np.zeros((0, 2, 3))
    p = np.array([c["position"] for c in contacts], dtype=float)
    f = np.array([c["force"] for c in contacts], dtype=float)
    return np.stack([p, p + scale * f], axis=1)


# ------------------------------------------------------------------------------ swing arcs


def swing_point(p0, p1, s: float, apex: float) -> np.ndarray:
    """Foot position at swing fraction ``s`` ∈ [0, 1] from lift-off ``p0`` to touch-down ``p1``:
    the unplanned swing shape (:func:`sim.reference.swing_point`, its apex ``apex`` above the
    higher foothold), for plans without a motion; a plan with one plays its planned swings
    (``plan.swings``) through the check's reference (app/studio_timeline.py), so the studio
    draws the swing the MuJoCo check executes."""
    from sim.reference import swing_point as tracked

    return tracked(np.asarray(p0, float), np.asarray(p1, float), s, apex)


def swing_arc(p0, p1, apex: float, samples: int = 12) -> np.ndarray:
    return np.array([swing_point(p0, p1, s, apex) for s in np.linspace(0, 1, samples)])


# ------------------------------------------------------------------------------ trunk pose


def fit_yaw(feet_W: np.ndarray, feet_B: np.ndarray) -> tuple[float, np.ndarray]:
    """Planar rigid fit (2-D Kabsch) of the nominal feet to the feet in the world.

    Returns:
        (yaw [rad], translation (2,)) with ``feet_W.xy ≈ R(yaw) feet_B.xy + t``.
    """
    A = np.asarray(feet_B, float)[:, :2]
    B = np.asarray(feet_W, float)[:, :2]
    ca, cb = A.mean(axis=0), B.mean(axis=0)
    H = (A - ca).T @ (B - cb)
    yaw = math.atan2(H[0, 1] - H[1, 0], H[0, 0] + H[1, 1])
    return yaw, cb - rot2(yaw) @ ca


# ------------------------------------------------------------------------------ labels, camera


def thin_labels(points, min_dist: float) -> list[int]:
    """Indices of the labels to draw at ``points`` (N×3) [m], in order: a label closer than
    ``min_dist`` [m] in x, y to one already kept is left out, so numbers never pile up on
    each other (a foot's footholds on one stone, four feet at a stop). The first and last are
    always kept (where the walk starts and ends)."""
    P = np.asarray(points, float).reshape(-1, 3)[:, :2]
    if len(P) == 0:
        return []
    kept = [0] if len(P) == 1 else [0, len(P) - 1]
    for k in range(1, len(P) - 1):
        if np.min(np.linalg.norm(P[kept] - P[k], axis=1)) >= min_dist:
            kept.append(k)
    return sorted(kept)


#: the 3D canvas the camera framing was tuned on (a 1400 × 850 page without dock) [px]
FRAMING_CANVAS_PX = (1400.0, 850.0)
#: what the floating control panel covers of the canvas' right side ("medium" width) [px]
CONTROL_PANEL_PX = 330.0


def _fit_canvas(width_px: float, height_px: float) -> tuple[float, float]:
    """(distance factor, shift factor) framing the walk in a ``width_px`` × ``height_px``
    canvas as it is in :data:`FRAMING_CANVAS_PX`: the camera goes back until the width clear
    of the control panel holds what it held there (never closer), and the sideways shift
    puts the walk in the middle of that width (the shift is a fraction of the visible width,
    which grows with the distance and the canvas' aspect)."""
    w0, h0 = FRAMING_CANVAS_PX
    w, h = max(float(width_px), 1.0), max(float(height_px), 1.0)
    free0, free = w0 - CONTROL_PANEL_PX, max(w - CONTROL_PANEL_PX, 0.25 * w)
    back = max(1.0, (free0 / h0) / (free / h))  # the horizontal field of view ∝ width / height
    visible = back * (w / h) / (w0 / h0)  # visible world width, relative to the tuned one
    widen = ((w - free) / w) / (CONTROL_PANEL_PX / w0) * visible
    return back, widen


def camera_view(
    points,
    view: str = "oblique",
    *,
    margin: float = 0.25,
    min_span: float = 0.6,
    panel_shift: float = 0.12,
    canvas_px: tuple[float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(position, look_at) [m] of a camera that frames ``points`` (N×3) with ``margin`` [m]
    around them: ``"oblique"`` from behind-left and above (the walk runs across the view),
    ``"top"`` straight down (+x to the right, +y up the screen). Spans under ``min_span`` [m]
    are framed as ``min_span`` (a robot standing still stays robot-sized). The camera is moved
    ``panel_shift`` × span to its right, so the walk sits left of the centre, clear of the
    control panel on the right of the page. ``canvas_px`` (width, height) is the 3D canvas'
    size: its part clear of the control panel (:data:`CONTROL_PANEL_PX`) narrower than on
    the page the framing was tuned on (:data:`FRAMING_CANVAS_PX`; a docked plots panel
    narrows the canvas) puts the camera further back, so the walk's width still fits there,
    and the shift centres the walk in that part."""
    P = np.asarray(points, float).reshape(-1, 3)
    lo, hi = P.min(axis=0) - margin, P.max(axis=0) + margin
    c = (lo + hi) / 2
    c[2] = float(P[:, 2].min()) if len(P) else 0.0
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], min_span))
    if view == "top":  # a hair off vertical: the orbit controls need a horizontal direction
        offset = np.array([0.0, -1e-3 * span, 1.15 * span])
    elif view == "oblique":
        offset = span * np.array([-0.3, -0.55, 0.42])
    else:
        raise ValueError(f"unknown camera view {view!r}")
    if canvas_px is not None:
        back, widen = _fit_canvas(*canvas_px)
        offset, panel_shift = offset * back, panel_shift * widen
    right = np.cross(-offset, [0.0, 0.0, 1.0])  # the view direction × up: screen right
    right[2] = 0.0
    look = c + panel_shift * span * right / np.linalg.norm(right)
    return look + offset, look
