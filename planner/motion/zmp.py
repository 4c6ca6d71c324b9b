"""ZMP baseline (thesis §2.2.2): a classic ZMP planner over the same footsteps and phases.

The CoM follows the cart-table / linear inverted pendulum model at a constant height ``h``
(``motion.com_height`` or the robot's): the ZMP is ``z = r_xy − (h / g) r̈_xy`` (the "ZMP
equation" after eq. 2.5). The reference ZMP is the centre (vertex mean) of the support
polygon of each swing, moved linearly between consecutive centres during the all-feet-down
transfers and rests. The CoM is the ZMP preview optimum over the whole horizon in Wieber's
(2006) QP form: piecewise-constant jerk on a grid ``dt / SUB``, ``min Σ |z − z_ref|² +
R |jerk|²``, the ZMP kept inside the support polygon (projected on the ground, shrunk by
``ZMP_INSET``; on the segment between the feet in a two-foot phase) at every grid point —
the ZMP stability criterion of §2.2.2 — and the CoM at rest over the first and the last
stance. (An unconstrained Kajita preview tracker lets the ZMP leave a trot's diagonal while it
anticipates the next phase, which tips the robot even on flat ground; the constrained form is
the fair baseline.) The CoM height follows the stance height (the same nominal as the CWC
planner) with the same jerk smoothing; the ZMP model ignores that acceleration, as ZMP planners
do. The angular momentum is zero (LIPM). The CoM keeps every stance foot within reach of the
trunk it implies at every grid point (the kinematic family of planner/motion/kinematics.py,
the same the CWC planner has), and with ``swing_reach`` / ``swing_leg_length`` every swinging
foot too, where the swing shape puts it at that grid point, so the two plans are compared
under the same kinematics. (The ZMP model has no contact forces: ``torque_limits`` is stage
2's only.)

It is then scored with the same CWC margin (planner/metrics.py) on the same knots as the CWC
plan: on flat ground with μ = 1 both are positive; on rough ground with μ = 0.5 the ZMP plan
leaves the CWC where the flat-ground, no-slip assumptions of the ZMP criterion fail
(thesis §5.3, fig. 5.7–5.10).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from planner import conic, metrics
from planner.cwc import GRAVITY
from planner.motion import problem as fam
from planner.motion.kinematics import (
    least_excess,
    leg_length_rows,
    reach_rows,
    swing_leg_length_rows,
    swing_reach_rows,
)
from planner.motion.params import MotionParams
from planner.motion.schedule import Schedule, ScheduleError
from planner.plan import Zmp
from planner.results import ZmpResult
from planner.scenario import Scenario
from robots.model import RobotModel

SUB = 5  # fine steps per knot interval
R_JERK = 1e-6  # weight on jerk² against ZMP error² [s^6]
ZMP_INSET = 0.005  # the ZMP stays this far inside support polygons [m]
REACH_WEIGHT = 1.0  # L1 penalty on the reach slack per grid point [1/m] (ZMP error² is in m²)


class ZmpInfeasible(RuntimeError):
    """No CoM motion keeps the ZMP in the support polygons (e.g. a phase change too fast)."""


def _lipm_matrices(dt: float):
    A = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([dt**3 / 6, dt * dt / 2, dt])
    return A, B


def support_halfspaces(points_xy: np.ndarray, inset: float):
    """The support polygon (convex hull of the feet, xy) as ``G z ≤ g`` and ``Ge z = ge``.

    Two feet, or feet on one line, give a segment: one equality (the ZMP on the line) and two
    inequalities (between the end feet). Polygons are shrunk by ``inset`` [m].
    """
    P = np.asarray(points_xy, dtype=float)
    c = P.mean(axis=0)
    _, s, vt = np.linalg.svd(P - c)
    if len(P) < 3 or s[1] < 1e-6 * max(1.0, s[0]):
        t = vt[0]
        n = np.array([-t[1], t[0]])
        proj = (P - c) @ t
        G = np.array([t, -t])
        g = np.array([proj.max() + t @ c, -(proj.min() + t @ c)])
        return G, g, n[None, :], np.array([n @ c])
    from scipy.spatial import ConvexHull

    eq = ConvexHull(P).equations  # n·z + off <= 0
    return eq[:, :2], -eq[:, 2] - inset, np.zeros((0, 2)), np.zeros(0)


@dataclass(frozen=True)
class _Layout:
    """Columns of the ZMP QP's x over N + 1 grid points: per axis (x, y) the LIPM states
    (c, ċ, c̈) at every point then the N jerks, then one reach slack σ_j per point [m]."""

    N: int

    @property
    def per_axis(self) -> int:
        return 3 * (self.N + 1) + self.N

    @property
    def n(self) -> int:
        return 2 * self.per_axis + self.N + 1

    def x(self, ax: int) -> np.ndarray:
        """(N + 1, 3) columns of the states of axis ``ax``."""
        return ax * self.per_axis + np.arange(3 * (self.N + 1)).reshape(self.N + 1, 3)

    def u(self, ax: int) -> np.ndarray:
        """(N,) columns of the jerks of axis ``ax``."""
        return ax * self.per_axis + 3 * (self.N + 1) + np.arange(self.N)

    def s(self) -> np.ndarray:
        """(N + 1,) columns of the reach slacks."""
        return 2 * self.per_axis + np.arange(self.N + 1)


def lipm_dynamics(c: fam.Conic, lay: _Layout, dt: float) -> None:
    """``X_j+1 = A X_j + B u_j`` per axis: the cart-table model with piecewise-constant jerk
    (Wieber 2006; the LIPM of thesis §2.2.2 at constant height)."""
    A, B = _lipm_matrices(dt)
    N = lay.N
    vals = np.column_stack([np.ones(3), -A, -B])  # (3, 5) per state row i
    for ax in range(2):
        X, U = lay.x(ax), lay.u(ax)
        cols = np.concatenate([X[1:, :, None], np.broadcast_to(X[:-1, None, :], (N, 3, 3)),
                               np.broadcast_to(U[:, None, None], (N, 3, 1))], axis=2)  # fmt: skip
        c.eq.add(np.repeat(np.arange(3 * N), 5), cols, np.broadcast_to(vals, (N, 3, 5)),
                 np.zeros(3 * N), 3 * N)  # fmt: skip


def rest(c: fam.Conic, lay: _Layout, start: np.ndarray, end: np.ndarray) -> None:
    """The CoM at rest at ``start`` and ``end`` (x-y [m]): zero velocity and acceleration."""
    for ax in range(2):
        X = lay.x(ax)
        cols = np.concatenate([X[0], X[lay.N]])
        b = np.array([start[ax], 0.0, 0.0, end[ax], 0.0, 0.0])
        c.eq.add(np.arange(6), cols, np.ones(6), b, 6)


def zmp_in_support(c: fam.Conic, lay: _Layout, support, gain: float) -> None:
    """The ZMP stability criterion (thesis §2.2.2) at every grid point j: ``z_j = c_j − gain
    c̈_j`` (gain = h / g) inside the support polygon (:func:`support_halfspaces`: ``G z ≤ g``,
    and ``Ge z = ge`` on a two-foot segment)."""
    Cz = np.array([1.0, 0.0, -gain])
    for j, (G, g, Ge, ge) in enumerate(support):
        cols = np.concatenate([lay.x(0)[j], lay.x(1)[j]])
        for block, M, rhs in ((c.eq, Ge, ge), (c.ineq, G, g)):
            m = M.shape[0]
            if m:
                vals = np.concatenate([M[:, :1] * Cz, M[:, 1:2] * Cz], axis=1)
                block.add(np.repeat(np.arange(m), 6), np.tile(cols, m), vals, rhs, m)


def reach_slack(c: fam.Conic, lay: _Layout) -> None:
    """``σ_j ≥ 0`` (planner/motion/kinematics.py's ``reach_slack`` on this grid)."""
    n = lay.N + 1
    c.ineq.add(np.arange(n), lay.s(), -np.ones(n), np.zeros(n), n)


def reach(c: fam.Conic, lay: _Layout, rows) -> None:
    """Stage 2's reach rows per grid point, ``A_j c_j,xy − σ_j ≤ b_j``
    (kinematics.reach_rows of the knot the point lies in)."""
    s = lay.s()
    for j, (A, b) in enumerate(rows):
        m = A.shape[0]
        cols = np.column_stack([np.full(m, lay.x(0)[j, 0]), np.full(m, lay.x(1)[j, 0]),
                                np.full(m, s[j])])  # fmt: skip
        vals = np.column_stack([A, -np.ones(m)])
        c.ineq.add(np.repeat(np.arange(m), 3), cols, vals, b, m)


def reach_bound(c: fam.Conic, lay: _Layout, upper) -> None:
    """``σ_j ≤ upper_j`` (kinematics.reach_bound on this grid)."""
    n = lay.N + 1
    c.ineq.add(np.arange(n), lay.s(), np.ones(n), np.asarray(upper, dtype=float), n)


def leg_length(c: fam.Conic, lay: _Layout, legs) -> None:
    """Stage 2's leg-length cones with the CoM height known, per grid point j and foot:
    ``|(p_xy − c_xy, p_z − c_z)| ≤ ρ + σ_j`` as ``z = b − A x ∈ SOC`` (legs[j]: centres
    (m, 3) already shifted by the hip offset, radii (m,), the CoM height [m])."""
    s = lay.s()
    for j, (centres, radii, cz) in enumerate(legs):
        for p, rho in zip(centres, radii):
            cols = np.array([s[j], lay.x(0)[j, 0], lay.x(1)[j, 0]])
            b = np.array([float(rho), float(p[0]), float(p[1]), float(p[2] - cz)])
            c.soc.add(np.arange(3), cols, np.array([-1.0, 1.0, 1.0]), b, 4)
            c.soc_dims.append(4)


def _objective(lay: _Layout, ref: np.ndarray, gain: float):
    """``Σ_j |z_j − z_ref,j|² + R_JERK Σ |u|² + REACH_WEIGHT Σ σ_j`` as Clarabel's ½ xᵀPx + qᵀx
    (P upper triangular)."""
    Cz = np.array([1.0, 0.0, -gain])
    CC = np.triu(np.outer(Cz, Cz))
    a_, b_ = np.nonzero(CC)
    rows, cols, vals = [], [], []
    q = np.zeros(lay.n)
    d = np.zeros(lay.n)
    for ax in range(2):
        X = lay.x(ax)
        rows.append(X[:, a_].ravel())
        cols.append(X[:, b_].ravel())
        vals.append(np.tile(2 * CC[a_, b_], lay.N + 1))
        np.add.at(q, X, -2 * ref[:, ax, None] * Cz)
        d[lay.u(ax)] = 2 * R_JERK
    q[lay.s()] = REACH_WEIGHT
    n = lay.n
    P = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n, n)) + sp.diags(d)  # fmt: skip
    return sp.triu(P, format="csc"), q


def _zmp_qp(ref, support, dt, start, end, gain, reach_rows_=None, legs=None, upper=None):
    """Wieber's ZMP QP over the whole horizon, both axes, assembled from the families above
    on stage 2's :class:`planner.motion.problem.Conic` and solved by the one Clarabel
    adapter (planner/conic.py). Returns (status, c, ċ, c̈), each (N + 1, 2)."""
    lay = _Layout(len(ref) - 1)
    c = fam.Conic(lay.n)
    lipm_dynamics(c, lay, dt)
    rest(c, lay, start, end)
    zmp_in_support(c, lay, support, gain)
    reach_slack(c, lay)
    if reach_rows_ is not None:
        reach(c, lay, reach_rows_)
    if upper is not None:
        reach_bound(c, lay, upper)
    if legs is not None:
        leg_length(c, lay, legs)
    P, q = _objective(lay, ref, gain)
    A, b = c.matrices()
    sol = conic.solve(P, q, A, b, conic.cones(c.eq.n, c.ineq.n, c.soc_dims))
    status = sol.status if sol.status != "error" else sol.solver_status
    x = sol.x if sol.x is not None else np.zeros(lay.n)
    out = np.stack([x[lay.x(ax)] for ax in range(2)], axis=2)
    return status, out[:, 0], out[:, 1], out[:, 2]


def _jerk_tracking(ref: np.ndarray, dt: float, x0: float, xN: float, out_gain: float):
    """Min ``Σ_j (y_j − ref_j)² + R u_j²`` with ``y = c − out_gain · c̈``, piecewise-constant
    jerk u, ``c(0) = x0``, ``c(T) = xN`` and zero velocity/acceleration at both ends.

    Returns (c, ċ, c̈) at the grid points (N + 1,) each.
    """
    N = len(ref) - 1
    A, B = _lipm_matrices(dt)
    # states X_j = A^j x0 + Σ_{i<j} A^{j-1-i} B u_i
    Apow = [np.eye(3)]
    for _ in range(N):
        Apow.append(A @ Apow[-1])
    Phi = np.array(Apow)  # (N+1, 3, 3)
    AB = np.array([Apow[i] @ B for i in range(N)])  # A^i B, (N, 3)
    Gam = np.zeros((N + 1, 3, N))
    for j in range(1, N + 1):
        Gam[j, :, :j] = AB[j - 1 :: -1].T
    xi = np.array([x0, 0.0, 0.0])
    cvec = np.array([1.0, 0.0, -out_gain])
    Y0 = np.einsum("k,jkl,l->j", cvec, Phi, xi)
    Gy = np.einsum("k,jkn->jn", cvec, Gam)
    H = Gy.T @ Gy + R_JERK * np.eye(N)
    g = Gy.T @ (ref - Y0)
    # terminal state equality: Phi_N x0 + Gam_N u = [xN, 0, 0]
    Ce = Gam[N]
    de = np.array([xN, 0.0, 0.0]) - Phi[N] @ xi
    kkt = np.block([[H, Ce.T], [Ce, np.zeros((3, 3))]])
    sol = np.linalg.solve(kkt, np.concatenate([g, de]))
    u = sol[:N]
    X = np.einsum("jkl,l->jk", Phi, xi) + np.einsum("jkn,n->jk", Gam, u)
    return X[:, 0], X[:, 1], X[:, 2]


def reference_zmp(schedule: Schedule, t_fine: np.ndarray) -> np.ndarray:
    """Support-polygon centres (xy) per swing, linear between them in full support, (n, 2)."""
    anchors_t, anchors_v = [0.0], [schedule.positions(0)[:, :2].mean(axis=0)]
    K = schedule.n_knots
    k = 0
    while k < K:
        if schedule.kind_of_knot[k] == "swing":
            j = k
            while (
                j < K
                and schedule.kind_of_knot[j] == "swing"
                and (schedule.phase_of_knot[j] == schedule.phase_of_knot[k])
            ):
                j += 1
            c = schedule.positions(k)[:, :2].mean(axis=0)
            anchors_t += [schedule.t[k], schedule.t[j - 1] + (schedule.t[1] - schedule.t[0])]
            anchors_v += [c, c]
            k = j
        else:
            k += 1
    anchors_t.append(schedule.t[-1])
    anchors_v.append(schedule.positions(K - 1)[:, :2].mean(axis=0))
    at = np.array(anchors_t)
    av = np.array(anchors_v)
    return np.column_stack([np.interp(t_fine, at, av[:, i]) for i in range(2)])


def zmp_trajectory(schedule: Schedule, robot: RobotModel, params: MotionParams):
    """The ZMP-baseline CoM at the knots: (com, com_vel, com_acc, zmp) each (K, 3), and
    whether the reach bound had to be dropped (infeasible with the support polygons). With
    the kinematic families in ``params.families`` the CoM keeps every stance foot within
    reach at every grid point, as the CWC planner does (planner/motion/kinematics.py)."""
    K = schedule.n_knots
    dtf = params.dt / SUB
    t_fine = np.arange((K - 1) * SUB + 1) * dtf
    ref = reference_zmp(schedule, t_fine)
    h = params.com_height
    g0 = -float(GRAVITY[2])
    start, end = schedule.nominal_com[0], schedule.nominal_com[-1]
    out = np.zeros((3, len(t_fine), 3))
    support = []
    for j in range(len(t_fine)):
        k = min(j // SUB, K - 1)
        support.append(support_halfspaces(schedule.positions(k)[:, :2], ZMP_INSET))
    # the height first: it does not depend on x-y, and the leg-length cones need it
    z_ref = np.interp(t_fine, schedule.t, schedule.nominal_com[:, 2])
    out[:, :, 2] = _jerk_tracking(z_ref, dtf, start[2], end[2], 0.0)
    rows = legs = upper = None
    knot = [min(j // SUB, K - 1) for j in range(len(t_fine))]
    if params.has("reach"):
        per_knot = reach_rows(schedule, robot, params.reach_fraction)
        rows = [per_knot[k] for k in knot]
        if params.has("swing_reach"):  # the swing feet where they are at each grid point
            swing = swing_reach_rows(schedule, robot, params.reach_fraction, t_fine)
            rows = [(np.vstack([A, As]), np.concatenate([b, bs]))
                    for (A, b), (As, bs) in zip(rows, swing)]  # fmt: skip
        if params.has("reach_bound"):
            least = least_excess(schedule, robot, params)
            upper = [least[k] + params.reach_tolerance for k in knot]
    if params.has("leg_length"):
        balls = leg_length_rows(schedule, robot, params.extension_fraction)
        legs = [(*balls[k], out[0, j, 2]) for j, k in enumerate(knot)]
        if params.has("swing_leg_length"):
            swing = swing_leg_length_rows(schedule, robot, params.extension_fraction, t_fine)
            legs = [(np.vstack([P, Ps]), np.concatenate([rho, rs]), cz)
                    for (P, rho, cz), (Ps, rs) in zip(legs, swing)]  # fmt: skip
    args = (ref, support, dtf, start[:2], end[:2], h / g0, rows, legs)
    status, c_xy, v_xy, a_xy = _zmp_qp(*args, upper)
    dropped = False
    if status != "optimal" and upper is not None:
        # the bound with the support polygons and this fixed CoM height (stage 2's σ* may
        # lower the CoM): the penalty alone, as stage 2 falls back
        status, c_xy, v_xy, a_xy = _zmp_qp(*args, None)
        dropped = True
    if status != "optimal":
        raise ZmpInfeasible(status)
    out[0, :, :2], out[1, :, :2], out[2, :, :2] = c_xy, v_xy, a_xy
    c, v, a = (out[j, ::SUB] for j in range(3))
    zmp = np.column_stack([c[:, :2] - (h / g0) * a[:, :2], schedule.support_height])
    return c, v, a, zmp, dropped


def solve_zmp(schedule: Schedule, robot: RobotModel, params: MotionParams) -> ZmpResult:
    """The ZMP baseline over the knots stage 2 plans on (the same schedule), with its CWC
    margin per knot (the eq. 2.10 metric of planner/cwc.py)."""
    t0 = time.perf_counter()
    try:
        c, _v, a, zmp, dropped = zmp_trajectory(schedule, robot, params)
    except ZmpInfeasible as e:
        return ZmpResult(
            "infeasible",
            f"no ZMP trajectory stays in the support polygons ({e})",
            None,
            solve_time_s=time.perf_counter() - t0,
        )
    contacts = [[(p.position, p.normal, p.mu) for p in cs] for cs in schedule.contacts]
    margins = metrics.cwc_margins(
        robot.mass, c, a, np.zeros_like(c), contacts, params.friction_edges
    )
    doc = Zmp(
        t=schedule.t.tolist(),
        com=c.tolist(),
        com_acceleration=a.tolist(),
        zmp=zmp.tolist(),
        cwc_margin=margins.tolist(),
    )
    msg = "the reach bound was dropped (infeasible with the support polygons)" if dropped else ""
    return ZmpResult("optimal", msg, doc, solve_time_s=time.perf_counter() - t0)


def plan_zmp(scenario: Scenario, robot: RobotModel, regions, footsteps) -> ZmpResult:
    """The ZMP baseline over stage 1's footsteps: :func:`planner.motion.motion_schedule`
    then :func:`solve_zmp`."""
    from planner.motion import motion_schedule

    try:
        params, schedule = motion_schedule(scenario, robot, regions, footsteps)
    except ScheduleError as e:
        return ZmpResult("infeasible" if e.kind == "infeasible" else "error", str(e), None)
    return solve_zmp(schedule, robot, params)
