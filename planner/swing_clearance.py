"""Clearance of a leg against the terrain: the geometry the swing planner measures with.

* **Terrain** -- every scenario region as the solid the MuJoCo check builds (sim/scene.py): a
  convex prism, the region polygon on top and its copy :data:`PRISM_DEPTH` lower, side faces
  vertical. :meth:`Prism.signed_distance` is the exact Euclidean distance of points to it
  (negative inside: minus the depth to the nearest face).
* **Leg** -- the robot's own collision shapes from its URDF (pinocchio's geometry model): a
  primitive as a capsule (a segment and a radius) that contains it (a cylinder its axis and
  radius, a box its longest axis and the half-diagonal of its cross-section); a mesh as the
  vertices of its convex hull (MuJoCo collides with the hull; the nearest vertex is exact
  against a prism's face, and optimistic by the hull's sag where a hull edge meets a prism
  edge -- a containing capsule was measured and dropped: go2's calf reads 13 mm into flat
  ground while it stands). The foot is one sphere of
  ``RobotModel.foot_radius`` at the foot frame, as in the MuJoCo model (robots/mjcf.py); the
  URDF's own shapes on the foot link are left out like there. ``shank`` shapes: every other
  shape on the leg's links (lower and upper leg, so the knee between them counts).
* **Capsule distance** -- the signed distance to a convex set is convex along a segment, so
  its minimum over the segment is found by golden-section search (:func:`segment_distance`).

Frames: world z up; ``B`` the trunk. Units: m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.model import RobotModel
from terrains.region import ConvexRegion

#: [m] depth of each region's solid below its top face (sim.scene.EXTRUDE_DEPTH; a test
#: keeps the two equal: the planner does not import sim)
PRISM_DEPTH = 0.2
GOLDEN_ITERATIONS = 16  # bracket shrinks to 0.618^16 ~ 5e-4 of the segment
#: [m] segments whose bounding box lies farther than this from a prism's are not searched:
#: their distance is given as the (smaller) distance between the two boxes
FAR = 0.05


@dataclass(frozen=True)
class Prism:
    """A region's solid: ``A p <= b`` (unit rows: the side faces, the top, the bottom), its
    edges ``(e0, e1)`` (top, bottom and vertical, each (E, 3)) and bounds ``lo, hi`` (3,)."""

    A: np.ndarray
    b: np.ndarray
    e0: np.ndarray
    e1: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def of(cls, region: ConvexRegion, depth: float = PRISM_DEPTH) -> Prism:
        top = np.asarray(region.vertices, float)
        bottom = top - np.array([0.0, 0.0, depth])
        n = region.normal
        A = np.vstack([np.column_stack([region.A_xy, np.zeros(len(region.b_xy))]), n, -n])
        b = np.concatenate([region.b_xy, [region.offset, -(region.offset - depth * n[2])]])
        nxt = np.roll(np.arange(len(top)), -1)
        e0 = np.vstack([top, bottom, top])
        e1 = np.vstack([top[nxt], bottom[nxt], bottom])
        both = np.vstack([top, bottom])
        return cls(A, b, e0, e1, both.min(axis=0), both.max(axis=0))

    def signed_distance(self, p: np.ndarray) -> np.ndarray:
        """Signed distance of points ``p`` (..., 3) to the prism [m]: the exact Euclidean
        distance outside, minus the distance to the nearest face inside."""
        p = np.asarray(p, float)
        P = p.reshape(-1, 3)
        S = P @ self.A.T - self.b  # (M, F)
        inside = S.max(axis=1)
        # a face is nearest where the point's projection onto its plane lies on the face: the
        # projection q_f = p - S_f a_f has a_g . q_f - b_g = S_g - S_f (a_f . a_g) for face g
        AA = self.A @ self.A.T  # (F, F)
        on_face = (S[:, None, :] - S[:, :, None] * AA[None]).max(axis=2) <= 1e-9
        face = np.where(on_face & (S > 0), S, np.inf).min(axis=1)
        # else an edge (or its end, a vertex)
        d = self.e1 - self.e0  # (E, 3)
        u = np.einsum("mek,ek->me", P[:, None, :] - self.e0[None], d) / (d * d).sum(axis=1)
        c = self.e0[None] + np.clip(u, 0.0, 1.0)[:, :, None] * d[None]
        edge = np.sqrt(((P[:, None, :] - c) ** 2).sum(axis=2)).min(axis=1)
        out = np.where(inside <= 0, inside, np.minimum(face, edge))
        return out.reshape(p.shape[:-1])

    def min_distance(self, p: np.ndarray) -> np.ndarray:
        """The smallest signed distance of each group of points ``p`` (S, k, 3) to the prism
        [m], (S,): :meth:`signed_distance` of the points that can be nearest only. Each
        point's largest face-plane distance is a lower bound of its signed distance (exact
        inside: the faces' rows are unit), so a point whose bound exceeds the distance of its
        group's point of smallest bound is not measured (a mesh hull's ~100 vertices per
        sample cost the swing planner most of its time on go2)."""
        p = np.asarray(p, float)
        n_s, k = p.shape[:2]
        lb = (p.reshape(-1, 3) @ self.A.T - self.b).max(axis=1).reshape(n_s, k)
        rows, best = np.arange(n_s), lb.argmin(axis=1)
        upper = self.signed_distance(p[rows, best])
        cand = lb <= upper[:, None]
        cand[rows, best] = False  # measured already
        out = upper.copy()
        si, ki = np.nonzero(cand)
        if len(si):
            np.minimum.at(out, si, self.signed_distance(p[si, ki]))
        return out


def prisms_of(regions: list[ConvexRegion], depth: float = PRISM_DEPTH) -> list[Prism]:
    return [Prism.of(r, depth) for r in regions]


def segment_distance(prism: Prism, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest signed distance of the segments ``a[i] -> b[i]`` ((M, 3) each) to ``prism``
    [m], (M,): golden-section search on the convex distance along each segment (beyond
    :data:`FAR` a lower bound: the distance between the bounding boxes)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    gap = np.maximum(np.maximum(prism.lo - np.maximum(a, b), np.minimum(a, b) - prism.hi), 0.0)
    box = np.sqrt((gap * gap).sum(axis=1))  # a lower bound of the distance
    out = box.copy()
    near = box < FAR
    if not near.any():
        return out
    out[near] = _segment_search(prism, a[near], b[near])
    return out


def _segment_search(prism: Prism, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    lo, hi = np.zeros(len(a)), np.ones(len(a))
    g = 0.5 * (np.sqrt(5.0) - 1.0)

    def f(s):
        return prism.signed_distance(a + s[:, None] * (b - a))

    c, d = hi - g * (hi - lo), lo + g * (hi - lo)
    fc, fd = f(c), f(d)
    for _ in range(GOLDEN_ITERATIONS):
        left = fc < fd  # the minimum lies in [lo, d]
        hi = np.where(left, d, hi)
        lo = np.where(left, lo, c)
        c_new, d_new = hi - g * (hi - lo), lo + g * (hi - lo)
        # one new point per segment: where left the old c becomes d (its value known) and c is
        # new; elsewhere the old d becomes c and d is new
        f_new = f(np.where(left, c_new, d_new))
        c, d = np.where(left, c_new, d), np.where(left, c, d_new)
        fc, fd = np.where(left, f_new, fd), np.where(left, fc, f_new)
    ends = np.minimum(prism.signed_distance(a), prism.signed_distance(b))
    return np.minimum(np.minimum(fc, fd), ends)


@dataclass(frozen=True)
class Capsule:
    """A segment ``a -> b`` in the frame of pinocchio joint ``joint`` and a radius [m]."""

    joint: int
    a: np.ndarray
    b: np.ndarray
    radius: float


def mesh_points(geom, M: pin.SE3) -> np.ndarray | None:
    """The vertices of a mesh shape's convex hull (MuJoCo collides with the hull) in its
    joint's frame [m], (k, 3); None for a primitive or a mesh without vertices."""
    try:
        V = np.asarray(geom.vertices(), float)
    except (AttributeError, TypeError):
        return None
    if V.ndim != 2 or len(V) < 4:
        return None
    from scipy.spatial import ConvexHull

    V = V[ConvexHull(V).vertices]
    return V @ M.rotation.T + M.translation


def _capsule(geom, joint: int, M: pin.SE3) -> Capsule | None:
    """The capsule containing one collision shape (placed at ``M`` in joint ``joint``)."""
    name = type(geom).__name__
    if name in ("Cylinder", "Capsule"):
        h = float(geom.halfLength)
        ends = np.array([[0, 0, -h], [0, 0, h]])
        r = float(geom.radius)
    elif name == "Sphere":
        ends, r = np.zeros((2, 3)), float(geom.radius)
    elif name == "Box":
        half = np.asarray(geom.halfSide, float)
        k = int(np.argmax(half))
        ends = np.zeros((2, 3))
        ends[:, k] = [-half[k], half[k]]
        r = float(np.linalg.norm(np.delete(half, k)))
    else:  # a mesh: its hull's vertices (mesh_points)
        return None
    R, p = M.rotation, M.translation
    a, b = R @ ends[0] + p, R @ ends[1] + p
    return Capsule(joint, a, b, r)


@dataclass(frozen=True)
class LegShapes:
    """One leg's collision shapes: the foot sphere (``foot_joint``, ``foot_point`` in that
    joint's frame, ``foot_radius``) and the shank capsules."""

    foot_joint: int
    foot_point: np.ndarray
    foot_radius: float
    shank: tuple[Capsule, ...]
    hulls: tuple[tuple[int, np.ndarray], ...] = ()  # (joint, hull vertices (k, 3)) of meshes


def leg_shapes(robot: RobotModel, model: pin.Model) -> list[LegShapes]:
    """Per leg (contract order) its collision shapes (module docstring), from the URDF."""
    if robot.urdf_path is None:
        raise ValueError(f"robot {robot.id!r} has no URDF with collision shapes")
    gm = pin.buildGeomFromUrdf(model, str(robot.urdf_path), pin.GeometryType.COLLISION,
                               package_dirs=[str(p) for p in robot.package_dirs])  # fmt: skip
    out = []
    for leg in robot.legs:
        joints = {model.getJointId(n) for n in leg.joint_names}
        fid = model.getFrameId(leg.foot_frame)
        frame = model.frames[fid]
        shank, hulls = [], []
        for o in gm.geometryObjects:
            if o.parentJoint not in joints or o.parentFrame == fid:
                continue
            c = _capsule(o.geometry, int(o.parentJoint), o.placement)
            if c is not None:
                shank.append(c)
            elif (pts := mesh_points(o.geometry, o.placement)) is not None:
                hulls.append((int(o.parentJoint), pts))
        out.append(
            LegShapes(
                int(frame.parentJoint),
                frame.placement.translation.copy(),
                float(robot.foot_radius),
                tuple(shank),
                tuple(hulls),
            )  # fmt: skip
        )
    return out
