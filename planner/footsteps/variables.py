"""The decision variables and Parameters of the footstep MIQP (one container, no constraints).

Shapes (``n`` legs, ``N`` steps, ``M`` cycles, ``B`` phases per cycle block):

* ``f`` (N, 3) footholds [m]; ``f0`` (n, 3) Parameter, the initial stance; ``F`` = [f0; f];
* ``C`` (N+1, 3) contact centres, ``C[i]`` the mean of the stance before step ``i`` (eq. 3.2);
* ``theta``, ``sin``, ``cos`` (M,) one trunk yaw per cycle and its piecewise-linear sin/cos;
* ``seg[m]`` binary yaw-segment selectors of cycle ``m`` (``seg_cos[m]`` too if separate);
* ``H[i]`` binary region selectors of step ``i`` over its candidate regions (eq. 3.7);
* ``t`` (N,) binary trimming (eq. 3.13); ``T`` (N, B) binary gait matrix (eq. 4.1);
* ``dz_up``, ``dz_down`` (N,) binary roughness indicators (eq. 4.3–4.4); ``beta`` (N, B) ≥ 0
  the linearised products δ_z·T (eq. 4.7);
* ``rough_phase`` (M, B) in [0, 1], 1 if a phase has a rough swing; ``crowd`` (M, B) ≥ 0 the
  other legs swinging with it (see :mod:`.terrain`);
* Parameters ``goal`` (n, 3), ``theta0``, ``goal_yaw``, ``yaw_ref`` (M,) the reference yaw per
  cycle (:func:`.structure.yaw_reference`).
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
    seg: list[cp.Variable | None]
    seg_cos: list[cp.Variable | None]
    H: list[cp.Variable | None]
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

    def segment_selector(self, m: int, k: int) -> cp.Expression | float:
        """The binary saying cycle ``m`` uses yaw segment ``k`` (1.0 if it has only one)."""
        s = self.seg[m]
        return 1.0 if s is None else s[k]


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
    seg = [
        cp.Variable(len(s), boolean=boolean, name=f"seg{m}") if len(s) > 1 else None
        for m, s in enumerate(st.yaw_segments)
    ]
    if st.params.yaw_formulation == "separate":
        seg_cos = [
            cp.Variable(len(s), boolean=boolean, name=f"segc{m}") if len(s) > 1 else None
            for m, s in enumerate(st.yaw_segments)
        ]
    else:
        seg_cos = [None] * M
    H = [
        cp.Variable(len(c), boolean=boolean, name=f"H{i}") if len(c) > 1 else None
        for i, c in enumerate(st.candidates)
    ]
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
    )  # fmt: skip
