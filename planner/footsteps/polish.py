"""The continuous re-solve after the MIQP: integers fixed, a strictly convex QP (issue 17).

Why. With the region, yaw-segment, gait, trim and roughness binaries chosen, what is left of
the footstep problem is a convex QP, but not a strictly convex one: the objective (eq. 3.14–
3.16, 4.6–4.7) says nothing about, e.g., a foot's lateral position inside its reach box on a
straight walk, so any point of a flat face of the optimal set is optimal, and which one the
MIQP solver returns depends on its LP pivots -- hence on the last bits of the data
(docs/design-notes.md, "polish").

What. The same constraint families over the same variables with the binaries as continuous
variables fixed by equalities to the MIQP's (rounded) choice, the same objective plus

    w_polish Σ_i ‖ f_i,xy − c_i+1,xy − R(θ_m) p_k ‖²          (toward the nominal stance)

with ``c_i+1`` the centre of the stance step ``i`` lands in (eq. 3.2), ``R(θ_m) p_k`` the
leg's nominal offset at the cycle's yaw (eq. 3.3, the centre of its reach) and ``w_polish``
(:attr:`FootstepParams.polish_weight`) small against the stage's weights. This term makes the
QP strictly convex in every foothold (each planned foothold enters its own stance centre
with weight 1/n only; the start stance is fixed) and in the yaws (the yaw-reference cost), so
equal integer choices give equal footholds to solver tolerance, on any machine. It also moves
feet that the objective leaves free toward the middle of their reach instead of a vertex of
it (a margin for the tracking controller). Clarabel solves it (a QP, one thread,
planner/conic.py settings); the problem is compiled once per structure, like the MIQP, and
only its Parameters change between solves.

The polished objective (without the polish term) is reported beside the MIQP's; it is at most
``w_polish`` times the change of the polish term worse, and is often better (the MIQP solver
stops at its feasibility and gap tolerances).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from planner import conic
from planner.footsteps.fixedqp import FIXED_QP_TOL, Reducer
from planner.footsteps.reach import nominal_offset
from planner.footsteps.solver import CANON_BACKEND
from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def integer_variables(v: Variables) -> list[cp.Variable]:
    """The binaries of a :class:`Variables`, in a fixed order (polish fixes them)."""
    out = [x for x in (v.seg, v.seg_cos, v.H) if x is not None]
    return out + [v.t, v.T, v.dz_up, v.dz_down]


def nominal_stance_term(v: Variables, st: Structure) -> cp.Expression:
    """``Σ_i ‖f_i,xy − c_i+1,xy − R(θ_m) p_k‖²`` over the planned steps [m²] (module doc)."""
    n = st.n
    rows = []
    for i in range(st.N):
        k, e = i % n, i + 1
        m = st.stance_cycle(e)
        rows.append(v.F[i + n, :2] - v.C[e, :2] - nominal_offset(v, st, k, m))
    return cp.sum_squares(cp.hstack(rows))


@dataclass
class PolishProblem:
    """The compiled polish QP of one structure: its variables, the Parameters that fix the
    binaries, and the MIQP's objective over these variables (without the polish term)."""

    problem: cp.Problem
    v: Variables
    fixed: list[tuple[cp.Variable, cp.Parameter]]
    objective: cp.Expression
    reducer: Reducer | None = None
    #: (lo, hi) of the footholds (N, 3) [m] over the chunk's allowed regions (set per chunk by
    #: builder.compiled_polish); the reduction drops the rows they prove redundant
    bounds: tuple[np.ndarray, np.ndarray] | None = None

    def solve(self) -> str:
        """Solve the QP with the binaries as their Parameters hold them (Clarabel, one thread,
        compiled once): ``""`` when it has a point, else why not. The reduced QP of
        :mod:`.fixedqp` first; the whole problem through cvxpy where it does not apply."""
        if self.reducer is not None:
            got = self.reducer.solve(self.bounds)
            if got is not None:
                return got
            self.reducer.stats.fallbacks += 1
        return self.solve_whole()

    def solve_whole(self) -> str:
        """The whole QP through cvxpy (no reduction): ``""`` when it has a point."""
        try:
            with warnings.catch_warnings():  # "may be inaccurate": the status says so; cvxpy's
                # bound propagation warns on the NaN bounds of Parameter products (solver.py)
                warnings.simplefilter("ignore", UserWarning)
                warnings.simplefilter("ignore", RuntimeWarning)
                self.problem.solve(
                    solver=cp.CLARABEL,
                    max_threads=1,
                    canon_backend=CANON_BACKEND,
                    **conic.tight_options(FIXED_QP_TOL),
                )
        except cp.error.SolverError as e:  # type: ignore[attr-defined]
            return str(e)
        if self.problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self.v.f.value is None:
            return str(self.problem.status)
        return ""


@dataclass
class PolishOutcome:
    status: str  # "optimal" | "failed"
    message: str
    solve_time_s: float
    objective: float | None  # the MIQP objective at the polished point
    shift_m: float | None  # largest foothold move from the MIQP's point [m]


def build(st: Structure, v: Variables, cons: list, objective: cp.Expression,
          weight: float) -> PolishProblem:  # fmt: skip
    """Wrap the relaxed families of ``st`` (``v`` from ``make_variables(relaxed=True)``)."""
    fixed = []
    extra: list[cp.Constraint] = []
    for x in integer_variables(v):
        p = cp.Parameter(x.shape, name=f"fix_{x.name()}")
        fixed.append((x, p))
        extra.append(x == p)
    term = nominal_stance_term(v, st)
    prob = cp.Problem(cp.Minimize(objective + weight * term), cons + extra)
    return PolishProblem(prob, v, fixed, objective, Reducer(prob, fixed, v.f, v.seg))


def foothold_bounds(st: Structure) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi), each (N, 3) [m]: every step's foothold box, the bounding box of its allowed
    regions (``st.bbox``) and their height range (``st.zrange``) -- the box the big-M values
    are computed over (regions.bigm_values)."""
    bx = np.asarray(st.bbox, dtype=float).reshape(st.N, 4)
    z = np.asarray(st.zrange, dtype=float).reshape(st.N, 2)
    lo = np.column_stack([bx[:, 0], bx[:, 2], z[:, 0]])
    hi = np.column_stack([bx[:, 1], bx[:, 3], z[:, 1]])
    return lo, hi


def polish(pp: PolishProblem, miqp: Variables) -> PolishOutcome:
    """Fix ``pp``'s binaries to the MIQP's (rounded) values and solve the QP (Clarabel).

    The start/goal Parameters of ``pp.v`` must already be set. On failure the MIQP's point
    stays the answer (status ``"failed"``, the reason in the message)."""
    for (x, p), src in zip(pp.fixed, integer_variables(miqp)):
        p.value = np.round(np.asarray(src.value, dtype=float)).reshape(x.shape)
    t0 = time.perf_counter()
    failure = pp.solve()
    dt = time.perf_counter() - t0
    if failure:
        return PolishOutcome("failed", f"polish QP: {failure}", dt, None, None)
    f = np.asarray(pp.v.f.value, dtype=float)  # set: solve() said so
    shift = float(np.max(np.linalg.norm(f - np.asarray(miqp.f.value, dtype=float), axis=1)))
    return PolishOutcome("optimal", "", dt, float(pp.objective.value), shift)
