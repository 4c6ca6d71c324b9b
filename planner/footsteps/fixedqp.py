"""The polish QP with its integers fixed, reduced before Clarabel sees it (issue 11).

Why. Every first answer (:mod:`.first`) and every polish after an MIQP (:mod:`.polish`) is the
chunk's relaxed problem with all binaries fixed by equalities. cvxpy hands Clarabel the whole
of it: the fixed columns, the big-M rows of every region a step did not choose, and, in the
reach and stance families' convex-hull form over the yaw segments (:func:`.reach.box_rows`),
the disaggregated copy of every segment a cycle did not select. On the studio's default
scenario that is 2759 rows × 649 columns for an 8-step chunk, of which ~40 % say nothing once
the integers are known; 24 such QPs were 1.0 s of its 2.6 s first plan (26 ms in Clarabel,
17 ms in cvxpy each; BENCHMARKS.md, "Anytime stage 1").

What. Clarabel gets the same QP over the free columns only:

1. the fixed columns are substituted (``b ← b − A_F x_F``, ``q ← q + P_CF x_F``);
2. a disaggregated segment copy ``W_q`` of a segment the cycle did not select is fixed to 0:
   its rows ``G_q W_q ≤ h_q σ_q`` hold both ``Rᵀ W_q ≤ 0`` and ``−Rᵀ W_q ≤ 0`` at ``σ_q = 0``,
   so ``W_q = 0`` exactly (not a bound, the only point);
3. rows left with no free column are dropped after checking them: one that fails (a region
   outside the step's mask, a gait row the template breaks) proves the integer choice
   infeasible without a solve;
4. inequality rows that hold at every point of the footholds' bounding boxes (``st.bbox``,
   ``st.zrange``: the boxes of the steps' allowed regions, which the big-M values are computed
   over, regions.py) are dropped: the big-M rows of the regions not chosen. They are redundant
   because the chosen region's rows, kept, put the foothold inside its region, inside that box.
   The solution is checked against every dropped row anyway; a violation (a box that did not
   hold) re-solves the whole problem through cvxpy, so the reduction can cost time, never
   correctness.

The solution is written into the problem's variables as cvxpy's inversion chain would
(each variable's column-major slice of the solver's vector; ``Problem.unpack_results`` itself
where a variable is not a plain column of the data), so the variables read exactly as after
``Problem.solve``; the problem's own status and value are not updated (nothing reads them).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from types import SimpleNamespace

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from planner import conic
from planner.footsteps.solver import CANON_BACKEND

#: a cycle's disaggregated segment copies in the convex-hull form (reach.box_rows)
SEGMENT_COPY = re.compile(r"^segw(\d+)$")
#: feasibility tolerance of a row left without free columns (data, not iterates) [-]
ROW_TOL = 1e-7
#: tolerance of the check of the dropped rows at the solution [m]
DROP_TOL = 1e-6
#: Clarabel's tolerances for every fixed-integer QP, reduced or whole (conic.tight_options).
#: The polish term makes the QP strictly convex, but weakly: at Clarabel's default 1e-8 a
#: foothold moved by up to 0.24 mm between the reduced and the whole problem (the hexapod's
#: stones, first chunk), more than the fingerprints' 0.2 mm tolerance; at 1e-10 by 2e-6 m, for
#: ~10 % more iterations (measured 2026-12-18)
FIXED_QP_TOL = 1e-10


@dataclass
class ReduceStats:
    """What the reductions of one polish problem did (a statistic, and the tests' view)."""

    solves: int = 0  # reduced solves (Clarabel on the reduced data)
    proven_infeasible: int = 0  # integer choices refuted by a row without free columns
    fallbacks: int = 0  # solves that went through cvxpy's whole problem instead
    rows: list[tuple[int, int]] = field(default_factory=list)  # (rows before, after), last few
    solved_rows: int = 0  # rows of every reduced QP Clarabel solved, in all (a work count)


class Reducer:
    """The column maps of one polish QP (fixed once per compiled problem)."""

    def __init__(self, problem: cp.Problem, fixed: list[tuple[cp.Variable, cp.Parameter]],
                 f: cp.Variable, seg: cp.Variable | None) -> None:  # fmt: skip
        self.problem, self.fixed, self.f, self.seg = problem, fixed, f, seg
        self.stats = ReduceStats()
        self._copies = [
            (int(m.group(1)), x)
            for x in problem.variables()
            if (m := SEGMENT_COPY.match(x.name())) is not None
        ]

    def _offsets_of(self, inverse_data) -> dict[int, int] | None:
        """Each variable's first column in the solver's data (the matrix-stuffing step of
        cvxpy's chain: the one whose map holds the original footholds ``f``)."""
        for d in inverse_data:
            offs = getattr(d, "var_offsets", None)
            if offs and hasattr(d, "minimize") and self.f.id in offs:
                return offs
        return None

    def solve(self, bounds: tuple[np.ndarray, np.ndarray] | None) -> str | None:
        """Solve the QP with the fixed Parameters' values; ``""`` when it has a point,
        ``"infeasible"`` when the integers are refuted or Clarabel proves it, None where the
        reduction does not apply or its answer did not check out (the caller solves the
        whole problem). ``bounds``: (lo, hi) of the footholds ``f`` (N, 3) [m]."""
        data, chain, inv = self.problem.get_problem_data(
            cp.CLARABEL, canon_backend=CANON_BACKEND, solver_opts={}
        )
        dims = data["dims"]
        if dims.soc or dims.exp or dims.psd or dims.p3d:
            return None
        offs = self._offsets_of(inv)
        if offs is None:
            return None
        A = sp.csc_matrix(data["A"])
        b = np.asarray(data["b"], dtype=float)
        q = np.asarray(data["c"], dtype=float)
        n = A.shape[1]
        P = sp.csc_matrix(data["P"]) if data.get("P") is not None else sp.csc_matrix((n, n))
        fixed = np.zeros(n, dtype=bool)
        xf = np.zeros(n)
        for x, p in self.fixed:
            if x.id not in offs or p.value is None:
                return None
            o = offs[x.id]
            fixed[o : o + x.size] = True
            xf[o : o + x.size] = np.asarray(p.value, dtype=float).flatten(order="F")
        seg_val = None  # the yaw-segment selectors the cycles use (M, S)
        if self.seg is not None:
            seg_fix = next((p for x, p in self.fixed if x is self.seg), None)
            seg_val = None if seg_fix is None else np.asarray(seg_fix.value, dtype=float)
        if seg_val is not None:
            for m, x in self._copies:  # x: (K, 2), column-major offsets
                if x.id not in offs or m >= seg_val.shape[0]:
                    continue
                K = x.shape[0]
                o = offs[x.id]
                for k in np.flatnonzero(seg_val[m] < 0.5):
                    fixed[[o + k, o + k + K]] = True  # xf stays 0
        free = ~fixed
        b2 = b - A[:, fixed] @ xf[fixed]
        A2 = A[:, free].tocsr()
        q2 = q[free] + P[free][:, fixed] @ xf[fixed]
        P2 = P[free][:, free]
        nz = int(dims.zero)
        empty = np.diff(A2.indptr) == 0
        bad = np.concatenate([np.abs(b2[:nz]) > ROW_TOL * np.maximum(1.0, np.abs(b[:nz])),
                              b2[nz:] < -ROW_TOL * np.maximum(1.0, np.abs(b[nz:]))])  # fmt: skip
        if np.any(empty & bad):
            self.stats.proven_infeasible += 1
            return "infeasible"
        drop = empty.copy()
        if bounds is not None and self.f.id in offs:
            lo = np.full(n, -np.inf)
            hi = np.full(n, np.inf)
            o = offs[self.f.id]
            lo[o : o + self.f.size] = np.asarray(bounds[0], dtype=float).flatten(order="F")
            hi[o : o + self.f.size] = np.asarray(bounds[1], dtype=float).flatten(order="F")
            lo, hi = lo[free], hi[free]
            Ap, An = A2.maximum(0), A2.minimum(0)
            # the largest activity of each row over the boxes; a column without a bound makes
            # it infinite (its coefficient times +-inf), and such rows are kept
            cols_inf = (~np.isfinite(hi)) | (~np.isfinite(lo))
            unbounded = (abs(A2) @ cols_inf.astype(float)) > 0
            most = Ap @ np.where(np.isfinite(hi), hi, 0.0) + An @ np.where(np.isfinite(lo), lo, 0.0)
            redundant = ~unbounded & (most <= b2 - 1e-9)
            redundant[:nz] = False
            drop |= redundant
        keep = ~drop
        kz = int(keep[:nz].sum())
        sol = conic.solve(
            P2, q2, A2[keep], b2[keep], conic.cones(kz, int(keep.sum()) - kz), tol=FIXED_QP_TOL
        )
        self.stats.rows = ([*self.stats.rows, (A.shape[0], int(keep.sum()))])[-8:]
        self.stats.solved_rows += int(keep.sum())
        if sol.status == "infeasible":
            self.stats.solves += 1
            return "infeasible"
        if sol.x is None:
            return None
        dropped = drop & ~empty
        if np.any(A2[dropped] @ sol.x > b2[dropped] + DROP_TOL):
            return None
        x = xf.copy()
        x[free] = sol.x
        obj = 0.5 * float(x @ (P @ x)) + float(q @ x)
        self.stats.solves += 1
        if self._assign(x, offs, inv):
            return ""
        raw = SimpleNamespace(status=sol.solver_status, x=x, z=None, s=None, obj_val=obj,
                              solve_time=sol.solve_s, iterations=sol.iterations)  # fmt: skip
        with warnings.catch_warnings():  # "may be inaccurate" on AlmostSolved: its status
            # says so (conic.py); the whole problem's solve silences it the same way
            warnings.simplefilter("ignore", UserWarning)
            self.problem.unpack_results(raw, chain, inv)
        return ""

    def _assign(self, x: np.ndarray, offs: dict[int, int], inverse_data) -> bool:
        """Set every variable of the problem from the solver's vector ``x`` as cvxpy's
        inversion chain would: a plain variable is the column-major slice at its offset; a
        ``nonneg`` one (``beta``, ``crowd``) was replaced by cvxpy's attribute reduction with
        a plain copy, whose slice it reads projected (``Leaf.project``, as
        ``cvx_attr2constr.recover_value_for_leaf`` does). False, nothing set, where a
        variable is neither (the caller then unpacks through cvxpy). This skips the chain's
        evaluation of the whole objective (the polish term included), which nothing reads:
        7 ms of a 25 ms first-answer QP."""
        columns = self._column_ids(offs, inverse_data)
        if columns is None:
            return False
        for v, cid, project in columns:
            o = offs[cid]
            val = x[o : o + v.size].reshape(v.shape, order="F")
            v.save_value(v.project(val) if project else val)  # as Problem.unpack does
        return True

    def _column_ids(self, offs: dict[int, int], inverse_data) -> list | None:
        """``[(variable, id of its columns in the data, project?)]``, or None (above)."""
        new_of: dict = {}
        for d in inverse_data:  # the attribute reduction's (id2new_var, id2old_var, cons)
            if isinstance(d, tuple) and len(d) == 3 and isinstance(d[0], dict):
                new_of.update(d[0])
        out = []
        for v in self.problem.variables():
            attrs = {k for k, a in v.attributes.items() if not (a is None or a is False)}
            if not attrs and v.id in offs:
                out.append((v, v.id, False))
            elif attrs <= {"nonneg", "nonpos"} and v.id in new_of and new_of[v.id].id in offs:
                out.append((v, new_of[v.id].id, True))
            else:
                return None
        return out
