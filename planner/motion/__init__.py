"""Stage 2: robust CoM and angular-momentum motion maximising the CWC margin (thesis §4.2.2).

``motion_schedule(scenario, robot, regions, footsteps) -> (MotionParams, Schedule)`` once, then
``solve_motion(schedule, robot, params) -> MotionResult`` (and the ZMP baseline
:func:`planner.motion.zmp.solve_zmp` over the same schedule); ``plan_motion`` does both:

1. :mod:`.schedule` — knots every ``dt`` over rest / swing / transfer segments, the feet in
   contact at each knot, the nominal CoM r*; degenerate supports refused (infeasible).
2. :mod:`planner.cwc` — the CWC of every knot's stance (eq. 2.6–2.8), facets normalised by
   eq. 2.10 with the disturbance at r*.
3. :mod:`.problem` — the SOCP of eq. 4.8–4.10, solved by Clarabel twice (Dai & Tedrake's
   iteration): pass 1 with B_r centred on the footstep-based r* (CoM within
   ``first_pass_radius`` of it), pass 2 with B_r (1 × 1 × 0.5 cm) re-centred on pass 1's CoM, so
   the robust bound on |k_G|_1 holds for the CoM actually planned.
   :mod:`.kinematics` keeps every stance foot (and every swinging foot, where the swing shape
   puts it at each knot) within reach of the trunk the CoM implies (Dai & Tedrake 2016's
   kinematic constraints, thesis §3.2.1's reach model) and the CoM height in a band;
   :mod:`.actuation` adds contact forces to the SOCP whose joint torques at the nominal
   stance stay within the URDF's effort limits (RA-L 2018).
4. :mod:`.forces` — contact forces inside the cones realising each knot's wrench (within the
   same torque limits).
5. :mod:`planner.metrics` — the reported margins are recomputed from the final trajectory.

Infeasible inputs return ``MotionResult(status="infeasible")`` whose message names the knot,
phase and time and the reason; no traceback.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from planner import conic
from planner.cwc import MARGIN_DEFINITION, Cwc, compute_cwc, contact_wrench
from planner.motion import actuation, kinematics
from planner.motion import problem as fam
from planner.motion.forces import recover_forces
from planner.motion.params import MotionParams
from planner.motion.schedule import Schedule, ScheduleError, build_schedule
from planner.plan import ContactForce, Footstep, Motion
from planner.results import MotionResult
from planner.scenario import Scenario
from robots.model import RobotModel

__all__ = [
    "MotionParams", "Schedule", "ScheduleError", "build_schedule", "motion_schedule",
    "plan_motion", "solve_motion",
]  # fmt: skip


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


def _assemble(schedule, cwcs, robot, params, r_star, radius, eps_lower, reach_upper=None):
    """The SOCP's matrices: the families of ``params.families`` in their order, then the
    objective (eq. 4.10). ``reach_upper`` is the ``reach_bound`` family's σ*_k + tolerance
    (None: the bound left out, as when it proved infeasible with the dynamics)."""
    n_lam = (
        actuation.force_count(schedule, params.friction_edges)
        if params.has("torque_limits") else 0
    )  # fmt: skip
    L = fam.Layout(schedule.n_knots, n_lam)
    c = fam.Conic(L.n)
    mass = robot.mass
    nominal = schedule.nominal_com
    add = {
        "integration": lambda: fam.integration(c, L, params.dt),
        "rest": lambda: fam.rest(c, L, nominal[0], nominal[-1]),
        "cwc_margin": lambda: fam.cwc_margin(
            c, L, mass, [cw.normalised_facets(r_star[k]) for k, cw in enumerate(cwcs)],
            [cw.E for cw in cwcs], eps_lower),
        "height_band": lambda: fam.height_band(c, L, nominal[:, 2], params.height_band),
        "reach": lambda: kinematics.reach(c, L, schedule, robot, params.reach_fraction),
        "leg_length": lambda: kinematics.leg_length(
            c, L, schedule, robot, params.extension_fraction),
        "swing_reach": lambda: kinematics.swing_reach(
            c, L, schedule, robot, params.reach_fraction),
        "swing_leg_length": lambda: kinematics.swing_leg_length(
            c, L, schedule, robot, params.extension_fraction),
        "reach_bound": lambda: None if reach_upper is None
        else kinematics.reach_bound(c, L, reach_upper),
        "reach_slack": lambda: kinematics.reach_slack(c, L),
        "angular_momentum_bound": lambda: fam.angular_momentum_bound(
            c, L, mass, r_star, np.asarray(params.com_ellipsoid, dtype=float)),
        "com_ellipsoid": lambda: fam.com_ellipsoid(c, L, r_star, np.broadcast_to(radius, 3)),
        "worst_margin": lambda: fam.worst_margin(c, L),
        "torque_limits": lambda: actuation.torque_limits(
            c, L, schedule, robot, mass, params.friction_edges, params.torque_fraction),
    }  # fmt: skip
    for family in params.families:
        add[family]()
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


def _diagnose(schedule, cwcs, robot, params, r_star, radius) -> str:
    """Why pass 1 is infeasible: the torque limits if it is feasible without them, else
    re-solve with the margin free (and no forces: λ ≥ 0 keeps the wrench in the cone) and
    name the worst knot."""
    if params.has("torque_limits"):
        free = params.without("torque_limits")
        L, P, q, A, b, cones = _assemble(
            schedule, cwcs, robot, free, r_star, radius, params.margin_lower_bound
        )
        if conic.solve(P, q, A, b, cones).x is not None:
            return (
                "no contact forces within the joints' effort limits "
                f"(torque_fraction={params.torque_fraction:g} of the URDF's, at the nominal "
                "stance's Jacobians) hold the robot through this motion; without the "
                "torque limits it plans"
            )
        params = free
    L, P, q, A, b, cones = _assemble(schedule, cwcs, robot, params, r_star, radius, -1e6)
    sol = conic.solve(P, q, A, b, cones)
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


def solve_motion(schedule: Schedule, robot: RobotModel, params: MotionParams) -> MotionResult:
    """Solve the motion SOCP over a built schedule (see module docstring): the constraint
    families of ``params.families``, the robot's mass and legs.

    ``torque_limits`` is imposed lazily, and exactly: the SOCP is solved without its force
    variables first and the contact forces recovered (forces.py; again within the limits if
    the least-squares forces exceed one); if every knot's forces are found, that optimum
    satisfies the family's rows and is the optimum with them (``extras["torque_rows"]``
    False). Only otherwise is the SOCP solved again with the
    family (True), which costs go2's stepping stones 1.5–2× the solve time."""
    limits = None
    if params.has("torque_limits"):
        limits = actuation.force_limits(schedule, robot, params.torque_fraction)
        free = _solve_motion(schedule, robot, params.without("torque_limits"), limits)
        if free.motion is None or free.extras.get("forces_ok"):
            free.extras["torque_rows"] = False
            _torque_extras(free, schedule, robot, params.torque_fraction)
            return free
        res = _solve_motion(schedule, robot, params, limits)
        res.build_time_s += free.build_time_s
        res.solve_time_s += free.solve_time_s
        res.extras["torque_rows"] = True
        _torque_extras(res, schedule, robot, params.torque_fraction)
        return res
    res = _solve_motion(schedule, robot, params, None)
    _torque_extras(res, schedule, robot, 1.0)
    return res


def _torque_extras(res: MotionResult, schedule, robot, bound: float) -> None:
    """``torque_ratio_max`` (largest |τ| / τ_max of the plan's forces at the nominal
    Jacobians) and ``torque_active_knots`` (knots at ``bound`` or over it)."""
    if res.motion is None:
        return
    forces = [np.array([cf.force for cf in cs]).reshape(-1, 3) for cs in res.motion.contacts]
    ratios = actuation.torque_ratios(schedule, robot, forces)
    res.extras["torque_ratio_max"] = float(ratios.max())
    res.extras["torque_active_knots"] = int((ratios > bound - 1e-3).sum())


def _solve_motion(schedule, robot, params, limits) -> MotionResult:
    """:func:`solve_motion` with the force recovery within ``limits`` (or free: None)."""
    t_build = time.perf_counter()
    mass = robot.mass
    cwcs = _stance_cwcs(schedule, params.friction_edges)
    r_star = schedule.nominal_com
    least = upper = None
    if params.has("reach"):
        least = kinematics.least_excess(schedule, robot, params)
        if params.has("reach_bound"):
            upper = least + params.reach_tolerance

    def assemble(r_c, radius, upper):
        return _assemble(
            schedule, cwcs, robot, params, r_c, radius, params.margin_lower_bound, upper
        )

    L, P, q, A, b, cones = assemble(r_star, params.first_pass_radius, upper)
    build_s = time.perf_counter() - t_build
    s1 = conic.solve(P, q, A, b, cones)
    notes = []
    if s1.status == "infeasible" and upper is not None:
        # the reach bound with the dynamics: fall back to the penalty alone, and say so
        upper = None
        L, P, q, A, b, cones = assemble(r_star, params.first_pass_radius, upper)
        s1b = conic.solve(P, q, A, b, cones)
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
            msg = _diagnose(schedule, cwcs, robot, params, r_star, params.first_pass_radius)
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
    s2 = conic.solve(P, q, A, b, cones)
    extras["iterations"].append(s2.iterations)
    sol, r_star_final = (s2, r1) if s2.x is not None else (s1, r_star)
    status = s2.status if s2.x is not None else "feasible"
    t_f = time.perf_counter()
    motion = _motion(schedule, cwcs, mass, params, L, sol.x, r_star_final, limits)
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
        slack = params.reach_tolerance if params.has("reach_bound") else 0.0
        if chosen.max() > slack + 1e-3:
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


def _within(forces: list[np.ndarray], limits: list, tol: float = 1e-9) -> bool:
    """Whether every force keeps its torque rows ``|T f| ≤ τ`` (actuation.force_limits)."""
    return all(
        np.all(np.abs(T @ f) <= tau + tol)
        for fk, lk in zip(forces, limits)
        for f, (T, tau) in zip(fk, lk)
    )


def _motion(schedule, cwcs, mass, params, L, x, r_star, limits=None) -> tuple[Motion, bool]:
    r, v, a = x[L.idx("r")], x[L.idx("v")], x[L.idx("a")]
    kO, kd, s = x[L.idx("kO")], x[L.idx("kd")], x[L.idx("s")][:, 0]
    kG = kO - mass * np.cross(r, v)
    kdG = kd - mass * np.cross(r, a)
    wrenches = np.array([contact_wrench(mass, r[k], a[k], kdG[k]) for k in range(L.K)])
    args = (
        [schedule.positions(k) for k in range(L.K)],
        [schedule.normals(k) for k in range(L.K)],
        [schedule.mus(k) for k in range(L.K)],
        wrenches,
        params.friction_edges,
    )
    forces, ok = recover_forces(*args)
    if limits is not None and not _within(forces, limits):
        # the least-squares forces exceed a limit: those within them, if any (torque_limits)
        forces, ok = recover_forces(*args, limits)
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


def motion_schedule(
    scenario: Scenario, robot: RobotModel, regions, footsteps: list[Footstep]
) -> tuple[MotionParams, Schedule]:
    """The parameters and the knot schedule stage 2 and the ZMP baseline share.

    Raises:
        ScheduleError: footsteps that cannot be scheduled (``kind`` says infeasible or error).
    """
    params = MotionParams.from_settings(scenario.motion, robot)
    return params, build_schedule(footsteps, robot.leg_names, regions, params)


def plan_motion(scenario: Scenario, robot: RobotModel, regions, footsteps: list[Footstep]
                ) -> MotionResult:  # fmt: skip
    """Plan the CoM and angular momentum over stage 1's footsteps (thesis eq. 4.8–4.10):
    :func:`motion_schedule` then :func:`solve_motion`."""
    try:
        params, schedule = motion_schedule(scenario, robot, regions, footsteps)
    except ScheduleError as e:
        return MotionResult("infeasible" if e.kind == "infeasible" else "error", str(e), None)
    return solve_motion(schedule, robot, params)
