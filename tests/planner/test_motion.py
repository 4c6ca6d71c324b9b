"""Stage-2 motion (planner/motion): every claim of the plan checked independently of the SOCP —
Newton–Euler with the reported forces, exact friction cones, contacts only at stance feet at
their footholds, recomputed margins, integration/continuity, rest, the robust bound; and the
infeasible inputs."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.cwc import compute_cwc, contact_wrench
from planner.motion import plan_motion
from planner.plan import Footstep
from planner.templates import CRAWL, case, scenario, walk
from terrains import builders

G = np.array([0.0, 0.0, -9.81])
CASES = [
    ("littledog", "crawl"),
    ("littledog", "trot"),
    ("littledog", "rough"),
    ("hexapod", "crawl"),
    ("hexapod", "rough"),
]


@pytest.fixture(scope="module", params=CASES, ids=[f"{r}-{k}" for r, k in CASES])
def planned(request):
    rid, kind = request.param
    robot = robots.load(rid)
    sc, regions, footsteps = case(robot, kind, cycles=3 if kind == "rough" else 2)
    res = plan_motion(sc, robot, regions, footsteps)
    assert res.status == "optimal", res.message
    return robot, sc, regions, footsteps, res


def arr(x):
    return np.asarray(x, dtype=float)


def expected_contacts(footsteps, legs, dt, t_swing, t_transfer, t_rest, t):
    """Which legs touch the ground at time t and where, from the footsteps alone."""
    pos = {f.leg: tuple(f.position) for f in footsteps if f.phase == 0}
    time = t_rest
    for ph in sorted({f.phase for f in footsteps if f.phase > 0}):
        moving = [f for f in footsteps if f.phase == ph]
        if t < time - 1e-9:  # in the rest or transfer before this swing
            return dict(pos)
        if time - 1e-9 <= t < time + t_swing - 1e-9:
            return {leg: pos[leg] for leg in legs if leg not in {f.leg for f in moving}}
        for f in moving:
            pos[f.leg] = tuple(f.position)
        time += t_swing + t_transfer
    return dict(pos)


def test_newton_euler_with_the_reported_forces(planned):
    robot, *_, res = planned
    m = res.motion
    r, a, kdG = arr(m.com), arr(m.com_acceleration), arr(m.angular_momentum_rate)
    for k, cs in enumerate(m.contacts):
        F = sum((arr(c.force) for c in cs), np.zeros(3))
        Mo = sum((np.cross(arr(c.position) - r[k], arr(c.force)) for c in cs), np.zeros(3))
        assert np.allclose(F, m.mass * (a[k] - G), atol=1e-4), k
        assert np.allclose(Mo, kdG[k], atol=1e-4), k
    assert m.mass == pytest.approx(robot.mass)


def test_forces_inside_the_exact_friction_cones(planned):
    *_, res = planned
    for cs in res.motion.contacts:
        for c in cs:
            f, n = arr(c.force), arr(c.normal)
            fn = f @ n
            assert fn >= -1e-7
            assert np.linalg.norm(f - fn * n) <= c.mu * fn + 1e-6


def test_forces_only_at_stance_feet_at_their_footholds(planned):
    robot, sc, regions, footsteps, res = planned
    m = res.motion
    st = sc.motion
    for k, t in enumerate(m.t):
        want = expected_contacts(
            footsteps, robot.leg_names, st.dt, st.swing_duration, st.dt, st.swing_duration, t
        )
        got = {c.leg: tuple(c.position) for c in m.contacts[k]}
        assert got.keys() == want.keys(), (k, t)
        for leg in got:
            assert np.allclose(got[leg], want[leg])
        for c in m.contacts[k]:
            reg = regions[
                [
                    f.region
                    for f in footsteps
                    if f.leg == c.leg and np.allclose(f.position, c.position)
                ][0]
            ]
            assert reg.contains(c.position, tol=1e-6)
            assert np.allclose(c.normal, reg.normal) and c.mu == reg.mu


def test_margins_recomputed_from_the_plan_equal_the_reported_ones(planned):
    *_, res = planned
    m = res.motion
    r, a, kdG = arr(m.com), arr(m.com_acceleration), arr(m.angular_momentum_rate)
    for k, cs in enumerate(m.contacts):
        C = compute_cwc([c.position for c in cs], [c.normal for c in cs], [c.mu for c in cs], 4)
        w = contact_wrench(m.mass, r[k], a[k], kdG[k])
        # the wrench the forces produce, about the origin
        wf = np.concatenate(
            [
                sum(arr(c.force) for c in cs),
                sum(np.cross(arr(c.position), arr(c.force)) for c in cs),
            ]
        )
        assert np.allclose(w, wf, atol=1e-4)
        assert C.margin(wf, r[k]) == pytest.approx(m.cwc_margin[k], abs=1e-4)
    assert min(m.cwc_margin) >= -1e-6  # ε ≥ ε_L = 0 (eq. 4.8)


def test_integration_is_consistent_and_continuous(planned):
    *_, res = planned
    m = res.motion
    t, r, v, a = arr(m.t), arr(m.com), arr(m.com_velocity), arr(m.com_acceleration)
    dt = np.diff(t)
    assert np.allclose(dt, dt[0])
    h = dt[0]
    assert np.allclose(r[1:], r[:-1] + h * v[:-1] + h * h * (a[:-1] / 3 + a[1:] / 6), atol=1e-7)
    assert np.allclose(v[1:], v[:-1] + h * (a[:-1] + a[1:]) / 2, atol=1e-7)
    # continuity at phase boundaries: no knot-to-knot jump beyond what the accelerations allow
    ph = np.asarray(m.phase_of_knot)
    for k in np.nonzero(np.diff(ph))[0]:
        assert (
            np.linalg.norm(r[k + 1] - r[k])
            <= h * np.linalg.norm(v[k])
            + h * h * (np.linalg.norm(a[k]) + np.linalg.norm(a[k + 1]))
            + 1e-9
        )
    # k_G and its rate agree: exactly (trapezoid) for k_O = k_G + m r × ṙ, the integrated
    # variable, and to O(h^3) for k_G itself (the m r × ṙ part is not piecewise linear; with
    # the angular-momentum weight of the defaults k_G is small, so the O(h^3) term is scaled
    # by the size of m r × ṙ's change over a knot interval)
    kG, kdG = arr(m.angular_momentum), arr(m.angular_momentum_rate)
    mass = m.mass
    kO = kG + mass * np.cross(r, v)
    kdO = kdG + mass * np.cross(r, a)
    errO = kO[1:] - kO[:-1] - h * (kdO[:-1] + kdO[1:]) / 2
    assert np.max(np.abs(errO)) <= 1e-6
    err = kG[1:] - kG[:-1] - h * (kdG[:-1] + kdG[1:]) / 2
    drv = np.max(np.abs(np.diff(mass * np.cross(r, v), axis=0)))
    assert np.max(np.abs(err)) <= 0.05 * max(1e-3, np.max(np.abs(kG)), drv)


def test_rest_at_both_ends_over_the_stance(planned):
    robot, sc, regions, footsteps, res = planned
    m = res.motion
    for k in (0, -1):
        assert np.allclose(m.com_velocity[k], 0, atol=1e-7)
        assert np.allclose(m.com_acceleration[k], 0, atol=1e-7)
        assert np.allclose(m.angular_momentum[k], 0, atol=1e-7)
        feet = arr([c.position for c in m.contacts[k]])
        assert np.allclose(arr(m.com[k])[:2], feet[:, :2].mean(axis=0), atol=1e-7)


def test_robust_bound_covers_the_planned_angular_momentum(planned):
    """s ≥ |k_G|_1 at every knot: the bound of eq. 4.9 holds for the CoM actually planned."""
    *_, res = planned
    m = res.motion
    l1 = np.abs(arr(m.angular_momentum)).sum(axis=1)
    assert np.all(arr(m.angular_momentum_bound) >= l1 - 1e-6)


def test_com_height_stays_near_nominal(planned):
    robot, *_, res = planned
    m = res.motion
    h = robot.nominal_height + robot.com_B[2]
    for k, cs in enumerate(m.contacts):
        zf = np.mean([c.position[2] for c in cs])
        assert abs(m.com[k][2] - zf - h) < 0.04  # band 2 cm + swing-foot nominal shift


def test_single_foot_support_is_infeasible_with_the_phase():
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "crawl", cycles=1)
    # move three legs in phase 1
    fs = [
        f if f.phase == 0 else f.model_copy(update={"phase": 1 if f.leg != "RF" else 2}) for f in fs
    ]
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "infeasible" and res.motion is None
    assert "phase 1" in res.message and "only RF" in res.message
    assert "single point foot" in res.message


def test_friction_too_small_is_infeasible_naming_the_knot():
    robot = robots.load("littledog")
    regions_spec = [builders.rectangle(-0.5, 1.5, -0.5, 0.5, 0.0, pitch=0.3, mu=0.05)]
    sc = scenario("littledog", regions_spec, friction=0.05)
    regions = sc.region_objects()
    fs = walk(robot, regions, CRAWL[4], 1, 0.05)
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "infeasible"
    assert "knot" in res.message and "mu=0.05" in res.message


def test_malformed_initial_stance_is_an_error_not_a_traceback():
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "crawl", cycles=1)
    fs = [f for f in fs if not (f.phase == 0 and f.leg == "LF")]
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "error" and "initial stance" in res.message


def test_region_index_out_of_range_is_an_error():
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "crawl", cycles=1)
    fs = fs[:-1] + [Footstep(**{**fs[-1].model_dump(), "region": 9})]
    res = plan_motion(sc, robot, regions, fs)
    assert res.status == "error" and "region 9" in res.message


def test_assembled_socp_equals_the_cvxpy_statement():
    """The hand-assembled conic matrices and the natural cvxpy statement of eq. 4.8–4.10
    (planner/motion/cvx.py) have the same optimum on a small trot."""
    from planner import conic
    from planner.motion import MotionParams, _assemble, _stance_cwcs, build_schedule
    from planner.motion.cvx import CvxMotion
    from planner.motion.params import KINEMATIC_FAMILIES

    no_forces = ("torque_limits",)  # nor contact forces
    robot = robots.load("littledog")
    sc, regions, fs = case(robot, "trot", cycles=1)
    p = MotionParams.from_settings(sc.motion, robot)
    s = build_schedule(fs, robot.leg_names, regions, p)
    cw = _stance_cwcs(s, p.friction_edges)
    r_star = s.nominal_com + np.array([0.003, -0.002, 0.001])  # r* off the rest positions
    # the cvxpy statement is eq. 4.8–4.10 without the kinematic and actuation families
    _, P, q, A, b, cones = _assemble(
        s, cw, robot, p.without(*KINEMATIC_FAMILIES, *no_forces), r_star, 0.05, 0.0
    )
    ours = conic.solve(P, q, A, b, cones)
    m = CvxMotion.for_schedule(s, cw, robot.mass, p)
    m.set(
        r_star,
        0.05,
        s.nominal_com[:, 2],
        s.nominal_com[0],
        s.nominal_com[-1],
        0.0,
        [c.normalised_facets(r_star[k]) for k, c in enumerate(cw)],
        [c.E for c in cw],
    )
    theirs = m.solve(ignore_dpp=True)
    assert ours.objective == pytest.approx(theirs, rel=1e-5)
