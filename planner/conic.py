"""One Clarabel adapter for every convex (QP / SOCP) solve of the planner.

``min ½ xᵀPx + qᵀx  s.t.  b − A x ∈ K``, ``K`` = zero cone × non-negative orthant × second-order
cones (Clarabel's standard form). Every caller (stage 2's two passes and its least-excess
SOCP, the contact-force QP, the ZMP baseline, stage 1's polish) goes through :func:`solve`,
so the settings and the status mapping are written once:

* one thread (``max_threads = 1``): a reduction split over threads is summed in another order,
  so results could differ between runs and machines (numerics/);
* ``Solved`` (Clarabel's full tolerances: gap and feasibility 1e-8) and ``AlmostSolved`` (its
  reduced tolerances, 5e-5 gap, 1e-4 feasibility, reached when the interior-point steps stall
  near the optimum) are both ``"optimal"``; :attr:`ConicSolution.accuracy` says which. An
  ``AlmostSolved`` stop is a proven near-optimum, not an incumbent stopped by a limit, and which
  of the two a run ends with flips with the last bits of the data (docs/design-notes.md,
  "AlmostSolved"), so a plan's status must not depend on it;
* ``*Infeasible`` → ``"infeasible"``; anything else (iteration limit, numerical error) →
  ``"error"`` with Clarabel's status in :attr:`ConicSolution.solver_status`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sp

VERSION = getattr(clarabel, "__version__", "unknown")


@dataclass
class ConicSolution:
    """A Clarabel result as data (qpsolvers' ``Solution``)."""

    status: str  # "optimal" | "infeasible" | "error"
    x: np.ndarray | None  # primal solution (None unless optimal)
    objective: float | None
    solve_s: float  # [s] wall time of the solve
    iterations: int
    accuracy: str  # "full" | "reduced" (AlmostSolved) | "" (no solution)
    solver_status: str  # Clarabel's own status name


def cones(zero: int, nonneg: int, soc: Sequence[int] = ()) -> list:
    """Clarabel's cone list for ``zero`` equality rows, ``nonneg`` inequality rows and one
    second-order cone per entry of ``soc`` (its dimension), in that row order."""
    out = [clarabel.ZeroConeT(int(zero)), clarabel.NonnegativeConeT(int(nonneg))]
    return out + [clarabel.SecondOrderConeT(int(d)) for d in soc]


def settings(tol: float | None = None) -> clarabel.DefaultSettings:
    """The settings of every solve (see module docstring); ``tol``: Clarabel's gap,
    feasibility and KKT-ratio tolerances, all set to it (:func:`tight_options`)."""
    s = clarabel.DefaultSettings()
    s.verbose = False
    s.max_threads = 1
    for name, value in tight_options(tol).items():
        setattr(s, name, value)
    return s


def tight_options(tol: float | None) -> dict[str, float]:
    """Clarabel's tolerances for a solve whose point, not only its objective, must be exact:
    ``tol`` for the absolute and relative gap, feasibility and the KKT ratio (nothing where
    ``tol`` is None: Clarabel's 1e-8). The same options through cvxpy (``solve(**options)``)."""
    if tol is None:
        return {}
    return {"tol_gap_abs": tol, "tol_gap_rel": tol, "tol_feas": tol, "tol_ktratio": tol}


def solve(P, q, A, b, cone_list: list, tol: float | None = None) -> ConicSolution:
    """Solve one problem in Clarabel's standard form; never raises on solver failure.

    ``P`` may be ``None`` (an LP / SOCP without quadratic term); only its upper triangle is
    read (Clarabel's convention). ``tol``: tighter tolerances (:func:`tight_options`)."""
    n = len(q)
    P = sp.csc_matrix((n, n)) if P is None else sp.triu(sp.csc_matrix(P), format="csc")
    t0 = time.perf_counter()
    q, b = np.asarray(q, float), np.asarray(b, float)
    sol = clarabel.DefaultSolver(P, q, sp.csc_matrix(A), b, cone_list, settings(tol)).solve()
    dt = time.perf_counter() - t0
    st = str(sol.status)
    accuracy = {"Solved": "full", "AlmostSolved": "reduced"}.get(st, "")
    if accuracy:
        status = "optimal"
    elif "Infeasible" in st:
        status = "infeasible"
    else:
        status = "error"
    x = np.asarray(sol.x) if accuracy else None
    obj = float(sol.obj_val) if accuracy else None
    return ConicSolution(status, x, obj, dt, int(sol.iterations), accuracy, st)
