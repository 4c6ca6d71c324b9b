"""The MIQP solver behind one small function, one adapter per backend (qpsolvers' layout).

``scenario.solver.name``: ``"scip"`` (default, open source), ``"gurobi"``, ``"mosek"``
(used only if importable and licensed: optional extras), ``"auto"`` (Gurobi, then MOSEK, then
SCIP, by availability). ``"highs"`` (open source) solves mixed-integer *linear* programs only:
it gets the MIQP's outer approximation, a short sequence of MILPs whose gap is proven for the
quadratic objective (:mod:`.oa`). Time limit and relative gap come from
:class:`planner.scenario.SolverSettings`; on a time-out the incumbent is returned with status
``"feasible"`` and its gap.

Each backend is a :class:`Backend` in :data:`BACKENDS`: how to call it through cvxpy, how to
read its proven gap, how to describe it in a plan's stats. :func:`solve_miqp` names every
outcome the same way (:class:`SolveOutcome`) whichever backend ran; a new backend is one more
class, not another branch in each function.
"""

from __future__ import annotations

import importlib.metadata
import math
import time
import warnings
from dataclasses import dataclass

import cvxpy as cp

from planner.errors import SolverUnavailableError
from planner.footsteps.scip import SOLVER, search_params
from planner.scenario import SolverSettings


@dataclass
class SolveOutcome:
    status: str  # optimal | feasible | infeasible | error
    message: str
    solver: str
    gap: float | None
    solve_time_s: float
    objective: float | None
    limit: str | None = None  # the solver limit that stopped it ("timelimit", ...), if any


class Backend:
    """One MIQP solver as the planner uses it through cvxpy (subclasses below)."""

    name = ""  # the scenario's name for it (``solver.name``)
    cvxpy_name = ""  # cvxpy's (``cp.installed_solvers()``)

    def available(self) -> bool:
        return self.cvxpy_name in cp.installed_solvers()

    def solve(self, problem: cp.Problem, limit: float, settings: SolverSettings,
              scip_params: dict | None, start: dict | None) -> None:  # fmt: skip
        """Solve ``problem`` in place within ``limit`` [s] (cvxpy raises on failure)."""
        raise NotImplementedError

    def gap(self, problem: cp.Problem) -> tuple[float | None, str | None]:
        """The last solve's proven relative gap and the solver's own stop reason, if known."""
        return None, None

    def identity(self, settings: SolverSettings) -> dict:
        """Version and settings as run, beyond name, time limit and gap (the plan's stats)."""
        return {"threads": settings.threads}


class ScipBackend(Backend):
    """SCIP (open source) through :class:`.scip.StartedSCIP`: a start solution, the search
    settings of :func:`scip_params_for`, one thread."""

    name, cvxpy_name = "scip", "SCIP"

    def solve(self, problem, limit, settings, scip_params, start) -> None:
        params = scip_params_for(limit, settings, scip_params)
        SOLVER.start = start
        problem.solve(solver=SOLVER, scip_params=params, canon_backend=CANON_BACKEND)

    def gap(self, problem) -> tuple[float | None, str | None]:
        stats = problem.solver_stats
        extra = getattr(stats, "extra_stats", None) if stats is not None else None
        if not (isinstance(extra, dict) and "model" in extra):
            return None, None
        # read the gap, then drop the SCIP model at once: left to the cyclic garbage
        # collector, pyscipopt's Model was seen to crash the process when freed
        # ("free(): invalid pointer")
        model = extra.pop("model")
        try:
            gap = float(model.getGap())
        except Exception:
            gap = None
        del model
        return (gap if gap is not None and math.isfinite(gap) else None), extra.get("scip_status")

    def identity(self, settings) -> dict:
        import pyscipopt

        pkg = importlib.metadata.version("PySCIPOpt")
        run = scip_params_for(single_limit(settings), settings)  # as solve() sets them
        params = {k: v for k, v in run.items() if not k.startswith("limits/")}
        return {"version": f"SCIP {pyscipopt.Model().version()} (PySCIPOpt {pkg})",
                "params": params}  # fmt: skip


class GurobiBackend(Backend):
    """Gurobi (commercial, optional): time limit, gap and threads as asked."""

    name, cvxpy_name = "gurobi", "GUROBI"

    def solve(self, problem, limit, settings, scip_params, start) -> None:
        problem.solve(solver=cp.GUROBI, TimeLimit=limit, MIPGap=settings.mip_gap,
                      Threads=settings.threads, canon_backend=CANON_BACKEND)  # fmt: skip

    def gap(self, problem) -> tuple[float | None, str | None]:
        stats = problem.solver_stats
        extra = getattr(stats, "extra_stats", None) if stats is not None else None
        try:
            return float(extra.MIPGap), None  # type: ignore[union-attr]
        except Exception:
            return None, None


class MosekBackend(Backend):
    """MOSEK (commercial, optional): time limit, gap and threads as asked."""

    name, cvxpy_name = "mosek", "MOSEK"

    def solve(self, problem, limit, settings, scip_params, start) -> None:
        problem.solve(solver=cp.MOSEK, canon_backend=CANON_BACKEND, mosek_params={
            "MSK_DPAR_MIO_MAX_TIME": limit,
            "MSK_DPAR_MIO_TOL_REL_GAP": settings.mip_gap,
            "MSK_IPAR_NUM_THREADS": settings.threads,
        })  # fmt: skip


class HighsBackend(Backend):
    """HiGHS (open source, MILP only): :func:`solve_miqp` hands it the MIQP's outer
    approximation (:mod:`.oa`) rather than the MIQP; time limit and gap as asked, one thread
    (:data:`.oa.THREADS`)."""

    name, cvxpy_name = "highs", "HIGHS"

    def solve(self, problem, limit, settings, scip_params, start) -> None:
        raise NotImplementedError("HiGHS solves the outer approximation (solve_miqp's outer)")

    def identity(self, settings) -> dict:
        import highspy

        from planner.footsteps.oa import CUT_SLOTS, GRID, THREADS

        return {"version": f"HiGHS {importlib.metadata.version('highspy')}",
                "method": "outer approximation of the squared costs (planner/footsteps/oa.py)",
                "params": {"grid_points": int(GRID.size), "cut_slots": CUT_SLOTS,
                           "threads": THREADS, "random_seed": 0,
                           "kHighsInf": float(highspy.kHighsInf)}}  # fmt: skip


#: the backends in ``"auto"``'s order of preference (HiGHS last: the MIQP solvers first)
BACKENDS: dict[str, Backend] = {b.name: b for b in (GurobiBackend(), MosekBackend(),
                                                    ScipBackend(), HighsBackend())}  # fmt: skip


def available_solvers() -> list[str]:
    """The installed (and, for cvxpy, licensed) backends, in ``"auto"``'s order."""
    return [name for name, b in BACKENDS.items() if b.available()]


def choose_solver(name: str) -> str:
    avail = available_solvers()
    if name == "auto":
        if not avail:
            raise SolverUnavailableError("no mixed-integer QP solver installed (need SCIP)")
        return avail[0]
    if name not in avail:
        raise SolverUnavailableError(
            f"solver {name!r} is not installed or not licensed; available: {', '.join(avail)}"
        )
    return name


def solve_miqp(problem: cp.Problem, settings: SolverSettings, *, time_limit_s: float | None = None,
          scip_params: dict | None = None, start: dict | None = None,
          outer=None) -> SolveOutcome:  # fmt: skip
    """Solve the footstep MIQP ``problem`` with the scenario's solver (SCIP by default); never
    raises on solver failure. ``start``: ``{variable id: value}``, a feasible point handed to
    SCIP or HiGHS as its first incumbent (:mod:`.scip`, :mod:`.oa`; ignored by the others).
    ``outer``: a callable returning the problem's :class:`.oa.OuterApproximation`, which
    HiGHS solves (:meth:`.builder.Compiled.solve` passes it)."""
    name = choose_solver(settings.name)
    limit = float(time_limit_s if time_limit_s is not None else single_limit(settings))
    t0 = time.perf_counter()
    if name == "highs":
        return _solve_outer(outer, settings, limit, t0, start)
    try:
        with warnings.catch_warnings():
            # cvxpy warns "solution may be inaccurate" on SCIP's gap/time limits (we report
            # the status and gap ourselves) and on NaN bounds of unset Parameters
            warnings.simplefilter("ignore", UserWarning)
            warnings.simplefilter("ignore", RuntimeWarning)
            BACKENDS[name].solve(problem, limit, settings, scip_params, start)
    except cp.error.SolverError as e:
        elapsed = time.perf_counter() - t0
        if elapsed >= 0.95 * limit:
            # cvxpy raises when SCIP stops at its time limit with no solution: say that (it is
            # a limit, not a failure; the anytime strategy keeps the chunk's first answer)
            return SolveOutcome("error", f"{name}: time limit {limit:g} s reached with no "
                                "incumbent", name, None, elapsed, None,
                                limit="timelimit")  # fmt: skip
        return SolveOutcome("error", f"{name} failed: {e}", name, None, elapsed, None)
    elapsed = time.perf_counter() - t0
    gap, native = BACKENDS[name].gap(problem)
    st = problem.status
    if st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return SolveOutcome("infeasible", f"{name}: the MIQP is infeasible", name, None, elapsed,
                            None)  # fmt: skip
    if st in (cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
        return SolveOutcome("error", f"{name}: unbounded (a formulation bug)", name, None,
                            elapsed, None)  # fmt: skip
    proven = st == cp.OPTIMAL or native == "gaplimit"
    if proven and (gap is None or gap <= settings.mip_gap * 1.0001):
        return SolveOutcome("optimal", "", name, gap, elapsed, float(problem.value))
    if st in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.USER_LIMIT) and _has_values(problem):
        msg = f"{name} stopped ({native or st}) with an incumbent"
        if gap is not None and math.isfinite(gap):
            msg += f", gap {gap:.3g}"
        return SolveOutcome("feasible", msg, name, gap, elapsed, _value(problem),
                            limit=native or str(st))  # fmt: skip
    reason = native or st
    if native == "timelimit":
        return SolveOutcome("error", f"{name}: time limit {limit:g} s reached with no "
                            "incumbent", name, None, elapsed, None)  # fmt: skip
    return SolveOutcome("error", f"{name}: no solution ({reason})", name, None, elapsed, None)


def _solve_outer(outer, settings: SolverSettings, limit: float, t0: float,
                 start: dict | None) -> SolveOutcome:  # fmt: skip
    """HiGHS on the outer approximation ``outer()`` (:mod:`.oa`), as a :class:`SolveOutcome`."""
    from planner.footsteps import oa

    if outer is None:
        return SolveOutcome("error", "highs needs the problem's outer approximation (a "
                            "formulation bug: call Compiled.solve)", "highs", None, 0.0,
                            None)  # fmt: skip
    approx = outer()
    left = max(limit - (time.perf_counter() - t0), 0.0)
    out = oa.solve(approx, time_limit_s=left, mip_gap=settings.mip_gap, start=start)
    elapsed = time.perf_counter() - t0
    return SolveOutcome(out.status, out.message, "highs", out.gap, elapsed, out.objective,
                        limit=out.limit)  # fmt: skip


#: SCIP's NLP-based heuristics call Ipopt/MUMPS with METIS ordering, which corrupts the heap
#: now and then on this machine ("free(): invalid pointer", "corrupted size vs. prev_size";
#: PySCIPOpt issue #1234); our MIQP needs no NLP heuristic (its NLP is a convex QP), so they
#: are off
SCIP_SAFE = {
    "heuristics/nlpdiving/freq": -1,
    "heuristics/subnlp/freq": -1,
    "heuristics/mpec/freq": -1,
    "heuristics/multistart/freq": -1,
}


#: the run-to-run identity of a SCIP solve: its random seed shift and one thread for the LP
#: (recorded in the plan's stats; with planner/numerics' pinned kernels the same model gives
#: the same search on any CPU, up to the time limit)
SCIP_DETERMINISTIC = {"randomization/randomseedshift": 0, "lp/threads": 1}


def solver_identity(name: str, settings: SolverSettings, *, auto_limit: bool = False) -> dict:
    """Version and settings of the MIQP solver ``name`` as run (for the plan's stats);
    ``auto_limit``: ``settings.time_limit_s`` is the automatic stage-1 budget (the scenario's
    was null), said by ``time_limit_auto``."""
    out: dict = {"name": name, "time_limit_s": settings.time_limit_s, "mip_gap": settings.mip_gap}
    if auto_limit:
        out["time_limit_auto"] = True
    out.update(BACKENDS[name].identity(settings))
    out["cvxpy"] = importlib.metadata.version("cvxpy")
    return out


#: cvxpy's canonicalisation backend for the footstep problems. Named: cvxpy 1.9's default
#: (COO) fails on them (``coo_mul_elem``: "truth value of an array ... is ambiguous") once the
#: big-M bounds are Parameters multiplying variables (24-step horizons); C++ is also faster
CANON_BACKEND = cp.CPP_CANON_BACKEND


#: the time limit of one MIQP solved outside a walk whose scenario leaves ``time_limit_s``
#: null (automatic: the walk's budget is the planner's, planner/footsteps/plan.py) [s]
SINGLE_SOLVE_S = 30.0


def single_limit(settings: SolverSettings) -> float:
    """``settings.time_limit_s``, or :data:`SINGLE_SOLVE_S` where it is null [s]."""
    return float(settings.time_limit_s if settings.time_limit_s is not None else SINGLE_SOLVE_S)


def scip_params_for(limit: float, settings: SolverSettings, extra: dict | None = None) -> dict:
    """SCIP's parameters for one solve: limits, search (:func:`.scip.search_params`), the
    caller's ``extra``, and last, whatever the caller asked, :data:`SCIP_SAFE` and
    :data:`SCIP_DETERMINISTIC`."""
    params = {"limits/time": limit, "limits/gap": settings.mip_gap, **search_params()}
    params.update(extra or {})
    return {**params, **SCIP_SAFE, **SCIP_DETERMINISTIC}


def _has_values(problem: cp.Problem) -> bool:
    return all(v.value is not None for v in problem.variables())


def _value(problem: cp.Problem) -> float | None:
    try:
        val = float(problem.objective.value)
    except (TypeError, ValueError):
        return None
    return val if math.isfinite(val) else None
