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

Every step has a selector per region of the terrain; the regions a step may use (pruned by
reachability, :mod:`.structure`) are a Parameter mask ``H ≤ allowed`` (the others are fixed to
0 by SCIP's presolve), and the big-M bounds are Parameters set from the bounding box of the
step's allowed regions, so the chunks of one walk share one compiled problem.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def _column(x: cp.Expression, width: int) -> cp.Expression:
    """(N,) expression repeated into (N, width) columns."""
    return cp.reshape(x, (x.shape[0], 1), order="C") @ np.ones((1, width))


def region_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    f = v.f
    if v.H is None:  # one region: every foothold on it
        reg = st.regions[0]
        a, b, c = reg.plane_z
        return [f[:, :2] @ reg.A_xy.T <= reg.b_xy[None, :],
                f[:, 2] == a * f[:, 0] + b * f[:, 1] + c]  # fmt: skip
    H = v.H
    cons: list[cp.Constraint] = [cp.sum(H, axis=1) == 1, H <= v.allowed]  # type: ignore[assignment]  # eq. 3.7
    if st.params.region_formulation == "hull":
        return cons + _hull(v, st)
    return cons + _bigm(v, st)


def _hull(v: Variables, st: Structure) -> list[cp.Constraint]:
    """``f_i = Σ_r x_ir``, ``A_r x_ir ≤ b_r H_ir``, ``x_ir`` on region r's plane scaled by H."""
    N = st.N
    H = v.H
    assert H is not None
    X = [cp.Variable((N, 3), name=f"hull{r}") for r in range(len(st.regions))]
    cons: list[cp.Constraint] = [sum(X) == v.f]  # type: ignore[arg-type]
    for r, reg in enumerate(st.regions):
        a, b, c = reg.plane_z
        Hr = cp.reshape(H[:, r], (N, 1), order="C")
        cons += [
            X[r][:, :2] @ reg.A_xy.T <= Hr @ reg.b_xy[None, :],
            X[r][:, 2] == a * X[r][:, 0] + b * X[r][:, 1] + c * H[:, r],
        ]
    return cons


def _bigm(v: Variables, st: Structure) -> list[cp.Constraint]:
    """``A_r f_i ≤ b_r + M_ir (1 - H_ir)`` and the plane within ``± M^z_ir (1 - H_ir)``."""
    H = v.H
    assert H is not None
    f = v.f
    cons: list[cp.Constraint] = []
    for r, reg in enumerate(st.regions):
        off = 1 - H[:, r]
        cons.append(
            f[:, :2] @ reg.A_xy.T
            <= reg.b_xy[None, :] + cp.multiply(v.bigm_xy[r], _column(off, len(reg.b_xy)))
        )
        a, b, c = reg.plane_z
        resid = f[:, 2] - (a * f[:, 0] + b * f[:, 1] + c)
        slack = cp.multiply(v.bigm_z[:, r], off)
        cons += [resid <= slack, -resid <= slack]
    return cons


def bigm_values(st: Structure) -> tuple[list[np.ndarray], np.ndarray]:
    """The big-M Parameters' values: per region ``r`` an (N, rows) array, the largest
    violation of each of its rows over the bounding box of step ``i``'s allowed regions
    (tight, not a guess; valid for every region, allowed or not, since the foothold lies in
    that box), and (N, R) for the plane rows [m]."""
    N, R = st.N, len(st.regions)
    xy = [np.zeros((N, len(reg.b_xy))) for reg in st.regions]
    z = np.zeros((N, R))
    for i in range(N):
        bx = st.bbox[i]
        corners = np.array([[bx[0], bx[2]], [bx[1], bx[2]], [bx[1], bx[3]], [bx[0], bx[3]]])
        zlo, zhi = st.zrange[i]
        for r, reg in enumerate(st.regions):
            xy[r][i] = np.maximum((corners @ reg.A_xy.T - reg.b_xy).max(axis=0), 0.0)
            a, b, c = reg.plane_z
            pz = corners @ np.array([a, b]) + c
            z[i, r] = max(zhi - pz.min(), pz.max() - zlo, 0.0)
    return xy, z
