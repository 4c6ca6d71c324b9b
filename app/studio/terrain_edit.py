"""Terrain editing: draw a region, select, drag, tilt, set μ, delete; start and goal."""

from __future__ import annotations

import copy
import logging
import math

import numpy as np

from app import studio_scene as geo
from app.studio.base import StudioBase
from robots.frames import wrap_angle
from terrains.region import ConvexRegion, RegionError

log = logging.getLogger(__name__)


class TerrainEditMixin(StudioBase):
    """Terrain editing: draw a region, select, drag, tilt, set μ, delete; start and goal."""

    def _wire_terrain(self) -> None:
        self.gui_draw.on_click(self._on_draw)
        self.gui_finish.on_click(self._on_finish)
        self.gui_abort.on_click(self._on_abort)
        self.gui_height.on_update(self._on_region_pose)
        self.gui_tilt_x.on_update(self._on_region_pose)
        self.gui_tilt_y.on_update(self._on_region_pose)
        self.gui_mu.on_update(self._on_region_mu)
        self.gui_delete.on_click(self._on_delete)
        self.server.scene.on_click()(self._on_scene_click)

    # ===================================================================== terrain editing
    def region_objects(self) -> list[ConvexRegion]:
        mu0 = self.scenario["friction"]
        return [
            ConvexRegion.from_vertices(r["vertices"], r["mu"] if r.get("mu") is not None else mu0)
            for r in self.scenario["regions"]
        ]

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
            s = copy.deepcopy(self.scenario)
            s["regions"].append({"vertices": verts, "mu": None})
            if self._set_scenario(s, client, what="region"):
                self._select(len(s["regions"]) - 1)
                self._notify(
                    client,
                    "Region added",
                    f"region {len(s['regions']) - 1} ({len(verts)} corners)",
                    "green",
                    3,
                )
                return True
            return False

    def _select(self, index: int | None) -> None:
        self.selected = index
        for g in self._vertex_gizmos:
            g.remove()
        self._vertex_gizmos = []
        self.server.scene.remove_by_name("/edit")
        editable = index is not None
        for h in (self.gui_height, self.gui_tilt_x, self.gui_tilt_y, self.gui_mu, self.gui_delete):
            h.disabled = not editable
        if not editable:
            self.gui_sel.content = "none"
            for h in (self.gui_height, self.gui_tilt_x, self.gui_tilt_y, self.gui_mu):
                self._quiet_set(h, 0.0)  # no values of a region that is not selected
            return
        r = self.scenario["regions"][index]
        pose = geo.region_pose(r["vertices"])
        self.gui_sel.content = f"region **{index}**, {len(r['vertices'])} corners"
        self._quiet_set(self.gui_height, round(pose["height"], 4))
        self._quiet_set(self.gui_tilt_x, round(math.degrees(pose["tilt_x"]), 1))
        self._quiet_set(self.gui_tilt_y, round(math.degrees(pose["tilt_y"]), 1))
        self._quiet_set(self.gui_mu, float(r["mu"] or 0.0))
        c = np.asarray(r["vertices"], float).mean(axis=0)
        mover = self.server.scene.add_transform_controls(
            "/edit/move",
            scale=0.25,
            active_axes=(True, True, True),
            disable_rotations=False,
            position=tuple(c + [0, 0, 0.01]),
            depth_test=False,
        )
        c0 = c.copy()
        mover.on_update(lambda ev, i=index: self._on_move_region(ev, i, c0))
        self._vertex_gizmos.append(mover)
        for k, v in enumerate(r["vertices"]):
            g = self.server.scene.add_transform_controls(
                f"/edit/vertex_{k}",
                scale=0.09,
                active_axes=(True, True, False),
                disable_rotations=True,
                disable_axes=True,
                position=tuple(np.asarray(v) + [0, 0, 0.005]),
                depth_test=False,
            )
            g.on_update(lambda ev, i=index, k=k: self._on_move_vertex(ev, i, k))
            self._vertex_gizmos.append(g)

    def _on_region_click(self, ev, index: int) -> None:
        with self._lock:
            if self.drawing is not None or self.growing:
                return  # the scene-level click adds the vertex or grows a region
            self._select(index)

    def _edit_region(
        self, index: int, vertices, client, *, mu: float | str | None = "keep"
    ) -> bool:
        """Replace region ``index``'s vertices (and μ); a refused edit puts the gizmos back."""
        s = copy.deepcopy(self.scenario)
        s["regions"][index]["vertices"] = vertices
        if mu != "keep":
            s["regions"][index]["mu"] = mu
        self.selected = index
        ok = self._set_scenario(s, client, what="region edit")  # redraws and reselects
        if not ok:
            self._select(index)
        return ok

    def _on_move_region(self, ev, index: int, c0: np.ndarray) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            if index >= len(self.scenario["regions"]):
                return
            g = ev.target
            delta = np.asarray(g.position) - (c0 + [0, 0, 0.01])
            yaw = geo.wxyz_yaw(g.wxyz)
            verts = geo.move_region(self.scenario["regions"][index]["vertices"], delta, yaw)
            self._edit_region(index, verts, ev.client)

    def _on_move_vertex(self, ev, index: int, k: int) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            if index >= len(self.scenario["regions"]):
                return
            verts = geo.move_vertex(
                self.scenario["regions"][index]["vertices"], k, ev.target.position[:2]
            )
            try:
                geo.make_region(verts)
            except RegionError as e:
                self._notify(ev.client, "Vertex move refused", f"region {index}: {e}")
                self._select(index)
                return
            self._edit_region(index, geo.make_region(verts), ev.client)

    def _on_region_pose(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        with self._lock:
            i = self.selected
            if i is None:
                return
            verts = geo.set_region_pose(
                self.scenario["regions"][i]["vertices"],
                height=float(self.gui_height.value),
                tilt_x=math.radians(self.gui_tilt_x.value),
                tilt_y=math.radians(self.gui_tilt_y.value),
            )
            self._edit_region(i, verts, ev.client)

    def _on_region_mu(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        with self._lock:
            i = self.selected
            if i is None:
                return
            mu = float(self.gui_mu.value)
            self._edit_region(
                i, self.scenario["regions"][i]["vertices"], ev.client, mu=mu if mu > 0 else None
            )

    def _on_delete(self, ev) -> None:
        with self._lock:
            i = self.selected
            if i is None:
                return
            s = copy.deepcopy(self.scenario)
            del s["regions"][i]
            self.selected = None
            if self._set_scenario(s, ev.client, what="delete"):
                self._select(None)

    def _on_start_goal(self, ev, which: str) -> None:
        if ev.phase != "end":
            return
        with self._lock:
            s = copy.deepcopy(self.scenario)
            p = ev.target.position
            s[which] = {
                "xy": [round(float(p[0]), 4), round(float(p[1]), 4)],
                "yaw": round(float(wrap_angle(geo.wxyz_yaw(ev.target.wxyz))), 4),
            }
            if not self._set_scenario(s, ev.client, what=which):
                self._draw_start_goal()
