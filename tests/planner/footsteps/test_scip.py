"""planner/footsteps/scip.py: the first answer as SCIP's start solution."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.footsteps.builder import compiled, compiled_polish, set_parameters
from planner.footsteps.first import first_answer
from planner.footsteps.scip import SOLVER, precise_params, search_params
from planner.footsteps.solver import solve_miqp
from planner.scenario import SolverSettings
from tests.planner.footsteps.footstep_cases import builtin, first_structure


def _chunk(name: str, steps: int):
    """The first chunk of built-in ``name`` as plan_footsteps builds it, with its first answer."""
    sc = builtin(name, steps=steps)
    st = first_structure(sc)
    pp = compiled_polish(st, sc.costs)
    fa = first_answer(st, pp, sc.costs.roughness_threshold)
    assert fa is not None
    c = compiled(st, sc.costs)
    set_parameters(c, st, sc.costs)
    return sc, c, fa


@pytest.mark.parametrize("name", ["stepping_stones-littledog", "flat-hexapod"])
def test_the_first_answer_is_accepted_as_start_and_bounds_the_optimum(name):
    robot = robots.load(name.split("-")[-1])
    sc, c, fa = _chunk(name, 2 * robot.n_legs)
    start = fa.point.start_for(c.problem)
    # every variable the families create has its value (matched by creation order)
    assert {x.id for x in c.problem.variables()} == set(start)
    for x in c.problem.variables():
        if x.attributes.get("boolean"):
            assert set(np.unique(start[x.id])) <= {0.0, 1.0}
    out = solve_miqp(c.problem, sc.solver, start=start)
    assert SOLVER.start_stored is True
    assert out.status == "optimal"
    assert out.objective is not None
    # the first answer is feasible: the optimum is no worse (to the gap and SCIP's tolerance)
    assert out.objective <= fa.objective + sc.solver.mip_gap * abs(fa.objective) + 1e-6
    assert SOLVER.start is None  # one start per solve


def test_a_start_that_does_not_fit_is_dropped_not_fatal():
    sc, c, fa = _chunk("flat-littledog", 4)
    f = next(x for x in c.problem.variables() if x.name() == "f")
    out = solve_miqp(c.problem, sc.solver, start={f.id: np.full(f.shape, 50.0)})  # off-reach
    assert SOLVER.start_stored is True  # stored; completesol finds it infeasible and drops it
    assert out.status == "optimal"
    assert out.objective is not None
    assert out.objective <= fa.objective + sc.solver.mip_gap * abs(fa.objective) + 1e-6


def test_precise_params_are_the_search_params_at_scip_defaults_without_nlp_heuristics():
    """The NLP heuristics crash SCIP's process here (solver.SCIP_SAFE): a caller asking for
    SCIP's defaults must not get them back (seen: "free(): invalid pointer" in a re-solve)."""
    from planner.footsteps.solver import SCIP_SAFE, scip_params_for

    fast, precise = search_params(), precise_params()
    assert fast.keys() == precise.keys()
    run = scip_params_for(60.0, SolverSettings(), precise)
    assert all(run[k] == v for k, v in SCIP_SAFE.items())
    assert (
        fast["constraints/nonlinear/sepafreq"] == -1
        and precise["constraints/nonlinear/sepafreq"] > 0
    )
    assert "heuristics/completesol/freq" not in fast  # the start needs it


def test_a_stalled_fast_search_goes_on_with_default_separation_from_its_incumbent():
    """plan._precise: given the chunk's variables at an incumbent (here the first answer, as
    if the fast search had stopped there at its limit), SCIP with its default separation
    starts from it and returns the optimum (within the gap of the incumbent, here optimal
    already)."""
    from planner.footsteps.plan import _precise
    from planner.footsteps.solver import SolveOutcome

    sc, c, fa = _chunk("stepping_stones-littledog", 8)
    start = fa.point.start_for(c.problem)
    for x in c.problem.variables():
        x.value = start[x.id]
    stalled = SolveOutcome("feasible", "scip stopped (timelimit)", "scip", 0.05, 30.0,
                           fa.objective, limit="timelimit")  # fmt: skip
    out, log = _precise(c, stalled, 60.0, sc.solver)
    assert out.status == "optimal" and log["status"] == "optimal", (out, log)
    assert out.objective is not None
    assert out.objective <= fa.objective + sc.solver.mip_gap * abs(fa.objective) + 1e-6
    assert SOLVER.start_stored is True


def test_the_model_scip_gets_is_cvxpys_own_row_for_row(tmp_path):
    """StartedSCIP builds the constraints in one pass over the matrix instead of one per cone:
    the model written out must be the one cvxpy's SCIP interface builds, byte for byte."""
    from cvxpy.reductions.solvers.conic_solvers.scip_conif import SCIP
    from pyscipopt import Model

    sc, c, _ = _chunk("stepping_stones-littledog", 8)
    data, _, _ = c.problem.get_problem_data(solver=SOLVER)

    def written(interface, path):
        model = Model()
        model.hideOutput()
        A, b, cost, dims = interface._define_data(dict(data))
        variables = interface._create_variables(model, data, cost)
        interface._add_constraints(model, variables, A, b, dims)
        model.writeProblem(str(path), trans=False, verbose=False)
        return path.read_text()

    ours = written(SOLVER, tmp_path / "ours.cip")
    theirs = written(SCIP(), tmp_path / "cvxpy.cip")
    assert "[nonlinear]" in ours  # the cones are in it
    assert ours == theirs
