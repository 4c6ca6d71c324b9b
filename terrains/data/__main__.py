"""Write the bundled terrain examples (``python -m terrains.data``): seeded, so the files are
the same on every run (README.md beside this file)."""

from __future__ import annotations

import numpy as np

from terrains import surfaces
from terrains.data import DATA_DIR, EXAMPLES
from terrains.surfaces import Surface


def build(name: str) -> Surface:
    """The surface of example ``name`` (seeded)."""
    if name == "stones_course":
        s = surfaces.stones(rows=3, cols=3, stone=0.25, gap=0.04, height=0.03, yaw=0.05,
                            pad=0.4, floor=-0.3, noise=0.0015, seed=16)  # fmt: skip
        H = s.heightmap.heights.copy()
        rng = np.random.default_rng(17)
        H[rng.random(H.shape) < 0.002] = np.nan  # missing returns of a scan
        return Surface(type(s.heightmap)(H, s.heightmap.resolution, s.heightmap.origin), s.tops,
                       s.floor)  # fmt: skip
    if name == "stairs_landing":
        return surfaces.stairs(steps=3, rise=0.03, run=0.22, landing=0.4, width=0.7,
                               noise=0.0015, seed=16)  # fmt: skip
    if name == "stairs_go2":
        return surfaces.stairs(steps=3, rise=0.04, run=0.35, landing=0.7, width=0.9,
                               noise=0.0015, seed=16)  # fmt: skip
    if name == "stones_go2":
        s = surfaces.stones(rows=2, cols=3, stone=0.28, gap=0.05, height=0.04, yaw=0.05,
                            pad=0.6, floor=-0.3, noise=0.0015, seed=16)  # fmt: skip
        H = s.heightmap.heights.copy()
        rng = np.random.default_rng(17)
        H[rng.random(H.shape) < 0.002] = np.nan  # missing returns of a scan
        return Surface(type(s.heightmap)(H, s.heightmap.resolution, s.heightmap.origin), s.tops,
                       s.floor)  # fmt: skip
    if name == "ramp_go2":
        return surfaces.ramp(angle=0.15, length=0.6, landing=0.7, width=0.9, curb=0.04,
                             curb_width=0.15, noise=0.0015, seed=16)  # fmt: skip
    if name == "ramp_curb":
        return surfaces.ramp(angle=0.15, length=0.5, landing=0.4, width=0.7, curb=0.03,
                             curb_width=0.1, noise=0.0015, seed=16)  # fmt: skip
    raise KeyError(name)


def main() -> None:
    for name, ex in EXAMPLES.items():
        hm = build(name).heightmap
        assert np.allclose(hm.origin, ex["origin"]) and hm.resolution == ex["resolution"], name
        np.save(DATA_DIR / ex["file"], hm.heights.astype(np.float32))
        print(DATA_DIR / ex["file"], hm.shape)


if __name__ == "__main__":
    main()
