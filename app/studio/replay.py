"""The standalone replay page (viser's scene serializer)."""

from __future__ import annotations

import logging

import numpy as np

from app.studio.base import StudioBase
from app.studio.layers import LAYER_ROOTS

log = logging.getLogger(__name__)

#: scene nodes that are editing tools, not part of the plan (hidden in the replay)
EDIT_NODES = ("/start", "/goal", "/edit", "/drawing")  # /edit: a selected region's handles


class ReplayMixin(StudioBase):
    """The standalone replay page (viser's scene serializer)."""

    # ===================================================================== replay
    def replay_html(self, fps: float = 20.0, layers: dict[str, bool] | None = None) -> str:
        """A standalone HTML page replaying the planned motion (viser's scene serializer),
        ``fps`` frames a second, showing ``layers`` (name -> shown; the server-wide default
        :attr:`layers` when None, a browser's own choice from its download button)."""
        with self._lock:
            tl = self.timeline
            assert tl is not None
            own = self.playhead  # the studio's own: its nodes are the shared scene's
            t_keep, playing, layers_keep = own.t, own.playing, own.layers
            own.playing = False
            ser = self.server.get_scene_serializer()
            # the replay is for watching: the editing gizmos (start, goal, a selected region's
            # handles, a polygon being drawn) and the layers not asked for are hidden in it,
            # and shown again after
            shown = dict(self.layers if layers is None else layers)
            names = list(EDIT_NODES) + [
                root for name, on in shown.items() if not on for root in LAYER_ROOTS[name]
            ]
            hidden = [
                h
                for name in names
                if (h := self.server.scene.get_handle_by_name(name)) is not None and h.visible
            ]
            try:
                own.layers = shown  # the nodes redrawn at each time (CoM now, cones) follow
                for h in hidden:
                    h.visible = False
                for t in np.arange(0.0, tl.duration + 1e-9, 1.0 / fps):
                    own.set_time(float(t))  # the browsers' own playheads are not touched
                    ser.insert_sleep(1.0 / fps)
                html = ser.as_html()
            finally:
                own.layers = layers_keep
                for h in hidden:
                    h.visible = True
                own.set_time(t_keep)
                own.playing = playing
            return html
