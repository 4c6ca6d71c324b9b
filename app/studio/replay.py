"""The standalone replay page (viser's scene serializer)."""

from __future__ import annotations

import logging

import numpy as np

from app.studio.base import StudioBase

log = logging.getLogger(__name__)

#: scene nodes that are editing tools, not part of the plan (hidden in the replay)
EDIT_NODES = ("/start", "/goal", "/edit", "/drawing")  # /edit: a selected region's handles


class ReplayMixin(StudioBase):
    """The standalone replay page (viser's scene serializer)."""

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
