"""Derive the planner's :class:`~robots.model.RobotModel` from a URDF with pinocchio.

Nothing the kinematic model can tell is typed by hand: hip offsets, the nominal stance, the
reach disc and box, the step-height bound, mass, CoM and composite inertia all come from the
URDF loaded with a free-flyer root and a nominal joint configuration.

Method (per leg, base frame B fixed at the origin, i.e. at nominal height above the ground):

1. ``hip_B`` is the translation of the leg's first joint placement; the nominal foot is the
   foot-frame position at ``q_nominal`` lowered by the foot radius (the contact point), and the
   nominal height is the base height that puts it on the ground (z = 0).
2. Workspace at nominal height: a grid (cell ``h`` = leg length / 60) in the plane of the
   nominal foot centre is flood-filled from the nominal configuration; a cell is reachable when
   Gauss-Newton IK within the joint limits, started from a reachable neighbour's solution, puts
   the foot centre on it. The set is the part of the workspace connected to the standing
   posture (what a stepping foot can use), and the result is deterministic (no random draws).
   A leg that is an exact x-z mirror image of an earlier one (checked by FK) reuses its result.
3. ``reach_radius``: the distance from the nominal foot to the nearest unreachable grid point,
   minus one cell (conservative). ``reach_box_B``: the largest-area axis-aligned box centred on
   the nominal foot whose grid points are all reachable. Both are capped at 0.6 leg lengths.
4. Clipping (conservative, by construction): left/right mirror legs take the smaller of their
   two discs and boxes; a foot never crosses the body midline -- the box keeps
   ``y * side >= midline_margin`` (half the hip's lateral offset) and the disc likewise; and
   reach sets of two legs never overlap -- the disc is at most half the distance between two
   nominal feet minus a foot radius, and two overlapping boxes are split at the midpoint of
   their nominal feet along the axis that separates them most.
5. ``dz_max``: continuation along the vertical line through the nominal foot (steps of h / 2)
   gives the reachable height above (``up``) and depth below (``down``) it. The trunk rides at
   nominal height above the contact centre (the mean foot height, thesis §3.2.1), so when one of
   n_l feet is dz higher than the others the trunk rises dz / n_l: that foot needs
   ``up >= dz (1 - 1/n_l)`` and the others ``down >= dz / n_l`` (and the converse for a lower
   foot); hence ``dz_max = min(up, down) * n_l / (n_l - 1)``, the smallest over the legs.
   ``swing_height`` is 20 % of the leg length (sum of the link offsets), at most half ``up``.
6. Mass properties: ``computeTotalMass``, ``centerOfMass`` and ``ccrba`` (the composite
   rotational inertia about the CoM, base axes) at ``q_nominal``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from robots.model import LegGeometry, RobotModel


@dataclass(frozen=True)
class LegSpecKinematic:
    """Which joints and frame of the URDF make one leg.

    Attributes:
        name: contract leg name.
        joint_names: the leg's revolute joints, hip to foot.
        foot_frame: the frame at the foot (sphere) centre.
    """

    name: str
    joint_names: tuple[str, ...]
    foot_frame: str


@dataclass(frozen=True)
class LegChain:
    """A leg's serial chain read from pinocchio, for vectorised forward kinematics.

    Attributes:
        rotations, translations: each joint's placement in its parent joint frame (the first
            one in the base frame), (n, 3, 3) and (n, 3).
        axes: each joint's rotation axis in its own frame, (n, 3).
        foot_rotation, foot_translation: foot frame in the last joint's frame.
        lower, upper: joint limits [rad], (n,).
    """

    rotations: np.ndarray
    translations: np.ndarray
    axes: np.ndarray
    foot_rotation: np.ndarray
    foot_translation: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def fk(self, Q: np.ndarray) -> np.ndarray:
        """Foot-centre positions in B for joint samples ``Q`` (N, n) [m], (N, 3)."""
        return self.fk_jacobian(Q)[0]

    def fk_jacobian(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Foot-centre positions (N, 3) and their Jacobians d p / d q (N, 3, n) in B."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        N, n = Q.shape
        R = np.broadcast_to(np.eye(3), (N, 3, 3))
        t = np.zeros((N, 3))
        origins, axes = np.empty((N, n, 3)), np.empty((N, n, 3))
        for k in range(n):
            t = t + R @ self.translations[k]
            R = R @ self.rotations[k]
            origins[:, k] = t
            axes[:, k] = R @ self.axes[k]
            R = R @ _axis_angle(self.axes[k], Q[:, k])
        p = t + R @ self.foot_translation
        J = np.cross(axes, p[:, None, :] - origins).transpose(0, 2, 1)
        return p, J


def _axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices about unit ``axis`` by each ``angle`` (Rodrigues), (N, 3, 3)."""
    c, s = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) * c + K * s + np.outer(axis, axis) * (1.0 - c)


@cache
def load_pinocchio(urdf_path: str, package_dirs: tuple[str, ...] = ()) -> pin.Model:
    """The URDF as a pinocchio model with a free-flyer root (cached per path)."""
    del package_dirs  # kinematics and inertias only: no meshes are needed
    return pin.buildModelFromUrdf(urdf_path, pin.JointModelFreeFlyer())


def q_vector(model: pin.Model, q_by_name: dict[str, float]) -> np.ndarray:
    """A full configuration: base at the origin, joints from ``q_by_name`` (others neutral)."""
    q = pin.neutral(model)
    for name, value in q_by_name.items():
        jid = model.getJointId(name)
        if jid >= model.njoints:
            raise KeyError(f"joint {name!r} is not in the model")
        q[model.joints[jid].idx_q] = value
    return q


def leg_chain(model: pin.Model, joint_names: Sequence[str], foot_frame: str) -> LegChain:
    """Read one leg's chain (placements, axes, limits, foot frame) from a pinocchio model."""
    data = model.createData()
    ids = [model.getJointId(n) for n in joint_names]
    for prev, jid, name in zip([1, *ids[:-1]], ids, joint_names, strict=True):
        if jid >= model.njoints or model.joints[jid].nq != 1:
            raise ValueError(f"{name!r} is not a 1-dof joint of the model")
        if model.parents[jid] != prev:
            raise ValueError(f"joint {name!r} does not follow the previous leg joint")
    rotations, translations, axes, lower, upper = [], [], [], [], []
    theta = 0.5
    for jid in ids:
        M = model.jointPlacements[jid]
        q = pin.neutral(model)
        q[model.joints[jid].idx_q] = theta
        pin.forwardKinematics(model, data, q)
        R_motion = M.rotation.T @ data.liMi[jid].rotation
        axes.append(pin.log3(R_motion) / theta)
        rotations.append(M.rotation.copy())
        translations.append(M.translation.copy())
        iq = model.joints[jid].idx_q
        lower.append(model.lowerPositionLimit[iq])
        upper.append(model.upperPositionLimit[iq])
    fid = model.getFrameId(foot_frame)
    if fid >= model.nframes:
        raise ValueError(f"frame {foot_frame!r} is not in the model")
    frame = model.frames[fid]
    if frame.parentJoint != ids[-1]:
        raise ValueError(f"frame {foot_frame!r} is not on joint {joint_names[-1]!r}")
    return LegChain(
        np.array(rotations),
        np.array(translations),
        np.array(axes),
        frame.placement.rotation.copy(),
        frame.placement.translation.copy(),
        np.array(lower),
        np.array(upper),
    )


def project(
    chain: LegChain,
    Q: np.ndarray,
    target: np.ndarray,
    components: Sequence[int],
    iterations: int = 10,
    tol: float = 1e-4,
) -> tuple[np.ndarray, np.ndarray]:
    """Move joint samples so the foot's ``components`` equal ``target`` (min-norm Gauss-Newton).

    Args:
        chain: the leg.
        Q: starting joint samples (N, n) [rad].
        target: wanted values of the selected foot coordinates [m], (m,) or per sample (N, m).
        components: indices (0 = x, 1 = y, 2 = z) of the constrained foot coordinates.
        iterations: Gauss-Newton steps (joints clipped to their limits after each).
        tol: accepted residual [m].

    Returns:
        The projected samples and a boolean mask of those within ``tol`` of the target.
    """
    Q = np.clip(np.array(Q, dtype=float), chain.lower, chain.upper)
    comp = list(components)
    for _ in range(iterations):
        p, J = chain.fk_jacobian(Q)
        r = target - p[:, comp]  # (N, m)
        if np.abs(r).max() < 0.01 * tol:
            break
        J = J[:, comp, :]
        JJt = J @ J.transpose(0, 2, 1) + 1e-9 * np.eye(len(comp))
        step = (J.transpose(0, 2, 1) @ np.linalg.solve(JJt, r[:, :, None]))[:, :, 0]
        step = np.clip(step, -0.5, 0.5)
        Q = np.clip(Q + step, chain.lower, chain.upper)
    residual = np.abs(target - chain.fk(Q)[:, comp]).max(axis=1)
    return Q, residual < tol


def sample_joints(chain: LegChain, n: int, rng: np.random.Generator) -> np.ndarray:
    """Uniform joint samples within the limits, (n, dof)."""
    return rng.uniform(chain.lower, chain.upper, size=(n, len(chain.lower)))


@dataclass(frozen=True)
class LegReach:
    """The raw (unclipped) workspace numbers of one leg at nominal height.

    Attributes:
        radius: reach disc radius [m].
        box_lo, box_hi: reach box corners relative to the nominal foot [m], (2,).
        z_up, z_down: reachable height above / depth below the nominal foot centre, at its x-y,
            connected to the nominal configuration [m].
        leg_length: hip-to-foot chain length (sum of the link offsets) [m].
        cell: grid spacing [m].
        reached_xy: foot x-y points verified reachable at nominal height (cell centres), (M, 2).
        reached_q: the joint solutions for them, (M, dof).
    """

    radius: float
    box_lo: np.ndarray
    box_hi: np.ndarray
    z_up: float
    z_down: float
    leg_length: float
    cell: float
    reached_xy: np.ndarray
    reached_q: np.ndarray


def chain_length(chain: LegChain) -> float:
    """Sum of the joint-to-joint and joint-to-foot offsets from the first joint [m]."""
    offsets = [*chain.translations[1:], chain.foot_translation]
    return float(sum(np.linalg.norm(t) for t in offsets))


def reach_ball(chain: LegChain, q_nominal: np.ndarray, samples: int = 20000):
    """A ball of foot-centre positions the leg reaches: (centre in B [m] (3,), radius [m]).

    With the second joint's pivot offset from the first joint along the second joint's axis
    (an abduction hip: LittleDog, go2), ``|p - hip|^2 = offset^2 + |v|^2`` with ``v`` the foot
    from the pivot in the leg plane, so the ball about the first joint with the largest
    sampled distance is the leg's exact length bound. Otherwise (a yaw coxa: the hexapod) the
    pivot swings with the first joint towards the foot, so the ball about the nominal pivot
    with the largest sampled pivot-to-foot distance (first joint held) lies inside the
    workspace (conservative; about the coxa it was not: a target 0.207 m from the coxa of the
    hexapod's 0.21 m left the IK 4 cm short). Seeded uniform joint samples within the limits
    (a slight under-estimate)."""
    q_nominal = np.asarray(q_nominal, dtype=float)
    R0 = chain.rotations[0] @ _axis_angle(chain.axes[0], q_nominal[:1])[0]
    pivot = chain.translations[0] + R0 @ chain.translations[1]
    axis2 = R0 @ chain.rotations[1] @ chain.axes[1]
    offset = pivot - chain.translations[0]
    rng = np.random.default_rng(0)
    Q = sample_joints(chain, samples, rng)
    along = abs(float(offset @ axis2))
    if along >= 0.9 * float(np.linalg.norm(offset)):
        return chain.translations[0].copy(), float(
            np.max(np.linalg.norm(chain.fk(Q) - chain.translations[0], axis=1))
        )
    Q[:, 0] = q_nominal[0]
    return pivot, float(np.max(np.linalg.norm(chain.fk(Q) - pivot, axis=1)))


def leg_reach(chain: LegChain, q_nominal: np.ndarray, window: float = 0.6) -> LegReach:
    """The leg's workspace at nominal height around the nominal foot (module doc, steps 2-5).

    A grid of cell ``h`` = leg length / 60, centred on the nominal foot, is flood-filled from
    the nominal configuration: a cell is reached when IK (Gauss-Newton within the joint limits),
    started from a reached neighbour's solution, puts the foot on its centre at nominal height.
    The set is therefore the part of the workspace connected to the nominal posture, and it is
    deterministic. Cells beyond ``window`` x leg length from the nominal foot count as
    unreachable (caps the box).
    """
    q_nominal = np.asarray(q_nominal, dtype=float)
    p0 = chain.fk(q_nominal[None])[0]
    length = chain_length(chain)
    h = length / 60.0
    W = int(np.ceil(window * length / h))
    n = 2 * W + 1
    reached = np.zeros((n, n), dtype=bool)
    qs = np.zeros((n, n, q_nominal.size))
    reached[W, W], qs[W, W] = True, q_nominal
    frontier = [(W, W)]
    steps = ((1, 0), (-1, 0), (0, 1), (0, -1))
    while frontier:
        cand: dict[tuple[int, int], tuple[int, int]] = {}
        for i, j in frontier:
            for di, dj in steps:
                c = (i + di, j + dj)
                if 0 <= c[0] < n and 0 <= c[1] < n and not reached[c] and c not in cand:
                    cand[c] = (i, j)
        if not cand:
            break
        cells = np.array(list(cand))
        starts = np.array([qs[src] for src in cand.values()])
        xy = p0[:2] + (cells - W) * h
        targets = np.column_stack([xy, np.full(len(cells), p0[2])])
        q_sol, ok = project(chain, starts, targets, [0, 1, 2])
        frontier = [tuple(c) for c in cells[ok]]
        for (i, j), q in zip(frontier, q_sol[ok], strict=True):
            reached[i, j], qs[i, j] = True, q

    # Disc: all cell centres nearer than the nearest unreached one are reached; one cell less.
    ii, jj = np.nonzero(~reached)
    d_free = np.hypot(ii - W, jj - W).min() * h if ii.size else (W + 1) * h
    radius = max(float(d_free) - h, 0.0)
    # Box: the largest box centred on the nominal foot whose grid points are all reached.
    a, b = _centred_box(reached, W, W)
    half = np.array([a, b]) * h

    # Vertical range through the nominal foot, by continuation in steps of h / 2.
    z_range = []
    for sign in (1.0, -1.0):
        q, dz = q_nominal[None].copy(), 0.0
        while dz < length:
            target = np.array([[p0[0], p0[1], p0[2] + sign * (dz + h / 2)]])
            q_new, ok = project(chain, q, target, [0, 1, 2])
            if not ok[0]:
                break
            q, dz = q_new, dz + h / 2
        z_range.append(dz)
    ri, rj = np.nonzero(reached)
    reached_xy = p0[:2] + np.column_stack([ri - W, rj - W]) * h
    return LegReach(radius, -half, half, z_range[0], z_range[1], length, h, reached_xy,
                    qs[ri, rj])  # fmt: skip


def _centred_box(mask: np.ndarray, i0: int, j0: int) -> tuple[int, int]:
    """Half-sizes (a, b), in cells, of the largest-area all-True box centred on (i0, j0).

    The box is rows i0-a..i0+a by columns j0-b..j0+b. Each row's run of True cells through j0
    gives the widest b that row allows; a box of half-height a takes the smallest over its rows.
    """
    n_i, n_j = mask.shape
    half = np.full(n_i, -1)
    for i in range(n_i):
        if mask[i, j0]:
            lo = j0
            while lo > 0 and mask[i, lo - 1]:
                lo -= 1
            hi = j0
            while hi < n_j - 1 and mask[i, hi + 1]:
                hi += 1
            half[i] = min(j0 - lo, hi - j0)
    best_area, best = 0, (0, 0)
    b = half[i0]
    a = 0
    while i0 - a >= 0 and i0 + a < n_i and b >= 0:
        b = min(b, half[i0 - a], half[i0 + a])
        if b < 0:
            break
        area = (2 * a + 1) * (2 * b + 1)
        if area > best_area:
            best_area, best = area, (a, int(b))
        a += 1
    return best


def _is_mirror(a: LegChain, qa: np.ndarray, b: LegChain, qb: np.ndarray) -> bool:
    """Is leg ``b`` leg ``a`` mirrored in the x-z plane (y -> -y), nominal posture included?

    True when some per-joint sign map s (q_b = s q_a) maps a's limits onto b's and its foot
    positions onto the mirror images of a's, checked on random configurations.
    """
    if len(a.axes) != len(b.axes):
        return False
    flip = np.array([1.0, -1.0, 1.0])
    rng = np.random.default_rng(0)
    Q = rng.uniform(a.lower, a.upper, size=(16, len(a.axes)))
    pa = a.fk(np.vstack([qa[None], Q])) * flip
    for bits in range(2 ** len(a.axes)):
        s = np.array([-1.0 if bits >> k & 1 else 1.0 for k in range(len(a.axes))])
        lo, hi = np.minimum(s * a.lower, s * a.upper), np.maximum(s * a.lower, s * a.upper)
        if not (np.allclose(lo, b.lower) and np.allclose(hi, b.upper)):
            continue
        if not np.allclose(qb, s * qa, atol=1e-9):
            continue
        if np.allclose(b.fk(np.vstack([qa[None], Q]) * s), pa, atol=1e-9):
            return True
    return False


def _symmetrise(reaches: list[LegReach], hips: list[np.ndarray], feet: np.ndarray) -> None:
    """Left/right mirror legs get the same (the more conservative) disc and box, in place."""
    flip = np.array([1.0, -1.0, 1.0])
    for i in range(len(hips)):
        for k in range(len(hips)):
            if hips[i][1] > 0 > hips[k][1] and np.allclose(hips[i] * flip, hips[k], atol=1e-6):
                if not np.allclose(feet[i] * flip, feet[k], atol=1e-6):
                    continue
                ri, rk = reaches[i], reaches[k]
                # Mirror leg k's box into leg i's side (y -> -y swaps its lo and hi).
                lo = np.maximum(ri.box_lo, np.array([rk.box_lo[0], -rk.box_hi[1]]))
                hi = np.minimum(ri.box_hi, np.array([rk.box_hi[0], -rk.box_lo[1]]))
                radius = min(ri.radius, rk.radius)
                reaches[i] = replace(ri, radius=radius, box_lo=lo, box_hi=hi)
                reaches[k] = replace(
                    rk,
                    radius=radius,
                    box_lo=np.array([lo[0], -hi[1]]),
                    box_hi=np.array([hi[0], -lo[1]]),
                )


def derive_robot_model(
    *,
    robot_id: str,
    title: str,
    urdf_path: Path,
    legs: Sequence[LegSpecKinematic],
    q_nominal: dict[str, float],
    foot_radius: float,
    package_dirs: tuple[Path, ...] = (),
    provenance: str = "",
) -> RobotModel:
    """Build a :class:`RobotModel` from a URDF (see the module docstring for the method).

    Args:
        robot_id, title, provenance: copied into the model.
        urdf_path: the robot's URDF.
        legs: the legs in contract order.
        q_nominal: the standing joint positions [rad] by joint name.
        foot_radius: spherical foot radius [m].
        package_dirs: directories for ``package://`` URIs (kept on the model).
    """
    model = load_pinocchio(str(urdf_path), tuple(str(p) for p in package_dirs))
    data = model.createData()
    q = q_vector(model, q_nominal)

    chains = [leg_chain(model, leg.joint_names, leg.foot_frame) for leg in legs]
    qn = [
        np.array([q[model.joints[model.getJointId(n)].idx_q] for n in leg.joint_names])
        for leg in legs
    ]
    centres = np.array([c.fk(qi[None])[0] for c, qi in zip(chains, qn, strict=True)])
    z = centres[:, 2]
    if np.ptp(z) > 1e-3:
        raise ValueError(f"{robot_id}: nominal feet are not level (z = {np.round(z, 4)})")
    nominal_height = float(-z.mean() + foot_radius)
    nominal_feet = centres.copy()
    nominal_feet[:, 2] = -nominal_height

    reaches: list[LegReach] = []
    for k, (c, qi) in enumerate(zip(chains, qn, strict=True)):
        twin = next((i for i in range(k) if _is_mirror(chains[i], qn[i], c, qi)), None)
        if twin is None:
            reaches.append(leg_reach(c, qi))
        else:  # the same leg mirrored in the x-z plane: mirror its numbers
            r = reaches[twin]
            reaches.append(
                replace(
                    r,
                    box_lo=np.array([r.box_lo[0], -r.box_hi[1]]),
                    box_hi=np.array([r.box_hi[0], -r.box_lo[1]]),
                    reached_xy=r.reached_xy * [1.0, -1.0],
                )
            )
    hips = [c.translations[0].copy() for c in chains]
    sides = [1 if h[1] > 0 else -1 for h in hips]
    for leg, h in zip(legs, hips, strict=True):
        if abs(h[1]) < 1e-9:
            raise ValueError(f"{robot_id}: leg {leg.name} sits on the midline (hip y = 0)")

    _symmetrise(reaches, hips, nominal_feet)
    radii, boxes = [], []
    for i, r in enumerate(reaches):
        margin = 0.5 * abs(hips[i][1])
        lateral = sides[i] * nominal_feet[i, 1] - margin
        radius = min(r.radius, lateral)
        lo, hi = r.box_lo.copy(), r.box_hi.copy()
        if sides[i] > 0:
            lo[1] = max(lo[1], margin - nominal_feet[i, 1])
        else:
            hi[1] = min(hi[1], -margin - nominal_feet[i, 1])
        radii.append(radius)
        boxes.append([lo, hi])
    n = len(legs)
    for i in range(n):
        for k in range(i + 1, n):
            d = nominal_feet[k, :2] - nominal_feet[i, :2]
            half = float(np.linalg.norm(d)) / 2 - foot_radius
            radii[i], radii[k] = min(radii[i], half), min(radii[k], half)
            a_i = (nominal_feet[i, :2] + boxes[i][0], nominal_feet[i, :2] + boxes[i][1])
            a_k = (nominal_feet[k, :2] + boxes[k][0], nominal_feet[k, :2] + boxes[k][1])
            if np.all(a_i[0] < a_k[1]) and np.all(a_k[0] < a_i[1]):
                ax = int(np.argmax(np.abs(d)))
                mid = (nominal_feet[i, ax] + nominal_feet[k, ax]) / 2
                lo_leg, hi_leg = (i, k) if d[ax] > 0 else (k, i)
                boxes[lo_leg][1][ax] = min(
                    boxes[lo_leg][1][ax], mid - foot_radius - nominal_feet[lo_leg, ax]
                )
                boxes[hi_leg][0][ax] = max(
                    boxes[hi_leg][0][ax], mid + foot_radius - nominal_feet[hi_leg, ax]
                )

    balls = [reach_ball(c, qi) for c, qi in zip(chains, qn, strict=True)]
    geoms = []
    for i, leg in enumerate(legs):
        geoms.append(
            LegGeometry(
                name=leg.name,
                hip_B=hips[i],
                nominal_foot_B=nominal_feet[i],
                reach_radius=float(max(radii[i], 0.0)),
                reach_box_B=(boxes[i][0], boxes[i][1]),
                side=sides[i],
                joint_names=tuple(leg.joint_names),
                foot_frame=leg.foot_frame,
                max_reach=balls[i][1],
                reach_centre_B=balls[i][0],
            )
        )

    n_l = len(reaches)
    dz_max = min(min(r.z_up, r.z_down) for r in reaches) * n_l / (n_l - 1)
    swing = min(min(0.2 * r.leg_length, 0.5 * r.z_up) for r in reaches)

    mass = float(pin.computeTotalMass(model))
    com = pin.centerOfMass(model, data, q).copy()
    pin.ccrba(model, data, q, np.zeros(model.nv))
    inertia = np.array(data.Ig.inertia, dtype=float).copy()

    return RobotModel(
        id=robot_id,
        title=title,
        legs=tuple(geoms),
        mass=mass,
        inertia_B=inertia,
        com_B=com,
        nominal_height=nominal_height,
        dz_max=float(max(dz_max, 0.0)),
        swing_height=float(swing),
        foot_radius=float(foot_radius),
        urdf_path=Path(urdf_path),
        package_dirs=tuple(package_dirs),
        q_nominal=dict(q_nominal),
        provenance=provenance,
    )
