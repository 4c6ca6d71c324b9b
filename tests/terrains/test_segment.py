"""terrains.segment on synthetic surfaces with known answers (terrains.surfaces): flat,
stairs, a ramp (with a curb), stepping stones (square and turned), each with and without
height noise. Checked against the true tops:

* the region count (exact without noise; a few more pieces with noise);
* coverage: the regions cover >= 90 % of the true tops inset by the foot radius;
* every region's plane within 1 cm of the true surface over its polygon (sampled);
* nothing on a riser or over a gap: every region lies on the tops, at least the foot radius
  less one cell from every edge where the height jumps (a crease of the ramp is no riser);
* the regions are valid scenario regions (no hidden surface between two of them).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Polygon

import robots
from terrains import surfaces
from terrains.heightmap import HeightMap, TerrainError, rasterise_mesh
from terrains.region import hidden_step
from terrains.segment import SegmentParams, local_planes, require_regions, segment

LITTLEDOG = robots.load("littledog")
NOISE = 0.002  # [m] standard deviation of the noisy variants
PLANE_TOL = 0.01  # [m] region plane vs true surface
COVERAGE = 0.90

#: name -> (builder, kwargs, number of regions without noise)
CASES = {
    "flat": (surfaces.flat, {}, 1),
    "stairs": (surfaces.stairs, {}, 5),
    "ramp": (surfaces.ramp, {}, 3),
    "ramp_curb": (surfaces.ramp, {"curb": 0.05}, 4),
    "stones": (surfaces.stones, {}, 8),
    "stones_turned": (surfaces.stones, {"yaw": 0.4}, 8),
}


def params_for(surf: surfaces.Surface) -> SegmentParams:
    low = None if surf.floor is None else surf.floor + 0.1
    return SegmentParams.for_robot(LITTLEDOG, min_height=low)


def risers(surf: surfaces.Surface) -> list[LineString]:
    """The edges of the tops where the height jumps (or the surface ends): every edge but
    those shared with a neighbouring top at the same height (a crease)."""
    out = []
    eps = 1e-4
    for t in surf.tops:
        P = Polygon(t.xy)
        for i in range(len(t.xy)):
            a, b = t.xy[i], t.xy[(i + 1) % len(t.xy)]
            mid = 0.5 * (a + b)
            e = (b - a) / np.linalg.norm(b - a)
            outside = mid + eps * np.array([e[1], -e[0]])  # CCW: the right side is outside
            assert not P.contains(shapely.Point(outside))
            z_in = t.height_at(mid)
            crease = any(
                Polygon(u.xy).buffer(2 * eps).contains(shapely.Point(outside))
                and abs(u.height_at(mid) - z_in) < 1e-3
                for u in surf.tops
                if u is not t
            )
            if not crease:
                out.append(LineString([a, b]))
    return out


def true_height(surf: surfaces.Surface, xy: np.ndarray) -> np.ndarray:
    """The true surface at points ``xy`` (k, 2) from the tops (NaN off every top)."""
    z = np.full(len(xy), np.nan)
    for t in surf.tops:
        inside = shapely.contains_xy(Polygon(t.xy).buffer(1e-9), xy[:, 0], xy[:, 1])
        z[inside & np.isnan(z)] = t.height_at(xy[inside & np.isnan(z)])
    return z


def samples(poly: Polygon, step: float = 0.005) -> np.ndarray:
    """Points over a polygon: its vertices and a grid inside it."""
    x0, y0, x1, y1 = poly.bounds
    X, Y = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    P = np.column_stack([X.ravel(), Y.ravel()])
    P = P[shapely.contains_xy(poly, P[:, 0], P[:, 1])]
    return np.vstack([np.asarray(poly.exterior.coords)[:-1], P])


def check_against_truth(surf: surfaces.Surface, seg, p: SegmentParams) -> dict:
    res = surf.heightmap.resolution
    polys = [Polygon(r.vertices[:, :2]) for r in seg.regions]
    tops = [Polygon(t.xy) for t in surf.tops]
    inset = [t.buffer(-p.foot_radius, join_style="mitre") for t in tops]
    covered = shapely.union_all(polys).intersection(shapely.union_all(inset)).area
    coverage = covered / sum(i.area for i in inset)
    worst = 0.0
    edges = risers(surf)
    for r, g in zip(seg.regions, polys):
        pts = samples(g)
        z_true = true_height(surf, pts)
        assert not np.any(np.isnan(z_true)), "a region lies over a gap (off every top)"
        worst = max(worst, float(np.max(np.abs(np.asarray(r.height_at(pts)) - z_true))))
        clearance = min(g.distance(e) for e in edges)
        assert clearance >= p.foot_radius - res, f"a region {clearance:.4f} m from a riser"
    for j in range(len(seg.regions)):
        for i in range(j):
            assert hidden_step(seg.regions[i], seg.regions[j]) <= 0.005
    return {"coverage": coverage, "worst_plane": worst}


@pytest.mark.parametrize("noise", [0.0, NOISE], ids=["clean", "noisy"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_synthetic_surfaces(name, noise):
    build, kw, n_regions = CASES[name]
    surf = build(noise=noise, seed=1, **kw)
    p = params_for(surf)
    seg = segment(surf.heightmap, p)
    if noise == 0.0:
        assert len(seg.regions) == n_regions
    else:  # noise may split a surface into a few convex pieces, never lose one
        assert n_regions <= len(seg.regions) <= 2 * n_regions
    # every top holds at least one region
    for t in surf.tops:
        P = Polygon(t.xy)
        assert any(P.intersection(Polygon(r.vertices[:, :2])).area > 0 for r in seg.regions)
    got = check_against_truth(surf, seg, p)
    assert got["coverage"] >= COVERAGE, got
    assert got["worst_plane"] <= PLANE_TOL, got


def test_regions_are_scenario_regions():
    """Counter-clockwise, planar, convex: the scenario's own validation accepts them."""
    from terrains.region import ConvexRegion

    surf = surfaces.stones(noise=NOISE, yaw=0.4)
    seg = segment(surf.heightmap, params_for(surf))
    for d in seg.region_dicts():
        ConvexRegion.from_vertices(d["vertices"], 1.0)
        assert 3 <= len(d["vertices"]) <= 32


def test_mesh_gives_the_heightmap_regions():
    """A noisy mesh of the stones (the clean heightmap's triangles, vertices moved by the
    noise) rasterised on the same grid gives the clean heightmap's regions within 2 cells."""
    clean = surfaces.stones()
    noisy = surfaces.stones(noise=NOISE)
    mesh = noisy.heightmap.to_mesh()
    hm = rasterise_mesh(mesh, clean.heightmap.resolution, clean.heightmap.origin)
    p = params_for(clean)
    a = segment(clean.heightmap, p)
    b = segment(hm, p)
    assert len(a.regions) == len(b.regions)
    for ra in a.regions:
        pa = Polygon(ra.vertices[:, :2])
        rb = min(b.regions, key=lambda r: Polygon(r.vertices[:, :2]).hausdorff_distance(pa))
        assert Polygon(rb.vertices[:, :2]).hausdorff_distance(pa) <= 2 * clean.heightmap.resolution
        assert (
            abs(float(ra.height_at(ra.centroid[:2])) - float(rb.height_at(ra.centroid[:2]))) < 0.005
        )


def test_box_mesh_stairs():
    """Stairs as a mesh of boxes (vertical risers, as a CAD or game level has them): one
    region per tread at the tread's height, none within the foot radius of a riser."""
    import trimesh

    boxes = []
    for k, (x0, x1) in enumerate([(0.0, 0.4), (0.4, 0.65), (0.65, 0.9), (0.9, 1.3)]):
        z = 0.04 * k
        boxes.append(
            trimesh.creation.box(
                extents=[x1 - x0, 0.8, z + 0.1],
                transform=trimesh.transformations.translation_matrix(
                    [0.5 * (x0 + x1), 0.0, 0.5 * (z - 0.1)]
                ),
            )
        )
    hm = rasterise_mesh(trimesh.util.concatenate(boxes), 0.01)
    p = SegmentParams.for_robot(LITTLEDOG)
    seg = segment(hm, p)
    assert len(seg.regions) == 4
    heights = sorted(float(r.height_at(r.centroid[:2])) for r in seg.regions)
    assert np.allclose(heights, [0.0, 0.04, 0.08, 0.12], atol=1e-6)
    for r in seg.regions:
        x = r.vertices[:, 0]
        for riser in (0.4, 0.65, 0.9):
            assert (
                np.all(np.abs(x - riser) >= p.foot_radius - 0.01)
                or x.min() > riser
                or x.max() < riser
            )


def test_local_planes_of_a_tilted_plane():
    """A plane z = 0.1 x - 0.05 y: slope atan(|(0.1, -0.05)|), roughness 0, z_hat exact."""
    res = 0.01
    X, Y = np.meshgrid(res * np.arange(40), res * np.arange(30))
    hm = HeightMap(0.1 * X - 0.05 * Y + 0.3, res)
    lp = local_planes(hm, 0.05)
    full = lp["full"]
    assert full.sum() == (40 - 4) * (30 - 4)
    assert np.allclose(lp["slope"][full], math.atan(math.hypot(0.1, 0.05)), atol=1e-9)
    assert np.allclose(lp["roughness"][full], 0.0, atol=1e-6)
    assert np.allclose(lp["z_hat"][full], hm.heights[full], atol=1e-9)


def test_too_steep_and_too_rough_are_not_steppable():
    res = 0.01
    X, Y = np.meshgrid(res * np.arange(60), res * np.arange(60))
    steep = HeightMap(1.0 * X, res)  # 45 deg
    p = SegmentParams.for_robot(LITTLEDOG)
    seg = segment(steep, p)
    assert not seg.regions
    with pytest.raises(TerrainError, match="no steppable area.*slope"):
        require_regions(seg, p)
    rough = HeightMap(np.random.default_rng(0).normal(0.0, 0.02, X.shape), res)
    seg = segment(rough, p)
    assert not seg.regions
    with pytest.raises(TerrainError, match="surface: no steppable area"):
        require_regions(seg, p)


def test_small_surface_has_no_region():
    hm = HeightMap(np.zeros((4, 4)), 0.01)
    p = SegmentParams.for_robot(LITTLEDOG)
    seg = segment(hm, p)
    assert not seg.regions
    with pytest.raises(TerrainError, match="surface"):
        require_regions(seg, p)


def test_for_robot_limits():
    go2 = robots.load("go2")
    p = SegmentParams.for_robot(go2, friction=0.8)
    assert p.foot_radius == pytest.approx(go2.foot_radius)
    assert math.tan(p.max_slope) == pytest.approx(0.4)
    assert p.min_width == pytest.approx(2 * go2.foot_radius)
    assert p.max_roughness == pytest.approx(0.005)  # half plane_tol, under half its foot radius
    assert SegmentParams.for_robot(go2, plane_tol=0.02).plane_tol == 0.02


def test_floor_around_the_stones_hides_nothing():
    """Without a floor limit the floor between the stones is steppable too: its pieces go
    around the stones (no piece of the floor under a stone: the scenario would refuse it)."""
    surf = surfaces.stones(noise=NOISE)
    seg = segment(surf.heightmap, SegmentParams.for_robot(LITTLEDOG))
    floor = [r for r in seg.regions if abs(float(r.height_at(r.centroid[:2])) + 0.3) < 0.01]
    assert floor and len(floor) < len(seg.regions)
    for j in range(len(seg.regions)):
        for i in range(j):
            assert hidden_step(seg.regions[i], seg.regions[j]) <= 0.005


def test_high_altitude_surface():
    """The same stairs 300 m up: the same regions, 300 m higher (no precision lost)."""
    surf = surfaces.stairs(noise=NOISE, seed=2)
    hm = surf.heightmap
    high = HeightMap(hm.heights + 300.0, hm.resolution, hm.origin)
    p = params_for(surf)
    a, b = segment(hm, p), segment(high, p)
    assert len(a.regions) == len(b.regions)
    for ra, rb in zip(a.regions, b.regions):
        assert np.allclose(ra.vertices[:, :2], rb.vertices[:, :2], atol=1e-9)
        assert np.allclose(ra.vertices[:, 2] + 300.0, rb.vertices[:, 2], atol=1e-6)


@pytest.mark.parametrize("noise", [0.0, NOISE], ids=["clean", "noisy"])
def test_go2_stairs(noise):
    """go2's limits (foot radius 2.3 cm, a 9 cm window) on go2-sized stairs: one region per
    tread, the checks of the synthetic surfaces."""
    surf = surfaces.stairs(steps=3, rise=0.04, run=0.35, landing=0.7, width=0.9, noise=noise)
    p = SegmentParams.for_robot(robots.load("go2"))
    seg = segment(surf.heightmap, p)
    assert len(seg.regions) == 5
    got = check_against_truth(surf, seg, p)
    assert got["coverage"] >= COVERAGE and got["worst_plane"] <= PLANE_TOL, got
