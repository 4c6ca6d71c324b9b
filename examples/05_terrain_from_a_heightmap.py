"""Terrain from a heightmap: segment a surface into convex footstep regions, save a scenario.

A heightmap (here a bundled example, ``terrains/data/``) is read, its steppable planar
patches found and cut into convex regions inset by the robot's foot radius
(:func:`terrains.segment.segment`, docs/terrain.md); the scenario is validated, its start and
goal checked, saved, and with ``--plan`` stage 1 plans footsteps on it. This is what
``legstudio terrain FILE -o SCENARIO.json ...`` and ``POST /terrain`` do.

    python examples/05_terrain_from_a_heightmap.py                    # the stairs, LittleDog
    python examples/05_terrain_from_a_heightmap.py stairs_go2 --plan  # go2-sized stairs
    python examples/05_terrain_from_a_heightmap.py ramp_curb -o ramp.json --plan
"""

from __future__ import annotations

import argparse
import math
import sys

from app.io import save_document
from app.terrain import terrain_scenario
from terrains.data import EXAMPLES, path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("example", nargs="?", default="stairs_landing", choices=sorted(EXAMPLES))
    ap.add_argument("-o", "--output", default="terrain.json", help="scenario file to write")
    ap.add_argument("--plan", action="store_true", help="then plan footsteps (stage 1)")
    args = ap.parse_args(argv)

    ex = EXAMPLES[args.example]
    extra = {} if ex["min_height"] is None else {"min_height": ex["min_height"]}
    scenario, conv = terrain_scenario(
        path(args.example),
        robot=ex.get("robot", "littledog"),
        start=ex["start"],
        goal=ex["goal"],
        resolution=ex["resolution"],
        origin=ex["origin"],
        max_footsteps=ex.get("max_footsteps"),
        **extra,
    )
    seg, hm = conv.segmentation, conv.heightmap
    print(f"{path(args.example).name}: {hm.shape[1]} x {hm.shape[0]} cells of {hm.resolution} m")
    print(f"  steppable cells {seg.steppable.mean():.0%}, {len(seg.patches)} planar patches")
    for k, r in enumerate(seg.regions):
        pa = seg.patches[seg.region_patch[k]]
        print(
            f"  region {k}: {len(r.vertices)} corners, {r.area_xy * 1e4:.0f} cm^2, "
            f"z {float(r.height_at(r.centroid[:2])):+.3f} m, slope {math.degrees(pa.slope):.1f} deg"
        )
    save_document(args.output, scenario)
    print(f"wrote {args.output}")

    if args.plan:
        from planner.pipeline import plan

        result = plan(scenario, motion=False)
        steps = sum(1 for f in result.footsteps if f.phase > 0)
        print(f"stage 1: {result.status}, {steps} steps; {result.message}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
