"""The planning studio in the browser (viser 1.1.1): edit terrain, plan, watch the robot walk.

``legstudio studio`` runs :func:`run_studio` (:mod:`app.studio.server`): a viser server on
``port`` and the REST API on ``api_port`` in one process, sharing one
:class:`app.jobs.JobRunner`, so a long solve never blocks either. The document lives in one
:class:`Studio` per server: every browser sees the same scenario, plan
and job in the shared scene and panel. What a browser chooses to look at is its own
:class:`app.studio.view.ClientView`: layers, camera, legend, its selected region
(:class:`app.studio.selection.Selection`) and its playback time
(:class:`app.studio.playhead.Playhead`). All state changes go through ``Studio._lock``.

:class:`Studio` is a façade over one part per concern (docs/studio.md): ``panel``,
``scenario_io`` (with ``history``: undo / redo), ``terrain_edit`` (with ``selection``),
``poses`` (start and goal), ``readout`` (click read-outs), ``terrain_file``, ``layers``,
``robot``, ``plots``, ``playback`` (with ``playhead``), ``jobs``, ``replay``, ``view``. The
geometry, colours and playback are pure functions in :mod:`app.studio_scene` and
:mod:`app.studio_timeline`; the drawn robot takes the MuJoCo check's reference pose
(:func:`app.studio_timeline.reference_poses`, computed in the background when a plan arrives)
and, until it is there, the check's leg IK (:class:`robots.ik.LegIK`) of the played feet;
the parts only wire them to viser.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import viser

from app.io import parse_scenario
from app.studio.base import StudioBase, json_dict
from app.studio.history import History
from app.studio.jobs import JobsMixin
from app.studio.layers import FOOTHOLD_RADIUS, LAYERS, LayersMixin
from app.studio.panel import NOTE_CHARS, PanelMixin
from app.studio.playback import (
    CONE_HEIGHT,
    FORCE_LENGTH_PER_WEIGHT,
    FPS,
    PLAY_BUTTON,
    PlaybackMixin,
)
from app.studio.playhead import Playhead
from app.studio.plots import PLOT_HZ, Plots, _with_cursor
from app.studio.poses import PosesMixin
from app.studio.readout import ReadoutMixin
from app.studio.replay import EDIT_NODES, ReplayMixin
from app.studio.robot import DrawnRobot, RobotMixin
from app.studio.scenario_io import ScenarioMixin, _download
from app.studio.selection import Selection
from app.studio.server import run_studio
from app.studio.status import _advice, goal_note, plan_status
from app.studio.terrain_edit import TerrainEditMixin
from app.studio.terrain_file import TerrainFileMixin
from app.studio.view import ViewMixin
from app.studio_timeline import Timeline
from terrains import scenarios as builtin

__all__ = [
    "CONE_HEIGHT",
    "EDIT_NODES",
    "FOOTHOLD_RADIUS",
    "FORCE_LENGTH_PER_WEIGHT",
    "FPS",
    "LAYERS",
    "NOTE_CHARS",
    "PLAY_BUTTON",
    "PLOT_HZ",
    "Plots",
    "Studio",
    "_advice",
    "_download",
    "_with_cursor",
    "goal_note",
    "plan_status",
    "run_studio",
]


class Studio(
    PanelMixin,
    ScenarioMixin,
    TerrainEditMixin,
    PosesMixin,
    ReadoutMixin,
    TerrainFileMixin,
    LayersMixin,
    RobotMixin,
    PlaybackMixin,
    JobsMixin,
    ReplayMixin,
    ViewMixin,
    StudioBase,
):
    """One studio per viser server: the shared state and its scene/panel.

    Args:
        server: the viser server to draw into.
        runner: a job runner with ``submit(kind, payload, on_update=) -> id``, ``get(id)``,
            ``cancel(id)`` (see :mod:`app.jobs`).
        scenario: a built-in scenario name or a scenario document.
        label: the scenario dropdown's entry for a document opened from a file.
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
        self.scenario_model = parse_scenario(doc)  # the typed document (planner.scenario)
        self.scenario: dict = json_dict(self.scenario_model)  # the same, as its JSON dict
        self.history = History()  # undo / redo of its edits (app/studio/history.py)
        self.plan: dict | None = None
        self.plan_scenario: dict | None = None  # the scenario the shown plan was made for
        self.timeline: Timeline | None = None
        self.job_id: str | None = None
        self.job_kind = "plan"
        self._early_update = None  # a progress report that came before submit() returned
        self._interim_shown: str | None = None  # the job whose first plan is drawn
        self.plan_interim = False  # the plan drawn is a first plan still being improved
        self.check: dict | None = None  # the MuJoCo check of the shown plan
        self.job_started = 0.0
        #: the last uploaded scenario (its dropdown entry, the document), while it is loaded
        self._uploaded: tuple[str, dict] | None = None
        if label is not None and isinstance(scenario, dict):
            self._uploaded = (label, doc)  # a file opened from the command line
        self.drawing: list[list[float]] | None = None
        self.draw_plane: tuple[np.ndarray, float] | None = None
        self.surface = None  # an uploaded terrain file's source (app/studio/terrain_file.py)
        self.growing = False
        self._surface_drawn = None
        self.layers = {name: True for name in LAYERS}  # a new browser's layers, the replay's
        self.views = {}  # each connected browser's own view (app/studio/view.py)
        self.drawn = DrawnRobot(server)  # the plan's and the check's robots (app/studio/robot.py)
        self.notices: list[tuple[str, str]] = []  # the last notifications (title, body)
        self._region_nodes: list[Any] = []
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
        # the studio's own view (the Python API's, the tests', the replay's): widgets hidden,
        # nodes in the shared scene; each browser gets its own (app/studio/view.py)
        self.playhead = Playhead(self, server, self.layers)
        self.selection = Selection(self, server, shown=False)
        self._wire_scenario()
        self._wire_poses()
        self._wire_terrain()
        self._wire_terrain_file()
        self._wire_jobs()
        self._start_views(self._view_order)  # a View folder per browser
        with self._lock:
            self._redraw_all()
        self._player = threading.Thread(target=self._play_loop, name="studio-playback", daemon=True)
        self._player.start()

    def close(self) -> None:
        self._closed = True
