"""Terrain roughness (thesis §4.2.1 item 2, eq. 4.3–4.5) and the linearised product β = δ_z·T.

``Δz_i = f_i,z - p_i-n,z`` with ``p`` the contact centre (``C``; ``C_0`` for the first cycle).
Binaries ``δ⁺, δ⁻`` mark a step that rises or drops more than ``γ_z``. The thesis writes
``δ⁺ = 1 ⇒ Δz ≥ γ_z`` (eq. 4.3–4.4); with a cost on δ that direction alone lets the solver
keep δ = 0, so we impose both directions (δ is then the exact indicator):
``Δz ≤ γ + M δ⁺``, ``Δz ≥ γ - M (1 - δ⁺)`` and symmetrically for ``δ⁻``, ``δ⁺ + δ⁻ ≤ 1``.
We count rough steps (``δ_z/γ_z = δ⁺ + δ⁻``, dimensionless) so that ``costs.terrain`` weighs
a count, not metres squared.

Product (the β of eq. 4.7): ``β_ij ≥ δ⁺_i + δ⁻_i - (1 - T_ij)``, ``β ≥ 0`` (the cost pushes β
down, so the lower bounds suffice). ``u_j = Σ_i β_ij`` per phase of each cycle.

Crowding (our addition, the family ``"crowding"``, off by default: ``FootstepParams.crowding``):
``u_j²`` only penalises two *rough* swings in one phase; with diagonal pairs a rough swing
usually travels with a flat one and ``u_j = 1`` whatever the gait, so the thesis' stated intent
("more supports during the transfer where the terrain is rough") needs more.
:func:`crowding_constraints` adds ``ρ_j ≥ β_ij`` (the phase has a rough swing), ``ρ_j ≤ 1`` and
``κ_j ≥ s_j - 1 - (n_l - 1)(1 - ρ_j)``, ``κ ≥ 0``, with ``s_j = Σ_i T_ij`` the legs swinging
in phase j: ``κ_j`` counts the legs that swing *with* a rough swing (the linearised product
``ρ_j (s_j - 1)``); its cost (weight ``costs.terrain``, objective.py) makes the plan lift a leg
alone where the height changes and keep the trot/tripod elsewhere. Off by default because the
MuJoCo check's controller falls on the crawls it makes (docs/design-notes.md, "crowding").
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure
from planner.footsteps.variables import Variables


def roughness_constraints(v: Variables, st: Structure, threshold: float) -> list[cp.Constraint]:
    n, N = st.n, st.N
    idx = [max(i - n, 0) for i in range(N)]
    dz = v.f[:, 2] - v.C[idx, 2]
    zs = np.concatenate([r.vertices[:, 2] for r in st.regions])
    M = float(zs.max() - zs.min()) + 2 * threshold + 1e-3
    g = threshold
    # δ = 0 on the flat steps (:func:`flat_steps`, a Parameter mask: chunk data)
    fixed = [v.dz_up <= v.rough_free, v.dz_down <= v.rough_free]
    return fixed + [
        dz <= g + M * v.dz_up,
        dz >= g - M * (1 - v.dz_up),
        dz >= -g - M * v.dz_down,
        dz <= -g + M * (1 - v.dz_down),
        v.dz_up + v.dz_down <= 1,
        v.beta
        >= cp.reshape(v.dz_up + v.dz_down, (N, 1), order="C") @ np.ones((1, st.phases)) - (1 - v.T),
    ]


def flat_steps(st: Structure, threshold: float) -> list[int]:
    """Steps whose foothold and reference contact centre lie on regions spanning less than
    ``γ_z`` in height: their δ_z are 0 in every plan (no binaries needed)."""
    n, N = st.n, st.N
    out = []
    for i in range(N):
        j = max(i - n, 0)  # C[j] is the mean of rows j..j+n-1 of F (steps j-n..j-1)
        regs = set(st.candidates[i])
        for q in range(j - n, j):
            regs |= set(st.candidates[q]) if q >= 0 else {st.start_regions[q + n]}
        zs = np.concatenate([st.regions[r].vertices[:, 2] for r in regs])
        if zs.max() - zs.min() < threshold:
            out.append(i)
    return out


def crowding_constraints(v: Variables, st: Structure) -> list[cp.Constraint]:
    """The crowding rows (module docstring): per cycle m and phase j, ``ρ_mj ≥ β_ij`` for every
    step i of the cycle, ``ρ_mj ≤ 1``, and ``κ_mj ≥ s_mj − 1 − (n_l − 1)(1 − ρ_mj)`` with
    ``s_mj`` the legs swinging in the phase (``κ ≥ 0`` by its declaration)."""
    S = cycle_matrix(st)
    return [
        S.T @ v.rough_phase >= v.beta,  # row i: step i's cycle
        v.rough_phase <= 1,
        v.crowd >= S @ v.T - 1 - (st.n - 1) * (1 - v.rough_phase),
    ]


def cycle_matrix(st: Structure) -> np.ndarray:
    """``S[m, i] = 1`` when step ``i`` belongs to cycle ``m``, (M, N)."""
    S = np.zeros((st.M, st.N))
    for i in range(st.N):
        S[st.cycle(i), i] = 1.0
    return S


def phase_roughness(v: Variables, st: Structure) -> cp.Expression:
    """``u`` (M, B): rough swings per phase of each cycle (eq. 4.7's ``δ_zᵀ T``)."""
    return cycle_matrix(st) @ v.beta
