"""Contact forces that realise a planned wrench (thesis eq. 2.4, 2.6–2.7).

Per knot, the least-squares forces ``min Σ_i |f_i|² + ρ |λ|²`` with ``f_i = Σ_j λ_ij e_ij``,
``λ ≥ 0`` (inside the inscribed linearised cones, hence inside the exact cones) and
``Σ_ij λ_ij w_ij = w`` (eq. 2.6–2.7: the forces produce the planned contact wrench about the
origin). For a degenerate stance the equality is imposed in the generators' span (the planned
wrench satisfies the cone's equality rows, so nothing is lost). All knots are solved as one
block-diagonal Clarabel QP.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from planner import conic
from planner.cwc import RANK_TOL, cached_edges, contact_wrench_generators

REG = 1e-6  # ρ, makes the QP strictly convex [-]


def recover_forces(
    positions: list[np.ndarray],
    normals: list[np.ndarray],
    mus: list[list[float]],
    wrenches: np.ndarray,
    n_edges: int,
    limits: list | None = None,
) -> tuple[list[np.ndarray], bool]:
    """Forces (n_c, 3) per knot reproducing ``wrenches[k]`` (origin, (K, 6)); and whether the
    solver reported success. ``limits``: per knot and contact ``(T (n_j, 3), τ (n_j,))``, the
    torque rows ``|T f| ≤ τ`` the forces keep (planner/motion/actuation.py)."""
    Pr, Pc, Pv = [], [], []  # upper-triangular Hessian entries
    Ar, Ac, Av, b_eq = [], [], [], []
    edges_all, sizes = [], []
    Tr, Tc, Tv, b_tau = [], [], [], []
    off = row = trow = 0
    for k, (P, N, mu, w) in enumerate(zip(positions, normals, mus, wrenches)):
        W = contact_wrench_generators(P, N, mu, n_edges)
        m = W.shape[1]
        U, s, _ = np.linalg.svd(W)
        Ur = U[:, : int(np.sum(s > RANK_TOL * s[0]))]
        Aw = Ur.T @ W  # (r, m) equality rows in the span
        ii, jj = np.nonzero(np.ones_like(Aw, dtype=bool))
        Ar.append(row + ii)
        Ac.append(off + jj)
        Av.append(Aw[ii, jj])
        b_eq.append(Ur.T @ w)
        E = [cached_edges(tuple(n), float(x), n_edges) for n, x in zip(N, mu)]
        edges_all.append(E)
        for i, e in enumerate(E):  # 2 e eᵀ per contact block, upper triangle
            H = 2 * e @ e.T + 2 * REG * np.eye(n_edges)
            iu, ju = np.triu_indices(n_edges)
            Pr.append(off + i * n_edges + iu)
            Pc.append(off + i * n_edges + ju)
            Pv.append(H[iu, ju])
            if limits is not None:
                T, tau = limits[k][i]
                M = np.asarray(T) @ e.T  # (n_j, n_e)
                for sign in (1.0, -1.0):
                    ii, jj = np.nonzero(np.ones_like(M, dtype=bool))
                    Tr.append(trow + ii)
                    Tc.append(off + i * n_edges + jj)
                    Tv.append(sign * M[ii, jj])
                    b_tau.append(np.asarray(tau, dtype=float))
                    trow += M.shape[0]
        sizes.append(m)
        off += m
        row += Aw.shape[0]
    n = off
    Pm = sp.csc_matrix((np.concatenate(Pv), (np.concatenate(Pr), np.concatenate(Pc))), (n, n))
    Aeq = sp.csc_matrix((np.concatenate(Av), (np.concatenate(Ar), np.concatenate(Ac))), (row, n))
    blocks, rhs = [Aeq, -sp.eye(n)], [np.concatenate(b_eq), np.zeros(n)]
    if trow:
        cat = np.concatenate
        blocks.append(sp.csc_matrix((cat(Tv), (cat(Tr), cat(Tc))), (trow, n)))
        rhs.append(cat(b_tau))
    A = sp.vstack(blocks, format="csc")
    b = np.concatenate(rhs)
    sol = conic.solve(Pm, np.zeros(n), A, b, conic.cones(Aeq.shape[0], n + trow))
    ok = sol.status == "optimal"
    lam = np.maximum(sol.x, 0.0) if sol.x is not None else np.zeros(n)
    out, off = [], 0
    for E, m in zip(edges_all, sizes):
        lk = lam[off : off + m]
        ne = n_edges
        out.append(np.array([lk[i * ne : (i + 1) * ne] @ e for i, e in enumerate(E)]))
        off += m
    return out, ok
