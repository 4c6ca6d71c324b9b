"""Named terrain builders: each returns a list of region dicts ``{"vertices", "mu"?}``.

The builders produce the regions of the thesis' test scenes (§5.2, §5.3): flat ground,
stepping stones (13 regions), two tilted blocks (4 regions), stairs, gaps and the rough
μ = 0.5 terrain of §5.3.2. Sizes scale with ``scale`` so the same scene suits a small robot
(LittleDog, BH3R) and a larger one (Go2). Vertices are counter-clockwise from above; every
region is a planar convex polygon (see :mod:`terrains.region`). Lengths in metres.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Region = dict


def rectangle(
    x0: float,
    x1: float,
    y0: float,
    y1: float,
    z: float = 0.0,
    *,
    pitch: float = 0.0,
    roll: float = 0.0,
    mu: float | None = None,
) -> Region:
    """Axis-aligned rectangle ``[x0,x1]×[y0,y1]``, at height ``z`` at its centre, optionally
    tilted: ``pitch`` raises +x (z grows by tan(pitch) per m of x), ``roll`` raises +y [rad]."""
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    verts = []
    for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        zz = z + np.tan(pitch) * (x - cx) + np.tan(roll) * (y - cy)
        verts.append([float(x), float(y), float(round(zz, 12))])
    region: Region = {"vertices": verts}
    if mu is not None:
        region["mu"] = float(mu)
    return region


def flat(length: float = 3.0, width: float = 1.2, *, scale: float = 1.0) -> list[Region]:
    """One large flat region from x = -0.5 to ``length`` (scaled)."""
    s = scale
    return [rectangle(-0.5 * s, length * s, -0.5 * width * s, 0.5 * width * s)]


def stepping_stones(*, scale: float = 1.0, seed: int = 3) -> list[Region]:
    """Thesis §5.2.1: 13 regions — a start pad, 11 stones in a staggered field, a goal pad.

    The stones leave gaps the robot must step across; their heights vary by up to 3 cm
    (scaled) so the terrain-roughness terms are exercised.
    """
    s = scale
    rng = np.random.default_rng(seed)
    regions = [rectangle(-0.35 * s, 0.35 * s, -0.3 * s, 0.3 * s)]
    xs = [0.55, 0.55, 0.85, 0.85, 1.05, 1.15, 1.35, 1.35, 1.6, 1.6, 1.05]
    ys = [0.16, -0.16, 0.2, -0.12, 0.0, 0.3, 0.18, -0.16, 0.12, -0.2, -0.32]
    stones = []
    for x, y in zip(xs, ys):
        z = float(rng.uniform(0.0, 0.03)) * s
        hx, hy = 0.13 * s, 0.14 * s
        stones.append([x * s - hx, x * s + hx, y * s - hy, y * s + hy, z])
    for x0, x1, y0, y1, z in _separate(stones, 0.02 * s):
        regions.append(rectangle(x0, x1, y0, y1, z))
    regions.append(rectangle(1.8 * s, 2.5 * s, -0.45 * s, 0.45 * s, 0.0))
    return regions


def _separate(boxes: list[list[float]], gap: float) -> list[list[float]]:
    """Axis-aligned stones ``[x0, x1, y0, y1, z]`` made disjoint: where two overlap, the
    lower one is cut back to ``gap`` [m] from the higher one along the axis that keeps more of
    its area. Overlapping stones at different heights would hide part of the lower surface
    under the higher one (the scenario validator refuses that: a foothold planned there lands
    on the higher stone -- measured on the former stepping_stones-go2, a hind foot 2.9 cm
    above its plan)."""
    out = [list(b) for b in boxes]
    for i in range(len(out)):
        for j in range(len(out)):
            a, b = out[i], out[j]
            if i == j or a[4] > b[4] or (a[4] == b[4] and i > j):
                continue  # cut only the lower (or, level, the earlier) of the pair
            if a[0] >= b[1] + gap or b[0] >= a[1] + gap or a[2] >= b[3] + gap or b[2] >= a[3] + gap:
                continue
            cuts = [
                (0, min(a[1], b[0] - gap)) if a[0] < b[0] else (0, None),
                (1, max(a[0], b[1] + gap)) if a[1] > b[1] else (1, None),
                (2, min(a[3], b[2] - gap)) if a[2] < b[2] else (2, None),
                (3, max(a[2], b[3] + gap)) if a[3] > b[3] else (3, None),
            ]
            best, area = None, -1.0
            for side, v in cuts:
                if v is None:
                    continue
                c = list(a)
                c[1 if side == 0 else 0 if side == 1 else 3 if side == 2 else 2] = v
                ar = max(c[1] - c[0], 0.0) * max(c[3] - c[2], 0.0)
                if ar > area:
                    best, area = c, ar
            if best is not None:
                out[i] = best
    return out


def tilted_blocks(*, scale: float = 1.0, angle: float = 0.15) -> list[Region]:
    """Thesis §5.2.1 fig. 5.3: 4 regions — flat start, two blocks tilted ±``angle`` [rad]
    about the walking direction and toward it, flat end; the goal 2 m ahead."""
    s = scale
    return [
        rectangle(-0.4 * s, 0.45 * s, -0.4 * s, 0.4 * s, 0.0),
        rectangle(0.5 * s, 1.0 * s, -0.4 * s, 0.4 * s, 0.04 * s, roll=angle, pitch=0.5 * angle),
        rectangle(1.05 * s, 1.55 * s, -0.4 * s, 0.4 * s, 0.04 * s, roll=-angle, pitch=-0.5 * angle),
        rectangle(1.6 * s, 2.6 * s, -0.4 * s, 0.4 * s, 0.0),
    ]


def stairs(
    *, steps: int = 4, rise: float = 0.04, run: float = 0.3, scale: float = 1.0
) -> list[Region]:
    """A landing, ``steps`` stairs of ``rise`` and ``run``, a top landing (scaled)."""
    s = scale
    regions = [rectangle(-0.5 * s, 0.4 * s, -0.4 * s, 0.4 * s, 0.0)]
    x = 0.4
    for k in range(1, steps + 1):
        regions.append(rectangle(x * s + 0.01 * s, (x + run) * s, -0.4 * s, 0.4 * s, k * rise * s))
        x += run
    regions.append(rectangle(x * s + 0.01 * s, (x + 1.0) * s, -0.4 * s, 0.4 * s, steps * rise * s))
    return regions


def detour(
    *,
    hole: float = 0.8,
    bridge: float = 0.55,
    side: float = -1.0,
    width: float = 2.0,
    scale: float = 1.0,
) -> list[Region]:
    """A hole across the straight walk and a bridge beside it (scaled): a start slab from
    x = -0.4 to 0.6, the hole ``hole`` long with the bridge ``bridge`` wide along its
    ``side`` (-1 right, +1 left) edge, and an end slab 1 m long; the slabs ``width`` wide. The
    goal straight ahead is reached only around the hole (planner/footsteps/route.py)."""
    s = scale
    x1 = 0.6 + hole
    y0, y1 = -0.5 * width, 0.5 * width
    by = (y0, y0 + bridge) if side < 0 else (y1 - bridge, y1)
    return [
        rectangle(-0.4 * s, 0.6 * s, y0 * s, y1 * s),
        rectangle(0.6 * s, x1 * s, by[0] * s, by[1] * s),
        rectangle(x1 * s, (x1 + 1.0) * s, y0 * s, y1 * s),
    ]


def gaps(*, gap: float = 0.08, pads: int = 5, pad: float = 0.3, scale: float = 1.0) -> list[Region]:
    """Flat pads of length ``pad`` separated by gaps of ``gap`` (scaled)."""
    s = scale
    regions = []
    x = -0.5
    for k in range(pads):
        length = 0.9 if k in (0, pads - 1) else pad
        regions.append(rectangle(x * s, (x + length) * s, -0.4 * s, 0.4 * s, 0.0))
        x += length + gap
    return regions


def rough(
    *, scale: float = 1.0, mu: float = 0.5, seed: int = 7, height: float = 1.0, tilt: float = 0.12
) -> list[Region]:
    """Thesis §5.3.2: rough terrain with μ = 0.5 — flat stretches and clusters of blocks at
    different heights and tilts, so the gait must change where the height changes.

    ``height`` scales the block heights (a robot with a small Δz_max needs lower blocks);
    the blocks' pitch is drawn from [-``tilt``, ``tilt``] [rad] (the default gives the
    built-in scenes' terrain)."""
    s = scale
    rng = np.random.default_rng(seed)
    regions = [rectangle(-0.5 * s, 0.4 * s, -0.35 * s, 0.35 * s, 0.0, mu=mu)]
    x = 0.42
    for k in range(6):
        z = float(rng.choice([0.03, 0.06, 0.02, 0.05, 0.035, 0.0])) * height if k % 2 == 0 else 0.0
        tilt_k = float(rng.uniform(-tilt, tilt)) if k % 2 == 0 else 0.0
        length = 0.28 if k % 2 == 0 else 0.35
        for y0, y1 in ((-0.35, -0.01), (0.01, 0.35)) if k % 2 == 0 else ((-0.35, 0.35),):
            dz = float(rng.uniform(-0.01, 0.01)) * height if k % 2 == 0 else 0.0
            regions.append(
                rectangle(
                    x * s, (x + length) * s, y0 * s, y1 * s, (z + dz) * s, pitch=tilt_k, mu=mu
                )
            )
        x += length + 0.02
    regions.append(rectangle(x * s, (x + 0.9) * s, -0.35 * s, 0.35 * s, 0.0, mu=mu))
    return regions


def stone_field(
    *,
    stone_size: float = 0.26,
    gap: float = 0.04,
    density: float = 1.0,
    height: float = 0.03,
    length: float = 1.4,
    width: float = 0.9,
    scale: float = 1.0,
    seed: int = 0,
) -> list[Region]:
    """Random stepping stones for sweeps: a start pad (x up to 0.35), a grid of square stones
    ``stone_size`` wide with ``gap`` between them over ``length`` x ``width``, each kept with
    probability ``density`` and raised by up to ``height``, then a goal pad 0.7 long starting
    ``gap`` after the last column (all scaled; :func:`stone_field_end` is where it starts).

    Every cell draws its keep and height from ``seed`` whatever ``density`` is, so a denser
    field of the same seed holds the sparser one's stones at the same heights. Stones never
    overlap (``gap`` > 0 keeps them apart), so no surface hides another."""
    s = scale
    rng = np.random.default_rng(seed)
    regions = [rectangle(-0.35 * s, 0.35 * s, -0.3 * s, 0.3 * s)]
    pitch = stone_size + gap
    nx = max(1, int((length + gap) // pitch))
    ny = max(1, int((width + gap) // pitch))
    x0 = 0.35 + gap
    y0 = -0.5 * (ny * pitch - gap)
    for i in range(nx):
        for j in range(ny):
            keep = float(rng.random()) < density
            z = float(rng.uniform(0.0, height))
            if keep:
                xa, ya = x0 + i * pitch, y0 + j * pitch
                regions.append(
                    rectangle(xa * s, (xa + stone_size) * s, ya * s, (ya + stone_size) * s, z * s)
                )
    xe = stone_field_end(stone_size=stone_size, gap=gap, length=length)
    regions.append(rectangle(xe * s, (xe + 0.7) * s, -0.45 * s, 0.45 * s, 0.0))
    return regions


def stone_field_end(*, stone_size: float = 0.26, gap: float = 0.04, length: float = 1.4) -> float:
    """Where :func:`stone_field`'s goal pad starts, at scale 1 [m]."""
    pitch = stone_size + gap
    nx = max(1, int((length + gap) // pitch))
    return 0.35 + gap + nx * pitch


def plates(
    *,
    length: float = 1.4,
    plate: float = 0.22,
    gap: float = 0.02,
    rows: int = 3,
    step: float = 0.02,
    tilt: float = 0.2,
    mu_lo: float = 0.35,
    mu_hi: float = 0.6,
    scale: float = 1.0,
    seed: int = 0,
) -> list[Region]:
    """Rough tilted plates (issue 14): a flat start pad (x up to 0.35), a grid of square plates
    ``plate`` wide with ``gap`` between them over ``length`` x ``rows`` plates, then a flat
    goal pad 0.7 long starting ``gap`` after the last column (all scaled;
    :func:`plates_end` is where it starts).

    Each plate's centre is raised by a height drawn from [0, ``step``] (so neighbouring plates'
    centres differ by at most ``step``), it is tilted by an angle drawn from [0, ``tilt``]
    [rad] about a horizontal axis of random direction (its steepest slope is that angle), and
    every region (plates and pads) has its own μ drawn from [``mu_lo``, ``mu_hi``] (``mu_hi``
    below ``mu_lo`` counts as ``mu_lo``). Unlike :func:`rough` (flat stretches between rows
    of two pitched blocks at set heights, one μ) every plate is tilted in any direction and
    there is no flat ground between the pads. Every plate draws its numbers from ``seed``
    whatever the parameters are, so a case with a larger ``tilt`` tilts the same plates the
    same way, further."""
    s = scale
    rng = np.random.default_rng(seed)
    hi = max(mu_lo, mu_hi)

    def mu() -> float:
        return round(float(rng.uniform(mu_lo, hi)), 6)

    regions = [rectangle(-0.35 * s, 0.35 * s, -0.3 * s, 0.3 * s, mu=mu())]
    pitch = plate + gap
    nx = max(1, int((length + gap) // pitch))
    ny = max(1, int(rows))
    x0 = 0.35 + gap
    y0 = -0.5 * (ny * pitch - gap)
    for i in range(nx):
        for j in range(ny):
            z, u, phi, m = (float(v) for v in rng.random(4))
            tan = np.tan(u * tilt)
            xa, ya = x0 + i * pitch, y0 + j * pitch
            regions.append(
                rectangle(
                    xa * s, (xa + plate) * s, ya * s, (ya + plate) * s, z * step * s,
                    pitch=float(np.arctan(tan * np.cos(2 * np.pi * phi))),
                    roll=float(np.arctan(tan * np.sin(2 * np.pi * phi))),
                    mu=round(mu_lo + (hi - mu_lo) * m, 6),
                )
            )  # fmt: skip
    xe = plates_end(length=length, plate=plate, gap=gap)
    width = max(0.9, ny * pitch - gap)
    regions.append(rectangle(xe * s, (xe + 0.7) * s, -0.5 * width * s, 0.5 * width * s, mu=mu()))
    return regions


def plates_end(*, length: float = 1.4, plate: float = 0.22, gap: float = 0.02) -> float:
    """Where :func:`plates`' goal pad starts, at scale 1 [m] (the same grid as the stones')."""
    return stone_field_end(stone_size=plate, gap=gap, length=length)


def _zigzag_y(u: float, legs: int, leg: float, angle: float, side: float) -> float:
    """The zigzag's lateral offset ``u`` [m] along x from its start: ``legs`` legs ``leg``
    long in x, the first heading ``side`` x ``angle`` [rad], each next one turning the other
    way (so the path swings between 0 and ``side`` x ``leg`` x tan(angle))."""
    u = min(max(u, 0.0), legs * leg)
    k = min(int(u // leg), legs - 1) if leg > 0 else 0
    t = u - k * leg
    amp = leg * np.tan(angle)
    # even legs climb from 0 to amp, odd legs come back
    return float(side * (t * np.tan(angle) if k % 2 == 0 else amp - t * np.tan(angle)))


def zigzag(
    *,
    legs: int = 3,
    leg: float = 0.6,
    angle: float = 0.5,
    stone_size: float = 0.22,
    gap: float = 0.04,
    width: float = 0.5,
    height: float = 0.02,
    side: float = 1.0,
    scale: float = 1.0,
    seed: int = 0,
) -> list[Region]:
    """Stepping stones along a zigzag (issue 14): a flat start pad (x up to 0.35), a chain of
    stones ``stone_size`` long in x with ``gap`` between them, each ``width`` across and
    centred on the zigzag of :func:`_zigzag_y` (``legs`` legs of ``leg`` in x, heading
    alternately ±``angle`` [rad], the first to the ``side``: +1 left, -1 right), raised by up to
    ``height``, then a goal pad 0.7 x 0.9 centred on the zigzag's end (all scaled;
    :func:`zigzag_end` gives the goal pad's centre).

    The stones are axis-aligned columns (consecutive ones never overlap: ``gap`` apart in x),
    so the walk turns left and right to stay on them; where the zigzag is steep
    (``angle`` large, stones narrow) consecutive stones barely overlap sideways. The
    straight line from start to goal leaves the stones."""
    s = scale
    rng = np.random.default_rng(seed)
    regions = [rectangle(-0.35 * s, 0.35 * s, -0.3 * s, 0.3 * s)]
    legs = max(1, int(legs))
    pitch = stone_size + gap
    nx = max(1, int(np.ceil(legs * leg / pitch)))
    x0 = 0.35 + gap
    for i in range(nx):
        z = float(rng.uniform(0.0, height))
        xa = x0 + i * pitch
        y = _zigzag_y((i + 0.5) * pitch, legs, leg, angle, side)
        regions.append(
            rectangle(
                xa * s, (xa + stone_size) * s, (y - 0.5 * width) * s, (y + 0.5 * width) * s, z * s
            )  # fmt: skip
        )
    xe, ye = zigzag_end(legs=legs, leg=leg, angle=angle, stone_size=stone_size, gap=gap,
                        side=side)  # fmt: skip
    regions.append(rectangle((xe - 0.35) * s, (xe + 0.35) * s, (ye - 0.45) * s, (ye + 0.45) * s))
    return regions


def zigzag_end(
    *,
    legs: int = 3,
    leg: float = 0.6,
    angle: float = 0.5,
    stone_size: float = 0.22,
    gap: float = 0.04,
    side: float = 1.0,
) -> tuple[float, float]:
    """The centre (x, y) of :func:`zigzag`'s goal pad, at scale 1 [m]."""
    legs = max(1, int(legs))
    pitch = stone_size + gap
    nx = max(1, int(np.ceil(legs * leg / pitch)))
    return 0.35 + gap + nx * pitch + 0.35, _zigzag_y(legs * leg, legs, leg, angle, side)


def turn_ground(
    *,
    anchors: list[tuple[float, float]] | tuple = (),
    stones: bool = True,
    stone_size: float = 0.2,
    gap: float = 0.03,
    radius: float = 0.5,
    height: float = 0.02,
    scale: float = 1.0,
    seed: int = 0,
) -> list[Region]:
    """Ground for a turn in place about the origin (issue 14), ``radius`` around it (scaled).

    ``stones`` False: one flat square pad. True: square stones ``stone_size`` wide on a grid
    with ``gap`` between them, each raised by up to ``height``, and a stone centred on each of
    ``anchors`` (points at scale 1 [m]: the feet of the start and goal stances, so both stand
    on stones whatever the robot): anchor stones nearer each other than ``gap`` are merged
    into their bounding box, and the grid's stones within ``gap`` of an anchor stone are left
    out, so no two stones overlap."""
    s = scale
    if not stones:
        return [rectangle(-radius * s, radius * s, -radius * s, radius * s)]
    rng = np.random.default_rng(seed)
    h = 0.5 * stone_size
    boxes = [[x - h, x + h, y - h, y + h] for x, y in anchors]

    def near(a: list[float], b: list[float]) -> bool:
        return not (a[0] >= b[1] + gap or b[0] >= a[1] + gap or a[2] >= b[3] + gap
                    or b[2] >= a[3] + gap)  # fmt: skip

    merged = True
    while merged:  # merge anchor stones that touch or nearly (bounding boxes, until none do)
        merged = False
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                a, b = boxes[i], boxes[j]
                if near(a, b):
                    boxes[i] = [min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3])]
                    del boxes[j]
                    merged = True
                    break
            if merged:
                break
    pitch = stone_size + gap
    n = int(np.ceil(radius / pitch))
    grid = []
    for i in range(-n, n + 1):
        for j in range(-n, n + 1):
            z = float(rng.uniform(0.0, height))
            c = [i * pitch - h, i * pitch + h, j * pitch - h, j * pitch + h]
            if abs(i * pitch) <= radius and abs(j * pitch) <= radius:
                if not any(near(c, b) for b in boxes):
                    grid.append(c + [z])
    regions = []
    for b in sorted(boxes):
        z = float(rng.uniform(0.0, height))
        regions.append(rectangle(b[0] * s, b[1] * s, b[2] * s, b[3] * s, z * s))
    for x0, x1, y0, y1, z in grid:
        regions.append(rectangle(x0 * s, x1 * s, y0 * s, y1 * s, z * s))
    return regions


BUILDERS: dict[str, Callable[..., list[Region]]] = {
    "flat": flat,
    "stepping_stones": stepping_stones,
    "tilted_blocks": tilted_blocks,
    "stairs": stairs,
    "gaps": gaps,
    "rough": rough,
    "stone_field": stone_field,
    "plates": plates,
    "zigzag": zigzag,
    "turn_ground": turn_ground,
}
