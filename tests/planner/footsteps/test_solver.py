"""planner/footsteps/solver.py: how a solver's outcome is named (no MIQP is solved here)."""

from __future__ import annotations

import time

import cvxpy as cp

from planner.footsteps.solver import solve_miqp
from planner.scenario import SolverSettings


class _Raises:
    """Stands in for a cvxpy problem whose solver raises after ``wait`` seconds (what cvxpy
    does when SCIP stops with no solution)."""

    def __init__(self, wait: float) -> None:
        self.wait = wait

    def solve(self, **_kw) -> None:
        time.sleep(self.wait)
        raise cp.error.SolverError("Solver 'SCIP' failed.")


def test_no_incumbent_at_the_time_limit_is_a_limit_not_a_failure():
    out = solve_miqp(_Raises(0.2), SolverSettings(), time_limit_s=0.1)  # type: ignore[arg-type]
    assert out.status == "error" and out.limit == "timelimit"
    assert "time limit 0.1 s reached with no incumbent" in out.message


def test_an_early_solver_error_is_a_failure():
    out = solve_miqp(_Raises(0.0), SolverSettings(), time_limit_s=30.0)  # type: ignore[arg-type]
    assert out.status == "error" and out.limit is None
    assert out.message.startswith("scip failed")


def test_every_backend_is_one_adapter_and_auto_prefers_the_commercial_ones():
    from planner.footsteps.solver import BACKENDS, available_solvers, choose_solver

    assert list(BACKENDS) == ["gurobi", "mosek", "scip", "highs"]  # "auto"'s order
    assert all(b.name == name for name, b in BACKENDS.items())
    avail = available_solvers()
    assert "scip" in avail and avail == [n for n in BACKENDS if n in avail]
    assert choose_solver("auto") == avail[0]


def test_the_plan_records_the_backend_as_run():
    from planner.footsteps.solver import solver_identity

    ident = solver_identity("scip", SolverSettings())
    assert ident["name"] == "scip" and ident["version"].startswith("SCIP ")
    assert ident["params"]["randomization/randomseedshift"] == 0  # SCIP_DETERMINISTIC
    assert not any(k.startswith("limits/") for k in ident["params"])


def test_highs_is_recorded_as_the_outer_approximation_it_runs():
    from planner.footsteps.solver import choose_solver, solver_identity

    assert choose_solver("highs") == "highs"  # an open MILP backend, no longer refused
    ident = solver_identity("highs", SolverSettings(name="highs"))
    assert ident["version"].startswith("HiGHS ") and "outer approximation" in ident["method"]
    assert ident["params"]["threads"] == 1


def test_highs_without_the_outer_approximation_is_a_clear_error():
    out = solve_miqp(_Raises(0.0), SolverSettings(name="highs"))  # type: ignore[arg-type]
    assert out.status == "error" and "outer approximation" in out.message
