"""What the studio's parts share: the state of one :class:`app.studio.Studio` (typed here,
set in its ``__init__``) and the methods one part calls on another.

The parts (``panel``, ``scenario_io``, ``terrain_edit``, ``terrain_file``, ``layers``,
``robot``, ``playback``, ``jobs``, ``replay``, ``view``) are mixins of
:class:`app.studio.Studio`; each owns the methods of one concern. Three are objects of their
own, their state separable from the rest: the plots (:class:`app.studio.plots.Plots`: widgets,
series, refresh timing), the drawn robots (:class:`app.studio.robot.DrawnRobot`: models, leg
IK, reference poses, the check's recording) and each browser's view
(:class:`app.studio.view.ClientView`: layers shown, camera, legend, with its
:class:`app.studio.selection.Selection` and :class:`app.studio.playhead.Playhead`).
"""

from __future__ import annotations

import json
import threading
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

if TYPE_CHECKING:
    from app.studio.history import History
    from app.studio.playhead import Playhead
    from app.studio.robot import DrawnRobot
    from app.studio.selection import Selection
    from app.studio.surface import TerrainSource
    from app.studio_timeline import Timeline
    from planner.scenario import Scenario
    from terrains.region import ConvexRegion


def json_dict(doc: Any) -> dict:
    """A pydantic document as its JSON dict (a dict passes through)."""
    return json.loads(doc.model_dump_json()) if hasattr(doc, "model_dump_json") else doc


class QuietWidgets:
    """Widgets set from code without their ``on_update`` handlers acting on it: each handler
    returns early while ``_suppress`` (the studio's panel, each view's playhead and
    selection)."""

    _suppress: bool = False

    def _quiet_set(self, handle, value) -> None:
        self._suppress = True
        try:
            handle.value = value
        finally:
            self._suppress = False


class StudioBase(QuietWidgets):
    """The shared state of a studio (all of it changed under ``_lock``)."""

    server: viser.ViserServer
    runner: Any  # app.jobs.JobRunner or a test's fake: submit / get / cancel
    _lock: threading.RLock
    # ----- the document
    scenario: dict  # the scenario document (validated JSON dict)
    scenario_model: Scenario  # the same document, typed (what the undo history keeps)
    history: History  # undo / redo of the scenario's edits (app/studio/history.py)
    revision: int  # bumped on every scenario edit
    _uploaded: tuple[str, dict] | None  # the uploaded file's dropdown entry and document
    # ----- the shown plan and check
    plan: dict | None
    plan_revision: int  # the scenario revision the shown plan was made for
    plan_interim: bool  # the plan drawn is a first plan still being improved
    timeline: Timeline | None
    check: dict | None  # the MuJoCo check of the shown plan
    scene_version: int  # bumped every time the plan layers are redrawn
    # ----- jobs
    job_id: str | None
    job_kind: str  # "plan" or "check"
    job_started: float  # [s] time.monotonic() at submit
    jobs_handled: int  # jobs whose outcome has been shown
    _early_update: Any
    _interim_shown: str | None
    # ----- the views: the studio's own (the API's, the replay's) and each browser's
    playhead: Playhead  # the studio's own playback (its t, playing, widgets: properties)
    selection: Selection  # the studio's own selected region (selected, gui_sel, …)
    _closed: bool
    # ----- terrain editing
    drawing: list[list[float]] | None  # the vertices [m] of a region being drawn
    draw_plane: tuple[np.ndarray, float] | None  # (normal, offset) of the drawn region
    _region_nodes: list[Any]
    # ----- terrain from a file (app/studio/terrain_file.py)
    surface: TerrainSource | None  # the uploaded terrain file the scenario refers to
    growing: bool  # a click on the surface grows a region
    _surface_drawn: tuple[str, str] | None  # the (sha256, name) of the surface drawn
    # ----- robots and plots
    layers: dict[str, bool]  # the layers shown to a new browser (and in a replay)
    views: dict[int, Any]  # each browser's own view (app.studio.view.ClientView) by client id
    notices: list[tuple[str, str]]  # the last notifications (title, body)
    drawn: DrawnRobot  # the plan's and the check's robots (app/studio/robot.py)
    _view_order: float  # where each browser's View folder sits in the panel
    # ----- the panel's widgets (server-wide: every browser sees the same document)
    gui_title: Any
    gui_undo: Any
    gui_redo: Any
    cmd_undo: Any  # keyboard shortcuts (viser commands): Ctrl+Z, Ctrl+Shift+Z, Esc
    cmd_redo: Any
    cmd_escape: Any
    gui_pose_boxes: dict[tuple[str, str], Any]  # ("start" | "goal", "x" | "y" | "yaw")
    gui_pose_check: Any  # which stance is off the regions
    gui_playback_folder: Any  # the shared folders each view adds its own widgets to
    gui_terrain_folder: Any
    gui_plots_folder: Any
    gui_scenario: Any
    gui_upload: Any
    gui_dl_scenario: Any
    gui_dl_plan: Any
    gui_dl_replay: Any
    gui_plan: Any
    gui_cancel: Any
    gui_check: Any
    gui_progress: Any
    gui_status: Any
    gui_draw: Any
    gui_finish: Any
    gui_abort: Any
    gui_draw_info: Any
    gui_tf_resolution: Any
    gui_tf_origin: Any
    gui_tf_min_height: Any
    gui_tf_z_scale: Any
    gui_tf_upload: Any
    gui_resegment: Any
    gui_grow: Any
    gui_grow_stop: Any
    gui_tf_info: Any
    gui_dl_terrain: Any
    gui_robot: Any
    gui_friction: Any
    gui_auto_horizon: Any
    gui_horizon: Any
    gui_costs: dict[str, Any]
    gui_solver: Any
    gui_auto_time: Any
    gui_time_limit: Any
    gui_gap: Any
    gui_motion_on: Any
    gui_swing: Any
    gui_dt: Any

    if TYPE_CHECKING:  # what one part calls on another (defined in the part named)

        @property
        def t(self) -> float: ...  # playback: the studio's own playhead's time [s]

        def _notify(  # panel
            self, client, title: str, body: str, color: str = "red", seconds: float | None = 12.0
        ) -> None: ...
        def _builtin_name(self) -> str: ...  # panel
        def _sync_settings_gui(self) -> None: ...  # panel
        def _set_scenario(  # scenario_io
            self,
            doc: dict,
            client=None,
            *,
            what: str = "edit",
            new_document: bool = False,
            key: str | None = None,
            record: bool = True,
        ) -> bool: ...
        def _sync_history_gui(self) -> None: ...  # scenario_io
        def _sync_pose_boxes(self, note: bool = True) -> None: ...  # poses
        def _build_pose_boxes(self, gui) -> None: ...  # poses
        def region_objects(self) -> list[ConvexRegion]: ...  # terrain_edit
        def _select(self, index: int | None) -> None: ...  # terrain_edit
        def _selections(self) -> list[Selection]: ...  # terrain_edit
        def _selection_of(self, client) -> Selection: ...  # terrain_edit
        def _refresh_selections(self) -> None: ...  # terrain_edit
        def _edit_copy(self) -> dict: ...  # terrain_edit
        def _stop_drawing(self) -> None: ...  # terrain_edit
        def _on_region_click(self, ev, index: int) -> None: ...  # terrain_edit
        def _on_start_goal(self, ev, which: str) -> None: ...  # poses
        def _on_foothold_click(self, ev, leg: str) -> None: ...  # readout
        def _region_readout(self, client, index: int) -> None: ...  # readout
        def _build_terrain_file_gui(self, gui) -> None: ...  # terrain_file
        def _sync_surface(self) -> None: ...  # terrain_file
        def slope_coloured(self) -> bool: ...  # terrain_file
        def stop_growing(self) -> None: ...  # terrain_file
        def load_document(self, doc: dict, client=None, *, what: str = "load") -> bool: ...
        def _redraw_all(self) -> None: ...  # layers
        def _draw_terrain(self) -> None: ...  # layers
        def _draw_start_goal(self) -> None: ...  # layers
        def _ground_z(self, xy) -> float: ...  # layers
        def _clear_plan(self) -> None: ...  # layers
        def _draw_plan(self) -> None: ...  # layers
        def _robot_model(self) -> Any: ...  # robot
        def _ensure_robot(self, robot) -> None: ...  # robot
        def _pose_robot_at_start(self) -> None: ...  # robot
        def _start_reference_poses(self, tl: Timeline) -> None: ...  # robot
        def set_time(self, t: float) -> None: ...  # playback
        def _playheads(self) -> list[Playhead]: ...  # playback
        def _set_playing(self, playing: bool) -> None: ...  # playback
        def _playhead_of(self, client) -> Playhead: ...  # playback
        def _sync_time_slider(self) -> None: ...  # playback
        def _update_status(self) -> None: ...  # jobs
        def request_check(self, client=None) -> str | None: ...  # jobs
        def replay_html(  # replay
            self, fps: float = 20.0, layers: dict[str, bool] | None = None
        ) -> str: ...
        def _frame_camera(self, client=None) -> None: ...  # view
        def _camera_view(self) -> tuple[np.ndarray, np.ndarray]: ...  # view
        def _update_views(self) -> None: ...  # view
        def robot_base(self) -> np.ndarray | None: ...  # view
