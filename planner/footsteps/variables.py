"""The decision variables and Parameters of the footstep MIQP (one container, no constraints).

Shapes (``n`` legs, ``N`` steps, ``M`` cycles, ``B`` phases per cycle block):

* ``f`` (N, 3) footholds [m]; ``f0`` (n, 3) Parameter, the initial stance; ``F`` = [f0; f];
* ``C`` (N+1, 3) contact centres, ``C[i]`` the mean of the stance before step ``i`` (eq. 3.2);
* ``theta``, ``sin``, ``cos`` (M,) one trunk yaw per cycle and its piecewise-linear sin/cos;
* ``seg`` (M, S) binary yaw-segment selectors over the walk's grid ``st.segments``
  (``seg_cos`` too if separate; None when the grid has one segment);
* ``H`` (N, R) binary region selectors over all regions (eq. 3.7; None for one region);
* ``t`` (N,) binary trimming (eq. 3.13); ``T`` (N, B) binary gait matrix (eq. 4.1);
* ``dz_up``, ``dz_down`` (N,) binary roughness indicators (eq. 4.3–4.4); ``beta`` (N, B) ≥ 0
  the linearised products δ_z·T (eq. 4.7);
* ``rough_phase`` (M, B) in [0, 1], 1 if a phase has a rough swing; ``crowd`` (M, B) ≥ 0 the
  other legs swinging with it (see :mod:`.terrain`);
* Parameters ``goal`` (n, 3), ``theta0``, ``goal_yaw``, ``yaw_ref`` (M,) the reference yaw per
  cycle (:func:`.structure.yaw_reference`);
* chunk Parameters (what differs between the chunks of a walk, structure.py): ``allowed``
  (N, R) the regions each step may use, ``seg_mask`` (M, S) the segments each cycle may use,
  ``trim_free`` (N,) 1 where a step may be trimmed, ``rough_free`` (N,) 1 where a step may be
  rough, ``bigm_xy[r]`` (N, rows of region r) and ``bigm_z`` (N, R) the big-M bounds [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from planner.footsteps.structure import Structure


@dataclass
class Variables:
    f: cp.Variable
    f0: cp.Parameter
    F: cp.Expression
    C: cp.Expression
    theta: cp.Variable
    sin: cp.Variable
    cos: cp.Variable
    seg: cp.Variable | None
    seg_cos: cp.Variable | None
    H: cp.Variable | None
    t: cp.Variable
    T: cp.Variable
    dz_up: cp.Variable
    dz_down: cp.Variable
    beta: cp.Variable
    rough_phase: cp.Variable
    crowd: cp.Variable
    goal: cp.Parameter
    theta0: cp.Parameter
    goal_yaw: cp.Parameter
    yaw_ref: cp.Parameter
    allowed: cp.Parameter
    seg_mask: cp.Parameter
    trim_free: cp.Parameter
    rough_free: cp.Parameter
    bigm_xy: list[cp.Parameter]
    bigm_z: cp.Parameter


def make_variables(st: Structure, *, relaxed: bool = False) -> Variables:
    """The variables of ``st``'s MIQP; ``relaxed``: the binaries as plain continuous
    variables (the polish QP fixes them with equalities, :mod:`.polish`)."""
    n, N, M, B = st.n, st.N, st.M, st.phases
    boolean = not relaxed
    f = cp.Variable((N, 3), name="f")
    f0 = cp.Parameter((n, 3), name="f0")
    F = cp.vstack([f0, f])
    W = np.zeros((N + 1, n + N))
    for i in range(N + 1):
        W[i, i : i + n] = 1.0 / n
    C = W @ F
    S, R = len(st.segments), len(st.regions)
    seg = cp.Variable((M, S), boolean=boolean, name="seg") if S > 1 else None
    separate = st.params.yaw_formulation == "separate"
    seg_cos = cp.Variable((M, S), boolean=boolean, name="segc") if S > 1 and separate else None
    H = cp.Variable((N, R), boolean=boolean, name="H") if R > 1 else None
    return Variables(
        f=f, f0=f0, F=F, C=C,
        theta=cp.Variable(M, name="theta"), sin=cp.Variable(M, name="sin"),
        cos=cp.Variable(M, name="cos"), seg=seg, seg_cos=seg_cos, H=H,
        t=cp.Variable(N, boolean=boolean, name="t"),
        T=cp.Variable((N, B), boolean=boolean, name="T"),
        dz_up=cp.Variable(N, boolean=boolean, name="dz_up"),
        dz_down=cp.Variable(N, boolean=boolean, name="dz_down"),
        beta=cp.Variable((N, B), nonneg=True, name="beta"),
        rough_phase=cp.Variable((M, B), nonneg=True, name="rough_phase"),
        crowd=cp.Variable((M, B), nonneg=True, name="crowd"),
        goal=cp.Parameter((n, 3), name="goal"), theta0=cp.Parameter(name="theta0"),
        goal_yaw=cp.Parameter(name="goal_yaw"), yaw_ref=cp.Parameter(M, name="yaw_ref"),
        allowed=cp.Parameter((N, R), nonneg=True, name="allowed"),
        seg_mask=cp.Parameter((M, S), nonneg=True, name="seg_mask"),
        trim_free=cp.Parameter(N, nonneg=True, name="trim_free"),
        rough_free=cp.Parameter(N, nonneg=True, name="rough_free"),
        bigm_xy=[cp.Parameter((N, len(r.b_xy)), nonneg=True, name=f"bigm_xy{q}")
                 for q, r in enumerate(st.regions)],
        bigm_z=cp.Parameter((N, R), nonneg=True, name="bigm_z"),
    )  # fmt: skip
