"""The stance force QP: contact forces that realise a centroidal wrench within friction and torque.

Per control tick, over the feet that bear load (``n`` feet, ``f`` their ground forces, world
axes, stacked (3n,)), in the spirit of the MIT Cheetah balance controller (Di Carlo et al.,
IROS 2018) and TSID's contact tasks (Del Prete et al.)::

    min_f   || S (G f - W) ||^2  +  alpha || f - f_ref ||^2
    s.t.    n_e . f_e >= f_min                                   (unilateral contact)
            d_k . f_e <= mu'_e cos(pi / N) n_e . f_e,  k = 1..N   (friction: an N-gon
                                                                  inscribed in the cone)
            -tau_max <= h_e - J_e^T f_e <= tau_max                (joint torque limits)
            n_e . f_e <= f_max,e                                  (a landing foot's load ramp)

* ``G = [I ...; [p_e - c]x ...]`` the contact map about the measured CoM ``c``, ``p_e`` the
  measured contact points; ``W`` the desired centroidal wrench (the caller's:
  :class:`sim.controller.TrackingController` passes ``G f_ref``, the wrench of its
  Jacobian-transpose forces, so the QP returns ``f_ref`` wherever that is feasible);
* ``S`` scales the moment rows by a lever (:func:`moment_lever`: newtons and newton-metres
  weigh alike);
* ``f_ref`` reference forces on the loaded feet: where the wrench leaves the distribution free
  (more than two feet down) the QP stays close to them;
* ``mu'_e = CONE_SAFETY mu_e`` (the region's friction, kept 20 % inside), ``N`` = :data:`FACETS`;
* ``h_e`` the leg's gravity / Coriolis torques (MuJoCo's ``qfrc_bias`` on the leg's joints) and
  ``J_e`` the foot's translational Jacobian at the measured state, so the commanded
  feed-forward ``h_e - J_e^T f_e`` stays within ``TORQUE_SAFETY`` of the actuators' effort
  limits, leaving room for the joint servo.

Solved with quadprog (Goldfarb--Idnani dual active set; ~20 us for a four-legged stance). When
the torque rows make it infeasible they are dropped (the wrench is then only friction-limited);
when even that is infeasible (no loaded foot can push) the caller falls back to its projection.

Units: N, N m, m; world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import quadprog

#: commanded forces stay inside this fraction of each contact's friction coefficient
CONE_SAFETY = 0.8
#: sides of the friction polygon inscribed in each cone
FACETS = 8
#: the feed-forward torque may use this fraction of a joint's effort limit
TORQUE_SAFETY = 0.9
#: weight of the plan's force distribution against the wrench (the wrench dominates)
ALPHA = 1e-3


@dataclass
class StanceSolution:
    """Forces of one tick: ``forces`` (n, 3) [N]; ``status`` ``"qp"`` (all rows held),
    ``"qp_no_torque"`` (torque rows dropped to stay feasible) or ``"infeasible"``; ``residual``
    the unrealised part of the wrench, ``|S (G f - W)|`` [N]."""

    forces: np.ndarray
    status: str
    residual: float


def _tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An orthonormal tangent basis of unit normal ``n``."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = a - (a @ n) * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


_ANGLES = 2.0 * np.pi * np.arange(FACETS) / FACETS
_COS_FACET = float(np.cos(np.pi / FACETS))


def contact_map(r: np.ndarray) -> np.ndarray:
    """``G`` (6, 3n) of feet at ``r`` (n, 3) from the CoM: wrench = G f (force; moment)."""
    n = len(r)
    G = np.zeros((6, 3 * n))
    G[0, 0::3] = G[1, 1::3] = G[2, 2::3] = 1.0
    G[3, 1::3], G[3, 2::3] = -r[:, 2], r[:, 1]
    G[4, 0::3], G[4, 2::3] = r[:, 2], -r[:, 0]
    G[5, 0::3], G[5, 1::3] = -r[:, 1], r[:, 0]
    return G


def moment_lever(G: np.ndarray) -> float:
    """The lever [m] that turns ``G``'s moment rows into forces (their RMS entry times sqrt 3),
    so newtons and newton-metres weigh alike in a least-squares wrench."""
    return max(float(np.sqrt(np.mean(G[3:] ** 2) * 3.0)), 1e-3)


_ROWS_CACHE: dict[tuple[bytes, float], np.ndarray] = {}


def friction_rows(normal: np.ndarray, mu: float, f_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``C f >= b`` of one contact (``f`` (3,)): ``n.f >= f_min`` and the inscribed
    :data:`FACETS`-gon of the cone ``|f_t| <= CONE_SAFETY mu n.f``. Returns (C (1+N, 3), b).
    (A contact keeps its normal and μ for its whole stance: the rows are cached.)"""
    normal = np.asarray(normal, float)
    key = (normal.tobytes(), float(mu))
    C = _ROWS_CACHE.get(key)
    if C is None:
        if len(_ROWS_CACHE) > 4096:
            _ROWS_CACHE.clear()
        t1, t2 = _tangents(normal)
        d = np.cos(_ANGLES)[:, None] * t1 + np.sin(_ANGLES)[:, None] * t2  # (N, 3)
        C = np.vstack([normal, CONE_SAFETY * mu * _COS_FACET * normal[None, :] - d])
        _ROWS_CACHE[key] = C
    b = np.zeros(1 + FACETS)
    b[0] = f_min
    return C, b


def in_cone(force: np.ndarray, normal: np.ndarray, mu: float, tol: float = 1e-6) -> bool:
    """Whether ``force`` (3,) lies inside the friction cone ``|f_t| <= mu f_n`` (``f_n >= 0``)."""
    fn = float(force @ normal)
    ft = force - fn * normal
    return fn >= -tol and float(np.linalg.norm(ft)) <= mu * fn + tol


def solve_stance(
    r: np.ndarray,
    wrench: np.ndarray,
    f_ref: np.ndarray,
    normals: np.ndarray,
    mus: np.ndarray,
    f_min: float,
    jacobians: list[np.ndarray] | None = None,
    bias: list[np.ndarray] | None = None,
    tau_max: list[np.ndarray] | None = None,
    f_max: np.ndarray | None = None,
) -> StanceSolution:
    """Solve the stance QP of the module docstring for ``n`` loaded feet.

    Args:
        r: contact points from the CoM [m], (n, 3).
        wrench: desired centroidal wrench (force [N]; moment about the CoM [N m]), (6,).
        f_ref: the plan's forces on those feet [N], (n, 3).
        normals: unit contact normals (n, 3); mus: friction coefficients (n,).
        f_min: smallest normal force [N].
        jacobians: per foot its translational Jacobian on the leg's joints (3, n_j);
            bias: the leg's ``qfrc_bias`` (n_j,); tau_max: its effort limits (n_j,). All three
            or none (no torque rows).
        f_max: largest normal force per foot [N], (n,) (``inf``: none); a foot that has just
            touched down takes its load gradually (:mod:`sim.controller`).
    """
    n = len(r)
    G = contact_map(r)
    lever = moment_lever(G)
    s = np.array([1.0, 1.0, 1.0, 1.0 / lever, 1.0 / lever, 1.0 / lever])
    Gs, Ws = G * s[:, None], wrench * s
    H = 2.0 * (Gs.T @ Gs + ALPHA * np.eye(3 * n))
    a = 2.0 * (Gs.T @ Ws + ALPHA * f_ref.reshape(-1))
    m = 1 + FACETS
    C_fr, b_fr = np.zeros((m * n, 3 * n)), np.zeros(m * n)
    for e in range(n):
        C, b = friction_rows(normals[e], float(mus[e]), f_min)
        C_fr[m * e : m * e + m, 3 * e : 3 * e + 3] = C
        b_fr[m * e : m * e + m] = b
    if f_max is not None and np.any(np.isfinite(f_max)):
        capped = np.flatnonzero(np.isfinite(f_max))
        C_cap = np.zeros((len(capped), 3 * n))
        for i, e in enumerate(capped):
            C_cap[i, 3 * e : 3 * e + 3] = -normals[e]  # -n.f >= -f_max
        C_fr = np.vstack([C_fr, C_cap])
        b_fr = np.concatenate([b_fr, -np.maximum(f_max[capped], 2.0 * f_min + 1e-3)])
    C_tq, b_tq = None, None
    if jacobians is not None and bias is not None and tau_max is not None:
        nj = [J.shape[1] for J in jacobians]
        C_tq, b_tq = np.zeros((2 * sum(nj), 3 * n)), np.zeros(2 * sum(nj))
        i = 0
        for e in range(n):
            J, h, tm, k = jacobians[e], bias[e], TORQUE_SAFETY * tau_max[e], nj[e]
            C_tq[i : i + k, 3 * e : 3 * e + 3] = J.T  # J^T f >= h - tau_max
            C_tq[i + k : i + 2 * k, 3 * e : 3 * e + 3] = -J.T  # -J^T f >= -h - tau_max
            b_tq[i : i + k], b_tq[i + k : i + 2 * k] = h - tm, -h - tm
            i += 2 * k
    attempts = []
    if C_tq is not None:
        attempts.append(("qp", np.vstack([C_fr, C_tq]), np.concatenate([b_fr, b_tq])))
    attempts.append(("qp_no_torque" if C_tq is not None else "qp", C_fr, b_fr))
    for status, C, b in attempts:
        try:
            f = quadprog.solve_qp(H, a, C.T, b, 0)[0]
        except ValueError:  # "constraints are inconsistent, no solution"
            continue
        res = float(np.linalg.norm(Gs @ f - Ws))
        return StanceSolution(f.reshape(n, 3), status, res)
    return StanceSolution(np.zeros((n, 3)), "infeasible", float(np.linalg.norm(Ws)))
