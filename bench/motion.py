"""Motion-stage timings (stage 2, thesis §4.2.2): knots, variables, build and solve time, cold
(CWC facet cache empty) and cached, median of 3; facet enumeration Qhull vs cdd; and what the
same SOCP costs through cvxpy (why planner/motion/problem.py assembles it directly).
Footsteps are the template walks of planner/templates.py (flat trot and crawl with 16
footsteps as thesis §5.3.1, the rough μ = 0.5 blocks with 4 × 16 footsteps of a transition gait
as §5.3.2)."""

from __future__ import annotations

import statistics
import time

import numpy as np

import robots
from planner import cwc
from planner.motion import MotionParams, build_schedule, solve_motion
from planner.motion.params import KINEMATIC_FAMILIES
from planner.templates import case

THESIS = {"flat": "2 s", "rough": "3.7 s"}  # MOSEK, 2017, thesis §5.3.1-5.3.2


def _cases():
    ld, hx = robots.load("littledog"), robots.load("hexapod")
    return [
        ("flat trot, 16 footsteps", ld, "trot", 4, "flat"),
        ("flat crawl, 16 footsteps", ld, "crawl", 4, "flat"),
        ("rough μ=0.5, 4×16 footsteps", ld, "rough", 16, "rough"),
        ("hexapod flat crawl, 24 footsteps", hx, "crawl", 4, "flat"),
    ]


def _time_motion(robot, kind, cycles):
    sc, regions, fs = case(robot, kind, cycles=cycles)
    params = MotionParams.from_settings(sc.motion, robot)
    sched = build_schedule(fs, robot.leg_names, regions, params)
    rows = {"cold": [], "cached": []}
    res = None
    for _ in range(3):
        cwc._local_cone.cache_clear()
        for mode in ("cold", "cached"):
            t0 = time.perf_counter()
            res = solve_motion(sched, robot, params.without(*KINEMATIC_FAMILIES))
            total = time.perf_counter() - t0
            rows[mode].append((res.build_time_s, res.solve_time_s, total))
    assert res is not None and res.status == "optimal", res.message if res else ""
    med = {m: [statistics.median(x[i] for x in v) for i in range(3)] for m, v in rows.items()}
    return sched, res, med


def _facet_methods(schedules):
    stances = {}
    for sched in schedules:
        for k in range(sched.n_knots):
            P = sched.positions(k)
            key = tuple(map(tuple, P))
            stances.setdefault(key, (P, sched.normals(k), sched.mus(k)))
    tq, tc, bad = [], [], 0
    for P, N, mu in stances.values():
        W = cwc.contact_wrench_generators(P - P.mean(axis=0), N, mu, 4)
        W[3:] /= 0.2
        if np.linalg.matrix_rank(W) < 6:
            continue
        Y = W / np.linalg.norm(W, axis=0)
        t0 = time.perf_counter()
        Cq = cwc._qhull_facets(Y)
        tq.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        try:
            Cc = cwc._cdd_facets(Y)
            Cc = Cc[np.linalg.norm(Cc, axis=1) > 1e-12]
            ok = len(Cc) == len(Cq)
        except RuntimeError:
            ok = False
        tc.append(time.perf_counter() - t0)
        bad += not ok
    return len(tq), statistics.median(tq), statistics.median(tc), bad


def _cvxpy_costs():
    from planner import conic
    from planner.motion import _assemble, _stance_cwcs
    from planner.motion.cvx import CvxMotion

    out = []
    ld = robots.load("littledog")
    for label, kind, cyc, dpp in (
        ("flat trot 16 footsteps, no DPP", "trot", 4, False),
        ("flat trot 4 footsteps, DPP", "trot", 1, True),
    ):
        sc, regions, fs = case(ld, kind, cycles=cyc)
        p = MotionParams.from_settings(sc.motion, ld)
        s = build_schedule(fs, ld.leg_names, regions, p)
        cw = _stance_cwcs(s, 4)
        t0 = time.perf_counter()
        m = CvxMotion.for_schedule(s, cw, ld.mass, p)
        m.set(
            s.nominal_com,
            p.first_pass_radius,
            s.nominal_com[:, 2],
            s.nominal_com[0],
            s.nominal_com[-1],
            0.0,
            [c.normalised_facets(s.nominal_com[k]) for k, c in enumerate(cw)],
            [c.E for c in cw],
        )
        t1 = time.perf_counter()
        val = m.solve(ignore_dpp=not dpp)
        t2 = time.perf_counter()
        resolve = "–"
        if dpp:
            m.solve()
            resolve = f"{time.perf_counter() - t2:.3f}"
        free = p.without(*KINEMATIC_FAMILIES)  # the cvxpy statement has no kinematics
        _, P, q, A, b, cones = _assemble(s, cw, ld, free, s.nominal_com, p.first_pass_radius, 0.0)
        t3 = time.perf_counter()
        ref = conic.solve(P, q, A, b, cones)
        t4 = time.perf_counter()
        out.append(
            f"| {label} | {s.n_knots} | {t1 - t0:.2f} | {t2 - t1:.2f} | {resolve} | "
            f"{t4 - t3:.3f} | {abs(val - ref.objective):.1e} |"
        )
    return out


def run() -> str:
    lines = [
        "## Motion (stage 2: CWC-margin SOCP, Clarabel on directly assembled conic matrices)",
        "",
        "Two Clarabel solves per plan (pass 1 around the footstep nominal, pass 2 with the "
        "1 × 1 × 0.5 cm CoM set around pass 1), plus the contact-force QP. *cold*: CWC facet "
        "cache empty; *cached*: the same plan again (facets cached per stance shape). Build = "
        "facets + assembly; solve = both passes + forces. Median of 3. Since 2026-12-14 "
        "LittleDog's and the hexapod's default swing is 0.2 s (was 0.4 s; "
        "`RobotModel.swing_duration`), so the same footsteps give fewer knots than on "
        "2026-12-13.",
        "",
        "| plan | knots | variables | constraints | build cold [s] | solve cold [s] | "
        "total cold [s] | total cached [s] | thesis (MOSEK 2017) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    rough_sched = None
    for label, robot, kind, cycles, thesis in _cases():
        sched, res, med = _time_motion(robot, kind, cycles)
        if kind == "rough":
            rough_sched = sched
        e = res.extras
        lines.append(
            f"| {label} | {e['knots']} | {e['variables']} | {e['constraints']} | "
            f"{med['cold'][0]:.3f} | {med['cold'][1]:.3f} | {med['cold'][2]:.3f} | "
            f"{med['cached'][2]:.3f} | {THESIS[thesis] if 'hexapod' not in label else '–'} |"
        )
    hx = robots.load("hexapod")
    stance_sets = [rough_sched] + [
        build_schedule(f, hx.leg_names, r, MotionParams.from_settings(sc.motion, hx))
        for sc, r, f in (case(hx, "crawl", cycles=2), case(hx, "rough", cycles=6))
    ]
    n, tq, tc, bad = _facet_methods(stance_sets)
    lines += [
        "",
        f"Facet enumeration on the {n} distinct full-rank stances of the rough quadruped plan "
        "and of the hexapod crawl and tripod plans: Qhull "
        f"median {tq * 1e3:.2f} ms, cdd (pycddlib-standalone, float) median {tc * 1e3:.2f} ms; "
        f"cdd's facet count differs from Qhull's (or it fails) on {bad} of them, which is why "
        "Qhull (verified) is the default (planner/cwc.py).",
        "",
        "The same SOCP stated in cvxpy (planner/motion/cvx.py), one measurement each: "
        "building the cvxpy problem, its first solve (compilation + Clarabel), a DPP re-solve "
        "with new parameter values, our assembled pass-1 solve, and the objective difference.",
        "",
        "| cvxpy case | knots | build [s] | first solve [s] | DPP re-solve [s] | assembled "
        "solve [s] | objective diff |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += _cvxpy_costs()
    lines += [
        "",
        "cvxpy's DPP compilation grows fast with the number of facet parameters (a 89-knot "
        "DPP problem ran out of memory here), which is why the planner assembles the conic "
        "matrices itself.",
    ]
    return "\n".join(lines)
