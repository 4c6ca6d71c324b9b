"""Scenario documents in and out: pick a built-in, upload, download, settings; every edit
through one place (validation, undo history, redraw)."""

from __future__ import annotations

import copy
import json
import logging

import numpy as np

import robots
from app.io import parse_scenario
from app.studio.base import StudioBase, json_dict
from planner.errors import ScenarioError
from terrains import scenarios as builtin

log = logging.getLogger(__name__)


class ScenarioMixin(StudioBase):
    """Scenario documents in and out: pick a built-in, upload, download, settings."""

    def _wire_scenario(self) -> None:
        self.gui_scenario.on_update(self._on_pick_scenario)
        self.gui_undo.on_click(lambda ev: self.undo(ev.client))
        self.gui_redo.on_click(lambda ev: self.redo(ev.client))
        self.cmd_undo.on_trigger(lambda ev: self.undo(ev.client))
        self.cmd_redo.on_trigger(lambda ev: self.redo(ev.client))
        self.gui_upload.on_upload(self._on_upload)
        self.gui_dl_scenario.on_click(self._on_download_scenario)
        self.gui_dl_plan.on_click(self._on_download_plan)
        self.gui_dl_replay.on_click(self._on_download_replay)
        for h in (
            self.gui_robot,
            self.gui_friction,
            self.gui_auto_horizon,
            self.gui_horizon,
            self.gui_solver,
            self.gui_auto_time,
            self.gui_time_limit,
            self.gui_gap,
            self.gui_motion_on,
            self.gui_swing,
            self.gui_dt,
            *self.gui_costs.values(),
        ):
            h.on_update(self._on_settings)

    # ===================================================================== scenario edits
    def _set_scenario(
        self,
        doc: dict,
        client=None,
        *,
        what: str = "edit",
        new_document: bool = False,
        key: str | None = None,
        record: bool = True,
    ) -> bool:
        """Validate and adopt a new scenario; refuse with a notification naming the field.

        An edit is recorded for Undo (``what`` it was; edits with the same ``key`` in quick
        succession are one step, :class:`app.studio.history.History`) unless ``record`` is
        False (an undo or redo itself). ``new_document`` (a built-in picked, a file
        uploaded): nothing of the old one stays, no selection (panel, Delete, gizmos), no
        drawing in progress, no plan, no undo history; all redrawn.
        """
        try:
            model = parse_scenario(doc)
        except ScenarioError as e:
            self._notify(client, f"Scenario {what} refused", f"{e.field}: {e.reason}")
            return False
        new = json_dict(model)
        with self._lock:
            robot_changed = new["robot"] != self.scenario["robot"]
            before, self.scenario_model = self.scenario_model, model
            self.scenario = new
            self.revision += 1
            if new_document:
                self.history.clear()
                self._sync_history_gui()
                if self.drawing is not None:
                    self._stop_drawing()
                self._select(None)
                self._redraw_all()
                self._sync_settings_gui()
                self._sync_pose_boxes()
                return True
            if record:
                self.history.record(before, what, key)
                self._sync_history_gui()
            self._draw_terrain()  # each view's selected region follows (or goes)
            self._draw_start_goal()
            if robot_changed or self.plan is None:
                self._clear_plan()
                self._pose_robot_at_start()
            self._sync_settings_gui()
            self._sync_pose_boxes()
            self._update_status()
        return True

    # ----------------------------------------------------------------- undo / redo
    def undo(self, client=None) -> bool:
        """Bring back the scenario before the last edit (False: nothing to undo)."""
        return self._step_history(client, redo=False)

    def redo(self, client=None) -> bool:
        """Bring back the scenario the last undo replaced (False: nothing to redo)."""
        return self._step_history(client, redo=True)

    def _step_history(self, client, *, redo: bool) -> bool:
        with self._lock:
            if self.drawing is not None:
                self._stop_drawing()  # as Esc: the polygon being drawn goes first
            step = (self.history.redo if redo else self.history.undo)(self.scenario_model)
            if step is None:
                return False
            doc, what = step
            verb = "redo" if redo else "undo"
            ok = self._set_scenario(json_dict(doc), client, what=f"{verb} of {what}", record=False)
            self._sync_history_gui()
            return ok

    def _sync_history_gui(self) -> None:
        """Undo and Redo say what they would do, and are enabled only when they can."""
        h = self.history
        for button, cmd, verb, what in (
            (self.gui_undo, self.cmd_undo, "Undo", h.undo_what()),
            (self.gui_redo, self.cmd_redo, "Redo", h.redo_what()),
        ):
            label = verb if what is None else f"{verb} {what}"
            if button.label != label:
                button.label = label
                cmd.label = label
            if button.disabled != (what is None):
                button.disabled = what is None
                cmd.disabled = what is None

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
        ref = self.scenario.get("terrain")
        if ref is not None:  # the check finds the surface next to the scenario file
            self._notify(
                ev.client,
                "Keep the terrain file with it",
                f"{ref['file']} must sit next to {self.scenario['name']}.json (the same "
                "folder): legstudio check finds the surface there (sha256 checked), else it "
                "checks on the regions.",
                "blue",
                seconds=10,
            )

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
            view = self.views.get(ev.client.client_id) if hasattr(ev.client, "client_id") else None
            html = self.replay_html(layers=None if view is None else view.layers)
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
        auto = bool(self.gui_auto_horizon.value)
        s["max_footsteps"] = None if auto else int(self.gui_horizon.value)
        self.gui_horizon.disabled = auto
        if not auto:  # the slider's value is the horizon (no longer the last plan's)
            self.gui_horizon.label = "Max footsteps"
        for k, h in self.gui_costs.items():
            s["costs"][k] = float(h.value)
        auto_time = bool(self.gui_auto_time.value)
        self.gui_time_limit.disabled = auto_time
        s["solver"].update(
            name=self.gui_solver.value,
            time_limit_s=None if auto_time else float(self.gui_time_limit.value),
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
        if not self._set_scenario(s, ev.client, what="setting", key="settings"):
            self._sync_settings_gui()
        elif swing != float(self.gui_swing.value):
            self.gui_swing.value = swing


def _download(client, name: str, content: bytes) -> None:
    """Save a file in the browser of the client who clicked: one click, no notice with a link
    (viser's default, ``save_immediately=False``, shows a notice to click again)."""
    client.send_file_download(name, content, save_immediately=True)
