"""SCIP behind cvxpy, with a start solution (issue 11).

cvxpy's SCIP interface compiles the footstep MIQP once per structure (its Parameters are
re-applied between solves) but cannot hand SCIP a start solution. :class:`StartedSCIP` is the
same interface under its own name (cvxpy's custom-solver hook) that adds one: the first
answer of the chunk (:mod:`.first`), given to SCIP as a *partial* solution of the original
variables (footholds, yaws, binaries, ...; cvxpy's auxiliary epigraph variables are left for
SCIP's ``completesol`` heuristic to fill in). SCIP then starts with a primal bound: nodes whose
bound exceeds the first answer's objective are pruned from the first LP on, and a chunk whose
first answer is already optimal only has to prove it.

The model SCIP receives is otherwise cvxpy's own (same rows, same order), so without a start
this is exactly ``solver=cp.SCIP``.
"""

from __future__ import annotations

from typing import Any

import cvxpy.settings as s
import numpy as np
import scipy.sparse as sp
from cvxpy.reductions.solvers.conic_solvers.conic_solver import dims_to_solver_dict
from cvxpy.reductions.solvers.conic_solvers.scip_conif import SCIP

#: cvxpy's name for the custom solver (must differ from every built-in solver's name)
NAME = "LEGSTUDIO_SCIP"


class StartedSCIP(SCIP):
    """cvxpy's SCIP interface plus an optional start solution (:attr:`start`)."""

    def __init__(self) -> None:
        super().__init__()
        #: ``{cvxpy variable id: value array}`` for the next solve (then cleared), or None
        self.start: dict[int, np.ndarray] | None = None
        #: whether SCIP stored the last solve's start (None: no start given). A partial start
        #: is checked only when ``completesol`` runs: a start that does not fit is dropped
        #: there, and the search goes on without it
        self.start_stored: bool | None = None

    def name(self) -> str:
        return NAME

    def solve_via_data(self, data: dict[str, Any], warm_start: bool, verbose: bool,
                       solver_opts: dict[str, Any], solver_cache: dict | None = None):  # fmt: skip
        from pyscipopt.scip import Model

        model = Model()
        model.redirectOutput()
        A, b, c, dims = self._define_data(data)
        variables = self._create_variables(model, data, c)
        constraints = self._add_constraints(model, variables, A, b, dims)
        self._set_params(model, verbose, solver_opts, data, dims)
        start, self.start = self.start, None
        self.start_stored = None
        if start:
            self.start_stored = _add_start(model, variables, data["param_prob"], start)
        return self._solve(model, variables, constraints, data, dims)

    def _define_data(self, data: dict[str, Any]) -> tuple:
        """cvxpy's ``_define_data`` without its dictionary-of-keys copy of ``A`` (0.13 s of a
        hexapod chunk's 0.6 s build): ``A`` as cvxpy gave it, read by row in
        :meth:`_add_constraints`."""
        return data[s.A], data[s.B], data[s.C], dims_to_solver_dict(data[s.DIMS])

    def _add_constraints(self, model, variables: list, A: Any, b, dims: dict) -> list:
        """cvxpy's ``_add_constraints`` with the same rows, variables and terms in the same
        order (so SCIP gets the same model: a test compares the two written out), built from
        ``A``'s CSR rows with sorted indices (each row's terms in ascending column order, the
        order cvxpy's dok walk gives them): each linear row is one ``Expr`` made from its
        ``{Term: coefficient}`` dictionary instead of a ``quicksum`` of products, and the matrix
        is walked once (cvxpy's version walks all of ``A`` once per second-order cone: 40 cones x
        3,000 entries per chunk were 1.4 s of the default scenario's 16 s stage 1). flat-hexapod's
        chunk (15,093 rows) builds in ~0.12 s instead of 0.59 s (BENCHMARKS.md, "SCIP's model")."""
        from pyscipopt.scip import Expr, Term, quicksum

        A = sp.csr_array(A)  # from cvxpy's CSC (or the dok of cvxpy's own _define_data)
        A.sum_duplicates()
        A.sort_indices()
        ptr, cols, vals = A.indptr.tolist(), A.indices.tolist(), A.data.tolist()
        terms = [Term(v) for v in variables]
        n_eq, n_leq = dims[s.EQ_DIM], dims[s.LEQ_DIM]
        out: list = []
        for i in range(n_eq + n_leq):
            lo, hi = ptr[i], ptr[i + 1]
            if lo == hi:
                out.append(None)
                continue
            expr = Expr({terms[j]: v for j, v in zip(cols[lo:hi], vals[lo:hi])})
            out.append(model.addCons(expr == b[i] if i < n_eq else expr <= b[i]))
        start = n_eq + n_leq
        socs, links = [], []
        for size in dims[s.SOC_DIM]:
            cone = []
            for i in range(start, start + size):
                cone.append(model.addVar(obj=0, name=f"soc_t_{i}", vtype="CONTINUOUS",
                                         lb=0 if not cone else None, ub=None))  # fmt: skip
            for q, i in enumerate(range(start, start + size)):
                lo, hi = ptr[i], ptr[i + 1]
                row = zip(cols[lo:hi], vals[lo:hi])
                expr = b[i] - quicksum(coef * variables[j] for j, coef in row)
                links.append(model.addCons(cone[q] == expr))
            t = cone[0] * cone[0]
            socs.append(model.addCons(quicksum([v * v for v in cone[1:]]) <= t))
            variables += cone
            start += size
        return out + links + socs


def start_columns(param_prob, start: dict[int, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The solver columns and values of ``start`` (values by cvxpy variable id, cvxpy's
    column order): variables cvxpy eliminated and non-finite values are left out. SCIP's and
    HiGHS's start solutions (:mod:`.oa`) are both set from it."""
    cols = param_prob.var_id_to_col
    idx: list[int] = []
    vals: list[float] = []
    for var_id, value in start.items():
        col = cols.get(var_id)
        if col is None:  # eliminated by cvxpy (zero-sized): nothing to set
            continue
        flat = np.ravel(np.asarray(value, dtype=float), order="F")  # cvxpy's column order
        ok = np.isfinite(flat)
        idx.extend((col + np.flatnonzero(ok)).tolist())
        vals.extend(flat[ok].tolist())
    return np.asarray(idx, dtype=np.int32), np.asarray(vals, dtype=float)


def _add_start(model, variables: list, param_prob, start: dict[int, np.ndarray]) -> bool:
    """Give SCIP ``start`` (values by cvxpy variable id) as a partial solution."""
    sol = model.createPartialSol()
    for j, x in zip(*start_columns(param_prob, start)):
        model.setSolVal(sol, variables[int(j)], float(x))
    return bool(model.addSol(sol))


def search_params() -> dict:
    """SCIP's search settings for the footstep MIQP: separation off and fast heuristics (SCIP's
    own ``setSeparating(OFF)`` / ``setHeuristics(FAST)`` emphasis settings, as parameters),
    except the ``completesol`` heuristic, which turns the start into an incumbent.

    Why (measured on the built-ins' chunks, BENCHMARKS.md "SCIP settings"): almost every chunk
    closes at SCIP's root node; the time goes into cutting planes at the root (and in the
    sub-SCIPs of the ``components`` presolver) that do not move the dual bound of these
    problems, whose binaries SCIP's presolve fixes nearly all. The nonlinear (epigraph)
    constraints are still enforced, by cuts at infeasible LP points."""
    separation, heuristics = _emphasis()
    return dict(sorted({**separation, **heuristics}.items()))


def precise_params() -> dict:
    """:func:`search_params`' parameters at SCIP's defaults (separation on, default
    heuristics; the solver adapter keeps the NLP heuristics off whatever is asked), for a chunk
    whose fast search stalled (it branches: cuts pay there) and for callers that read the
    MIQP's own point rather than its polish (:mod:`.polish`): the known-answer tests of the
    formulation.

    Without separation the quadratic costs' epigraphs ``e ≥ x²`` are cut only where an LP point
    violates them by more than SCIP's feasibility tolerance (1e-6), which lets a cost's argument
    be off its optimum by up to ~0.5 mm where ``x ≈ 0``; the planner re-solves every chunk's
    continuous part with Clarabel (the polish), so its footholds do not see this."""
    from pyscipopt import Model

    m = Model()
    return {k: m.getParam(k) for k in search_params()}


def _emphasis() -> tuple[dict, dict]:
    """The parameters SCIP's ``setSeparating(OFF)`` and ``setHeuristics(FAST)`` change (the
    latter without ``completesol``), computed once from SCIP itself."""
    global _EMPHASIS
    if _EMPHASIS is None:
        from pyscipopt import Model
        from pyscipopt.scip import PY_SCIP_PARAMSETTING as SETTING

        def changed(apply) -> dict:
            m = Model()
            before = m.getParams()
            apply(m)
            after = m.getParams()
            return {k: v for k, v in after.items() if before[k] != v}

        separation = changed(lambda m: m.setSeparating(SETTING.OFF))
        heuristics = changed(lambda m: m.setHeuristics(SETTING.FAST))
        heuristics.pop("heuristics/completesol/freq", None)
        _EMPHASIS = (separation, heuristics)
    return dict(_EMPHASIS[0]), dict(_EMPHASIS[1])


_EMPHASIS: tuple[dict, dict] | None = None


#: the one instance (cvxpy caches the compiled problem per solver object: a new instance per
#: solve would recompile every time)
SOLVER = StartedSCIP()
