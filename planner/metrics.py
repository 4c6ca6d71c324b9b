"""Stability metrics usable on any trajectory (CWC plan, ZMP baseline, a simulation log).

* :func:`cwc_margins` — the eq. 2.10 margin per knot (planner/cwc.py has the definition and
  its handling of degenerate stances), from CoM, CoM acceleration and k̇_G;
* :func:`angular_momentum_l1` — ``|k_G|_1`` per knot (thesis fig. 5.7, 5.10 right);
* :func:`force_feasibility` — do the given contact forces lie in the exact friction cones and
  produce the wrench the motion needs (eq. 2.4)?

Units: m, s, kg, N, N m, N m s; world frame, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.cwc import GRAVITY, compute_cwc, contact_wrench


def cwc_margins(
    mass: float, com, com_acc, kdot_G, contacts, n_edges: int, disturbance=None
) -> np.ndarray:
    """Eq. 2.10 CWC margin at every knot [N, N m].

    Args:
        mass: robot mass [kg].
        com, com_acc, kdot_G: (K, 3) CoM [m], CoM acceleration [m/s²], centroidal angular
            momentum rate [N m].
        contacts: per knot, a sequence of (position, normal, mu) of the feet in contact.
        n_edges: edges of each linearised friction cone.
        disturbance: D of the disturbance set (default the 6-D wrench ball, Q_d = I).

    The disturbance is applied at the knot's CoM. Negative where the wrench is outside the CWC.
    """
    com = np.asarray(com, dtype=float)
    out = np.empty(len(com))
    for k, cs in enumerate(contacts):
        if len(cs) == 0:
            out[k] = -np.inf
            continue
        P = np.array([c[0] for c in cs], dtype=float)
        N = np.array([c[1] for c in cs], dtype=float)
        mu = [float(c[2]) for c in cs]
        cwc = compute_cwc(P, N, mu, n_edges)
        w = contact_wrench(mass, com[k], com_acc[k], kdot_G[k])
        out[k] = cwc.margin(w, com[k], disturbance)
    return out


def angular_momentum_l1(k_G) -> np.ndarray:
    """``|k_G|_1`` per knot [N m s]."""
    return np.abs(np.asarray(k_G, dtype=float)).sum(axis=1)


@dataclass(frozen=True)
class ForceCheck:
    """Result of :func:`force_feasibility`.

    Attributes:
        force_residual: max over knots of |Σ f − m (r̈ − g)| [N].
        moment_residual: max over knots of |Σ (p − r) × f − k̇_G| [N m].
        cone_violation: max over forces of ``|f_t| − μ f_n`` (≤ 0 inside the exact cone) [N].
        ok: all three within the tolerances given.
    """

    force_residual: float
    moment_residual: float
    cone_violation: float
    ok: bool


def force_feasibility(
    mass: float,
    com,
    com_acc,
    kdot_G,
    contacts,
    *,
    tol_force: float = 1e-4,
    tol_moment: float = 1e-4,
    tol_cone: float = 1e-6,
) -> ForceCheck:
    """Newton–Euler (eq. 2.4) and Coulomb check of contact forces.

    ``contacts`` per knot: sequence of (position, normal, mu, force). Tolerances are absolute
    (N, N m, N).
    """
    fr = mr = cv = 0.0
    for k, cs in enumerate(contacts):
        r = np.asarray(com[k], dtype=float)
        F = np.zeros(3)
        Mo = np.zeros(3)
        for p, n, mu, f in cs:
            p, n, f = (np.asarray(x, dtype=float) for x in (p, n, f))
            n = n / np.linalg.norm(n)
            F += f
            Mo += np.cross(p - r, f)
            fn = float(f @ n)
            ft = float(np.linalg.norm(f - fn * n))
            cv = max(cv, ft - mu * fn, -fn)
        need = mass * (np.asarray(com_acc[k], dtype=float) - GRAVITY)
        fr = max(fr, float(np.linalg.norm(F - need)))
        mr = max(mr, float(np.linalg.norm(Mo - np.asarray(kdot_G[k], dtype=float))))
    return ForceCheck(fr, mr, cv, fr <= tol_force and mr <= tol_moment and cv <= tol_cone)
