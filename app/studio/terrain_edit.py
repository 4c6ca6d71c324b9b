"""Terrain editing: draw a region; the views' selections (each browser's
own, :class:`app.studio.selection.Selection`) and the edits they make."""

from __future__ import annotations

import copy
import logging

import numpy as np

from app import studio_scene as geo
from app.studio.base import StudioBase
from app.studio.selection import Selection
from terrains.region import ConvexRegion, RegionError

log = logging.getLogger(__name__)


class TerrainEditMixin(StudioBase):
    """Terrain editing: draw a region; the views' selections (each browser's
    own, :class:`app.studio.selection.Selection`) and the edits they make."""

    def _wire_terrain(self) -> None:
        self.gui_draw.on_click(self._on_draw)
        self.gui_finish.on_click(self._on_finish)
        self.gui_abort.on_click(self._on_abort)
        self.cmd_escape.on_trigger(lambda ev: self.escape())
        self.server.scene.on_click()(self._on_scene_click)

    # ===================================================================== terrain editing
    def region_objects(self) -> list[ConvexRegion]:
        """The scenario's regions as geometry (each with its μ or the scenario's), made once
        per document (``scenario_model``) and shared by the views' calls."""
        model = self.scenario_model
        cached = getattr(self, "_regions_cache", None)
        if cached is None or cached[0] is not model:
            cached = self._regions_cache = (model, model.region_objects())
        return list(cached[1])

    def _on_scene_click(self, ev) -> None:
        with self._lock:
            if self.drawing is None:
                return
            hit = geo.pick_ground(
                ev.ray_origin, ev.ray_direction, self.region_objects(), self.draw_plane
            )
            if hit is None:
                self._notify(
                    ev.client,
                    "Missed the ground",
                    "Click on the ground or on a region.",
                    "yellow",
                    4,
                )
                return
            self.add_draw_vertex(hit[0], hit[1])

    def add_draw_vertex(self, point, region: int | None = None) -> None:
        """Add one vertex of the region being drawn (its plane is fixed by the first vertex)."""
        with self._lock:
            if self.drawing is None:
                raise RuntimeError("not drawing")
            p = np.asarray(point, float)
            if not self.drawing:
                if region is not None:
                    r = self.region_objects()[region]
                    self.draw_plane = (r.normal, r.offset)
                else:
                    self.draw_plane = (np.array([0.0, 0.0, 1.0]), float(p[2]))
            self.drawing.append(p.round(6).tolist())
            pts = np.asarray(self.drawing)
            self.server.scene.add_point_cloud(
                "/drawing/vertices",
                pts + [0, 0, 0.003],
                (250, 200, 0),
                point_size=0.025,
                point_shape="circle",
            )
            if len(pts) > 1:
                self.server.scene.add_line_segments(
                    "/drawing/edges",
                    geo.polyline_segments(pts + [0, 0, 0.003]),
                    (250, 200, 0),
                    thickness=0.006,
                )
            self.gui_draw_info.content = (
                f"Drawing: {len(pts)} vertices. **Finish region** when done."
            )

    def _on_draw(self, ev) -> None:
        with self._lock:
            self.start_drawing()

    def start_drawing(self) -> None:
        with self._lock:
            self.drawing = []
            self.draw_plane = None
            self._select(None)
            self.gui_finish.disabled = False
            self.gui_abort.disabled = False
            self.gui_draw.disabled = True
            self.gui_draw_info.content = (
                "Drawing: click the corners on the ground (or on a region) in order, "
                "then **Finish region**."
            )

    def _stop_drawing(self) -> None:
        self.drawing = None
        self.draw_plane = None
        self.server.scene.remove_by_name("/drawing")
        self.gui_finish.disabled = True
        self.gui_abort.disabled = True
        self.gui_draw.disabled = False
        self.gui_draw_info.content = "Click a region to select it."

    def _on_abort(self, ev) -> None:
        with self._lock:
            self._stop_drawing()

    def escape(self) -> None:
        """Esc: the polygon being drawn is discarded, growing stops."""
        with self._lock:
            if self.drawing is not None:
                self._stop_drawing()
            if self.growing:
                self.stop_growing()

    def _on_finish(self, ev) -> None:
        self.finish_drawing(ev.client)

    def finish_drawing(self, client=None) -> bool:
        """Close the drawn polygon: a valid convex region is added, anything else refused."""
        with self._lock:
            pts = self.drawing or []
            self._stop_drawing()
            try:
                verts = geo.make_region(pts, self.scenario["friction"])
            except RegionError as e:
                self._notify(
                    client, "Region refused", f"{e}. Draw a convex polygon of at least 3 corners."
                )
                return False
            s = self._edit_copy()
            s["regions"].append({"vertices": verts, "mu": None})
            if self._set_scenario(s, client, what="region add"):
                self._selection_of(client).select(len(s["regions"]) - 1)
                self._notify(
                    client,
                    "Region added",
                    f"region {len(s['regions']) - 1} ({len(verts)} corners)",
                    "green",
                    3,
                )
                return True
            return False

    # ----------------------------------------------------------------- selection
    def _selections(self) -> list[Selection]:
        """The studio's own selection, then every connected browser's."""
        return [self.selection] + [v.selection for v in list(self.views.values())]

    def _selection_of(self, client) -> Selection:
        """The selection of ``client``'s browser; the studio's own for anything else."""
        view = self.views.get(getattr(client, "client_id", -1))
        return self.selection if view is None else view.selection

    def _select(self, index: int | None) -> None:
        """Select region ``index`` in the studio's own selection (the Python API's); None
        clears every view's selection (a new document, a drawing or growing started)."""
        if index is not None:
            self.selection.select(index)
            return
        for sel in self._selections():
            try:
                sel.select(None)
            except Exception:  # a client that just left
                log.debug("selection of a closed client", exc_info=True)

    def _refresh_selections(self) -> None:
        """After a document change: each view's selected region reselected where it is now."""
        for sel in self._selections():
            try:
                sel.refresh()
            except Exception:
                log.debug("selection of a closed client", exc_info=True)

    def _on_region_click(self, ev, index: int) -> None:
        with self._lock:
            if self.drawing is not None or self.growing:
                return  # the scene-level click adds the vertex or grows a region
            self._selection_of(ev.client).select(index)
            self._region_readout(ev.client, index)

    def _edit_copy(self) -> dict:
        """A copy of the scenario document to edit (then ``_set_scenario``)."""
        return copy.deepcopy(self.scenario)

    def _edit_region(
        self, index: int, vertices, client, *, mu: float | str | None = "keep"
    ) -> bool:
        """Replace region ``index``'s vertices (and μ) from ``client``'s view."""
        return self._selection_of(client).edit(index, vertices, client, mu=mu)

    def _on_move_region(self, ev, index: int, c0: np.ndarray) -> None:
        self._selection_of(ev.client).on_move_region(ev, index, c0)

    def _on_move_vertex(self, ev, index: int, k: int) -> None:
        self._selection_of(ev.client).on_move_vertex(ev, index, k)

    def _on_delete(self, ev) -> None:
        client = getattr(ev, "client", None)
        self._selection_of(client).delete(client)

    # the studio's own selection (what the API and the tests read)
    @property
    def selected(self) -> int | None:
        return self.selection.selected

    @property
    def _vertex_gizmos(self) -> list:
        return self.selection.gizmos

    @property
    def gui_sel(self):
        return self.selection.gui_sel

    @property
    def gui_height(self):
        return self.selection.gui_height

    @property
    def gui_tilt_x(self):
        return self.selection.gui_tilt_x

    @property
    def gui_tilt_y(self):
        return self.selection.gui_tilt_y

    @property
    def gui_mu(self):
        return self.selection.gui_mu

    @property
    def gui_delete(self):
        return self.selection.gui_delete
