"""Terrain from a file in the studio: upload a heightmap or mesh, draw its surface, grow
regions on it with a click (docs/studio.md, "Terrain from a file").

The upload becomes the scenario (:func:`app.studio.surface.load_source`: the regions of its
segmentation, the robot and friction of the scenario before, start and goal kept where they
stand, else at the surface's ends) with a ``terrain`` reference to the file, which a download
keeps, so ``legstudio check`` finds the real surface when the file sits next to the scenario
file. The source (:class:`app.studio.surface.TerrainSource`) lives while the scenario refers
to its bytes (the ``terrain.sha256``); a built-in picked drops it.
"""

from __future__ import annotations

import copy
import logging
import time

import numpy as np
import viser

from app.studio import surface as sf
from app.studio.base import StudioBase
from planner.errors import ScenarioError
from terrains.heightmap import HEIGHTMAP_SUFFIXES, MESH_SUFFIXES, TerrainError
from terrains.region import ConvexRegion

log = logging.getLogger(__name__)

#: the layer of the source surface and its root node (app/studio/layers.py)
SURFACE_LAYER, SURFACE_ROOT = "source surface", "/surface"
NO_SOURCE = "No terrain file: upload one to segment it into regions."


class TerrainFileMixin(StudioBase):
    """Terrain from a file: upload, the surface layer, growing regions by clicks."""

    def _build_terrain_file_gui(self, gui) -> None:
        """The *From a heightmap or mesh* folder (inside the panel's Terrain folder)."""
        with gui.add_folder("From a heightmap or mesh"):
            gui.add_markdown(
                "Heightmap `.npy` / 16-bit `.png` (`H[iy, ix]`, row = y) or mesh `.stl` `.obj` "
                "`.ply`; for the scenario's robot and friction."
            )
            self.gui_tf_resolution = gui.add_number(
                "Cell size [m]",
                0.01,
                min=0.001,
                max=10.0,
                step=0.001,
                hint="a heightmap's cell (required: the file does not say it); a mesh is "
                "rasterised at it",
            )
            self.gui_tf_origin = gui.add_text(
                "Origin X,Y [m]",
                "",
                hint="world x,y of cell H[0, 0]; empty: 0,0 (a mesh: its corner)",
            )
            self.gui_tf_min_height = gui.add_text(
                "Min height [m]", "", hint="lower surfaces are not steppable (a course's floor)"
            )
            self.gui_tf_z_scale = gui.add_number(
                "PNG z scale [m]", 0.001, min=1e-6, max=1.0, step=1e-4, hint="per count"
            )
            self.gui_tf_upload = gui.add_upload_button(
                "Upload heightmap / mesh",
                icon=viser.Icon.UPLOAD,
                mime_type=",".join(HEIGHTMAP_SUFFIXES + MESH_SUFFIXES),
            )
            self.gui_resegment = gui.add_button(
                "Segment again",
                icon=viser.Icon.REFRESH,
                disabled=True,
                hint="the file held, with the fields above and the scenario's robot now",
            )
            self.gui_grow = gui.add_button(
                "Grow region (click)", icon=viser.Icon.POINTER, disabled=True
            )
            self.gui_grow_stop = gui.add_button("Stop growing", icon=viser.Icon.X, disabled=True)
            self.gui_tf_info = gui.add_markdown(NO_SOURCE)
            self.gui_dl_terrain = gui.add_button(
                "Terrain file", icon=viser.Icon.DOWNLOAD, disabled=True
            )

    def _wire_terrain_file(self) -> None:
        self.gui_tf_upload.on_upload(self._on_terrain_upload)
        self.gui_resegment.on_click(self._on_resegment)
        self.gui_grow.on_click(lambda ev: self.start_growing())
        self.gui_grow_stop.on_click(lambda ev: self.stop_growing())
        self.gui_dl_terrain.on_click(self._on_download_terrain_file)
        self.server.scene.on_click()(self._on_grow_click)

    # ===================================================================== upload
    def _on_terrain_upload(self, ev) -> None:
        f = self.gui_tf_upload.value
        note = None
        if ev.client is not None:
            note = ev.client.add_notification(
                f"Reading {f.name} …", "segmenting the surface", loading=True
            )
        try:
            self.load_terrain_file(f.name, f.content, ev.client)
        finally:
            if note is not None:
                note.remove()

    def load_terrain_file(self, name: str, content: bytes, client=None) -> bool:
        """Make the terrain file ``name`` (bytes ``content``) the scenario, read with the
        panel's options; a bad file or option is a notice naming the field, nothing changes."""
        t0 = time.perf_counter()
        try:
            opts = sf.parse_options(
                self.gui_tf_resolution.value,
                self.gui_tf_origin.value,
                self.gui_tf_z_scale.value,
                self.gui_tf_min_height.value,
            )
            with self._lock:
                current = copy.deepcopy(self.scenario)
            doc, source = sf.load_source(name, content, current=current, options=opts)
        except ScenarioError as e:
            self._notify(client, "Terrain refused", f"{e.field}: {e.reason}")
            return False
        except Exception as e:  # a bug or a reader's surprise: a notice, not a traceback
            log.exception("terrain upload %s", name)
            self._notify(client, "Terrain refused", f"file: {name} could not be read ({e})")
            return False
        seconds = time.perf_counter() - t0
        with self._lock:
            previous = (self._uploaded, self.surface)
            self._uploaded, self.surface = (f"terrain: {source.filename}", doc), source
            if not self.load_document(doc, client, what="terrain upload"):
                self._uploaded, self.surface = previous
                self._sync_surface()
                return False
        moved = [w for w in ("start", "goal") if doc[w] != current[w]]
        self._notify(
            None,
            "Terrain loaded",
            f"{source.filename}: {len(doc['regions'])} regions in {seconds:.1f} s"
            + ("; start and goal placed at its ends" if moved else "; start and goal kept")
            + f". Keep {source.filename} next to the scenario file you download.",
            "green",
            seconds=8,
        )
        return True

    def _on_resegment(self, ev) -> None:
        src = self.surface
        if src is not None:  # as uploaded again: the fields and the robot as they are now
            self.load_terrain_file(src.filename, src.content, ev.client)

    def slope_coloured(self) -> bool:
        """Are the regions coloured by slope (a source surface is shown)?"""
        return self.surface is not None

    def _sync_surface(self) -> None:
        """After a new document: drop a source the scenario no longer refers to, draw the
        surface of the one it does (once per file), the panel and the legends follow."""
        ref = self.scenario.get("terrain")
        src = self.surface
        if src is not None and (ref is None or ref.get("sha256") != src.sha256):
            self.surface = src = None
        key = None if src is None else (src.sha256, src.filename)
        if key == self._surface_drawn:
            return
        self._surface_drawn = key
        scene = self.server.scene
        with self.server.atomic():
            scene.remove_by_name(SURFACE_ROOT)
            if src is not None:
                scene.add_frame(SURFACE_ROOT, show_axes=False, visible=self.layers[SURFACE_LAYER])
                mesh = src.mesh
                verts = np.asarray(mesh.vertices, dtype=np.float32) - [0, 0, sf.SURFACE_DROP]
                scene.add_mesh_simple(
                    f"{SURFACE_ROOT}/mesh",
                    verts,
                    np.asarray(mesh.faces, dtype=np.int32),
                    color=sf.SURFACE_COLOR,
                    side="double",
                )
        if src is None:
            self.stop_growing()
            self.gui_tf_info.content = NO_SOURCE
        else:
            hm = src.heightmap
            self.gui_tf_info.content = (
                f"**{src.filename}**: {hm.shape[1]} × {hm.shape[0]} cells at "
                f"{1000 * hm.resolution:g} mm (grey, under the regions). Download the scenario "
                f"and keep `{src.filename}` in the same folder: `legstudio check` finds the "
                "surface there (the studio's own MuJoCo check runs on it too)."
            )
        self.gui_grow.disabled = src is None or self.growing
        self.gui_dl_terrain.disabled = src is None
        self.gui_resegment.disabled = src is None
        self._update_views()  # the legends say how regions are coloured

    def _on_download_terrain_file(self, ev) -> None:
        src = self.surface
        if src is None:
            return
        ev.client.send_file_download(src.filename, src.content, save_immediately=True)

    # ===================================================================== grow by clicks
    def start_growing(self) -> None:
        """Grow mode: each click on the surface grows one region (drawing stops)."""
        with self._lock:
            if self.surface is None:
                return
            if self.drawing is not None:
                self._stop_drawing()
            self._select(None)
            self.growing = True
            self.gui_grow.disabled = True
            self.gui_grow_stop.disabled = False
            self.gui_draw.disabled = True
            self.gui_draw_info.content = (
                "Growing: click the grey surface; each click grows one region there. "
                "**Stop growing** when done."
            )

    def stop_growing(self) -> None:
        with self._lock:
            if not self.growing:
                return
            self.growing = False
            self.gui_grow.disabled = self.surface is None
            self.gui_grow_stop.disabled = True
            self.gui_draw.disabled = False
            self.gui_draw_info.content = "Click a region to select it."

    def _on_grow_click(self, ev) -> None:
        with self._lock:
            if not self.growing or self.surface is None:
                return
            hit = sf.pick_surface(self.surface.mesh, ev.ray_origin, ev.ray_direction)
            if hit is None:
                self._notify(
                    ev.client, "Missed the surface", "Click on the grey surface.", "yellow", 4
                )
                return
            self.grow_at(hit[:2], ev.client)

    def grow_at(self, xy, client=None) -> bool:
        """Grow one region at ``xy`` [m] on the source surface and add it to the scenario;
        refused (a notice naming why) off the steppable surface or over another region."""
        with self._lock:
            src = self.surface
            if src is None:
                self._notify(client, "Grow refused", "surface: no terrain file is loaded")
                return False
            try:
                region = sf.grow(src, xy, self.scenario["robot"])
            except TerrainError as e:
                self._notify(client, "Grow refused", f"{e.field}: {e.reason}")
                return False
            hit = sf.overlapping(
                ConvexRegion.from_vertices(region["vertices"], 1.0), self.region_objects()
            )
            if hit is not None:
                self._notify(
                    client,
                    "Grow refused",
                    f"the region grown at ({xy[0]:.3f}, {xy[1]:.3f}) overlaps region {hit[0]} "
                    f"by {1e4 * hit[1]:.0f} cm² seen from above; select region {hit[0]} and "
                    "delete it first to grow another there",
                )
                return False
            s = copy.deepcopy(self.scenario)
            region["mu"] = None
            s["regions"].append(region)
            if not self._set_scenario(s, client, what="grown region"):
                return False
            k = len(s["regions"]) - 1
            self._notify(
                client,
                "Region grown",
                f"region {k} ({len(region['vertices'])} corners)",
                "green",
                3,
            )
            return True
