"""Convex footstep regions: a planar convex polygon and its half-space form.

A region is given by the vertices of a convex polygon lying in a plane that is not
vertical, counter-clockwise seen from above (+z). From them we derive:

* the plane ``n · x = d`` with unit normal ``n`` (``n_z > 0``), so ``z(x, y)`` is affine;
* the horizontal projection as half-spaces ``A_xy [x, y] ≤ b_xy`` (one row per edge);
* the 3-D form of thesis §3.2.2, ``A x ≤ b`` with the plane as two opposite rows.

All lengths in metres (world frame, z up).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from robots.frames import wrap_angle

#: vertices may deviate from their best-fit plane by at most this much [m]
PLANARITY_TOL = 1e-6
#: a region must enclose at least this area in projection [m^2]
MIN_AREA = 1e-6
#: planes steeper than this (normal z-component below) are rejected [-]
MIN_NORMAL_Z = 0.2


class RegionError(ValueError):
    """A region's vertices do not describe a planar convex non-vertical polygon."""


@dataclass(frozen=True)
class ConvexRegion:
    """A convex planar footstep region (thesis §3.2.2, ``R = {x | A_r x ≤ b_r}``).

    Attributes:
        vertices: (n, 3) polygon vertices, counter-clockwise from above [m].
        mu: Coulomb friction coefficient of the surface [-].
        normal: unit normal, pointing up, (3,).
        offset: plane offset ``d`` with ``normal · x = d`` [m].
        A_xy, b_xy: horizontal projection ``A_xy @ [x, y] <= b_xy``, rows unit-norm.
    """

    vertices: np.ndarray
    mu: float
    normal: np.ndarray
    offset: float
    A_xy: np.ndarray
    b_xy: np.ndarray

    @classmethod
    def from_vertices(cls, vertices, mu: float) -> ConvexRegion:
        """Validate and build a region; raises :class:`RegionError` naming the reason."""
        V = np.asarray(vertices, dtype=float)
        if V.ndim != 2 or V.shape[1] != 3:
            raise RegionError(f"vertices must be a list of [x, y, z] points, got shape {V.shape}")
        if len(V) < 3:
            raise RegionError(f"a region needs at least 3 vertices, got {len(V)}")
        if not np.all(np.isfinite(V)):
            raise RegionError("vertices must be finite numbers")
        if not (np.isfinite(mu) and mu > 0):
            raise RegionError(f"friction coefficient mu must be > 0, got {mu}")
        centroid = V.mean(axis=0)
        # best-fit plane by SVD; the normal is the least singular direction
        _, sing, vt = np.linalg.svd(V - centroid)
        normal = vt[-1]
        if sing[1] < 1e-9:
            raise RegionError("vertices are collinear or coincident (degenerate polygon)")
        if normal[2] < 0:
            normal = -normal
        if normal[2] < MIN_NORMAL_Z:
            raise RegionError(
                f"region plane is too steep to stand on (normal z = {normal[2]:.3f} < "
                f"{MIN_NORMAL_Z})"
            )
        offset = float(normal @ centroid)
        dev = np.abs(V @ normal - offset).max()
        if dev > PLANARITY_TOL * max(1.0, np.abs(V).max()):
            raise RegionError(f"vertices are not coplanar (deviation {dev:.2e} m)")
        xy = V[:, :2]
        edges = np.roll(xy, -1, axis=0) - xy
        cross = (
            edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1]
            - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
        )
        area = 0.5 * float(
            np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
        )
        if area <= 0:
            raise RegionError("vertices must be counter-clockwise seen from above (+z)")
        if area < MIN_AREA:
            raise RegionError(f"region area {area:.2e} m^2 is too small")
        lengths = np.linalg.norm(edges, axis=1)
        if np.any(lengths < 1e-9):
            raise RegionError("region has repeated consecutive vertices")
        if np.any(cross <= 1e-12 * lengths * np.roll(lengths, -1)):
            raise RegionError("polygon is not strictly convex (a reflex or collinear vertex)")
        # the winding must be a simple polygon: total turning of exactly 2π
        ang = np.arctan2(edges[:, 1], edges[:, 0])
        turn = np.diff(np.concatenate([ang, ang[:1]]))
        turn = np.asarray(wrap_angle(turn))
        if not np.isclose(turn.sum(), 2 * np.pi, atol=1e-6):
            raise RegionError("polygon is self-intersecting")
        # outward edge normals (CCW polygon: rotate edge by -90°)
        n_out = np.column_stack([edges[:, 1], -edges[:, 0]]) / lengths[:, None]
        b = np.einsum("ij,ij->i", n_out, xy)
        return cls(vertices=V, mu=float(mu), normal=normal, offset=offset, A_xy=n_out, b_xy=b)

    # --- geometry -----------------------------------------------------------------
    def height_at(self, xy) -> np.ndarray | float:
        """Height of the plane at horizontal position(s) ``xy`` [m]."""
        xy = np.asarray(xy, dtype=float)
        n = self.normal
        return (self.offset - xy[..., 0] * n[0] - xy[..., 1] * n[1]) / n[2]

    @property
    def plane_z(self) -> tuple[float, float, float]:
        """Coefficients ``(a, b, c)`` with ``z = a x + b y + c`` on the plane."""
        n = self.normal
        return (-n[0] / n[2], -n[1] / n[2], self.offset / n[2])

    def contains_xy(self, xy, tol: float = 1e-7) -> bool:
        """Is the horizontal point inside the polygon's projection (within ``tol`` m)?"""
        return bool(np.all(self.A_xy @ np.asarray(xy, dtype=float)[:2] <= self.b_xy + tol))

    @functools.cached_property
    def edges_xy(self) -> tuple[list[tuple[float, float, float]], list[tuple[float, ...]]]:
        """The polygon in plain floats, for point queries in loops: the rows
        ``(a0, a1, b + 1e-7)`` of :attr:`A_xy` x ≤ :attr:`b_xy` (:meth:`contains_xy`'s default
        tolerance) and each edge ``(x0, y0, dx, dy, dx² + dy²)`` [m, m²]."""
        rows = [(float(a[0]), float(a[1]), float(b) + 1e-7) for a, b in zip(self.A_xy, self.b_xy)]
        V = self.vertices[:, :2].tolist()
        edges = []
        for (x0, y0), (x1, y1) in zip(V, V[1:] + V[:1]):
            dx, dy = x1 - x0, y1 - y0
            edges.append((x0, y0, dx, dy, dx * dx + dy * dy))
        return rows, edges

    def contains(self, p, tol: float = 1e-6) -> bool:
        """Is the 3-D point inside the region and on its plane (within ``tol`` m)?"""
        p = np.asarray(p, dtype=float)
        return self.contains_xy(p[:2], tol) and abs(float(self.normal @ p) - self.offset) <= tol

    def halfspaces_3d(self) -> tuple[np.ndarray, np.ndarray]:
        """Thesis §3.2.2 ``A_r x ≤ b_r`` in 3-D: edge rows plus the plane as two rows."""
        A = np.vstack(
            [np.column_stack([self.A_xy, np.zeros(len(self.b_xy))]), self.normal, -self.normal]
        )
        b = np.concatenate([self.b_xy, [self.offset, -self.offset]])
        return A, b

    @property
    def centroid(self) -> np.ndarray:
        return self.vertices.mean(axis=0)

    @property
    def area_xy(self) -> float:
        xy = self.vertices[:, :2]
        return 0.5 * float(
            np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
        )

    def signed_distance_xy(self, xy) -> float:
        """Max over edges of ``A_xy xy - b_xy``: ≤ 0 inside, distance-like outside [m]."""
        return float(np.max(self.A_xy @ np.asarray(xy, dtype=float)[:2] - self.b_xy))

    def inradius_xy(self) -> float:
        """Radius of the largest disc inside the horizontal projection [m] (Chebyshev centre,
        an LP over the unit-norm edge rows)."""
        from scipy.optimize import linprog

        A = np.column_stack([self.A_xy, np.ones(len(self.b_xy))])
        res = linprog([0.0, 0.0, -1.0], A_ub=A, b_ub=self.b_xy, bounds=[(None, None)] * 3)
        return float(res.x[2]) if res.status == 0 else 0.0

    def inset(self, margin: float, max_fraction: float = 0.8) -> ConvexRegion:
        """The region shrunk by ``margin`` [m] horizontally from every edge (footholds kept off
        the edges, where a spherical foot rolls off), but by at most ``max_fraction`` of its
        inradius, so a narrow region keeps a small area around its centre instead of
        vanishing. Same plane, friction and row order (``A_xy`` unchanged, ``b_xy - d``);
        vertices by clipping the polygon with the shifted edges."""
        d = min(float(margin), max_fraction * self.inradius_xy())
        if d <= 0.0:
            return self
        b = self.b_xy - d
        xy = clip_xy(self.vertices[:, :2], self.A_xy, b)
        V = np.column_stack([xy, self.height_at(xy)])
        return ConvexRegion(
            vertices=V, mu=self.mu, normal=self.normal, offset=self.offset, A_xy=self.A_xy, b_xy=b
        )


def clip_xy(poly: np.ndarray, A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The convex polygon ``poly`` (n, 2) clipped by the half-planes ``A p <= b``
    (Sutherland-Hodgman); (0, 2) when nothing is left."""
    pts = [np.asarray(p, dtype=float) for p in poly]
    for a_row, b_row in zip(A, b):
        out = []
        for i, p in enumerate(pts):
            q = pts[(i + 1) % len(pts)]
            sp, sq = float(a_row @ p - b_row), float(a_row @ q - b_row)
            if sp <= 0:
                out.append(p)
            if sp * sq < 0:
                out.append(p + (q - p) * (sp / (sp - sq)))
        pts = out
        if not pts:
            break
    return np.array(pts).reshape(-1, 2)


def hidden_step(a: ConvexRegion, b: ConvexRegion, min_width: float = 1e-3) -> float:
    """Largest height difference [m] between two regions over the part of the ground where
    they overlap seen from above (0 when the overlap is thinner than ``min_width`` [m]).
    Where it is not ~0 one surface lies under the other: a foothold planned on the lower one
    there lands on the higher one."""
    inter = clip_xy(a.vertices[:, :2], b.A_xy, b.b_xy)
    if len(inter) < 3:
        return 0.0
    # the overlap is exactly both regions' half-planes together
    A, b_ = np.vstack([a.A_xy, b.A_xy]), np.concatenate([a.b_xy, b.b_xy])
    if ConvexRegion(inter, 1.0, a.normal, a.offset, A, b_).inradius_xy() < 0.5 * min_width:
        return 0.0
    return float(np.max(np.abs(a.height_at(inter) - b.height_at(inter))))
