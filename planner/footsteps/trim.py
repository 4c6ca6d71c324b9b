"""Trimming (thesis §3.2.4, eq. 3.13) and its symmetry breaking.

The horizon holds ``N`` steps; the plan uses as many as it needs. A trimmed step does not
move its foot: ``t_i ⇒ f_i = f_i-n`` (big-M, ``M`` = the step bound implied by the reach
constraints for x, y and ``Δz_max`` for z). With the symmetry breaking ``t_i ≤ t_i+n`` (a
leg that stops stays stopped) every trimmed step equals that leg's final foothold, which is
the thesis' ``t_i ⇒ f_i = g_leg(i)``, and the many equivalent placements of trimmed steps
inside the horizon are cut away.

A cycle whose steps are all trimmed keeps the trunk yaw of the cycle before it
(``|θ_m - θ_m-1| ≤ Δθ_max Σ_{i ∈ m} (1 - t_i)``), so the plan's last executed yaw is the
one the goal cost and the final reach constraints see.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def trim_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    n, N = st.n, st.N
    Mx = np.array([[float(st.step_bound.max()), float(st.step_bound.max()), st.dz_max]])
    slack = cp.reshape(1 - v.t, (N, 1), order="C") @ Mx  # (N, 3)
    d = v.f - v.F[:N]
    cons = [d <= slack, -d <= slack]
    # t = 0 before st.trim_from (the goal is not reachable before, params.trim_reach_factor):
    # a Parameter mask, so chunks with different windows share one problem
    cons.append(v.t <= v.trim_free)
    if N > n:
        cons.append(v.t[:-n] <= v.t[n:])  # symmetry breaking
    rate = st.params.yaw_rate_max
    for m in range(1, st.M):
        moving = cp.sum(1 - v.t[m * n : min((m + 1) * n, N)])
        cons.append(cp.abs(v.theta[m] - v.theta[m - 1]) <= rate * moving)
    return cons
