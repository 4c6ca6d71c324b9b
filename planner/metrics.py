"""Stability metrics usable on any trajectory (CWC plan, ZMP baseline, a simulation log):
:func:`cwc_margins`, the eq. 2.10 margin per knot (planner/cwc.py has the definition and its
handling of degenerate stances), from CoM, CoM acceleration and k̇_G.

Units: m, s, kg, N, N m, N m s; world frame, z up.
"""

from __future__ import annotations

import numpy as np

from planner.cwc import compute_cwc, contact_wrench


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
