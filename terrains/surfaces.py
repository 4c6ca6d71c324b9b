"""Synthetic surfaces with known answers: heightmaps of flat ground, stairs, a ramp (with a
curb) and stepping stones, each with the true steppable tops (the ground truth of the
segmentation tests, and the bundled examples of terrains/data/).

Every builder samples heights at the cell centres (:class:`terrains.heightmap.HeightMap`
convention) and returns a :class:`Surface`: the heightmap and its tops, each a convex
polygon seen from above with its plane ``z = a x + b y + c``. ``noise`` adds Gaussian
height noise of that standard deviation [m], drawn from ``seed``. Lengths in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from terrains.heightmap import HeightMap


@dataclass(frozen=True)
class Top:
    """A true steppable top: convex polygon ``xy`` (k, 2) counter-clockwise [m], plane
    ``(a, b, c)`` with ``z = a x + b y + c``."""

    xy: np.ndarray
    plane: tuple[float, float, float]

    def height_at(self, xy) -> np.ndarray:
        xy = np.asarray(xy, dtype=float)
        a, b, c = self.plane
        return a * xy[..., 0] + b * xy[..., 1] + c


@dataclass(frozen=True)
class Surface:
    """A heightmap and its true tops; ``floor`` is the height of the ground under a course
    (gaps), None when there is none."""

    heightmap: HeightMap
    tops: list[Top] = field(default_factory=list)
    floor: float | None = None


def _grid(extent: tuple[float, float, float, float], resolution: float):
    """Cell centres over ``(x0, y0, x1, y1)``: origin, X, Y."""
    x0, y0, x1, y1 = extent
    nx = int(round((x1 - x0) / resolution))
    ny = int(round((y1 - y0) / resolution))
    origin = (x0 + 0.5 * resolution, y0 + 0.5 * resolution)
    X, Y = np.meshgrid(
        origin[0] + resolution * np.arange(nx), origin[1] + resolution * np.arange(ny)
    )
    return origin, X, Y


def _rect(x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _noisy(H: np.ndarray, noise: float, seed: int) -> np.ndarray:
    if noise <= 0:
        return H
    return H + np.random.default_rng(seed).normal(0.0, noise, H.shape)


def flat(
    *, size: tuple[float, float] = (1.2, 0.8), z: float = 0.0, resolution: float = 0.01,
    noise: float = 0.0, seed: int = 0,
) -> Surface:  # fmt: skip
    """Flat ground ``size`` [m] centred at the origin, at height ``z``."""
    sx, sy = size
    origin, X, _ = _grid((-0.5 * sx, -0.5 * sy, 0.5 * sx, 0.5 * sy), resolution)
    H = _noisy(np.full(X.shape, float(z)), noise, seed)
    top = Top(_rect(-0.5 * sx, 0.5 * sx, -0.5 * sy, 0.5 * sy), (0.0, 0.0, float(z)))
    return Surface(HeightMap(H, resolution, origin), [top])


def stairs(
    *, steps: int = 3, rise: float = 0.04, run: float = 0.25, landing: float = 0.4,
    width: float = 0.8, resolution: float = 0.01, noise: float = 0.0, seed: int = 0,
) -> Surface:  # fmt: skip
    """A bottom landing from x = 0, ``steps`` treads of ``run`` and a top landing of
    ``landing``, each ``rise`` above the one before (vertical risers; the top landing at
    ``(steps + 1) rise``), y in ±``width`` / 2."""
    x_end = 2 * landing + steps * run
    origin, X, Y = _grid((0.0, -0.5 * width, x_end, 0.5 * width), resolution)
    edges = [0.0, landing] + [landing + k * run for k in range(1, steps + 1)] + [x_end]
    H = np.zeros(X.shape)
    tops = []
    for k in range(len(edges) - 1):
        z = k * rise
        H[(X >= edges[k]) & (X < edges[k + 1])] = z
        tops.append(Top(_rect(edges[k], edges[k + 1], -0.5 * width, 0.5 * width), (0.0, 0.0, z)))
    return Surface(HeightMap(_noisy(H, noise, seed), resolution, origin), tops)


def ramp(
    *, angle: float = 0.2, length: float = 0.5, landing: float = 0.4, width: float = 0.8,
    curb: float = 0.0, curb_width: float = 0.08, resolution: float = 0.01, noise: float = 0.0,
    seed: int = 0,
) -> Surface:  # fmt: skip
    """A landing from x = 0, a ramp of ``length`` rising at ``angle`` [rad], a top landing;
    with ``curb`` > 0 a curb that high and ``curb_width`` wide along the far side (y > 0) of
    the top landing (a kerb to step onto or keep off)."""
    rise = math.tan(angle) * length
    x1, x2 = landing, landing + length
    x_end = x2 + landing
    origin, X, Y = _grid((0.0, -0.5 * width, x_end, 0.5 * width), resolution)
    H = np.where(X < x1, 0.0, np.where(X < x2, math.tan(angle) * (X - x1), rise))
    hw = 0.5 * width
    tops = [
        Top(_rect(0.0, x1, -hw, hw), (0.0, 0.0, 0.0)),
        Top(_rect(x1, x2, -hw, hw), (math.tan(angle), 0.0, -math.tan(angle) * x1)),
    ]
    if curb > 0:
        yc = hw - curb_width
        H = np.where((X >= x2) & (Y >= yc), rise + curb, H)
        tops += [
            Top(_rect(x2, x_end, -hw, yc), (0.0, 0.0, rise)),
            Top(_rect(x2, x_end, yc, hw), (0.0, 0.0, rise + curb)),
        ]
    else:
        tops.append(Top(_rect(x2, x_end, -hw, hw), (0.0, 0.0, rise)))
    return Surface(HeightMap(_noisy(H, noise, seed), resolution, origin), tops)


def stones(
    *, rows: int = 2, cols: int = 3, stone: float = 0.22, gap: float = 0.06,
    height: float = 0.03, pad: float = 0.4, floor: float = -0.3, yaw: float = 0.0,
    resolution: float = 0.01, noise: float = 0.0, seed: int = 0,
) -> Surface:  # fmt: skip
    """A start pad (x in [0, ``pad``]), ``rows`` x ``cols`` square stones ``stone`` wide with
    ``gap`` between them, raised by up to ``height`` (drawn from ``seed``), a goal pad; the
    floor ``floor`` below everything else. ``yaw`` [rad] turns every stone about its centre
    (edges not along the grid)."""
    rng = np.random.default_rng(seed)
    pitch = stone + gap
    width = rows * pitch + gap
    x_stones = pad + gap
    x_goal = x_stones + cols * pitch
    x_end = x_goal + pad
    origin, X, Y = _grid((0.0, -0.5 * width, x_end, 0.5 * width), resolution)
    hw = 0.5 * width
    H = np.full(X.shape, float(floor))
    tops = []
    for x0, x1 in ((0.0, pad), (x_goal, x_end)):
        H[(X >= x0) & (X < x1)] = 0.0
        tops.append(Top(_rect(x0, x1, -hw, hw), (0.0, 0.0, 0.0)))
    c, s = math.cos(yaw), math.sin(yaw)
    half = 0.5 * stone
    for i in range(cols):
        for j in range(rows):
            cx = x_stones + i * pitch + half
            cy = -hw + gap + j * pitch + half
            z = float(rng.uniform(0.0, height))
            u = c * (X - cx) + s * (Y - cy)
            v = -s * (X - cx) + c * (Y - cy)
            H[(np.abs(u) < half) & (np.abs(v) < half)] = z
            corners = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
            xy = corners @ np.array([[c, s], [-s, c]]) + [cx, cy]
            tops.append(Top(xy, (0.0, 0.0, z)))
    return Surface(HeightMap(_noisy(H, noise, seed + 1), resolution, origin), tops, float(floor))
