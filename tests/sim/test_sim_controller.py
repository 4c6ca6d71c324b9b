"""The tracking controller's stance QP in a walk: every commanded force in its cone, every tick."""

from __future__ import annotations

import numpy as np
import pytest

import robots
from planner.scenario import Scenario
from sim.check import check_plan
from sim.document import CheckSettings
from sim.stance_qp import CONE_SAFETY, in_cone
from terrains import scenarios
from tests.sim.handmade import crawl_plan


def _scenario(name: str) -> Scenario:
    return Scenario.model_validate(scenarios.load(name))


@pytest.mark.parametrize(("robot_id", "step", "gait"), [("littledog", 0.04, "trot"),
                                                        ("hexapod", 0.02, "crawl")])  # fmt: skip
def test_qp_forces_stay_in_their_cones_at_every_tick(robot_id, step, gait):
    sc = _scenario(f"flat-{robot_id}")
    mu = 0.5
    sc = sc.model_copy(update={"regions": [r.model_copy(update={"mu": mu}) for r in sc.regions]})
    plan = crawl_plan(sc, robots.load(robot_id), step=step, cycles=2, gait=gait)
    log: list = []
    r = check_plan(plan, CheckSettings(stance_control="qp"), controller_log=log)
    assert r.ok, r.reason
    loaded = [entry for entry in log if len(entry[1])]
    assert len(loaded) > 0.9 * len(log)  # the robot stands on some foot nearly all the time
    for _k, _legs, forces, normals, mus in loaded:
        np.testing.assert_allclose(mus, mu)
        for f, n in zip(forces, normals):
            assert in_cone(f, n, CONE_SAFETY * mu, tol=1e-6), (f, n)
    # the forces hold the robot up: their mean vertical sum is its weight
    robot = robots.load(robot_id)
    fz = np.array([forces[:, 2].sum() for _, _, forces, _, _ in loaded])
    assert np.mean(fz) == pytest.approx(robot.mass * 9.81, rel=0.1)


def test_the_stance_law_is_named_in_the_check_settings():
    with pytest.raises(ValueError, match="stance_control"):
        CheckSettings(stance_control="pd")  # type: ignore[arg-type]
