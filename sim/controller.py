"""The tracking controller: joint targets by inverse kinematics, stance forces feed-forward.

Law, per leg joint (MuJoCo position actuators, PD integrated implicitly by MuJoCo)::

    tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff
    tau_ff = h_leg(q, qd) - J_foot^T (f_plan + f_corr)     (the force term in stance only)
             + M_ll qdd_ref                               (swinging legs only)

* ``h_leg`` -- the leg rows of MuJoCo's bias force (gravity and Coriolis of the whole tree,
  ``qfrc_bias``): the torque that holds the leg itself, swinging or standing.

* ``q_ref`` -- inverse kinematics (pinocchio, damped least squares on each leg's foot frame,
  warm-started from the previous sample) of the reference: trunk level at the cycle yaw,
  placed so that the whole robot's CoM (legs at the IK joints) is the planned CoM, and each
  foot on its reference point (stance foothold or swing trajectory, :mod:`sim.reference`).
  Being a function of the plan alone, it is computed once for the whole plan at
  :data:`IK_RATE` and interpolated.
* ``qd_ref`` -- its time derivative (finite differences of the IK samples).
* ``M_ll qdd_ref`` -- a swinging leg's inertial feed-forward: the leg block of MuJoCo's mass
  matrix times the reference joint accelerations (second differences of the IK samples), the
  trunk's acceleration left out (``CheckSettings.swing_inertia``, on; docs/check.md, "Swing
  tracking").
* ``f_plan`` -- the plan's contact force on each stance foot (ground on foot, world axes).
* stance feet roll: a foot sphere on the ground turns with the lower leg, so its centre moves
  by ``r (dphi x n)`` (rolling without slip); the reference moves it too (computed along the
  IK samples from the foot frames' rotation), instead of pinning the centre and so pushing
  the trunk ahead by ``r dphi`` (~8 mm on a 12 cm LittleDog stride) every stance;
* the CoM velocity is the whole robot's (MuJoCo ``subtree_linvel``), not the trunk origin's:
  a fast swing moves the trunk against the legs;
* ``f_corr`` -- a CoM-error correction ``base_kp (c_ref - c) + base_kd (v_ref - v)`` shared
  equally by the stance feet (gains in :mod:`sim.gains`); the joint PD holds the trunk
  orientation.
* foot placement -- while at most two feet support the robot (a trot: the CoM is an
  inverted pendulum about the support diagonal, time constant ``sqrt(h/g)`` ~ 0.12 s for
  LittleDog, so an error grows ~27x over a 0.4 s swing), each swinging foot is moved towards
  its planned foothold plus the capture-point error ``(c - c_ref) + (v - v_ref) / omega``
  (capped, :class:`sim.gains.Gains`; shortened so the touch-down stays on its region),
  blended in with the swing's horizontal progress; after touch-down a foot's offset moves
  from that correction to where the foot actually landed (time constant
  :data:`LANDING_BLEND_S`), so a landing error does not become a lasting trunk error. Joint
  offsets ``J^+ dx``.
* trunk attitude -- level at the planned yaw, as the plan has it (``CheckSettings.
  trunk_attitude = "level"``, the default since 2026-12-24); ``"full"`` tilts it onto the
  plane of the feet (:func:`terrain_attitude`) and turns it against the swing legs' angular
  momentum (:func:`trunk_attitude`), which helped while the leg IK stalled short of targets
  out of reach and now costs LittleDog's walks (docs/check.md, "Trunk attitude").
* early touch-down (``CheckSettings.early_touch = "hold"``; the default ``"drive"`` does
  nothing) -- a swinging foot that touches the terrain in the second half of its swing
  (:data:`EARLY_TOUCH_BLEND`) is not driven on into it: where the leg's joint target
  would put the foot below the point where it touches (at the measured trunk pose), the
  target is raised to that point. Without it the servo kept extending the leg along the
  rest of its swing, threw the trunk up and the other feet off the ground, and they landed
  again centimetres off their footholds (``CheckSettings.early_touch``; docs/check.md,
  "Early touch-downs");
* touch-down -- a planned stance foot that has not touched yet aims half a foot radius below
  its foothold (:data:`TOUCHDOWN_DEPTH_R`), so a foot lagging its swing still lands in a
  one-knot stance;
* the commanded force of each stance foot is projected into 80 % of its friction cone with
  a small positive normal part (``Gains.f_min``), so a correction never asks the ground to
  pull or to hold more tangential force than it can;
* ``J_foot`` -- MuJoCo's translational Jacobian of the foot site, the leg's joint columns, at
  the measured state.

**Stance law** (``CheckSettings.stance_control``). ``"jt"``: the force term above,
``f_plan + f_corr`` projected into each cone. ``"qp"``: those forces are the reference of the
stance QP (:mod:`sim.stance_qp`: the feasible forces nearest their wrench about the measured
CoM, inside the friction polygons of the regions' μ, within the joints' effort limits), and a
foot that has just touched down takes its load over :data:`LOAD_RAMP_S` (its normal force
capped on a ramp; the other feet take up the rest of the wrench). (Treating a swing foot that
touches the ground early as landed was measured and not kept: docs/check.md, "The stance QP".)

MuJoCo's actuator takes one input; the feed-forward rides on it:
``ctrl = q_ref + (kd qd_ref + tau_ff) / kp`` (``forcerange`` clips the sum to the joint's
effort limit). One set of gains per robot (:func:`sim.gains.gains_for`).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv

from robots.frames import rot_z
from robots.ik import LegIK
from robots.model import RobotModel
from sim.gains import Gains
from sim.reference import MotionReference
from sim.scene import Scene
from sim.stance_qp import contact_map, moment_lever, solve_stance

#: stance force laws: "qp" the stance QP (sim/stance_qp.py), "jt" the projected
#: least-squares distribution of the PD wrench on top of the planned forces
STANCE_MODES = ("qp", "jt")
IK_RATE = 100.0  # [Hz] reference IK samples over the plan (interpolated to the ticks)
GRAVITY = 9.81  # [m/s^2]
_EYE6_DAMP = 1e-6 * np.eye(6)  # damping of the wrench distribution (drops unreachable moments)
_EYE3_DAMP = 1e-6 * np.eye(3)
CONE_SAFETY = 0.8  # commanded stance forces stay inside 80 % of the friction cone
TILT_LEAK_S = 0.2  # [s] time constant with which the trunk-attitude reference returns level
TERRAIN_TILT_S = 0.2  # [s] low-pass time constant of the trunk's terrain-following tilt
#: a planned stance foot not yet on the ground aims this many foot radii below its foothold
#: (along the normal) until it touches, so a foot lagging its swing by a few mm still lands
#: in a one-knot stance (docs/check.md, "Measured choices")
TOUCHDOWN_DEPTH_R = 0.5
#: [s] after touch-down a stance leg's offset moves from the correction it landed with to its
#: actual landing error with this time constant, so the joint PD brings the trunk back to its
#: planned pose relative to where the feet really are instead of keeping a landing error as a
#: trunk error (docs/check.md, "Measured choices")
LANDING_BLEND_S = 0.3
#: [s] with the stance QP, a foot that has just touched down takes its load over this time (its
#: normal force capped at a ramp from 0 to the robot's weight), so a landing does not throw the
#: trunk up and the other feet off the ground (docs/check.md, "The stance QP")
LOAD_RAMP_S = 0.02
#: what a swinging foot that touches the terrain early does (CheckSettings.early_touch)
EARLY_TOUCH_MODES = ("hold", "drive")
#: ... once its swing is this far along horizontally (swing_blend): the touch-down half. A
#: foot still on the ground as its swing starts (a late touch-down's target below it) is
#: lifted as planned; held there it was raised by up to 2 cm at lift-off (go2, ZMP motion)
EARLY_TOUCH_BLEND = 0.5
#: how a swinging foot follows its reference (CheckSettings.swing_tracking)
SWING_TRACKING_MODES = ("trunk", "height", "world")


@dataclass
class ControlTable:
    """The reference sampled at the controller's ticks (all of it a function of the plan).

    Attributes:
        t: tick times [s], (N,), uniformly spaced.
        q, qd: joint targets [rad] and rates [rad/s], (N, n_joints), MuJoCo's joint order.
        stance: leg in planned stance, (N, L).
        force: planned ground force on each foot [N], (N, L, 3) (zero in swing).
        com, com_vel: planned CoM [m] and its velocity [m/s], (N, 3).
        base, yaw: planned trunk origin [m] (N, 3) and yaw [rad] (N,).
        feet: reference foot-sphere centres [m], (N, L, 3).
        ground: local terrain height, mean of the planned stance contact points [m], (N,).
        normal, mu: contact normal (N, L, 3) and friction coefficient (N, L) of each foot's
            current (or last) stance.
        blend: horizontal swing progress per leg (:func:`sim.reference.swing_blend`; 1 in
            stance), (N, L).
        tilt, tilt_rate: trunk attitude reference on top of the level trunk at ``yaw``
            (rotation vector, world [rad], and its rate [rad/s]), (N, 3):
            :func:`trunk_attitude`.
        ik_error: largest foot error of the IK at the IK samples [m].
        land_xy, land_region: per tick and swinging leg, the planned touch-down point (x-y)
            [m] (N, L, 2) and the index of its region (N, L) (-1 in stance / unknown).
        regions: the scenario's regions as ``(A_xy, b_xy)`` half-planes (``A p <= b``).
        qdd: joint target accelerations [rad/s^2], (N, n_joints): central second differences
            of the IK samples (the swing legs' inertial feed-forward).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    stance: np.ndarray
    force: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    base: np.ndarray
    yaw: np.ndarray
    feet: np.ndarray
    ground: np.ndarray
    normal: np.ndarray
    mu: np.ndarray
    blend: np.ndarray
    ik_error: float
    tilt: np.ndarray | None = None
    tilt_rate: np.ndarray | None = None
    land_xy: np.ndarray | None = None
    land_region: np.ndarray | None = None
    regions: list | None = None
    qdd: np.ndarray | None = None

    def index(self, t: float) -> int:
        """The tick at or just before ``t``."""
        k = int(np.floor((t - self.t[0]) / (self.t[1] - self.t[0]) + 1e-9))
        return min(max(k, 0), len(self.t) - 1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` of two 3-vectors (np.cross costs ~40 us a call; this was 12 % of a check)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def control_table(
    ref: MotionReference,
    ik: LegIK,
    t_ticks: np.ndarray,
    ik_rate: float = IK_RATE,
    rolling: bool = True,
    attitude: bool = False,
    terrain: bool = False,
) -> ControlTable:
    """Sample the reference at ``t_ticks``; IK at ``ik_rate`` Hz over the plan, interpolated.

    ``rolling``: stance feet roll on their spheres (module docstring). ``attitude``: the
    trunk turns against the legs' angular momentum (:func:`trunk_attitude`; off by default,
    docs/check.md, "Trunk attitude"). ``terrain``: the trunk follows the plane of the feet
    (:func:`terrain_attitude`).
    """
    L = len(ref.legs)
    n_ik = int(np.ceil((ref.t_end - ref.t_start) * ik_rate)) + 1
    t_ik = ref.t_start + np.arange(n_ik) / ik_rate
    smp = ref.sample(t_ik)  # the reference on the IK grid (vectorised)
    stance, blend, normal, mu = smp.stance, smp.blend, smp.normal, smp.mu
    force, feet, com, com_vel = smp.force, smp.feet, smp.com, smp.com_vel
    yaw, ground, land_xy, land_region = smp.yaw, smp.ground, smp.land_xy, smp.land_region
    base = np.zeros((n_ik, 3))
    Q, errs = [], []
    roll, roll_lift = np.zeros((L, 3)), np.zeros((L, 3))  # rolled sphere-centre shift [m]
    R_prev: list[np.ndarray | None] = [None] * L
    q_full: list[np.ndarray] = []
    for i in range(n_ik):
        # the trunk where the whole robot's CoM (legs at the last IK joints) is the planned one
        base[i] = com[i] - rot_z(yaw[i]) @ ik.com_B()
        if rolling:
            for l in range(L):
                if stance[i, l]:
                    if i > 0 and not stance[i - 1, l]:
                        roll[l] = 0.0  # touch-down: the sphere centre is the planned one
                    feet[i, l] += roll[l]
                else:
                    if i > 0 and stance[i - 1, l]:
                        roll_lift[l] = roll[l]
                    feet[i, l] += (1.0 - blend[i, l]) * roll_lift[l]
        q, e = ik.solve((feet[i] - base[i]) @ rot_z(yaw[i]))
        Q.append(q)
        errs.append(e)
        q_full.append(ik.q.copy())
        if rolling:
            # a stance foot rolls on its sphere without slipping: its centre moves by
            # r (dphi x n) as the foot body turns by dphi (world) -- the sphere centre is not a
            # fixed point, and holding it fixed would push the trunk by r dphi every stance
            R_feet = [rot_z(yaw[i]) @ Rb for Rb in ik.foot_rotations_B()]
            for l in range(L):
                if stance[i, l] and R_prev[l] is not None:
                    dphi = pin.log3(R_feet[l] @ R_prev[l].T)
                    roll[l] += ref.robot.foot_radius * _cross(dphi, normal[i, l])
                R_prev[l] = R_feet[l]
    phi, omega = np.zeros((n_ik, 3)), np.zeros((n_ik, 3))
    if attitude:
        # the trunk turns against the legs' angular momentum (module docstring)
        phi, omega = trunk_attitude(ik, q_full, yaw, ik_rate)
    if terrain:
        # ... on top of the plane of its feet (terrain_attitude)
        phi_t, omega_t = terrain_attitude(feet, ik_rate)
        for i in range(n_ik):
            phi[i] = pin.log3(pin.exp3(phi[i]) @ pin.exp3(phi_t[i]))
        omega = omega + omega_t
    if attitude or terrain:
        # second IK pass with the trunk at that attitude
        Q, errs = [], []
        for i in range(n_ik):
            R = pin.exp3(phi[i]) @ rot_z(yaw[i])
            base[i] = com[i] - R @ ik.com_B()
            q, e = ik.solve((feet[i] - base[i]) @ R)
            Q.append(q)
            errs.append(e)
    Q = np.array(Q)
    Qd = np.zeros_like(Q)
    Qd[:-1] = np.diff(Q, axis=0) * ik_rate
    Qdd = np.zeros_like(Q)
    Qdd[1:-1] = (Q[2:] - 2.0 * Q[1:-1] + Q[:-2]) * ik_rate**2

    # to the ticks: before the plan its first instant, after it its last
    tc = np.clip(t_ticks, ref.t_start, ref.t_end)
    pos = (tc - ref.t_start) * ik_rate
    i0 = np.clip(np.floor(pos + 1e-9).astype(int), 0, n_ik - 1)
    i1 = np.minimum(i0 + 1, n_ik - 1)
    w = np.clip(pos - i0, 0.0, 1.0)

    def lerp(a: np.ndarray) -> np.ndarray:
        ww = w.reshape((-1,) + (1,) * (a.ndim - 1))
        return (1 - ww) * a[i0] + ww * a[i1]

    qd = Qd[i0]
    qd[(t_ticks < ref.t_start) | (t_ticks > ref.t_end)] = 0.0
    # a stance flag flips at a knot, which lies on the IK grid: take the sample at or before
    st = stance[np.clip(np.round(pos).astype(int), 0, n_ik - 1)]
    fo = lerp(force) * st[:, :, None]
    return ControlTable(t_ticks, lerp(Q), qd, st, fo, lerp(com), lerp(com_vel), lerp(base),
                        lerp(yaw), lerp(feet), lerp(ground), normal[i0], mu[i0],
                        np.where(st, 1.0, lerp(blend)),
                        float(max(errs)), lerp(phi), lerp(omega),
                        land_xy[i0], land_region[i0],
                        [(r.A_xy, r.b_xy) for r in ref.regions], lerp(Qdd))  # fmt: skip


def terrain_attitude(
    feet: np.ndarray, rate: float, tau: float = TERRAIN_TILT_S
) -> tuple[np.ndarray, np.ndarray]:
    """Trunk roll and pitch that follow the plane of the feet [rad], world rotation vectors.

    Per IK sample, the least-squares plane ``z = a x + b y + c`` through the reference foot
    centres (stance and swing targets alike), its slopes low-passed with time constant
    ``tau`` [s]; the rotation takes the world z axis onto the plane's normal. A level trunk
    over feet at different heights stretches the lower legs and folds the upper ones (the hind
    legs beyond reach while the front feet stand on a block, docs/check.md, "Measured
    choices"). Returns (phi, omega) per sample.
    """
    n = len(feet)
    ab = np.zeros((n, 2))
    for i in range(n):
        A = np.column_stack([feet[i, :, 0], feet[i, :, 1], np.ones(len(feet[i]))])
        coef, *_ = np.linalg.lstsq(A, feet[i, :, 2], rcond=None)
        ab[i] = coef[:2]
    alpha = 1.0 / (1.0 + tau * rate)
    for i in range(1, n):
        ab[i] = ab[i - 1] + alpha * (ab[i] - ab[i - 1])
    phi = np.zeros((n, 3))
    for i in range(n):
        nrm = np.array([-ab[i, 0], -ab[i, 1], 1.0])
        nrm /= np.linalg.norm(nrm)
        axis = np.array([-nrm[1], nrm[0], 0.0])  # z x n
        s = np.linalg.norm(axis)
        if s > 1e-12:
            phi[i] = axis / s * np.arctan2(s, nrm[2])
    omega = np.zeros((n, 3))
    omega[:-1] = np.diff(phi, axis=0) * rate
    return phi, omega


def trunk_attitude(
    ik: LegIK, q_full: list[np.ndarray], yaw: np.ndarray, rate: float
) -> tuple[np.ndarray, np.ndarray]:
    """Trunk attitude that keeps the whole robot's centroidal angular momentum at zero [rad].

    Stage 2 plans the centroidal dynamics of the whole robot with ``k_G`` ~ 0 (c_k = 1000)
    and the CoM trajectory that goes with it. The swinging legs carry angular momentum about
    the CoM, ``k_legs = sum m_i (r_i - c) x v_i`` (pinocchio's centroidal momentum of the
    reference joints, trunk fixed); with the trunk held level the robot as a whole would have
    ``k_legs``, which no stance force of a two-foot support can supply about its support
    line -- the robot then tips about the diagonal, one way for one pair and the other way
    for the other, growing with the stride. So the trunk turns against the legs:
    ``omega = -I_G^-1 k_legs`` (composite inertia at the nominal stance), integrated to an
    attitude ``phi`` that leaks back to level with :data:`TILT_LEAK_S` (all feet down, the
    stance legs level it). Returns (phi, omega) per IK sample, world axes.
    """
    m, d = ik.model, ik.data
    I_inv = np.linalg.inv(np.asarray(ik.robot.inertia_B, dtype=float))
    n = len(q_full)
    phi, omega = np.zeros((n, 3)), np.zeros((n, 3))
    for i in range(n - 1):
        v = pin.difference(m, q_full[i], q_full[i + 1]) * rate
        k_B = np.array(pin.computeCentroidalMomentum(m, d, q_full[i], v).angular)
        omega[i] = rot_z(yaw[i]) @ (-I_inv @ k_B)
        phi[i + 1] = phi[i] + (omega[i] - phi[i] / TILT_LEAK_S) / rate
    return phi, omega


def _in_cones(F: np.ndarray, N: np.ndarray, mu: np.ndarray, f_min: float) -> np.ndarray:
    """Each leg's force ``F[l]`` projected into its friction cone (``CONE_SAFETY * mu``) with
    normal part ``>= f_min`` [N]: a commanded force the ground cannot give would lift or slide
    the foot. Forces (L, 3), normals (L, 3), mu (L,)."""
    fn = np.einsum("ij,ij->i", F, N)
    ft = F - fn[:, None] * N
    fn = np.maximum(fn, f_min)
    cap = CONE_SAFETY * mu * fn
    nt = np.sqrt(np.einsum("ij,ij->i", ft, ft))
    scale = np.where(nt > cap, cap / np.maximum(nt, 1e-300), 1.0)
    return fn[:, None] * N + ft * scale[:, None]


def _exp3_many(phi: np.ndarray) -> np.ndarray:
    """Rotation matrices of rotation vectors ``phi`` (N, 3) (Rodrigues), (N, 3, 3)."""
    th = np.linalg.norm(phi, axis=1)
    small = th < 1e-12
    u = phi / np.where(small, 1.0, th)[:, None]
    K = np.zeros((len(phi), 3, 3))
    K[:, 0, 1], K[:, 0, 2] = -u[:, 2], u[:, 1]
    K[:, 1, 0], K[:, 1, 2] = u[:, 2], -u[:, 0]
    K[:, 2, 0], K[:, 2, 1] = -u[:, 1], u[:, 0]
    s, c = np.sin(th)[:, None, None], np.cos(th)[:, None, None]
    R = np.eye(3) + s * K + (1.0 - c) * (K @ K)
    R[small] = np.eye(3)
    return R


class TrackingController:
    """The control law of the module docstring, for one scene and one control table."""

    def __init__(
        self,
        scene: Scene,
        table: ControlTable,
        robot: RobotModel,
        gains: Gains,
        stance: str = "qp",
        log: bool = False,
        early_touch: str = "drive",
        swing_inertia: bool = True,
        swing_tracking: str = "trunk",
    ) -> None:
        if stance not in STANCE_MODES:
            raise ValueError(f"stance must be one of {STANCE_MODES}, got {stance!r}")
        if early_touch not in EARLY_TOUCH_MODES:
            raise ValueError(f"early_touch must be one of {EARLY_TOUCH_MODES}, got {early_touch!r}")
        if swing_tracking not in SWING_TRACKING_MODES:
            raise ValueError(
                f"swing_tracking must be one of {SWING_TRACKING_MODES}, got {swing_tracking!r}"
            )
        self.scene, self.table, self.gains = scene, table, gains
        self.stance_mode = stance
        #: per tick (t index, loaded legs, commanded forces (n, 3), normals, mus, QP status)
        self.log: list[tuple] | None = [] if log else None
        self.qp_status: dict[str, int] = {}
        m = scene.model
        self._tau_max = np.abs(m.actuator_forcerange[scene.actuators, 1]).astype(float)
        self._load_start = np.full(len(robot.legs), -(10**9))  # tick the foot's load began
        self._was_loaded = np.ones(len(robot.legs), dtype=bool)  # the robot starts standing
        self._weight = robot.mass * GRAVITY
        self.load_ramp_s = LOAD_RAMP_S
        self._jac = np.zeros((3, scene.model.nv))
        per_leg = [len(leg.joint_names) for leg in robot.legs]
        starts = np.cumsum([0, *per_leg])
        self.leg_cols = [np.arange(starts[i], starts[i + 1]) for i in range(len(per_leg))]
        # each leg's dofs; contiguous ranges index as slices (views, ~4x cheaper than arrays)
        self.leg_dofs = [
            slice(int(d[0]), int(d[-1]) + 1) if np.all(np.diff(d) == 1) else d
            for d in (scene.joint_dof[c] for c in self.leg_cols)
        ]
        self._all_dofs = np.asarray(scene.joint_dof)
        self._sites = np.asarray(scene.foot_sites)
        self._qpos = np.asarray(scene.joint_qpos)
        self.early_touch_hold = early_touch == "hold"
        self.early_holds = 0  # control ticks at which a swinging foot was held (a statistic)
        # the trunk-attitude reference rotations of every tick, once (Rodrigues, vectorised)
        self._R_tilt = None if table.tilt is None else _exp3_many(table.tilt)
        self.tau_ff = np.zeros(len(scene.joint_dof))
        self.swing_inertia = swing_inertia and table.qdd is not None
        self._acc = np.zeros(scene.model.nv)  # joint accelerations of the swinging legs
        self._Macc = np.zeros(scene.model.nv)
        self._leg_of_joint = np.concatenate(
            [np.full(len(c), l) for l, c in enumerate(self.leg_cols)]
        ).astype(int)
        L = len(robot.legs)
        #: which components of a swinging foot's trunk-pose error its joint target takes out
        self._track_mask = {"trunk": None, "height": np.array([0.0, 0.0, 1.0]),
                            "world": np.ones(3)}[swing_tracking]  # fmt: skip
        self._track = np.zeros((L, 3))  # that correction per leg, world [m]
        self.offset = np.zeros((L, 2))  # foothold correction of each foot (world x-y) [m]
        self._lift = np.zeros((L, 2))
        self._was_stance = np.ones(L, dtype=bool)
        self._landed = np.ones(L, dtype=bool)  # the foot has touched down in this stance
        self._land_err = np.zeros((L, 2))
        self._dt = float(table.t[1] - table.t[0]) if len(table.t) > 1 else 0.004
        self._r_foot = robot.foot_radius
        # a planned stance foot that has not touched down yet aims this far below its
        # foothold, along the normal [m], so a foot lagging its swing still lands
        self.touchdown_depth = TOUCHDOWN_DEPTH_R * robot.foot_radius

    def control(self, data: mujoco.MjData, k: int, touching: np.ndarray | None = None) -> None:
        """Set ``data.ctrl`` for control tick ``k`` of the table.

        ``touching`` (per leg: the foot touches the terrain now) makes the stance forces
        contact-aware: a planned stance foot that is not (yet) on the ground gets no force
        and no share of the correction wrench, so a late touch-down does not slam the foot.
        """
        sc, g, tb = self.scene, self.gains, self.table
        stance_now = tb.stance[k]
        loaded = stance_now if touching is None else stance_now & touching
        stance = np.flatnonzero(loaded)
        self._load_start[loaded & ~self._was_loaded] = k
        self._was_loaded = loaded.copy()
        tau = data.qfrc_bias[self._all_dofs]  # each leg's own gravity + Coriolis
        if self.swing_inertia and not stance_now.all():
            tau = tau + self._swing_inertia(data, k, stance_now)
        dq = np.zeros_like(self.tau_ff)
        c = data.subtree_com[sc.trunk_body]
        mujoco.mj_subtreeVel(sc.model, data)
        v = data.subtree_linvel[sc.trunk_body].copy()  # whole-robot CoM velocity (world)
        # capture-point foot placement: land where the CoM's divergent component points
        h = max(float(tb.com[k, 2] - tb.ground[k]), 0.02)
        omega = np.sqrt(GRAVITY / h)
        dcm_err = (c[:2] - tb.com[k, :2]) + (v[:2] - tb.com_vel[k, :2]) / omega
        # only while the support is a line or a point (<= 2 feet): with 3 or more feet the
        # support polygon is full-dimensional and the stance forces hold the CoM
        target = g.step_gain * dcm_err if len(stance) <= 2 else np.zeros(2)
        norm = float(np.hypot(*target))
        if norm > g.step_max:
            target *= g.step_max / norm
        Js = []
        for l in range(len(stance_now)):
            mujoco.mj_jacSite(sc.model, data, self._jac, None, sc.foot_sites[l])
            Js.append(self._jac[:, self.leg_dofs[l]].copy())
        if self.stance_mode == "qp" and len(stance):
            forces = self._stance_qp(data, k, stance, c, v, Js, tau)
        else:
            f_corr = self._corrections(data, k, stance, c, v)
            forces = _in_cones(tb.force[k] + f_corr, tb.normal[k], tb.mu[k], g.f_min)
        if self.log is not None:
            self.log.append((k, stance.copy(), forces[stance].copy(), tb.normal[k][stance].copy(),
                             tb.mu[k][stance].copy()))  # fmt: skip
        moved: list[tuple[int, np.ndarray, np.ndarray]] = []
        for l in range(len(stance_now)):
            if not stance_now[l]:
                if self._was_stance[l]:
                    self._lift[l] = self.offset[l]  # the swing starts where the foot stood
                tgt = self._on_terrain(k, l, target)
                self.offset[l] = self._lift[l] + tb.blend[k, l] * (tgt - self._lift[l])
                self._landed[l] = False
            elif not self._landed[l] and (touching is None or touching[l]):
                # touch-down: hold the leg where the foot is, so the joint PD moves the trunk
                # to its planned pose relative to the actual foothold
                self._landed[l] = True
                self._land_err[l] = data.site_xpos[sc.foot_sites[l], :2] - tb.feet[k, l, :2]
            elif self._landed[l]:
                a = min(1.0, self._dt / LANDING_BLEND_S)
                self.offset[l] = self.offset[l] + a * (self._land_err[l] - self.offset[l])
            self._was_stance[l] = stance_now[l]
            J = Js[l]
            if loaded[l]:
                tau[self.leg_cols[l]] -= forces[l] @ J
            o = self.offset[l]
            e = np.array([o[0], o[1], 0.0])
            if (not stance_now[l] and touching is not None and touching[l]
                    and self.early_touch_hold and tb.blend[k, l] >= EARLY_TOUCH_BLEND):  # fmt: skip
                e[2] = self._early_touch(data, k, l, J)
            if stance_now[l] and not self._landed[l]:
                e = e - self.touchdown_depth * tb.normal[k, l]
            if self._track_mask is not None:
                e = e + self._swing_track(data, k, l, J)
            if e[0] != 0.0 or e[1] != 0.0 or e[2] != 0.0:
                moved.append((l, J, e))
        # joint offsets J^+ dx of the corrected feet, one batched solve per tick when the legs
        # have the same number of joints
        if moved and len({J.shape[1] for _, J, _ in moved}) == 1:
            Js = np.array([J for _, J, _ in moved])
            es = np.array([e for _, _, e in moved])[:, :, None]
            ys = np.linalg.solve(Js @ Js.transpose(0, 2, 1) + _EYE3_DAMP, es)
            for (l, _, _), d in zip(moved, (Js.transpose(0, 2, 1) @ ys)[:, :, 0]):
                dq[self.leg_cols[l]] = d
        else:
            for l, J, e in moved:
                dq[self.leg_cols[l]] = J.T @ np.linalg.solve(J @ J.T + _EYE3_DAMP, e)
        self.tau_ff = tau
        data.ctrl[sc.actuators] = tb.q[k] + dq + (g.kd * tb.qd[k] + tau) / g.kp

    def _swing_inertia(self, data: mujoco.MjData, k: int, stance_now: np.ndarray) -> np.ndarray:
        """The swinging legs' inertial feed-forward ``M_ll qdd_ref`` (computed torque on the
        leg's joints, the trunk's acceleration left out), all joints' order; zero on stance
        legs. Without it a go2 walk's CoM error reached twice as far (docs/check.md, "Swing
        tracking")."""
        swing = ~stance_now[self._leg_of_joint]  # per joint: its leg swings
        acc = self._acc
        acc[self._all_dofs] = np.where(swing, self.table.qdd[k], 0.0)  # type: ignore[index]
        mujoco.mj_mulM(self.scene.model, data, self._Macc, acc)
        return np.where(swing, self._Macc[self._all_dofs], 0.0)

    def _swing_track(self, data: mujoco.MjData, k: int, l: int, J: np.ndarray) -> np.ndarray:
        """The world offset [m] that puts leg ``l``'s foot, until it lands, on its reference
        point in the world rather than relative to the trunk: the reference foot minus where
        the joint target ``q_ref`` puts the foot at the measured trunk pose (to first order
        ``p + J (q_ref - q)``), in the components ``CheckSettings.swing_tracking`` names.
        Without it a swinging foot carries the trunk's tracking error: a LittleDog trunk 1 cm
        low and 2 cm aside put a descending front shank on a plate (docs/check.md, "Swing
        tracking"). After the touch-down the correction fades with ``LANDING_BLEND_S``, as
        the landing error does."""
        if self._landed[l]:
            self._track[l] *= 1.0 - min(1.0, self._dt / LANDING_BLEND_S)
        else:
            cols = self.leg_cols[l]
            pred = data.site_xpos[self._sites[l]] + J @ (
                self.table.q[k][cols] - data.qpos[self._qpos[cols]]
            )
            self._track[l] = (self.table.feet[k, l] - pred) * self._track_mask
        return self._track[l]

    def _early_touch(self, data: mujoco.MjData, k: int, l: int, J: np.ndarray) -> float:
        """The upward foot offset [m] (world z) that keeps swinging leg ``l``, touching the
        terrain, from being driven on into it: where the joint target ``q_ref`` would put the
        foot, at the measured trunk pose (to first order ``p + J (q_ref - q)``), below the
        foot's measured height, the difference; else 0."""
        cols = self.leg_cols[l]
        below = -float(J[2] @ (self.table.q[k][cols] - data.qpos[self._qpos[cols]]))
        if below <= 0.0:
            return 0.0
        self.early_holds += 1
        return below

    def _stance_qp(self, data, k, stance, c, v, Js, bias) -> np.ndarray:
        """Forces of the loaded feet from the stance QP (:mod:`sim.stance_qp`) [N], (L, 3).

        The reference forces are the Jacobian-transpose law's: the plan's force on each loaded
        foot plus the PD correction wrench (:meth:`_correction_wrench`) distributed by damped
        least squares (:meth:`_corrections`); the desired wrench is theirs, about the measured
        CoM at the measured contact points. Where those forces are feasible the QP returns
        them; where a cone, a torque limit or a landing foot's load ramp binds, it finds the
        feasible forces nearest that wrench (the other feet take up what one foot cannot).
        Falls back to the projected feed-forward when the QP has no solution."""
        tb, g = self.table, self.gains
        L = len(tb.stance[k])
        f_ref = (tb.force[k] + self._corrections(data, k, stance, c, v))[stance]
        r = data.site_xpos[self._sites[stance]] - self._r_foot * tb.normal[k, stance] - c
        W = contact_map(r) @ f_ref.reshape(-1)
        f_max = None
        if self.load_ramp_s > 0:
            age = (k - self._load_start[stance]) * self._dt  # [s] since each foot's load began
            f_max = np.where(age < self.load_ramp_s, self._weight * age / self.load_ramp_s,
                             np.inf)  # fmt: skip
        sol = solve_stance(
            r, W, f_ref, tb.normal[k, stance], tb.mu[k, stance], g.f_min,
            [Js[l] for l in stance], [bias[self.leg_cols[l]] for l in stance],
            [self._tau_max[self.leg_cols[l]] for l in stance], f_max,
        )  # fmt: skip
        self.qp_status[sol.status] = self.qp_status.get(sol.status, 0) + 1
        out = np.zeros((L, 3))
        if sol.status == "infeasible":
            out[stance] = f_ref
            return _in_cones(out, tb.normal[k], tb.mu[k], g.f_min)
        out[stance] = sol.forces
        return out

    def _on_terrain(self, k: int, l: int, o: np.ndarray) -> np.ndarray:
        """The foothold correction ``o`` [m] of swinging leg ``l``, shortened along itself so
        the touch-down stays inside its planned region by the foot radius (the planned point
        is inside: stage 1 keeps footholds off the edges). A correction is for balance; a
        foot beyond a stone's edge is a fall (docs/check.md, "Measured choices")."""
        tb = self.table
        if tb.land_region is None or tb.land_xy is None or not tb.regions:
            return o
        r = int(tb.land_region[k, l])
        if r < 0 or (o[0] == 0.0 and o[1] == 0.0):
            return o
        A, b = tb.regions[r]
        p = tb.land_xy[k, l]
        ao = A @ o
        room = np.maximum(b - self._r_foot - A @ p, 0.0)
        grow = ao > 1e-12
        t = float(np.min(room[grow] / ao[grow], initial=1.0))
        return o * min(1.0, t)

    def _correction_wrench(self, data, k, c, v) -> np.ndarray:
        """The CoM and trunk-orientation PD wrench (force [N]; moment about the CoM [N m]),
        ``W = [base_kp (c_ref - c) + base_kd (v_ref - v);  rot_kp e_R - rot_kd w]`` (world
        axes; ``e_R`` the rotation vector from the trunk to its reference attitude)."""
        sc, g, tb = self.scene, self.gains, self.table
        R = data.xmat[sc.trunk_body].reshape(3, 3)
        R_ref = rot_z(float(tb.yaw[k]))
        w_ref = np.zeros(3)
        if self._R_tilt is not None and tb.tilt_rate is not None:
            R_ref = self._R_tilt[k] @ R_ref
            w_ref = tb.tilt_rate[k]
        R_err = R_ref @ R.T
        e_R = 0.5 * np.array(
            [R_err[2, 1] - R_err[1, 2], R_err[0, 2] - R_err[2, 0], R_err[1, 0] - R_err[0, 1]]
        )
        w = R @ data.qvel[3:6]  # free-joint angular velocity is in the trunk frame
        return np.concatenate(
            [g.base_kp * (tb.com[k] - c) + g.base_kd * (tb.com_vel[k] - v),
             g.rot_kp * e_R + g.rot_kd * (w_ref - w)]
        )  # fmt: skip

    def _corrections(self, data, k, stance, c, v) -> np.ndarray:
        """Stance-force corrections realising the PD wrench (:meth:`_correction_wrench`) [N],
        (L, 3), distributed over the stance feet by damped least squares on the contact map
        ``G = [I ...; [p_i - c]x ...]``. A component the stance cannot produce (the moment
        about the line of a two-foot support) is dropped by the damping.
        """
        tb = self.table
        out = np.zeros((len(tb.stance[k]), 3))
        if len(stance) == 0:
            return out
        W = self._correction_wrench(data, k, c, v)
        r = data.site_xpos[self._sites[stance]] - c  # (n, 3) feet from the CoM
        G = contact_map(r)
        lever = moment_lever(G)  # moment rows -> forces
        G[3:] /= lever
        W[3:] /= lever
        # G G^T + damping is positive definite: LAPACK's Cholesky solve (np.linalg.solve
        # costs 4x more a call at this size)
        A = G @ G.T + _EYE6_DAMP
        _, y, info = dposv(A, W)
        f = G.T @ (y if info == 0 else np.linalg.solve(A, W))
        out[stance] = f.reshape(-1, 3)
        return out
