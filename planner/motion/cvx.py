"""The same motion SOCP (eq. 4.8–4.10) written naturally in cvxpy, with DPP Parameters.

Not used by the planner: it is the independent statement of the formulation the tests compare
:mod:`planner.motion.problem`'s hand-assembled matrices against (same optimum), and the
benchmark's measure of what cvxpy compilation would cost (bench/motion.py). Parameters (r*,
normalised facets, nominal heights, rest positions) make a re-solve with new numbers skip
recompilation when the stance structure (knots, facet counts) is unchanged.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.cwc import GRAVITY
from planner.motion.problem import OMEGAS


class CvxMotion:
    """cvxpy problem for a given structure: K knots, facet and equality counts per knot."""

    @classmethod
    def for_schedule(cls, schedule, cwcs, mass: float, params) -> CvxMotion:
        """The problem for a motion schedule, its per-knot stance cones and the stage-2 params."""
        p = params
        return cls(
            schedule.n_knots,
            [c.n_facets for c in cwcs],
            [c.E.shape[0] for c in cwcs],
            mass,
            p.dt,
            (
                p.weight_angular,
                p.weight_acceleration,
                p.weight_margin,
                p.weight_worst_margin * schedule.n_knots,
                p.weight_jerk,
            ),
            p.com_ellipsoid,
            p.height_band,
        )

    def __init__(
        self,
        K: int,
        n_facets: list[int],
        n_eq: list[int],
        mass: float,
        dt: float,
        weights: tuple[float, ...],
        semi_axes,
        band: float,
    ):
        g0 = -float(GRAVITY[2])
        self.r = cp.Variable((K, 3))
        self.v = cp.Variable((K, 3))
        self.a = cp.Variable((K, 3))
        self.kO = cp.Variable((K, 3))
        self.kd = cp.Variable((K, 3))
        self.eps = cp.Variable(K)
        self.s = cp.Variable(K)
        self.r_star = cp.Parameter((K, 3))
        self.radius = cp.Parameter(3, pos=True)  # inverse semi-axes of the CoM set [1/m]
        self.r_star_scaled = cp.Parameter((K, 3))  # radius * r*, kept apart for DPP
        self.z_nom = cp.Parameter(K)
        self.r0 = cp.Parameter(3)
        self.rN = cp.Parameter(3)
        self.eps_L = cp.Parameter()
        self.facets = [cp.Parameter((max(n, 1), 6)) for n in n_facets]
        self.eqs = [cp.Parameter((n, 6)) if n else None for n in n_eq]
        r, v, a, kO, kd = self.r, self.v, self.a, self.kO, self.kd
        cons = [
            r[1:] == r[:-1] + dt * v[:-1] + dt * dt * (a[:-1] / 3 + a[1:] / 6),
            v[1:] == v[:-1] + dt * (a[:-1] + a[1:]) / 2,
            kO[1:] == kO[:-1] + dt * (kd[:-1] + kd[1:]) / 2,
            r[0] == self.r0,
            r[K - 1] == self.rN,
            v[0] == 0,
            v[K - 1] == 0,
            a[0] == 0,
            a[K - 1] == 0,
            kO[0] == 0,
            kO[K - 1] == 0,
            kd[0] == 0,
            kd[K - 1] == 0,
            cp.abs(r[:, 2] - self.z_nom) <= band,
            self.eps >= self.eps_L,
        ]
        L = np.diag(semi_axes)
        for k in range(K):
            f = mass * a[k] - mass * GRAVITY
            tau = kd[k] + mass * g0 * cp.hstack([r[k, 1], -r[k, 0], 0.0])
            w = cp.hstack([f, tau])
            cons.append(self.eps[k] <= -(self.facets[k] @ w))
            if self.eqs[k] is not None:
                cons.append(self.eqs[k] @ w == 0)
            for om in OMEGAS:
                Wx = np.array([[0, -om[2], om[1]], [om[2], 0, -om[0]], [-om[1], om[0], 0]])
                rs = self.r_star[k]
                rxw = cp.hstack(
                    [
                        rs[1] * om[2] - rs[2] * om[1],
                        rs[2] * om[0] - rs[0] * om[2],
                        rs[0] * om[1] - rs[1] * om[0],
                    ]
                )
                cons.append(
                    om @ kO[k] + mass * (rxw @ v[k]) + mass * cp.norm(L @ Wx @ v[k]) <= self.s[k]
                )
            cons.append(cp.norm(cp.multiply(self.radius, r[k]) - self.r_star_scaled[k]) <= 1)
        # c_min: max-min term (problem.worst_margin); c_j: CoM jerk (problem.objective)
        c_k, c_a, c_e, c_min, c_j = (*weights, 0.0)[:5]
        eps_min = cp.Variable()
        cons.append(self.eps >= eps_min)
        obj = (
            c_k * cp.sum_squares(self.s)
            + c_a * cp.sum_squares(a)
            - c_e * cp.sum(self.eps)
            - c_min * eps_min
        )
        if c_j > 0 and K > 1:
            obj = obj + c_j * cp.sum_squares((a[1:] - a[:-1]) / dt)
        self.problem = cp.Problem(cp.Minimize(obj), cons)

    def set(self, r_star, radius, z_nom, r0, rN, eps_L, facets, eqs) -> None:
        self.r_star.value = np.asarray(r_star)
        self.radius.value = 1.0 / np.broadcast_to(np.asarray(radius, dtype=float), 3)
        self.r_star_scaled.value = self.radius.value[None, :] * np.asarray(r_star)
        self.z_nom.value = np.asarray(z_nom)
        self.r0.value, self.rN.value = np.asarray(r0), np.asarray(rN)
        self.eps_L.value = float(eps_L)
        for p, A in zip(self.facets, facets):
            p.value = A
        for p, E in zip(self.eqs, eqs):
            if p is not None:
                p.value = E

    def solve(self, **kw) -> float:
        return float(self.problem.solve(solver=cp.CLARABEL, **kw))
