"""Bundled terrain examples: small heightmaps (``.npy``, float32 heights [m], ``H[iy, ix]``)
made by ``python -m terrains.data`` from :mod:`terrains.surfaces` with fixed seeds (README.md
beside this file). :data:`EXAMPLES` holds what ``legstudio terrain`` needs for each: the cell
size, the origin, a start and goal for LittleDog and the floor limit."""

from __future__ import annotations

from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent

#: name -> file, resolution [m], origin [m], start and goal (x, y, yaw) [m, rad] for
#: ``robot`` (absent: LittleDog), min_height [m] (None: every surface counts), max_footsteps
#: (absent: the default of terrains.convert.default_footsteps), what it is; ``go2``: go2's
#: start and goal on a LittleDog course where its stance converts
EXAMPLES: dict[str, dict] = {
    "stones_course": dict(
        file="stones_course.npy",
        resolution=0.01,
        origin=(0.005, -0.45),
        start=(0.2, 0.0, 0.0),
        goal=(1.5, 0.0, 0.0),
        min_height=-0.15,
        description="a scanned-like stepping-stone course: 3 x 3 stones 25 cm wide, 4 cm "
        "gaps, up to 3 cm high, turned slightly, 1.5 mm height noise and a few missing "
        "cells (NaN), the floor 30 cm below",
    ),
    "stairs_landing": dict(
        file="stairs_landing.npy",
        resolution=0.01,
        origin=(0.005, -0.345),
        start=(0.2, 0.0, 0.0),
        goal=(1.26, 0.0, 0.0),
        go2=dict(start=(0.26, 0.0, 0.0), goal=(1.2, 0.0, 0.0)),
        min_height=None,
        description="a landing, 3 treads of 22 cm and a top landing, each 3 cm up; noise 1.5 mm",
    ),
    "ramp_curb": dict(
        file="ramp_curb.npy",
        resolution=0.01,
        origin=(0.005, -0.345),
        start=(0.2, 0.0, 0.0),
        goal=(1.1, -0.1, 0.0),
        go2=dict(start=(0.26, 0.0, 0.0), goal=(1.08, -0.12, 0.0)),
        min_height=None,
        description="a landing, a 0.15 rad ramp 50 cm long, a top landing with a 3 cm curb "
        "10 cm wide along its left side; 1.5 mm noise",
    ),
    "stairs_go2": dict(
        file="stairs_go2.npy",
        resolution=0.01,
        origin=(0.005, -0.445),
        robot="go2",
        start=(0.35, 0.0, 0.0),
        goal=(2.1, 0.0, 0.0),
        min_height=None,
        description="go2-sized stairs: a 70 cm landing, 3 treads of 35 cm and a top landing, "
        "each 4 cm up; noise 1.5 mm",
    ),
    "stones_go2": dict(
        file="stones_go2.npy",
        resolution=0.01,
        origin=(0.005, -0.35),
        robot="go2",
        start=(0.33, 0.0, 0.0),
        goal=(1.95, 0.0, 0.0),
        min_height=-0.15,
        max_footsteps=84,
        description="a go2-sized stepping-stone course: 2 x 3 stones 28 cm wide (one row "
        "under each side's feet), 5 cm gaps, up to 4 cm high, turned slightly, 60 cm pads, "
        "1.5 mm height noise and a few missing cells (NaN), the floor 30 cm below",
    ),
    "ramp_go2": dict(
        file="ramp_go2.npy",
        resolution=0.01,
        origin=(0.005, -0.445),
        robot="go2",
        start=(0.35, 0.0, 0.0),
        goal=(1.65, -0.1, 0.0),
        min_height=None,
        description="a go2-sized ramp: a 70 cm landing, a 0.15 rad ramp 60 cm long, a top "
        "landing with a 4 cm curb 15 cm wide along its left side; noise 1.5 mm",
    ),
}


def path(name: str) -> Path:
    """The file of example ``name``."""
    return DATA_DIR / EXAMPLES[name]["file"]
