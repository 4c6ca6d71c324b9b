"""The reduced fixed-integer QP (planner/footsteps/fixedqp.py): the same answer as cvxpy's whole
problem on fewer rows, integer choices refuted without a solve, and a wrong box caught."""

from __future__ import annotations

import numpy as np
import pytest

from planner.footsteps.builder import compiled_polish
from planner.footsteps.first import _names, _solve_fixed, choose
from tests.planner.footsteps.footstep_cases import builtin, first_structure


def _chunk(name: str, steps: int = 8):
    """The first chunk of built-in ``name``: its structure, its polish problem, and the first
    answer's integer choice at 0.8 of the stride the reach allows."""
    sc = builtin(name, steps=steps)
    st = first_structure(sc)
    pp = compiled_polish(st, sc.costs)
    vals = choose(st, 0.8 * st.max_stride, sc.costs.roughness_threshold)
    return st, pp, vals, sc


def _solution(pp):
    return float(pp.objective.value), np.array(pp.v.f.value), np.array(pp.v.theta.value)


#: (built-in, the largest fraction of rows the reduction keeps): the quadrupeds' box stance
#: family is gated by the yaw segments (most of it goes); the hexapod's disc triples are not
CASES = [("stepping_stones-littledog", 0.6), ("turn_90-littledog", 0.6),
         ("stepping_stones-hexapod", 0.99)]  # fmt: skip


@pytest.mark.parametrize(("name", "fraction"), CASES)
def test_reduced_qp_gives_the_whole_problems_answer_on_fewer_rows(name, fraction):
    st, pp, vals, _ = _chunk(name)
    names = _names(pp)
    assert pp.reducer is not None
    before = pp.reducer.stats.solves
    obj = _solve_fixed(pp, names, vals)  # the reduced QP
    assert obj is not None, f"{name}: the first answer's integers have no point"
    assert pp.reducer.stats.solves == before + 1 and pp.reducer.stats.fallbacks == 0
    reduced = _solution(pp)
    rows, kept = pp.reducer.stats.rows[-1]
    assert kept < fraction * rows, f"{name}: {kept} of {rows} rows kept"
    assert pp.solve_whole() == ""
    whole = _solution(pp)
    assert reduced[0] == pytest.approx(whole[0], rel=1e-6)
    assert np.max(np.abs(reduced[1] - whole[1])) < 2e-5  # [m], a tenth of the fingerprints' unit
    assert np.max(np.abs(reduced[2] - whole[2])) < 2e-5  # [rad]


def test_a_region_outside_the_steps_mask_is_refuted_without_a_solve():
    st, pp, vals, _ = _chunk("stepping_stones-littledog")
    allowed = st.allowed()
    outside = np.flatnonzero(allowed[0] < 0.5)
    assert outside.size, "every region allowed for step 0: no known answer"
    H = vals["H"].copy()
    H[0] = 0.0
    H[0, outside[0]] = 1.0
    refuted = pp.reducer.stats.proven_infeasible
    assert _solve_fixed(pp, _names(pp), {**vals, "H": H}) is None
    assert pp.reducer.stats.proven_infeasible == refuted + 1


def test_a_box_that_does_not_hold_falls_back_to_the_whole_problem():
    """Bounds that exclude the solution make rows look redundant that are not: the check of the
    dropped rows catches it and the whole problem gives the answer."""
    st, pp, vals, _ = _chunk("stepping_stones-littledog")
    names = _names(pp)
    assert _solve_fixed(pp, names, vals) is not None
    good = _solution(pp)
    f = good[1]
    corner = f.min(axis=0) - 0.5  # [m] a box far from every foothold
    pp.bounds = (np.tile(corner, (st.N, 1)), np.tile(corner + 0.01, (st.N, 1)))
    fallbacks = pp.reducer.stats.fallbacks
    obj = _solve_fixed(pp, names, vals)
    assert pp.reducer.stats.fallbacks == fallbacks + 1
    assert obj == pytest.approx(good[0], rel=1e-6)
    assert np.max(np.abs(np.array(pp.v.f.value) - f)) < 2e-5


@pytest.mark.parametrize("name", ["stepping_stones-littledog", "stepping_stones-hexapod"])
def test_the_solution_is_written_into_every_variable_as_cvxpys_inversion_writes_it(
    name, monkeypatch
):
    """The reducer sets the variables itself (``Reducer._assign``, the nonneg ones projected)
    instead of cvxpy's ``unpack_results``: the same values, bit for bit, in every variable."""
    st, pp, vals, _ = _chunk(name)
    names = _names(pp)
    variables = sorted(pp.problem.variables(), key=lambda x: x.id)
    assert any(x.attributes["nonneg"] for x in variables), "no nonneg variable: no known answer"
    assert _solve_fixed(pp, names, vals) is not None
    direct = [np.array(x.value, copy=True) for x in variables]
    monkeypatch.setattr(type(pp.reducer), "_assign", lambda *_: False)  # cvxpy's inversion
    for x in variables:
        x.value = None
    assert _solve_fixed(pp, names, vals) is not None
    for x, d in zip(variables, direct):
        assert np.array_equal(np.array(x.value), d), f"{x.name()} differs"
