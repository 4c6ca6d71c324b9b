"""ZMP baseline (thesis §2.2.2): a classic ZMP planner over the same footsteps and phases.

The CoM follows the cart-table / linear inverted pendulum model at a constant height ``h``
(``motion.com_height`` or the robot's): the ZMP is ``z = r_xy − (h / g) r̈_xy`` (the "ZMP
equation" after eq. 2.5). The reference ZMP is the centre (vertex mean) of the support
polygon of each swing, moved linearly between consecutive centres during the all-feet-down
transfers and rests. The CoM is the preview-control optimum over the whole horizon (Kajita
2003 with an infinite preview, i.e. Wieber's linear MPC solved once): piecewise-constant jerk
on a grid ``dt / SUB``, minimising ``Σ |z − z_ref|² + R |jerk|²`` with the CoM at rest over the
first and the last stance. The CoM height follows the stance height (the same nominal as the
CWC planner) with the same jerk smoothing; the planner ignores its acceleration, as ZMP
planners do. The angular momentum is zero (LIPM).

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
from planner.motion.params import MotionParams
from planner.motion.schedule import Schedule, ScheduleError, build_schedule
from planner.plan import Motion, Zmp
from planner.results import ZmpResult

SUB = 5  # fine steps per knot interval
R_JERK = 1e-6  # weight on jerk² against ZMP error² [s^6]


def _jerk_tracking(ref: np.ndarray, dt: float, x0: float, xN: float, out_gain: float):
    """Min ``Σ_j (y_j − ref_j)² + R u_j²`` with ``y = c − out_gain · c̈``, piecewise-constant
    jerk u, ``c(0) = x0``, ``c(T) = xN`` and zero velocity/acceleration at both ends.

    Returns (c, ċ, c̈) at the grid points (N + 1,) each.
    """
    N = len(ref) - 1
    A = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([dt**3 / 6, dt * dt / 2, dt])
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


def zmp_trajectory(schedule: Schedule, params: MotionParams):
    """The ZMP-baseline CoM at the knots: (com, com_vel, com_acc, zmp) each (K, 3)."""
    K = schedule.n_knots
    dtf = params.dt / SUB
    t_fine = np.arange((K - 1) * SUB + 1) * dtf
    ref = reference_zmp(schedule, t_fine)
    h = params.com_height
    g0 = -float(GRAVITY[2])
    start, end = schedule.nominal_com[0], schedule.nominal_com[-1]
    out = np.zeros((3, len(t_fine), 3))
    for i in range(2):
        out[:, :, i] = _jerk_tracking(ref[:, i], dtf, start[i], end[i], h / g0)
    z_ref = np.interp(t_fine, schedule.t, schedule.nominal_com[:, 2])
    out[:, :, 2] = _jerk_tracking(z_ref, dtf, start[2], end[2], 0.0)
    c, v, a = (out[j, ::SUB] for j in range(3))
    zmp = np.column_stack([c[:, :2] - (h / g0) * a[:, :2], schedule.support_height])
    return c, v, a, zmp


def plan_zmp(scenario, robot, regions, footsteps, motion: Motion | None = None) -> ZmpResult:
    """The ZMP baseline over ``footsteps`` on the knots of ``motion`` (if given), with its CWC
    margin per knot (the eq. 2.10 metric of planner/cwc.py)."""
    t0 = time.perf_counter()
    params = MotionParams.from_settings(scenario.motion, robot)
    try:
        schedule = build_schedule(footsteps, robot.leg_names, regions, params)
    except ScheduleError as e:
        return ZmpResult(e.kind, str(e), None)
    if motion is not None and (
        len(motion.t) != schedule.n_knots or not np.allclose(motion.t, schedule.t)
    ):
        return ZmpResult("error", "the motion's knots differ from the footsteps' schedule", None)
    c, _v, a, zmp = zmp_trajectory(schedule, params)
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
    return ZmpResult("optimal", "", doc, solve_time_s=time.perf_counter() - t0)
