"""The camera: framing the terrain, per browser (client.camera)."""

from __future__ import annotations

import logging

import numpy as np

from app.studio.base import StudioBase

log = logging.getLogger(__name__)


class ViewMixin(StudioBase):
    """The camera: framing the terrain, per browser (client.camera)."""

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
