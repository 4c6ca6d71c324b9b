"""Stage 2: robust CoM and angular-momentum motion maximising the CWC margin (thesis §4.2.2).

``plan_motion(scenario, robot, regions, footsteps) -> MotionResult``:

1. :mod:`.schedule` — knots every ``dt`` over rest / swing / transfer segments, the feet in
   contact at each knot, the nominal CoM r*; degenerate supports refused (infeasible).
2. :mod:`planner.cwc` — the CWC of every knot's stance (eq. 2.6–2.8), facets normalised by
   eq. 2.10 with the disturbance at r*.
3. :mod:`.problem` — the SOCP of eq. 4.8–4.10, solved by Clarabel twice (Dai & Tedrake's
   iteration): pass 1 with B_r centred on the footstep-based r* (CoM within
   ``first_pass_radius`` of it), pass 2 with B_r (1 × 1 × 0.5 cm) re-centred on pass 1's CoM, so
   the robust bound on |k_G|_1 holds for the CoM actually planned.
   :mod:`.kinematics` keeps every stance foot within reach of the trunk the CoM implies
   (Dai & Tedrake 2016's kinematic constraints, thesis §3.2.1's reach model) and the CoM
   height in a band.
4. :mod:`.forces` — contact forces inside the cones realising each knot's wrench.
5. :mod:`planner.metrics` — the reported margins are recomputed from the final trajectory.

Infeasible inputs return ``MotionResult(status="infeasible")`` whose message names the knot,
phase and time and the reason; no traceback.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from planner import conic, metrics
from planner.conic import ConicSolution
from planner.cwc import MARGIN_DEFINITION, Cwc, compute_cwc, contact_wrench
from planner.motion import kinematics
from planner.motion import problem as fam
from planner.motion.forces import recover_forces
from planner.motion.params import MotionParams
from planner.motion.schedule import Schedule, ScheduleError, build_schedule
from planner.plan import ContactForce, Footstep, Motion
from planner.results import MotionResult

__all__ = ["MotionParams", "Schedule", "build_schedule", "plan_motion", "solve_schedule"]


def _stance_cwcs(schedule: Schedule, n_edges: int) -> list[Cwc]:
    memo: dict = {}
    out = []
    for cs in schedule.contacts:
        key = tuple((c.position, c.normal, c.mu) for c in cs)
        if key not in memo:
            memo[key] = compute_cwc(
                [c.position for c in cs], [c.normal for c in cs], [c.mu for c in cs], n_edges
            )
        out.append(memo[key])
    return out


def _assemble(
    schedule, cwcs, mass, params, r_star, radius, eps_lower, robot=None, reach_upper=None
):
    L = fam.Layout(schedule.n_knots)
    c = fam.Conic(L.n)
    fam.integration(c, L, params.dt)
    fam.rest(c, L, schedule.nominal_com[0], schedule.nominal_com[-1])
    fam.cwc_margin(
        c,
        L,
        mass,
        [cw.normalised_facets(r_star[k]) for k, cw in enumerate(cwcs)],
        [cw.E for cw in cwcs],
        eps_lower,
    )
    fam.height_band(c, L, schedule.nominal_com[:, 2], params.height_band)
    if robot is not None and params.reach_fraction is not None:
        kinematics.reach(c, L, schedule, robot, params.reach_fraction)
        if params.extension_fraction is not None:
            kinematics.leg_length(c, L, schedule, robot, params.extension_fraction)
        if reach_upper is not None:
            kinematics.reach_bound(c, L, reach_upper)
    kinematics.reach_slack(c, L)
    semi = np.asarray(params.com_ellipsoid, dtype=float)
    fam.angular_momentum_bound(c, L, mass, r_star, semi)
    fam.com_ellipsoid(c, L, r_star, np.broadcast_to(radius, 3))
    fam.worst_margin(c, L)
    P, q = fam.objective(
        L,
        params.weight_angular,
        params.weight_acceleration,
        params.weight_margin,
        params.weight_worst_margin * schedule.n_knots,
        params.weight_reach,
        params.weight_jerk,
        params.dt,
    )
    A, b = c.matrices()
    return L, P, q, A, b, conic.cones(c.eq.n, c.ineq.n, c.soc_dims)


def _solve(P, q, A, b, cones) -> ConicSolution:
    return conic.solve(P, q, A, b, cones)


def _diagnose(schedule, cwcs, mass, params, r_star, radius, robot=None) -> str:
    """Why pass 1 is infeasible: re-solve with the margin free and name the worst knot."""
    _, P, q, A, b, cones = _assemble(schedule, cwcs, mass, params, r_star, radius, -1e6, robot)
    L = fam.Layout(schedule.n_knots)
    sol = _solve(P, q, A, b, cones)
    if sol.x is None:
        return (
            "the rest, height and CoM-set constraints cannot be met together "
            f"(check com_height and the stance heights; solver: {sol.status})"
        )
    eps = sol.x[L.idx("eps")[:, 0]]
    k = int(np.argmin(eps))
    cs = schedule.contacts[k]
    mus = sorted({c.mu for c in cs})
    mu_txt = "=" + "/".join(f"{m:g}" for m in mus)
    return (
        f"knot {k} (phase {schedule.phase_of_knot[k]}, t={schedule.t[k]:.2f} s, "
        f"{schedule.kind_of_knot[k]} on {' '.join(c.leg for c in cs)}): the best CWC margin is "
        f"{eps[k]:.3g} < eps_L={params.margin_lower_bound:g}; with mu{mu_txt} no contact "
        "forces inside the friction cones can hold the robot through this motion"
    )


def solve_schedule(
    schedule: Schedule, mass: float, params: MotionParams, robot=None
) -> MotionResult:
    """Solve the motion SOCP over a built schedule (see module docstring). With ``robot``
    (and ``params.reach_fraction`` set) the kinematic family of :mod:`.kinematics` applies."""
    t_build = time.perf_counter()
    cwcs = _stance_cwcs(schedule, params.friction_edges)
    r_star = schedule.nominal_com
    least = upper = None
    if robot is not None and params.reach_fraction is not None:
        least = kinematics.least_excess(schedule, robot, params)
        if params.reach_tolerance is not None:
            upper = least + params.reach_tolerance

    def assemble(r_c, radius, upper):
        return _assemble(
            schedule, cwcs, mass, params, r_c, radius, params.margin_lower_bound, robot, upper
        )

    L, P, q, A, b, cones = assemble(r_star, params.first_pass_radius, upper)
    build_s = time.perf_counter() - t_build
    s1 = _solve(P, q, A, b, cones)
    notes = []
    if s1.status == "infeasible" and upper is not None:
        # the reach bound with the dynamics: fall back to the penalty alone, and say so
        upper = None
        L, P, q, A, b, cones = assemble(r_star, params.first_pass_radius, upper)
        s1b = _solve(P, q, A, b, cones)
        s1 = replace(s1b, solve_s=s1.solve_s + s1b.solve_s)
        notes.append("the reach bound was dropped (infeasible with the dynamics)")
    extras = {
        "knots": schedule.n_knots,
        "variables": L.n,
        "constraints": A.shape[0],
        "facets": int(sum(c.n_facets for c in cwcs)),
        "pass1_s": s1.solve_s,
        "iterations": [s1.iterations],
    }
    if s1.x is None:
        if s1.status == "infeasible":
            msg = _diagnose(schedule, cwcs, mass, params, r_star, params.first_pass_radius, robot)
        else:
            msg = f"the motion SOCP failed in the solver ({s1.status})"
        return MotionResult(
            s1.status, msg, None, build_time_s=build_s, solve_time_s=s1.solve_s, extras=extras
        )
    # pass 2: B_r around pass 1's CoM
    t2 = time.perf_counter()
    r1 = s1.x[L.idx("r")]
    _, P, q, A, b, cones = assemble(r1, np.asarray(params.com_ellipsoid, dtype=float), upper)
    build_s += time.perf_counter() - t2
    s2 = _solve(P, q, A, b, cones)
    extras["iterations"].append(s2.iterations)
    sol, r_star_final = (s2, r1) if s2.x is not None else (s1, r_star)
    status = s2.status if s2.x is not None else "feasible"
    t_f = time.perf_counter()
    motion = _motion(schedule, cwcs, mass, params, L, sol.x, r_star_final)
    solve_s = s1.solve_s + s2.solve_s + (time.perf_counter() - t_f)
    if s2.x is None:
        notes.insert(0, f"second pass failed ({s2.status}); first pass kept")
    extras["forces_ok"] = motion[1]
    extras["accuracy"] = sol.accuracy  # "reduced": Clarabel's AlmostSolved (planner/conic.py)
    excess = np.maximum(sol.x[L.idx("sr")[:, 0]], 0.0)
    extras["reach_excess_m"] = float(excess.max())
    if least is not None:
        extras["reach_forced_m"] = float(least.max())
        if least.max() > 1e-4:
            k = int(np.argmax(least))
            notes.append(
                f"the footholds leave no trunk position within reach at "
                f"{int((least > 1e-4).sum())} knots (worst {100 * least[k]:.1f} cm at knot "
                f"{k}, t={schedule.t[k]:.2f} s, phase {schedule.phase_of_knot[k]})"
            )
        chosen = excess - least  # within reach_tolerance unless the bound was dropped
        if chosen.max() > (params.reach_tolerance or 0.0) + 1e-3:
            k = int(np.argmax(chosen))
            notes.append(
                f"the CoM leaves the feet {100 * chosen[k]:.1f} cm further out of reach than "
                f"the footholds force (knot {k}, t={schedule.t[k]:.2f} s)"
            )
    msg = "; ".join(notes)
    if not motion[1]:
        status = "feasible"
        msg = "; ".join(x for x in (msg, "the contact-force QP did not converge") if x)
    return MotionResult(
        status,
        msg,
        motion[0],
        objective=sol.objective,
        build_time_s=build_s,
        solve_time_s=solve_s,
        extras=extras,
    )


def _motion(schedule, cwcs, mass, params, L, x, r_star) -> tuple[Motion, bool]:
    r, v, a = x[L.idx("r")], x[L.idx("v")], x[L.idx("a")]
    kO, kd, s = x[L.idx("kO")], x[L.idx("kd")], x[L.idx("s")][:, 0]
    kG = kO - mass * np.cross(r, v)
    kdG = kd - mass * np.cross(r, a)
    wrenches = np.array([contact_wrench(mass, r[k], a[k], kdG[k]) for k in range(L.K)])
    forces, ok = recover_forces(
        [schedule.positions(k) for k in range(L.K)],
        [schedule.normals(k) for k in range(L.K)],
        [schedule.mus(k) for k in range(L.K)],
        wrenches,
        params.friction_edges,
    )
    margins = np.array([cwcs[k].margin(wrenches[k], r[k]) for k in range(L.K)])
    contacts = [
        [
            ContactForce(
                leg=c.leg,
                position=list(c.position),
                normal=list(c.normal),
                mu=c.mu,
                force=[float(x) for x in f],
            )
            for c, f in zip(cs, fk)
        ]
        for cs, fk in zip(schedule.contacts, forces)
    ]
    motion = Motion(
        mass=float(mass),
        t=schedule.t.tolist(),
        com=r.tolist(),
        com_velocity=v.tolist(),
        com_acceleration=a.tolist(),
        angular_momentum=kG.tolist(),
        angular_momentum_rate=kdG.tolist(),
        angular_momentum_bound=s.tolist(),
        cwc_margin=margins.tolist(),
        contacts=contacts,
        phase_of_knot=schedule.phase_of_knot.tolist(),
        margin_definition=MARGIN_DEFINITION,
    )
    return motion, ok


def plan_motion(scenario, robot, regions, footsteps: list[Footstep]) -> MotionResult:
    """Plan the CoM and angular momentum over stage 1's footsteps (thesis eq. 4.8–4.10)."""
    params = MotionParams.from_settings(scenario.motion, robot)
    try:
        schedule = build_schedule(footsteps, robot.leg_names, regions, params)
    except ScheduleError as e:
        return MotionResult("infeasible" if e.kind == "infeasible" else "error", str(e), None)
    return solve_schedule(schedule, robot.mass, params, robot)


# keep the metrics module importable from here for callers that evaluate plans
cwc_margins = metrics.cwc_margins
