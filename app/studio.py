"""The planning studio in the browser (viser 1.1.1): edit terrain, plan, watch the robot walk.

``legstudio studio`` runs :func:`run_studio`: a viser server on ``port`` and the REST API on
``api_port`` in one process, sharing one :class:`app.jobs.JobRunner`, so a long solve never
blocks either. The state lives in one :class:`Studio` per server (not per browser tab): every
client sees the same scenario, plan, playback time and job; the scene and the panel are the
server's, so all tabs stay consistent. All state changes go through ``Studio._lock``.

The geometry, colours and playback are pure functions in :mod:`app.studio_scene` and
:mod:`app.studio_timeline`; the drawn robot takes the MuJoCo check's reference pose
(:func:`app.studio_timeline.reference_poses`, computed in the background when a plan arrives)
and, until it is there, the check's leg IK (:class:`robots.ik.LegIK`) of the played feet;
this module only wires them to viser.
"""

from __future__ import annotations

import copy
import json
import logging
import math
import os
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import viser

import robots
from app import studio_scene as geo
from app.io import parse_scenario
from app.studio_timeline import ReferencePoses, Timeline, reference_poses
from planner.errors import LegstudioError, ScenarioError
from robots.frames import rot_z, wrap_angle, yaw_quat_wxyz
from terrains import scenarios as builtin
from terrains.region import ConvexRegion, RegionError

log = logging.getLogger(__name__)

#: playback frame rate [Hz] and plot-cursor refresh rate while playing [Hz]
FPS = 30.0
PLOT_HZ = 5.0
#: force arrows: metres per newton of contact force (scaled by robot weight at draw time)
FORCE_LENGTH_PER_WEIGHT = 0.25  # an arrow carrying the full weight is 0.25 m long
#: notifications longer than this are cut (at a word)
NOTE_CHARS = 320
#: drawn height of the friction cones and radius of the foothold discs [m]
CONE_HEIGHT = 0.035
FOOTHOLD_RADIUS = 0.012

#: the Play/Pause button while paused (False) and while playing (True): label and icon
PLAY_BUTTON = {
    False: ("Play", viser.Icon.PLAYER_PLAY),
    True: ("Pause", viser.Icon.PLAYER_PAUSE),
}

#: scene nodes that are editing tools, not part of the plan (hidden in the replay)
EDIT_NODES = ("/start", "/goal", "/edit", "/drawing")  # /edit: a selected region's handles

LAYERS = (
    "terrain",
    "footholds",
    "step order",
    "swing arcs",
    "robot",
    "CoM path",
    "ZMP baseline",
    "cones & forces",
    "MuJoCo check",
)


def _json_dict(doc: Any) -> dict:
    return json.loads(doc.model_dump_json()) if hasattr(doc, "model_dump_json") else doc


class Studio:
    """One studio per viser server: the shared state and its scene/panel.

    Args:
        server: the viser server to draw into.
        runner: a job runner with ``submit(kind, payload, on_update=) -> id``, ``get(id)``,
            ``cancel(id)`` (see :mod:`app.jobs`).
        scenario: a built-in scenario name or a scenario document.
    """

    def __init__(
        self,
        server: viser.ViserServer,
        runner,
        scenario: str | dict = "stepping_stones-littledog",
        label: str | None = None,
    ):
        self.server = server
        self.runner = runner
        self._lock = threading.RLock()
        doc = builtin.load(scenario) if isinstance(scenario, str) else scenario
        self.scenario: dict = _json_dict(parse_scenario(doc))
        self.plan: dict | None = None
        self.plan_scenario: dict | None = None  # the scenario the shown plan was made for
        self.timeline: Timeline | None = None
        self.t = 0.0
        self.playing = False
        self.speed = 1.0
        self.job_id: str | None = None
        self.job_kind = "plan"
        self._early_update = None  # a progress report that came before submit() returned
        self._interim_shown: str | None = None  # the job whose first plan is drawn
        self.plan_interim = False  # the plan drawn is a first plan still being improved
        self.check: dict | None = None  # the MuJoCo check of the shown plan
        self._sim_urdf = None
        self._sim_t = np.zeros(0)
        self.job_started = 0.0
        self.selected: int | None = None
        #: the last uploaded scenario (its dropdown entry, the document), while it is loaded
        self._uploaded: tuple[str, dict] | None = None
        if label is not None and isinstance(scenario, dict):
            self._uploaded = (label, doc)  # a file opened from the command line
        self.drawing: list[list[float]] | None = None
        self.draw_plane: tuple[np.ndarray, float] | None = None
        self.layers = {name: True for name in LAYERS}
        self.notices: list[tuple[str, str]] = []  # the last notifications (title, body)
        self._ik = None
        self._ik_robot = None
        #: the check's reference pose along the current plan (computed in the background)
        self._poses: ReferencePoses | None = None
        self._urdf = None
        self._urdf_robot = None
        self._region_nodes: list[Any] = []
        self._vertex_gizmos: list[Any] = []
        self._last_plot = 0.0
        self._plots_dirty = False
        self._closed = False
        self.revision = 0  # bumped on every scenario edit
        self.plan_revision = -1  # the scenario revision the shown plan was made for
        self.scene_version = 0  # bumped every time the plan layers are redrawn
        self.jobs_handled = 0  # plan jobs whose outcome has been shown

        server.scene.set_up_direction("+z")
        pos, look = self._camera_view()
        server.initial_camera.position = tuple(pos)
        server.initial_camera.look_at = tuple(look)
        server.initial_camera.up = (0.0, 0.0, 1.0)
        server.gui.configure_theme(control_width="medium", dark_mode=False)
        self._build_gui()
        server.scene.on_click()(self._on_scene_click)
        with self._lock:
            self._redraw_all()
        self._player = threading.Thread(target=self._play_loop, name="studio-playback", daemon=True)
        self._player.start()

    # ===================================================================== panel
    def _build_gui(self) -> None:
        gui = self.server.gui
        self.gui_title = gui.add_markdown("**legstudio** — footstep, gait and CWC motion planning")
        with gui.add_folder("Scenario"):
            first = () if self._uploaded is None else (self._uploaded[0],)
            self.gui_scenario = gui.add_dropdown(
                "Built-in",
                (*first, *builtin.names()),
                initial_value=first[0] if first else self._builtin_name(),
            )
            self.gui_upload = gui.add_upload_button(
                "Upload scenario", icon=viser.Icon.UPLOAD, mime_type=".json,application/json"
            )
            with gui.add_folder("Download", expand_by_default=False):
                self.gui_dl_scenario = gui.add_button("Scenario (.json)", icon=viser.Icon.DOWNLOAD)
                self.gui_dl_plan = gui.add_button("Plan (.json)", icon=viser.Icon.DOWNLOAD)
                self.gui_dl_replay = gui.add_button("Replay (.html)", icon=viser.Icon.DOWNLOAD)
        with gui.add_folder("Plan"):
            self.gui_plan = gui.add_button("Plan", icon=viser.Icon.ROUTE, color="green")
            self.gui_cancel = gui.add_button(
                "Cancel", icon=viser.Icon.X, color="red", disabled=True
            )
            self.gui_check = gui.add_button("Check in MuJoCo", icon=viser.Icon.PHYSOTHERAPIST)
            self.gui_progress = gui.add_progress_bar(0.0, animated=False)
            self.gui_status = gui.add_markdown("No plan yet: press **Plan**.")
        with gui.add_folder("Playback"):
            self.gui_play = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY)
            self.gui_time = gui.add_slider(
                "Time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0
            )
            self.gui_speed = gui.add_dropdown(
                "Speed", ("0.25x", "0.5x", "1x", "2x", "4x"), initial_value="1x"
            )
            self.gui_pose_note = gui.add_markdown("")
        with gui.add_folder("Terrain"):
            self.gui_draw = gui.add_button("Draw region", icon=viser.Icon.POLYGON)
            self.gui_finish = gui.add_button("Finish region", icon=viser.Icon.CHECK, disabled=True)
            self.gui_abort = gui.add_button("Discard drawing", icon=viser.Icon.TRASH, disabled=True)
            self.gui_draw_info = gui.add_markdown("Click a region to select it.")
            with gui.add_folder("Selected region"):
                self.gui_sel = gui.add_markdown("none")
                self.gui_height = gui.add_number("Height [m]", 0.0, step=0.005, disabled=True)
                self.gui_tilt_x = gui.add_slider(
                    "Tilt about y [deg]", -40.0, 40.0, 0.5, 0.0, disabled=True
                )
                self.gui_tilt_y = gui.add_slider(
                    "Tilt about x [deg]", -40.0, 40.0, 0.5, 0.0, disabled=True
                )
                self.gui_mu = gui.add_number(
                    "mu (0 = scenario's)", 0.0, min=0.0, max=10.0, step=0.05, disabled=True
                )
                self.gui_delete = gui.add_button(
                    "Delete region", icon=viser.Icon.TRASH, color="red", disabled=True
                )
        with gui.add_folder("Robot & settings", expand_by_default=False):
            s = self.scenario
            self.gui_robot = gui.add_dropdown("Robot", robots.available(), initial_value=s["robot"])
            self.gui_friction = gui.add_number(
                "Friction mu", s["friction"], min=0.01, max=10.0, step=0.05
            )
            self.gui_horizon = gui.add_slider("Max footsteps", 1, 240, 1, s["max_footsteps"])
            with gui.add_folder("Costs", expand_by_default=False):
                self.gui_costs = {
                    k: gui.add_number(k, float(v), min=0.0, step=0.01)
                    for k, v in s["costs"].items()
                    if k != "roughness_threshold"
                }
            with gui.add_folder("Solver", expand_by_default=False):
                self.gui_solver = gui.add_dropdown(
                    "Solver",
                    ("auto", "scip", "gurobi", "mosek", "highs"),
                    initial_value=s["solver"]["name"],
                )
                self.gui_time_limit = gui.add_number(
                    "Time limit [s]", s["solver"]["time_limit_s"], min=0.1, max=3600.0
                )
                self.gui_gap = gui.add_number(
                    "MIP gap", s["solver"]["mip_gap"], min=0.0, max=1.0, step=1e-4
                )
            with gui.add_folder("Motion", expand_by_default=False):
                self.gui_motion_on = gui.add_checkbox(
                    "Plan the CoM motion (stage 2)", s["motion"]["enabled"]
                )
                self.gui_swing = gui.add_number(
                    "Swing duration [s]", s["motion"]["swing_duration"], min=0.1, max=3.0, step=0.05
                )
                self.gui_dt = gui.add_number(
                    "Knot spacing [s]", s["motion"]["dt"], min=0.02, max=0.5, step=0.01
                )
        with gui.add_folder("Layers", expand_by_default=False):
            self.gui_layers = {name: gui.add_checkbox(name, True) for name in LAYERS}
        with gui.add_folder("Plots"):
            self.gui_plot_gait = self._empty_plot("Gait: contact (high) / swing (low)")
            self.gui_plot_margin = self._empty_plot("CWC margin")
            self.gui_plot_k = self._empty_plot("|k_G|_1 [N m s]")

        self.gui_scenario.on_update(self._on_pick_scenario)
        self.gui_upload.on_upload(self._on_upload)
        self.gui_dl_scenario.on_click(self._on_download_scenario)
        self.gui_dl_plan.on_click(self._on_download_plan)
        self.gui_dl_replay.on_click(self._on_download_replay)
        self.gui_plan.on_click(self._on_plan)
        self.gui_cancel.on_click(self._on_cancel)
        self.gui_check.on_click(lambda ev: self.request_check(ev.client))
        self.gui_play.on_click(self._on_play)
        self.gui_time.on_update(self._on_time)
        self.gui_speed.on_update(self._on_speed)
        self.gui_draw.on_click(self._on_draw)
        self.gui_finish.on_click(self._on_finish)
        self.gui_abort.on_click(self._on_abort)
        self.gui_height.on_update(self._on_region_pose)
        self.gui_tilt_x.on_update(self._on_region_pose)
        self.gui_tilt_y.on_update(self._on_region_pose)
        self.gui_mu.on_update(self._on_region_mu)
        self.gui_delete.on_click(self._on_delete)
        for h in (
            self.gui_robot,
            self.gui_friction,
            self.gui_horizon,
            self.gui_solver,
            self.gui_time_limit,
            self.gui_gap,
            self.gui_motion_on,
            self.gui_swing,
            self.gui_dt,
            *self.gui_costs.values(),
        ):
            h.on_update(self._on_settings)
        for name, h in self.gui_layers.items():
            h.on_update(lambda ev, name=name: self._on_layer(ev, name))

    def _empty_plot(self, title: str):
        return self.server.gui.add_uplot(
            (np.zeros(2), np.zeros(2)),
            ({"label": "t [s]"}, {"label": "-"}),
            title=title,
            aspect=2.0,
            scales={"x": {"time": False}, "cursor": {"range": (0.0, 1.0)}},
            visible=False,
        )

    def _builtin_name(self) -> str:
        n = self.scenario.get("name", "")
        return n if n in builtin.names() else builtin.names()[0]

    # ===================================================================== notifications
    def _notify(
        self, client, title: str, body: str, color: str = "red", seconds: float | None = 12.0
    ) -> None:
        targets = [client] if client is not None else list(self.server.get_clients().values())
        if len(body) > NOTE_CHARS:  # the panel's status keeps the whole text where it matters
            body = body[: NOTE_CHARS - 1].rsplit(" ", 1)[0] + " …"
        for c in targets:
            try:
                c.add_notification(title, body, color=color, auto_close_seconds=seconds)
            except Exception:  # a client that just left
                log.debug("notification to a closed client", exc_info=True)
        self.notices.append((title, body))
        del self.notices[:-50]
        log.info("%s: %s", title, body)

    def _camera_view(self) -> tuple[np.ndarray, np.ndarray]:
        """(position, look_at) framing the whole terrain from behind-left, above."""
        V = np.array([v for r in self.scenario["regions"] for v in r["vertices"]], float)
        lo, hi = V.min(axis=0), V.max(axis=0)
        c = (lo + hi) / 2
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 0.5))
        return np.array([c[0] - 0.3 * span, c[1] - 0.55 * span, c[2] + 0.42 * span]), c

    def _frame_camera(self, client=None) -> None:
        pos, look = self._camera_view()
        self.server.initial_camera.position = tuple(pos)
        self.server.initial_camera.look_at = tuple(look)
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for cl in targets:
            cl.camera.up_direction = (0.0, 0.0, 1.0)
            cl.camera.look_at = tuple(look)
            cl.camera.position = tuple(pos)

    # ===================================================================== scenario edits
    def _set_scenario(
        self, doc: dict, client=None, *, what: str = "edit", new_document: bool = False
    ) -> bool:
        """Validate and adopt a new scenario; refuse with a notification naming the field.

        ``new_document`` (a built-in picked, a file uploaded): nothing of the old one stays,
        no selection (panel, Delete, gizmos), no drawing in progress, no plan; all redrawn.
        """
        try:
            new = _json_dict(parse_scenario(doc))
        except ScenarioError as e:
            self._notify(client, f"Scenario {what} refused", f"{e.field}: {e.reason}")
            return False
        with self._lock:
            robot_changed = new["robot"] != self.scenario["robot"]
            self.scenario = new
            self.revision += 1
            if new_document:
                if self.drawing is not None:
                    self._stop_drawing()
                self._select(None)
                self._redraw_all()
                self._sync_settings_gui()
                return True
            if self.selected is not None and self.selected >= len(new["regions"]):
                self._select(None)
            self._draw_terrain()
            self._draw_start_goal()
            if robot_changed or self.plan is None:
                self._clear_plan()
                self._pose_robot_at_start()
            self._sync_settings_gui()
            self._update_status()
        return True

    def _on_pick_scenario(self, ev) -> None:
        if ev.client is None:
            return
        name = self.gui_scenario.value
        if self._uploaded is not None and name == self._uploaded[0]:
            doc = self._uploaded[1]  # the uploaded file again, as it was uploaded
        else:
            doc, self._uploaded = builtin.load(name), None
        self.load_document(doc, ev.client, what="load")

    def load_document(self, doc: dict, client=None, *, what: str = "load") -> bool:
        """Adopt a whole new scenario (built-in or uploaded): the old selection, drawing,
        plan and check go, the scene is redrawn, the camera frames the new terrain."""
        with self._lock:
            if not self._set_scenario(doc, client, what=what, new_document=True):
                return False
            self._sync_scenario_dropdown()
        self._frame_camera()
        return True

    def _sync_scenario_dropdown(self) -> None:
        """The dropdown names what is loaded: a built-in, or the uploaded file's entry."""
        names = tuple(builtin.names())
        options = names if self._uploaded is None else (self._uploaded[0], *names)
        if tuple(self.gui_scenario.options) != options:
            self.gui_scenario.options = options
        want = self._uploaded[0] if self._uploaded is not None else self._builtin_name()
        if self.gui_scenario.value != want:
            self.gui_scenario.value = want  # a server-side set: _on_pick_scenario ignores it

    def _on_upload(self, ev) -> None:
        f = self.gui_upload.value
        try:
            doc = json.loads(f.content.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            self._notify(ev.client, "Upload refused", f"{f.name} is not JSON: {e}")
            return
        with self._lock:
            previous, self._uploaded = self._uploaded, (f"uploaded: {f.name}", doc)
            if not self.load_document(doc, ev.client, what="upload"):
                self._uploaded = previous
                return
        self._notify(
            None, "Scenario loaded", f"{f.name}: {self.scenario['name']}", "green", seconds=4
        )

    def _on_download_scenario(self, ev) -> None:
        body = json.dumps(self.scenario, indent=1).encode()
        _download(ev.client, f"{self.scenario['name']}.json", body)

    def _on_download_plan(self, ev) -> None:
        if self.plan is None:
            self._notify(
                ev.client,
                "No plan",
                "Press Plan first; there is no plan to download yet.",
                "yellow",
            )
            return
        _download(
            ev.client,
            f"{self.scenario['name']}.plan.json",
            json.dumps(self.plan, indent=1).encode(),
        )

    def _on_download_replay(self, ev) -> None:
        if self.timeline is None:
            self._notify(
                ev.client, "No plan", "Press Plan first; a replay needs a planned motion.", "yellow"
            )
            return
        # a replay takes a few seconds to record: say so at once, the download follows
        note = ev.client.add_notification(
            "Making the replay …", "the download starts when it is ready", loading=True
        )
        try:
            html = self.replay_html()
            _download(ev.client, f"{self.scenario['name']}.replay.html", html.encode())
        finally:
            if note is not None:
                note.remove()

    def _on_settings(self, ev) -> None:
        if ev.client is None:
            return
        s = copy.deepcopy(self.scenario)
        s["robot"] = self.gui_robot.value
        s["friction"] = float(self.gui_friction.value)
        s["max_footsteps"] = int(self.gui_horizon.value)
        for k, h in self.gui_costs.items():
            s["costs"][k] = float(h.value)
        s["solver"].update(
            name=self.gui_solver.value,
            time_limit_s=float(self.gui_time_limit.value),
            mip_gap=float(self.gui_gap.value),
        )
        swing = float(self.gui_swing.value)
        if s["robot"] != self.scenario["robot"] and np.isclose(
            swing, robots.load(self.scenario["robot"]).swing_duration
        ):
            swing = robots.load(s["robot"]).swing_duration  # the new robot's default swing
        s["motion"].update(
            enabled=bool(self.gui_motion_on.value),
            swing_duration=swing,
            dt=float(self.gui_dt.value),
        )
        if not self._set_scenario(s, ev.client, what="setting"):
            self._sync_settings_gui()
        elif swing != float(self.gui_swing.value):
            self.gui_swing.value = swing

    def _sync_settings_gui(self) -> None:
        s = self.scenario
        pairs = [
            (self.gui_robot, s["robot"]),
            (self.gui_friction, s["friction"]),
            (self.gui_horizon, s["max_footsteps"]),
            (self.gui_solver, s["solver"]["name"]),
            (self.gui_time_limit, s["solver"]["time_limit_s"]),
            (self.gui_gap, s["solver"]["mip_gap"]),
            (self.gui_motion_on, s["motion"]["enabled"]),
            (self.gui_swing, s["motion"]["swing_duration"]),
            (self.gui_dt, s["motion"]["dt"]),
        ]
        pairs += [(h, s["costs"][k]) for k, h in self.gui_costs.items()]
        for h, v in pairs:
            if h.value != v:
                h.value = v

    # ===================================================================== terrain editing
    def region_objects(self) -> list[ConvexRegion]:
        mu0 = self.scenario["friction"]
        return [
            ConvexRegion.from_vertices(r["vertices"], r["mu"] if r.get("mu") is not None else mu0)
            for r in self.scenario["regions"]
        ]

    def _on_scene_click(self, ev) -> None:
        with self._lock:
            if self.drawing is None:
                return
            hit = geo.pick_ground(
                ev.ray_origin, ev.ray_direction, self.region_objects(), self.draw_plane
            )
            if hit is None:
                self._notify(
                    ev.client,
                    "Missed the ground",
                    "Click on the ground or on a region.",
                    "yellow",
                    4,
                )
                return
            self.add_draw_vertex(hit[0], hit[1])

    def add_draw_vertex(self, point, region: int | None = None) -> None:
        """Add one vertex of the region being drawn (its plane is fixed by the first vertex)."""
        with self._lock:
            if self.drawing is None:
                raise RuntimeError("not drawing")
            p = np.asarray(point, float)
            if not self.drawing:
                if region is not None:
                    r = self.region_objects()[region]
                    self.draw_plane = (r.normal, r.offset)
                else:
                    self.draw_plane = (np.array([0.0, 0.0, 1.0]), float(p[2]))
            self.drawing.append(p.round(6).tolist())
            pts = np.asarray(self.drawing)
            self.server.scene.add_point_cloud(
                "/drawing/vertices",
                pts + [0, 0, 0.003],
                (250, 200, 0),
                point_size=0.025,
                point_shape="circle",
            )
            if len(pts) > 1:
                self.server.scene.add_line_segments(
                    "/drawing/edges",
                    geo.polyline_segments(pts + [0, 0, 0.003]),
                    (250, 200, 0),
                    thickness=0.006,
                )
            self.gui_draw_info.content = (
                f"Drawing: {len(pts)} vertices. **Finish region** when done."
            )

    def _on_draw(self, ev) -> None:
        with self._lock:
            self.start_drawing()

    def start_drawing(self) -> None:
        with self._lock:
            self.drawing = []
            self.draw_plane = None
            self._select(None)
            self.gui_finish.disabled = False
            self.gui_abort.disabled = False
            self.gui_draw.disabled = True
            self.gui_draw_info.content = (
                "Drawing: click the corners on the ground (or on a region) in order, "
                "then **Finish region**."
            )

    def _stop_drawing(self) -> None:
        self.drawing = None
        self.draw_plane = None
        self.server.scene.remove_by_name("/drawing")
        self.gui_finish.disabled = True
        self.gui_abort.disabled = True
        self.gui_draw.disabled = False
        self.gui_draw_info.content = "Click a region to select it."

    def _on_abort(self, ev) -> None:
        with self._lock:
            self._stop_drawing()

    def _on_finish(self, ev) -> None:
        self.finish_drawing(ev.client)

    def finish_drawing(self, client=None) -> bool:
        """Close the drawn polygon: a valid convex region is added, anything else refused."""
        with self._lock:
            pts = self.drawing or []
            self._stop_drawing()
            try:
                verts = geo.make_region(pts, self.scenario["friction"])
            except RegionError as e:
                self._notify(
                    client, "Region refused", f"{e}. Draw a convex polygon of at least 3 corners."
                )
                return False
            s = copy.deepcopy(self.scenario)
            s["regions"].append({"vertices": verts, "mu": None})
            if self._set_scenario(s, client, what="region"):
                self._select(len(s["regions"]) - 1)
                self._notify(
                    client,
                    "Region added",
                    f"region {len(s['regions']) - 1} ({len(verts)} corners)",
                    "green",
                    3,
                )
                return True
            return False

    def _select(self, index: int | None) -> None:
        self.selected = index
        for g in self._vertex_gizmos:
            g.remove()
        self._vertex_gizmos = []
        self.server.scene.remove_by_name("/edit")
        editable = index is not None
        for h in (self.gui_height, self.gui_tilt_x, self.gui_tilt_y, self.gui_mu, self.gui_delete):
            h.disabled = not editable
        if not editable:
            self.gui_sel.content = "none"
            for h in (self.gui_height, self.gui_tilt_x, self.gui_tilt_y, self.gui_mu):
                self._quiet_set(h, 0.0)  # no values of a region that is not selected
            return
        r = self.scenario["regions"][index]
        pose = geo.region_pose(r["vertices"])
        self.gui_sel.content = f"region **{index}**, {len(r['vertices'])} corners"
        self._quiet_set(self.gui_height, round(pose["height"], 4))
        self._quiet_set(self.gui_tilt_x, round(math.degrees(pose["tilt_x"]), 1))
        self._quiet_set(self.gui_tilt_y, round(math.degrees(pose["tilt_y"]), 1))
        self._quiet_set(self.gui_mu, float(r["mu"] or 0.0))
        c = np.asarray(r["vertices"], float).mean(axis=0)
        mover = self.server.scene.add_transform_controls(
            "/edit/move",
            scale=0.25,
            active_axes=(True, True, True),
            disable_rotations=False,
            position=tuple(c + [0, 0, 0.01]),
            depth_test=False,
        )
        c0 = c.copy()
        mover.on_update(lambda ev, i=index: self._on_move_region(ev, i, c0))
        self._vertex_gizmos.append(mover)
        for k, v in enumerate(r["vertices"]):
            g = self.server.scene.add_transform_controls(
                f"/edit/vertex_{k}",
                scale=0.09,
                active_axes=(True, True, False),
                disable_rotations=True,
                disable_axes=True,
                position=tuple(np.asarray(v) + [0, 0, 0.005]),
                depth_test=False,
            )
            g.on_update(lambda ev, i=index, k=k: self._on_move_vertex(ev, i, k))
            self._vertex_gizmos.append(g)

    def _quiet_set(self, handle, value) -> None:
        self._suppress = True
        try:
            handle.value = value
        finally:
            self._suppress = False

    _suppress = False

    def _on_region_click(self, ev, index: int) -> None:
        with self._lock:
            if self.drawing is not None:
                return  # the scene-level click adds the vertex
            self._select(index)

    def _edit_region(self, index: int, vertices, client, *, mu="keep") -> bool:
        """Replace region ``index``'s vertices (and μ); a refused edit puts the gizmos back."""
        s = copy.deepcopy(self.scenario)
        s["regions"][index]["vertices"] = vertices
        if mu != "keep":
            s["regions"][index]["mu"] = mu
        self.selected = index
        ok = self._set_scenario(s, client, what="region edit")  # redraws and reselects
        if not ok:
            self._select(index)
        return ok

    def _on_move_region(self, ev, index: int, c0: np.ndarray) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            if index >= len(self.scenario["regions"]):
                return
            g = ev.target
            delta = np.asarray(g.position) - (c0 + [0, 0, 0.01])
            yaw = geo.wxyz_yaw(g.wxyz)
            verts = geo.move_region(self.scenario["regions"][index]["vertices"], delta, yaw)
            self._edit_region(index, verts, ev.client)

    def _on_move_vertex(self, ev, index: int, k: int) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            if index >= len(self.scenario["regions"]):
                return
            verts = geo.move_vertex(
                self.scenario["regions"][index]["vertices"], k, ev.target.position[:2]
            )
            try:
                geo.make_region(verts)
            except RegionError as e:
                self._notify(ev.client, "Vertex move refused", f"region {index}: {e}")
                self._select(index)
                return
            self._edit_region(index, geo.make_region(verts), ev.client)

    def _on_region_pose(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        with self._lock:
            i = self.selected
            if i is None:
                return
            verts = geo.set_region_pose(
                self.scenario["regions"][i]["vertices"],
                height=float(self.gui_height.value),
                tilt_x=math.radians(self.gui_tilt_x.value),
                tilt_y=math.radians(self.gui_tilt_y.value),
            )
            self._edit_region(i, verts, ev.client)

    def _on_region_mu(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        with self._lock:
            i = self.selected
            if i is None:
                return
            mu = float(self.gui_mu.value)
            self._edit_region(
                i, self.scenario["regions"][i]["vertices"], ev.client, mu=mu if mu > 0 else None
            )

    def _on_delete(self, ev) -> None:
        with self._lock:
            i = self.selected
            if i is None:
                return
            s = copy.deepcopy(self.scenario)
            del s["regions"][i]
            self.selected = None
            if self._set_scenario(s, ev.client, what="delete"):
                self._select(None)

    def _on_start_goal(self, ev, which: str) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            s = copy.deepcopy(self.scenario)
            p = ev.target.position
            s[which] = {
                "xy": [round(float(p[0]), 4), round(float(p[1]), 4)],
                "yaw": round(wrap_angle(geo.wxyz_yaw(ev.target.wxyz)), 4),
            }
            if not self._set_scenario(s, ev.client, what=which):
                self._draw_start_goal()

    # ===================================================================== drawing
    def _redraw_all(self) -> None:
        self._draw_terrain()
        self._draw_start_goal()
        self._clear_plan()
        self._pose_robot_at_start()
        self._update_status()

    def _draw_terrain(self) -> None:
        scene = self.server.scene
        with self.server.atomic():
            scene.remove_by_name("/terrain")
            self._region_nodes = []
            for i, r in enumerate(self.scenario["regions"]):
                mu = r["mu"] if r.get("mu") is not None else self.scenario["friction"]
                verts, faces = geo.region_mesh(r["vertices"])
                h = scene.add_mesh_simple(
                    f"/terrain/region_{i}",
                    verts,
                    faces,
                    color=geo.mu_color(mu),
                    flat_shading=True,
                    visible=self.layers["terrain"],
                )
                h.on_click(lambda ev, i=i: self._on_region_click(ev, i))
                scene.add_line_segments(
                    f"/terrain/outline_{i}",
                    geo.polygon_segments(r["vertices"]),
                    (40, 40, 40),
                    thickness=0.003,
                    visible=self.layers["terrain"],
                )
                self._region_nodes.append(h)
            scene.add_grid(
                "/terrain/grid",
                width=6.0,
                height=6.0,
                position=(0.0, 0.0, -0.031),
                cell_size=0.1,
                cell_color=(228, 228, 228),
                section_size=1.0,
                section_color=(175, 175, 175),
                plane="xy",
            )
            if self.selected is not None:
                self._select(self.selected)

    def _draw_start_goal(self) -> None:
        scene = self.server.scene
        for which, color in (("start", (30, 144, 255)), ("goal", (220, 40, 40))):
            pose = self.scenario[which]
            z = self._ground_z(pose["xy"]) + 0.01
            g = scene.add_transform_controls(
                f"/{which}",
                scale=0.22,
                active_axes=(True, True, False),
                disable_axes=False,
                position=(pose["xy"][0], pose["xy"][1], z),
                wxyz=yaw_quat_wxyz(pose["yaw"]),
                depth_test=False,
            )
            scene.add_arrows(
                f"/{which}/heading",
                np.array([[[0, 0, 0.0], [0.18, 0, 0.0]]]),
                color,
                shaft_radius=0.008,
                head_radius=0.02,
                head_length=0.04,
            )
            scene.add_label(f"/{which}/label", which, position=(0, 0, 0.06))
            g.on_update(lambda ev, which=which: self._on_start_goal(ev, which))

    def _ground_z(self, xy) -> float:
        zs = [
            float(r.height_at(np.asarray(xy))) for r in self.region_objects() if r.contains_xy(xy)
        ]
        return max(zs) if zs else 0.0

    def _clear_plan(self) -> None:
        self.plan = None
        self.timeline = None
        self._poses = None
        self.plan_interim = False
        self.t = 0.0
        self._set_playing(False)
        self._sync_time_slider()
        self.server.scene.remove_by_name("/plan")
        self.server.scene.remove_by_name("/sim")
        self.check, self._sim_urdf = None, None
        for p in (self.gui_plot_gait, self.gui_plot_margin, self.gui_plot_k):
            p.visible = False

    # ----------------------------------------------------------------- robot
    def _robot_model(self):
        return robots.load(self.scenario["robot"] if self.plan is None else self.plan["robot"])

    def _ensure_robot(self, robot) -> None:
        """(Re)create the robot's scene model (ViserUrdf) and its IK if the robot changed."""
        if self._urdf_robot == robot.id:
            return
        self._urdf = None
        self.server.scene.remove_by_name("/robot")  # the whole subtree, URDF links included
        self.server.scene.add_frame("/robot", show_axes=False, visible=self.layers["robot"])
        self._urdf_robot = robot.id
        self._ik = None
        try:
            if robot.urdf_path is None:
                raise FileNotFoundError("the robot has no URDF")
            from viser.extras import ViserUrdf

            self._urdf = ViserUrdf(self.server, self._load_urdf(robot), root_node_name="/robot")
            from robots.ik import LegIK

            self._ik = LegIK(robot, self._urdf.get_actuated_joint_names())
        except Exception as e:  # a broken model must not take the studio down
            log.warning("robot model %s not shown: %s", robot.id, e)
            self._notify(
                None, "Robot model not shown", f"{robot.id}: {e}; a box stands in", "yellow"
            )
            self._urdf = None
            hips = np.array([leg.hip_B for leg in robot.legs])
            size = np.ptp(hips, axis=0) + [0.04, 0.04, 0.04]
            self.server.scene.add_box("/robot/trunk", (60, 60, 60), tuple(size))

    @staticmethod
    def _load_urdf(robot):
        import yourdfpy

        path = robot.urdf_path
        dirs = [d for d in robot.package_dirs]

        def handler(fname: str) -> str:
            if fname.startswith("package://"):
                rel = fname[len("package://") :]
                for d in dirs:
                    for cand in (d / rel, d / rel.split("/", 1)[-1]):
                        if cand.exists():
                            return str(cand)
            return yourdfpy.filename_handler_magic(fname, dir=path.parent)

        return yourdfpy.URDF.load(
            path, filename_handler=handler, load_meshes=True, build_scene_graph=True
        )

    def _pose_robot(self, base: np.ndarray, yaw: float, feet: np.ndarray) -> None:
        node = self.server.scene.get_handle_by_name("/robot")
        if node is not None:
            node.position = tuple(float(v) for v in base)
            node.wxyz = yaw_quat_wxyz(yaw)
        if self._urdf is not None and self._ik is not None:
            feet_B = (np.asarray(feet, float) - base) @ rot_z(yaw)  # R^T (p - b)
            unknown = np.isnan(feet_B[:, 0])  # a leg the plan never places: nominal
            nominal = np.array([leg.nominal_foot_B for leg in self._ik.robot.legs], float)
            feet_B[unknown] = nominal[unknown]
            q, worst = self._ik.solve(feet_B)
            note = (
                f"Model pose: a foot is {worst * 1000:.0f} mm from its planned position "
                "(out of the model's reach)."
                if worst > 0.005
                else ""
            )
            if self.gui_pose_note.content != note:
                self.gui_pose_note.content = note
            self._urdf.update_cfg(q)

    def _pose_robot_reference(self, t: float) -> bool:
        """Pose the drawn robot at the check's reference pose at ``t`` (:attr:`_poses`);
        False if it is not there (yet) for the shown robot model."""
        poses, node = self._poses, self.server.scene.get_handle_by_name("/robot")
        if poses is None or self._urdf is None or node is None:
            return False
        if poses.joint_names != tuple(self._urdf.get_actuated_joint_names()):
            return False
        base, wxyz, q = poses.at(t)
        node.position = tuple(float(v) for v in base)
        node.wxyz = wxyz
        note = (
            f"Model pose: the check's reference leaves a foot {poses.ik_error * 1000:.0f} mm "
            "from its planned position somewhere in this plan (out of the model's reach)."
            if poses.ik_error > 0.005
            else ""
        )
        if self.gui_pose_note.content != note:
            self.gui_pose_note.content = note
        self._urdf.update_cfg(q)
        return True

    def _pose_robot_at_start(self) -> None:
        robot = self._robot_model()
        self._ensure_robot(robot)
        st = self.scenario["start"]
        feet = robot.nominal_stance_W(st["xy"], st["yaw"])
        for f in feet:
            f[2] = self._ground_z(f[:2])
        base = np.array(
            [st["xy"][0], st["xy"][1], float(np.mean(feet[:, 2])) + robot.nominal_height]
        )
        self._pose_robot(base, st["yaw"], feet)

    # ----------------------------------------------------------------- plan layers
    def _draw_plan(self) -> None:
        plan, tl, scene = self.plan, self.timeline, self.server.scene
        assert plan is not None and tl is not None
        robot = self._robot_model()
        self._ensure_robot(robot)
        with self.server.atomic():
            scene.remove_by_name("/plan")
            lv = self.layers
            steps = plan["footsteps"]
            disc_v, disc_f = geo.disc_mesh(FOOTHOLD_RADIUS, 0.004)
            for i, leg in enumerate(tl.legs):
                pts = np.array([s["position"] for s in steps if s["leg"] == leg], float)
                if len(pts):
                    scene.add_batched_meshes_simple(
                        f"/plan/footholds/{leg}",
                        disc_v,
                        disc_f,
                        batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(pts), 1)),
                        batched_positions=pts + [0, 0, 0.002],
                        batched_colors=geo.leg_color(i),
                        visible=lv["footholds"],
                    )
            order = 0
            for s in steps:
                if s["phase"] == 0:
                    continue
                order += 1
                p = np.asarray(s["position"]) + [0, 0, 0.012]
                scene.add_label(
                    f"/plan/order/step_{order}",
                    str(order),
                    position=tuple(p),
                    font_screen_scale=0.7,
                    visible=lv["step order"],
                )
            for i in range(len(tl.legs)):
                segs = [geo.polyline_segments(tl.swing_path(sw)) for sw in tl.swings if sw.leg == i]
                if segs:
                    scene.add_line_segments(
                        f"/plan/swings/{tl.legs[i]}",
                        np.concatenate(segs),
                        geo.leg_color(i),
                        thickness=0.004,
                        visible=lv["swing arcs"],
                    )
            if tl.com is not None:
                scene.add_line_segments(
                    "/plan/com",
                    geo.polyline_segments(tl.com),
                    (255, 200, 0),
                    thickness=0.007,
                    visible=lv["CoM path"],
                )
            if tl.zmp_com is not None and tl.zmp_path is not None:
                scene.add_line_segments(
                    "/plan/zmp/com",
                    geo.polyline_segments(tl.zmp_com),
                    (130, 130, 130),
                    thickness=0.005,
                    visible=lv["ZMP baseline"],
                )
                scene.add_line_segments(
                    "/plan/zmp/zmp",
                    geo.polyline_segments(tl.zmp_path + [0, 0, 0.002]),
                    (200, 0, 200),
                    thickness=0.004,
                    visible=lv["ZMP baseline"],
                )
        self._draw_plots()

    def _draw_plots(self) -> None:
        tl = self.timeline
        assert tl is not None
        t = tl.t
        series = [{"label": "t [s]"}] + [
            {
                "label": leg,
                "stroke": "rgb({},{},{})".format(*geo.leg_color(i)),
                "width": 3,
            }
            for i, leg in enumerate(tl.legs)
        ]
        self._plot_data = {
            "gait": (t, tl.gait_rows(), series),
        }
        if tl.margin is not None:
            rows = [tl.margin]
            ser = [
                {"label": "t [s]"},
                {"label": "CWC plan", "stroke": "rgb(255,170,0)", "width": 2},
            ]
            if tl.zmp_margin is not None and len(tl.zmp_margin) == len(t):
                rows.append(tl.zmp_margin)
                ser.append({"label": "ZMP baseline", "stroke": "rgb(200,0,200)", "width": 2})
            self._plot_data["margin"] = (t, rows, ser)
            rows = [tl.k_l1]
            ser = [
                {"label": "t [s]"},
                {"label": "|k_G|_1", "stroke": "rgb(30,120,220)", "width": 2},
            ]
            if tl.k_bound is not None:
                rows.append(tl.k_bound)
                ser.append(
                    {"label": "bound s", "stroke": "rgb(120,120,120)", "width": 1, "dash": [4, 4]}
                )
            self._plot_data["k"] = (t, rows, ser)
        self._update_plots(force=True)

    def _update_plots(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last_plot < 1.0 / PLOT_HZ:
            self._plots_dirty = True  # the playback thread sends it a moment later
            return
        self._last_plot = now
        self._plots_dirty = False
        handles = {"gait": self.gui_plot_gait, "margin": self.gui_plot_margin, "k": self.gui_plot_k}
        data = getattr(self, "_plot_data", {})
        for key, h in handles.items():
            if key not in data:
                h.visible = False
                continue
            t, rows, series = data[key]
            x, ys = _with_cursor(t, rows, self.t)
            h.series = tuple(series) + (
                {"label": "now", "stroke": "rgb(0,0,0)", "width": 1.5, "scale": "cursor"},
            )
            h.data = (x, *ys)
            h.visible = True

    # ----------------------------------------------------------------- time
    def set_time(self, t: float) -> None:
        """Move the playback to ``t`` [s]: robot, CoM marker, cones and forces at that time."""
        with self._lock:
            tl = self.timeline
            if tl is None:
                return
            self.t = float(np.clip(t, 0.0, tl.duration))
            feet = tl.feet_at(self.t)
            base, yaw = tl.base_at(self.t, feet)
            scene = self.server.scene
            with self.server.atomic():
                if not self._pose_robot_reference(self.t):
                    self._pose_robot(base, yaw, feet)
                self._pose_sim(self.t)
                contacts = tl.contacts_at(self.t)
                lv = self.layers
                com = tl.com_at(self.t)
                if com is not None:
                    scene.add_icosphere(
                        "/plan/now/com",
                        0.015,
                        (255, 200, 0),
                        position=tuple(com),
                        visible=lv["CoM path"],
                    )
                if contacts:
                    v, f = geo.cones_mesh(contacts, height=CONE_HEIGHT)
                    scene.add_mesh_simple(
                        "/plan/now/cones",
                        v,
                        f,
                        color=(90, 200, 255),
                        opacity=0.35,
                        side="double",
                        visible=lv["cones & forces"],
                        cast_shadow=False,
                    )
                    with_force = [c for c in contacts if c.get("force") is not None]
                    if with_force:
                        weight = (
                            9.81 * float(self.plan.get("motion", {}).get("mass", 1.0))
                            if self.plan
                            else 1.0
                        )
                        arrows = geo.force_arrows(
                            with_force, FORCE_LENGTH_PER_WEIGHT / max(weight, 1e-6)
                        )
                        colors = np.array(
                            [geo.leg_color(tl.leg_index.get(c["leg"], 0)) for c in with_force]
                        )
                        scene.add_arrows(
                            "/plan/now/forces",
                            arrows,
                            colors,
                            shaft_radius=0.004,
                            head_radius=0.01,
                            head_length=0.02,
                            visible=lv["cones & forces"],
                        )
                    else:
                        scene.remove_by_name("/plan/now/forces")
                if self.gui_time.value != round(self.t, 2):
                    self._quiet_set(self.gui_time, round(self.t, 2))
            self._update_plots()

    def _on_time(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        self.set_time(float(self.gui_time.value))

    def _on_speed(self, ev) -> None:
        self.speed = float(self.gui_speed.value.rstrip("x"))

    def _on_play(self, ev) -> None:
        with self._lock:
            if self.timeline is None:
                self._notify(ev.client, "Nothing to play", "Press Plan first.", "yellow", 4)
                return
            if not self.playing and self.t >= self.timeline.duration - 1e-6:
                self.t = 0.0
            self._set_playing(not self.playing)

    def _set_playing(self, playing: bool) -> None:
        """Play or pause; the button's label and icon always say what a click does."""
        self.playing = playing
        label, icon = PLAY_BUTTON[playing]
        with self.server.atomic():  # one update: never a pause icon beside "Play"
            if self.gui_play.icon != icon:
                self.gui_play.icon = icon
            if self.gui_play.label != label:
                self.gui_play.label = label

    def _sync_time_slider(self) -> None:
        """The slider spans the shown plan (0 .. its duration); without one it is disabled."""
        tl = self.timeline
        top = max(round(tl.duration, 2), 0.01) if tl is not None else 1.0
        self._quiet_set(self.gui_time, round(min(self.t, top), 2))
        if self.gui_time.max != top:
            self.gui_time.max = top
        if self.gui_time.disabled != (tl is None):
            self.gui_time.disabled = tl is None

    def _play_loop(self) -> None:
        last = time.monotonic()
        while not self._closed:
            time.sleep(1.0 / FPS)
            now = time.monotonic()
            dt, last = now - last, now
            if self._plots_dirty and self.timeline is not None:
                with self._lock:
                    self._update_plots()
            if not self.playing or self.timeline is None:
                continue
            try:
                t = self.t + dt * self.speed
                if t > self.timeline.duration:
                    t = 0.0
                self.set_time(t)
            except Exception:
                log.exception("playback")
                with self._lock:
                    self._set_playing(False)

    def _on_layer(self, ev, name: str) -> None:
        with self._lock:
            self.layers[name] = bool(self.gui_layers[name].value)
            prefixes = {
                "terrain": ["/terrain/region_", "/terrain/outline_"],
                "footholds": ["/plan/footholds/"],
                "step order": ["/plan/order/"],
                "swing arcs": ["/plan/swings/"],
                "robot": ["/robot"],
                "CoM path": ["/plan/com", "/plan/now/com"],
                "ZMP baseline": ["/plan/zmp/"],
                "cones & forces": ["/plan/now/cones", "/plan/now/forces"],
                "MuJoCo check": ["/sim"],
            }[name]
            for node_name in self.server.scene._handle_from_node_name:  # noqa: SLF001 (pinned viser)
                if any(node_name.startswith(p) for p in prefixes):
                    h = self.server.scene.get_handle_by_name(node_name)
                    if h is not None:
                        h.visible = self.layers[name]

    # ===================================================================== planning
    def _on_plan(self, ev) -> None:
        self.request_plan(ev.client)

    def request_plan(self, client=None) -> str | None:
        """Submit the current scenario as a plan job; refuse while a job runs. Returns its id."""
        with self._lock:
            return self._submit("plan", copy.deepcopy(self.scenario), client)

    def request_check(self, client=None) -> str | None:
        """Submit the shown plan to the MuJoCo check (sim.check); refuse while a job runs."""
        with self._lock:
            if self.plan is None:
                self._notify(
                    client, "No plan", "Press Plan first; the check runs a plan.", "yellow"
                )
                return None
            return self._submit("check", copy.deepcopy(self.plan), client)

    def _submit(self, kind: str, payload: dict, client) -> str | None:
        """One studio job at a time (plan or check): a second request is refused, clearly."""
        if self.job_id is not None:
            info = self.runner.get(self.job_id)
            if not info.final:
                what = "plan" if self.job_kind == "plan" else "MuJoCo check"
                self._notify(
                    client,
                    f"A {what} is already running",
                    f"job {info.id} is {info.state} ({info.progress * 100:.0f} %). "
                    "Wait for it or press Cancel.",
                    "yellow",
                    6,
                )
                return None
        revision = self.revision
        try:
            job = self.runner.submit(
                kind,
                payload,
                on_update=lambda info: self._on_job_update(info, kind, revision),
            )
        except LegstudioError as e:
            self._notify(client, f"{kind.capitalize()} refused", str(e))
            return None
        self.job_id, self.job_kind = job, kind
        self.job_started = time.monotonic()
        self.gui_cancel.disabled = False
        self.gui_progress.value = 0.0
        self.gui_progress.animated = True
        verb = "Planning" if kind == "plan" else "Checking in MuJoCo"
        self.gui_status.content = (
            f"{verb} **{payload.get('name', self.scenario['name'])}** … (job {job})"
        )
        early, self._early_update = self._early_update, None
        if early is not None and early.id == job and not early.final:
            self._show_progress(early, kind)
        return job

    def _on_job_update(self, info, kind: str, revision: int) -> None:
        """Runs on the job runner's thread: keep it quick; hand final results to a thread."""
        if info.final:  # _finish_job checks (under the lock) that it is still our job
            threading.Thread(
                target=self._finish_job, args=(info, kind, revision), daemon=True
            ).start()
            return
        if self.job_id is None:  # submit() has not returned the id yet: keep it for _submit
            self._early_update = info
            return
        if info.id != self.job_id:
            return
        if kind == "plan" and info.interim is not None and self._interim_shown != info.id:
            # the anytime strategy's first complete plan: draw it now, the final replaces it
            self._interim_shown = info.id
            threading.Thread(target=self._show_interim, args=(info, revision), daemon=True).start()
        self._show_progress(info, kind)

    def _show_interim(self, info, revision: int) -> None:
        with self._lock:
            if info.id != self.job_id or info.interim is None:
                return
            self.show_plan(info.interim, revision, interim=True)

    def _show_progress(self, info, kind: str) -> None:
        self.gui_progress.value = 100.0 * float(info.progress)
        verb = "Planning" if kind == "plan" else "MuJoCo check"
        first = ""
        if kind == "plan" and self.plan_interim and self.plan is not None:
            t = self.plan["stats"].get("first_solution_s") or 0.0
            first = f"first plan drawn ({t:.2f} s), improving it. "
        self.gui_status.content = f"{verb} … {info.progress * 100:.0f} %: {first}{info.message}"

    def _finish_job(self, info, kind: str, revision: int) -> None:
        with self._lock:
            if info.id != self.job_id:
                return
            try:
                self._handle_result(info, kind, revision)
            finally:
                self.jobs_handled += 1  # last: the panel and scene show the outcome

    def _handle_result(self, info, kind: str, revision: int) -> None:
        with self._lock:
            self.job_id = None
            self.gui_cancel.disabled = True
            self.gui_progress.animated = False
            what = "Planning" if kind == "plan" else "MuJoCo check"
            if info.state == "cancelled":
                self.gui_status.content = f"{what} cancelled."
                self._notify(None, f"{what} cancelled", info.error or "cancelled", "yellow", 4)
                if kind == "check":
                    self._update_status()
                return
            if info.state == "failed" or info.result is None:
                self.gui_status.content = f"{what} failed: {info.error}"
                self._notify(None, f"{what} failed", f"{info.error}", "red", None)
                return
            self.gui_progress.value = 100.0  # done: a full bar (emptied when the plan goes)
            if kind == "plan":
                self.show_plan(info.result, revision)
            else:
                self.show_check(info.result)

    def show_check(self, check: dict) -> None:
        """Show a MuJoCo check: the verdict, and the simulated robot (orange) beside the plan."""
        with self._lock:
            if self.timeline is None:
                return
            self.check = check
            rec = check.get("recording") or {}
            self.server.scene.remove_by_name("/sim")
            self._sim_urdf = None
            robot = self._robot_model()
            if rec.get("t") and robot.urdf_path is not None:
                from viser.extras import ViserUrdf

                self.server.scene.add_frame(
                    "/sim", show_axes=False, visible=self.layers["MuJoCo check"]
                )
                self._sim_urdf = ViserUrdf(
                    self.server,
                    self._load_urdf(robot),
                    root_node_name="/sim",
                    mesh_color_override=(255, 140, 0, 0.6),
                )
                self._sim_t = np.asarray(rec["t"], float)
            verdict = "passed" if check.get("ok") else "failed"
            why = check.get("reason") or ""
            body = (
                f"goal reached: {check.get('reached_goal')}, fell: {check.get('fell')}, "
                f"foothold error {1000 * check.get('max_foothold_error_m', 0):.0f} mm, "
                f"slip {1000 * check.get('max_slip_m', 0):.0f} mm" + (f" — {why}" if why else "")
            )
            self._notify(
                None, f"MuJoCo check {verdict}", body, "green" if check.get("ok") else "red", None
            )
            self._update_status()
            self.set_time(self.t)

    def _pose_sim(self, t: float) -> None:
        if self._sim_urdf is None or self.check is None:
            return
        rec = self.check["recording"]
        k = int(np.clip(np.searchsorted(self._sim_t, t), 0, len(self._sim_t) - 1))
        node = self.server.scene.get_handle_by_name("/sim")
        if node is not None:
            node.position = tuple(rec["base_position"][k])
            node.wxyz = tuple(rec["base_quaternion"][k])
        q = dict(zip(rec["joint_names"], rec["joint_positions"][k], strict=False))
        names = self._sim_urdf.get_actuated_joint_names()
        self._sim_urdf.update_cfg(np.array([q.get(n, 0.0) for n in names]))

    def show_plan(self, plan: dict, revision: int | None = None, interim: bool = False) -> None:
        """Display a plan document (dict) and move the playback to its start; ``interim``:
        the anytime strategy's first plan of a job still running (the final replaces it)."""
        with self._lock:
            self.plan_interim = interim
            status = plan["status"]
            if status in ("infeasible", "error") or not plan.get("footsteps"):
                self.gui_status.content = f"**{status}**: {plan.get('message', '')}"
                self._notify(None, f"Plan {status}", _advice(plan), "red", None)
                return
            self.plan = plan
            self.plan_revision = self.revision if revision is None else revision
            self.server.scene.remove_by_name("/sim")  # a check belongs to the plan it ran
            self.check, self._sim_urdf = None, None
            self.timeline = Timeline(plan, self._robot_model())
            self._poses = None
            self._set_playing(False)
            self._sync_time_slider()
            self._draw_plan()
            self._start_reference_poses(self.timeline)
            self.set_time(0.0)
            self._update_status()
            self.scene_version += 1  # last: the scene and panel now show this plan
            if not self.timeline.planned_motion and not interim:
                self._notify(
                    None,
                    "Footsteps only",
                    "No motion stage in this plan: timing from the phases, "
                    "trunk above the feet (not planned).",
                    "yellow",
                    6,
                )

    def _start_reference_poses(self, tl: Timeline) -> None:
        """Compute the check's reference pose along ``tl`` in a background thread (about a
        second per 5 s of walk); until it is there, the robot is posed by the IK alone."""
        if tl.ref is None or self._urdf is None:
            return
        names = tuple(self._urdf.get_actuated_joint_names())

        def work() -> None:
            try:
                poses = reference_poses(tl, names)
            except Exception:  # the drawn robot falls back to the IK alone
                log.warning("reference poses not computed", exc_info=True)
                return
            with self._lock:
                if self.timeline is not tl or self._closed:
                    return
                self._poses = poses
                try:
                    self.set_time(self.t)
                except Exception:  # a server stopping under us
                    log.debug("reference pose not drawn", exc_info=True)

        threading.Thread(target=work, name="studio-reference-poses", daemon=True).start()

    def _update_status(self) -> None:
        p = self.plan
        if p is None:
            self.gui_status.content = "No plan yet: press **Plan**."
            if self.job_id is None:  # an empty bar under "No plan yet"
                self.gui_progress.value = 0.0
                self.gui_progress.animated = False
            return
        self.gui_status.content = plan_status(
            p,
            self.timeline.duration if self.timeline else 0.0,
            stale=self.plan_revision != self.revision,
            interim=self.plan_interim,
        )
        c = self.check
        if c is not None:
            verdict = "**passed**" if c.get("ok") else "**failed**"
            self.gui_status.content += (
                f"  \nMuJoCo check {verdict} (orange robot): goal {c.get('reached_goal')}, "
                f"fell {c.get('fell')}, foothold error "
                f"{1000 * c.get('max_foothold_error_m', 0):.0f} mm"
                + (f"  \n*{c['reason']}*" if c.get("reason") else "")
            )

    def _on_cancel(self, ev) -> None:
        with self._lock:
            if self.job_id is None:
                return
            self.runner.cancel(self.job_id)

    # ===================================================================== replay
    def replay_html(self, fps: float = 20.0) -> str:
        """A standalone HTML page replaying the planned motion (viser's scene serializer)."""
        with self._lock:
            tl = self.timeline
            assert tl is not None
            t_keep, playing = self.t, self.playing
            self.playing = False
            ser = self.server.get_scene_serializer()
            # the replay is for watching: the editing gizmos (start, goal, a selected region's
            # handles, a polygon being drawn) are hidden in it, and shown again after
            hidden = [
                h
                for name in EDIT_NODES
                if (h := self.server.scene.get_handle_by_name(name)) is not None and h.visible
            ]
            try:
                for h in hidden:
                    h.visible = False
                for t in np.arange(0.0, tl.duration + 1e-9, 1.0 / fps):
                    self.set_time(float(t))
                    ser.insert_sleep(1.0 / fps)
                html = ser.as_html()
            finally:
                for h in hidden:
                    h.visible = True
                self.set_time(t_keep)
                self.playing = playing
            return html

    def close(self) -> None:
        self._closed = True


def _download(client, name: str, content: bytes) -> None:
    """Save a file in the browser of the client who clicked: one click, no notice with a link
    (viser's default, ``save_immediately=False``, shows a notice to click again)."""
    client.send_file_download(name, content, save_immediately=True)


def goal_note(goal_error_m: float | None) -> str:
    """'final stance 9 cm from the goal' (mm under a centimetre); '' when not measured."""
    if goal_error_m is None:
        return ""
    e = float(goal_error_m)
    dist = f"{e * 100:.0f} cm" if e >= 0.01 else f"{e * 1000:.0f} mm"
    return f"final stance {dist} from the goal"


def plan_status(plan: dict, duration: float, *, stale: bool = False, interim: bool = False) -> str:
    """The panel's status of a shown plan (markdown): its status, steps and goal error on the
    first line (e.g. 'feasible, 84 steps in 21.0 s — final stance 9 cm from the goal'), its
    message on the next, then the solver's times."""
    st = plan["stats"]
    n = sum(1 for f in plan["footsteps"] if f["phase"] > 0)
    goal = goal_note(st.get("goal_error_m"))
    goal = f" — {goal}" if goal else ""
    if interim:
        head = (
            f"**first plan** ({st.get('first_solution_s') or 0.0:.2f} s), {n} steps{goal}; "
            "the MIQPs are improving it …"
        )
    else:
        head = f"**{plan['status']}**, {n} steps in {duration:.1f} s{goal}"
    lines = [head]
    if plan.get("message"):
        msg = plan["message"]
        lines.append(f"*{msg[:300] + (' …' if len(msg) > 300 else '')}*")
    if not interim:
        gap = f", gap {st['gap']:.1%}" if st.get("gap") is not None else ""
        margin = ""
        if plan.get("motion"):
            margin = f", min CWC margin {min(plan['motion']['cwc_margin']):.3g}"
        lines.append(
            f"{st.get('solver', '')}: footsteps {st['footstep_solve_s']:.2f} s{gap}, "
            f"motion {st['motion_solve_s']:.2f} s{margin}"
            + (" — *scenario edited since; press Plan*" if stale else "")
        )
    return "  \n".join(lines)


def _with_cursor(
    t: np.ndarray, rows: list[np.ndarray], t_now: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Insert three samples at ``t_now`` so uPlot draws a vertical 'now' line.

    uPlot gets float arrays (no nulls), so the cursor is a series on its own 0..1 scale: 0
    everywhere (the bottom edge) and 0, 1, 0 at the inserted samples (a vertical stroke). The
    data series get their interpolated values there; their knots are untouched.
    """
    t = np.asarray(t, float)
    k = int(np.searchsorted(t, t_now))
    x = np.concatenate([t[:k], [t_now] * 3, t[k:]])
    ys = []
    for r in rows:
        r = np.asarray(r, float)
        v = float(np.interp(t_now, t, r))
        ys.append(np.concatenate([r[:k], [v] * 3, r[k:]]))
    cursor = np.zeros(len(x))
    cursor[k + 1] = 1.0
    ys.append(cursor)
    return x, ys


def _advice(plan: dict) -> str:
    """What to change when a plan is infeasible or failed, from its message."""
    msg = plan.get("message", "") or plan["status"]
    tips = []
    low = msg.lower()
    if "reach" in low or "region" in low:
        tips.append("add or enlarge regions where the robot must step, or move the goal closer")
    if "footstep" in low or "horizon" in low:
        tips.append("raise Max footsteps (Robot & settings)")
    if "time" in low and "limit" in low:
        tips.append("raise the solver time limit or lower Max footsteps")
    if "friction" in low or "margin" in low or "cwc" in low:
        tips.append("raise the friction mu or make the terrain less steep")
    if not tips:
        tips.append(
            "check the goal is reachable over the regions; raise Max footsteps or the time limit"
        )
    return f"{msg}. Try: " + "; ".join(tips) + "."


def run_studio(
    port: int = 8080,
    api_port: int | None = 8000,
    scenario: str = "stepping_stones-littledog",
    host: str = "127.0.0.1",
    *,
    block: bool = True,
    runner=None,
):
    """Start the studio and the REST API on ``api_port`` (one job runner); print the address.

    ``scenario`` is a built-in name or a scenario file (e.g. a sweep's failed case): a file is
    validated first (``ScenarioError`` names the field) and listed in the scenario dropdown as
    ``file: NAME``.

    With ``block=False`` returns ``(server, studio, runner)`` for tests and embedding.
    """
    doc: str | dict = scenario
    label = None
    if scenario not in builtin.names():
        from app.io import load_scenario

        doc = _json_dict(load_scenario(scenario))  # a file (or a ScenarioError naming it)
        label = f"file: {Path(scenario).name}"
    if runner is None:
        from app.jobs import JobRunner
        from app.warm import WARM_ENV

        # the runner's fork server compiles this scenario's stage-1 problems before the first
        # job (app/warm.py): replans after moving start or goal then compile nothing
        if label is None:
            os.environ.setdefault(WARM_ENV, scenario)
        runner = JobRunner(max_workers=2)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    studio = Studio(server, runner, doc, label=label)
    api_note, api = "", None
    if api_port is not None:
        from app import server as rest

        api = rest.start_server_thread(rest.create_app(runner), host=host, port=api_port)
        api_note = f"; REST API on {api.url}"
    print(f"legstudio studio: open http://{host}:{port} in a browser{api_note}", flush=True)
    if not block:
        return server, studio, runner
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        studio.close()
        server.stop()
        if api is not None:
            api.stop()
        if hasattr(runner, "shutdown"):
            runner.shutdown()
    return None
