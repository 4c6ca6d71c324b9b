"""The MuJoCo scene: regions become solids at the right height and friction; robots stand."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import robots
from planner.scenario import Scenario
from sim.scene import EXTRUDE_DEPTH, FLOOR_DROP, build_scene
from terrains import scenarios


def _robot(robot_id: str):
    return robots.load(robot_id)


def _scenario(name: str) -> Scenario:
    return Scenario.model_validate(scenarios.load(name))


def _ray_down(scene, data, xy, z_from):
    geom = np.array([-1], dtype=np.int32)
    dist = mujoco.mj_ray(
        scene.model, data, np.array([xy[0], xy[1], z_from]), np.array([0.0, 0.0, -1.0]),
        None, 1, -1, geom,
    )  # fmt: skip
    return dist, int(geom[0])


@pytest.mark.parametrize("name", ["stepping_stones-littledog", "tilted_blocks-littledog",
                                  "gaps-littledog"])  # fmt: skip
def test_regions_are_solids_at_their_height_with_their_friction(name):
    sc = _scenario(name)
    scene = build_scene(sc, _robot("littledog"))
    data = mujoco.MjData(scene.model)
    data.qpos[:3] = [100.0, 100.0, 10.0]  # robot out of the way of the rays
    mujoco.mj_forward(scene.model, data)
    regions = sc.region_objects()
    z_top = max(float(r.vertices[:, 2].max()) for r in regions) + 1.0
    for i, r in enumerate(regions):
        c = r.vertices.mean(axis=0)
        dist, geom = _ray_down(scene, data, c[:2], z_top)
        # the highest region over the centroid is hit (regions may overlap in projection)
        expect = max(float(q.height_at(c[:2])) for q in regions if q.contains_xy(c[:2]))
        assert dist > 0, f"region {i}: ray missed"
        assert z_top - dist == pytest.approx(expect, abs=1e-6), f"region {i} height"
        if abs(expect - float(r.height_at(c[:2]))) < 1e-9:
            assert geom == scene.region_geoms[i]
        assert scene.model.geom_friction[scene.region_geoms[i], 0] == pytest.approx(r.mu)
        # the solid is EXTRUDE_DEPTH thick: a ray from just below the bottom face upwards
        below = float(r.height_at(c[:2])) - EXTRUDE_DEPTH - 1e-3
        up = np.array([-1], dtype=np.int32)
        d_up = mujoco.mj_ray(scene.model, data, np.array([c[0], c[1], below]),
                             np.array([0.0, 0.0, 1.0]), None, 1, -1, up)  # fmt: skip
        assert d_up > 0
    zmin = min(float(r.vertices[:, 2].min()) for r in regions)
    assert scene.floor_z == pytest.approx(zmin - FLOOR_DROP)


def test_gaps_are_real_gaps():
    sc = _scenario("gaps-littledog")
    regions = sc.region_objects()
    scene = build_scene(sc, _robot("littledog"))
    data = mujoco.MjData(scene.model)
    data.qpos[:3] = [100.0, 100.0, 10.0]
    mujoco.mj_forward(scene.model, data)
    xs = np.linspace(min(r.vertices[:, 0].min() for r in regions),
                     max(r.vertices[:, 0].max() for r in regions), 400)  # fmt: skip
    gap = next(x for x in xs if not any(r.contains_xy([x, sc.start.xy[1]]) for r in regions))
    dist, geom = _ray_down(scene, data, [gap, sc.start.xy[1]], 1.0)
    assert geom == scene.floor_geom
    assert 1.0 - dist == pytest.approx(scene.floor_z, abs=1e-6)


@pytest.mark.parametrize("robot_id", ["littledog", "hexapod", "go2"])
def test_robot_compiles_and_stands_for_two_seconds(robot_id):
    robot = _robot(robot_id)
    sc = _scenario(f"flat-{robot_id}")
    scene = build_scene(sc, robot)
    m = scene.model
    assert m.nu == sum(len(leg.joint_names) for leg in robot.legs)
    data = mujoco.MjData(m)
    data.qpos[:] = scene.start_qpos
    mujoco.mj_forward(m, data)
    feet0 = data.site_xpos[scene.foot_sites].copy()
    # the start pose puts every foot sphere on the ground
    np.testing.assert_allclose(feet0[:, 2], robot.foot_radius + 1e-3, atol=2e-3)
    ctrl = scene.start_qpos[scene.joint_qpos]
    foot_geoms = set(scene.foot_geoms)
    terrain = set(scene.region_geoms) | {scene.floor_geom}
    for _ in range(int(2.0 / m.opt.timestep)):
        data.ctrl[scene.actuators] = ctrl
        mujoco.mj_step(m, data)
        for c in data.contact[: data.ncon]:
            pair = {int(c.geom1), int(c.geom2)}
            robot_geoms = pair - terrain
            assert robot_geoms <= foot_geoms, "a non-foot geom touches the terrain"
    assert np.all(np.isfinite(data.qpos))
    assert data.qpos[2] > 0.85 * robot.nominal_height
    up = np.zeros(9)
    mujoco.mju_quat2Mat(up, data.qpos[3:7])
    assert up[8] > np.cos(np.radians(5.0)), "trunk tilted more than 5 degrees"
    feet = data.site_xpos[scene.foot_sites]
    assert np.abs(feet[:, :2] - feet0[:, :2]).max() < 0.01, "feet slid while standing"
    assert np.abs(data.qvel).max() < 0.05, "not at rest after 2 s"
