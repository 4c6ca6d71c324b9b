"""The control panel: the document's widgets (shared by every browser) and notifications.

Each view's own widgets (Playback, Selected region, plots, View) are added by its parts
into the shared folders made here (app/studio/playhead.py, selection.py, view.py)."""

from __future__ import annotations

import logging

import viser

import robots
from app.studio.base import StudioBase
from planner.scenario import MAX_FOOTSTEPS
from terrains import scenarios as builtin

log = logging.getLogger(__name__)

#: notifications longer than this are cut (at a word)
NOTE_CHARS = 320


class PanelMixin(StudioBase):
    """The control panel: its widgets (shared by every browser) and notifications."""

    # ===================================================================== panel
    def _build_gui(self) -> None:
        """The shared panel's widgets; each part wires its own (``_wire_*``)."""
        gui = self.server.gui
        self.gui_title = gui.add_markdown("**legstudio** — footstep, gait and CWC motion planning")
        # undo / redo of the scenario's edits (app/studio/history.py): enabled when they can
        self.gui_undo = gui.add_button(
            "Undo", icon=viser.Icon.ARROW_BACK_UP, disabled=True, hint="Undo the last scenario edit"
        )
        self.gui_redo = gui.add_button(
            "Redo", icon=viser.Icon.ARROW_FORWARD_UP, disabled=True, hint="Redo what was undone"
        )
        # keyboard shortcuts (viser's command palette, Ctrl+K; not while typing in a box);
        # space and Delete are each browser's own (app/studio/playhead.py, selection.py)
        self.cmd_undo = gui.add_command(
            "Undo", hotkey="Z", modifier="cmd/ctrl", icon=viser.Icon.ARROW_BACK_UP, disabled=True
        )
        self.cmd_redo = gui.add_command(
            "Redo",
            hotkey="Z",
            modifier="cmd/ctrl+shift",
            icon=viser.Icon.ARROW_FORWARD_UP,
            disabled=True,
        )
        self.cmd_escape = gui.add_command(
            "Discard the drawing / stop growing", hotkey="escape", icon=viser.Icon.X
        )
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
        # each view's Play, time and speed (app/studio/playhead.py) go in this folder
        self.gui_playback_folder = gui.add_folder("Playback")
        # each view's "Selected region" folder (app/studio/selection.py) goes last in it
        with gui.add_folder("Terrain") as self.gui_terrain_folder:
            self.gui_draw = gui.add_button("Draw region", icon=viser.Icon.POLYGON)
            self.gui_finish = gui.add_button("Finish region", icon=viser.Icon.CHECK, disabled=True)
            self.gui_abort = gui.add_button("Discard drawing", icon=viser.Icon.TRASH, disabled=True)
            self.gui_draw_info = gui.add_markdown("Click a region to select it.")
            self._build_terrain_file_gui(gui)  # upload a heightmap or mesh, grow regions
        self._build_pose_boxes(gui)  # start and goal x, y, yaw (app/studio/poses.py)
        with gui.add_folder("Robot & settings", expand_by_default=False):
            s = self.scenario
            self.gui_robot = gui.add_dropdown("Robot", robots.available(), initial_value=s["robot"])
            self.gui_friction = gui.add_number(
                "Friction mu", s["friction"], min=0.01, max=10.0, step=0.05
            )
            auto = s["max_footsteps"] is None  # null: the planner sizes it from the route
            self.gui_auto_horizon = gui.add_checkbox(
                "Automatic horizon", auto,
                hint="max_footsteps null: as many steps as the trunk's route needs (the "
                "slider shows the last plan's)",
            )  # fmt: skip
            self.gui_horizon = gui.add_slider(
                "Max footsteps", 1, MAX_FOOTSTEPS, 1, s["max_footsteps"] or 24, disabled=auto
            )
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
                limit = s["solver"].get("time_limit_s")  # null: the planner sizes it
                self.gui_auto_time = gui.add_checkbox(
                    "Automatic time limit", limit is None,
                    hint="time_limit_s null: stage 1's budget from the robot and the route",
                )  # fmt: skip
                self.gui_time_limit = gui.add_number(
                    "Time limit [s]", limit or 30.0, min=0.1, max=3600.0, disabled=limit is None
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
        # a browser's plots are in a panel of their own (app/studio/plots.py); the studio's
        # own (never shown) go in this hidden folder
        self.gui_plots_folder = gui.add_folder("Plots", visible=False)
        self._view_order = self.gui_plots_folder.order - 0.5  # each browser's View folder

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

    def _sync_settings_gui(self) -> None:
        s = self.scenario
        pairs = [
            (self.gui_robot, s["robot"]),
            (self.gui_friction, s["friction"]),
            (self.gui_auto_horizon, s["max_footsteps"] is None),
            (self.gui_horizon, s["max_footsteps"] or self.gui_horizon.value),
            (self.gui_solver, s["solver"]["name"]),
            (self.gui_auto_time, s["solver"].get("time_limit_s") is None),
            (self.gui_time_limit, s["solver"].get("time_limit_s") or self.gui_time_limit.value),
            (self.gui_gap, s["solver"]["mip_gap"]),
            (self.gui_motion_on, s["motion"]["enabled"]),
            (self.gui_swing, s["motion"]["swing_duration"]),
            (self.gui_dt, s["motion"]["dt"]),
        ]
        pairs += [(h, s["costs"][k]) for k, h in self.gui_costs.items()]
        for h, v in pairs:
            if h.value != v:
                h.value = v
        self.gui_horizon.disabled = s["max_footsteps"] is None
        self.gui_time_limit.disabled = s["solver"].get("time_limit_s") is None
