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
    return [
        dz <= g + M * v.dz_up,
        dz >= g - M * (1 - v.dz_up),
        dz >= -g - M * v.dz_down,
        dz <= -g + M * (1 - v.dz_down),
        v.dz_up + v.dz_down <= 1,
        v.beta
        >= cp.reshape(v.dz_up + v.dz_down, (N, 1), order="C") @ np.ones((1, st.phases)) - (1 - v.T),
    ]


def phase_roughness(v: Variables, st: Structure) -> cp.Expression:
    """``u`` (M, B): rough swings per phase of each cycle (eq. 4.7's ``δ_zᵀ T``)."""
    S = np.zeros((st.M, st.N))
    for i in range(st.N):
        S[st.cycle(i), i] = 1.0
    return S @ v.beta
