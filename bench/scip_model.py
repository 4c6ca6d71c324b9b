"""Building SCIP's model of a footstep chunk (planner/footsteps/scip.py, issue 11).

The MIQP reaches SCIP through cvxpy's conic interface, which adds each constraint row with
Python expressions. Per built-in, the first chunk's model is built the way cvxpy's
``SCIP._add_constraints`` does it (one walk over the whole constraint matrix per
second-order cone) and the way :class:`StartedSCIP` does (one walk over its CSR rows, one
``Expr`` per row), median of 5; both models are written out and compared byte for byte.
``python -m bench --only scip_model``.
"""

from __future__ import annotations

import statistics
import tempfile
import time
import warnings
from pathlib import Path

DEFAULT = ("stepping_stones-littledog", "flat-hexapod", "stepping_stones-go2")


def _chunk(name: str):
    """The first chunk's compiled MIQP of built-in ``name``, as the planner builds it (the
    walk :func:`planner.footsteps.plan.precompile` prepares)."""
    import robots
    from planner.footsteps import plan as P
    from planner.scenario import Scenario
    from terrains import scenarios

    sc = Scenario.model_validate(scenarios.load(name))
    walk, _, _ = P._prepare(sc, robots.load(sc.robot), sc.region_objects(), None, True, P._noop)
    spec = walk.chunk_spec(walk.start, walk.start_reg, sc.start.yaw, walk.chunk)
    _st, c = spec.problem(walk.params)
    return c


def _build(interface, data, path: Path | None = None) -> float:
    from pyscipopt import Model

    model = Model()
    model.hideOutput()
    t0 = time.perf_counter()
    A, b, cost, dims = interface._define_data(dict(data))
    variables = interface._create_variables(model, data, cost)
    interface._add_constraints(model, variables, A, b, dims)
    dt = time.perf_counter() - t0
    if path is not None:
        model.writeProblem(str(path), trans=False, verbose=False)
    return dt


def run() -> str:
    from cvxpy.reductions.solvers.conic_solvers.scip_conif import SCIP

    from planner.footsteps.scip import SOLVER

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in DEFAULT:
            c = _chunk(name)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                data, _, _ = c.problem.get_problem_data(solver=SOLVER)
            dims = data["dims"]
            theirs = statistics.median(_build(SCIP(), data) for _ in range(5))
            ours = statistics.median(_build(SOLVER, data) for _ in range(5))
            a, b = Path(tmp, "a.cip"), Path(tmp, "b.cip")
            _build(SCIP(), data, a)
            _build(SOLVER, data, b)
            same = "yes" if a.read_bytes() == b.read_bytes() else "**no**"
            rows.append(f"| {name} | {data['A'].shape[0]:,} | {len(dims.soc):,} | "
                        f"{theirs:.3f} | {ours:.3f} | {theirs / ours:.1f}x | {same} |")  # fmt: skip
    return (
        "## SCIP's model of a chunk (issue 11)\n\n"
        "Building the first chunk's SCIP model from cvxpy's problem data (median of 5): "
        "cvxpy's `SCIP` interface walks the whole constraint matrix once per second-order "
        "cone and adds each row as a `quicksum` of products; `StartedSCIP` walks its CSR rows "
        "once and makes each row one `Expr` from a `{Term: coefficient}` dictionary (since "
        "2026-12-25; before, one pass with `quicksum`: 0.046 / 0.618 / 0.092 s on 12-18). "
        "*Same model*: the two models written out are "
        "byte-identical (so SCIP's search, and the fingerprints, are unchanged). Every MIQP "
        "solve builds its model anew: a walk pays this once per chunk (the default scenario "
        "11 times, stepping_stones-hexapod 18).\n\n"
        "| scenario | rows | cones | cvxpy's build [s] | ours [s] | speed-up | same model |\n"
        "|---|---:|---:|---:|---:|---:|---|\n" + "\n".join(rows)
    )
