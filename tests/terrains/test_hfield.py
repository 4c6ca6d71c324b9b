"""sim.hfield (tested beside the terrain tests while tests/sim/ is being reworked): a heightmap
as a MuJoCo height field lands a dropped ball on the surface where the heightmap says (stairs:
each tread's height; rows are y; a NaN cell is a pit)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sim.hfield import HOLE_DEPTH, add_heightfield, hfield_data
from sim.model import ROBOT_CONAFFINITY, ROBOT_CONTYPE
from terrains import surfaces
from terrains.heightmap import HeightMap

RADIUS = 0.01  # [m] the ball, a foot's size


def rest_height(hm: HeightMap, xy, seconds: float = 0.6) -> float:
    """Where a ball dropped at ``xy`` comes to rest (its centre's z) [m]."""
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.001
    add_heightfield(spec, hm, 1.0)
    top = float(np.nanmax(hm.heights)) + 0.05
    body = spec.worldbody.add_body(name="ball", pos=[xy[0], xy[1], top])
    body.add_freejoint()
    g = body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[RADIUS, 0, 0], mass=0.1)
    g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
    return float(data.qpos[2])


def test_stairs():
    surf = surfaces.stairs(steps=2, rise=0.04, run=0.2, landing=0.3, width=0.4)
    hm = surf.heightmap
    for top in surf.tops:
        c = top.xy.mean(axis=0)
        assert rest_height(hm, c) == pytest.approx(top.plane[2] + RADIUS, abs=2e-3)


def test_tilted_plane_row_is_y():
    """z = 0.2 y: rows are y (a ball at y = 0.3 rests 6 cm up; at x it would not)."""
    res = 0.01
    X, Y = np.meshgrid(res * np.arange(60), res * np.arange(50))
    hm = HeightMap(0.0 * X + 0.2 * Y, res, (0.0, 0.0))
    z = rest_height(hm, (0.1, 0.3), seconds=0.2)
    assert z == pytest.approx(0.06 + RADIUS / np.cos(np.arctan(0.2)), abs=3e-3)


def test_nan_is_a_pit():
    H = np.zeros((40, 40))
    H[15:25, 15:25] = np.nan
    hm = HeightMap(H, 0.01)
    data, z_low, _ = hfield_data(hm)
    assert z_low == pytest.approx(-HOLE_DEPTH) and data[20, 20] == 0.0
    assert rest_height(hm, (0.2, 0.2)) < -0.3  # fell into the pit
    assert rest_height(hm, (0.05, 0.05)) == pytest.approx(RADIUS, abs=2e-3)


def test_scene_on_the_source_surface():
    """build_scene(..., surface=the heightmap): the robot stands on the height field (the
    region prisms are not built), its feet on the stairs' bottom landing."""
    from app.terrain import terrain_scenario
    from robots import load
    from sim.scene import build_scene
    from terrains.data import EXAMPLES, path

    ex = EXAMPLES["stairs_landing"]
    scenario, conv = terrain_scenario(
        path("stairs_landing"),
        robot="littledog",
        start=ex["start"],
        goal=ex["goal"],
        resolution=ex["resolution"],
        origin=ex["origin"],
    )
    robot = load("littledog")
    scene = build_scene(scenario, robot, surface=conv.heightmap)
    model = scene.model
    assert len(scene.region_geoms) == 1
    assert model.geom_type[scene.region_geoms[0]] == mujoco.mjtGeom.mjGEOM_HFIELD
    assert model.nmesh == 0  # no prism
    data = mujoco.MjData(model)
    data.qpos[:] = scene.start_qpos
    data.ctrl[scene.actuators] = scene.start_qpos[scene.joint_qpos]
    for _ in range(300):
        mujoco.mj_step(model, data)
    trunk_z = float(data.xpos[scene.trunk_body][2])
    assert trunk_z > 0.5 * robot.nominal_height  # standing, not fallen through
    feet_z = [float(data.site_xpos[s][2]) for s in scene.foot_sites]
    assert max(abs(z) for z in feet_z) < 0.02  # on the landing (z = 0, noise 1.5 mm)
