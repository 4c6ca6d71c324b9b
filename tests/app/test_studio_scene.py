"""The studio's pure geometry helpers (app/studio_scene.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app import studio_scene as geo
from robots.frames import rot_z, wrap_angle, yaw_quat_wxyz
from terrains.region import ConvexRegion, RegionError

SQUARE = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def test_mu_colors_distinguish_slippery_from_grippy():
    low, mid, high = geo.mu_color(0.2), geo.mu_color(0.7), geo.mu_color(1.2)
    assert len({low, mid, high}) == 3
    assert low[0] > low[2]  # slippery: red dominates
    assert high[2] > high[0]  # grippy: blue-green dominates
    assert geo.mu_color(5.0) == high  # clipped


@given(st.floats(-math.pi + 1e-6, math.pi - 1e-6))
def test_yaw_quaternion_round_trip(yaw):
    assert geo.wxyz_yaw(yaw_quat_wxyz(yaw)) == pytest.approx(yaw, abs=1e-9)


def test_pick_ground_projects_on_ground_not_camera_plane():
    # an oblique ray from a camera at (0, -2, 2) looking at (0.5, 0.5, 0)
    o = np.array([0.0, -2.0, 2.0])
    d = np.array([0.5, 2.5, -2.0])
    p, region = geo.pick_ground(o, d / np.linalg.norm(d), [])
    assert region is None
    np.testing.assert_allclose(p, [0.5, 0.5, 0.0], atol=1e-12)


def test_pick_ground_hits_the_raised_region_under_the_cursor():
    raised = ConvexRegion.from_vertices([[x, y, 0.2] for x, y, _ in SQUARE], 1.0)
    o, d = np.array([0.5, 0.5, 3.0]), np.array([0.0, 0.0, -1.0])
    p, region = geo.pick_ground(o, d, [raised])
    assert region == 0 and p[2] == pytest.approx(0.2)
    # outside the raised region the ground is hit
    p, region = geo.pick_ground([3.0, 3.0, 3.0], d, [raised])
    assert region is None and p[2] == pytest.approx(0.0)
    # with a fixed drawing plane, the region is ignored
    p, region = geo.pick_ground(o, d, [raised], plane=(np.array([0, 0, 1.0]), 0.05))
    assert p[2] == pytest.approx(0.05)
    # a ray going up never meets the ground
    assert geo.pick_ground(o, -d, []) is None


def test_make_region_accepts_clockwise_clicks_and_refuses_bad_polygons():
    cw = SQUARE[::-1]
    out = geo.make_region(cw)
    assert ConvexRegion.from_vertices(out, 1.0).area_xy == pytest.approx(1.0)
    with pytest.raises(RegionError, match="convex"):
        geo.make_region([[0, 0, 0], [1, 0, 0], [0.2, 0.2, 0], [0, 1, 0]])
    with pytest.raises(RegionError, match="collinear|degenerate"):
        geo.make_region([[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    with pytest.raises(RegionError, match="at least 3"):
        geo.make_region([[0, 0, 0], [1, 0, 0]])
    with pytest.raises(RegionError, match="self-intersecting|convex"):
        geo.make_region([[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]])


@given(st.floats(-0.3, 0.3), st.floats(-0.5, 0.5), st.floats(-0.5, 0.5))
def test_region_pose_round_trip_keeps_outline(height, tx, ty):
    V = geo.set_region_pose(SQUARE, height=height, tilt_x=tx, tilt_y=ty)
    pose = geo.region_pose(V)
    assert pose["height"] == pytest.approx(height, abs=1e-5)
    assert pose["tilt_x"] == pytest.approx(tx, abs=1e-5)
    assert pose["tilt_y"] == pytest.approx(ty, abs=1e-5)
    np.testing.assert_allclose(np.asarray(V)[:, :2], np.asarray(SQUARE)[:, :2])
    ConvexRegion.from_vertices(V, 1.0)  # still planar, convex, CCW


def test_move_vertex_stays_on_the_tilted_plane_and_move_region_rotates_about_centroid():
    tilted = geo.set_region_pose(SQUARE, height=0.1, tilt_x=0.2)
    V = geo.move_vertex(tilted, 2, (1.3, 1.2))
    ConvexRegion.from_vertices(V, 1.0)  # planar
    assert V[2][:2] == [1.3, 1.2]
    M = np.asarray(geo.move_region(SQUARE, (1.0, 0.0, 0.05), yaw=math.pi / 2))
    np.testing.assert_allclose(M.mean(axis=0), [1.5, 0.5, 0.05], atol=1e-6)
    np.testing.assert_allclose(M[0], [2.0, 0.0, 0.05], atol=1e-6)


def test_region_mesh_is_a_closed_slab_with_top_facing_up():
    verts, faces = geo.region_mesh(SQUARE, depth=0.03)
    assert faces.max() < len(verts) and faces.min() >= 0
    top = faces[: len(SQUARE) - 2]
    for f in top:
        n = np.cross(verts[f[1]] - verts[f[0]], verts[f[2]] - verts[f[0]])
        assert n[2] > 0
    # closed: every edge is shared by exactly two faces
    edges = {}
    for f in faces:
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            key = tuple(sorted((int(a), int(b))))
            edges[key] = edges.get(key, 0) + 1
    assert set(edges.values()) == {2}
    assert verts[:, 2].min() == pytest.approx(-0.03)


@pytest.mark.parametrize("mu", [0.3, 1.0])
def test_cone_half_angle_is_atan_mu(mu):
    n = np.array([0.2, 0.0, 1.0]) / np.linalg.norm([0.2, 0.0, 1.0])
    apex = np.array([0.1, 0.2, 0.3])
    verts, faces = geo.cone_mesh(apex, n, mu, height=0.05)
    for v in verts[1:]:
        d = v - apex
        ang = math.acos(float(d @ n) / np.linalg.norm(d))
        assert ang == pytest.approx(math.atan(mu), abs=1e-9)
    assert faces.shape == (16, 3)


def test_force_arrows_scale_with_force():
    c = [{"position": [0, 0, 0], "normal": [0, 0, 1], "mu": 1, "force": [1.0, 0, 10.0]}]
    a = geo.force_arrows(c, 0.01)
    np.testing.assert_allclose(a[0, 1], [0.01, 0, 0.1])


def test_swing_arc_starts_ends_at_footholds_and_clears_both():
    p0, p1 = np.array([0, 0, 0.0]), np.array([0.1, 0, 0.04])
    arc = geo.swing_arc(p0, p1, apex=0.03, samples=21)
    np.testing.assert_allclose(arc[0], p0)
    np.testing.assert_allclose(arc[-1], p1)
    assert arc[10, 2] >= 0.04 + 0.03 - 1e-9  # above the higher foothold by the apex
    assert np.all(np.diff(arc[:, 0]) >= 0)


@given(st.floats(-3.0, 3.0), st.floats(-1, 1), st.floats(-1, 1))
def test_fit_yaw_recovers_a_rigid_motion(yaw, tx, ty):
    B = np.array([[0.1, 0.06, 0], [0.1, -0.06, 0], [-0.1, 0.06, 0], [-0.1, -0.06, 0]])
    W = B @ rot_z(yaw).T + [tx, ty, 0]
    y, t = geo.fit_yaw(W, B)
    assert wrap_angle(y - yaw) == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(t, [tx, ty], atol=1e-9)


def test_disc_mesh_is_closed_and_flat():
    v, f = geo.disc_mesh(0.01, 0.004)
    assert np.ptp(v[:, 2]) == pytest.approx(0.004)
    assert np.max(np.linalg.norm(v[:, :2], axis=1)) == pytest.approx(0.01)
    edges = {}
    for tri in f:
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            key = tuple(sorted((int(a), int(b))))
            edges[key] = edges.get(key, 0) + 1
    assert set(edges.values()) == {2}


def test_thin_labels_keeps_first_and_last_and_no_two_closer_than_the_spacing():
    rng = np.random.default_rng(3)
    pts = np.c_[rng.uniform(0, 0.5, (80, 2)), np.zeros(80)]
    kept = geo.thin_labels(pts, 0.07)
    assert kept[0] == 0 and kept[-1] == 79 and kept == sorted(kept)
    P = pts[kept[:-1], :2]  # the last is kept even when it lands near another
    d = np.linalg.norm(P[:, None] - P[None], axis=2) + np.eye(len(P))
    assert d.min() >= 0.07
    # every left-out label is near a shown one (nothing is dropped for no reason)
    out = [k for k in range(80) if k not in kept]
    assert all(np.linalg.norm(pts[kept, :2] - pts[k, :2], axis=1).min() < 0.07 for k in out)
    assert geo.thin_labels(np.zeros((0, 3)), 0.07) == []


def test_camera_views_look_at_the_walk():
    pts = np.array([[0.0, 0.0, 0.1], [2.0, 1.0, 0.1]])
    pos, look = geo.camera_view(pts, "oblique", panel_shift=0.0)
    np.testing.assert_allclose(look, [1.0, 0.5, 0.1])
    assert pos[0] < look[0] and pos[1] < look[1] and pos[2] > look[2] + 1.0  # behind-left, above
    pos, look = geo.camera_view(pts, "top")
    d = (pos - look) / np.linalg.norm(pos - look)
    assert d[2] > 0.999  # straight down, a hair off vertical
    assert look[0] > 1.0 and look[1] == pytest.approx(0.5)  # shifted right: the walk sits left
    shifted, _ = geo.camera_view(pts, "oblique")
    ahead = look - pos  # the shift is sideways, the distance kept
    assert np.linalg.norm(shifted - geo.camera_view(pts, "oblique", panel_shift=0.0)[0]) > 0.1
    assert np.linalg.norm(ahead) > 1.0
    small = geo.camera_view(np.zeros((1, 3)), "oblique")
    assert np.linalg.norm(small[0] - small[1]) > 0.3  # a robot standing still stays in view


def test_a_narrower_canvas_puts_the_camera_further_back_on_the_same_line():
    pts = np.array([[0.0, 0.0, 0.1], [2.0, 1.0, 0.1]])
    pos, look = geo.camera_view(pts, "oblique")
    p, lk = geo.camera_view(pts, "oblique", canvas_px=geo.FRAMING_CANVAS_PX)
    np.testing.assert_allclose(np.r_[p, lk], np.r_[pos, look])  # as tuned
    p, lk = geo.camera_view(pts, "oblique", canvas_px=(2000.0, 850.0))  # wider: unchanged
    np.testing.assert_allclose(np.r_[p, lk], np.r_[pos, look])
    # a plots panel docked beside it: 860 px wide, 530 clear of the control panel (1070
    # on the tuned page): twice as far, on the same line
    w0, h0 = geo.FRAMING_CANVAS_PX
    narrow = (geo.CONTROL_PANEL_PX + (w0 - geo.CONTROL_PANEL_PX) / 2, h0)
    p, lk = geo.camera_view(pts, "oblique", canvas_px=narrow)
    np.testing.assert_allclose(p - lk, 2 * (pos - look))
    # the shift puts the walk's centre in the middle of the part clear of the control panel
    centre = np.array([1.0, 0.5, 0.1])
    _, flat_look = geo.camera_view(pts, "oblique", panel_shift=0.0)
    shift0, shift = np.linalg.norm(look - flat_look), np.linalg.norm(lk - flat_look)
    assert np.allclose(flat_look, centre)
    # on the tuned page the panel is 330 of 1400 px; here 330 of 860 px of a view twice as
    # far and 860/850 vs 1400/850 as wide: the shift, a fraction of the visible width, is
    # (330/860)/(330/1400) * 2 * (860/1400) = 2 times the tuned one
    assert shift == pytest.approx(2 * shift0)
