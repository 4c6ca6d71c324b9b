"""The scene layers of the document: terrain, start/goal and the plan's drawings."""

from __future__ import annotations

import logging

import numpy as np

from app import studio_scene as geo
from app.studio.base import StudioBase
from app.studio.surface import region_slope, slope_color
from robots.frames import yaw_quat_wxyz

log = logging.getLogger(__name__)

#: radius of the foothold discs [m]
FOOTHOLD_RADIUS = 0.012

LAYERS = (
    "terrain",
    "source surface",
    "footholds",
    "step order",
    "swing arcs",
    "route",
    "robot",
    "CoM path",
    "ZMP baseline",
    "cones & forces",
    "MuJoCo check",
)

#: each layer's scene nodes: the roots of subtrees (a group frame, or a node alone). Hiding a
#: root hides its subtree; a browser hides a layer for itself with a client-scoped frame of
#: the same name (app/studio/view.py), which shadows the shared node for that browser only.
LAYER_ROOTS: dict[str, tuple[str, ...]] = {
    "terrain": ("/terrain",),
    "source surface": ("/surface",),  # a terrain file's surface (app/studio/terrain_file.py)
    "footholds": ("/plan/footholds",),
    "step order": ("/plan/order",),
    "swing arcs": ("/plan/swings",),
    "route": ("/plan/route",),  # the trunk's route where it leaves the straight line
    "robot": ("/robot",),
    "CoM path": ("/plan/com", "/plan/now/com"),
    "ZMP baseline": ("/plan/zmp",),
    "cones & forces": ("/plan/now/cones", "/plan/now/forces"),
    "MuJoCo check": ("/sim",),
}
#: line and marker colours (RGB), named in the legend (app/studio/view.py)
COM_COLOR = (255, 200, 0)  # the planned CoM path and the CoM now
ZMP_COM_COLOR = (130, 130, 130)  # the ZMP baseline's CoM path
ZMP_COLOR = (200, 0, 200)  # the ZMP baseline's ZMP path
CONE_COLOR = (90, 200, 255)  # friction cones at the contacts now
ROUTE_COLOR = (110, 40, 170)  # the trunk's route over the regions (violet: the regions are green)
SIM_COLOR = (255, 140, 0)  # the MuJoCo check's simulated robot
START_COLOR, GOAL_COLOR = (30, 144, 255), (220, 40, 40)
#: step numbers closer than this to a shown one are left out (they would overlap) [m]
LABEL_SPACING = 0.07


class LayersMixin(StudioBase):
    """The scene layers of the document: terrain, start/goal and the plan's drawings."""

    # ===================================================================== drawing
    def _redraw_all(self) -> None:
        self._sync_surface()  # a terrain file's surface: kept, dropped or drawn
        self._draw_terrain()
        self._draw_start_goal()
        self._clear_plan()
        self._pose_robot_at_start()
        self._update_status()

    def _draw_terrain(self) -> None:
        scene = self.server.scene
        with self.server.atomic():
            scene.remove_by_name("/terrain")
            scene.add_frame("/terrain", show_axes=False, visible=self.layers["terrain"])
            self._region_nodes = []
            by_slope = self.slope_coloured()  # over a terrain file's surface: by slope
            for i, r in enumerate(self.scenario["regions"]):
                mu = r["mu"] if r.get("mu") is not None else self.scenario["friction"]
                verts, faces = geo.region_mesh(r["vertices"])
                color = slope_color(region_slope(r["vertices"])) if by_slope else geo.mu_color(mu)
                h = scene.add_mesh_simple(
                    f"/terrain/region_{i}",
                    verts,
                    faces,
                    color=color,
                    flat_shading=True,
                )
                h.on_click(lambda ev, i=i: self._on_region_click(ev, i))
                scene.add_line_segments(
                    f"/terrain/outline_{i}",
                    geo.polygon_segments(r["vertices"]),
                    (40, 40, 40),
                    thickness=0.003,
                )
                self._region_nodes.append(h)
            scene.add_grid(
                "/grid",  # not a layer: the ground reference stays
                width=6.0,
                height=6.0,
                position=(0.0, 0.0, -0.031),
                cell_size=0.1,
                cell_color=(228, 228, 228),
                section_size=1.0,
                section_color=(175, 175, 175),
                plane="xy",
            )
            self._refresh_selections()  # each view's selected region, where it is now

    def _draw_start_goal(self) -> None:
        scene = self.server.scene
        for which, color in (("start", START_COLOR), ("goal", GOAL_COLOR)):
            pose = self.scenario[which]
            z = self._ground_z(pose["xy"]) + 0.01
            g = scene.add_transform_controls(
                f"/{which}",
                scale=0.22,
                active_axes=(True, True, False),
                disable_axes=False,
                position=(pose["xy"][0], pose["xy"][1], z),
                wxyz=yaw_quat_wxyz(pose["yaw"]),
                depth_test=False,
            )
            scene.add_arrows(
                f"/{which}/heading",
                np.array([[[0, 0, 0.0], [0.18, 0, 0.0]]]),
                color,
                shaft_radius=0.008,
                head_radius=0.02,
                head_length=0.04,
            )
            scene.add_label(f"/{which}/label", which, position=(0, 0, 0.06))
            g.on_update(lambda ev, which=which: self._on_start_goal(ev, which))

    def _ground_z(self, xy) -> float:
        zs = [
            float(r.height_at(np.asarray(xy))) for r in self.region_objects() if r.contains_xy(xy)
        ]
        return max(zs) if zs else 0.0

    def _clear_plan(self) -> None:
        self.plan = None
        self.timeline = None
        self.drawn.poses = None
        self.plan_interim = False
        self._set_playing(False)
        self._sync_time_slider()  # every view: at 0, its plots and "now" nodes gone
        self.server.scene.remove_by_name("/plan")
        self.drawn.clear_sim()
        for p in self._playheads()[1:]:
            p.sync_robot()  # the browsers' check robots go too
        self.check = None

    # ----------------------------------------------------------------- plan layers
    def _draw_plan(self) -> None:
        plan, tl, scene = self.plan, self.timeline, self.server.scene
        assert plan is not None and tl is not None
        robot = self._robot_model()
        self._ensure_robot(robot)
        with self.server.atomic():
            scene.remove_by_name("/plan")
            lv = self.layers
            for name in ("footholds", "step order", "swing arcs", "route", "ZMP baseline"):
                for root in LAYER_ROOTS[name]:
                    scene.add_frame(root, show_axes=False, visible=lv[name])
            steps = plan["footsteps"]
            disc_v, disc_f = geo.disc_mesh(FOOTHOLD_RADIUS, 0.004)
            for i, leg in enumerate(tl.legs):
                pts = np.array([s["position"] for s in steps if s["leg"] == leg], float)
                if len(pts):
                    h = scene.add_batched_meshes_simple(
                        f"/plan/footholds/{leg}",
                        disc_v,
                        disc_f,
                        batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(pts), 1)),
                        batched_positions=pts + [0, 0, 0.002],
                        batched_colors=geo.leg_color(i),
                    )
                    h.on_click(lambda ev, leg=leg: self._on_foothold_click(ev, leg))
            moved = np.array([s["position"] for s in steps if s["phase"] > 0], float)
            for k in geo.thin_labels(moved, LABEL_SPACING):  # step k + 1: numbered from 1
                scene.add_label(
                    f"/plan/order/step_{k + 1}",
                    str(k + 1),
                    position=tuple(moved[k] + [0, 0, 0.012]),
                    font_screen_scale=0.7,
                )
            for i in range(len(tl.legs)):
                segs = [geo.polyline_segments(tl.swing_path(sw)) for sw in tl.swings if sw.leg == i]
                if segs:
                    scene.add_line_segments(
                        f"/plan/swings/{tl.legs[i]}",
                        np.concatenate(segs),
                        geo.leg_color(i),
                        thickness=0.004,
                    )
            route = (plan.get("stats") or {}).get("route") or {}
            if route.get("path") and not route.get("straight", True):
                # the trunk's route (planner/footsteps/route.py) where the chunks followed it
                path = np.array([[x, y, self._ground_z((x, y)) + 0.01]
                                 for x, y, _yaw in route["path"]])  # fmt: skip
                scene.add_line_segments(
                    "/plan/route/path", geo.polyline_segments(path), ROUTE_COLOR, thickness=0.01
                )
                for q, (x, y, _yaw) in enumerate(route["path"][1:-1]):  # the way points
                    scene.add_icosphere(
                        f"/plan/route/waypoint_{q}", radius=0.018, color=ROUTE_COLOR,
                        position=(x, y, self._ground_z((x, y)) + 0.01),
                    )  # fmt: skip
            if tl.com is not None:
                scene.add_line_segments(
                    "/plan/com",
                    geo.polyline_segments(tl.com),
                    COM_COLOR,
                    thickness=0.007,
                    visible=lv["CoM path"],
                )
            if tl.zmp_com is not None and tl.zmp_path is not None:
                scene.add_line_segments(
                    "/plan/zmp/com",
                    geo.polyline_segments(tl.zmp_com),
                    ZMP_COM_COLOR,
                    thickness=0.005,
                )
                scene.add_line_segments(
                    "/plan/zmp/zmp",
                    geo.polyline_segments(tl.zmp_path + [0, 0, 0.002]),
                    ZMP_COLOR,
                    thickness=0.004,
                )

    def set_layer(self, name: str, on: bool) -> None:
        """Show or hide a layer for every browser that has not chosen for itself, and in the
        replay (a browser's own choice is its :class:`app.studio.view.ClientView`)."""
        with self._lock:
            self.layers[name] = bool(on)
            for root in LAYER_ROOTS[name]:
                h = self.server.scene.get_handle_by_name(root)
                if h is not None:
                    h.visible = self.layers[name]
