"""Terrain segmentation (terrains/segment.py, issue 16): what a heightmap and a mesh cost.

A 200 x 200 heightmap (1 cm cells, a noisy stepping-stone field cropped from
``terrains.surfaces.stones``) segmented with LittleDog's limits, and a mesh of about 100k
triangles (the same field, 224 x 224 cells triangulated) rasterised by vertical rays and then
segmented. Medians over ``BENCH_TERRAIN_REPEATS`` runs (default 3). ``python -m bench --only
terrain``.
"""

from __future__ import annotations

import os
import statistics
import time


def _field(n: int):
    """A noisy stone field of at least ``n`` x ``n`` cells, cropped to exactly that."""
    from terrains import surfaces
    from terrains.heightmap import HeightMap

    s = surfaces.stones(rows=8, cols=8, stone=0.24, gap=0.05, noise=0.002, seed=3)
    hm = s.heightmap
    return HeightMap(hm.heights[:n, :n], hm.resolution, hm.origin)


def time_segmentation(repeats: int = 3) -> dict[str, float]:
    """Median wall times [s]: ``heightmap_s`` (segment a 200 x 200 heightmap),
    ``mesh_raster_s`` and ``mesh_segment_s`` (a ~100k-triangle mesh rasterised at 1 cm, then
    segmented), with ``triangles`` and ``regions`` counted."""
    import robots
    from terrains.heightmap import rasterise_mesh
    from terrains.segment import SegmentParams, segment

    p = SegmentParams.for_robot(robots.load("littledog"), min_height=-0.2)
    hm = _field(200)
    mesh = _field(224).to_mesh()
    seg_t, ras_t, mseg_t = [], [], []
    regions = mesh_regions = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        regions = len(segment(hm, p).regions)
        t1 = time.perf_counter()
        raster = rasterise_mesh(mesh, hm.resolution, hm.origin)
        t2 = time.perf_counter()
        mesh_regions = len(segment(raster, p).regions)
        t3 = time.perf_counter()
        seg_t.append(t1 - t0)
        ras_t.append(t2 - t1)
        mseg_t.append(t3 - t2)
    return {
        "heightmap_s": statistics.median(seg_t),
        "mesh_raster_s": statistics.median(ras_t),
        "mesh_segment_s": statistics.median(mseg_t),
        "triangles": float(len(mesh.faces)),
        "regions": float(regions),
        "mesh_regions": float(mesh_regions),
    }


def run() -> str:
    import trimesh

    r = time_segmentation(int(os.environ.get("BENCH_TERRAIN_REPEATS", "3")))
    engine = "Embree" if trimesh.ray.has_embree else "trimesh's numpy ray tracer"
    return (
        "## Terrain segmentation (issue 16)\n\n"
        "`terrains.segment.segment` with LittleDog's limits on a noisy stepping-stone field "
        f"(1 cm cells, 2 mm noise); the mesh rasterised by vertical rays ({engine}).\n\n"
        "| input | rasterise [s] | segment [s] | regions |\n|---|---:|---:|---:|\n"
        f"| heightmap 200 x 200 | – | {r['heightmap_s']:.2f} | {r['regions']:.0f} |\n"
        f"| mesh {r['triangles']:,.0f} triangles (224 x 224 cells) | {r['mesh_raster_s']:.2f} "
        f"| {r['mesh_segment_s']:.2f} | {r['mesh_regions']:.0f} |\n"
    )
