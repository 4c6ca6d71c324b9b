"""Playback: the time slider, play/pause, speed, and the scene at one time."""

from __future__ import annotations

import logging
import time

import numpy as np
import viser

from app import studio_scene as geo
from app.studio.base import StudioBase
from app.studio.layers import COM_COLOR, CONE_COLOR

log = logging.getLogger(__name__)

#: playback frame rate [Hz]
FPS = 30.0
#: force arrows: metres per newton of contact force (scaled by robot weight at draw time)
FORCE_LENGTH_PER_WEIGHT = 0.25  # an arrow carrying the full weight is 0.25 m long
#: drawn height of the friction cones [m]
CONE_HEIGHT = 0.035
#: the Play/Pause button while paused (False) and while playing (True): label and icon
PLAY_BUTTON = {
    False: ("Play", viser.Icon.PLAYER_PLAY),
    True: ("Pause", viser.Icon.PLAYER_PAUSE),
}


class PlaybackMixin(StudioBase):
    """Playback: the time slider, play/pause, speed, and the scene at one time."""

    def _wire_playback(self) -> None:
        self.gui_play.on_click(self._on_play)
        self.gui_time.on_update(self._on_time)
        self.gui_speed.on_update(self._on_speed)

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
                        COM_COLOR,
                        position=tuple(com),
                        visible=lv["CoM path"],
                    )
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
            self.plots.update(self.t)
            self._follow_robot(self.robot_base())  # the browsers that follow the robot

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
            if self.plots.dirty and self.timeline is not None:
                with self._lock:
                    self.plots.update(self.t)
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
