"""The source surface of a scenario made from a terrain file (pure: no viser).

What the studio keeps of an uploaded heightmap or mesh (:class:`TerrainSource`: the bytes,
the heightmap and its segmentation), how the upload becomes a scenario
(:func:`load_source`, through :func:`app.terrain.terrain_scenario`, the command line's and
REST's path), and the helpers that draw the surface and grow one region on it from a click
(:func:`terrains.grow.grow_region`). Lengths in metres, angles in radians, world z up.
"""

from __future__ import annotations

import colorsys
import dataclasses
import hashlib
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from app.studio.base import json_dict
from planner.errors import ScenarioError
from terrains.heightmap import HEIGHTMAP_SUFFIXES, MESH_SUFFIXES, HeightMap
from terrains.region import ConvexRegion, clip_xy
from terrains.segment import Segmentation, SegmentParams

#: the top of the slope colour scale [rad] (SegmentParams.for_robot: 26.6° at μ = 1)
SLOPE_TOP = math.radians(30.0)
#: slopes shown on the legend's colour scale [deg]
SLOPE_TICKS = (0, 5, 10, 15, 20, 25, 30)
#: the surface is drawn with at most this many cells (every k-th cell of a larger map)
DISPLAY_CELLS = 120_000
#: the surface's colour (RGB) and how far below its heights it is drawn [m], so the regions'
#: tops (fitted planes through the noisy heights) lie over it
SURFACE_COLOR = (165, 165, 165)
SURFACE_DROP = 0.008
#: a grown region overlapping an existing one by more than this, seen from above, is refused
#: [m^2] (pieces of one surface touch along their edges)
MIN_OVERLAP = 1e-4


def slope_color(slope: float) -> tuple[int, int, int]:
    """Region colour of a slope [rad]: flat blue, through green, to amber at
    :data:`SLOPE_TOP` and above (another scale than the μ colours' red-to-cyan)."""
    s = min(1.0, max(0.0, float(slope) / SLOPE_TOP))
    hue = 0.62 - 0.5 * s  # 0.62 (blue) .. 0.12 (amber)
    r, g, b = colorsys.hls_to_rgb(hue, 0.5, 0.65)
    return (round(r * 255), round(g * 255), round(b * 255))


def region_slope(vertices) -> float:
    """The slope [rad] of a region's plane (its vertices [m])."""
    return float(math.acos(min(1.0, ConvexRegion.from_vertices(vertices, 1.0).normal[2])))


@dataclass(frozen=True)
class TerrainOptions:
    """What ``legstudio terrain`` asks besides the file: ``resolution`` [m] (a heightmap's cell,
    a mesh's raster cell), ``origin`` [m] (world x, y of cell [0, 0]; None: 0, 0 for a
    heightmap, the corner of a mesh), ``z_scale`` [m per count of a 16-bit PNG],
    ``min_height`` [m] (lower surfaces are not steppable; None: no limit)."""

    resolution: float = 0.01
    origin: tuple[float, float] | None = None
    z_scale: float = 0.001
    min_height: float | None = None


def parse_options(resolution, origin: str, z_scale, min_height: str) -> TerrainOptions:
    """The panel's entries as :class:`TerrainOptions` (``origin`` "X,Y" or empty, ``min_height``
    a number or empty); a :class:`ScenarioError` names the entry that is not."""

    def number(text: str, name: str, what: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise ScenarioError(name, f"expected {what}, got {text!r}") from None
        if not math.isfinite(v):
            raise ScenarioError(name, f"expected {what} (a finite number), got {text!r}")
        return v

    o = None
    if origin.strip():
        parts = origin.replace(" ", "").split(",")
        if len(parts) != 2:
            raise ScenarioError("origin", f"expected X,Y [m] (two numbers), got {origin!r}")
        o = (number(parts[0], "origin", "X,Y [m]"), number(parts[1], "origin", "X,Y [m]"))
    low = number(min_height, "min_height", "a height [m]") if min_height.strip() else None
    res = float(resolution)
    if not (math.isfinite(res) and res > 0):
        raise ScenarioError("resolution", f"must be a positive cell size [m], got {resolution}")
    zs = float(z_scale)
    if not (math.isfinite(zs) and zs > 0):
        raise ScenarioError("z_scale", f"must be a positive height per count [m], got {z_scale}")
    return TerrainOptions(res, o, zs, low)


@dataclass
class TerrainSource:
    """An uploaded terrain file and what the studio made of it.

    Attributes:
        filename: the file's name as uploaded (its suffix says the kind).
        content: its bytes (the scenario's ``terrain.sha256`` is their digest).
        heightmap: the surface read (a mesh rasterised).
        segmentation: its segmentation for ``robot`` with ``params``.
        params: the segmentation settings (the robot's limits, ``min_height``).
        robot: the robot id the segmentation was made for.
        friction: μ of the regions [-].
        options: the options it was read with.
        mesh: the surface as drawn (trimesh, every k-th cell of a large map), for the clicks.
    """

    filename: str
    content: bytes
    heightmap: HeightMap
    segmentation: Segmentation
    params: SegmentParams
    robot: str
    friction: float
    options: TerrainOptions
    mesh: Any = field(repr=False, default=None)
    _dir: Any = field(repr=False, default=None)  # the TemporaryDirectory of :meth:`folder`

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.content).hexdigest()

    def folder(self) -> Path:
        """A folder holding the file under its name (written on the first call, removed with
        the source): where the MuJoCo check reads the surface (:func:`sim.check.load_surface`)."""
        if self._dir is None:
            self._dir = tempfile.TemporaryDirectory(prefix="legstudio-studio-surface-")
            (Path(self._dir.name) / self.filename).write_bytes(self.content)
        return Path(self._dir.name)

    def segmented_for(self, robot_id: str) -> tuple[Segmentation, SegmentParams]:
        """The segmentation with ``robot_id``'s limits (made again when the robot changed)."""
        if robot_id != self.robot:
            import robots
            from terrains.segment import segment

            low = self.options.min_height
            extra = {} if low is None else {"min_height": low}
            sp = SegmentParams.for_robot(robots.load(robot_id), self.friction, **extra)
            self.segmentation = segment(self.heightmap, sp, mu=self.friction)
            self.params, self.robot = sp, robot_id
        return self.segmentation, self.params


def upload_name(name: str) -> str:
    """The uploaded file's own name (no folders), refused with ``file`` when its suffix is
    not a terrain kind."""
    base = Path(name.replace("\\", "/")).name
    suffix = Path(base).suffix.lower()
    if suffix not in HEIGHTMAP_SUFFIXES + MESH_SUFFIXES:
        raise ScenarioError(
            "file",
            f"{base or '(no name)'}: unknown kind of file {suffix or '(no suffix)'!r}; heightmaps "
            f"{', '.join(HEIGHTMAP_SUFFIXES)}, meshes {', '.join(MESH_SUFFIXES)}",
        )
    return base


def load_source(
    name: str, content: bytes, *, current: dict, options: TerrainOptions
) -> tuple[dict, TerrainSource]:
    """``(scenario document, source)`` of the terrain file ``name`` with bytes ``content``: its
    regions segmented for the ``current`` scenario's robot and friction, the current start and
    goal kept when both stand on them (else both placed at the surface's ends,
    :func:`app.terrain.default_poses`), ``terrain.file`` the file's own name (the scenario
    file's folder is where ``legstudio check`` looks for it). Raises :class:`ScenarioError`
    naming the field (``file``, ``resolution``, ``origin``, ``surface``, ``start``, ...)."""
    from app.terrain import terrain_scenario

    base = upload_name(name)
    extra: dict[str, Any] = {} if options.min_height is None else {"min_height": options.min_height}
    st, gl = current["start"], current["goal"]
    with tempfile.TemporaryDirectory(prefix="legstudio-studio-terrain-") as tmp:
        path = Path(tmp) / base
        path.write_bytes(content)
        scenario, conv = terrain_scenario(
            path,
            fallback_poses=True,
            robot=current["robot"],
            start=(st["xy"][0], st["xy"][1], st["yaw"]),
            goal=(gl["xy"][0], gl["xy"][1], gl["yaw"]),
            resolution=options.resolution,
            origin=options.origin,
            z_scale=options.z_scale,
            friction=float(current["friction"]),
            relative_to=tmp,
            **extra,
        )
    doc = json_dict(scenario)
    doc["terrain"]["file"] = base
    source = TerrainSource(
        filename=base,
        content=content,
        heightmap=conv.heightmap,
        segmentation=conv.segmentation,
        params=conv.params,
        robot=current["robot"],
        friction=float(current["friction"]),
        options=options,
        mesh=display_mesh(conv.heightmap),
    )
    return doc, source


def display_mesh(hm: HeightMap):
    """The surface as drawn: :meth:`HeightMap.to_mesh` of every k-th cell, at most
    :data:`DISPLAY_CELLS` cells."""
    k = max(1, math.ceil(math.sqrt(hm.heights.size / DISPLAY_CELLS)))
    if k == 1:
        return hm.to_mesh()
    return HeightMap(hm.heights[::k, ::k], hm.resolution * k, hm.origin).to_mesh()


def pick_surface(mesh, origin, direction) -> np.ndarray | None:
    """Where a click's ray (``origin``, ``direction``) first meets the drawn surface
    (a trimesh), or None when it misses."""
    o = np.asarray(origin, dtype=float).reshape(1, 3)
    d = np.asarray(direction, dtype=float).reshape(1, 3)
    locs, _, _ = mesh.ray.intersects_location(o, d, multiple_hits=False)
    if not len(locs):
        return None
    return np.asarray(locs[int(np.argmin(np.linalg.norm(locs - o, axis=1)))], dtype=float)


def overlapping(new: ConvexRegion, regions: list[ConvexRegion]) -> tuple[int, float] | None:
    """The first region that ``new`` overlaps by more than :data:`MIN_OVERLAP` seen from above,
    as ``(index, area [m^2])``, or None."""
    for i, r in enumerate(regions):
        inter = clip_xy(new.vertices[:, :2], r.A_xy, r.b_xy)
        if len(inter) < 3:
            continue
        x, y = inter[:, 0], inter[:, 1]
        area = 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
        if area > MIN_OVERLAP:
            return i, area
    return None


def grow(source: TerrainSource, xy, robot_id: str) -> dict:
    """The scenario region entry grown at ``xy`` [m] on ``source`` for ``robot_id``
    (:func:`terrains.grow.grow_region`; a :class:`terrains.heightmap.TerrainError` on
    ``seed`` when it cannot), its vertices as the segmentation's own regions have them."""
    from terrains.grow import grow_region

    seg, params = source.segmented_for(robot_id)
    r = grow_region(source.heightmap, xy, params, segmentation=seg, mu=source.friction)
    return dataclasses.replace(seg, regions=[r]).region_dicts()[0]
