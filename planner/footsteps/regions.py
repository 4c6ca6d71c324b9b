"""Region assignment (thesis §3.2.2, eq. 3.7–3.8): every foothold on one convex region.

``Σ_r H_ir = 1`` (eq. 3.7) and ``H_ir ⇒ A_r f_i ≤ b_r`` (eq. 3.8), the foothold also on the
region's plane (``z = a x + b y + c`` per region). Two formulations of the implication:

* ``"hull"`` — convex-hull (disaggregated) form: ``f_i = Σ_r x_ir``, ``A_r x_ir ≤ b_r H_ir``,
  ``x_ir,z = a_r x_ir,x + b_r x_ir,y + c_r H_ir``; its LP relaxation is the convex hull of the
  union of the regions, the tightest possible.
* ``"bigm"`` — thesis form, ``A_r f_i ≤ b_r + M_r (1 - H_ir)`` with ``M_r`` per row the largest
  violation over the bounding box of the step's candidate regions (tight, not a guess). The
  default: with few candidate regions per step (pruning) SCIP solved it faster than the hull
  form in every case measured (BENCHMARKS.md, "what helped").

Only the step's candidate regions (pruned by reachability, :mod:`.structure`) get a binary.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def region_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    cons: list[cp.Constraint] = []
    for i, cand in enumerate(st.candidates):
        fi = v.f[i]
        if len(cand) == 1:
            reg = st.regions[cand[0]]
            a, b, c = reg.plane_z
            cons += [reg.A_xy @ fi[:2] <= reg.b_xy, fi[2] == a * fi[0] + b * fi[1] + c]
            continue
        H = v.H[i]
        assert H is not None
        cons.append(cp.sum(H) == 1)  # eq. 3.7
        if st.params.region_formulation == "hull":
            cons += _hull(fi, H, [st.regions[r] for r in cand])
        else:
            cons += _bigm(fi, H, [st.regions[r] for r in cand], st.bbox[i], st.zrange[i])
    return cons


def _hull(fi, H, regs) -> list[cp.Constraint]:
    R = len(regs)
    X = cp.Variable((R, 3))
    rows_A, rows_b, rows_h = [], [], []
    for r, reg in enumerate(regs):
        blk = np.zeros((len(reg.b_xy), 2 * R))
        blk[:, 2 * r : 2 * r + 2] = reg.A_xy
        rows_A.append(blk)
        hb = np.zeros((len(reg.b_xy), R))
        hb[:, r] = reg.b_xy
        rows_h.append(hb)
        rows_b.append(len(reg.b_xy))
    A = np.vstack(rows_A)
    Hb = np.vstack(rows_h)
    xy = cp.reshape(X[:, :2], (2 * R,), order="C")
    plane = np.array([reg.plane_z for reg in regs])  # (R, 3)
    return [
        cp.sum(X, axis=0) == fi,
        A @ xy <= Hb @ H,
        X[:, 2]
        == cp.multiply(plane[:, 0], X[:, 0])
        + cp.multiply(plane[:, 1], X[:, 1])
        + cp.multiply(plane[:, 2], H),
    ]


def _bigm(fi, H, regs, bbox, zrange) -> list[cp.Constraint]:
    corners = np.array(
        [[bbox[0], bbox[2]], [bbox[1], bbox[2]], [bbox[1], bbox[3]], [bbox[0], bbox[3]]]
    )
    cons = []
    for r, reg in enumerate(regs):
        viol = (corners @ reg.A_xy.T - reg.b_xy).max(axis=0)  # per row, over the box
        Mrow = np.maximum(viol, 0.0)
        cons.append(reg.A_xy @ fi[:2] <= reg.b_xy + Mrow * (1 - H[r]))
        a, b, c = reg.plane_z
        pz = corners @ np.array([a, b]) + c
        Mz = max(zrange[1] - pz.min(), pz.max() - zrange[0], 0.0)
        resid = fi[2] - (a * fi[0] + b * fi[1] + c)
        cons += [resid <= Mz * (1 - H[r]), -resid <= Mz * (1 - H[r])]
    return cons
