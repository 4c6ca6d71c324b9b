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
the same the CWC planner has), so the two plans are compared under the same kinematics.

It is then scored with the same CWC margin (planner/metrics.py) on the same knots as the CWC
plan: on flat ground with μ = 1 both are positive; on rough ground with μ = 0.5 the ZMP plan
leaves the CWC where the flat-ground, no-slip assumptions of the ZMP criterion fail
(thesis §5.3, fig. 5.7–5.10).
"""

from __future__ import annotations

import time

import numpy as np

from planner import metrics
from planner.cwc import GRAVITY
from planner.motion.kinematics import least_excess, leg_length_rows, reach_rows
from planner.motion.params import MotionParams
from planner.motion.schedule import Schedule, ScheduleError, build_schedule
from planner.plan import Motion, Zmp
from planner.results import ZmpResult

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


def _zmp_qp(ref, support, dt, start, end, gain, reach=None, legs=None, upper=None):
    """Wieber's ZMP QP over the whole horizon, both axes: piecewise-constant jerk, LIPM
    states, ``min Σ |z − z_ref|² + R |jerk|²`` s.t. z in the support polygon at every grid
    point, rest at both ends. Returns (c, ċ, c̈) each (N + 1, 2).

    Kinematics as stage 2's (planner/motion/kinematics.py), per grid point j: ``reach`` the
    x-y rows ``A c_xy − σ_j ≤ b``; ``legs`` the leg-length cones with the CoM height known,
    ``|(p_xy − c_xy, dz)| ≤ ρ + σ_j`` as (centres (m, 3), radii (m,), CoM z) (centres already
    shifted by the hip offset); ``upper`` the bound ``σ_j ≤ upper_j``."""
    import scipy.sparse as sp

    from planner import conic

    N = len(ref) - 1
    A, B = _lipm_matrices(dt)
    nx = 3 * (N + 1)
    per = nx + N  # per axis: states then jerks
    n = 2 * per + (N + 1)  # + a reach slack per grid point [m] (kinematics.py)

    def S(j):
        return 2 * per + j

    def X(ax, j):  # state column indices
        return ax * per + 3 * j + np.arange(3)

    def U(ax, j):
        return ax * per + nx + j

    Cz = np.array([1.0, 0.0, -gain])
    rows, cols, vals, beq = [], [], [], []
    r = 0
    for ax in range(2):
        for j in range(N):  # X_{j+1} - A X_j - B u_j = 0
            for i in range(3):
                rows += [r] * 5
                cols += [X(ax, j + 1)[i], *X(ax, j), U(ax, j)]
                vals += [1.0, *(-A[i]), -B[i]]
                beq.append(0.0)
                r += 1
        for j, x0 in ((0, start[ax]), (N, end[ax])):
            for i, val in enumerate((x0, 0.0, 0.0)):
                rows.append(r)
                cols.append(X(ax, j)[i])
                vals.append(1.0)
                beq.append(val)
                r += 1
    irows, icols, ivals, bin_ = [], [], [], []
    ri = 0
    for j in range(N + 1):
        irows.append(ri)
        icols.append(S(j))
        ivals.append(-1.0)
        bin_.append(0.0)
        ri += 1
        if reach is not None:  # the CoM keeps the stance feet within reach (kinematics.py)
            for row, rhs in zip(*reach[j]):
                irows += [ri, ri, ri]
                icols += [X(0, j)[0], X(1, j)[0], S(j)]
                ivals += [row[0], row[1], -1.0]
                bin_.append(rhs)
                ri += 1
        G, g, Ge, ge = support[j]
        for Gm, gm, is_eq in ((Ge, ge, True), (G, g, False)):
            for row, rhs in zip(Gm, gm):
                cc = np.concatenate([X(0, j), X(1, j)])
                vv = np.concatenate([row[0] * Cz, row[1] * Cz])
                if is_eq:
                    rows += [r] * 6
                    cols += cc.tolist()
                    vals += vv.tolist()
                    beq.append(rhs)
                    r += 1
                else:
                    irows += [ri] * 6
                    icols += cc.tolist()
                    ivals += vv.tolist()
                    bin_.append(rhs)
                    ri += 1
    if upper is not None:
        for j in range(N + 1):
            irows.append(ri)
            icols.append(S(j))
            ivals.append(1.0)
            bin_.append(float(upper[j]))
            ri += 1
    srows, scols, svals, bso, soc_dims = [], [], [], [], []
    rs = 0
    if legs is not None:
        for j in range(N + 1):
            centres, radii, cz = legs[j]
            for p, rho in zip(centres, radii):
                # z = b − A x ∈ SOC: (ρ + σ_j, p_x − c_x, p_y − c_y, p_z − c_z)
                srows += [rs, rs + 1, rs + 2]
                scols += [S(j), X(0, j)[0], X(1, j)[0]]
                svals += [-1.0, 1.0, 1.0]
                bso += [float(rho), float(p[0]), float(p[1]), float(p[2] - cz)]
                rs += 4
                soc_dims.append(4)
    Aeq = sp.csc_matrix((vals, (rows, cols)), shape=(r, n))
    Ain = sp.csc_matrix((ivals, (irows, icols)), shape=(ri, n))
    Asoc = sp.csc_matrix((svals, (srows, scols)), shape=(rs, n))
    # objective
    d = np.zeros(n)
    Pr, Pc, Pv = [], [], []
    q = np.zeros(n)
    CC = np.outer(Cz, Cz)
    for ax in range(2):
        for j in range(N + 1):
            idx = X(ax, j)
            for a_ in range(3):
                for b_ in range(a_, 3):
                    if CC[a_, b_] != 0.0:
                        Pr.append(idx[a_])
                        Pc.append(idx[b_])
                        Pv.append(2 * CC[a_, b_])
            q[idx] += -2 * ref[j, ax] * Cz
        for j in range(N):
            d[U(ax, j)] = 2 * R_JERK
    q[2 * per :] = REACH_WEIGHT
    P = sp.csc_matrix((Pv, (Pr, Pc)), shape=(n, n)) + sp.diags(d)
    P = sp.triu(P, format="csc")
    Amat = sp.vstack([Aeq, Ain, Asoc], format="csc")
    b = np.concatenate([beq, bin_, bso])
    sol = conic.solve(P, q, Amat, b, conic.cones(r, ri, soc_dims))
    status = sol.status if sol.status != "error" else sol.solver_status
    x = sol.x if sol.x is not None else np.zeros(n)
    out = np.stack([x[ax * per : ax * per + nx].reshape(N + 1, 3) for ax in range(2)], axis=2)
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


def zmp_trajectory(schedule: Schedule, params: MotionParams, robot=None):
    """The ZMP-baseline CoM at the knots: (com, com_vel, com_acc, zmp) each (K, 3), and
    whether the reach bound had to be dropped (infeasible with the support polygons). With
    ``robot`` (and ``params.reach_fraction``) the CoM keeps every stance foot within reach at
    every grid point, the kinematic family the CWC planner has (planner/motion/kinematics.py)."""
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
    reach = legs = upper = None
    if robot is not None and params.reach_fraction is not None:
        knot = [min(j // SUB, K - 1) for j in range(len(t_fine))]
        rows = reach_rows(schedule, robot, params.reach_fraction)
        reach = [rows[k] for k in knot]
        if params.extension_fraction is not None:
            balls = leg_length_rows(schedule, robot, params.extension_fraction)
            legs = [(*balls[k], out[0, j, 2]) for j, k in enumerate(knot)]
        if params.reach_tolerance is not None:
            least = least_excess(schedule, robot, params)
            upper = [least[k] + params.reach_tolerance for k in knot]
    args = (ref, support, dtf, start[:2], end[:2], h / g0, reach, legs)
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


def plan_zmp(scenario, robot, regions, footsteps, motion: Motion | None = None) -> ZmpResult:
    """The ZMP baseline over ``footsteps`` on the knots of ``motion`` (if given), with its CWC
    margin per knot (the eq. 2.10 metric of planner/cwc.py)."""
    t0 = time.perf_counter()
    params = MotionParams.from_settings(scenario.motion, robot)
    try:
        schedule = build_schedule(footsteps, robot.leg_names, regions, params)
    except ScheduleError as e:
        return ZmpResult("infeasible" if e.kind == "infeasible" else "error", str(e), None)
    if motion is not None and (
        len(motion.t) != schedule.n_knots or not np.allclose(motion.t, schedule.t)
    ):
        return ZmpResult("error", "the motion's knots differ from the footsteps' schedule", None)
    try:
        c, _v, a, zmp, dropped = zmp_trajectory(schedule, params, robot)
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
