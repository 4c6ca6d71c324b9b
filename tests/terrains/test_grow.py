"""terrains.grow: one convex region grown from a seed point (IRIS-style) inside the steppable
patch under it: a turned stone gives (nearly) its own inset square, an L-shaped floor the arm
the seed is in; a seed off the surface or at its edge is refused naming ``seed``."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

import robots
from terrains import surfaces
from terrains.grow import _separating_lines, grow_region
from terrains.heightmap import HeightMap, TerrainError
from terrains.segment import SegmentParams, segment

P = SegmentParams.for_robot(robots.load("littledog"), min_height=-0.2)


def test_separating_lines_of_a_square():
    """A disc in the unit square: the four lines are the square's edges."""
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    segs = np.stack([sq, np.roll(sq, -1, axis=0)], axis=1)
    A, b = _separating_lines(segs, 0.1 * np.eye(2), np.array([0.5, 0.5]))
    assert len(b) == 4
    got = sorted((tuple(np.round(a, 9)), round(bb, 9)) for a, bb in zip(A, b))
    assert got == sorted([((1.0, 0.0), 1.0), ((-1.0, 0.0), 0.0), ((0.0, 1.0), 1.0),
                          ((0.0, -1.0), 0.0)])  # fmt: skip


@pytest.mark.parametrize("noise", [0.0, 0.002])
def test_turned_stone(noise):
    surf = surfaces.stones(yaw=0.4, noise=noise)
    seg = segment(surf.heightmap, P)
    res = surf.heightmap.resolution
    for top in surf.tops[2:5]:
        seed = top.xy.mean(axis=0) + [0.02, -0.01]
        r = grow_region(surf.heightmap, seed, P, segmentation=seg)
        g = Polygon(r.vertices[:, :2])
        inset = Polygon(top.xy).buffer(-P.foot_radius, join_style="mitre")
        assert g.contains(shapely.Point(seed))
        assert g.area >= 0.9 * inset.area
        assert inset.buffer(res).contains(g)
        assert abs(float(r.height_at(seed)) - top.plane[2]) < 0.005


def test_l_shaped_floor():
    res = 0.01
    X, Y = np.meshgrid(res * np.arange(100), res * np.arange(100))
    L = (X < 0.4) | (Y < 0.4)
    hm = HeightMap(np.where(L, 0.0, -0.5), res)
    seg = segment(hm, P)
    where = Polygon([(0, 0), (1, 0), (1, 0.4), (0.4, 0.4), (0.4, 1), (0, 1)]).buffer(
        -P.foot_radius, join_style="mitre"
    )
    # in an arm: the whole arm (0.37 m^2 inset); in the corner: more than the corner square
    for seed, least in [((0.2, 0.8), 0.3), ((0.8, 0.2), 0.3), ((0.2, 0.2), 0.25)]:
        r = grow_region(hm, seed, P, segmentation=seg)
        g = Polygon(r.vertices[:, :2])
        assert g.contains(shapely.Point(seed))
        assert where.buffer(res).contains(g)
        assert g.area >= least


def test_seed_off_the_surface_or_at_its_edge():
    surf = surfaces.stones()
    seg = segment(surf.heightmap, P)
    gap = (surf.tops[2].xy[:, 0].min() - 0.03, 0.0)
    with pytest.raises(TerrainError, match="not on a steppable patch") as e:
        grow_region(surf.heightmap, gap, P, segmentation=seg)
    assert e.value.field == "seed"
    with pytest.raises(TerrainError, match="not on a steppable patch"):
        grow_region(surf.heightmap, (-5.0, 0.0), P, segmentation=seg)
    edge = (surf.tops[0].xy[:, 0].min() + 0.005, 0.0)  # 5 mm from the pad's edge
    with pytest.raises(TerrainError, match="foot radius"):
        grow_region(surf.heightmap, edge, P, segmentation=seg)
