"""Assemble the footstep MIQP from its constraint families (no formulation lives here).

:func:`compiled` returns the cvxpy problem of a :class:`~.structure.Structure`, built once per
structure key and kept in a small cache: replanning the same structure only sets the
Parameters (start stance, start/goal yaw, goal stance), so cvxpy does not recompile.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from planner.footsteps.gait import gait_constraints
from planner.footsteps.oa import OuterApproximation, TangentSquares
from planner.footsteps.objective import TERMS, Squares
from planner.footsteps.polish import PolishProblem, foothold_bounds
from planner.footsteps.polish import build as build_polish
from planner.footsteps.reach import (
    plan_order_reach_constraints,
    side_constraints,
    step_height_constraints,
)
from planner.footsteps.regions import bigm_values, region_constraints
from planner.footsteps.solver import SolveOutcome, solve_miqp
from planner.footsteps.stance import stance_constraints
from planner.footsteps.structure import Structure, yaw_reference
from planner.footsteps.terrain import crowding_constraints, flat_steps, roughness_constraints
from planner.footsteps.trim import trim_constraints
from planner.footsteps.variables import Variables, make_variables
from planner.footsteps.yaw import yaw_constraints
from planner.scenario import Costs


@dataclass
class Compiled:
    problem: cp.Problem
    v: Variables
    structure: Structure
    build_time_s: float
    integer_variables: int
    solves: int = 0
    rows: list = field(default_factory=list)  # the families' constraints (no objective rows)
    costs: Costs | None = None
    _outer: OuterApproximation | None = None

    def outer(self) -> OuterApproximation:
        """The MILP outer approximation over this problem's variables (:mod:`.oa`; for HiGHS),
        built on first use and kept, like the MIQP."""
        if self._outer is None:
            assert self.costs is not None
            t0 = time.perf_counter()
            self._outer = outer_approximation(self.v, self.structure, self.costs, self.rows)
            self.build_time_s += time.perf_counter() - t0
        return self._outer

    @property
    def outer_iterations(self) -> list[dict] | None:
        """The MILPs of the last HiGHS solve (:attr:`.oa.OuterApproximation.iterations`),
        None where HiGHS never solved this problem."""
        return None if self._outer is None else list(self._outer.iterations)

    def solve(self, settings, *, time_limit_s: float | None = None,
              scip_params: dict | None = None,
              start: dict | None = None) -> SolveOutcome:  # fmt: skip
        """The chunk's MIQP by the scenario's solver (:func:`.solver.solve_miqp`); HiGHS
        solves its outer approximation instead (:mod:`.oa`)."""
        return solve_miqp(self.problem, settings, time_limit_s=time_limit_s,
                          scip_params=scip_params, start=start, outer=self.outer)  # fmt: skip


_CACHE: OrderedDict[tuple, Compiled] = OrderedDict()
CACHE_SIZE = 16


#: each constraint family of ``FootstepParams.families``: (variables, structure, costs) → rows
FAMILIES = {
    "regions": lambda v, st, costs: region_constraints(v, st),  # eq. 3.7-3.8
    "yaw": lambda v, st, costs: yaw_constraints(v, st),  # eq. 3.9-3.12
    "plan_order_reach": lambda v, st, costs: plan_order_reach_constraints(v, st),  # eq. 3.4-3.5
    "step_height": lambda v, st, costs: step_height_constraints(v, st),  # eq. 3.6
    "side": lambda v, st, costs: side_constraints(v, st),
    "stance": lambda v, st, costs: stance_constraints(v, st),  # eq. 3.3-3.5, every stance
    "trim": lambda v, st, costs: trim_constraints(v, st),  # eq. 3.13
    "gait": lambda v, st, costs: gait_constraints(v, st),  # eq. 4.1-4.2
    "terrain": lambda v, st, costs: roughness_constraints(  # eq. 4.3-4.5
        v, st, costs.roughness_threshold
    ),
    "crowding": lambda v, st, costs: crowding_constraints(v, st),  # rough swings alone
}


def _objective(v: Variables, st: Structure, costs: Costs, sq) -> cp.Expression:
    """Every term of :data:`.objective.TERMS`, its squares collected by ``sq``."""
    return cp.sum([term(v, st, costs, sq) for term in TERMS])


def _families(st: Structure, costs: Costs, relaxed: bool):
    """Variables, the rows of every family, the objective and its squares' own rows
    (``Squares`` epigraphs; none by default) -- ``relaxed``: binaries continuous."""
    v = make_variables(st, relaxed=relaxed)
    rows = [c for name in st.params.families for c in FAMILIES[name](v, st, costs)]
    sq = Squares(st.params.tangent_cuts)
    objective = _objective(v, st, costs, sq)
    return v, rows, objective, sq.constraints


def assemble(st: Structure, costs: Costs) -> tuple[cp.Problem, Variables, list]:
    """The MIQP of ``st``, its variables and its families' rows (without the objective's)."""
    v, rows, objective, square_rows = _families(st, costs, relaxed=False)
    return cp.Problem(cp.Minimize(objective), rows + square_rows), v, rows


def outer_approximation(v: Variables, st: Structure, costs: Costs,
                        rows: list) -> OuterApproximation:  # fmt: skip
    """The MILP of :mod:`.oa` over the MIQP's variables ``v`` and rows: the same families,
    each squared cost under its tangents; beside it the exact objective (plain squares)."""
    sq = TangentSquares()
    milp = _objective(v, st, costs, sq)
    exact = _objective(v, st, costs, Squares(False))
    return OuterApproximation(cp.Problem(cp.Minimize(milp), rows + sq.constraints), exact, sq)


_POLISH: OrderedDict[tuple, PolishProblem] = OrderedDict()


def compiled_polish(st: Structure, costs: Costs) -> PolishProblem:
    """The polish QP of ``st`` (:mod:`.polish`), built once per structure key like the MIQP;
    its start/goal Parameters are set here."""

    def make() -> PolishProblem:
        v, rows, objective, square_rows = _families(st, costs, relaxed=True)
        return build_polish(st, v, rows + square_rows, objective, st.params.polish_weight)

    hit = _cached(_POLISH, (st.key(), costs.model_dump_json()), make)
    _set(hit.v, st, costs)
    hit.bounds = foothold_bounds(st)
    return hit


def _cached(cache: OrderedDict, key: tuple, make):
    """``cache[key]``, made by ``make()`` on a miss; least recently used entries beyond
    ``CACHE_SIZE`` are dropped."""
    hit = cache.get(key)
    if hit is None:
        hit = cache[key] = make()
        while len(cache) > CACHE_SIZE:
            cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return hit


def compiled(st: Structure, costs: Costs) -> Compiled:
    def make() -> Compiled:
        t0 = time.perf_counter()
        problem, v, rows = assemble(st, costs)
        return Compiled(problem, v, st, time.perf_counter() - t0, 0, rows=rows, costs=costs)

    hit = _cached(_CACHE, (st.key(), costs.model_dump_json()), make)
    hit.structure = st
    # binaries this chunk leaves free (the masks fix the others; SCIP's presolve drops them)
    hit.integer_variables = st.free_integers(len(flat_steps(st, costs.roughness_threshold)))
    return hit


def set_parameters(c: Compiled, st: Structure, costs: Costs) -> None:
    _set(c.v, st, costs)


def _set(v: Variables, st: Structure, costs: Costs) -> None:
    """Every Parameter from ``st``: start and goal, and the chunk data (structure.py)."""
    v.f0.value = st.start
    v.goal.value = st.goal
    v.theta0.value = st.start_yaw
    v.goal_yaw.value = st.goal_yaw
    v.yaw_ref.value = yaw_reference(st)
    v.allowed.value = st.allowed()
    v.seg_mask.value = st.segment_mask()
    free = np.ones(st.N)
    free[: st.trim_from] = 0.0
    v.trim_free.value = free
    rough = np.ones(st.N)
    rough[flat_steps(st, costs.roughness_threshold)] = 0.0
    v.rough_free.value = rough
    xy, z = bigm_values(st)
    for p, val in zip(v.bigm_xy, xy):
        p.value = val
    v.bigm_z.value = z
