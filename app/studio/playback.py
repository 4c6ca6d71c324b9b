"""Playback across the views: the studio's own playhead and every browser's, and the
playback thread that advances the playing ones.

Each view plays for itself (:class:`app.studio.playhead.Playhead`); what changes them all
is the document: a new plan starts every view at 0, paused; a check or the reference poses
arriving redraw every view at its own time.
"""

from __future__ import annotations

import logging
import time

from app.studio.base import StudioBase
from app.studio.playhead import (
    CONE_HEIGHT,
    FORCE_LENGTH_PER_WEIGHT,
    PLAY_BUTTON,
    Playhead,
)

log = logging.getLogger(__name__)

#: playback frame rate [Hz]
FPS = 30.0

__all__ = ["CONE_HEIGHT", "FORCE_LENGTH_PER_WEIGHT", "FPS", "PLAY_BUTTON", "PlaybackMixin"]


class PlaybackMixin(StudioBase):
    """Playback across the views (the studio's own playhead, each browser's)."""

    playhead: Playhead  # the studio's own (the Python API's, the replay's)

    def _playheads(self) -> list[Playhead]:
        """The studio's own playhead, then every connected browser's."""
        return [self.playhead] + [v.playhead for v in list(self.views.values())]

    def _playhead_of(self, client) -> Playhead:
        """The playhead of ``client``'s browser; the studio's own for anything else."""
        view = self.views.get(getattr(client, "client_id", -1))
        return self.playhead if view is None else view.playhead

    # the studio's own playback (what the API, the tests and the replay read)
    @property
    def t(self) -> float:
        return self.playhead.t

    @property
    def playing(self) -> bool:
        return self.playhead.playing

    @property
    def speed(self) -> float:
        return self.playhead.speed

    @property
    def gui_play(self):
        return self.playhead.gui_play

    @property
    def gui_time(self):
        return self.playhead.gui_time

    @property
    def gui_speed(self):
        return self.playhead.gui_speed

    @property
    def gui_pose_note(self):
        return self.playhead.gui_pose_note

    @property
    def plots(self):
        return self.playhead.plots

    # ----------------------------------------------------------------- time
    def set_time(self, t: float) -> None:
        """Move the studio's own playback to ``t`` [s] (robot, CoM marker, cones, forces in
        the shared scene); every browser is redrawn at its own time (a plan, a check or the
        reference poses may have arrived)."""
        with self._lock:
            if self.timeline is None:
                return
            self.playhead.set_time(t)
            for p in self._playheads()[1:]:
                try:
                    p.refresh()
                except Exception:  # a client that just left
                    log.debug("playback of a closed client", exc_info=True)

    def _on_play(self, ev) -> None:
        self._playhead_of(getattr(ev, "client", None))._on_play(ev)

    def _set_playing(self, playing: bool) -> None:
        """Play or pause every view (a new plan: all paused)."""
        for p in self._playheads():
            try:
                p.set_playing(playing)
            except Exception:
                log.debug("playback of a closed client", exc_info=True)

    def _sync_time_slider(self) -> None:
        """Every view's slider spans the shown plan; a new plan starts each view at 0."""
        for p in self._playheads():
            try:
                p.sync_slider()
            except Exception:
                log.debug("playback of a closed client", exc_info=True)

    def _play_loop(self) -> None:
        last = time.monotonic()
        while not self._closed:
            time.sleep(1.0 / FPS)
            now = time.monotonic()
            dt, last = now - last, now
            if self.timeline is None:
                continue
            for p in self._playheads():
                if not (p.playing or p.plots.dirty):
                    continue
                try:
                    with self._lock:
                        if p.playing:
                            p.tick(dt)
                        elif p.plots.dirty:
                            p.plots.update(p.t)
                except Exception:  # a view that failed (or a client that left) stops
                    log.exception("playback")
                    p.playing = False
