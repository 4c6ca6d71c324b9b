"""Every robot's MJCF compiles in MuJoCo and stands for 2 s under PD on q_nominal."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import robots
from robots import mjcf


def _with_floor(spec: mujoco.MjSpec) -> mujoco.MjModel:
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    return spec.compile()


@pytest.mark.parametrize("robot_id", robots.ROBOT_IDS)
def test_mjcf_compiles_with_the_planner_model(robot_id):
    robot = robots.load(robot_id)
    model = mjcf.build_spec(robot).compile()
    n = mjcf.names(robot)
    assert model.nu == len(n.joints) == 3 * robot.n_legs
    assert model.njnt == len(n.joints) + 1
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert float(model.body_subtreemass[1]) == pytest.approx(robot.mass, rel=1e-6)
    for name in (*n.foot_sites, *n.foot_geoms, *n.actuators):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name) >= 0 or (
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) >= 0
            or mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name) >= 0
        )
    for g in n.foot_geoms:
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g)
        assert model.geom_size[gid, 0] == pytest.approx(robot.foot_radius)
    # the MJCF text is a complete model on its own
    assert mujoco.MjModel.from_xml_string(mjcf.build_mjcf(robot)).nu == model.nu
    assert mjcf.build_spec(robot, actuator="motor").compile().nu == model.nu


@pytest.mark.parametrize("robot_id", robots.ROBOT_IDS)
def test_stands_two_seconds(robot_id):
    """mujoco_menagerie style: on a floor at nominal height, PD holding q_nominal, no warnings."""
    robot = robots.load(robot_id)
    model = _with_floor(mjcf.build_spec(robot))
    data = mujoco.MjData(model)
    mjcf.initial_state(robot, model, data, lift=0.001)
    sites = mjcf.names(robot).foot_sites
    feet0 = np.array([data.site(s).xpos.copy() for s in sites])
    np.testing.assert_allclose(feet0[:, 2], robot.foot_radius + 0.001, atol=1e-6)
    z_min = np.inf
    while data.time < 2.0:
        mujoco.mj_step(model, data)
        z_min = min(z_min, data.qpos[2])
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
    assert np.all(np.isfinite(data.qpos))
    assert z_min > 0.7 * robot.nominal_height
    assert data.xmat[1].reshape(3, 3)[2, 2] > np.cos(np.radians(5))  # trunk stays level
    feet = np.array([data.site(s).xpos for s in sites])
    assert np.abs(feet - feet0)[:, :2].max() < 0.03  # feet stay where they were put
