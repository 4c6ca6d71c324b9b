"""Unitree Go2 from the example-robot-data package (legs LF RF LH RH); see README.md.

Nothing is downloaded: the URDF, SRDF and meshes are the installed ``example-robot-data``
wheel's (``site-packages/cmeel.prefix/share/example-robot-data/robots/go2_description``).
The nominal posture is the SRDF's ``standing`` state; the foot radius is the lowest point of
the foot collision mesh below the foot frame.
"""

from __future__ import annotations

import site
import sys
import xml.etree.ElementTree as ET
from functools import lru_cache
from importlib import metadata
from pathlib import Path

import numpy as np

from robots.derive import LegSpecKinematic, derive_robot_model
from robots.model import RobotModel

#: contract leg name -> Unitree prefix
LEG_PREFIX = {"LF": "FL", "RF": "FR", "LH": "RL", "RH": "RR"}
_REL = Path("cmeel.prefix") / "share" / "example-robot-data"


@lru_cache(maxsize=1)
def share_dir() -> Path:
    """``.../cmeel.prefix/share`` of the installed example-robot-data (the ``package://`` root)."""
    candidates = []
    try:
        dist = metadata.distribution("example-robot-data")
        candidates.append(Path(str(dist.locate_file(_REL))))
    except metadata.PackageNotFoundError:
        pass
    for base in [*site.getsitepackages(), site.getusersitepackages(), *sys.path]:
        candidates.append(Path(base) / _REL)
    for c in candidates:
        if (c / "robots" / "go2_description" / "urdf" / "go2.urdf").is_file():
            return c.parent
    raise FileNotFoundError(
        "example-robot-data is not installed (pip install example-robot-data==6.0.0): "
        "no cmeel.prefix/share/example-robot-data/robots/go2_description found"
    )


def description_dir() -> Path:
    """The ``go2_description`` folder of example-robot-data."""
    return share_dir() / "example-robot-data" / "robots" / "go2_description"


def urdf_path() -> Path:
    return description_dir() / "urdf" / "go2.urdf"


def standing_posture() -> dict[str, float]:
    """Joint positions of the SRDF group state ``standing`` [rad]."""
    root = ET.parse(description_dir() / "srdf" / "go2.srdf").getroot()
    for state in root.iter("group_state"):
        if state.get("name") == "standing":
            return {
                j.get("name"): float(j.get("value"))
                for j in state.iter("joint")
                if j.get("name") != "root_joint"
            }
    raise ValueError("go2.srdf has no 'standing' group state")


def foot_radius() -> float:
    """Depth of the foot collision mesh below the foot frame [m] (the foot is a ball)."""
    import trimesh

    mesh = trimesh.load(description_dir() / "collisions" / "foot_convex.stl", force="mesh")
    return float(-np.min(mesh.vertices[:, 2]))


@lru_cache(maxsize=1)
def build() -> RobotModel:
    """The planner model of the Go2, derived from example-robot-data's URDF with pinocchio."""
    legs = [
        LegSpecKinematic(
            name,
            tuple(f"{p}_{j}_joint" for j in ("hip", "thigh", "calf")),
            f"{p}_foot",
        )
        for name, p in LEG_PREFIX.items()
    ]
    return derive_robot_model(
        robot_id="go2",
        title="Unitree Go2",
        urdf_path=urdf_path(),
        legs=legs,
        q_nominal=standing_posture(),
        foot_radius=foot_radius(),
        package_dirs=(share_dir(),),
        provenance="Unitree Go2 URDF from example-robot-data 6.0.0 (BSD-3; go2_description "
        "MPL-2.0, from unitree_ros), derived with pinocchio",
    )
