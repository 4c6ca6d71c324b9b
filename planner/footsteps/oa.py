"""The footstep MIQP solved as a short sequence of MILPs (outer approximation; HiGHS).

Why. HiGHS, the second open solver the scenario may name (``solver.name = "highs"``), solves
mixed-integer *linear* programs only. The footstep problem is linear in everything but its
objective: every cost of eq. 3.14–3.16 and 4.6–4.7 is a sum of squares ``Σ x_j²`` of affine
expressions (:class:`.objective.Squares` collects them), and every constraint family is
linear. So the exact MIQP is

    min  Σ_j x_j² + (linear)    s.t.  the families' rows, integers,

and each ``x_j²`` is the supremum of its tangents ``2 a x_j - a²``. Replacing it by an epigraph
variable ``e_j ≥ 2 a x_j - a²`` over a finite set of tangent points ``a`` gives a MILP with the
*same* feasible set whose objective under-estimates the exact one everywhere (Kelley's
cutting planes / the outer approximation of Duran and Grossmann, 1986). Hence:

* the MILP's proven dual bound ``L`` is a valid lower bound of the MIQP's optimum;
* any MILP solution is a feasible point of the MIQP, and its exact objective ``U`` an upper
  bound;
* adding the tangents at the MILP's solution (where the under-estimate is loosest) and
  solving again raises ``L``; stop when ``(U_best - L) / |U_best| ≤ solver.mip_gap``.

The gap reported is that one: proven for the thesis' quadratic objective, not for the MILP.

How. Every squared vector gets a variable copy ``y = x`` (so the cuts are Parameter × variable
products and the problem stays DPP: it is compiled once per structure, as the MIQP is, and an
iteration only sets Parameters), a fixed grid of tangents (:data:`GRID`, fine near 0 and up
to 8 m or rad, since the costs' residuals are distances and angles) and :data:`CUT_SLOTS`
Parameter tangents per element, filled one per iteration. Measured on the built-ins' first
chunks (BENCHMARKS.md, "HiGHS"): two MILPs close a 1e-3 gap.
"""

from __future__ import annotations

import math
import time
import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
from cvxpy.reductions.solvers.conic_solvers.highs_conif import HIGHS

from planner.footsteps.scip import start_columns

#: the fixed tangent points of every squared residual [m, rad or phase index]: 0 and ±32
#: geometric steps from 0.1 mm to 8 (the largest residuals: a goal several metres away)
GRID = np.concatenate([-np.geomspace(1e-4, 8.0, 32)[::-1], [0.0], np.geomspace(1e-4, 8.0, 32)])

#: Parameter tangents per squared element: one more MILP each (two closed every chunk measured)
CUT_SLOTS = 4


@dataclass
class _Square:
    y: cp.Variable  # the residuals, a copy of the squared expression
    e: cp.Variable  # their epigraph variables, e ≥ y² at the optimum
    cuts: list[tuple[cp.Parameter, cp.Parameter]]  # (a, a²) per slot


class TangentSquares:
    """A drop-in for :class:`.objective.Squares` that builds the MILP's objective: ``Σ e_j``
    with ``e_j ≥ 2 a y_j - a²`` at :data:`GRID` and at the slots' Parameters (module doc)."""

    def __init__(self, grid: np.ndarray = GRID, slots: int = CUT_SLOTS) -> None:
        self.constraints: list[cp.Constraint] = []
        self.squares: list[_Square] = []
        self.grid = np.asarray(grid, dtype=float)
        self.slots = slots

    def __call__(self, x: cp.Expression) -> cp.Expression:
        x = cp.vec(x, order="C")
        size = x.size
        y = cp.Variable(size)
        e = cp.Variable(size, nonneg=True)
        a = self.grid
        ones = np.ones((1, a.size))
        tang = 2 * cp.reshape(y, (size, 1), order="C") @ a[None, :] - (a**2)[None, :]
        self.constraints += [y == x, cp.reshape(e, (size, 1), order="C") @ ones >= tang]
        cuts = []
        for _ in range(self.slots):
            slope = cp.Parameter(size, value=np.zeros(size))
            offset = cp.Parameter(size, nonneg=True, value=np.zeros(size))
            # the tangents at a and -a (x² is even): a residual that flips sign between two
            # MILPs (a foot 0.5 mm either side of its goal place) is cut either way
            self.constraints += [e >= 2 * cp.multiply(slope, y) - offset,
                                 e >= -2 * cp.multiply(slope, y) - offset]  # fmt: skip
            cuts.append((slope, offset))
        self.squares.append(_Square(y, e, cuts))
        return cp.sum(e)

    def reset(self) -> None:
        """Every slot to the tangent at 0 (``e ≥ 0``, implied): the grid alone."""
        for sq in self.squares:
            for slope, offset in sq.cuts:
                slope.value = np.zeros(slope.shape)
                offset.value = np.zeros(offset.shape)

    def cut_here(self, slot: int) -> None:
        """Slot ``slot`` of every element to the tangent at the current solution."""
        for sq in self.squares:
            a = np.asarray(sq.y.value, dtype=float).ravel()
            slope, offset = sq.cuts[slot]
            slope.value = a
            offset.value = a * a


@dataclass
class OuterApproximation:
    """The MILP of one structure (:func:`.builder.compiled` builds it over the MIQP's own
    variables, so a solution is read out of them as the MIQP's is) and the exact objective."""

    problem: cp.Problem
    exact: cp.Expression  # the MIQP's objective, over the same variables
    squares: TangentSquares
    iterations: list[dict] = field(default_factory=list)  # the last solve's, for the chunk log


@dataclass
class OAOutcome:
    status: str  # optimal | feasible | infeasible | error
    message: str
    gap: float | None
    objective: float | None  # the exact (quadratic) objective of the returned point
    bound: float | None  # the proven lower bound
    limit: str | None


#: HiGHS's threads: one, always. HiGHS sizes its global scheduler at its first run in a
#: process and refuses (cvxpy: "Solver 'HIGHS' failed") any later run asking another count;
#: its branch and bound is serial anyway
THREADS = 1


class StartedHiGHS(HIGHS):
    """cvxpy's HiGHS interface plus an optional start solution (:attr:`start`, values by
    cvxpy variable id, as :class:`.scip.StartedSCIP` takes one), handed to HiGHS as a sparse
    (partial) solution before it runs: HiGHS completes it (an LP with its integers fixed) into
    its first incumbent. cvxpy's interface builds and runs the ``Highs`` object in one method,
    so the start is set by wrapping ``Highs.run`` for that one call (:func:`_run_with`)."""

    def __init__(self) -> None:
        super().__init__()
        self.start: dict[int, np.ndarray] | None = None

    def name(self) -> str:
        return "LEGSTUDIO_HIGHS"

    def solve_via_data(self, data, warm_start: bool, verbose: bool, solver_opts,
                       solver_cache=None):  # fmt: skip
        _quiet_banner()
        start, self.start = self.start, None
        if not start:
            return super().solve_via_data(data, warm_start, verbose, solver_opts, solver_cache)
        idx, vals = start_columns(data[cp.settings.PARAM_PROB], start)
        with _run_with(idx, vals):
            return super().solve_via_data(data, warm_start, verbose, solver_opts, solver_cache)


_BANNER_DONE = False


def _quiet_banner() -> None:
    """HiGHS prints its copyright banner on stdout (C level) when the process makes its first
    ``Highs`` object, whatever its options: made here once with stdout sent to /dev/null, so
    ``legstudio plan`` and the server's output carry no solver banner."""
    global _BANNER_DONE
    if _BANNER_DONE:
        return
    import os
    import sys

    import highspy

    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        _BANNER_DONE = True


@contextmanager
def _run_with(idx: np.ndarray, vals: np.ndarray):
    """``highspy.Highs.run`` sets the partial solution ``(idx, vals)`` first, for this block."""
    import highspy

    run = highspy.Highs.run

    def started(h, *args, **kwargs):
        h.setSolution(int(idx.size), idx, vals)
        return run(h, *args, **kwargs)

    highspy.Highs.run = started  # type: ignore[method-assign]
    try:
        yield
    finally:
        highspy.Highs.run = run  # type: ignore[method-assign]


SOLVER = StartedHiGHS()


def _feasible_start(oa: OuterApproximation, point: dict[int, np.ndarray]) -> dict:
    """``point`` (the last MILP's) with every epigraph variable at its square, ``e = y²``: a
    point of the next MILP (the tangents under-estimate), whose objective is the exact one."""
    out = dict(point)
    for sq in oa.squares.squares:
        y = np.asarray(point[sq.y.id], dtype=float)
        out[sq.e.id] = y * y
    return out


def solve(
    oa: OuterApproximation, *, time_limit_s: float, mip_gap: float, start: dict | None = None
) -> OAOutcome:
    """Iterate MILP → exact objective → tangents at the solution until the gap closes, the
    cut slots run out or ``time_limit_s`` passes; the variables hold the best point found.
    ``start`` (values by variable id, e.g. the chunk's first answer) starts the first MILP;
    each later one starts from the best point so far (:func:`_feasible_start`)."""
    t0 = time.perf_counter()
    oa.squares.reset()
    oa.iterations = []
    variables = oa.problem.variables()
    best: dict[int, np.ndarray] | None = None
    best_u, bound = math.inf, -math.inf
    limit = None
    for it in range(oa.squares.slots + 1):
        left = time_limit_s - (time.perf_counter() - t0)
        if left <= 0.02:
            limit = "timelimit"
            break
        try:
            with warnings.catch_warnings():  # "solution may be inaccurate" on a time limit
                warnings.simplefilter("ignore", UserWarning)
                warnings.simplefilter("ignore", RuntimeWarning)
                SOLVER.start = (
                    start if it == 0 else (_feasible_start(oa, best) if best is not None else None)
                )
                oa.problem.solve(solver=SOLVER, canon_backend=cp.CPP_CANON_BACKEND,
                                 time_limit=float(left), mip_rel_gap=mip_gap / 4,
                                 threads=THREADS, random_seed=0, output_flag=False)  # fmt: skip
        except cp.error.SolverError as e:  # type: ignore[attr-defined]
            if best is None:
                return OAOutcome("error", f"highs failed: {e}", None, None, None, None)
            limit = "error"
            break
        status = oa.problem.status
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            # the cuts bound only the epigraph variables from below: infeasible means the
            # families' rows are (the MIQP is infeasible too)
            return OAOutcome("infeasible", "highs: the MILP (the MIQP's rows) is infeasible",
                             None, None, None, None)  # fmt: skip
        if status in (cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
            return OAOutcome("error", "highs: unbounded (a formulation bug)", None, None, None,
                             None)  # fmt: skip
        if any(x.value is None for x in variables):
            limit = "timelimit" if status == cp.USER_LIMIT or it > 0 else str(status)
            break
        info = oa.problem.solver_stats.extra_stats
        milp = float(oa.problem.value)
        # the MILP's proven bound, offset-free: its incumbent less its own primal-dual gap
        dual = getattr(info, "mip_dual_bound", None)
        primal = getattr(info, "objective_function_value", None)
        lower = milp - (primal - dual) if dual is not None and primal is not None else milp
        if math.isfinite(lower):
            bound = max(bound, lower)
        u = float(oa.exact.value)
        if u < best_u:
            best_u = u
            best = {x.id: np.array(x.value, dtype=float) for x in variables}
        gap = (best_u - bound) / max(abs(best_u), 1e-9)
        oa.iterations.append({"milp": round(milp, 6), "bound": round(bound, 6),
                              "exact": round(u, 6), "gap": gap,
                              "t": round(time.perf_counter() - t0, 4)})  # fmt: skip
        if status == cp.USER_LIMIT:
            limit = "timelimit"
            break
        if gap <= mip_gap:
            break
        if it < oa.squares.slots:
            oa.squares.cut_here(it)
    if best is None:
        reason = limit or "no solution"
        if reason == "timelimit":
            msg = f"highs: time limit {time_limit_s:g} s reached with no incumbent"
        else:
            msg = f"highs: no solution ({reason})"
        return OAOutcome("error", msg, None, None, None, "timelimit" if reason == "timelimit"
                         else None)  # fmt: skip
    for x in variables:
        x.value = best[x.id]
    gap = (best_u - bound) / max(abs(best_u), 1e-9) if math.isfinite(bound) else None
    if gap is not None and gap <= mip_gap * 1.0001:
        return OAOutcome("optimal", "", max(gap, 0.0), best_u, bound, None)
    why = limit or "cutslots"
    msg = f"highs stopped ({why}) with an incumbent"
    if gap is not None:
        msg += f", gap {gap:.3g}"
    return OAOutcome("feasible", msg, gap, best_u, bound, why)
