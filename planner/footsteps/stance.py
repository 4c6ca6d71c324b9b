"""Stance compatibility: a common trunk position for every set of footholds that can stand
together (thesis §3.2.1, reach model eq. 3.3–3.5, extended to every stance a gait can produce).

Why. :mod:`.reach` checks each foothold at the plan-order stances ``c_i+1`` and ``c_i+n``. A
gait that swings several legs in one phase (a trot, a tripod) produces stances that are not
plan-order stances: on flat-littledog the first trot phase moved RH 17 cm while LH stayed, and
LittleDog's reach allows only 13.4 cm between its hind feet, so no trunk position reached all
feet of that stance (stage 2 then reported a 5–12 cm reach excess on every built-in scene).

Which footholds stand together. Each cycle has its own block of phases (:mod:`.gait`), so
cycles are strictly ordered in time. Leg ``k``'s foothold of cycle ``c`` is on the ground from
its touchdown in cycle ``c`` until its next step in cycle ``c + 1``; in that time every other
leg ``j`` stands on its foothold of cycle ``c - 1``, ``c`` or ``c + 1`` (cycle ``-1``: the
initial stance). A trimmed step repeats the leg's previous foothold, so the rule still holds.
Every such pair is constrained, whatever the gait binaries choose: the constraint does not
depend on ``T`` (for a crawl it is conservative: it bounds the stride per cycle by the sum of
two boxes).

``FootstepParams.stance_fraction`` scales every reach polygon toward the nominal foot (1: the
robot's full reach; smaller keeps a margin for tracking errors).

Box model (exact, pairwise). The trunk position ``x`` reaches foot ``a`` of leg ``k`` iff
``x ∈ F[a] - R p_k - R B_k`` (``B_k = [lo_k, hi_k]`` the trunk-frame box). With one trunk yaw
every set is an axis-aligned box in the trunk frame, and axis-aligned boxes have a common
point iff they intersect pairwise (Helly's theorem in 1-D, per axis). Two of them intersect iff

    lo_k - hi_j ≤ R(ψ)ᵀ w_ab ≤ hi_k - lo_j,   w_ab = (F[a] - R(θ) p_k) - (F[b] - R(θ) p_j),

with ``R(θ) p`` from the piecewise-linear sin/cos of the later of the two cycles (the yaw the
stance is held with, as :mod:`.reach` does) and ``R(ψ)ᵀ`` at both ends of each of its yaw
segments (convex-hull form over the segment selectors, as :func:`.reach._reach_rows`). The
limits are shrunk by the chord errors: ``|w| (1 - cos(Δψ/2))`` for rotating by a segment end
and ``|p_k - p_j| (1 - cos(Δψ/2))`` for the piecewise-linear sin/cos.

Disc model (exact up to the polygon, by triples). The reach disc of leg ``k`` with radius
``ρ_k`` (the circle inscribed in stage 2's trunk-frame octagon, so it lies inside the polygon
stage 2 uses at any yaw) puts the trunk in a disc around ``F[a] - R p_k``, in the world frame
whatever the yaw. Discs obey no pairwise rule in 2-D, but Helly's theorem in the plane does
with triples: convex sets have a common point iff every three of them do. So for every triple
of footholds of three different legs from two consecutive cycles (they can stand together
pairwise) an auxiliary trunk position ``x_abc`` is placed inside the three sets, each disc
replaced by the regular ``disc_sides``-gon inscribed in it (world frame). Three sets span at
most two cycles, so this covers every stance the gait can produce.
"""

from __future__ import annotations

import itertools
import math

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from planner.footsteps.reach import box_rows, nominal_offset
from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables

#: sides of stage 2's reach octagon (planner/motion/kinematics.py DISC_SIDES)
STAGE2_SIDES = 8
#: sides of the world-frame polygon inscribed in each reach disc for the stance triples
STANCE_SIDES = 16


def stance_rows(st: Structure) -> list[tuple[int, int, int]]:
    """Rows of ``F`` that hold each leg's foothold of cycle ``c`` (``c = -1``: the initial
    stance), as ``(row, leg, cycle)``."""
    n, N = st.n, st.N
    out = [(k, k, -1) for k in range(n)]
    for i in range(N):
        out.append((i + n, i % n, i // n))
    return out


def compatible_pairs(st: Structure) -> list[tuple[int, int, int, int, int]]:
    """Every pair of footholds of different legs that can stand together:
    ``(row_a, leg_k, row_b, leg_j, cycle)`` with ``cycle`` the later of the two cycles."""
    rows = stance_rows(st)
    out = []
    for (a, k, ca), (b, j, cb) in itertools.combinations(rows, 2):
        if k == j or abs(ca - cb) > 1:
            continue
        out.append((a, k, b, j, max(ca, cb, 0)))
    return out


def compatible_triples(st: Structure) -> list[tuple[tuple[int, int], ...]]:
    """Every triple of footholds of three different legs within two consecutive cycles, as
    ``((row, leg), (row, leg), (row, leg))``, with the later cycle last: ``(..., cycle)``."""
    rows = stance_rows(st)
    out = []
    for trip in itertools.combinations(rows, 3):
        legs = {r[1] for r in trip}
        cyc = [r[2] for r in trip]
        if len(legs) < 3 or max(cyc) - min(cyc) > 1:
            continue
        out.append(tuple((r[0], r[1]) for r in trip) + ((max(max(cyc), 0), -1),))
    return out


def _disc_constraints(v: Variables, st: Structure, chord: float) -> list[cp.Constraint]:
    """The disc model's rows (module docstring), one matrix constraint for all triples.

    Row ``(q, foot a of leg k, side s)``, in that order: ``P_s · (X_q - F_a + R(θ_m) p_k) <=
    ρ_k - shrink``, with ``P_s · R(θ_m) p_k = cos_m (P_s · p_k) + sin_m (P_s × p_k)`` (the
    piecewise-linear sin/cos of cycle ``m``). Built from selection matrices rather than one
    expression per foot: the hexapod's 300 triples made 900 constraints whose compilation was
    most of a chunk's (flat-hexapod: 1.7 s to build, 5.5 s to compile, measured 2026-12-18)."""
    S = STANCE_SIDES
    ang = 2 * np.pi * np.arange(S) / S
    Pc, Ps = np.cos(ang), np.sin(ang)
    rho = st.disc_radius * math.cos(math.pi / STAGE2_SIDES) * math.cos(math.pi / S)
    rho = rho * st.params.stance_fraction
    nom = float(np.max(np.linalg.norm(st.nominal_xy, axis=1)))
    shrink = nom * chord * math.sqrt(2) + 1e-4  # piecewise-linear sin/cos on R p_k
    trips = compatible_triples(st)
    if not trips:
        return []
    X = cp.Variable((len(trips), 2), name="trunk_xy")
    # one entry j per (triple, foot), in the order the rows are wanted
    q_of, row_of, leg_of, cyc_of = [], [], [], []
    for q, (*feet, (m, _)) in enumerate(trips):
        for a, k in feet:
            q_of.append(q)
            row_of.append(a)
            leg_of.append(k)
            cyc_of.append(min(m, st.M - 1))
    J = len(q_of)
    cols = np.arange(J)

    def select(idx: list[int], width: int) -> sp.csr_matrix:
        return sp.csr_matrix((np.ones(J), (cols, np.asarray(idx))), shape=(J, width))

    F = v.F[:, :2]
    d = select(q_of, len(trips)) @ X - select(row_of, F.shape[0]) @ F  # X_q - F_a, (J, 2)
    cyc = select(cyc_of, st.M)
    cos, sin = cyc @ v.cos, cyc @ v.sin  # (J,)
    px, py = st.nominal_xy[leg_of, 0], st.nominal_xy[leg_of, 1]
    C_cos = np.outer(Pc, px) + np.outer(Ps, py)  # P_s · p_k, (S, J)
    C_sin = np.outer(Ps, px) - np.outer(Pc, py)  # P_s × p_k
    ones = np.ones((S, 1))
    lhs = (
        Pc[:, None] @ cp.reshape(d[:, 0], (1, J), order="F")
        + Ps[:, None] @ cp.reshape(d[:, 1], (1, J), order="F")
        + cp.multiply(C_cos, ones @ cp.reshape(cos, (1, J), order="F"))
        + cp.multiply(C_sin, ones @ cp.reshape(sin, (1, J), order="F"))
    )
    rhs = np.repeat((rho[leg_of] - shrink)[None, :], S, axis=0)
    return [lhs <= rhs]  # (S, J): column-major, so side fastest within each (q, foot)


def stance_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    """The stance-compatibility family (see module docstring)."""
    half = st.params.yaw_segment / 2
    chord = 1 - math.cos(half)
    if st.reach_model == "disc":
        return _disc_constraints(v, st, chord)
    cons: list[cp.Constraint] = []
    for a, k, b, j, m in compatible_pairs(st):
        m = min(m, st.M - 1)
        dp = float(np.linalg.norm(st.nominal_xy[k] - st.nominal_xy[j]))
        w = (v.F[a, :2] - nominal_offset(v, st, k, m)) - (v.F[b, :2] - nominal_offset(v, st, j, m))
        f = st.params.stance_fraction
        lo = f * (st.box_lo[k] - st.box_hi[j])
        hi = f * (st.box_hi[k] - st.box_lo[j])
        wmax = float(np.linalg.norm(np.maximum(abs(lo), abs(hi))))
        shrink = (wmax + dp * math.sqrt(2)) * chord + 1e-4
        cons += box_rows(v, st, w, lo + shrink, hi - shrink, m, wmax)
    return cons
