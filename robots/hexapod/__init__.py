"""BH3R-like circular hexapod (legs L1 R1 L2 R2 L3 R3); see README.md for provenance."""

from __future__ import annotations

from functools import lru_cache

from robots.generate import build_generated
from robots.model import RobotModel


@lru_cache(maxsize=1)
def build() -> RobotModel:
    """The planner model, derived from ``hexapod.urdf`` with pinocchio."""
    return build_generated("hexapod")
