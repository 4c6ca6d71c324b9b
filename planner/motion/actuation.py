"""Approximate joint-torque limits on stage 2's contact forces (RA-L 2018's actuation model).

Aceituno-Cabezas et al. (RA-L 2018, "Simultaneous contact, gait and motion planning for robust
multi-legged locomotion via mixed-integer convex optimization", §III) bound the torques each
stance leg needs to exert its contact force with the Jacobian at a nominal configuration,

    −τ_max,e ≤ J_e(q_nom)ᵀ f_e ≤ τ_max,e        for every stance foot e at every knot k,

linear in the force f_e. Here ``J_e`` is the translational Jacobian of the leg's foot frame
(pinocchio, the robot's own URDF, base at identity: trunk frame B) at the robot's nominal
stance ``RobotModel.q_nominal``, rotated to the world by the trunk's known yaw ψ_k (the trunk is
level, as in planner/motion/kinematics.py): ``τ = J_B,eᵀ R(ψ_k)ᵀ f_e``; ``τ_max`` is the URDF's
effort limits (pinocchio ``model.effortLimit``) times ``fraction``. The legs' own weight and
the joints' motion are left out (the quasi-static approximation of the paper), so the rows
bound the torque the contact force costs, not the full joint torque; the foot frame is the
foot-sphere centre, a foot radius from the contact point, whose lever the rows neglect.

Stage 2's SOCP has no contact forces of its own (the CWC of eq. 2.8 is in facet form, forces
are recovered afterwards, planner/motion/forces.py), so :func:`torque_limits` adds them: per
knot and stance foot the weights λ_e ≥ 0 of its friction-cone edges ``f_e = Σ_i λ_e,i e_e,i``
(eq. 2.6's generators), the wrench equality ``Σ_e [f_e; p_e × f_e] = w_k`` (eq. 2.9, the
wrench the CoM motion needs) and the torque rows above. The recovered forces of the plan
(forces.py) are solved under the same rows, so the plan document's forces satisfy them.

Lazily: :func:`planner.motion.solve_motion` first solves without the force variables and
recovers the forces within the limits; only when some knot's wrench has no such forces is the
SOCP solved again with this family. Exact (an optimum of the relaxed problem that satisfies the
rows is optimal with them), and on the built-ins, where the limits are never reached, free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from planner.cwc import RANK_TOL, cached_edges
from planner.motion.problem import G0
from robots.derive import load_pinocchio
from robots.frames import rot_z


@dataclass(frozen=True)
class LegActuation:
    """One leg's torque model: the foot's translational Jacobian ``J_B`` (3, n_joints) in the
    trunk frame at the nominal stance [m/rad] and the joints' effort limits (n_joints,) [N m],
    joints hip to foot."""

    leg: str
    jacobian_B: np.ndarray
    effort: np.ndarray


def leg_jacobians(robot, q_by_name: dict[str, float] | None = None) -> list[np.ndarray]:
    """Per leg (contract order), the foot frame's translational Jacobian (3, n_joints) in the
    trunk frame at the joints ``q_by_name`` (default: the nominal stance; joints not given at
    the neutral value 0) [m/rad], from the robot's URDF (pinocchio, base at identity)."""
    if robot.urdf_path is None:
        raise ValueError(f"robot {robot.id!r} has no URDF for its Jacobians")
    model = load_pinocchio(str(robot.urdf_path))
    data = model.createData()
    q = pin.neutral(model)
    for name, value in (robot.q_nominal if q_by_name is None else q_by_name).items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    out = []
    for leg in robot.legs:
        v = [model.joints[model.getJointId(n)].idx_v for n in leg.joint_names]
        # LOCAL_WORLD_ALIGNED: the foot frame's own linear velocity in the trunk axes
        J = pin.getFrameJacobian(
            model, data, model.getFrameId(leg.foot_frame), pin.LOCAL_WORLD_ALIGNED
        )
        out.append(np.array(J[:3, v]))
    return out


def effort_limits(robot) -> list[np.ndarray]:
    """Per leg, the URDF's effort limits of its joints (hip to foot) [N m]."""
    model = load_pinocchio(str(robot.urdf_path))
    return [
        np.array([model.effortLimit[model.joints[model.getJointId(n)].idx_v]
                  for n in leg.joint_names], dtype=float)
        for leg in robot.legs
    ]  # fmt: skip


_CACHE: dict[tuple, tuple[LegActuation, ...]] = {}


def actuation(robot) -> tuple[LegActuation, ...]:
    """The robot's per-leg torque model at its nominal stance (cached per URDF, stance and
    legs)."""
    key = (
        str(robot.urdf_path),
        tuple(sorted(robot.q_nominal.items())),
        tuple((leg.name, leg.joint_names, leg.foot_frame) for leg in robot.legs),
    )
    if key not in _CACHE:
        _CACHE[key] = tuple(
            LegActuation(leg.name, J, tau)
            for leg, J, tau in zip(robot.legs, leg_jacobians(robot), effort_limits(robot))
        )
    return _CACHE[key]


def torque_maps(schedule, robot) -> list[list[np.ndarray]]:
    """Per knot and foot in contact (schedule order), ``T = J_B,eᵀ R(ψ_k)ᵀ`` (n_joints, 3):
    the joint torques ``T f`` a world-frame contact force f costs [m]."""
    legs = {a.leg: a for a in actuation(robot)}
    out = []
    for k, cs in enumerate(schedule.contacts):
        R = rot_z(float(schedule.yaw[k]))
        out.append([legs[c.leg].jacobian_B.T @ R.T for c in cs])
    return out


def torque_bounds(schedule, robot, fraction: float) -> list[list[np.ndarray]]:
    """Per knot and foot in contact, ``fraction · τ_max`` of its leg's joints [N m]."""
    legs = {a.leg: a for a in actuation(robot)}
    return [[fraction * legs[c.leg].effort for c in cs] for cs in schedule.contacts]


def force_count(schedule, n_edges: int) -> int:
    """Edge weights λ the family adds: n_e per foot in contact per knot."""
    return n_edges * sum(len(cs) for cs in schedule.contacts)


def torque_limits(c, L, schedule, robot, mass: float, n_edges: int, fraction: float) -> None:
    """Approximate torque limits (RA-L 2018; module docstring): for every knot k and stance
    foot e, with the foot's edge weights λ_e ≥ 0 (columns ``L.idx("lam")``, knot by knot,
    foot by foot, edge by edge),

        Σ_e Σ_i λ_e,i [e_e,i; p_e × e_e,i] = [m r̈_k − m g; k̇_O,k − r_k × m g]   (eq. 2.6, 2.9)
        −fraction τ_max,e ≤ J_B,eᵀ R(ψ_k)ᵀ Σ_i λ_e,i e_e,i ≤ fraction τ_max,e."""
    r, a, kd = L.idx("r"), L.idx("a"), L.idx("kd")
    lam = L.idx("lam")
    maps = torque_maps(schedule, robot)
    bounds = torque_bounds(schedule, robot, fraction)
    # w = [m a; kd + m g0 (r_y, −r_x, 0)] + [0, 0, m g0, 0, 0, 0]
    Jr = mass * G0 * np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    w0 = np.array([0.0, 0.0, mass * G0, 0.0, 0.0, 0.0])
    coef_w = np.zeros((6, 9))  # on [a; kd; r]
    coef_w[:3, :3] = mass * np.eye(3)
    coef_w[3:, 3:6] = np.eye(3)
    coef_w[3:, 6:] = Jr
    eq_r, eq_c, eq_v, eq_b = [], [], [], []
    in_r, in_c, in_v, in_b = [], [], [], []
    memo: dict = {}  # stance -> its wrench rows (stances repeat over knots)
    off = n_eq = n_in = 0
    for k, cs in enumerate(schedule.contacts):
        n = n_edges * len(cs)
        cols_l = lam[off : off + n]
        off += n
        key = tuple((ct.position, ct.normal, ct.mu) for ct in cs)
        if key not in memo:
            memo[key] = _stance_rows(cs, n_edges, coef_w, w0)
        E, M_eq, b_eq = memo[key]
        nr = M_eq.shape[0]
        cols_eq = np.concatenate([cols_l, a[k], kd[k], r[k]])
        eq_r.append(n_eq + np.repeat(np.arange(nr), n + 9))
        eq_c.append(np.tile(cols_eq, nr))
        eq_v.append(M_eq.ravel())
        eq_b.append(b_eq)
        n_eq += nr
        # λ ≥ 0, then ± the torque rows of each foot
        M = [_clean(T @ Ee.T) for T, Ee in zip(maps[k], E)]  # (n_j, n_e) each
        nj = sum(m.shape[0] for m in M)
        blk = np.zeros((n + 2 * nj, n))
        blk[:n] = -np.eye(n)
        row = n
        for e, m in enumerate(M):
            for sign in (1.0, -1.0):
                blk[row : row + m.shape[0], e * n_edges : (e + 1) * n_edges] = sign * m
                row += m.shape[0]
        ii, jj = np.nonzero(blk)
        in_r.append(n_in + ii)
        in_c.append(cols_l[jj])
        in_v.append(blk[ii, jj])
        taus = [t for tau in bounds[k] for t in (tau, tau)]
        in_b.append(np.concatenate([np.zeros(n), *taus]))
        n_in += n + 2 * nj
    cat = np.concatenate
    c.eq.add(cat(eq_r), cat(eq_c), cat(eq_v), cat(eq_b), n_eq)
    c.ineq.add(cat(in_r), cat(in_c), cat(in_v), cat(in_b), n_in)


def _stance_rows(cs, n_edges: int, coef_w: np.ndarray, w0: np.ndarray):
    """One stance's edges (n_e, 3) per foot and its wrench equality ``M [λ; a; k̇; r] = b``
    in the generators' span only (as forces.py): the rest of w is the CWC's equality rows
    (problem.cwc_margin), and repeating them makes the equalities rank-deficient."""
    E = [cached_edges(tuple(ct.normal), float(ct.mu), n_edges) for ct in cs]  # (n_e, 3)
    P = np.repeat(np.array([ct.position for ct in cs], dtype=float), n_edges, axis=0)
    Es = np.concatenate(E)  # (n, 3)
    W = np.vstack([Es.T, np.cross(P, Es).T])  # (6, n)
    U, sv, _ = np.linalg.svd(W)
    Ur = U[:, : int(np.sum(sv > RANK_TOL * sv[0]))]
    # Urᵀ (Σ λ W − coef_w [a; kd; r]) = Urᵀ w0
    return E, _clean(np.hstack([Ur.T @ W, -Ur.T @ coef_w])), Ur.T @ w0


def _clean(M: np.ndarray) -> np.ndarray:
    """``M`` with round-off entries (|x| < 1e-12 of its largest) set to 0: the solver's
    scaling suffers from 1e-34 coefficients."""
    M = np.array(M, dtype=float)
    M[np.abs(M) < 1e-12 * max(np.abs(M).max(), 1e-300)] = 0.0
    return M


def force_limits(schedule, robot, fraction: float) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """Per knot and foot in contact, ``(T, fraction τ_max)``: the rows ``|T f| ≤ τ`` the
    contact-force recovery (forces.py) keeps the plan's forces within."""
    maps = torque_maps(schedule, robot)
    bounds = torque_bounds(schedule, robot, fraction)
    return [list(zip(m, b)) for m, b in zip(maps, bounds)]


def torque_ratios(schedule, robot, forces: list[np.ndarray]) -> np.ndarray:
    """Per knot, the largest ``|τ_j| / τ_max,j`` over the stance joints the forces (n_c, 3)
    cost at the nominal Jacobians (1: a limit active)."""
    maps = torque_maps(schedule, robot)
    bounds = torque_bounds(schedule, robot, 1.0)
    out = np.zeros(schedule.n_knots)
    for k, fk in enumerate(forces):
        ratios = [np.max(np.abs(T @ f) / tau) for T, tau, f in zip(maps[k], bounds[k], fk)]
        out[k] = max(ratios, default=0.0)
    return out
