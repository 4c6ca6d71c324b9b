"""One view's selected region: its panel (height, tilt, μ, Delete) and its gizmos.

Every browser selects for itself: a :class:`Selection` per browser puts its "Selected region"
folder in ``client.gui`` (inside the shared Terrain folder) and its move and vertex gizmos in
``client.scene``, so one viewer's click does not move another's panel or gizmos. What the
gizmos and fields change is the document (the shared scenario): the edit goes through the
studio (validation, undo history, redraw for every browser). The studio keeps one more at
server scope, :attr:`app.studio.Studio.selection` (the Python API's and the tests'; its folder
hidden, its gizmos in the shared scene).
"""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np
import viser

from app import studio_scene as geo
from app.studio.base import QuietWidgets
from terrains.region import RegionError

log = logging.getLogger(__name__)


class Selection(QuietWidgets):
    """The selected region of one view.

    Args:
        studio: the studio (the scenario; edits go through it).
        target: the viser server (the studio's own selection) or a browser's client handle.
        shown: whether its panel folder is shown (False for the studio's own).
    """

    def __init__(self, studio, target, shown: bool = True):
        self.studio, self.target = studio, target
        self.selected: int | None = None
        self.gizmos: list[Any] = []
        gui = target.gui
        with studio.gui_terrain_folder:
            self.folder = gui.add_folder("Selected region", visible=shown)
            with self.folder:
                self.gui_sel = gui.add_markdown("none")
                self.gui_height = gui.add_number("Height [m]", 0.0, step=0.005, disabled=True)
                self.gui_tilt_x = gui.add_slider(
                    "Tilt about y [deg]", -40.0, 40.0, 0.5, 0.0, disabled=True
                )
                self.gui_tilt_y = gui.add_slider(
                    "Tilt about x [deg]", -40.0, 40.0, 0.5, 0.0, disabled=True
                )
                self.gui_mu = gui.add_number(
                    "mu (0 = scenario's)", 0.0, min=0.0, max=10.0, step=0.05, disabled=True
                )
                self.gui_delete = gui.add_button(
                    "Delete region", icon=viser.Icon.TRASH, color="red", disabled=True
                )
        self.gui_height.on_update(self._on_pose)
        self.gui_tilt_x.on_update(self._on_pose)
        self.gui_tilt_y.on_update(self._on_pose)
        self.gui_mu.on_update(self._on_mu)
        self.gui_delete.on_click(lambda ev: self.delete(ev.client))
        self.cmd_delete = None
        if shown:  # the Delete key removes this browser's selected region
            self.cmd_delete = gui.add_command(
                "Delete the selected region", hotkey="delete", icon=viser.Icon.TRASH, disabled=True
            )
            self.cmd_delete.on_trigger(lambda ev: self.delete(ev.client))

    # ----------------------------------------------------------------- select
    def select(self, index: int | None) -> None:
        """Select region ``index`` (None: nothing): the panel shows its values, the gizmos
        sit on it; a stale index (a region another view deleted) selects nothing."""
        regions = self.studio.scenario["regions"]
        if index is not None and not 0 <= index < len(regions):
            index = None
        self.selected = index
        for g in self.gizmos:
            g.remove()
        self.gizmos = []
        self.target.scene.remove_by_name("/edit")
        editable = index is not None
        buttons = (self.gui_height, self.gui_tilt_x, self.gui_tilt_y, self.gui_mu, self.gui_delete)
        for h in buttons + (() if self.cmd_delete is None else (self.cmd_delete,)):
            if h.disabled != (not editable):
                h.disabled = not editable
        if not editable:
            self.gui_sel.content = "none"
            for h in (self.gui_height, self.gui_tilt_x, self.gui_tilt_y, self.gui_mu):
                self._quiet_set(h, 0.0)  # no values of a region that is not selected
            return
        r = regions[index]
        pose = geo.region_pose(r["vertices"])
        self.gui_sel.content = f"region **{index}**, {len(r['vertices'])} corners"
        self._quiet_set(self.gui_height, round(pose["height"], 4))
        self._quiet_set(self.gui_tilt_x, round(math.degrees(pose["tilt_x"]), 1))
        self._quiet_set(self.gui_tilt_y, round(math.degrees(pose["tilt_y"]), 1))
        self._quiet_set(self.gui_mu, float(r["mu"] or 0.0))
        scene = self.target.scene
        c = np.asarray(r["vertices"], float).mean(axis=0)
        mover = scene.add_transform_controls(
            "/edit/move",
            scale=0.25,
            active_axes=(True, True, True),
            disable_rotations=False,
            position=tuple(c + [0, 0, 0.01]),
            depth_test=False,
        )
        c0 = c.copy()
        mover.on_update(lambda ev, i=index: self.on_move_region(ev, i, c0))
        self.gizmos.append(mover)
        for k, v in enumerate(r["vertices"]):
            g = scene.add_transform_controls(
                f"/edit/vertex_{k}",
                scale=0.09,
                active_axes=(True, True, False),
                disable_rotations=True,
                disable_axes=True,
                position=tuple(np.asarray(v) + [0, 0, 0.005]),
                depth_test=False,
            )
            g.on_update(lambda ev, i=index, k=k: self.on_move_vertex(ev, i, k))
            self.gizmos.append(g)

    def refresh(self) -> None:
        """After a document change: the same region reselected where it now is."""
        if self.selected is not None:
            self.select(self.selected)

    def region_deleted(self, index: int) -> None:
        """Region ``index`` is going (another view's Delete): this view's region, if later,
        keeps its selection under its new index (the redraw that follows reselects it)."""
        if self.selected is None:
            return
        if self.selected == index:
            self.select(None)
        elif self.selected > index:
            self.selected -= 1

    # ----------------------------------------------------------------- edits
    def edit(
        self,
        index: int,
        vertices,
        client,
        *,
        mu: float | str | None = "keep",
        key: str | None = None,
    ) -> bool:
        """Replace region ``index``'s vertices (and μ); a refused edit puts the gizmos back.
        Edits with one ``key`` in quick succession (a slider dragged) are one undo step."""
        st = self.studio
        s = st._edit_copy()
        s["regions"][index]["vertices"] = vertices
        if mu != "keep":
            s["regions"][index]["mu"] = mu
        self.selected = index
        ok = st._set_scenario(s, client, what="region edit", key=key)  # redraws, reselects
        if not ok:
            self.select(index)
        return ok

    def on_move_region(self, ev, index: int, c0: np.ndarray) -> None:
        if ev.phase != "end":
            return
        st = self.studio
        with st._lock:
            if index >= len(st.scenario["regions"]):
                return
            g = ev.target
            delta = np.asarray(g.position) - (c0 + [0, 0, 0.01])
            yaw = geo.wxyz_yaw(g.wxyz)
            verts = geo.move_region(st.scenario["regions"][index]["vertices"], delta, yaw)
            self.edit(index, verts, ev.client)

    def on_move_vertex(self, ev, index: int, k: int) -> None:
        if ev.phase != "end":
            return
        st = self.studio
        with st._lock:
            if index >= len(st.scenario["regions"]):
                return
            verts = geo.move_vertex(
                st.scenario["regions"][index]["vertices"], k, ev.target.position[:2]
            )
            try:
                verts = geo.make_region(verts)
            except RegionError as e:
                st._notify(ev.client, "Vertex move refused", f"region {index}: {e}")
                self.select(index)
                return
            self.edit(index, verts, ev.client)

    def _on_pose(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        st = self.studio
        with st._lock:
            i = self.selected
            if i is None:
                return
            verts = geo.set_region_pose(
                st.scenario["regions"][i]["vertices"],
                height=float(self.gui_height.value),
                tilt_x=math.radians(self.gui_tilt_x.value),
                tilt_y=math.radians(self.gui_tilt_y.value),
            )
            self.edit(i, verts, ev.client, key=f"region {i} pose")

    def _on_mu(self, ev) -> None:
        if ev.client is None or self._suppress:
            return
        st = self.studio
        with st._lock:
            i = self.selected
            if i is None:
                return
            mu = float(self.gui_mu.value)
            self.edit(
                i,
                st.scenario["regions"][i]["vertices"],
                ev.client,
                mu=mu if mu > 0 else None,
                key=f"region {i} mu",
            )

    def delete(self, client=None) -> bool:
        """Delete the selected region from the scenario; every other view keeps its own
        selected region (its index shifted past the deleted one)."""
        st = self.studio
        with st._lock:
            i = self.selected
            if i is None:
                return False
            s = st._edit_copy()
            del s["regions"][i]
            others = [(o, o.selected) for o in st._selections() if o is not self]
            for o, _ in others:
                o.region_deleted(i)  # before the redraw reselects each at its index
            self.select(None)
            if not st._set_scenario(s, client, what="region delete"):
                for o, k in others:
                    o.selected = k
                    o.refresh()
                self.select(i)
                return False
            return True

    def remove(self) -> None:
        try:
            self.folder.remove()
        except Exception:
            log.debug("widget of a closed client", exc_info=True)
