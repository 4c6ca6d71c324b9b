"""Convex region geometry: validation and half-space form (hypothesis for geometry)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from terrains.region import ConvexRegion, RegionError, clip_xy, hidden_step

SQUARE = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def test_square_halfspaces():
    r = ConvexRegion.from_vertices(SQUARE, 0.7)
    assert r.contains([0.5, 0.5, 0.0])
    assert not r.contains([1.2, 0.5, 0.0])
    assert not r.contains([0.5, 0.5, 0.1])
    np.testing.assert_allclose(r.normal, [0, 0, 1])
    A, b = r.halfspaces_3d()
    assert A.shape == (6, 3) and np.all(A @ [0.5, 0.5, 0] <= b + 1e-12)


def test_tilted_plane_height():
    V = [[0, 0, 0], [1, 0, 0.1], [1, 1, 0.3], [0, 1, 0.2]]
    r = ConvexRegion.from_vertices(V, 0.5)
    assert r.height_at([0.5, 0.5]) == pytest.approx(0.15)
    a, b, c = r.plane_z
    assert (a, b, c) == pytest.approx((0.1, 0.2, 0.0))


@pytest.mark.parametrize(
    "verts, reason",
    [
        (SQUARE[::-1], "counter-clockwise"),
        ([[0, 0, 0], [1, 0, 0], [0.5, 0.2, 0], [1, 1, 0], [0, 1, 0]], "convex"),
        ([[0, 0, 0], [1, 0, 0], [1, 1, 0.3], [0, 1, 0]], "coplanar"),
        ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], "collinear"),
        ([[0, 0, 0], [1, 0, 0]], "at least 3"),
        ([[0, 0, 0], [1, 0, 5], [1, 0.001, 5], [0, 0.001, 0]], "steep"),
    ],
)
def test_invalid_regions_are_refused_with_reason(verts, reason):
    with pytest.raises(RegionError, match=reason):
        ConvexRegion.from_vertices(verts, 1.0)


def test_mu_must_be_positive():
    with pytest.raises(RegionError, match="mu"):
        ConvexRegion.from_vertices(SQUARE, 0.0)


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(3, 12),
    radius=st.floats(0.05, 2.0),
    cx=st.floats(-5, 5),
    cy=st.floats(-5, 5),
    tilt=st.floats(-0.5, 0.5),
    phase=st.floats(0, 6.28),
)
def test_regular_polygons_contain_their_centre_and_vertices(n, radius, cx, cy, tilt, phase):
    ang = phase + np.arange(n) * 2 * np.pi / n
    xy = np.column_stack([cx + radius * np.cos(ang), cy + radius * np.sin(ang)])
    z = np.tan(tilt) * (xy[:, 0] - cx)
    r = ConvexRegion.from_vertices(np.column_stack([xy, z]), 1.0)
    assert r.contains([cx, cy, float(r.height_at([cx, cy]))])
    for v in r.vertices:
        assert r.contains(v, tol=1e-6)
    # a point pushed outward beyond an edge is outside
    assert not r.contains_xy([cx + 1.01 * radius / np.cos(np.pi / n) * 1.0 + radius, cy])


def test_inset_square_known_answer():
    r = ConvexRegion.from_vertices(SQUARE, 0.7)
    assert r.inradius_xy() == pytest.approx(0.5)
    i = r.inset(0.1)
    corners = sorted(map(tuple, np.round(i.vertices[:, :2], 9)))
    np.testing.assert_allclose(corners, [(0.1, 0.1), (0.1, 0.9), (0.9, 0.1), (0.9, 0.9)])
    assert i.contains([0.1, 0.5, 0.0]) and not i.contains([0.09, 0.5, 0.0])
    assert i.mu == 0.7
    # a margin beyond the inradius leaves the centre, 80 % of the way in
    tiny = r.inset(2.0)
    assert tiny.contains([0.5, 0.5, 0.0]) and not tiny.contains([0.11, 0.5, 0.0])
    assert -r.signed_distance_xy(tiny.vertices[0]) == pytest.approx(0.4)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.05, 1.0),
    st.floats(0.05, 1.0),
    st.floats(-0.3, 0.3),
    st.floats(-0.3, 0.3),
    st.floats(0.0, 0.3),
)
def test_inset_lies_inside_at_the_margin(w, h, sx, sy, d):
    V = [[0, 0, 0], [w, 0, sx * w], [w, h, sx * w + sy * h], [0, h, sy * h]]
    r = ConvexRegion.from_vertices(V, 1.0)
    i = r.inset(d)
    want = min(d, 0.8 * r.inradius_xy())
    for v in i.vertices:
        assert r.contains(v, 1e-9)  # on the same plane, inside
        assert -r.signed_distance_xy(v) >= want - 1e-9  # at least the margin from every edge


def _box(x0, x1, y0, y1, z=0.0):
    return ConvexRegion.from_vertices([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], 1.0)


def test_hidden_step_known_answers():
    """A 5 cm block on the ground hides 5 cm; side by side, touching along an edge or at the
    same height nothing is hidden; a tilted region over a flat one hides its largest rise
    over the overlap (at the overlap's far corner)."""
    ground = _box(-1, 2, -1, 1)
    assert hidden_step(ground, _box(0.5, 0.8, -0.2, 0.2, 0.05)) == pytest.approx(0.05)
    assert hidden_step(_box(0, 1, 0, 1, 0.05), ground) == pytest.approx(0.05)  # symmetric
    assert hidden_step(_box(0, 1, 0, 1), _box(1.2, 2, 0, 1, 0.03)) == 0.0
    assert hidden_step(_box(0, 1, 0, 1), _box(1.0, 2, 0, 1, 0.03)) == 0.0  # a shared edge
    assert hidden_step(_box(0, 1, 0, 1), _box(0.5, 2, 0, 1)) == 0.0  # level
    ramp = ConvexRegion.from_vertices([[0, 0, 0], [1, 0, 0.1], [1, 1, 0.1], [0, 1, 0]], 1.0)
    assert hidden_step(_box(0.5, 2, 0, 1), ramp) == pytest.approx(0.1)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(0.1, 0.6), st.floats(0.0, 0.1))
def test_clip_is_the_intersection(cx, cy, half, dz):
    """clip_xy of two squares: every vertex lies in both, and the area equals the product of
    the interval overlaps; hidden_step is dz wherever the overlap has area."""
    a, b = _box(-0.5, 0.5, -0.5, 0.5), _box(cx - half, cx + half, cy - half, cy + half, dz)
    poly = clip_xy(a.vertices[:, :2], b.A_xy, b.b_xy)
    ox = max(0.0, min(0.5, cx + half) - max(-0.5, cx - half))
    oy = max(0.0, min(0.5, cy + half) - max(-0.5, cy - half))
    if len(poly) >= 3:
        x, y = poly[:, 0], poly[:, 1]
        area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
        assert area == pytest.approx(ox * oy, abs=1e-9)
        for p in poly:
            assert a.signed_distance_xy(p) <= 1e-9 and b.signed_distance_xy(p) <= 1e-9
    if min(ox, oy) > 2e-3:
        assert hidden_step(a, b) == pytest.approx(dz, abs=1e-9)
