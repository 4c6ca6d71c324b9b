"""Terrain from a file in the studio, without a browser: upload bytes -> the scenario, bad
input -> a notice naming the field, grow a region at a click, the surface layer, downloads
(app/studio/terrain_file.py, app/studio/surface.py, app/terrain.py)."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from app.studio import Studio
from app.studio.surface import (
    DISPLAY_CELLS,
    SURFACE_DROP,
    TerrainOptions,
    display_mesh,
    parse_options,
    pick_surface,
    region_slope,
    slope_color,
)
from planner.errors import ScenarioError
from terrains import data
from terrains.heightmap import HeightMap
from terrains.region import ConvexRegion
from tests.app.studio_fixtures import FakeRunner
from tests.app.test_studio import Ev, FakeClient, free_port, nodes

STONES = data.EXAMPLES["stones_course"]


@pytest.fixture
def studio():
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    st = Studio(server, FakeRunner(), "flat-littledog")
    yield st
    st.close()
    server.stop()


def upload_stones(st: Studio, client=None) -> bool:
    st.gui_tf_resolution.value = STONES["resolution"]
    st.gui_tf_origin.value = "{},{}".format(*STONES["origin"])
    st.gui_tf_min_height.value = str(STONES["min_height"])
    return st.load_terrain_file(
        "stones_course.npy", data.path("stones_course").read_bytes(), client
    )


def stands(st: Studio, which: str) -> bool:
    import robots
    from planner.footsteps.structure import project_stance

    pose = st.scenario[which]
    robot = robots.load(st.scenario["robot"])
    try:
        project_stance(robot, st.region_objects(), pose["xy"], pose["yaw"], which)
    except ScenarioError:
        return False
    return True


def test_uploaded_heightmap_becomes_the_scenario_with_its_terrain_reference(studio):
    content = data.path("stones_course").read_bytes()
    assert upload_stones(studio)
    sc = studio.scenario
    assert sc["robot"] == "littledog"  # the scenario's robot before
    assert len(sc["regions"]) == 11  # the 3 x 3 stones and the two pads
    ref = sc["terrain"]
    assert ref["file"] == "stones_course.npy" and ref["kind"] == "heightmap"
    assert ref["sha256"] == hashlib.sha256(content).hexdigest()
    assert ref["resolution"] == 0.01 and ref["origin"] == pytest.approx([0.005, -0.45])
    # flat-littledog's start and goal are off the course: placed at its two ends, heading +x
    assert stands(studio, "start") and stands(studio, "goal")
    assert sc["start"]["xy"][0] < 0.3 and sc["goal"]["xy"][0] > 1.4
    assert studio.notices[-1][0] == "Terrain loaded"
    assert "start and goal placed at its ends" in studio.notices[-1][1]
    assert "next to the scenario file" in studio.notices[-1][1]
    # the grey surface under the regions (a layer), regions coloured by slope
    assert "/surface/mesh" in nodes(studio, "/surface")
    assert studio.slope_coloured() and not studio.gui_grow.disabled
    assert studio.gui_scenario.value == "terrain: stones_course.npy"
    assert "stones_course.npy" in studio.gui_tf_info.content
    h = studio.server.scene.get_handle_by_name("/terrain/region_0")
    assert h is not None
    want = slope_color(region_slope(sc["regions"][0]["vertices"]))
    assert tuple(int(c) for c in h.color) == want
    # a plan goes out with the reference (legstudio check finds the surface by it)
    studio.request_plan()
    assert studio.runner.payloads[-1]["terrain"]["file"] == "stones_course.npy"


def test_start_and_goal_are_kept_when_they_stand_on_the_new_terrain(studio):
    assert upload_stones(studio)
    s = json.loads(json.dumps(studio.scenario))
    s["start"] = {"xy": [0.2, 0.0], "yaw": 0.0}
    s["goal"] = {"xy": [1.5, 0.0], "yaw": 0.0}
    assert studio._set_scenario(s)
    assert upload_stones(studio)
    assert studio.scenario["start"]["xy"] == [0.2, 0.0]
    assert studio.scenario["goal"]["xy"] == [1.5, 0.0]
    assert "start and goal kept" in studio.notices[-1][1]
    # a goal that stands with a start that does not: both placed (one walk, on this terrain)
    s = json.loads(json.dumps(studio.scenario))
    s["start"] = {"xy": [5.0, 5.0], "yaw": 0.0}  # off the course
    s["goal"] = {"xy": [0.25, 0.0], "yaw": 0.0}  # on the start pad
    studio.load_document(s)
    assert not stands(studio, "start") and stands(studio, "goal")
    assert upload_stones(studio)
    assert studio.scenario["start"]["xy"][0] < 0.3 and studio.scenario["goal"]["xy"][0] > 1.4


def test_a_mesh_upload_is_rasterised_at_the_cell_size(studio):
    import trimesh

    stl = trimesh.creation.box(extents=(1.0, 0.6, 0.1)).export(file_type="stl")
    studio.gui_tf_origin.value = ""  # a mesh: its corner
    assert studio.load_terrain_file("box.stl", stl)
    sc = studio.scenario
    assert sc["terrain"]["kind"] == "mesh" and sc["terrain"]["file"] == "box.stl"
    assert len(sc["regions"]) == 1
    assert np.asarray(sc["regions"][0]["vertices"])[:, 2] == pytest.approx(0.05, abs=1e-3)
    assert stands(studio, "start") and stands(studio, "goal")


@pytest.mark.parametrize(
    "name, content, entries, field",
    [
        ("scan.npy", b"not an array", {}, "file"),
        ("notes.txt", b"1 2 3", {}, "file"),
        ("stones.npy", None, {"gui_tf_origin": "0.005;-0.45"}, "origin"),
        ("stones.npy", None, {"gui_tf_origin": "a,b"}, "origin"),
        ("stones.npy", None, {"gui_tf_min_height": "low"}, "min_height"),
        ("stones.npy", None, {"gui_tf_resolution": 20.0}, "resolution"),
        ("steep.npy", "steep", {}, "surface"),
    ],
)
def test_bad_input_is_a_notice_naming_the_field_and_nothing_changes(
    studio, tmp_path, name, content, entries, field
):
    if content is None:
        content = data.path("stones_course").read_bytes()
    elif content == "steep":  # a 45° plane: nothing steppable
        X, _ = np.meshgrid(np.arange(60), np.arange(60))
        f = tmp_path / "steep.npy"
        np.save(f, 0.01 * X.astype(float))
        content = f.read_bytes()
    for attr, value in entries.items():
        getattr(studio, attr).value = value
    before = json.dumps(studio.scenario)
    client = FakeClient()
    assert not studio.load_terrain_file(name, content, client)
    title, body = studio.notices[-1]
    assert title == "Terrain refused" and body.startswith(f"{field}: "), body
    assert "Traceback" not in body and client.notes[-1].startswith("Terrain refused")
    assert json.dumps(studio.scenario) == before
    assert studio.surface is None and not nodes(studio, "/surface")


def test_grow_at_a_point_adds_a_region_holding_it_and_refuses_overlaps(studio):
    assert upload_stones(studio)
    regions = studio.region_objects()
    stone = max(range(len(regions)), key=lambda i: regions[i].centroid[1])  # a top-row stone
    seed = regions[stone].centroid[:2]
    n = len(regions)
    # over an existing region: refused, naming it
    assert not studio.grow_at(seed)
    assert studio.notices[-1][0] == "Grow refused"
    assert f"overlaps region {stone}" in studio.notices[-1][1]
    assert len(studio.scenario["regions"]) == n
    # the stone's region deleted as a drawn one is (select, Delete), then grown back
    studio._select(stone)
    studio._on_delete(Ev(FakeClient()))
    assert len(studio.scenario["regions"]) == n - 1
    assert studio.grow_at(seed)
    grown = studio.region_objects()[-1]
    assert len(studio.scenario["regions"]) == n
    assert grown.contains_xy(seed)
    assert grown.area_xy == pytest.approx(regions[stone].area_xy, rel=0.1)
    assert f"/terrain/region_{n - 1}" in nodes(studio, "/terrain/region_")
    # off the steppable surface (the floor under the course, below min_height): field seed
    assert not studio.grow_at((0.9, 0.42))
    assert studio.notices[-1][1].startswith("seed: ")
    # the grown region is edited and deleted like any other
    studio._select(n - 1)
    assert not studio.gui_delete.disabled
    studio._on_delete(Ev(FakeClient()))
    assert len(studio.scenario["regions"]) == n - 1


def test_grow_mode_takes_clicks_on_the_surface(studio):
    assert upload_stones(studio)
    regions = studio.region_objects()
    studio._select(0)
    studio._on_delete(Ev(FakeClient()))
    seed = regions[0].centroid
    studio.start_growing()
    assert studio.growing and studio.gui_draw.disabled and not studio.gui_grow_stop.disabled
    studio._on_region_click(Ev(FakeClient()), 1)  # a region clicked: grow mode does not select
    assert studio.selected is None

    class Click:
        client = FakeClient()
        ray_origin = (float(seed[0]) - 0.3, float(seed[1]), 1.0)
        ray_direction = tuple(np.array([0.3, 0.0, -1.0]) / math.hypot(0.3, 1.0))

    studio._on_grow_click(Click())
    assert studio.notices[-1][0] == "Region grown", studio.notices[-1]
    assert studio.region_objects()[-1].contains_xy(seed[:2])
    studio.stop_growing()
    assert not studio.growing and not studio.gui_draw.disabled


def test_downloads_keep_the_reference_and_say_where_the_file_goes(studio):
    assert upload_stones(studio)
    client = FakeClient()
    studio._on_download_scenario(Ev(client))
    doc = json.loads(client.files[f"{studio.scenario['name']}.json"])
    assert doc["terrain"]["file"] == "stones_course.npy"
    assert "stones_course.npy must sit next to" in client.notes[-1]
    studio._on_download_terrain_file(Ev(client))
    assert client.files["stones_course.npy"] == data.path("stones_course").read_bytes()


def test_the_surface_is_a_layer_and_a_builtin_drops_it(studio):
    from terrains import scenarios as builtin

    assert upload_stones(studio)
    studio.set_layer("source surface", False)
    h = studio.server.scene.get_handle_by_name("/surface")
    assert h is not None and not h.visible
    studio.set_layer("source surface", True)
    assert h.visible
    studio.start_growing()
    studio.load_document(builtin.load("flat-littledog"))
    assert studio.surface is None and not nodes(studio, "/surface")
    assert not studio.growing and studio.gui_grow.disabled and studio.gui_dl_terrain.disabled
    assert not studio.slope_coloured()
    assert not studio.grow_at((0.5, 0.0))


def test_legend_names_the_slope_scale_over_a_terrain_file():
    from app.studio.view import legend_markdown

    assert "slope" not in legend_markdown(["LF"]) and "μ" in legend_markdown(["LF"])
    text = legend_markdown(["LF"], by_slope=True)
    assert "regions coloured by slope" in text and "30°" in text and "surface" in text


def test_slope_colours_run_from_blue_flat_to_amber_steep():
    flat, steep = slope_color(0.0), slope_color(math.radians(30))
    assert flat[2] > flat[0] and steep[0] > steep[2]  # blue, then amber
    assert slope_color(math.radians(60)) == steep  # clipped at the top
    tilted = [[0, 0, 0], [1, 0, 0.1], [1, 1, 0.1], [0, 1, 0]]
    assert region_slope(tilted) == pytest.approx(math.atan(0.1))


def test_options_parse_or_name_the_entry():
    o = parse_options(0.02, " 0.5, -1 ", 0.002, "-0.1")
    assert o == TerrainOptions(0.02, (0.5, -1.0), 0.002, -0.1)
    assert parse_options(0.01, "", 0.001, "").origin is None
    for args, field in [
        ((0.01, "1", 0.001, ""), "origin"),
        ((0.01, "1,nan", 0.001, ""), "origin"),
        ((0.01, "", 0.001, "x"), "min_height"),
        ((0.0, "", 0.001, ""), "resolution"),
        ((0.01, "", -1.0, ""), "z_scale"),
    ]:
        with pytest.raises(ScenarioError) as e:
            parse_options(*args)
        assert e.value.field == field


def test_a_click_ray_meets_the_drawn_surface_and_large_maps_are_thinned():
    H = np.full((40, 50), 0.2)
    hm = HeightMap(H, 0.01, (0.0, 0.0))
    mesh = display_mesh(hm)
    hit = pick_surface(mesh, (0.25, 0.2, 1.0), (0.0, 0.0, -1.0))
    assert hit is not None and hit == pytest.approx([0.25, 0.2, 0.2])
    assert pick_surface(mesh, (5.0, 5.0, 1.0), (0.0, 0.0, -1.0)) is None
    big = display_mesh(HeightMap(np.zeros((1000, 1000)), 0.01))
    assert len(big.vertices) <= DISPLAY_CELLS
    assert SURFACE_DROP > 0


def test_default_poses_stand_at_the_two_ends_of_the_regions():
    import robots
    from app.terrain import POSE_MARGIN, default_poses

    robot = robots.load("littledog")
    pad = [[0, -0.3, 0], [0.6, -0.3, 0], [0.6, 0.3, 0], [0, 0.3, 0]]
    far = [[1.4, -0.3, 0], [2.0, -0.3, 0], [2.0, 0.3, 0], [1.4, 0.3, 0]]
    regions = [ConvexRegion.from_vertices(v, 1.0) for v in (pad, far)]
    start, goal = default_poses(robot, regions, (0.0, -0.3, 2.0, 0.3))
    for pose in (start, goal):
        feet = robot.nominal_stance_W(pose[:2], pose[2])[:, :2]
        assert all(
            any(np.all(r.A_xy @ f <= r.b_xy - POSE_MARGIN + 1e-9) for r in regions) for f in feet
        )
    assert start[0] < 0.4 and goal[0] > 1.6 and start[2] == goal[2] == 0.0
    with pytest.raises(ScenarioError) as e:
        default_poses(robot, [ConvexRegion.from_vertices(np.array(pad) * 0.1, 1.0)], (0, 0, 1, 1))
    assert e.value.field == "start"


def test_segment_again_takes_the_robot_now(studio):
    import copy

    def area() -> float:
        return sum(r.area_xy for r in studio.region_objects())

    assert upload_stones(studio)
    assert not studio.gui_resegment.disabled
    s = copy.deepcopy(studio.scenario)
    s["robot"] = "go2"
    before = area()
    assert studio._set_scenario(s)  # the regions stay inset by LittleDog's 1 cm feet
    assert area() == before
    studio._on_resegment(Ev(FakeClient()))
    assert studio.notices[-1][0] == "Terrain loaded", studio.notices[-1]
    assert studio.scenario["robot"] == "go2" and studio.surface is not None
    assert studio.surface.robot == "go2"
    assert area() < 0.9 * before  # inset by go2's 2.3 cm feet
    assert stands(studio, "start") and stands(studio, "goal")


def test_a_16_bit_png_takes_its_height_per_count(studio):
    import io

    from PIL import Image

    H = np.load(data.path("stairs_landing"))
    counts = np.round((H - np.nanmin(H)) / 0.0005).astype(np.uint16)  # 0.5 mm per count
    buf = io.BytesIO()
    Image.fromarray(counts).save(buf, format="PNG")
    studio.gui_tf_origin.value = "0.005,-0.345"
    studio.gui_tf_z_scale.value = 0.0005
    assert studio.load_terrain_file("stairs.png", buf.getvalue())
    ref = studio.scenario["terrain"]
    assert ref["kind"] == "heightmap" and ref["z_scale"] == 0.0005
    assert len(studio.scenario["regions"]) == 5  # the landing, 3 treads, the top
    top = max(np.asarray(r["vertices"])[:, 2].max() for r in studio.scenario["regions"])
    assert top == pytest.approx(0.12, abs=0.005)  # 4 rises of 3 cm


def test_a_scenario_that_refers_to_the_same_bytes_keeps_the_surface(studio):
    assert upload_stones(studio)
    doc = json.loads(json.dumps(studio.scenario))
    assert studio.load_document(doc)  # e.g. the downloaded scenario uploaded again
    assert studio.surface is not None and nodes(studio, "/surface/mesh")
    other = dict(doc, terrain=dict(doc["terrain"], sha256="0" * 64))  # another file's
    assert studio.load_document(other)
    assert studio.surface is None and not nodes(studio, "/surface")
