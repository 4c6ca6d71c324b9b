"""The studio's state machine on a live viser server, without a browser (fake job runner)."""

from __future__ import annotations

import json
import socket
import threading
import time

import numpy as np
import pytest

from app.studio import Studio, _with_cursor
from tests.app.studio_fixtures import FakeRunner, hand_plan


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(cond, timeout=20.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.02)
    return False


@pytest.fixture
def studio():
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    runner = FakeRunner()
    st = Studio(server, runner, "flat-littledog")
    yield st
    if runner.gate is not None:  # a held job of a failed test
        runner.gate.set()
    st.close()
    server.stop()


def nodes(st: Studio, prefix: str) -> list[str]:
    return [n for n in st.server.scene._handle_from_node_name if n.startswith(prefix)]


def test_loads_the_scenario_with_one_node_per_region_and_the_robot(studio):
    assert len(nodes(studio, "/terrain/region_")) == len(studio.scenario["regions"])
    assert nodes(studio, "/robot/")  # the URDF links
    assert nodes(studio, "/start") and nodes(studio, "/goal")


def test_plan_draws_footholds_com_and_moves_the_robot(studio):
    job = studio.request_plan()
    assert job is not None
    assert wait_for(lambda: studio.scene_version > 0)
    for leg in ("LF", "RF", "LH", "RH"):
        assert f"/plan/footholds/{leg}" in nodes(studio, "/plan/footholds/")
    assert "/plan/com" in nodes(studio, "/plan/com")
    assert "optimal" in studio.gui_status.content
    robot = studio.server.scene.get_handle_by_name("/robot")
    p0 = np.array(robot.position)
    studio.set_time(studio.timeline.duration)
    p1 = np.array(robot.position)
    assert p1[0] - p0[0] > 0.05  # walked forward
    assert studio.gui_time.value == pytest.approx(round(studio.timeline.duration, 2))


def test_second_plan_while_one_runs_is_refused_and_the_first_lands(studio):
    studio.runner.gate = threading.Event()
    first = studio.request_plan()
    assert first is not None
    assert wait_for(lambda: studio.gui_progress.value == pytest.approx(30.0))  # runner's report
    assert studio.request_plan() is None
    assert "already running" in studio.notices[-1][0]
    assert studio.request_check() is None  # no plan yet, and a job runs
    assert len(studio.runner.jobs) == 1
    studio.runner.gate.set()
    assert wait_for(lambda: studio.scene_version > 0)
    assert studio.job_id is None
    assert studio.request_plan() is not None  # free again


def test_cancel_leaves_the_scene_consistent(studio):
    studio.runner.gate = threading.Event()
    studio.request_plan()
    studio._on_cancel(None)
    assert wait_for(lambda: studio.job_id is None)
    assert "cancelled" in studio.gui_status.content
    assert studio.plan is None and not nodes(studio, "/plan/")
    studio.runner.gate.set()


def test_drawn_region_is_added_and_used_by_the_next_plan(studio):
    n = len(studio.scenario["regions"])
    studio.start_drawing()
    for p in [(1.0, 1.0, 0.0), (1.3, 1.0, 0.0), (1.3, 1.3, 0.0), (1.0, 1.3, 0.0)]:
        studio.add_draw_vertex(p)
    assert studio.finish_drawing()
    assert len(studio.scenario["regions"]) == n + 1
    assert f"/terrain/region_{n}" in nodes(studio, "/terrain/region_")
    studio.request_plan()
    assert len(studio.runner.payloads[-1]["regions"]) == n + 1


def test_invalid_region_is_refused_with_a_notification(studio):
    before = [r["vertices"] for r in studio.scenario["regions"]]
    studio.start_drawing()
    for p in [(1.0, 1.0, 0.0), (1.3, 1.0, 0.0), (1.05, 1.05, 0.0), (1.0, 1.3, 0.0)]:
        studio.add_draw_vertex(p)
    assert not studio.finish_drawing()
    assert studio.notices[-1][0] == "Region refused" and "convex" in studio.notices[-1][1]
    assert [r["vertices"] for r in studio.scenario["regions"]] == before
    assert not nodes(studio, "/drawing")


def test_bad_scenario_upload_names_the_field(studio):
    doc = dict(studio.scenario, friction=-1.0)
    assert not studio._set_scenario(doc, what="upload")
    title, body = studio.notices[-1]
    assert title == "Scenario upload refused" and body.startswith("friction")
    assert studio.scenario["friction"] > 0


def test_region_height_edit_marks_the_plan_stale(studio):
    studio.show_plan(hand_plan("flat-littledog"))
    assert "press Plan" not in studio.gui_status.content
    verts = studio.scenario["regions"][0]["vertices"]
    moved = [[x, y, z + 0.01] for x, y, z in verts]
    assert studio._edit_region(0, moved, None)
    assert studio.scenario["regions"][0]["vertices"][0][2] == pytest.approx(verts[0][2] + 0.01)
    assert "press Plan" in studio.gui_status.content


def test_infeasible_plan_is_a_notification_saying_what_to_change(studio):
    bad = dict(
        hand_plan("flat-littledog"),
        status="infeasible",
        message="footsteps: goal not reachable in 4 steps",
        footsteps=[],
        motion=None,
        zmp=None,
    )
    studio.show_plan(bad)
    title, body = studio.notices[-1]
    assert title == "Plan infeasible" and "Max footsteps" in body
    assert studio.plan is None


def test_replay_file_is_standalone_html_with_the_scene(studio):
    studio.show_plan(hand_plan("flat-littledog"))
    html = studio.replay_html(fps=5.0)
    assert "window.__VISER_EMBED_DATA__" in html
    assert len(html) > 100_000


def test_plot_cursor_is_a_vertical_line_at_the_current_time():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    y = np.array([1.0, 2.0, 3.0, 4.0])
    x, (yy, cur) = _with_cursor(t, [y], 0.15)
    assert list(x) == [0.0, 0.1, 0.15, 0.15, 0.15, 0.2, 0.3]
    assert list(yy) == pytest.approx([1.0, 2.0, 2.5, 2.5, 2.5, 3.0, 4.0])
    assert list(cur) == [0, 0, 0, 1, 0, 0, 0]


class FakeClient:
    """Stands in for a viser ClientHandle: records downloads and notifications."""

    def __init__(self):
        self.files: dict[str, bytes] = {}
        self.notes: list[str] = []

    def send_file_download(self, name, content, *a, **k):
        self.files[name] = content

    def add_notification(self, title, body, **k):
        self.notes.append(f"{title}: {body}")


class Ev:
    def __init__(self, client=None, target=None, phase="end"):
        self.client, self.target, self.phase = client, target, phase


class Gizmo:
    def __init__(self, position, wxyz=(1.0, 0.0, 0.0, 0.0)):
        self.position, self.wxyz = position, wxyz


def test_upload_and_downloads_round_trip(studio):
    import json

    from viser._gui_handles import UploadedFile

    client = FakeClient()
    doc = hand_plan("flat-hexapod")["scenario"]
    studio.gui_upload._impl.value = UploadedFile(name="mine.json", content=json.dumps(doc).encode())
    studio._on_upload(Ev(client))
    assert studio.scenario["robot"] == "hexapod"
    studio.gui_upload._impl.value = UploadedFile(name="bad.json", content=b"{not json")
    studio._on_upload(Ev(client))
    assert "not JSON" in client.notes[-1] and studio.scenario["robot"] == "hexapod"
    studio._on_download_scenario(Ev(client))
    assert json.loads(client.files["flat-hexapod.json"])["robot"] == "hexapod"
    studio._on_download_plan(Ev(client))
    assert "No plan" in client.notes[-1]
    studio.show_plan(hand_plan("flat-hexapod"))
    studio._on_download_plan(Ev(client))
    plan = json.loads(client.files["flat-hexapod.plan.json"])
    assert plan["format"] == "legstudio.plan/1" and len(plan["legs"]) == 6
    assert len(nodes(studio, "/plan/footholds/")) == 6


def test_vertex_drag_keeps_convexity_or_is_refused(studio):
    studio._select(0)
    v = studio.scenario["regions"][0]["vertices"]
    c = np.mean(v, axis=0)
    out = np.asarray(v[0][:2]) + 0.1 * (np.asarray(v[0][:2]) - c[:2])  # push a corner outwards
    studio._on_move_vertex(Ev(target=Gizmo((out[0], out[1], 0.0))), 0, 0)
    assert studio.scenario["regions"][0]["vertices"][0][:2] == pytest.approx(list(out), abs=1e-6)
    before = studio.scenario["regions"][0]["vertices"]
    studio._on_move_vertex(Ev(target=Gizmo((c[0], c[1], 0.0))), 0, 0)  # corner to the centre
    assert studio.notices[-1][0] == "Vertex move refused"
    assert studio.scenario["regions"][0]["vertices"] == before


def test_region_drag_and_goal_gizmo_edit_the_scenario(studio):
    from robots.frames import yaw_quat_wxyz

    studio._select(0)
    v = np.asarray(studio.scenario["regions"][0]["vertices"])
    c = v.mean(axis=0)
    studio._on_move_region(Ev(target=Gizmo(tuple(c + [0.1, 0.0, 0.01 + 0.02]))), 0, c)
    np.testing.assert_allclose(
        np.asarray(studio.scenario["regions"][0]["vertices"]), v + [0.1, 0.0, 0.02], atol=1e-6
    )
    studio._on_start_goal(Ev(target=Gizmo((0.4, 0.1, 0.0), yaw_quat_wxyz(0.5))), "goal")
    assert studio.scenario["goal"] == {"xy": [0.4, 0.1], "yaw": 0.5}
    studio._on_start_goal(Ev(target=Gizmo((0.4, 0.1, 0.0)), phase="update"), "goal")  # mid-drag
    assert studio.revision == 2  # only the two released edits


def test_layer_toggle_hides_its_nodes(studio):
    # the server-wide default (new browsers, the replay); a browser's own toggle is its
    # ClientView's (tests/browser: two browsers keep their own layers)
    studio.show_plan(hand_plan("flat-littledog"))
    studio.set_layer("footholds", False)
    assert not studio.server.scene.get_handle_by_name("/plan/footholds").visible  # the group
    assert nodes(studio, "/plan/footholds/")
    assert studio.server.scene.get_handle_by_name("/plan/com").visible
    studio.show_plan(hand_plan("flat-littledog", step=0.05))  # a redraw keeps the choice
    assert not studio.server.scene.get_handle_by_name("/plan/footholds").visible


@pytest.mark.parametrize("robot_id", ["littledog", "hexapod", "go2"])
def test_each_robot_model_is_shown_standing_at_the_start(robot_id):
    import viser

    import robots
    from robots.frames import rot_z

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        st = Studio(server, FakeRunner(), f"flat-{robot_id}")
        assert not [n for n in st.notices if n[0] == "Robot model not shown"]
        assert len(nodes(st, "/robot/")) > 2 * len(robots.load(robot_id).legs)
        r = robots.load(robot_id)
        start = st.scenario["start"]
        feet = r.nominal_stance_W(start["xy"], start["yaw"])
        base = np.array([*start["xy"], r.nominal_height])
        _, worst = st._ik.solve((feet - base) @ rot_z(start["yaw"]))
        assert worst < 2e-3
        assert st.gui_pose_note.content == ""
        st.close()
    finally:
        server.stop()


def test_mujoco_check_shows_the_verdict_and_the_simulated_robot(studio):
    assert studio.request_check() is None and studio.notices[-1][0] == "No plan"
    studio.show_plan(hand_plan("flat-littledog"))
    handled = studio.jobs_handled
    assert studio.request_check() is not None
    assert wait_for(lambda: studio.jobs_handled > handled)
    assert studio.notices[-1][0] == "MuJoCo check passed"
    assert "MuJoCo check **passed**" in studio.gui_status.content
    assert len(nodes(studio, "/sim/")) > 4
    sim = studio.server.scene.get_handle_by_name("/sim")
    studio.set_time(studio.timeline.duration)
    x_end = sim.position[0]
    studio.set_time(0.0)
    assert x_end - sim.position[0] > 0.05  # the recorded trunk walks with the playback
    studio.show_plan(hand_plan("flat-littledog", step=0.05))  # a new plan drops the old check
    assert studio.check is None and not nodes(studio, "/sim")


def test_robot_change_takes_the_new_robots_default_swing(studio):
    from types import SimpleNamespace
    from unittest.mock import MagicMock

    import robots

    assert studio.scenario["motion"]["swing_duration"] == robots.load("littledog").swing_duration
    studio.gui_robot.value = "go2"
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.scenario["robot"] == "go2"
    assert studio.scenario["motion"]["swing_duration"] == robots.load("go2").swing_duration
    assert float(studio.gui_swing.value) == robots.load("go2").swing_duration
    # a swing the user chose is kept across a robot change
    studio.gui_swing.value = 0.55
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    studio.gui_robot.value = "hexapod"
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.scenario["motion"]["swing_duration"] == 0.55


def test_the_route_is_drawn_where_it_leaves_the_straight_line(studio):
    """A plan whose stage 1 followed way points (stats.route, not straight) draws its route
    as the "route" layer, one marker per way point; a straight route draws nothing."""
    plan = hand_plan("flat-littledog")
    path = [[0.0, 0.0, 0.0], [0.3, 0.2, 0.0], [0.5, 0.1, 0.0], [0.6, 0.0, 0.0]]
    plan["stats"] = {**plan.get("stats", {}), "route": {"path": path, "straight": False}}
    studio.show_plan(plan)
    assert "/plan/route/path" in nodes(studio, "/plan/route")
    assert len(nodes(studio, "/plan/route/waypoint_")) == 2
    plan["stats"]["route"]["straight"] = True
    studio.show_plan(plan)
    assert not nodes(studio, "/plan/route/path")
    studio.set_layer("route", False)  # a layer like the others
    assert studio.layers["route"] is False


def test_automatic_horizon_box(studio):
    """'Automatic horizon' writes max_footsteps null (the planner sizes the horizon from the
    route) and greys the slider out, which then shows the horizon the last plan used (in its
    label where it is beyond the slider's end); unticked, the slider's value is the horizon
    again."""
    from types import SimpleNamespace
    from unittest.mock import MagicMock

    assert studio.scenario["max_footsteps"] is None  # the built-ins are automatic
    assert studio.gui_auto_horizon.value and studio.gui_horizon.disabled
    plan = hand_plan(studio.scenario)
    plan["stats"]["max_footsteps"] = 36
    studio.show_plan(plan)
    assert studio.gui_horizon.value == 36 and studio.gui_horizon.disabled
    assert studio.gui_horizon.label == "Max footsteps"
    plan["stats"]["max_footsteps"] = 342  # gaps-hexapod's: beyond the slider's 240
    studio.show_plan(plan)
    assert studio.gui_horizon.value == 240 and studio.gui_horizon.label == "Max footsteps (342)"
    studio.gui_auto_horizon.value = False
    studio.gui_horizon.value = 40
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.scenario["max_footsteps"] == 40 and not studio.gui_horizon.disabled
    assert studio.gui_horizon.label == "Max footsteps"
    studio.gui_auto_horizon.value = True
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.scenario["max_footsteps"] is None and studio.gui_horizon.disabled


def test_automatic_time_limit_box(studio):
    """'Automatic time limit' writes solver.time_limit_s null (the planner sizes stage 1's
    budget from the walk) and greys the number out; unticked, the number is the limit."""
    from types import SimpleNamespace
    from unittest.mock import MagicMock

    assert studio.scenario["solver"]["time_limit_s"] is not None  # the built-in sets its own
    assert not studio.gui_auto_time.value and not studio.gui_time_limit.disabled
    studio.gui_auto_time.value = True
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.scenario["solver"]["time_limit_s"] is None and studio.gui_time_limit.disabled
    studio.gui_auto_time.value = False
    studio.gui_time_limit.value = 45.0
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.scenario["solver"]["time_limit_s"] == 45.0
    assert not studio.gui_time_limit.disabled


def test_drawn_robot_takes_the_checks_reference_pose(studio):
    studio.show_plan(hand_plan("flat-littledog"))
    assert wait_for(lambda: studio._poses is not None)
    t = 0.5 * studio.timeline.duration
    studio.set_time(t)
    base, wxyz, _ = studio._poses.at(t)
    node = studio.server.scene.get_handle_by_name("/robot")
    np.testing.assert_allclose(node.position, base, atol=1e-9)
    np.testing.assert_allclose(node.wxyz, wxyz, atol=1e-9)


def edit_nodes(st: Studio) -> list[str]:
    return nodes(st, "/edit")


def test_switching_scenario_leaves_no_selection_drawing_or_plan(studio):
    from terrains import scenarios as builtin

    studio.load_document(builtin.load("stepping_stones-littledog"))
    studio._select(2)
    studio.show_plan(hand_plan(studio.scenario))
    assert "region **2**" in studio.gui_sel.content and not studio.gui_delete.disabled
    assert edit_nodes(studio)
    studio.load_document(builtin.load("flat-littledog"))
    assert studio.selected is None and studio.gui_sel.content == "none"
    assert studio.gui_delete.disabled and studio.gui_height.disabled
    assert studio.gui_height.value == 0.0 and studio.gui_tilt_x.value == 0.0
    assert not edit_nodes(studio) and studio._vertex_gizmos == []
    assert studio.plan is None and not nodes(studio, "/plan")
    assert len(nodes(studio, "/terrain/region_")) == 1
    assert studio.gui_scenario.value == "flat-littledog"
    # a region 0 selected (an index the new scenario has too) does not survive either
    studio._select(0)
    studio.start_drawing()
    studio.add_draw_vertex((0.1, 0.1, 0.0))
    studio.load_document(builtin.load("gaps-littledog"))
    assert studio.selected is None and not edit_nodes(studio)
    assert studio.drawing is None and not nodes(studio, "/drawing")
    assert not studio.gui_draw.disabled and studio.gui_finish.disabled
    assert len(nodes(studio, "/terrain/region_")) == 5


def test_upload_clears_the_selection_and_the_dropdown_names_the_file(studio):
    import json

    from viser._gui_handles import UploadedFile

    studio._select(0)
    doc = hand_plan("gaps-hexapod")["scenario"]
    studio.gui_upload._impl.value = UploadedFile(name="mine.json", content=json.dumps(doc).encode())
    studio._on_upload(Ev(FakeClient()))
    assert studio.scenario["robot"] == "hexapod"
    assert studio.selected is None and not edit_nodes(studio) and studio.gui_delete.disabled
    assert studio.gui_scenario.value == "uploaded: mine.json"
    assert studio.gui_scenario.options[0] == "uploaded: mine.json"
    # picking a built-in drops the upload's entry
    studio.gui_scenario.value = "flat-go2"
    studio._on_pick_scenario(Ev(FakeClient()))
    assert studio.scenario["robot"] == "go2" and studio.gui_scenario.value == "flat-go2"
    assert "uploaded: mine.json" not in studio.gui_scenario.options


def test_status_shows_the_goal_error_and_the_message():
    from app.studio import goal_note, plan_status

    plan = hand_plan("flat-littledog")
    plan["status"], plan["message"] = "feasible", "final stance 0.09 m from the goal"
    plan["stats"]["goal_error_m"] = 0.0912
    n = sum(1 for f in plan["footsteps"] if f["phase"] > 0)
    text = plan_status(plan, 12.0)
    head, msg = text.split("  \n")[:2]
    assert head == f"**feasible**, {n} steps in 12.0 s — final stance 9 cm from the goal"
    assert msg == "*final stance 0.09 m from the goal*"
    assert goal_note(0.004) == "final stance 4 mm from the goal" and goal_note(None) == ""
    assert "from the goal" in plan_status(plan, 12.0, interim=True).split("  \n")[0]


def test_status_panel_shows_the_goal_error_of_the_shown_plan(studio):
    plan = hand_plan("flat-littledog")
    plan["stats"]["goal_error_m"] = 0.09
    studio.show_plan(plan)
    first = studio.gui_status.content.split("  \n")[0]
    assert "final stance 9 cm from the goal" in first
    assert "*hand-built test plan*" in studio.gui_status.content


def test_panel_follows_the_plan_slider_progress_and_play_button(studio):
    import viser

    studio.show_plan(hand_plan("flat-littledog", cycles=3))
    long = studio.timeline.duration
    assert studio.gui_time.max == pytest.approx(round(long, 2)) and not studio.gui_time.disabled
    studio.show_plan(hand_plan("flat-littledog", cycles=1))
    assert studio.gui_time.max == pytest.approx(round(studio.timeline.duration, 2))
    assert studio.gui_time.max < long - 0.5
    studio._on_play(Ev())
    assert (studio.gui_play.label, studio.gui_play.icon) == ("Pause", viser.Icon.PLAYER_PAUSE)
    studio._on_play(Ev())
    assert (studio.gui_play.label, studio.gui_play.icon) == ("Play", viser.Icon.PLAYER_PLAY)
    studio._on_play(Ev())
    studio.show_plan(hand_plan("flat-littledog"))  # a new plan arrives paused, and says so
    assert not studio.playing
    assert (studio.gui_play.label, studio.gui_play.icon) == ("Play", viser.Icon.PLAYER_PLAY)
    studio.gui_progress.value = 100.0  # as a finished job leaves it
    studio._on_play(Ev())
    studio.load_document(hand_plan("flat-go2")["scenario"])
    assert studio.gui_status.content.startswith("No plan yet")
    assert studio.gui_progress.value == 0.0
    assert studio.gui_time.disabled and studio.gui_time.value == 0.0
    assert (studio.gui_play.label, studio.gui_play.icon) == ("Play", viser.Icon.PLAYER_PLAY)


def test_downloads_save_at_once_and_the_replay_hides_the_gizmos(studio):
    calls = []

    class Client(FakeClient):
        def send_file_download(self, name, content, *a, **k):
            calls.append((name, k.get("save_immediately", a[1] if len(a) > 1 else False)))

    studio.show_plan(hand_plan("flat-littledog"))
    studio._select(0)
    for f in (studio._on_download_scenario, studio._on_download_plan, studio._on_download_replay):
        f(Ev(Client()))
    assert [c[1] for c in calls] == [True, True, True]
    # the gizmos are back for the live clients after the replay is made
    for name in ("/start", "/goal"):
        assert studio.server.scene.get_handle_by_name(name).visible
    assert all(g.visible for g in studio._vertex_gizmos)


def test_studio_opens_a_scenario_file_and_names_it_in_the_dropdown(tmp_path):
    """``legstudio studio --scenario FILE`` (a sweep's failed case): the file's scenario is
    loaded and the dropdown names it; a bad file is refused with the field, before serving."""
    from app.studio import run_studio
    from planner.errors import ScenarioError
    from terrains import scenarios

    doc = scenarios.load("flat-littledog")
    doc["name"] = "case-0007"
    doc["goal"]["xy"] = [0.3, 0.0]
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps(doc))
    started = run_studio(port=free_port(), api_port=None, scenario=str(path), block=False,
                         runner=FakeRunner())  # fmt: skip
    assert started is not None
    server, st, _ = started
    try:
        assert st.scenario["name"] == "case-0007"
        assert st.scenario["goal"]["xy"] == [0.3, 0.0]
        assert st.gui_scenario.value == "file: scenario.json"
        assert st.gui_scenario.options[0] == "file: scenario.json"
    finally:
        st.close()
        server.stop()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(dict(doc, friction=-1.0)))
    with pytest.raises(ScenarioError, match="friction"):
        run_studio(port=free_port(), api_port=None, scenario=str(bad), block=False,
                   runner=FakeRunner())  # fmt: skip


def test_legend_names_every_line_colour_and_the_mu_scale():
    from app import studio_scene as geo
    from app.studio import layers
    from app.studio.view import MU_TICKS, legend_markdown

    text = legend_markdown(["LF", "RF", "LH", "RH"])
    for rgb in (layers.COM_COLOR, layers.ZMP_COM_COLOR, layers.ZMP_COLOR, layers.SIM_COLOR):
        assert "rgb({},{},{})".format(*rgb) in text
    for i, leg in enumerate(["LF", "RF", "LH", "RH"]):
        assert "rgb({},{},{})".format(*geo.leg_color(i)) in text and leg in text
    for mu in MU_TICKS:
        assert "rgb({},{},{})".format(*geo.mu_color(mu)) in text
    assert "CoM path" in text and "ZMP" in text and "MuJoCo" in text


class FakeNode:
    def __init__(self, name, visible):
        self.name, self.visible, self.removed = name, visible, False

    def remove(self):
        self.removed = True


class FakeScene:
    """A client's own scene (client.scene): records the frames it is given under /plan; the
    rest (its robot, gizmos) goes to ``scene``."""

    def __init__(self, scene):
        self.frames: list[FakeNode] = []
        self._scene = scene

    def add_frame(self, name, show_axes=True, visible=True):
        if not name.startswith("/plan"):
            return self._scene.add_frame(name, show_axes=show_axes, visible=visible)
        self.frames.append(FakeNode(name, visible))
        return self.frames[-1]

    def __getattr__(self, name):
        return getattr(self._scene, name)


class FakeCamera:
    def __init__(self):
        self.position, self.look_at, self.up_direction = (0.0, -1.0, 1.0), (0.0, 0.0, 0.0), None


def test_a_browsers_view_hides_layers_for_itself_and_moves_its_own_camera(studio):
    """ClientView on a stand-in client (the browser test runs two real ones)."""
    from types import SimpleNamespace

    from app.studio.view import ClientView

    studio.show_plan(hand_plan("flat-littledog"))
    scene = FakeScene(studio.server.scene)
    client = SimpleNamespace(gui=studio.server.gui, scene=scene, camera=FakeCamera())
    view = ClientView(studio, client, order=1000.0)
    view.set_layer("footholds", False)
    (frame,) = client.scene.frames
    assert (frame.name, frame.visible) == ("/plan/footholds", False)  # shadows the shared group
    assert studio.server.scene.get_handle_by_name("/plan/footholds").visible  # shared: untouched
    assert studio.layers["footholds"]
    view.set_layer("CoM path", False)
    # the shared CoM path is shadowed; the CoM now is the view's own node (its playhead's)
    assert {f.name for f in client.scene.frames[1:]} == {"/plan/com"}
    view.set_layer("footholds", True)
    assert frame.removed and view.gui_layers["footholds"].value
    # follow: the trunk at the centre, the user's viewing offset kept; at most FOLLOW_HZ moves
    view.gui_follow.value = True
    view._on_follow()
    base = np.asarray(view.playhead.robot_base())
    np.testing.assert_allclose(client.camera.look_at, base)
    np.testing.assert_allclose(client.camera.position, base + [0.0, -1.0, 1.0])
    view.follow(base + [1.0, 0.0, 0.0])  # too soon after the last move
    np.testing.assert_allclose(client.camera.look_at, base)
    view.frame("top")
    d = np.asarray(client.camera.position) - np.asarray(client.camera.look_at)
    assert d[2] / np.linalg.norm(d) > 0.99


def test_a_change_of_resolution_alone_does_not_move_the_camera(studio):
    """viser reports the canvas in drawing-buffer pixels, and its adaptive resolution lowers
    them by up to a quarter on a slow page: the same layout, so the camera stays framed as
    it was, and a preset frames for the layout; a docked plots panel (another aspect ratio)
    is framed again."""
    from types import SimpleNamespace

    from app.studio.view import ClientView

    studio.show_plan(hand_plan("flat-littledog"))
    cam = FakeCamera()
    scene = FakeScene(studio.server.scene)
    client = SimpleNamespace(gui=studio.server.gui, scene=scene, camera=cam)
    view = ClientView(studio, client, order=1000.0)

    def report(w: float, h: float) -> np.ndarray:
        cam.image_width, cam.image_height = w, h
        view._on_camera(cam)
        return np.asarray(cam.position, float)

    framed = report(1400.0, 850.0)  # the first report frames the walk
    assert view.layout_px == (1400.0, 850.0)
    np.testing.assert_allclose(report(1050.0, 637.5), framed)  # 3/4 resolution: unmoved
    assert view.layout_px == (1400.0, 850.0)
    view.frame("oblique")  # a preset at the lowered resolution frames for the layout
    np.testing.assert_allclose(cam.position, framed)
    look = np.asarray(cam.look_at, float)
    docked = report(900.0, 850.0)  # the plots panel docked: a narrower canvas
    assert view.layout_px == (900.0, 850.0)
    # framed again, further back from the walk
    far, near = np.linalg.norm(docked - np.asarray(cam.look_at)), np.linalg.norm(framed - look)
    assert far > 1.1 * near, (far, near)


@pytest.fixture
def two_views(studio):
    """Two stand-in browsers (ClientView): each scene a server of its own (as a client's
    scope is its own), the panel the studio's; the browser test runs two real ones."""
    from types import SimpleNamespace

    import viser

    from app.studio.view import ClientView

    scopes = [viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False) for _ in "ab"]
    views = []
    for i, scope in enumerate(scopes):
        client = SimpleNamespace(
            client_id=100 + i, gui=studio.server.gui, scene=scope.scene, camera=FakeCamera()
        )
        views.append(ClientView(studio, client, order=1000.0 + i))
        studio.views[client.client_id] = views[-1]
    yield views
    studio.views.clear()
    for scope in scopes:
        scope.stop()


def test_each_browser_selects_and_plays_for_itself(studio, two_views):
    a, b = two_views
    studio.show_plan(hand_plan("flat-littledog", cycles=3))
    assert a.playhead.t == b.playhead.t == 0.0
    # a click on a region selects it in the clicking browser only (its panel, its gizmos)
    studio._on_region_click(Ev(a.client), 0)
    assert a.selection.selected == 0 and b.selection.selected is None
    assert studio.selected is None  # nor the studio's own
    assert a.client.scene.get_handle_by_name("/edit/move") is not None
    assert b.client.scene.get_handle_by_name("/edit/move") is None
    assert not a.selection.gui_delete.disabled and b.selection.gui_delete.disabled
    # a scrubs: its robot and slider move, b's do not
    xb = b.playhead.robot_base()[0]
    a.playhead.set_time(studio.timeline.duration)
    assert a.playhead.gui_time.value == pytest.approx(round(studio.timeline.duration, 2))
    assert a.playhead.robot_base()[0] > xb + 0.05
    assert b.playhead.t == 0.0 and b.playhead.robot_base()[0] == pytest.approx(xb)
    # b plays; a stays put
    b.playhead._on_play(Ev(b.client))
    assert b.playhead.playing and not a.playhead.playing
    assert wait_for(lambda: b.playhead.t > 0.1)
    assert a.playhead.t == pytest.approx(studio.timeline.duration)
    b.playhead._on_play(Ev(b.client))
    # a document edit (a's region moved) keeps each browser's selection and time
    t_b = b.playhead.t
    studio._on_region_click(Ev(b.client), 0)
    z0 = b.client.scene.get_handle_by_name("/edit/move").position[2]
    v = studio.scenario["regions"][0]["vertices"]
    assert studio._edit_region(0, [[x, y, z + 0.01] for x, y, z in v], a.client)
    assert (a.selection.selected, b.selection.selected) == (0, 0)
    # b's gizmo follows the region a moved
    assert b.client.scene.get_handle_by_name("/edit/move").position[2] == pytest.approx(z0 + 0.01)
    assert b.playhead.t == pytest.approx(t_b)
    # a new plan starts every browser at 0, paused
    studio.show_plan(hand_plan("flat-littledog", cycles=1))
    assert a.playhead.t == b.playhead.t == 0.0
    assert a.playhead.gui_time.max == pytest.approx(round(studio.timeline.duration, 2))
    # a scenario switch clears every browser's selection
    studio.load_document(hand_plan("flat-go2")["scenario"])
    assert a.selection.selected is None and b.selection.selected is None
    assert a.client.scene.get_handle_by_name("/edit/move") is None


def test_undo_and_redo_round_trip_region_goal_and_setting_edits(studio):
    from types import SimpleNamespace
    from unittest.mock import MagicMock

    from robots.frames import yaw_quat_wxyz

    assert studio.gui_undo.disabled and studio.gui_redo.disabled and not studio.undo()
    n, goal0, mu0 = (
        len(studio.scenario["regions"]),
        studio.scenario["goal"],
        studio.scenario["friction"],
    )
    studio.start_drawing()
    for p in [(1.0, 1.0, 0.0), (1.3, 1.0, 0.0), (1.3, 1.3, 0.0), (1.0, 1.3, 0.0)]:
        studio.add_draw_vertex(p)
    assert studio.finish_drawing()
    assert not studio.gui_undo.disabled and studio.gui_undo.label == "Undo region add"
    studio._on_start_goal(Ev(target=Gizmo((0.4, 0.1, 0.0), yaw_quat_wxyz(0.5))), "goal")
    studio.gui_friction.value = 0.9
    studio._on_settings(SimpleNamespace(client=MagicMock()))
    assert studio.gui_undo.label == "Undo setting" and studio.gui_redo.disabled
    assert studio.undo() and studio.scenario["friction"] == mu0
    assert studio.gui_friction.value == mu0  # the panel follows the document
    assert studio.undo() and studio.scenario["goal"] == goal0
    assert studio.gui_pose_boxes["goal", "x"].value == goal0["xy"][0]  # and so do the boxes
    assert studio.undo() and len(studio.scenario["regions"]) == n
    assert f"/terrain/region_{n}" not in nodes(studio, "/terrain/region_")
    assert studio.gui_undo.disabled and not studio.gui_redo.disabled
    assert studio.gui_redo.label == "Redo region add"
    assert studio.redo() and len(studio.scenario["regions"]) == n + 1
    assert f"/terrain/region_{n}" in nodes(studio, "/terrain/region_")
    assert studio.redo() and studio.scenario["goal"] == {"xy": [0.4, 0.1], "yaw": 0.5}
    assert studio.redo() and studio.scenario["friction"] == 0.9 and not studio.redo()
    # the history holds typed documents; a new document starts a new history
    assert type(studio.history._undo[0][0]).__name__ == "Scenario"
    studio.load_document(hand_plan("flat-go2")["scenario"])
    assert studio.gui_undo.disabled and studio.gui_redo.disabled


def test_start_and_goal_boxes_follow_the_gizmos_and_refuse_a_stance_off_the_regions(studio):
    from robots.frames import yaw_quat_wxyz

    boxes = studio.gui_pose_boxes
    goal = studio.scenario["goal"]
    assert boxes["goal", "x"].value == pytest.approx(goal["xy"][0])
    assert boxes["goal", "yaw"].value == pytest.approx(round(np.degrees(goal["yaw"]), 1))
    # a gizmo drag updates the boxes
    studio._on_start_goal(Ev(target=Gizmo((0.4, 0.1, 0.0), yaw_quat_wxyz(0.5))), "goal")
    assert (boxes["goal", "x"].value, boxes["goal", "y"].value) == (0.4, 0.1)
    assert boxes["goal", "yaw"].value == pytest.approx(28.6)
    # a typed value moves the goal (and its gizmo)
    boxes["goal", "yaw"].value = 90.0
    studio._on_pose_box(Ev(FakeClient()), "goal", "yaw")
    assert studio.scenario["goal"]["yaw"] == pytest.approx(np.pi / 2, abs=1e-4)
    gizmo = studio.server.scene.get_handle_by_name("/goal")
    np.testing.assert_allclose(gizmo.wxyz, yaw_quat_wxyz(studio.scenario["goal"]["yaw"]), atol=1e-6)
    # a value that puts the stance off the regions is refused, naming the field and a foot
    boxes["goal", "x"].value = 50.0
    studio._on_pose_box(Ev(FakeClient()), "goal", "x")
    assert studio.scenario["goal"]["xy"][0] == 0.4 and boxes["goal", "x"].value == 0.4
    title, body = studio.notices[-1]
    assert title == "Goal refused" and body.startswith("goal x: feet LF at (49.94, 0.20), RF")
    assert "goal x: feet" in studio.gui_pose_check.content
    assert studio.undo() and studio.scenario["goal"]["yaw"] == pytest.approx(0.5)  # the typed one


def test_a_click_reads_out_a_foothold_or_a_region_in_the_clicking_browser(studio, two_views):
    a, b = two_views
    studio.show_plan(hand_plan("flat-littledog"))
    steps = studio.plan["footsteps"]
    i = next(k for k, s in enumerate(steps) if s["phase"] == 1)
    p = np.asarray(steps[i]["position"])

    class Click:
        client = a.client
        ray_origin = tuple(p + [0.0, 0.0, 1.0])
        ray_direction = (0.0, 0.0, -1.0)

    studio._on_foothold_click(Click(), steps[i]["leg"])
    assert a.gui_pick.content.startswith(f"step **1** (phase 1), leg **{steps[i]['leg']}**")
    assert b.gui_pick.content.startswith("Click a foothold")  # b's read-out did not move
    assert a.client.scene.get_handle_by_name("/pick") is not None  # a label at the foothold
    assert b.client.scene.get_handle_by_name("/pick") is None
    studio._on_region_click(Ev(b.client), 0)
    assert b.gui_pick.content.startswith("region **0**: μ ")
    assert a.gui_pick.content.startswith("step **1**")


def test_a_delete_in_one_browser_keeps_the_other_browsers_region_selected(studio, two_views):
    a, b = two_views
    studio.load_document(hand_plan("stepping_stones-littledog")["scenario"])
    n = len(studio.scenario["regions"])
    centre = np.mean(studio.scenario["regions"][5]["vertices"], axis=0)
    studio._on_region_click(Ev(a.client), 2)
    studio._on_region_click(Ev(b.client), 5)
    studio._on_delete(Ev(a.client))
    assert len(studio.scenario["regions"]) == n - 1 and a.selection.selected is None
    assert b.selection.selected == 4  # the same region, one index down
    assert np.mean(studio.scenario["regions"][4]["vertices"], axis=0) == pytest.approx(centre)
    gizmo = b.client.scene.get_handle_by_name("/edit/move")
    np.testing.assert_allclose(gizmo.position[:2], centre[:2], atol=1e-9)
    studio._on_region_click(Ev(a.client), 4)
    studio._on_delete(Ev(a.client))  # b's own region: b's selection goes
    assert b.selection.selected is None
    assert b.client.scene.get_handle_by_name("/edit/move") is None


def show_posed(studio, plan: dict) -> None:
    """Show ``plan`` and wait for its reference poses (their redraw of every view would
    otherwise land after the test's stand-in browsers are gone)."""
    studio.show_plan(plan)
    assert wait_for(lambda: studio.drawn.poses is not None)


def test_step_buttons_jump_between_touch_downs_for_one_browser_and_pause(studio, two_views):
    a, b = two_views
    show_posed(studio, hand_plan("flat-littledog", cycles=1))  # touch-downs 0.2 .. 0.8 s
    dur = studio.timeline.duration
    with studio._lock:  # the playback thread waits: no tick between the steps
        a.playhead.set_playing(True)
        assert a.playhead.step(+1) == pytest.approx(0.2)
        assert not a.playhead.playing and a.playhead.gui_play.label == "Play"
        assert a.playhead.gui_time.value == pytest.approx(0.2)
        assert a.playhead.step(+1) == pytest.approx(0.4)
        assert a.playhead.step(-1) == pytest.approx(0.2)
        assert a.playhead.step(-1) == 0.0
        assert a.playhead.step(-1) == 0.0  # the start stays the start
        for _ in range(6):
            a.playhead.step(+1)
        assert a.playhead.t == pytest.approx(dur)  # the last touch-down, then the end
        a.playhead._on_step(Ev(a.client), -1)  # the "Previous step" button's handler
        assert a.playhead.t == pytest.approx(0.6)
        assert b.playhead.t == 0.0  # the other browser did not move


def test_loop_wraps_at_the_end_and_without_it_playback_stops_there(studio, two_views):
    a, b = two_views
    show_posed(studio, hand_plan("flat-littledog", cycles=1))
    dur = studio.timeline.duration
    with studio._lock:
        assert a.playhead.loop and a.playhead.gui_loop.value
        a.playhead.set_time(dur - 0.05)
        a.playhead.set_playing(True)
        a.playhead.tick(0.1)
        assert a.playhead.t == 0.0 and a.playhead.playing  # looped
        a.playhead.gui_loop.value = False  # the checkbox (its handler runs at once)
        assert not a.playhead.loop and b.playhead.loop  # one browser's choice
        a.playhead.set_time(dur - 0.05)
        a.playhead.tick(0.1)
        assert a.playhead.t == pytest.approx(dur) and not a.playhead.playing
        assert a.playhead.gui_play.label == "Play"
        a.playhead._on_play(Ev(a.client))  # Play at the end starts again at 0
        assert a.playhead.playing and a.playhead.t == 0.0
        a.playhead.set_playing(False)


def test_gait_diagram_plot_has_a_bar_row_per_leg_and_the_cursor(studio, two_views):
    from app.studio_gait import bar_rows

    a, _ = two_views
    plan = hand_plan("flat-littledog", cycles=1)
    show_posed(studio, plan)
    plots = a.playhead.plots
    assert plots.panel is not None and plots.panel.visible  # docked panel of its own
    assert not plots._minimised  # a plan expands it
    h = plots.gait
    legs = ("LF", "RF", "LH", "RH")
    assert h.axes[1]["values"] == legs and h.axes[1]["splits"] == (4.0, 3.0, 2.0, 1.0)
    assert h.axes[2]["side"] == 0 and h.axes[2]["values"] == ("1", "2", "3", "4")  # phases
    bars = [s for s in h.series if "fillTo" in s]
    assert [s["label"] for s in bars] == list(legs)
    assert [s["fillTo"] for s in bars] == pytest.approx([3.65, 2.65, 1.65, 0.65])
    with studio._lock:
        a.playhead.set_time(0.3)
        plots.update(0.3, force=True)
    x, rows = bar_rows(a.playhead.gait)
    k = int(np.searchsorted(x, 0.3, side="right"))
    assert list(h.data[0][k : k + 3]) == [0.3] * 3
    for i in range(4):  # the bars are untouched, held at the cursor
        np.testing.assert_allclose(np.delete(h.data[1 + i], [k, k + 1, k + 2]), rows[i])
        assert h.data[1 + i][k] == rows[i][k - 1]
    assert list(h.data[-1][k : k + 3]) == [0.0, 1.0, 0.0]
    # the hand plan's |k_G|_1 is about 1e-3 N m s: plotted in mN m s, readable ticks
    assert plots.k.title == "|k_G|_1 [mN m s]"
    k_max = float(np.max(studio.timeline.k_l1))
    assert 0.0 < k_max < 0.1 and np.max(plots.k.data[1]) == pytest.approx(1e3 * k_max)
    # the dock's time slider scrubs this browser's playback
    plots.gui_time.value = 0.5
    plots._on_time(Ev(a.client))
    assert a.playhead.t == pytest.approx(0.5)
    # no plan: no plots, the panel minimised with a note
    studio.load_document(hand_plan("flat-go2")["scenario"])
    assert not plots.gait.visible and plots.gui_note.visible and not plots.gui_time.visible
    assert plots._minimised  # a rail: the 3D view gets the width back
