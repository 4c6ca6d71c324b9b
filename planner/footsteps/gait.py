"""Gait matrix (thesis §4.2.1, eq. 4.1–4.2) and the support rule.

``T_ij = 1`` puts step ``i`` in phase ``j``. Each executed step gets exactly one phase, a
trimmed one none: ``Σ_j T_ij = 1 - t_i`` (eq. 4.1 with trimming). The thesis asks that each
cycle of n_l steps be completed before the next begins and that a leg's phases increase
(eq. 4.2, ``t_j > t_j-n``); we give each cycle its own block of ``B`` phases (``B = n_l``
by default, so a one-leg-at-a-time crawl fits), which implies eq. 4.2 and keeps ``N·B``
binaries instead of ``N²``. Empty phases are dropped when the plan is read out.

Support (thesis: "some support configurations may be impossible"), robot-generic:

* no two neighbouring legs (adjacent around the trunk, :func:`.structure.neighbour_pairs`)
  swing in the same phase — a quadruped may only swing a diagonal pair (a trot), a hexapod
  at most an alternating tripod;
* at least ``min_stance`` legs stay on the ground in every phase (2 for a quadruped, 3 for a
  hexapod by default);
* symmetry breaking: a cycle's phase ``j+1`` is used only if phase ``j`` is.
"""

from __future__ import annotations

import cvxpy as cp

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def gait_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    n, N = st.n, st.N
    eq41: cp.Constraint = cp.sum(v.T, axis=1) == 1 - v.t  # type: ignore[assignment]  # eq. 4.1
    cons: list[cp.Constraint] = [eq41]
    for m in range(st.M):
        i0, i1 = m * n, min((m + 1) * n, N)
        blk = v.T[i0:i1]
        cols = cp.sum(blk, axis=0)
        cons.append(cols <= n - st.min_stance)
        for a, b in st.neighbours:
            if i0 + a < i1 and i0 + b < i1:
                cons.append(v.T[i0 + a] + v.T[i0 + b] <= 1)
        if st.phases > 1:
            cons.append(cols[1:] <= n * cols[:-1])
    return cons
