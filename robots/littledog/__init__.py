"""LittleDog-like quadruped (legs LF RF LH RH); see README.md for provenance."""

from __future__ import annotations

from functools import lru_cache

from robots.generate import build_generated
from robots.model import RobotModel


@lru_cache(maxsize=1)
def build() -> RobotModel:
    """The planner model, derived from ``littledog.urdf`` with pinocchio."""
    return build_generated("littledog")
