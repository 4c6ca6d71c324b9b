"""Trunk yaw (thesis §3.2.3, eq. 3.9–3.12): one yaw per cycle of n_l footsteps, with
piecewise-linear sin/cos, and a bound on the yaw change per cycle.

The yaw range of cycle ``m`` is split into segments ``[ψ_k, ψ_k+1]`` on a fixed grid (so
θ = 0 is a breakpoint and straight walks are exact); on its segment sin and cos are their
chords ``s = m_k θ + n_k``. Formulations:

* ``"shared"`` — one selector set per cycle for sin and cos, convex-combination
  (disaggregated) form: ``θ = Σ θ_k``, ``ψ_k σ_k ≤ θ_k ≤ ψ_k+1 σ_k``,
  ``s = Σ m^s_k θ_k + n^s_k σ_k``, ``c = Σ m^c_k θ_k + n^c_k σ_k``, ``Σ σ_k = 1``.
* ``"separate"`` — the thesis' eq. 3.9–3.12: own binaries S (for sin) and C (for cos), each
  ``S_k ⇒ ψ_k ≤ θ ≤ ψ_k+1, s = m_k θ + n_k`` in big-M form, ``Σ S = Σ C = 1``.

Yaw rate (not in the thesis; the prototype's yaw jumped between cycles):
``|θ_m - θ_m-1| ≤ yaw_rate_max`` with ``θ_-1`` the start yaw.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def yaw_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    """Every cycle selects one segment of the walk's grid ``st.segments`` among those its
    ``seg_mask`` row allows (the cycles of one chunk reach different parts of the grid)."""
    th, s, c = v.theta, v.sin, v.cos
    segs = st.segments
    lo = np.array([g.lo for g in segs])
    hi = np.array([g.hi for g in segs])
    ms, ns = np.array([g.sin_line for g in segs]).T
    mc, nc = np.array([g.cos_line for g in segs]).T
    if len(segs) == 1:
        return [th >= lo[0], th <= hi[0], s == ms[0] * th + ns[0], c == mc[0] * th + nc[0]] + (
            _rate(v, st)
        )
    S = v.seg
    assert S is not None
    M, K = st.M, len(segs)
    cons: list[cp.Constraint] = [cp.sum(S, axis=1) == 1, S <= v.seg_mask]  # type: ignore[assignment]
    if st.params.yaw_formulation == "shared":
        tk = cp.Variable((M, K), name="theta_k")
        ones = np.ones((M, 1))
        cons += [
            tk >= cp.multiply(ones @ lo[None, :], S),
            tk <= cp.multiply(ones @ hi[None, :], S),
            th == cp.sum(tk, axis=1),
            s == tk @ ms + S @ ns,
            c == tk @ mc + S @ nc,
        ]
        return cons + _rate(v, st)
    Cb = v.seg_cos
    assert Cb is not None
    cons += [cp.sum(Cb, axis=1) == 1, Cb <= v.seg_mask]
    Lo, Hi = lo.min(), hi.max()
    Ms = np.maximum(np.abs(ms * Lo + ns), np.abs(ms * Hi + ns)) + 1.0
    Mc = np.maximum(np.abs(mc * Lo + nc), np.abs(mc * Hi + nc)) + 1.0
    cons += [th >= Lo, th <= Hi, s <= 1, s >= -1, c <= 1, c >= -1]
    for m in range(M):
        for sel, mm, nn, big, val in ((S[m], ms, ns, Ms, s[m]), (Cb[m], mc, nc, Mc, c[m])):
            cons += [
                lo - th[m] <= cp.multiply(lo - Lo, 1 - sel),  # eq. 3.9/3.10: θ on segment
                th[m] - hi <= cp.multiply(Hi - hi, 1 - sel),
                val - (mm * th[m] + nn) <= cp.multiply(big, 1 - sel),
                (mm * th[m] + nn) - val <= cp.multiply(big, 1 - sel),
            ]
    return cons + _rate(v, st)


def _rate(v: Variables, st: Structure) -> list[cp.Constraint]:
    """``|θ_m - θ_m-1| ≤ yaw_rate_max`` with ``θ_-1`` the start yaw."""
    rate = st.params.yaw_rate_max
    cons = [cp.abs(v.theta[0] - v.theta0) <= rate]
    if st.M > 1:
        cons += [cp.abs(v.theta[1:] - v.theta[:-1]) <= rate]
    return cons
