"""A heightmap as a MuJoCo height field: the source surface of a segmented scenario.

The MuJoCo check builds the terrain from the scenario's regions (sim/scene.py, prisms). A
scenario made by ``legstudio terrain`` also refers to the surface its regions were cut from
(``Scenario.terrain``); checking the plan on that surface instead shows a region that
misrepresents it as a failed touch-down (issue 16, docs/terrain.md). :func:`add_heightfield`
adds that surface to a spec as one ``hfield`` geom with the terrain's contact settings, to be
used in place of the region prisms (``sim.check.load_surface`` decides when).

MuJoCo's height field samples ``ncol`` x ``nrow`` elevations at the vertices of a grid spanning
``[-size_x, size_x] x [-size_y, size_y]`` around the geom's position, row 0 at the smallest y,
height ``pos_z + size_z * data`` with data in [0, 1]: the heightmap's cell centres map onto the
vertices one to one (``H[iy, ix]``, row = y). Cells without surface (NaN) become pits
:data:`HOLE_DEPTH` below the lowest height. Units: m.
"""

from __future__ import annotations

import mujoco
import numpy as np

from sim.model import TERRAIN_CONAFFINITY, TERRAIN_CONTYPE
from sim.scene import CONTACT_SOLIMP, CONTACT_SOLREF
from terrains.heightmap import HeightMap

#: a cell without surface lies this far below the lowest height [m]
HOLE_DEPTH = 0.5
#: thickness of the field's solid base below its lowest point [m]
BASE_DEPTH = 0.1


def hfield_data(hm: HeightMap) -> tuple[np.ndarray, float, float]:
    """``(data, z_low, z_range)``: the heights as MuJoCo's normalised elevations (nrow, ncol)
    in [0, 1], the height of 0 and of 1 minus it [m]; NaN cells at ``z_low``."""
    H = hm.heights
    ok = np.isfinite(H)
    if not ok.any():
        raise ValueError("the heightmap has no surface (all NaN)")
    lo, hi = float(H[ok].min()), float(H[ok].max())
    z_low = lo - HOLE_DEPTH if not ok.all() else lo
    z_range = max(hi - z_low, 1e-6)
    data = np.where(ok, (np.where(ok, H, z_low) - z_low) / z_range, 0.0)
    return np.clip(data, 0.0, 1.0), z_low, z_range


def add_heightfield(spec: mujoco.MjSpec, hm: HeightMap, mu: float, name: str = "surface") -> str:
    """Add ``hm`` to ``spec`` as a height-field geom named ``name`` with friction ``mu`` and
    the terrain's contact priority, solver settings and collision bits (as the region prisms
    of :func:`sim.scene.add_terrain`); returns the geom's name."""
    ny, nx = hm.shape
    if nx < 2 or ny < 2:
        raise ValueError(f"a height field needs 2 x 2 cells at least, got {nx} x {ny}")
    data, z_low, z_range = hfield_data(hm)
    half_x = 0.5 * (nx - 1) * hm.resolution
    half_y = 0.5 * (ny - 1) * hm.resolution
    field = spec.add_hfield(name=f"{name}_hfield")
    field.nrow, field.ncol = ny, nx
    field.size = [half_x, half_y, z_range, BASE_DEPTH]
    field.userdata = data.astype(np.float32).ravel().tolist()
    g = spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname=f"{name}_hfield",
        pos=[hm.origin[0] + half_x, hm.origin[1] + half_y, z_low],
        rgba=[0.55, 0.5, 0.45, 1.0],
    )
    g.friction = [mu, 0.005, 0.0001]
    g.priority = 1
    g.solref, g.solimp = CONTACT_SOLREF, CONTACT_SOLIMP
    g.contype, g.conaffinity = TERRAIN_CONTYPE, TERRAIN_CONAFFINITY
    return name
