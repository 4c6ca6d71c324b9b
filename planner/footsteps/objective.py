"""The stage-1 objective (thesis eq. 3.14–3.16, 4.6–4.7), one function per term.

Weights come from ``scenario.costs`` (:class:`planner.scenario.Costs`).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.terrain import phase_roughness
from planner.footsteps.variables import Variables
from planner.scenario import Costs


def goal_cost(v: Variables, st: Structure, costs: Costs, sq: Squares) -> cp.Expression:
    """Eq. 3.14: ``(f_g - g)ᵀ Q_goal (f_g - g)`` on the final stance, plus the final yaw."""
    final = cp.vstack([v.F[st.final_index(k)] for k in range(st.n)])
    return costs.goal * sq(final - v.goal) + costs.goal_yaw * sq(v.theta[st.M - 1] - v.goal_yaw)


def trim_reward(v: Variables, st: Structure, costs: Costs, sq: Squares) -> cp.Expression:
    """Eq. 3.15: ``Σ q_t t_k`` with ``q_t = -costs.trim``."""
    return -costs.trim * cp.sum(v.t)


def displacement_cost(v: Variables, st: Structure, costs: Costs, sq: Squares) -> cp.Expression:
    """Eq. 3.16: ``Σ (c_k - c_k-n)ᵀ Q_r (c_k - c_k-n)`` over the contact centres."""
    n, N = st.n, st.N
    if N + 1 <= n:
        return cp.Constant(0.0)
    return costs.displacement * sq(v.C[n:] - v.C[: N + 1 - n])


def duration_cost(v: Variables, st: Structure, costs: Costs, sq: Squares) -> cp.Expression:
    """Eq. 4.6: ``Σ c_t t_j`` — the sum of the phase indices (within each cycle's block;
    the number of cycles is paid by the trim reward)."""
    return costs.duration * cp.sum(v.T @ np.arange(1, st.phases + 1, dtype=float))


def terrain_cost(v: Variables, st: Structure, costs: Costs, sq: Squares) -> cp.Expression:
    """Eq. 4.7: ``Σ_j u_jᵀ Q_u u_j`` with ``u`` the rough swings per phase, plus (family
    ``"crowding"``) the crowding of rough phases (:mod:`.terrain`) with the same weight."""
    # κ stays in the objective without the family (no row bounds it then, so it is 0): the
    # same variables in the same order, so SCIP breaks its ties as it did before the family
    # could be switched off (dropping it changed rough-littledog's step 12, the fingerprints)
    return costs.terrain * (sq(phase_roughness(v, st)) + cp.sum(v.crowd))


def yaw_cost(v: Variables, st: Structure, costs: Costs, sq: Squares) -> cp.Expression:
    """Not in the thesis: ``w_ref Σ_m (θ_m - θ_ref,m)² + w_Δ Σ_m (θ_m - θ_m-1)²`` with
    ``θ_ref`` the reference yaw (:func:`.structure.yaw_reference`: start yaw turning toward the
    goal yaw at the yaw-rate bound), ``θ_-1`` the start yaw and the weights
    ``FootstepParams.yaw_reference_weight`` / ``yaw_change_weight`` [1/rad²]. Without it the
    trunk yaw is free wherever the reach allows it, and the goal cost of a chunk buys a few mm
    of stride with it (measured: -0.33 rad on the straight flat-littledog walk, -0.08 rad with
    the stance family; the reference weight must be of the goal cost's order to stop that)."""
    p = st.params
    out = cp.Constant(0.0)
    if p.yaw_reference_weight > 0:
        out = out + p.yaw_reference_weight * sq(v.theta - v.yaw_ref)
    if p.yaw_change_weight > 0:
        prev = cp.hstack([cp.reshape(v.theta0, (1,), order="C"), v.theta[:-1]])
        out = out + p.yaw_change_weight * sq(v.theta - prev)
    return out


TERMS = (
    goal_cost,
    trim_reward,
    displacement_cost,
    duration_cost,
    terrain_cost,
    yaw_cost,
)


#: tangent points of the linear under-estimators added to every squared term
TANGENTS = np.array([0.005, 0.01, 0.02, 0.04, 0.08, 0.15, 0.3, 0.6, 1.2, 2.5])
TANGENTS = np.concatenate([-TANGENTS[::-1], [0.0], TANGENTS])


class Squares:
    """Collects ``Σ x²`` terms in epigraph form with a priori tangent cuts.

    Off by default (``FootstepParams.tangent_cuts``): measured slower with SCIP here. Each
    element then gets its own epigraph variable ``e ≥ x²`` (a small cone: SCIP's outer
    approximation of one large second-order cone converges slowly, most of the root time in
    the prototype) plus the tangents ``e ≥ 2 a x - a²`` at fixed points ``a``, so the very
    first LP already approximates the quadratic cost well. The exact cone stays, so the
    optimum is the true quadratic one.
    """

    def __init__(self, tangents: bool = True) -> None:
        self.constraints: list[cp.Constraint] = []
        self.tangents = tangents

    def __call__(self, x: cp.Expression) -> cp.Expression:
        x = cp.vec(x, order="C")
        if not self.tangents:
            return cp.sum(cp.square(x))
        e = cp.Variable(x.size, nonneg=True)
        a = TANGENTS
        tang = 2 * cp.reshape(x, (x.size, 1), order="C") @ a[None, :] - (a**2)[None, :]
        self.constraints += [
            e >= cp.square(x),
            cp.reshape(e, (x.size, 1), order="C") @ np.ones((1, a.size)) >= tang,
        ]
        return cp.sum(e)
