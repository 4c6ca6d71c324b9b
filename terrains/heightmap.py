"""Terrain surfaces as heightmaps: read a heightmap file or rasterise a mesh (docs/terrain.md).

A :class:`HeightMap` holds heights ``H[iy, ix]`` [m] sampled at cell centres: cell ``(ix, iy)``
is centred at ``origin + (ix, iy) * resolution`` (row = y, column = x; ``H[0, 0]`` at
``origin``), NaN where there is no surface (outside a mesh, a hole). Files:

* ``.npy``: a 2-D array of heights [m] (NaN allowed), with the cell size given;
* ``.png``: a 16-bit greyscale image, height = value * ``z_scale`` + ``z_offset`` [m]
  (default 1 mm per count), row 0 of the image is ``iy = 0`` (the image is y-flipped when
  viewed the usual way up);
* ``.stl``, ``.obj``, ``.ply``: a mesh read with trimesh, rasterised by casting one vertical
  ray per cell centre from above: the height is the first (highest) hit, so the top surface
  seen from above, as a foot comes down on it.

Lengths in metres, world frame z up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HEIGHTMAP_SUFFIXES = (".npy", ".png")
MESH_SUFFIXES = (".stl", ".obj", ".ply")
#: default raster cell of a mesh [m]
MESH_RESOLUTION = 0.01
#: default height of one count of a 16-bit PNG [m]
PNG_Z_SCALE = 0.001
#: a heightmap or raster larger than this many cells is refused (memory, time)
MAX_CELLS = 4_000_000
#: cells finer than this are refused [m] (a terrain, not a part; windows stay small)
MIN_RESOLUTION = 0.001
#: cells coarser than this are refused [m]
MAX_RESOLUTION = 10.0
#: heights beyond this magnitude are refused as nonsense [m]
HEIGHT_LIMIT = 1000.0


class TerrainError(ValueError):
    """A terrain file or parameter cannot be used; ``field`` names it (``file``,
    ``resolution``, ``origin``, ``surface``), ``reason`` says why in words."""

    def __init__(self, field: str, reason: str):
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


@dataclass(frozen=True)
class HeightMap:
    """Heights on a regular grid.

    Attributes:
        heights: (ny, nx) heights [m] at the cell centres, NaN where there is no surface.
        resolution: cell size [m].
        origin: world (x, y) of the centre of cell ``H[0, 0]`` [m].
    """

    heights: np.ndarray
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        H = np.asarray(self.heights, dtype=float)
        if H.ndim != 2 or min(H.shape) < 1:
            raise TerrainError("file", f"a heightmap must be a 2-D array, got shape {H.shape}")
        if H.size > MAX_CELLS:
            raise TerrainError("file", f"{H.size} cells is more than the {MAX_CELLS} accepted")
        _check_resolution(self.resolution)
        if not all(math.isfinite(float(o)) for o in self.origin):
            raise TerrainError("origin", f"must be two finite numbers [m], got {self.origin}")
        if np.any(np.abs(H[np.isfinite(H)]) > HEIGHT_LIMIT) or np.any(np.isinf(H)):
            raise TerrainError("file", f"heights beyond {HEIGHT_LIMIT:g} m (or infinite)")
        object.__setattr__(self, "heights", H)
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape  # type: ignore[return-value]

    def cell_xy(self) -> tuple[np.ndarray, np.ndarray]:
        """World x and y [m] of every cell centre, each (ny, nx)."""
        ny, nx = self.shape
        x = self.origin[0] + self.resolution * np.arange(nx)
        y = self.origin[1] + self.resolution * np.arange(ny)
        return np.meshgrid(x, y)

    def bounds_xy(self) -> tuple[float, float, float, float]:
        """``(x_min, y_min, x_max, y_max)`` of the area the cells cover [m]."""
        ny, nx = self.shape
        h = 0.5 * self.resolution
        x0, y0 = self.origin
        return (
            x0 - h,
            y0 - h,
            x0 + (nx - 1) * self.resolution + h,
            y0 + (ny - 1) * self.resolution + h,
        )

    def to_mesh(self):
        """The surface as a trimesh ``Trimesh``: two triangles per 2 x 2 block of cell centres
        with all four heights known (vertices at the cell centres, faces up)."""
        import trimesh

        X, Y = self.cell_xy()
        H = self.heights
        ny, nx = H.shape
        verts = np.column_stack([X.ravel(), Y.ravel(), np.nan_to_num(H).ravel()])
        idx = np.arange(ny * nx).reshape(ny, nx)
        a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
        c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
        ok = np.isfinite(H)
        keep = (ok[:-1, :-1] & ok[:-1, 1:] & ok[1:, 1:] & ok[1:, :-1]).ravel()
        faces = np.vstack([np.column_stack([a, b, c])[keep], np.column_stack([a, c, d])[keep]])
        return trimesh.Trimesh(vertices=verts, faces=faces, process=False)


def rasterise_mesh(
    mesh, resolution: float = MESH_RESOLUTION, origin: tuple[float, float] | None = None
) -> HeightMap:
    """The top surface of ``mesh`` (a trimesh ``Trimesh``) seen from above, on a grid of
    ``resolution`` [m] whose cell ``[0, 0]`` is centred at ``origin`` (default: the lower
    corner of the mesh's bounds plus half a cell), covering the mesh's bounds.

    One ray per cell centre, straight down from above the mesh; the first hit is the height
    (trimesh's ray casting, Embree when installed). Cells whose ray misses are NaN."""
    _check_resolution(resolution)
    if len(mesh.faces) == 0:
        raise TerrainError("file", "the mesh has no triangles")
    lo, hi = np.asarray(mesh.bounds[0], dtype=float), np.asarray(mesh.bounds[1], dtype=float)
    if origin is None:
        origin = (float(lo[0]) + 0.5 * resolution, float(lo[1]) + 0.5 * resolution)
    nx = int(math.floor((hi[0] - origin[0]) / resolution + 1e-9)) + 1
    ny = int(math.floor((hi[1] - origin[1]) / resolution + 1e-9)) + 1
    if nx < 1 or ny < 1:
        raise TerrainError("origin", f"{origin} lies beyond the mesh (bounds {lo[:2]} to {hi[:2]})")
    if nx * ny > MAX_CELLS:
        raise TerrainError(
            "resolution",
            f"{resolution} m gives {nx} x {ny} cells over the mesh, more than {MAX_CELLS}",
        )
    x = origin[0] + resolution * np.arange(nx)
    y = origin[1] + resolution * np.arange(ny)
    X, Y = np.meshgrid(x, y)
    top = float(hi[2]) + 1.0
    origins = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, top)])
    dirs = np.tile([0.0, 0.0, -1.0], (X.size, 1))
    H = np.full(X.size, np.nan)
    locs, ray_idx, _ = mesh.ray.intersects_location(origins, dirs, multiple_hits=False)
    if len(ray_idx):
        # without Embree trimesh may report several hits per ray: keep the highest
        order = np.argsort(locs[:, 2])
        H[ray_idx[order]] = locs[order, 2]
    return HeightMap(H.reshape(ny, nx), resolution, origin)


def load_heightmap(
    path: str | Path,
    resolution: float | None = None,
    origin: tuple[float, float] | None = None,
    *,
    z_scale: float = PNG_Z_SCALE,
    z_offset: float = 0.0,
) -> HeightMap:
    """Read a terrain file (see the module docstring) as a :class:`HeightMap`.

    ``resolution`` [m] is the cell size of a heightmap (required: a file of numbers does not
    say it) or the raster cell of a mesh (default :data:`MESH_RESOLUTION`); ``origin`` [m] the
    world position of cell ``[0, 0]`` (default (0, 0) for a heightmap, the mesh's corner for a
    mesh). Raises :class:`TerrainError` naming the problem."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in HEIGHTMAP_SUFFIXES + MESH_SUFFIXES:
        raise TerrainError(
            "file",
            f"{p.name}: unknown kind of file {suffix or '(no suffix)'!r}; heightmaps "
            f"{', '.join(HEIGHTMAP_SUFFIXES)}, meshes {', '.join(MESH_SUFFIXES)}",
        )
    if not p.is_file():
        raise TerrainError("file", f"no file {str(p)!r}")
    if resolution is not None:
        _check_resolution(resolution)
    if suffix in MESH_SUFFIXES:
        return rasterise_mesh(_read_mesh(p), resolution or MESH_RESOLUTION, origin)
    if resolution is None:
        raise TerrainError("resolution", f"{p.name} is a heightmap: give its cell size [m]")
    H = _read_npy(p) if suffix == ".npy" else _read_png(p) * z_scale + z_offset
    return HeightMap(H, resolution, origin if origin is not None else (0.0, 0.0))


def _check_resolution(resolution: float) -> None:
    """Raise :class:`TerrainError` unless ``resolution`` is a cell size within
    [:data:`MIN_RESOLUTION`, :data:`MAX_RESOLUTION`] [m]."""
    if not (math.isfinite(resolution) and resolution > 0):
        raise TerrainError("resolution", f"must be a positive cell size [m], got {resolution}")
    if not MIN_RESOLUTION <= resolution <= MAX_RESOLUTION:
        raise TerrainError(
            "resolution",
            f"{resolution:g} m is outside [{MIN_RESOLUTION:g}, {MAX_RESOLUTION:g}] m per cell",
        )


def _read_npy(p: Path) -> np.ndarray:
    """A 2-D numeric array from a ``.npy`` file (no pickles)."""
    try:
        H = np.load(p, allow_pickle=False)
    except (OSError, ValueError, EOFError) as e:
        raise TerrainError("file", f"cannot read {p.name} as a .npy array: {e}") from None
    if not isinstance(H, np.ndarray) or H.dtype.kind not in "fiu":
        raise TerrainError("file", f"{p.name} does not hold an array of numbers")
    if H.ndim != 2:
        raise TerrainError("file", f"{p.name} holds a {H.ndim}-D array; a heightmap is 2-D")
    return H.astype(float)


def _read_png(p: Path) -> np.ndarray:
    """The counts of a 16-bit greyscale PNG as floats, row 0 first."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(p) as im:
            mode = im.mode
            if mode not in ("I;16", "I;16B", "I;16L", "I"):
                raise TerrainError(
                    "file", f"{p.name} is a {mode} image; a heightmap PNG is 16-bit greyscale"
                )
            A = np.asarray(im, dtype=float)
    except TerrainError:
        raise
    except (OSError, UnidentifiedImageError, ValueError, Image.DecompressionBombError) as e:
        raise TerrainError("file", f"cannot read {p.name} as a PNG image: {e}") from None
    if A.ndim != 2:
        raise TerrainError("file", f"{p.name} is not a greyscale image")
    return A


def _read_mesh(p: Path):
    """A triangle mesh (trimesh) from an STL / OBJ / PLY file; scenes are concatenated."""
    import trimesh

    try:
        loaded = trimesh.load(p, force="mesh", process=False)
    except Exception as e:  # trimesh raises many kinds on a bad file
        raise TerrainError("file", f"cannot read {p.name} as a mesh: {e}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise TerrainError("file", f"{p.name} holds no triangles")
    if not np.all(np.isfinite(loaded.vertices)):
        raise TerrainError("file", f"{p.name} has non-finite vertices")
    return loaded
