"""Write the URDFs of the generated robots from their descriptions.

Run ``python -m robots.generate`` after changing a ``robots/<id>/description.py``; a test checks
that the committed URDF equals the regenerated text.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from robots.derive import LegSpecKinematic, derive_robot_model
from robots.description import RobotDescription, to_urdf
from robots.model import RobotModel

GENERATED_IDS: tuple[str, ...] = ("littledog", "hexapod")
ROBOTS_DIR = Path(__file__).resolve().parent


def description(robot_id: str) -> RobotDescription:
    """The description of a generated robot."""
    if robot_id not in GENERATED_IDS:
        raise KeyError(f"{robot_id!r} is not a generated robot ({', '.join(GENERATED_IDS)})")
    return importlib.import_module(f"robots.{robot_id}.description").DESCRIPTION


def urdf_path(robot_id: str) -> Path:
    """Where the committed URDF of a generated robot lives."""
    return ROBOTS_DIR / robot_id / f"{robot_id}.urdf"


def write_urdf(robot_id: str) -> Path:
    """Regenerate and write the URDF of ``robot_id``; returns its path."""
    path = urdf_path(robot_id)
    path.write_text(to_urdf(description(robot_id)))
    return path


def build_generated(robot_id: str) -> RobotModel:
    """The planner model of a generated robot, derived from its committed URDF."""
    desc = description(robot_id)
    legs = [
        LegSpecKinematic(leg.name, tuple(j.name for j in leg.joints), leg.foot_link)
        for leg in desc.legs
    ]
    return derive_robot_model(
        robot_id=desc.id,
        title=desc.title,
        urdf_path=urdf_path(robot_id),
        legs=legs,
        q_nominal=desc.q_nominal,
        foot_radius=desc.foot_radius,
        provenance=desc.provenance,
    )


def main() -> None:
    for robot_id in GENERATED_IDS:
        print(write_urdf(robot_id))


if __name__ == "__main__":
    main()
