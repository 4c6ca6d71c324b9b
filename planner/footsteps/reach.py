"""Kinematic reach (thesis §3.2.1, eq. 3.2–3.6) and the left/right side constraint.

Contact centre (eq. 3.2): ``c_i`` is the mean of the stance before step ``i``
(``Variables.C``). Nominal foothold (eq. 3.3): ``r_nom = c + R(θ) p_k`` with ``p_k`` the leg's
nominal foot offset in the trunk frame and ``R(θ)`` built from the piecewise-linear sin/cos.

Where the reach box sits (derived, not guessed). Take a steady walk with stride ``s`` per
cycle in plan order. Measured from ``c_i`` (the stance *before* step ``i``), the ``k``-th leg
of the cycle lands ``s (1 - k/n)`` ahead of its nominal position (on average ~0.6 s for a
quadruped), and the foot then stays on the ground through the stances ``c_i+1 … c_i+n``; at
the last of them it is ``s k / n`` behind nominal. The body is over the feet it stands on, so
the constraint that matters is that a foot is within reach in *every stance it belongs to*.
We impose it at the two ends of that interval: the first stance containing ``f_i`` (eq. 3.4,
at ``c_i+1``) and the last (eq. 3.5, at ``c_i+n``, the stance before the leg's next step,
or the final stance). In the steady walk the foot's offset from nominal then spans
``[-s k/n, s (1 - (k+1)/n)]``: the box allows strides up to ``box / (1 - 1/n)``, with no lead
built into the box. Intermediate stances are not constrained (they lie between the ends on a
steady walk).

Off by default (``FootstepParams.plan_order_reach``): :mod:`.stance` imposes the exact
condition — a common trunk position for every stance the gait can produce — and the plan-order
rows only cut the stride (measured: flat-littledog 20 → 24 steps, tilted_blocks-littledog
17.6 cm short of the goal with both). Δz (eq. 3.6) is always imposed.

Reach region: ``"disc"`` — a regular polygon inscribed in the leg's ``reach_radius`` in the
world frame (thesis: a square), valid for any yaw; ``"box"`` — the robot's ``reach_box_B``
in the trunk frame: for every yaw segment ``[ψ_k, ψ_k+1]`` of the cycle,
``σ_k ⇒ lo ≤ R(ψ)ᵀ w ≤ hi`` at both ends ψ (big-M, ``M`` = twice the box corner), which
holds for every θ on the segment up to the chord error ``|w| (1 - cos(Δψ/2))``; the limits are
shrunk by that and by the sin/cos chord error, so the true-yaw reach always holds.

Height (eq. 3.6): ``|f_i,z - f_i-n,z| ≤ Δz_max``.

Side (an addition the issue asks for: with boxes left and right feet could cross): for each
mirrored (left, right) leg pair, in every stance, the trunk-frame lateral offset
``(-sin θ, cos θ) · (f_left - f_right) ≥ gap``, imposed at both ends of the yaw segment
(a positive combination of the two normals with weights summing to ≥ 1 covers any θ
between them).
"""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables
from robots.frames import rot2


def nominal_offset(v: Variables, st: Structure, k: int, m: int) -> cp.Expression:
    """``R(θ_m) p_k`` with the piecewise-linear sin/cos of cycle ``m`` (eq. 3.3)."""
    px, py = st.nominal_xy[k]
    return cp.hstack([v.cos[m] * px - v.sin[m] * py, v.sin[m] * px + v.cos[m] * py])


def _reach_rows(v: Variables, st: Structure, row: int, k: int, e: int) -> list[cp.Constraint]:
    """Foothold ``F[row]`` of leg ``k`` within reach from stance ``c_e``."""
    m = st.stance_cycle(e)
    w = v.F[row, :2] - v.C[e, :2] - nominal_offset(v, st, k, m)
    shrink = st.reach_shrink
    if st.reach_model == "disc":
        S = st.params.disc_sides
        ang = 2 * np.pi * np.arange(S) / S
        P = np.column_stack([np.cos(ang), np.sin(ang)])
        apothem = st.disc_radius[k] * math.cos(math.pi / S)
        return [P @ w <= apothem - shrink]
    lo, hi = st.box_lo[k] + shrink, st.box_hi[k] - shrink
    corner = float(np.linalg.norm(np.maximum(abs(st.box_lo[k]), abs(st.box_hi[k]))))
    return box_rows(v, st, w, lo, hi, m, corner + shrink / 2)


def box_rows(v: Variables, st: Structure, w, lo, hi, m: int, wmax: float) -> list:
    """``lo ≤ R(ψ)ᵀ w ≤ hi`` at both ends ψ of cycle ``m``'s selected yaw segment (convex-hull
    form over the walk's segments; a single segment needs no selector)."""
    segs = st.segments
    G, h = [], []
    for g in segs:
        for psi in (g.lo, g.hi):
            Rt = rot2(psi).T
            G += [Rt, -Rt]
            h += [hi, -lo]
    G = np.vstack(G)
    h = np.concatenate(h)
    if len(segs) == 1:
        return [G @ w <= h]
    assert v.seg is not None
    S = v.seg[m]
    if st.params.reach_gating == "bigm":
        per = len(h) // len(segs)
        E = np.zeros((len(h), len(segs)))
        for q in range(len(segs)):
            E[q * per : (q + 1) * per, q] = 1.0
        return [G @ w <= h + 2 * wmax * (1 - E @ S)]
    # convex-hull (disaggregated) form over the segments: w = Σ_k w_k, G_k w_k ≤ h_k σ_k
    # (tight; a big-M version, G_k w ≤ h_k + M (1 - σ_k), relaxes the box by M/2 whenever the
    # LP splits σ between two segments, e.g. at θ = 0 on a straight walk)
    K = len(segs)
    Wk = cp.Variable((K, 2), name=f"segw{m}")  # fixedqp.py finds the copies by this name
    cons = [cp.sum(Wk, axis=0) == w]
    per = len(h) // K
    for q in range(K):
        rows = slice(q * per, (q + 1) * per)
        cons.append(G[rows] @ Wk[q] <= h[rows] * S[q])
    return cons


def plan_order_reach_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    """Eq. 3.4–3.5 at the plan-order stances: every step within reach of ``c_i+1`` and
    ``c_i+n``, the initial feet of ``c_0`` and of their last stance (module docstring; in the
    MIQP only with ``FootstepParams.plan_order_reach`` or without the stance family)."""
    n, N = st.n, st.N
    cons: list[cp.Constraint] = []
    for i in range(N):
        k = st.leg(i)
        ends = sorted({i + 1, min(i + n, N)})
        for e in ends:
            cons += _reach_rows(v, st, i + n, k, e)
    for k in range(n):  # the initial feet: at c_0 (held with this horizon's first yaw; at a
        # chunk boundary c_0 is the previous chunk's final stance) and at the last stance
        # they are in, c_k
        for e in sorted({0, min(k, N)}):
            cons += _reach_rows(v, st, k, k, e)
    return cons


def step_height_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    """Eq. 3.6: ``|f_i,z − f_i−n,z| ≤ Δz_max``, each step's height change from the same leg's
    previous foothold (always in the MIQP)."""
    return [cp.abs(v.f[:, 2] - v.F[: st.N, 2]) <= st.dz_max]


def side_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    """Left feet stay left of their mirrored right feet in the trunk frame (every stance)."""
    n, N = st.n, st.N
    cons: list[cp.Constraint] = []
    by_leg = {}
    for p, (a, b) in enumerate(st.pairs):
        by_leg[a] = (p, a, b)
        by_leg[b] = (p, a, b)
    for i in range(N):
        k = st.leg(i)
        if k not in by_leg:
            continue
        p, a, b = by_leg[k]
        other = b if k == a else a
        d = (k - other) % n
        row_k, row_o = i + n, i + n - d
        left, right = (row_k, row_o) if k == a else (row_o, row_k)
        vec = v.F[left, :2] - v.F[right, :2]
        m = st.stance_cycle(i + 1)
        segs = st.segments
        gap = float(st.pair_gap[p])
        G, sel = [], []
        for j, g in enumerate(segs):
            for psi in (g.lo, g.hi):
                G.append([math.sin(psi), -math.cos(psi)])  # -(normal) · vec <= -gap
                sel.append(j)
        G = np.array(G)
        if len(segs) == 1:
            cons.append(G @ vec <= -gap)
            continue
        E = np.zeros((len(sel), len(segs)))
        E[np.arange(len(sel)), sel] = 1.0
        na, nb = st.nominal_xy[a], st.nominal_xy[b]
        reach = (
            float(np.max(np.linalg.norm(np.maximum(abs(st.box_lo), abs(st.box_hi)), axis=1)))
            if st.reach_model == "box"
            else float(st.disc_radius.max())
        )
        big = float(np.linalg.norm(na - nb)) + 2 * reach + gap + 0.01
        assert v.seg is not None
        cons.append(G @ vec <= -gap + big * (1 - E @ v.seg[m]))
    return cons
