"""The committed URDFs of the generated robots equal what their descriptions produce."""

from __future__ import annotations

import pytest

from robots.description import to_urdf
from robots.generate import GENERATED_IDS, description, urdf_path


@pytest.mark.parametrize("robot_id", GENERATED_IDS)
def test_committed_urdf_is_regenerated(robot_id):
    committed = urdf_path(robot_id).read_text()
    assert committed == to_urdf(description(robot_id)), (
        f"robots/{robot_id}/{robot_id}.urdf is stale: run `python -m robots.generate`"
    )
