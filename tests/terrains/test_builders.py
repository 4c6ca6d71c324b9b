"""terrains/builders.py: the known geometry of the detour, plates, zigzag and turn terrains
(the others are exercised by the built-in scenarios; every family by the sweep families'
hypothesis test, tests/app/test_sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest

from terrains import builders


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_detour_puts_the_bridge_on_its_side(side):
    start, bridge, end = (np.array(r["vertices"]) for r in builders.detour(
        hole=0.7, bridge=0.5, side=side, width=2.0, scale=2.0))  # fmt: skip
    assert start[:, 0].max() == pytest.approx(1.2) and end[:, 0].min() == pytest.approx(2.6)
    assert bridge[:, 0].min() == pytest.approx(1.2) and bridge[:, 0].max() == pytest.approx(2.6)
    lo, hi = bridge[:, 1].min(), bridge[:, 1].max()
    assert hi - lo == pytest.approx(1.0)  # 0.5 m at scale 2
    assert (hi == pytest.approx(2.0)) if side > 0 else (lo == pytest.approx(-2.0))
    assert not (lo < 0.0 < hi)  # the straight walk (y = 0) crosses the hole


def _boxes(regions):
    return [np.array(r["vertices"]) for r in regions]


def _disjoint(regions) -> bool:
    """No two regions overlap seen from above (axis-aligned boxes here)."""
    b = [(v[:, 0].min(), v[:, 0].max(), v[:, 1].min(), v[:, 1].max()) for v in _boxes(regions)]
    for i in range(len(b)):
        for j in range(i + 1, len(b)):
            p, q = b[i], b[j]
            if (
                p[0] < q[1] - 1e-9
                and q[0] < p[1] - 1e-9
                and p[2] < q[3] - 1e-9
                and q[2] < p[3] - 1e-9
            ):
                return False
    return True


def _slope(v: np.ndarray) -> float:
    """Steepest slope of a planar region [rad]."""
    n = np.cross(v[1] - v[0], v[2] - v[0])
    return float(np.arccos(abs(n[2]) / np.linalg.norm(n)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_plates_tilts_steps_and_friction_in_their_ranges(seed):
    regions = builders.plates(length=1.4, tilt=0.35, step=0.04, mu_lo=0.35, mu_hi=0.6,
                              seed=seed)  # fmt: skip
    plates = regions[1:-1]
    assert len(plates) == 3 * 5 and _disjoint(regions)
    slopes = [_slope(np.array(r["vertices"])) for r in plates]
    assert max(slopes) <= 0.35 + 1e-9 and max(slopes) > 0.15  # some plates tilted far
    centres = [np.array(r["vertices"])[:, 2].mean() for r in plates]
    assert 0.0 <= min(centres) and max(centres) <= 0.04 + 1e-9
    mus = [r["mu"] for r in regions]
    assert all(0.35 <= m <= 0.6 for m in mus) and len(set(mus)) > 10
    start, goal = _boxes(regions)[0], _boxes(regions)[-1]
    assert np.allclose(start[:, 2], 0) and np.allclose(goal[:, 2], 0)  # flat pads
    assert goal[:, 0].min() == pytest.approx(builders.plates_end(length=1.4))
    assert 1.5 <= builders.plates_end(length=1.4) + 0.3 <= 2.0  # the walk's length
    # the same seed tilts the same plates the same way, further
    flatter = builders.plates(length=1.4, tilt=0.1, step=0.04, seed=seed)[1:-1]
    for a, b in zip(plates, flatter):
        assert _slope(np.array(b["vertices"])) <= _slope(np.array(a["vertices"])) + 1e-9


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_zigzag_lays_the_stones_along_turns_left_and_right(side):
    kw = dict(legs=3, leg=0.6, angle=0.6, stone_size=0.22, gap=0.04, side=side)
    regions = builders.zigzag(width=0.4, height=0.02, scale=2.0, **kw)
    assert _disjoint(regions)
    stones = _boxes(regions)[1:-1]
    ys = np.array([0.25 * (v[:, 1].min() + v[:, 1].max()) for v in stones])  # at scale 1
    amp = 0.6 * np.tan(0.6)
    assert (side * ys).max() == pytest.approx(amp, abs=0.1) and (side * ys).min() > -0.05
    d = np.diff(side * ys)
    assert (d > 0).any() and (d < 0).any()  # it turns both ways
    xe, ye = builders.zigzag_end(**kw)
    goal = _boxes(regions)[-1]
    assert goal[:, 0].mean() == pytest.approx(2 * xe) and goal[:, 1].mean() == pytest.approx(2 * ye)
    # the straight line from the start to the goal leaves the stones somewhere
    off = [abs(0.5 * (v[:, 1].min() + v[:, 1].max()) - 2 * ye * v[:, 0].mean() / (2 * xe))
           > 0.5 * (v[:, 1].max() - v[:, 1].min()) for v in stones]  # fmt: skip
    assert any(off)


def test_turn_ground_puts_a_stone_under_every_anchor_and_none_overlap():
    anchors = [(0.1, 0.06), (0.1, -0.06), (-0.1, 0.06), (-0.1, -0.06), (0.0, 0.2), (0.2, 0.0)]
    regions = builders.turn_ground(anchors=anchors, stone_size=0.12, gap=0.03, scale=2.0, seed=4)
    assert _disjoint(regions) and len(regions) > 8
    for x, y in anchors:
        assert any(v[:, 0].min() < 2 * x < v[:, 0].max() and v[:, 1].min() < 2 * y < v[:, 1].max()
                   for v in _boxes(regions))  # fmt: skip
    (flat,) = builders.turn_ground(stones=False, radius=0.5, scale=2.0)
    assert np.array(flat["vertices"])[:, 0].max() == pytest.approx(1.0)
