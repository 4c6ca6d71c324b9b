"""One view's playback: its time, play state and speed, its widgets, and what is drawn at
that time (the robot, the CoM now, cones and forces, the check's robot, the plot cursors).

Every browser has its own :class:`Playhead` (``client.gui`` widgets inside the shared
Playback folder, ``client.scene`` nodes that shadow the shared ones of the same names), so
one viewer scrubbing or playing does not move another's robot or slider. The studio keeps
one more at server scope, :attr:`app.studio.Studio.playhead`: the one the Python API
(``studio.set_time``), the tests and the standalone replay drive; its widgets are hidden and
its nodes are the shared scene's (what the replay records; a browser never shows them, its
own nodes are drawn in their place).
"""

from __future__ import annotations

import logging

import numpy as np
import viser

from app import studio_scene as geo
from app.studio.base import QuietWidgets
from app.studio.compare import foothold_errors
from app.studio.layers import COM_COLOR, CONE_COLOR
from app.studio.plots import Plots
from app.studio.robot import DrawnRobot
from app.studio_gait import GaitDiagram, gait_diagram, step_time

log = logging.getLogger(__name__)

#: force arrows: metres per newton of contact force (scaled by robot weight at draw time)
FORCE_LENGTH_PER_WEIGHT = 0.25  # an arrow carrying the full weight is 0.25 m long
#: drawn height of the friction cones [m]
CONE_HEIGHT = 0.035
#: the Play/Pause button while paused (False) and while playing (True): label and icon
PLAY_BUTTON = {
    False: ("Play", viser.Icon.PLAYER_PLAY),
    True: ("Pause", viser.Icon.PLAYER_PAUSE),
}
#: the nodes a playhead draws at its time (a browser's own, shadowing the shared ones)
NOW_NODES = ("/plan/now/com", "/plan/now/cones", "/plan/now/forces")
#: the layers with nodes of a playhead's own (by layer name)
OWN_ROOTS = {
    "robot": ("/robot",),
    "MuJoCo check": ("/sim",),
    "CoM path": ("/plan/now/com",),
    "cones & forces": ("/plan/now/cones", "/plan/now/forces"),
}
SPEEDS = ("0.25x", "0.5x", "1x", "2x", "4x")
#: the step buttons: label -> (direction, icon, hint, key; the arrows move viser's camera)
STEP_BUTTONS = {
    "Previous step": (
        -1,
        viser.Icon.PLAYER_TRACK_PREV,
        "Back to the previous touch-down (Page Up)",
        "pageup",
    ),
    "Next step": (
        +1,
        viser.Icon.PLAYER_TRACK_NEXT,
        "On to the next touch-down (Page Down)",
        "pagedown",
    ),
}


class Playhead(QuietWidgets):
    """The playback of one view.

    Args:
        studio: the studio (its document: timeline, plan, scenario; the shared folders).
        target: where the widgets and nodes go: the viser server (the studio's own playhead)
            or a client handle (a browser's).
        layers: the view's layer choice (name -> shown), read at each draw.
        client: the browser's client handle; None for the studio's own playhead, whose
            widgets are hidden and whose robot is ``studio.drawn``.
    """

    def __init__(self, studio, target, layers: dict[str, bool], client=None):
        self.studio, self.target, self.layers, self.client = studio, target, layers, client
        self.own_scope = client is not None  # nodes in a browser's own scope
        self.drawn: DrawnRobot = DrawnRobot(target) if self.own_scope else studio.drawn
        self.t = 0.0  # [s]
        self.playing = False
        self.speed = 1.0
        self.loop = True  # playing past the end starts again at 0 (else it stops there)
        self.timeline = None  # the studio's timeline this playhead last showed
        self.gait: GaitDiagram | None = None  # the gait diagram of that timeline
        self.check: dict | None = None  # the studio's check whose errors the plots show
        gui, shown = target.gui, self.own_scope
        with studio.gui_playback_folder:
            self.gui_play = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY, visible=shown)
            self.gui_time = gui.add_slider(
                "Time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0, visible=shown
            )
            self.gui_steps = {
                label: gui.add_button(label, icon=icon, hint=hint, visible=shown)
                for label, (_, icon, hint, _key) in STEP_BUTTONS.items()
            }
            self.gui_speed = gui.add_dropdown("Speed", SPEEDS, initial_value="1x", visible=shown)
            self.gui_loop = gui.add_checkbox(
                "Loop", True, hint="Start again at 0 after the end", visible=shown
            )
            self.gui_pose_note = gui.add_markdown("", visible=shown)
        with studio.gui_plots_folder:
            self.plots = Plots(gui, shown=shown, on_scrub=self.set_time)
        if self.own_scope:  # space plays or pauses this browser (not while typing in a box)
            self.cmd_play = gui.add_command(
                "Play / pause", hotkey="space", icon=viser.Icon.PLAYER_PLAY
            )
            self.cmd_play.on_trigger(self._on_play)
            self.cmd_steps = {  # Page Up / Page Down step this browser
                label: gui.add_command(label, hotkey=key, icon=icon)
                for label, (_, icon, _hint, key) in STEP_BUTTONS.items()
            }
            for label, c in self.cmd_steps.items():
                c.on_trigger(lambda ev, d=STEP_BUTTONS[label][0]: self._on_step(ev, d))
        self.gui_play.on_click(self._on_play)
        self.gui_time.on_update(self._on_time)
        self.gui_speed.on_update(self._on_speed)
        self.gui_loop.on_update(self._on_loop)
        for label, h in self.gui_steps.items():
            h.on_click(lambda ev, d=STEP_BUTTONS[label][0]: self._on_step(ev, d))

    # ----------------------------------------------------------------- widgets
    def _on_time(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        self.set_time(float(self.gui_time.value))

    def _on_speed(self, ev) -> None:
        self.speed = float(self.gui_speed.value.rstrip("x"))

    def _on_loop(self, ev) -> None:
        self.loop = bool(self.gui_loop.value)

    def _on_step(self, ev, direction: int) -> None:
        st = self.studio
        with st._lock:
            if st.timeline is None:
                st._notify(ev.client, "Nothing to step through", "Press Plan first.", "yellow", 4)
                return
            self.step(direction)

    def step(self, direction: int) -> float:
        """Pause and jump to the next (``direction`` > 0) or previous (< 0) touch-down of
        the shown plan (the end or the start past the last or first); returns the time [s]."""
        tl = self.studio.timeline
        if tl is None:
            return self.t
        if tl is not self.timeline:
            self.sync_slider()
        assert self.gait is not None
        if self.playing:
            self.set_playing(False)
        self.set_time(step_time(self.gait.touchdowns_s(), self.t, direction, tl.duration))
        return self.t

    def _on_play(self, ev) -> None:
        st = self.studio
        with st._lock:
            if st.timeline is None:
                st._notify(ev.client, "Nothing to play", "Press Plan first.", "yellow", 4)
                return
            if not self.playing and self.t >= st.timeline.duration - 1e-6:
                self.t = 0.0
            self.set_playing(not self.playing)

    def set_playing(self, playing: bool) -> None:
        """Play or pause; the button's label and icon always say what a click does."""
        self.playing = playing
        label, icon = PLAY_BUTTON[playing]
        with self.studio.server.atomic():  # one update: never a pause icon beside "Play"
            if self.gui_play.icon != icon:
                self.gui_play.icon = icon
            if self.gui_play.label != label:
                self.gui_play.label = label

    def sync_slider(self) -> None:
        """Follow the studio's shown plan: a new plan starts this view at 0, paused; the
        slider spans the plan (0 .. its duration); without one it is disabled."""
        tl = self.studio.timeline
        if tl is not self.timeline:
            self.timeline = tl
            self.t = 0.0
            if self.own_scope:  # a read-out of the old plan's foothold goes with it
                self.target.scene.remove_by_name("/pick")
            if self.playing:
                self.set_playing(False)
            self.gait = None if tl is None else gait_diagram(tl)
            self.check = None  # the plots start without one (sync_check adds it)
            if tl is None:
                self.plots.hide()
                self._clear_now()
            else:
                assert self.gait is not None
                self.plots.show(tl, 0.0, self.gait)
        top = max(round(tl.duration, 2), 0.01) if tl is not None else 1.0
        self.t = min(self.t, tl.duration) if tl is not None else 0.0
        self._quiet_set(self.gui_time, round(min(self.t, top), 2))
        if self.gui_time.max != top:
            self.gui_time.max = top
        if self.gui_time.disabled != (tl is None):
            self.gui_time.disabled = tl is None

    def _clear_now(self) -> None:
        scene = self.target.scene
        for name in NOW_NODES:
            if self.own_scope:  # an empty stand-in: the shared node of that name stays hidden
                scene.add_frame(name, show_axes=False, visible=False)
            else:
                scene.remove_by_name(name)

    # ----------------------------------------------------------------- the robot
    def sync_robot(self) -> None:
        """A browser's robots follow the studio's: the same model, reference poses and check
        recording (the studio's own playhead uses the studio's robots themselves)."""
        if not self.own_scope:
            return
        src, mine, st = self.studio.drawn, self.drawn, self.studio
        if src.robot_id is not None and mine.robot_id != src.robot_id:
            mine.ensure(st._robot_model(), self.layers["robot"])
        if mine.poses is not src.poses:
            mine.poses = src.poses
        if mine._rec is not src._rec:
            if src._rec is None:
                mine.clear_sim()
            else:
                mine.show_sim(st._robot_model(), src._rec, self.layers["MuJoCo check"])

    def sync_check(self) -> None:
        """The plots follow the studio's check: its per-leg foothold errors after a check,
        none without one (a new plan drops its check)."""
        check, tl = self.studio.check, self.studio.timeline
        if check is self.check:
            return
        self.check = check
        if check is None or tl is None:
            self.plots.set_check(None)
            return
        names = {th.get("name"): th for th in check.get("thresholds") or []}
        limit = names.get("foothold_error_m", {}).get("limit")
        self.plots.set_check(
            foothold_errors(check, tl.legs),
            tl.duration,
            None if limit is None else 1000.0 * float(limit),
        )

    def set_pose_note(self, note: str | None) -> None:
        if note is not None and self.gui_pose_note.content != note:
            self.gui_pose_note.content = note

    def pose_at_start(self) -> None:
        """The robot standing at the scenario's start (no plan)."""
        st = self.studio
        robot = st._robot_model()
        self.sync_robot()
        s = st.scenario["start"]
        feet = robot.nominal_stance_W(s["xy"], s["yaw"])
        for f in feet:
            f[2] = st._ground_z(f[:2])
        base = np.array([s["xy"][0], s["xy"][1], float(np.mean(feet[:, 2])) + robot.nominal_height])
        self.set_pose_note(self.drawn.pose_ik(base, s["yaw"], feet))

    # ----------------------------------------------------------------- time
    def refresh(self) -> None:
        """Catch up with the document (plan, robots) and redraw at this view's own time."""
        self.sync_slider()
        self.sync_robot()
        self.sync_check()
        if self.studio.timeline is None:
            self.pose_at_start()
        else:
            self.set_time(self.t)

    def set_time(self, t: float) -> None:
        """Move this view to ``t`` [s]: robot, CoM marker, cones and forces at that time."""
        st = self.studio
        with st._lock:
            tl = st.timeline
            if tl is None:
                return
            if tl is not self.timeline:
                self.sync_slider()
            self.t = float(np.clip(t, 0.0, tl.duration))
            with st.server.atomic():
                self._draw_now(tl)
                if self.gui_time.value != round(self.t, 2):
                    self._quiet_set(self.gui_time, round(self.t, 2))
            self.plots.update(self.t)
            view = st.views.get(getattr(self.client, "client_id", -1))
            if view is not None:
                view.follow(self.robot_base())

    def _draw_now(self, tl) -> None:
        scene, lv, t = self.target.scene, self.layers, self.t
        note = self.drawn.pose_reference(t)
        if note is None:
            feet = tl.feet_at(t)
            base, yaw = tl.base_at(t, feet)
            note = self.drawn.pose_ik(base, yaw, feet)
        self.set_pose_note(note)
        self.drawn.pose_sim(t)
        com = tl.com_at(t)
        if com is not None:
            scene.add_icosphere(
                "/plan/now/com", 0.015, COM_COLOR, position=tuple(com), visible=lv["CoM path"]
            )
        contacts = tl.contacts_at(t)
        with_force = [c for c in contacts if c.get("force") is not None]
        if contacts:
            v, f = geo.cones_mesh(contacts, height=CONE_HEIGHT)
            scene.add_mesh_simple(
                "/plan/now/cones",
                v,
                f,
                color=CONE_COLOR,
                opacity=0.35,
                side="double",
                visible=lv["cones & forces"],
                cast_shadow=False,
            )
        if with_force:
            plan = self.studio.plan
            weight = 9.81 * float(plan.get("motion", {}).get("mass", 1.0)) if plan else 1.0
            arrows = geo.force_arrows(with_force, FORCE_LENGTH_PER_WEIGHT / max(weight, 1e-6))
            colors = np.array([geo.leg_color(tl.leg_index.get(c["leg"], 0)) for c in with_force])
            scene.add_arrows(
                "/plan/now/forces",
                arrows,
                colors,
                shaft_radius=0.004,
                head_radius=0.01,
                head_length=0.02,
                visible=lv["cones & forces"],
            )
        elif contacts:
            if self.own_scope:
                scene.add_frame("/plan/now/forces", show_axes=False, visible=False)
            else:
                scene.remove_by_name("/plan/now/forces")

    def set_layer(self, name: str, on: bool) -> None:
        """Show or hide this view's own nodes of layer ``name`` (a browser's)."""
        for n in OWN_ROOTS.get(name, ()):
            h = self.target.scene.get_handle_by_name(n)
            if h is None or (n in NOW_NODES and isinstance(h, viser.FrameHandle)):
                continue  # not drawn, or an empty stand-in (stays hidden)
            if h.visible != on:
                h.visible = on

    def robot_base(self) -> np.ndarray | None:
        """This view's drawn trunk position [m] now."""
        node = self.target.scene.get_handle_by_name("/robot")
        return None if node is None else np.asarray(node.position, float)

    def tick(self, dt: float) -> None:
        """Advance a playing view by ``dt`` [s] of wall time (the playback thread)."""
        tl = self.studio.timeline
        if not self.playing or tl is None:
            return
        t = self.t + dt * self.speed
        if t <= tl.duration:
            self.set_time(t)
        elif self.loop:
            self.set_time(0.0)
        else:  # stop at the end: Play starts again at 0
            self.set_time(tl.duration)
            self.set_playing(False)

    def remove(self) -> None:
        widgets = (self.gui_play, self.gui_time, self.gui_speed, self.gui_loop, self.gui_pose_note)
        for h in (*widgets, *self.gui_steps.values(), self.plots):
            try:
                h.remove()
            except Exception:
                log.debug("widget of a closed client", exc_info=True)
