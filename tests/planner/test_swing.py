"""The swing shape and the swing planner (planner/swing.py, swing_clearance.py, swing_plan.py):
hand-built obstacles with known answers, the prisms' distance against brute force, and every
planned sample clearing by the margin (hypothesis)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import robots
from planner.swing import planned_swing_point, profile_z, swing_point
from planner.swing_clearance import PRISM_DEPTH, Prism, prisms_of, segment_distance
from planner.swing_plan import (
    MARGIN,
    MOVING,
    LegPoser,
    default_waypoints,
    plan_swing,
    terrain_top,
)
from terrains.region import ConvexRegion

T = 0.2  # [s] swing time of the hand-built swings


def box(x0, x1, y0, y1, z) -> ConvexRegion:
    return ConvexRegion.from_vertices([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], 1.0)


@pytest.fixture(scope="module")
def dog():
    return robots.load("littledog")


@pytest.fixture(scope="module")
def poser(dog):
    return LegPoser(dog, [])


def standing(dog, leg: int, step: float = 0.1):
    """LittleDog standing level on flat ground at z = 0 (trunk fixed), leg ``leg`` swinging
    ``step`` forward from half a step behind its nominal foot: (trunk, p0, p1)."""
    base = np.array([0.0, 0.0, dog.nominal_height + dog.foot_radius])
    nominal = base + dog.legs[leg].nominal_foot_B
    p0, p1 = nominal - [step / 2, 0, 0], nominal + [step / 2, 0, 0]
    return (lambda _t: (base.copy(), 0.0)), p0, p1


def dense(poser, leg, wp, trunk, n=121):
    """Foot and shank clearance of a planned swing at ``n`` instants over its moving part."""
    ts = np.linspace(0.0, T, n)
    tau = ts / T
    ts = ts[(tau >= MOVING[0]) & (tau <= MOVING[1])]
    feet = np.array([planned_swing_point(wp, float(t)) for t in ts])
    cf, cs, _ = poser.measure(leg, feet, [trunk(t) for t in ts], poser.prisms)
    return cf, cs


# ------------------------------------------------------------------ the shape


def test_planned_shape_of_the_default_waypoints_is_the_unplanned_swing():
    p0, p1 = np.array([0.0, 0.0, 0.01]), np.array([0.12, 0.02, 0.04])
    wp = default_waypoints(p0, p1, 1.0, 1.0 + T, 0.04, None)
    for u in np.linspace(0.0, 1.0, 101):
        a = planned_swing_point(wp, 1.0 + u * T)
        b = swing_point(p0, p1, u, 0.04)
        assert np.linalg.norm(a - b) < 1e-4
    np.testing.assert_allclose(planned_swing_point(wp, 1.0), p0)
    np.testing.assert_allclose(planned_swing_point(wp, 1.0 + T), p1)


def test_profile_passes_its_waypoints_and_lands_without_vertical_speed():
    ts = np.linspace(0.0, 1.0, 7)
    zs = np.array([0.0, 0.02, 0.08, 0.08, 0.05, 0.03, 0.01])
    np.testing.assert_allclose(profile_z(ts, zs, ts), zs, atol=1e-15)
    h = 1e-6
    assert abs(profile_z(ts, zs, h) - zs[0]) / h < 1e-4
    assert abs(profile_z(ts, zs, 1 - h) - zs[-1]) / h < 1e-4
    # a smooth profile is reproduced between its waypoints
    f = np.linspace(0.0, 1.0, 401)
    smooth = 0.05 * np.sin(np.pi * f) ** 2
    knots = np.linspace(0.0, 1.0, 13)
    fit = profile_z(knots, 0.05 * np.sin(np.pi * knots) ** 2, f)
    assert np.max(np.abs(fit - smooth)) < 1e-4


# ------------------------------------------------------------------ the prisms


def test_prism_distance_known_answers():
    P = Prism.of(box(0.0, 0.1, 0.0, 0.1, 0.05))
    pts = [
        ([0.05, 0.05, 0.10], 0.05),  # above the top face
        ([0.05, 0.05, 0.00], -0.05),  # inside, nearest the top face
        ([0.20, 0.05, 0.05], 0.10),  # beside a side face
        ([0.13, 0.05, 0.09], 0.05),  # off the top edge (3-4-5)
        ([0.20, 0.20, 0.10], np.sqrt(0.01 + 0.01 + 0.0025)),  # off the top corner
        ([0.05, 0.05, 0.05 - PRISM_DEPTH - 0.03], 0.03),  # below the bottom face
    ]
    for p, d in pts:
        assert P.signed_distance(np.array(p)) == pytest.approx(d, abs=1e-12)
    a = np.array([[-0.1, 0.05, 0.1], [0.2, 0.05, 0.1], [-0.1, 0.05, 0.02]])
    b = np.array([[0.3, 0.05, 0.1], [0.2, 0.05, -0.1], [0.3, 0.05, 0.02]])
    np.testing.assert_allclose(segment_distance(P, a, b), [0.05, 0.1, -0.03], atol=1e-6)


def test_prism_depth_is_the_checks():
    from sim.scene import EXTRUDE_DEPTH

    assert PRISM_DEPTH == EXTRUDE_DEPTH


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(-0.4, 0.4), st.floats(-0.4, 0.4))
def test_prism_min_distance_is_the_smallest_of_every_points(seed, sx, sy):
    """``Prism.min_distance`` (the swing planner's mesh-hull clearance, which skips points its
    face-plane bound rules out) equals the smallest ``signed_distance`` of each group, inside,
    outside and across the prism's boundary."""
    xy = np.array([[-0.1, -0.08], [0.12, -0.1], [0.1, 0.1], [-0.08, 0.09]])
    P = Prism.of(ConvexRegion.from_vertices(np.column_stack([xy, xy @ [sx, sy]]), 1.0))
    rng = np.random.default_rng(seed)
    centre = rng.uniform([-0.3, -0.3, -0.35], [0.3, 0.3, 0.25], size=(7, 1, 3))
    pts = centre + rng.normal(scale=rng.uniform(0.005, 0.1), size=(7, 30, 3))
    brute = P.signed_distance(pts).min(axis=1)
    np.testing.assert_array_equal(P.min_distance(pts), brute)


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.4, 0.3), st.floats(-0.4, 0.4),
    st.floats(-0.4, 0.4),
)  # fmt: skip
def test_prism_distance_against_brute_force(x, y, z, sx, sy):
    """A tilted prism: the distance outside is the nearest of many boundary points (within
    their spacing), and inside it is minus the nearest face's."""
    xy = np.array([[-0.1, -0.08], [0.12, -0.1], [0.1, 0.1], [-0.08, 0.09]])
    r = ConvexRegion.from_vertices(np.column_stack([xy, xy @ [sx, sy]]), 1.0)
    P = Prism.of(r)
    p = np.array([x, y, z])
    d = float(P.signed_distance(p))
    g = np.linspace(0, 1, 41)
    top, bottom = r.vertices, r.vertices - [0, 0, PRISM_DEPTH]
    pts = []
    for i in range(4):  # the side faces
        j = (i + 1) % 4
        for u in g:
            a, b = top[i] + u * (top[j] - top[i]), bottom[i] + u * (bottom[j] - bottom[i])
            pts.extend(a + np.outer(g, b - a))
    for face in (top, bottom):  # the top and bottom faces (a quad's bilinear grid)
        for u in g:
            a, b = face[0] + u * (face[1] - face[0]), face[3] + u * (face[2] - face[3])
            pts.extend(a + np.outer(g, b - a))
    brute = float(np.min(np.linalg.norm(np.array(pts) - p, axis=1)))
    spacing = 0.25 / 40
    if d > 0:
        assert brute - spacing <= d <= brute + 1e-9
    else:
        A, b = P.A, P.b
        assert d == pytest.approx(float(np.max(A @ p - b)), abs=1e-12)
        assert -d <= brute + 1e-9


# ------------------------------------------------------------------ planned swings


def test_a_box_between_the_footholds_is_cleared_by_the_margin(dog, poser):
    """A 4.5 cm box between the footholds, not known to the unplanned shape (its apex: the
    foot 4 cm above the footholds): the planned apex clears the box top by the margin, and
    so does every sample."""
    trunk, p0, p1 = standing(dog, 0)
    x = 0.5 * (p0[0] + p1[0])
    y = p0[1]
    poser.prisms = prisms_of(
        [box(-0.5, 0.5, -0.5, 0.5, 0.0), box(x - 0.01, x + 0.01, y - 0.05, y + 0.05, 0.045)]
    )
    res = plan_swing(poser, 0, p0, p1, 0.0, T, [trunk])
    assert res.clear, res.note
    assert res.raised > 0.01
    apex = max(planned_swing_point(res.waypoints, t)[2] for t in np.linspace(0, T, 201))
    assert apex >= 0.045 + dog.foot_radius + MARGIN
    cf, cs = dense(poser, 0, res.waypoints, trunk)
    assert cf.min() >= MARGIN - 1e-3 and cs.min() >= MARGIN - 1e-3
    np.testing.assert_allclose(res.waypoints[0, 1:], p0)
    np.testing.assert_allclose(res.waypoints[-1, 1:], p1)


def test_a_wall_too_high_to_clear_is_reported(dog, poser):
    """A 15 cm wall across the path, as high as the hips: out of the leg's reach."""
    trunk, p0, p1 = standing(dog, 0)
    x = 0.5 * (p0[0] + p1[0])
    poser.prisms = prisms_of([box(-0.5, 0.5, -0.5, 0.5, 0.0),
                              box(x - 0.01, x + 0.01, -0.5, 0.5, 0.15)])  # fmt: skip
    res = plan_swing(poser, 0, p0, p1, 0.0, T, [trunk])
    assert not res.clear
    assert min(res.clearance_foot, res.clearance_shank) < 0.0
    assert res.note


def test_the_shank_clears_a_block_edge_that_the_foot_alone_clears(dog, poser):
    """A 6 cm block ahead of LittleDog's hind foot (its knee points forward, the shank leans
    over the block): the unplanned swing, whose apex clears the block under its path, keeps
    the foot 1 cm clear but the shank closer; the planned one clears both."""
    trunk, p0, p1 = standing(dog, 2)
    x0 = p0[0] + 0.12
    regions = [box(-0.5, 0.5, -0.5, 0.5, 0.0), box(x0, x0 + 0.05, -0.5, 0.5, 0.06)]
    poser.prisms = prisms_of(regions)
    top = terrain_top(regions, p0, p1, dog.foot_radius)
    unplanned = default_waypoints(p0, p1, 0.0, T, dog.swing_height, top)
    cf, cs = dense(poser, 2, unplanned, trunk)
    assert cf.min() >= MARGIN - 1e-4 > cs.min()
    res = plan_swing(poser, 2, p0, p1, 0.0, T, [trunk], top=top)
    assert res.clear, res.note
    assert res.clearance_shank >= MARGIN - 1e-4
    cf, cs = dense(poser, 2, res.waypoints, trunk)
    assert min(cf.min(), cs.min()) >= MARGIN - 1e-3


@settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.floats(0.0, 0.09), st.floats(0.01, 0.05), st.floats(0.005, 0.09), st.integers(0, 3))
def test_every_sample_of_a_clear_swing_clears_random_boxes(dog, poser, at, width, height, leg):
    """A box of random height and place across the path: a swing the planner calls clear
    clears by the margin at every one of 121 instants (within 1 mm between its samples); one
    it does not is reported with a reason."""
    trunk, p0, p1 = standing(dog, leg)
    x0 = p0[0] + 0.01 + at
    regions = [box(-0.5, 0.5, -0.5, 0.5, 0.0), box(x0, x0 + width, -0.5, 0.5, height)]
    poser.prisms = prisms_of(regions)
    top = terrain_top(regions, p0, p1, dog.foot_radius)
    res = plan_swing(poser, leg, p0, p1, 0.0, T, [trunk], top=top)
    if res.clear:
        cf, cs = dense(poser, leg, res.waypoints, trunk)
        assert min(cf.min(), cs.min()) >= MARGIN - 1e-3
    else:  # short while moving, or touching while it rises or descends over a foothold
        assert "short at" in res.note


def test_go2s_mesh_legs_stand_clear_of_flat_ground():
    """go2's legs are meshes (measured by their hulls' vertices): standing at its nominal
    height on flat ground no shank touches it (a containing capsule read the calf 13 mm
    into the ground), and a swing on flat ground is clear without raising."""
    from planner.swing_plan import stance_clearance

    go2 = robots.load("go2")
    poser = LegPoser(go2, prisms_of([box(-1.0, 1.0, -1.0, 1.0, 0.0)]))
    assert all(len(s.hulls) >= 2 for s in poser.shapes)
    base = np.array([0.0, 0.0, go2.nominal_height + go2.foot_radius])

    def trunk(_t):
        return base.copy(), 0.0

    for leg in range(4):
        foot = base + go2.legs[leg].nominal_foot_B
        assert stance_clearance(poser, leg, foot, 0.0, 0.2, [trunk]) > 0.01
    p0 = base + go2.legs[0].nominal_foot_B - [0.06, 0, 0]
    res = plan_swing(poser, 0, p0, p0 + [0.12, 0, 0], 0.0, 0.4, [trunk])
    assert res.clear and res.raised == 0.0, res.note
